"""The optimised engine against the unoptimised paths, law by law, to 1e-12 relative.

The engine advances blocks of scenarios in a vectorised lane loop, the sine input by a
rotation recurrence (re-synchronised every ``SINE_RESYNC_STEPS``), multiplies by ``1/m``
instead of dividing and reuses the end-of-step law value; none of that may move a
metric by more than 1e-12 relative. The oracles:

* ``tests/naive.py`` (independent of raildamp) for the seven laws of the paper;
* for the other four laws, a plain scalar RK4 loop written here with the arithmetic of
  ``naive.simulate_naive`` that calls the law's own Python code (``kernel.py_func``).

Short runs (2 s; 1 s in the pure-Python pass, ``NUMBA_DISABLE_JIT=1``) at frequencies
that exercise every branch of every law, in ``stage`` and ``sampled`` evaluation, with and
without a settling time. Then the engine properties
the speed work relies on: no recompilation when only values change, kernels loaded from
the on-disk cache by a new process, scratch memory independent of the number of steps,
chunked runs that repeat the arithmetic of one run exactly.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import naive
import raildamp as rd
from raildamp.control import get_law, pack_parameters
from raildamp.simulate import _kernel as K

import numba

#: Properties of the compiled kernels (overloads, disk cache, NRT allocations).
compiled_only = pytest.mark.skipif(numba.config.DISABLE_JIT, reason="needs compiled kernels")

FC, FCN = 1.74, 1.9
PARAMS = rd.ParameterSet().replace(fc_hz=FC, fcn_hz=FCN)
FREQUENCIES = (0.8, 1.74, 6.6, 14.6, 20.0)
DURATION = 1.0 if numba.config.DISABLE_JIT else 2.0  # pure Python: the same checks, shorter
DT = 1e-3
METRICS = ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
           "transmissibility", "energy_j", "share_cmin", "share_cmax")
TOLERANCE = 1e-12
OTHER_LAWS = ("gh", "sh-gh", "add", "sh-add")
MODES = [("stage", None, 0.0), ("stage", None, 0.5), ("sampled", None, 0.0),
         ("sampled", 4e-3, 0.3)]


def _rel(a, b) -> float:
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(a), np.abs(b))
    with np.errstate(invalid="ignore", divide="ignore"):
        return float(np.max(np.where(scale > 0, np.abs(a - b) / scale, 0.0)))


def _engine(laws, evaluation, period, settle):
    return rd.simulate(list(laws), rd.SteppedSine(FREQUENCIES), params=PARAMS,
                       duration=DURATION, dt=DT, evaluation=evaluation,
                       controller_period=period, settle=settle)


def _python(kernel):
    """A compiled law's Python code (the function itself under ``NUMBA_DISABLE_JIT=1``)."""
    return getattr(kernel, "py_func", kernel)


