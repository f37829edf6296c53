"""Tests of the naive reference implementation ``tests/naive.py`` itself.

The naive code is the oracle for the engine, so it is checked against things
that do not depend on it: the closed-form frequency response of the passive
linear model, the order of the RK4 scheme, and the defining properties of the
control laws (range, vr = 0, region borders).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import naive

P = naive.make_params(fc_hz=1.74)
CMIN = P["cmin"]
CMAX = P["cmax"]
SEMI_ACTIVE = [name for name in naive.LAWS if name != "passive"]


# ---------------------------------------------------------------------------
# passive model vs closed form
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("frequency_hz", [0.5, 1.5, 5.0, 14.6])
def test_passive_steady_state_matches_closed_form(frequency_hz):
    # 40 s settling: the carbody mode decays as exp(-1.07 t); the 20 s window
    # holds a whole number of periods at every frequency tested.
    r = naive.simulate_naive("passive", frequency_hz, duration_s=60.0, settle_s=40.0)
    expected = naive.passive_closed_form_transmissibility(frequency_hz)
    assert r["transmissibility"] == pytest.approx(expected, rel=1e-4)
    # a1 = -w^2 y1 in steady state, so the displacement RMS follows as well
    w = 2.0 * math.pi * frequency_hz
    assert r["rms_displacement_m"] == pytest.approx(expected * 0.005 / math.sqrt(2.0), rel=1e-4)
    assert r["rms_velocity_m_s"] == pytest.approx(expected * 0.005 * w / math.sqrt(2.0), rel=1e-4)
    assert r["share_cmin"] == 0.0 and r["share_cmax"] == 0.0


def test_closed_form_limits():
    # static limit: the carbody follows the rail; resonances lift H above 1
    assert naive.passive_closed_form_transmissibility(1e-4) == pytest.approx(1.0, rel=1e-6)
    assert naive.passive_closed_form_transmissibility(1.565) > 3.0
    assert naive.passive_closed_form_transmissibility(100.0) < 1e-2


def test_passive_energy_balance_sign():
    r = naive.simulate_naive("passive", 1.5, duration_s=2.0)
    assert r["energy_j"] > 0.0


# ---------------------------------------------------------------------------
# RK4 order of convergence
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("frequency_hz", [1.5, 5.0])
def test_rk4_convergence_order(frequency_hz):
    duration = 0.5
    ref = np.array(naive.simulate_naive("passive", frequency_hz, duration_s=duration,
                                        dt_s=0.5e-3 / 8)["final_state"])
    dts = np.array([4e-3, 2e-3, 1e-3, 0.5e-3])
    errors = []
    for dt in dts:
        assert round(duration / dt) * dt == pytest.approx(duration, abs=1e-15)
        x = np.array(naive.simulate_naive("passive", frequency_hz, duration_s=duration,
                                          dt_s=dt)["final_state"])
        errors.append(np.linalg.norm(x - ref) / np.linalg.norm(ref))
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert 3.5 <= slope <= 4.5, (slope, errors)


# ---------------------------------------------------------------------------
# control laws
# ---------------------------------------------------------------------------

_T = P["alpha_thresholds"]
_L = P["beta_thresholds"]
_speeds = sorted({0.0, 1e-9, 0.003, 0.2, 1.0, *_T, *_L,
                  *(math.nextafter(x, math.inf) for x in (*_T, *_L))})
_V1 = sorted({s for v in _speeds for s in (v, -v)})
_VR = [0.0, -0.0, 1e-300, -1e-300, 1e-12, -1e-12, 0.003, -0.003, 0.05, -0.05, 0.5, -0.5]
_D = [0.0, 1e-6, -1e-6, 0.002, -0.002, 0.01, -0.01]
_A1H = [0.0, 0.05, -0.05, 2.0, -2.0, 20.0]


@pytest.mark.parametrize("law", list(naive.LAWS))
def test_law_range_and_dissipation(law):
    fn = naive.LAWS[law]
    for d, vr, v1, a1h in itertools.product(_D, _VR, _V1, _A1H):
        c = fn(d, vr, v1, a1h, P)
        assert isinstance(c, float)
        if law == "passive":
            assert c == P["cs"]
        else:
            assert CMIN <= c <= CMAX, (law, d, vr, v1, a1h, c)
            if vr == 0.0:
                assert c == CMIN
        assert c * vr * vr >= 0.0


def test_fs_zero_selects_dv():
    # FS = 0 exactly (v1 = 0, a1h = 0) -> DV branch; d*vr < 0 so DV is active
    d, vr = -0.001, 0.05
    expected = -P["ks"] * d / vr
    assert naive.law_sh_dv(d, vr, 0.0, 0.0, P) == pytest.approx(expected, rel=1e-15)
    assert naive.law_dv(d, vr, 0.0, 0.0, P) == naive.law_sh_dv(d, vr, 0.0, 0.0, P)


def test_selector_branches():
    # v1*vr >= 0 and d*vr < 0: both branches active with different values
    d, vr, v1 = -0.001, 0.05, 0.01
    sh = naive.law_sh(d, vr, v1, 0.0, P)
    dv = naive.law_dv(d, vr, v1, 0.0, P)
    assert sh != dv
    wc = 2.0 * math.pi * 1.74
    small = 0.5 * wc * abs(v1)  # FS < 0
    large = 2.0 * wc * abs(v1)  # FS > 0
    assert naive.law_sh_dv(d, vr, v1, small, P) == sh
    assert naive.law_sh_dv(d, vr, v1, large, P) == dv
    assert naive.law_new_sh_dv(d, vr, v1, small, P) == naive.law_new_sh(d, vr, v1, 0.0, P)
    assert naive.law_new_sh_dv(d, vr, v1, large, P) == naive.law_new_dv(d, vr, v1, 0.0, P)


def test_fcn_used_by_new_mixed_law_only():
    p = naive.make_params(fc_hz=1.0, fcn_hz=3.0)
    d, vr, v1 = -0.001, 0.05, 0.01
    a1h = 2.0 * math.pi * 2.0 * v1  # between wc*|v1| and wcn*|v1|
    assert naive.law_sh_dv(d, vr, v1, a1h, p) == naive.law_dv(d, vr, v1, a1h, p)
    assert naive.law_new_sh_dv(d, vr, v1, a1h, p) == naive.law_new_sh(d, vr, v1, a1h, p)


def test_sign_conditions():
    # SH off when v1*vr < 0, DV off when d*vr >= 0
    assert naive.law_sh(0.0, 0.1, -0.01, 0.0, P) == CMIN
    assert naive.law_dv(0.001, 0.1, 0.0, 0.0, P) == CMIN
    assert naive.law_dv(0.0, 0.1, 0.0, 0.0, P) == CMIN
    # v1 = 0 with vr != 0 is on the SH branch but gives 0 -> clipped to cmin
    assert naive.law_sh(0.0, 0.1, 0.0, 0.0, P) == CMIN
    # saturation
    assert naive.law_sh(0.0, 1e-6, 0.1, 0.0, P) == CMAX
    assert naive.law_dv(-0.01, 1e-6, 0.0, 0.0, P) == CMAX


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_new_sh_region_borders(sign):
    alpha = P["alpha"]
    for i, threshold in enumerate(_T):
        # choose vr so that csky*|v1|/vr = 5000 N*s/m: alpha*5000 stays unclipped
        vr = sign * P["csky"] * threshold / 5000.0
        on = naive.law_new_sh(0.0, vr, sign * threshold, 0.0, P)
        assert on == pytest.approx(alpha[i] * P["csky"] * threshold / abs(vr), rel=1e-14)
        above = math.nextafter(threshold, math.inf)
        c_above = naive.law_new_sh(0.0, vr, sign * above, 0.0, P)
        assert c_above == pytest.approx(alpha[i + 1] * P["csky"] * above / abs(vr), rel=1e-14)
    # |v1| == T1 -> alpha1 == 1 -> identical to plain SH
    vr = sign * 0.0375
    assert naive.law_new_sh(0.0, vr, sign * _T[0], 0.0, P) == naive.law_sh(0.0, vr, sign * _T[0], 0.0, P)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_new_dv_region_borders(sign):
    beta = P["beta"]
    vr = sign * 0.1
    d = -sign * 10000.0 * 0.1 / P["ks"]  # ks*|d|/|vr| = 10000 N*s/m
    base = -P["ks"] * d / vr
    for i, threshold in enumerate(_L):
        for v1 in (threshold, -threshold):
            assert naive.law_new_dv(d, vr, v1, 0.0, P) == pytest.approx(beta[i] * base, rel=1e-14)
            above = math.copysign(math.nextafter(threshold, math.inf), v1)
            assert naive.law_new_dv(d, vr, above, 0.0, P) == pytest.approx(beta[i + 1] * base,
                                                                          rel=1e-14)
    assert naive.law_new_dv(d, vr, 1.0, 0.0, P) == pytest.approx(beta[-1] * base, rel=1e-14)


# ---------------------------------------------------------------------------
# simulate_naive: plumbing
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("law", list(naive.LAWS))
@pytest.mark.parametrize("evaluation,period", [("stage", 1), ("sampled", 1), ("sampled", 5)])
def test_short_runs_are_sane(law, evaluation, period):
    r = naive.simulate_naive(law, 6.6, duration_s=0.5, evaluation=evaluation,
                             controller_period_steps=period)
    assert set(r) == {"rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
                      "transmissibility", "energy_j", "share_cmin", "share_cmax",
                      "final_state"}
    assert len(r["final_state"]) == 4
    assert r["energy_j"] >= 0.0
    assert 0.0 <= r["share_cmin"] <= 1.0 and 0.0 <= r["share_cmax"] <= 1.0
    assert r["share_cmin"] + r["share_cmax"] <= 1.0
    assert all(math.isfinite(v) for v in r["final_state"])
    if law == "passive":
        assert r["share_cmin"] == 0.0 and r["share_cmax"] == 0.0


def test_sampled_period_one_differs_from_stage_for_semi_active():
    stage = naive.simulate_naive("sh", 1.5, duration_s=0.5)
    sampled = naive.simulate_naive("sh", 1.5, duration_s=0.5, evaluation="sampled")
    assert stage["final_state"] != sampled["final_state"]
    # passive does not depend on the evaluation mode at all
    a = naive.simulate_naive("passive", 1.5, duration_s=0.5)
    b = naive.simulate_naive("passive", 1.5, duration_s=0.5, evaluation="sampled",
                             controller_period_steps=7)
    assert a == b


def test_invalid_arguments():
    with pytest.raises(ValueError):
        naive.simulate_naive("gh", 1.0, duration_s=0.1)
    with pytest.raises(ValueError):
        naive.simulate_naive("sh", 1.0, duration_s=0.1, evaluation="exact")
    with pytest.raises(ValueError):
        naive.simulate_naive("sh", 0.0, duration_s=0.1)
    with pytest.raises(ValueError):
        naive.simulate_naive("sh", 1.0, duration_s=0.1, settle_s=0.1)
