"""The benchmark baselines agree with the naive oracle ``tests/naive.py``.

``benchmarks/baseline_numpy.py`` must reproduce the naive metrics to ~1e-9
relative for every law and both evaluation modes; ``benchmarks/baseline_scipy.py``
(adaptive RK45, a different scheme) must agree on the passive RMS acceleration
within 1e-3 relative.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import naive

_BENCH = str(Path(__file__).resolve().parents[1] / "benchmarks")
if _BENCH not in sys.path:
    sys.path.insert(0, _BENCH)

import baseline_numpy  # noqa: E402
import baseline_scipy  # noqa: E402

METRICS = ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
           "transmissibility", "energy_j", "share_cmin", "share_cmax")
LAWS = list(baseline_numpy.LAW_IDS)
FREQUENCIES = (0.8, 1.74, 6.6, 14.6)
FC, FCN = 1.74, 1.9


def _max_rel_diff(a, b) -> float:
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(a), np.abs(b))
    diff = np.abs(a - b)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(scale > 0.0, diff / scale, 0.0)
    return float(np.max(rel))


def test_law_ids_cover_naive_laws():
    assert set(baseline_numpy.LAW_IDS) == set(naive.LAWS)
    assert baseline_numpy.LAW_NAMES[baseline_numpy.LAW_IDS["new-sh-dv"]] == "new-sh-dv"


@pytest.mark.parametrize("evaluation,period,settle", [("stage", 1, 0.0), ("stage", 1, 0.5),
                                                     ("sampled", 1, 0.0), ("sampled", 4, 0.3)])
def test_numpy_batch_matches_naive(evaluation, period, settle):
    duration = 1.5
    names = [law for law in LAWS for _ in FREQUENCIES]
    freqs = [f for _ in LAWS for f in FREQUENCIES]
    batch = baseline_numpy.run_numpy_batch(
        baseline_numpy.law_ids_from_names(names), np.array(freqs), duration_s=duration,
        dt_s=1e-3, fc_hz=FC, fcn_hz=FCN, evaluation=evaluation,
        controller_period_steps=period, settle_s=settle)
    worst = 0.0
    for i, (law, f) in enumerate(zip(names, freqs)):
        ref = naive.simulate_naive(law, f, duration_s=duration, dt_s=1e-3, fc_hz=FC, fcn_hz=FCN,
                                   evaluation=evaluation, controller_period_steps=period,
                                   settle_s=settle)
        for key in METRICS:
            rel = _max_rel_diff(ref[key], batch[key][i])
            assert rel <= 1e-9, (law, f, key, ref[key], batch[key][i])
            worst = max(worst, rel)
        assert _max_rel_diff(ref["final_state"], batch["final_state"][i]) <= 1e-9
    # semi-active scenarios really switch (the comparison is not vacuous)
    semi = np.array([name != "passive" for name in names])
    assert np.all(batch["share_cmin"][semi] > 0.0)
    assert np.any(batch["share_cmax"][semi] > 0.0)


def test_numpy_batch_accepts_names_and_broadcasts():
    a = baseline_numpy.run_numpy_batch(["sh", "new-sh-dv"], 1.5, duration_s=0.3, dt_s=1e-3,
                                       fc_hz=FC, fcn_hz=FCN)
    b = baseline_numpy.run_numpy_batch([1, 6], [1.5, 1.5], duration_s=0.3, dt_s=1e-3,
                                       fc_hz=FC, fcn_hz=FCN)
    for key in METRICS:
        assert a[key].shape == (2,)
        np.testing.assert_array_equal(a[key], b[key])
    assert a["final_state"].shape == (2, 4)
    with pytest.raises(ValueError):
        baseline_numpy.run_numpy_batch(["gh"], 1.0, duration_s=0.1, dt_s=1e-3)
    with pytest.raises(ValueError):
        baseline_numpy.run_numpy_batch([7], 1.0, duration_s=0.1, dt_s=1e-3)


def test_scipy_passive_agrees_with_naive_rk4():
    r = baseline_scipy.run_scipy("passive", 1.5, duration_s=10.0, dt_s=1e-3)
    ref = naive.simulate_naive("passive", 1.5, duration_s=10.0, dt_s=1e-3)
    assert r["rms_acceleration_m_s2"] == pytest.approx(ref["rms_acceleration_m_s2"], rel=1e-3)
    assert r["transmissibility"] == pytest.approx(ref["transmissibility"], rel=1e-3)
    assert r["method"] == "RK45"
    assert r["wall_time_s"] > 0.0
    # max_step = dt binds: at least N steps of 6 evaluations each (Dormand-Prince, FSAL)
    assert r["nfev"] >= 6 * 10_000


def test_scipy_semi_active_and_lsoda():
    ref = naive.simulate_naive("sh", 1.5, duration_s=2.0)
    for method in ("RK45", "LSODA"):
        r = baseline_scipy.run_scipy("sh", 1.5, duration_s=2.0, method=method)
        assert r["rms_acceleration_m_s2"] == pytest.approx(ref["rms_acceleration_m_s2"], rel=1e-3)
        assert r["energy_j"] == pytest.approx(ref["energy_j"], rel=1e-3)
        assert r["nfev"] > 0
    with pytest.raises(ValueError):
        baseline_scipy.run_scipy("sh-dv", 1.5, duration_s=0.1)


def test_scipy_scaling_rule():
    assert baseline_scipy.scale_to_grid(2.0, 10.0, 1400.0) == pytest.approx(280.0)
    with pytest.raises(ValueError):
        baseline_scipy.scale_to_grid(1.0, 0.0, 10.0)
