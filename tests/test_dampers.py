"""Damper models with dynamics: bingham, bouc-wen, their inverse models and loops.

- the default Bouc–Wen set has the paper's cmin and cmax at the reference motion (its
  sub-stepped integration: ``test_bouc_wen_substeps.py``);
- the inverse models round-trip: inverse, then damper, gives the desired force where it is
  reachable (and the nearer end of the range where it is not);
- ideal, lag and bingham never inject energy (F·vr >= 0 at every step of a cycle);
- a run that needs more sub-steps than the damper allows, unknown names, τ <= 0 and
  cmin > cmax after the inverse model are refused.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import raildamp as rd
from raildamp.dampers import BinghamDamper, BoucWenDamper, characterise, get_damper
from raildamp.dampers.bingham import bingham_command, bingham_force
from raildamp.dampers.bouc_wen import (P_INVERSE, SCALE_A, SCALE_B, SPENCER_1997,
                                       bouc_wen_command, bouc_wen_force, spencer_scaled_defaults)
from raildamp.dampers.commanded import REFERENCE_VELOCITY_M_S
from raildamp.errors import ConfigError, ParameterError, StepSizeError, UnknownNameError
from raildamp.parameters import ParameterSet, load_parameters, parameters_from_dict, save_parameters
from raildamp.parameters.sets import DamperModelSpec
from raildamp.simulate import _kernel as K

PARAMS = ParameterSet()


# -- Bouc–Wen: accuracy and the default set -----------------------------------------------------

def test_bouc_wen_default_set_has_the_papers_range_at_the_reference_motion():
    lo, hi = BoucWenDamper().equivalent_coefficients()
    assert math.isclose(lo, 3333.0, rel_tol=1e-4) and math.isclose(hi, 50000.0, rel_tol=1e-4)
    # Spencer's own set: a damper of about 1.5 kN at 2.25 V
    spencer = characterise(BoucWenDamper(inverse="none", **SPENCER_1997), command=2.25)
    assert 1400 < spencer.last_cycle_peak_force_n < 1600
    # the scaling: the 0 V force scales exactly with S_a
    zero = characterise(BoucWenDamper(inverse="none", **SPENCER_1997), command=0.0)
    scaled = characterise(BoucWenDamper(inverse="none"), command=0.0,
                          steps_per_cycle=zero.steps_per_cycle)
    np.testing.assert_allclose(scaled.force_n, SCALE_A * zero.force_n, rtol=1e-9, atol=1e-9)


@pytest.mark.slow
def test_bouc_wen_scale_factors_are_recomputed():
    s_a, s_b = spencer_scaled_defaults()
    # the constants were solved on loops of 22220 steps per cycle (explicit RK4); the loops
    # now have 2000, and the chord's peak-velocity samples move by 1e-5 of the coefficient
    assert math.isclose(s_a, SCALE_A, rel_tol=1e-4) and math.isclose(s_b, SCALE_B, rel_tol=1e-4)


# -- inverse models round-trip -----------------------------------------------------------------

def test_bingham_continuous_inverse_round_trips():
    damper = BinghamDamper(inverse="continuous")
    p = damper.pack(PARAMS)
    rng = np.random.default_rng(1)
    hit = 0
    for _ in range(2000):
        vr = rng.uniform(-0.4, 0.4) * rng.choice([1.0, 1e-3, 1e-7])
        c = rng.uniform(0.0, 80000.0)
        v = bingham_command(c, 0.0, vr, p)
        f, _ = bingham_force(c, 0.0, vr, np.array([v]), 0, p)
        f_lo, _ = bingham_force(c, 0.0, vr, np.array([0.0]), 0, p)
        f_hi, _ = bingham_force(c, 0.0, vr, np.array([damper.v_max]), 0, p)
        lo, hi = sorted((f_lo, f_hi))
        f_des = c * vr
        if lo < f_des < hi:
            hit += 1
            assert abs(f - f_des) <= 1e-9 * max(abs(f_des), 1e-12)
        else:  # not reachable: the nearer end
            assert abs(f - f_des) <= min(abs(f_lo - f_des), abs(f_hi - f_des)) + 1e-12
    assert hit > 500


def test_bouc_wen_continuous_inverse_round_trips_at_the_present_states():
    damper = BoucWenDamper(inverse="continuous")
    p = damper.pack(PARAMS)
    rng = np.random.default_rng(2)
    zmax = damper.z_max
    hit = 0
    for _ in range(3000):
        d, vr = rng.uniform(-0.02, 0.02), rng.uniform(-0.4, 0.4)
        z = np.array([rng.uniform(-zmax, zmax), rng.uniform(-0.02, 0.02), 0.0, 0.0])
        c = rng.uniform(1000.0, 80000.0)
        v = bouc_wen_command(c, 0.0, d, vr, z, 0, p)
        assert 0.0 <= v <= damper.v_max
        forces = []
        for u in (v, 0.0, damper.v_max):
            z[2] = u
            forces.append(bouc_wen_force(c, d, vr, z, 0, p)[0])
        f, f_lo, f_hi = forces
        f_des = c * vr
        if min(f_lo, f_hi) < f_des < max(f_lo, f_hi):
            hit += 1
            assert abs(f - f_des) <= 1e-7 * max(abs(f_lo), abs(f_hi))
        else:
            assert abs(f - f_des) <= min(abs(f_lo - f_des), abs(f_hi - f_des)) + 1e-9
    assert hit > 500


def test_clipped_inverse_is_dyke_on_off():
    for damper, command in ((BinghamDamper(inverse="clipped"), bingham_command),
                            (BoucWenDamper(inverse="clipped"), None)):
        p = damper.pack(PARAMS)
        for f_des, f in ((100.0, 50.0), (100.0, 150.0), (-100.0, -50.0), (-100.0, 50.0)):
            vr = 0.1 if f_des > 0 else -0.1
            c = f_des / vr
            if command is None:
                v = bouc_wen_command(c, f, 0.0, vr, np.zeros(4), 0, p)
            else:
                v = command(c, f, vr, p)
            assert v == (damper.v_max if (f_des - f) * f > 0 else 0.0)


@pytest.mark.parametrize("model", ["bingham", "bouc-wen"])
def test_inverse_then_damper_gives_the_desired_coefficient_over_a_loop(model):
    # the continuous inverse on a loop: the equivalent coefficient is the law's, to the lag
    # of a fast command filter (1 ms)
    fast = {"tau_s": 1e-3} if model == "bingham" else {"eta": 1000.0}
    for c in (10000.0, 30000.0):
        loop = characterise(get_damper(model, inverse="continuous", **fast), command=c)
        assert abs(loop.equivalent_coefficient() / c - 1) < 0.01, (model, c)


# -- no energy injected --------------------------------------------------------------------------

@pytest.mark.parametrize("damper, command", [("ideal", 20000.0), ("lag", 50000.0),
                                             ("bingham", 2.25), ("bingham", 0.7)])
def test_damper_never_injects_energy_over_a_cycle(damper, command):
    for amplitude, frequency in ((0.01, 2.5), (0.002, 14.6), (0.02, 0.5)):
        loop = characterise(damper, command=command, amplitude_m=amplitude,
                            frequency_hz=frequency, cycles=2)
        power = loop.force_n * loop.velocity_m_s
        assert np.min(power) >= -1e-12 * np.max(np.abs(power))
        assert loop.last_cycle_energy_j > 0


def test_bingham_in_the_vehicle_never_injects_energy():
    res = rd.simulate(["sh", "dv"], rd.SteppedSine([1.5, 14.6]), damper="bingham",
                      duration=1.0, history_every=1)
    c_eff = res.history_signal("c_n_s_m")  # F/vr: F·vr >= 0 <=> c_eff >= 0
    assert np.all(c_eff >= 0)
    force, vr = res.history_signal("force_n"), res.history_signal("vr_m_s")
    assert np.all(force * vr >= 0)
    np.testing.assert_allclose(force, c_eff * vr, rtol=1e-9, atol=1e-9)
    # the lagging fluid delivers another force than the law commands: at each of the laws'
    # switches the delivered force trails the commanded step by the damper's time constant,
    # a gap of the order of the force itself, far above 5 %
    commanded = res.history_signal("c_cmd_n_s_m") * vr
    assert np.max(np.abs(force - commanded)) > 0.05 * np.max(np.abs(force))
    assert np.all(res.raw[..., K.OUT_ENERGY] > 0)


# -- refusals ------------------------------------------------------------------------------------

def test_bouc_wen_refuses_a_run_that_needs_more_substeps_and_says_which_dt_works():
    exc = rd.SteppedSine([14.6])
    tight = {"model": "bouc-wen", "max_substeps": 100}
    with pytest.raises(StepSizeError, match=r"the bouc-wen damper needed about \d+ sub-steps in "
                                            r"a step of dt = 0\.001 s, more than max_substeps "
                                            r"= 100: .* use dt <= ([0-9.e-]+) s or "
                                            r"max_substeps >= \d+") as info:
        rd.simulate(["passive"], exc, damper=tight, duration=2.0)
    assert str(info.value).count("\n") == 0
    dt = float(str(info.value).split("use dt <= ")[1].split(" s")[0])
    n = int(round(2.0 / dt))
    res = rd.simulate(["passive"], exc, damper=tight, duration=2.0, dt=2.0 / n)  # that dt works
    assert np.isfinite(res.rms_acceleration_m_s2).all()
    # and so does the default at the paper's step
    res = rd.simulate(["passive"], exc, damper="bouc-wen", duration=2.0)
    assert np.isfinite(res.rms_acceleration_m_s2).all()
    # a loop is refused the same way
    with pytest.raises(StepSizeError, match="more than max_substeps = 2"):
        characterise(BoucWenDamper(inverse="none", max_substeps=2), command=2.25,
                     amplitude_m=0.2, frequency_hz=10.0, steps_per_cycle=100)


def test_damper_names_options_and_ranges_are_validated():
    with pytest.raises(UnknownNameError, match="did you mean 'bouc-wen'"):
        get_damper("bouc-wne")
    with pytest.raises(UnknownNameError, match="did you mean 'clipped'"):
        get_damper("bingham", inverse="clipt")
    with pytest.raises(UnknownNameError, match="did you mean 'alpha_a'"):
        get_damper("bouc-wen", alpha_aa=1.0)
    with pytest.raises(UnknownNameError, match="did you mean 'max_substeps'"):
        get_damper("bouc-wen", max_substep=10)
    with pytest.raises(ParameterError, match="max_substeps must be a whole number"):
        get_damper("bouc-wen", max_substeps=10.5)
    with pytest.raises(ParameterError, match="tolerance must be positive"):
        get_damper("bouc-wen", tolerance=0.0)
    for tau in (0.0, -0.01):
        with pytest.raises(ParameterError, match="tau_s must be positive"):
            get_damper("lag", tau_s=tau)
        with pytest.raises(ParameterError, match="tau_s must be positive"):
            get_damper("bingham", tau_s=tau)
    with pytest.raises(ParameterError, match="cmin > cmax after the inverse model"):
        get_damper("bingham", fy0=5000.0, fy_max=1000.0)
    # the laws' range and the damper's must overlap
    high = PARAMS.replace(cmin=6e4, cmax=9e4)
    with pytest.raises(ParameterError, match="cmin > cmax after the inverse model"):
        rd.simulate(["sh"], rd.SteppedSine([1.5]), params=high, damper="bingham", duration=0.1)


def test_damper_model_travels_in_the_parameter_toml(tmp_path):
    data = {"damper": {"model": "bouc-wen", "inverse": "clipped", "cmax": 40000.0,
                       "bouc_wen": {"tolerance": 1e-5, "eta": 150.0}}}
    params = parameters_from_dict(data)
    assert params.damper_model == DamperModelSpec(
        "bouc-wen", {"inverse": "clipped", "tolerance": 1e-5, "eta": 150.0})
    assert params.damper.cmax == 40000.0
    path = tmp_path / "bw.toml"
    save_parameters(params, path)
    assert load_parameters(path) == params
    damper = params.damper_model.build()
    assert damper.inverse == "clipped" and damper.eta == 150.0 and damper.c0a == \
        SPENCER_1997["c0a"] * SCALE_A
    assert damper.pack(params)[P_INVERSE] == 1.0
    with pytest.raises(ConfigError, match=r"\[damper.bouc_wen\] given, but the damper model "
                                          r"is 'lag'"):
        parameters_from_dict({"damper": {"model": "lag", "bouc_wen": {"eta": 1.0}}})
    with pytest.raises(ParameterError, match="tau_s must be positive"):
        parameters_from_dict({"damper": {"model": "lag", "tau_s": 0.0}})
    # simulate() runs the parameter set's damper unless told otherwise
    lag = parameters_from_dict({"damper": {"model": "lag", "tau_s": 0.01}})
    res = rd.simulate(["sh"], rd.SteppedSine([1.5]), params=lag, duration=0.2)
    assert res.settings["damper"] == {"name": "lag", "description": res.settings["damper"][
        "description"], "tau_s": 0.01}
    assert math.isclose(REFERENCE_VELOCITY_M_S, 2 * math.pi * 2.5 * 0.01)


def test_damper_spec_is_plain_data_that_travels_to_workers():
    import pickle

    params = PARAMS.replace(damper_model=DamperModelSpec("bingham", {"inverse": "clipped",
                                                                      "tau_s": 0.01}))
    assert pickle.loads(pickle.dumps(params)) == params
    assert hash(params.damper_model) == hash(pickle.loads(pickle.dumps(params.damper_model)))
    assert params.to_dict()["damper"] == {"cmin": 3333.0, "cmax": 50000.0, "model": "bingham",
                                          "inverse": "clipped", "tau_s": 0.01}
    assert "model" not in PARAMS.to_dict()["damper"]  # the default writes what it wrote
    # a spec and a name build the same damper
    assert get_damper({"model": "lag", "tau_s": 0.01}).tau_s == 0.01
    with pytest.raises(UnknownNameError, match="did you mean 'tau_s'"):
        get_damper("lag", tau=0.01)
    with pytest.raises(UnknownNameError, match="the ideal damper takes no options"):
        DamperModelSpec("ideal", {"tau_s": 0.01})
