"""The quarter-vehicle model and the parameter sets."""

import math

import numpy as np
import pytest

from raildamp.errors import ConfigError, ParameterError
from raildamp.models import QuarterLateralModel
from raildamp.parameters import (DamperLimits, LawParameters, ParameterSet, VehicleParameters,
                                 load_parameters, save_parameters)


def test_uncoupled_natural_frequencies_eq3():
    # paper claim 1: 1.57 Hz carbody, 14.2 Hz bogie; spec: 1.565 and 14.16
    fc, fb = QuarterLateralModel().uncoupled_frequencies_hz()
    assert fc == pytest.approx(math.sqrt(9e5 / 9308) / (2 * math.pi), rel=1e-14)
    assert round(fc, 3) == 1.565 and round(fb, 2) == 14.16


def test_coupled_modes_explain_the_papers_14_6_hz():
    # coupled eigenfrequencies of Table 1: 1.521 and 14.569 Hz (`raildamp info`)
    modes = QuarterLateralModel().undamped_modes()
    assert [round(m.frequency_hz, 3) for m in modes] == [1.521, 14.569]
    # first mode is carbody-dominated, second bogie-dominated
    assert abs(modes[0].shape[0]) == 1.0 and abs(modes[0].shape[1]) < 0.1
    assert abs(modes[1].shape[1]) == 1.0 and abs(modes[1].shape[0]) < 0.1


def test_frequency_response_matches_state_space():
    model = QuarterLateralModel()
    a, b, c = model.state_space()
    f = np.array([0.1, 1.0, 1.5, 6.6, 14.6, 20.0])
    # X(jω) = (jωI − A)⁻¹ B Yw, solved directly
    x = np.array([np.linalg.solve(2j * np.pi * fi * np.eye(4) - a, b[:, 0]) for fi in f])
    np.testing.assert_allclose(model.frequency_response(f), x[:, 0], rtol=1e-10)
    # acceleration output C = row of A: Ÿ1/Yw = −ω² Y1/Yw
    np.testing.assert_allclose(x @ c[0], -(2 * np.pi * f) ** 2 * x[:, 0], rtol=1e-9)


def test_damped_modes_damping_ratio():
    # one-DOF estimate for the carbody mode: ζ ≈ cs / (2 sqrt(ks mc)) = 0.1094 (uncoupled)
    m1 = QuarterLateralModel().damped_modes()[0]
    assert 0.09 < m1.damping_ratio < 0.11
    assert m1.frequency_hz == pytest.approx(1.5156, abs=1e-4)


@pytest.mark.parametrize("field", ["carbody_mass", "bogie_mass", "secondary_stiffness",
                                   "primary_stiffness"])
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), "heavy"])
def test_non_positive_vehicle_parameters_refused(field, value):
    with pytest.raises(ParameterError, match=field):
        VehicleParameters(**{field: value})


def test_damper_limits_validated():
    with pytest.raises(ParameterError, match="cmin must not exceed cmax"):
        DamperLimits(cmin=6e4, cmax=5e4)
    with pytest.raises(ParameterError):
        DamperLimits(cmin=-1.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(alpha=(1, 2)), "one value fewer"),
    (dict(alpha_thresholds_m_s=(0.1, 0.025, 0.0075)), "strictly increasing"),
    (dict(beta=(1, 2, 3, 4, 5, 6, 7, 8, 9), beta_thresholds_m_s=tuple(range(1, 9))), "between 1 and 8"),
    (dict(alpha=(1, "x", 3, 4)), "must be a number"),
    (dict(hybrid_weight=1.5), r"\[0, 1\]"),
    (dict(fc_hz=0.0), r"fc_hz must lie in \(0, 500\] Hz \(a frequency of body motion"),
    (dict(csky=-1.0), r"csky must lie in \[0, 1e\+12\] N·s/m \(a damping constant"),
])
def test_law_parameters_validated(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        LawParameters(**kwargs)


def test_replace_by_field_name_and_unknown_name_hint():
    p = ParameterSet().replace(cmax=4e4, alpha=(1, 2, 6, 8), carbody_mass=0.7 * 9308)
    assert p.damper.cmax == 4e4 and p.control.alpha == (1.0, 2.0, 6.0, 8.0)
    assert p.vehicle.carbody_mass == pytest.approx(6515.6)
    with pytest.raises(ParameterError, match="did you mean 'cmax'"):
        ParameterSet().replace(cmx=1.0)


def test_toml_round_trip(tmp_path):
    p = ParameterSet().replace(cmax=4.5e4, beta=(1, 1.5, 1.5, 1.75, 2), fc_hz=1.7)
    path = tmp_path / "p.toml"
    save_parameters(p, path)
    assert load_parameters(path) == p
    assert not [f for f in tmp_path.iterdir() if f.name != "p.toml"]  # no temp files left


def test_toml_partial_file_keeps_defaults_and_unknown_keys_fail(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[damper]\ncmax = 40000\n")
    p = load_parameters(path)
    assert p.damper.cmax == 40000 and p.damper.cmin == 3333 and p.vehicle == VehicleParameters()
    path.write_text("[damper]\ncmaxx = 40000\n")
    with pytest.raises(ConfigError, match="did you mean 'cmax'"):
        load_parameters(path)
    path.write_text("[vehicel]\n")
    with pytest.raises(ConfigError, match="did you mean 'vehicle'"):
        load_parameters(path)
    path.write_text("[damper\n")
    with pytest.raises(ConfigError, match="invalid TOML"):
        load_parameters(path)
    path.write_text("[damper]\ncmin = 60000\n")
    with pytest.raises(ParameterError, match=r"\[damper\] cmin must not exceed cmax"):
        load_parameters(path)
