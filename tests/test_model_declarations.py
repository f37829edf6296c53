"""A model is written once: its own parameters are declared (values from the parameter set,
``[vehicle]`` in TOML), and its linear form is derived from its compiled accelerations.

Closed form first (the example model's modes by hand from its TOML file), then the derived
linear form against every built-in model's hand-written one (to 1e-9), then the
declarations' validation, the TOML round trip and ``raildamp models --params``.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import raildamp as rd
from raildamp.cli import main
from raildamp.errors import ConfigError, ParameterError
from raildamp.models import get_model, load_model_file
from raildamp.models.checks import compare_linear_forms
from raildamp.parameters import load_parameters, save_parameters

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "custom_model.py"
EXAMPLE_TOML = ROOT / "examples" / "custom_model.toml"


@pytest.fixture(scope="module")
def example():
    (model,) = load_model_file(EXAMPLE)
    return model


def test_the_example_has_no_module_constants_and_no_linear_form():
    text = EXAMPLE.read_text(encoding="utf-8")
    # no number at module level (WHEELSET_MASS_KG = 1500.0 was): MODEL = ... is the model
    assert not re.search(r"^_?[A-Za-z][A-Za-z0-9_]* = [-+0-9.]", text, re.M)
    assert "def linear_parts" not in text


def _hand_modes(c_damper: float) -> list[tuple[float, float, float]]:
    """The example's modes from its equations, with examples/custom_model.toml's values:
    (damped Hz, undamped Hz, ζ), lowest first."""
    mc, mb, mw = 9308.0, 1981.0, 1750.0
    ks, kp, kw = 9.0e5, 15.69e6, 3.0e7
    cp, cw = 2.0e4, 2.56e5
    m = np.diag([mc, mb, mw])
    k = np.array([[ks, -ks, 0.0], [-ks, ks + kp, -kp], [0.0, -kp, kp + kw]])
    c = np.array([[c_damper, -c_damper, 0.0], [-c_damper, c_damper + cp, -cp],
                  [0.0, -cp, cp + cw]])
    a = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam = np.linalg.eigvals(a)
    lam = lam[lam.imag > 0]
    modes = [(l.imag / (2 * np.pi), abs(l) / (2 * np.pi), -l.real / abs(l)) for l in lam]
    return sorted(modes, key=lambda x: x[1])


def test_info_on_the_example_prints_the_hand_computed_modes(capsys):
    code = main(["info", "--model-file", str(EXAMPLE), "--params", str(EXAMPLE_TOML)])
    out = capsys.readouterr().out
    assert code == 0
    blocks = re.split(r"damped modes with every damper at c = ", out)[1:]
    assert [b.split(" ")[0] for b in blocks] == ["passive", "cmin", "cmax"]
    for block, c in zip(blocks, (2.0e4, 3333.0, 5.0e4)):
        printed = [tuple(float(x) for x in m) for m in re.findall(
            r"mode \d+:\s+([\d.]+) Hz damped,\s+([\d.]+) Hz undamped, ζ = ([\d.]+)", block)]
        assert len(printed) == 3
        for got, want in zip(printed, _hand_modes(c)):
            np.testing.assert_allclose(got, want, atol=6e-5)  # printed to 4 decimals


def test_the_example_reads_its_values_from_the_toml_file(example):
    params = load_parameters(EXAMPLE_TOML)
    assert dict(params.model_parameters) == {"contact_stiffness": 3.0e7, "creep_damping": 2.56e5,
                                             "primary_damping": 2.0e4, "wheelset_mass": 1750.0}
    p = example.pack(params)
    assert p[2] == 1750.0 and p[6] == 3.0e7
    assert example.pack(rd.ParameterSet())[2] == 1500.0  # the declared default
    assert example.pack(example.with_parameters(rd.ParameterSet(), wheelset_mass=1600.0))[2] == 1600.0


@pytest.mark.parametrize("model_name, speeds_kmh, variants", [
    ("quarter-lateral", [None], [{}]),
    ("full-lateral", [120.0, 250.0], [{}, {"lateral_dampers_per_bogie": 2,
                                             "lateral_damper_offset_m": 0.4}]),
    ("wheelset", [80.0, 200.0], [{}]),
])
def test_the_derived_linear_form_equals_each_built_in_hand_written_one(model_name, speeds_kmh,
                                                                        variants):
    base = rd.ParameterSet()
    for variant in variants:
        params = base.replace(full_vehicle=dataclasses.replace(base.full_vehicle, **variant))
        model = get_model(model_name).for_parameters(params)
        rows, _ = model.damper_geometry(params)
        for kmh in speeds_kmh:
            speed = None if kmh is None else kmh / 3.6
            written = model.linear_parts_at_speed(params, speed)
            derived = model.derived_linear_parts(params, speed)
            assert compare_linear_forms(model, written, derived, rows) < 1e-9


def test_a_hand_written_form_that_disagrees_is_refused(example):
    from raildamp.errors import ModelError
    from raildamp.models.base import LinearModel

    params = rd.ParameterSet()
    good = example.derived_linear_parts(params)
    rows, _ = example.damper_geometry(params)
    assert compare_linear_forms(example, good, good, rows) == 0.0
    wrong = LinearModel(good.mass, good.damping, good.stiffness * 1.01, good.input_stiffness,
                        good.input_damping, good.coordinates, damper_input=good.damper_input)
    with pytest.raises(ModelError, match=r"disagrees with accelerations\(\): ∂q̈/∂q"):
        compare_linear_forms(example, wrong, good, rows)


def test_a_model_parameter_out_of_range_names_its_range_and_reason(tmp_path, example):
    path = tmp_path / "light.toml"
    path.write_text("[vehicle]\nwheelset_mass = 10.0\n")
    with pytest.raises(ParameterError, match=r"\[vehicle\] wheelset_mass must lie in \[100, "
                                             r"10000\] kg \(a solid-axle wheelset is 1.3–1.8 t\)"):
        load_parameters(path)


def test_a_misspelt_model_parameter_gets_the_nearest_name(tmp_path, example):
    path = tmp_path / "typo.toml"
    path.write_text("[vehicle]\nwheelset_mas = 1600.0\n")
    with pytest.raises(ConfigError, match="wheelset_mass"):
        load_parameters(path)


def test_a_model_parameter_another_model_does_not_declare_is_refused(example):
    params = example.with_parameters(rd.ParameterSet(), wheelset_mass=1600.0)
    with pytest.raises(ParameterError, match="wheelset_mass is not a parameter of model "
                                             "'quarter-lateral'"):
        rd.simulate(["passive"], rd.SteppedSine([1.0]), params=params, duration=0.2)
    with pytest.raises(ParameterError, match="did you mean 'wheelset_mass'"):
        example.with_parameters(rd.ParameterSet(), wheelset_mas=1600.0)


def test_model_parameters_survive_the_toml_round_trip(tmp_path, example):
    params = load_parameters(EXAMPLE_TOML)
    path = tmp_path / "again.toml"
    save_parameters(params, path)
    again = load_parameters(path)
    assert again.model_parameters == params.model_parameters
    assert again.vehicle == params.vehicle


def test_models_params_lists_declarations_with_units_defaults_and_sources(capsys):
    code = main(["models", "--model-file", str(EXAMPLE), "--params", "carbody-bogie-wheelset"])
    out = capsys.readouterr().out
    assert code == 0
    line = next(l for l in out.splitlines() if l.startswith("wheelset_mass "))
    assert " kg " in line and " 1500 " in line and "[100, 10000] kg" in line
    assert "an assumption of this example" in line
    assert any(l.startswith("carbody_mass ") and "[vehicle]" in l for l in out.splitlines())
    code = main(["models", "--params", "full-lateral"])
    out = capsys.readouterr().out
    assert code == 0 and "[full_vehicle]" in out and "bogie_yaw_inertia" in out


def test_loading_a_model_file_again_makes_its_models_the_registered_ones(tmp_path, example):
    """Another file registering the same name in between (the hardening tests' variants)
    left the registry on that file's model when the first was loaded again."""
    variant = tmp_path / "variant.py"
    variant.write_text(EXAMPLE.read_text(encoding="utf-8").replace(
        '"wheelset mass"', '"wheelset mass (a variant)"'))
    (other,) = load_model_file(variant)
    assert get_model(example.name) is other
    (again,) = load_model_file(EXAMPLE)
    assert again is example and get_model(example.name) is example