def _state_rel(a, b) -> float:
    """Final states: positions relative to the larger position, velocities to the larger
    velocity (a component passing through zero has no meaningful relative error)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    worst = 0.0
    for idx in ((0, 2), (1, 3)):
        scale = np.max(np.abs(a[list(idx)]))
        worst = max(worst, float(np.max(np.abs(a[list(idx)] - b[list(idx)]))) / scale)
    return worst


def _compare(ref, got, settle):
    """Worst relative difference of the metrics and the final state. With a settling
    time the engine's energy is over the window, naive.py's over the whole run."""
    worst = {}
    for key in METRICS:
        if key == "energy_j" and settle > 0:
            continue
        worst[key] = _rel(ref[key], got[key])
    worst["final_state"] = _state_rel(ref["final_state"], got["final_state"])
    return worst


def _engine_metrics(result, i, j):
    out = {key: getattr(result, key)[i, j] for key in METRICS}
    out["final_state"] = result.final_state[i, j, :4]
    return out


def scalar_reference(law_kernel, p, frequency_hz, *, duration_s, dt_s=DT, amplitude_m=0.005,
                     evaluation="stage", controller_period_steps=1, settle_s=0.0,
                     vehicle=PARAMS.vehicle):
    """One scenario in plain Python: ``naive.simulate_naive`` with the law given as a
    scalar function ``c = law_kernel(d, vr, v1, a1h, p)`` of a packed vector ``p``."""
    mc, mb = vehicle.carbody_mass, vehicle.bogie_mass
    ks, kp = vehicle.secondary_stiffness, vehicle.primary_stiffness
    cmin, cmax = p[0], p[1]
    n_steps = round(duration_s / dt_s)
    k0 = round(settle_s / dt_s)
    omega = 2.0 * math.pi * frequency_hz
    half = 0.5 * dt_s
    sixth = dt_s / 6.0
    sampled = evaluation == "sampled"

    def rhs(t, y1, v1, y2, v2, c):
        d = y1 - y2
        vr = v1 - v2
        force = ks * d + c * vr
        yw = amplitude_m * math.sin(omega * t)
        return v1, -force / mc, v2, (force - kp * (y2 - yw)) / mb, c * vr * vr

    y1 = v1 = y2 = v2 = energy = a1h = c_hold = 0.0
    sums = [0.0, 0.0, 0.0, 0.0]
    n_cmin = n_cmax = 0
    for k in range(n_steps):
        t = k * dt_s
        if sampled and k % controller_period_steps == 0:
            c_hold = law_kernel(y1 - y2, v1 - v2, v1, a1h, p)
        c = c_hold if sampled else law_kernel(y1 - y2, v1 - v2, v1, a1h, p)
        k1 = rhs(t, y1, v1, y2, v2, c)
        s = (y1 + half * k1[0], v1 + half * k1[1], y2 + half * k1[2], v2 + half * k1[3])
        c = c_hold if sampled else law_kernel(s[0] - s[2], s[1] - s[3], s[1], a1h, p)
        k2 = rhs(t + half, *s, c)
        s = (y1 + half * k2[0], v1 + half * k2[1], y2 + half * k2[2], v2 + half * k2[3])
        c = c_hold if sampled else law_kernel(s[0] - s[2], s[1] - s[3], s[1], a1h, p)
        k3 = rhs(t + half, *s, c)
        s = (y1 + dt_s * k3[0], v1 + dt_s * k3[1], y2 + dt_s * k3[2], v2 + dt_s * k3[3])
        c = c_hold if sampled else law_kernel(s[0] - s[2], s[1] - s[3], s[1], a1h, p)
        k4 = rhs(t + dt_s, *s, c)
        y1, v1, y2, v2, energy = (
            x + sixth * (a + 2.0 * b + 2.0 * cc + e)
            for x, a, b, cc, e in zip((y1, v1, y2, v2, energy), k1, k2, k3, k4))
        d = y1 - y2
        vr = v1 - v2
        c_end = c_hold if sampled else law_kernel(d, vr, v1, a1h, p)
        a1h = -(ks * d + c_end * vr) / mc
        if k + 1 > k0:
            aw = -amplitude_m * omega * omega * math.sin(omega * (k + 1) * dt_s)
            for i, x in enumerate((y1, v1, a1h, aw)):
                sums[i] += x * x
            n_cmin += c_end == cmin
            n_cmax += c_end == cmax
    n = n_steps - k0
    rms = [math.sqrt(x / n) for x in sums]
    return {"rms_displacement_m": rms[0], "rms_velocity_m_s": rms[1],
            "rms_acceleration_m_s2": rms[2], "transmissibility": rms[2] / rms[3],
            "energy_j": energy, "share_cmin": n_cmin / n, "share_cmax": n_cmax / n,
            "final_state": (y1, v1, y2, v2)}


@pytest.mark.parametrize("evaluation,period,settle", MODES)
def test_paper_laws_match_the_naive_oracle(evaluation, period, settle):
    laws = list(naive.LAWS)
    steps = 1 if period is None else round(period / DT)
    result = _engine(laws, evaluation, period, settle)
    worst = 0.0
    for i, law in enumerate(laws):
        for j, f in enumerate(FREQUENCIES):
            ref = naive.simulate_naive(law, f, duration_s=DURATION, dt_s=DT, fc_hz=FC,
                                       fcn_hz=FCN, evaluation=evaluation,
                                       controller_period_steps=steps, settle_s=settle)
            got = _engine_metrics(result, i, j)
            for key, rel in _compare(ref, got, settle).items():
                assert rel <= TOLERANCE, (law, f, key, ref[key], got[key], rel)
                worst = max(worst, rel)
    assert worst > 0.0  # the engine is not the oracle's arithmetic by accident


@pytest.mark.parametrize("evaluation,period,settle", MODES[:3])
def test_other_laws_match_a_scalar_loop_over_their_python_code(evaluation, period, settle):
    steps = 1 if period is None else round(period / DT)
    result = _engine(OTHER_LAWS, evaluation, period, settle)
    for i, name in enumerate(OTHER_LAWS):
        law = get_law(name)
        p = pack_parameters(law, PARAMS)
        for j, f in enumerate(FREQUENCIES):
            with np.errstate(divide="ignore", invalid="ignore"):  # c at vr = 0 is masked
                ref = scalar_reference(_python(law.kernel), p, f, duration_s=DURATION,
                                       evaluation=evaluation, controller_period_steps=steps,
                                       settle_s=settle)
            got = _engine_metrics(result, i, j)
            for key, rel in _compare(ref, got, settle).items():
                assert rel <= TOLERANCE, (name, f, key, ref[key], got[key], rel)
        semi = result.share_cmin[i] + result.share_cmax[i]
        assert np.all(semi > 0.0), name  # the law really switches in these runs


def test_the_scalar_loop_is_the_naive_oracle():
    # the reference used for the other four laws reproduces naive.py on the paper's laws
    for name in ("sh", "new-sh-dv"):
        law = get_law(name)
        p = pack_parameters(law, PARAMS)
        ref = naive.simulate_naive(name, 6.6, duration_s=1.0, fc_hz=FC, fcn_hz=FCN)
        with np.errstate(divide="ignore", invalid="ignore"):
            mine = scalar_reference(_python(law.kernel), p, 6.6, duration_s=1.0)
        for key, rel in _compare(ref, mine, 0.0).items():
            assert rel <= 1e-14, (name, key)


def test_long_run_stays_within_tolerance_of_the_oracle():
    # 20 s: the rotation recurrence is re-synchronised 19 times; high frequency, where
    # the phase advances fastest, and the law with the most branches
    r = rd.simulate("new-sh-dv", rd.SteppedSine([14.6]), params=PARAMS, duration=20.0)
    ref = naive.simulate_naive("new-sh-dv", 14.6, duration_s=20.0, fc_hz=FC, fcn_hz=FCN)
    got = _engine_metrics(r, 0, 0)
    for key, rel in _compare(ref, got, 0.0).items():
        assert rel <= TOLERANCE, (key, rel)


def test_long_schedules_match_the_oracle():
    # 6 and 7 regions: more than the few-region variant of the kernels covers
    alpha, t_alpha = (1.0, 2.0, 3.0, 5.0, 6.0, 8.0), (0.005, 0.01, 0.02, 0.05, 0.1)
    beta, t_beta = (1.0, 1.1, 1.25, 1.4, 1.5, 1.75, 2.0), (0.004, 0.008, 0.015, 0.025, 0.05, 0.1)
    params = PARAMS.replace(alpha=alpha, alpha_thresholds_m_s=t_alpha, beta=beta,
                            beta_thresholds_m_s=t_beta)
    over = {"alpha": alpha, "alpha_thresholds": t_alpha, "beta": beta, "beta_thresholds": t_beta}
    r = rd.simulate(["new-sh", "new-dv", "new-sh-dv"], rd.SteppedSine([0.8, 6.6, 14.6]),
                    params=params, duration=DURATION)
    for i, law in enumerate(r.laws):
        for j, f in enumerate((0.8, 6.6, 14.6)):
            ref = naive.simulate_naive(law, f, duration_s=DURATION, fc_hz=FC, fcn_hz=FCN,
                                       params=over)
            for key, rel in _compare(ref, _engine_metrics(r, i, j), 0.0).items():
                assert rel <= TOLERANCE, (law, f, key, rel)


@pytest.mark.parametrize("law", ["new-sh", "new-dv", "new-sh-dv"])
@compiled_only
def test_few_region_kernels_equal_the_general_ones(law):
    # the same block through the 5-region and the 8-region variants: identical bits
    law_id = get_law(law).law_id
    p = pack_parameters(get_law(law), PARAMS)
    v = PARAMS.vehicle
    outs = []
    for regions in (5, 8):
        exc = np.zeros((K.LANES, 4))
        exc[:, 0] = 0.005
        exc[:, 1] = np.linspace(0.5, 20.0, K.LANES)
        state = np.zeros((K.LANES, K.N_STATE))
        out = np.zeros((K.LANES, K.N_OUT + K.N_EXTRA))
        K.block_kernel(law_id, K.LANES, regions)(
            p, v.carbody_mass, v.bogie_mass, v.secondary_stiffness, v.primary_stiffness,
            K.EXC_SINE, exc, np.zeros((1, 1)), np.zeros(K.LANES, dtype=np.int64), DT, 0, 2000,
            0, 1, False, state, 0, np.zeros((K.LANES, 0, K.N_HIST)), out, K.LANES)
        outs.append((out, state))
    np.testing.assert_array_equal(outs[0][0], outs[1][0])
    np.testing.assert_array_equal(outs[0][1], outs[1][1])
    assert K.block_kernel(law_id, K.LANES, 5) is not K.block_kernel(law_id, K.LANES, 8)


# -- engine properties ---------------------------------------------------------------------

@compiled_only
def test_changing_values_does_not_recompile():
    law_id = get_law("new-sh-dv").law_id
    kernel = K.block_kernel(law_id)  # stage evaluation of a sine
    generic = K.block_kernel(law_id, generic=True)  # the rest (here: sampled, history)
    rd.simulate("new-sh-dv", rd.SteppedSine([1.0, 2.0]), params=PARAMS, duration=0.05)
    rd.simulate("new-sh-dv", rd.SteppedSine([1.0, 2.0]), params=PARAMS, duration=0.05,
                evaluation="sampled")
    before = len(kernel.overloads), len(generic.overloads)
    variants = [PARAMS.replace(csky=4e4, fcn_hz=2.3, alpha=(1.0, 2.0, 4.0),
                               alpha_thresholds_m_s=(0.01, 0.05)),
                PARAMS.replace(carbody_mass=8000.0, cmax=3e4)]
    for p in variants:
        rd.simulate("new-sh-dv", rd.SteppedSine([1.5, 3.0, 9.0]), params=p, duration=0.1,
                    dt=5e-4, settle=0.02)
        rd.simulate("new-sh-dv", rd.SteppedSine([1.5]), params=p, duration=0.1,
                    evaluation="sampled", controller_period=2e-3, history_every=5)
    assert (len(kernel.overloads), len(generic.overloads)) == before == (1, 1)


@pytest.mark.slow  # a subprocess
@compiled_only
def test_kernels_are_loaded_from_the_disk_cache_by_a_new_process():
    code = textwrap.dedent("""
        import raildamp as rd
        from raildamp.simulate import _kernel as K
        rd.simulate("sh", rd.SteppedSine([1.0, 2.0]), duration=0.01)
        k = K.block_kernel(1)
        print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))
    """)
    env = {**os.environ, "NUMBA_DISABLE_JIT": "0"}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, check=True, timeout=300) for _ in range(2)]
    hits, misses = map(int, runs[1].stdout.split())
    assert (hits, misses) == (1, 0), runs[1].stdout + runs[1].stderr


@pytest.mark.slow  # a subprocess
@compiled_only
def test_scratch_memory_does_not_grow_with_the_number_of_steps():
    # NRT allocation counts (NUMBA_NRT_STATS must be set before numba starts)
    code = textwrap.dedent("""
        import numpy as np
        import raildamp as rd
        from numba.core.runtime import rtsys

        def allocations(duration):
            exc = rd.SteppedSine(np.linspace(1.0, 10.0, 12))
            rd.simulate(["sh", "dv"], exc, duration=duration)  # compile or load
            before = rtsys.get_allocation_stats()
            rd.simulate(["sh", "dv"], exc, duration=duration)
            after = rtsys.get_allocation_stats()
            return after.alloc - before.alloc, after.free - before.free

        print(*allocations(0.05), *allocations(2.0))
    """)
    env = {**os.environ, "NUMBA_NRT_STATS": "1"}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True, timeout=300)
    a_short, f_short, a_long, f_long = map(int, run.stdout.split())
    assert a_short == a_long  # a scratch array per block, whatever the run length
    assert a_short == f_short and a_long == f_long  # all freed


def test_chunked_run_repeats_the_arithmetic_of_one_run():
    # the chunk boundary is not on the re-synchronisation grid of the rotation recurrence
    exc = rd.SteppedSine([0.9, 6.6, 14.6])
    whole = rd.simulate(["sh", "new-sh-dv"], exc, params=PARAMS, duration=2.0)
    first = rd.simulate(["sh", "new-sh-dv"], exc, params=PARAMS, duration=0.777)
    second = rd.simulate(["sh", "new-sh-dv"], exc, params=PARAMS, duration=1.223,
                         continue_from=first)
    np.testing.assert_array_equal(second.final_state, whole.final_state)


def test_a_lone_scenario_equals_its_lane_in_a_batch():
    # one case runs the one-lane kernel; a batch runs the vectorised one
    batch = rd.simulate(["new-sh-dv"], rd.SteppedSine([1.0, 14.6, 3.0]), params=PARAMS,
                        duration=1.0)
    alone = rd.simulate(["new-sh-dv"], rd.SteppedSine([14.6]), params=PARAMS, duration=1.0)
    np.testing.assert_array_equal(alone.raw[0, 0], batch.raw[0, 1])
