"""Batched fixed-step RK4 kernel for the lateral quarter vehicle.

Plain arrays and scalars only; no Python objects, no exceptions, no allocation per step.
Each scenario writes a row of accumulated sums (``OUT_*`` columns) and its final state;
failures are reported through the ``OUT_STATUS`` column (``STATUS_*`` codes).

State per scenario: ``y1, ẏ1, y2, ẏ2`` (RK4-integrated), the damper energy ``E`` (a fifth
RK4 state, ``Ė = c·vr²``), the held carbody acceleration ``a1h`` used by the laws, and the
held coefficient ``c_hold`` of ``sampled`` evaluation.
"""

from __future__ import annotations

import math
import types

import numba
import numpy as np

from ..control._dispatch import USES_ACCELERATION, evaluate_lanes
from .._jit import jit, parallel_jit, prange

# -- status codes ------------------------------------------------------------------------
STATUS_OK = 0
STATUS_DIVERGED = 1  #: a state became NaN/Inf or exceeded DIVERGENCE_BOUND

DIVERGENCE_BOUND = 1.0e6  #: |y| [m] or |ẏ| [m/s] above which a scenario counts as diverged

# -- excitation kinds ----------------------------------------------------------------------
EXC_SINE = 0  #: yw = A·sin(2π f t); params (A, f, -, -)
EXC_CHIRP = 1  #: yw = A·sin(2π (f0 t + (f1 − f0) t² / (2 T))); params (A, f0, f1, T)
EXC_SAMPLED = 2  #: yw from a row of samples at dt/2 spacing; params unused

#: Steps between exact re-evaluations of sin/cos in the rotation recurrence of the sine.
SINE_RESYNC_STEPS = 1024

# -- output columns ------------------------------------------------------------------------
OUT_SUM_Y1_SQ = 0
OUT_SUM_V1_SQ = 1
OUT_SUM_A1_SQ = 2
OUT_SUM_AW_SQ = 3
OUT_SUM_YW_SQ = 4
OUT_ENERGY = 5
OUT_N_CMIN = 6
OUT_N_CMAX = 7
OUT_MAX_Y1 = 8
OUT_MAX_V1 = 9
OUT_MAX_A1 = 10
OUT_SUM_D_SQ = 11
OUT_MAX_D = 12
OUT_SUM_F_SQ = 13
OUT_N_SAMPLES = 14
OUT_STATUS = 15
OUT_FAIL_STEP = 16
N_OUT = 17

# -- state columns -------------------------------------------------------------------------
S_Y1, S_V1, S_Y2, S_V2, S_A1, S_E, S_CHOLD = range(7)
N_STATE = 7

# -- history columns -----------------------------------------------------------------------
#: Scenarios advanced in lock-step by one block (same controller, different input cases).
LANES = 8

HISTORY_SIGNALS = ("time_s", "y1_m", "v1_m_s", "a1_m_s2", "y2_m", "v2_m_s", "yw_m", "c_n_s_m")
N_HIST = len(HISTORY_SIGNALS)


@jit
def _chirp(amp, f0, f1, t_chirp, t):
    """``yw`` of the linear chirp at time ``t``."""
    rate = (f1 - f0) / t_chirp
    return amp * math.sin(2.0 * math.pi * (f0 * t + 0.5 * rate * t * t))


@jit
def _chirp_acceleration(amp, f0, f1, t_chirp, t):
    """``ÿw`` of the linear chirp at time ``t``."""
    rate = (f1 - f0) / t_chirp
    phase = 2.0 * math.pi * (f0 * t + 0.5 * rate * t * t)
    dphase = 2.0 * math.pi * (f0 + rate * t)
    return amp * (2.0 * math.pi * rate * math.cos(phase) - dphase * dphase * math.sin(phase))


# Scratch layout of a block: one flat array, row r of lane l at z[r·LANES + l]. One base
# pointer with constant offsets lets the compiler prove the rows never alias, so the lane
# loops vectorise (separate arrays or 2-D views would need run-time alias checks).
Z_Y1 = 0 * LANES
Z_V1 = 1 * LANES
Z_Y2 = 2 * LANES
Z_V2 = 3 * LANES
Z_EN = 4 * LANES
Z_A1H = 5 * LANES
Z_C_HOLD = 6 * LANES
Z_SY1 = 7 * LANES
Z_SV1 = 8 * LANES
Z_SY2 = 9 * LANES
Z_SV2 = 10 * LANES
Z_DV1 = 11 * LANES
Z_DV2 = 12 * LANES
Z_DE = 13 * LANES
Z_BY1 = 14 * LANES
Z_BV1 = 15 * LANES
Z_BY2 = 16 * LANES
Z_BV2 = 17 * LANES
Z_BE = 18 * LANES
Z_DD = 19 * LANES
Z_VR = 20 * LANES
Z_C = 21 * LANES
Z_YW0 = 22 * LANES
Z_YWM = 23 * LANES
Z_YWE = 24 * LANES
Z_S = 25 * LANES
Z_CO = 26 * LANES
Z_ROT_C = 27 * LANES
Z_ROT_S = 28 * LANES
Z_OMEGA = 29 * LANES
Z_AMP = 30 * LANES
Z_AW = 31 * LANES
Z_C_END = 32 * LANES
Z_ENERGY_K0 = 33 * LANES
Z_FAIL = 34 * LANES
Z_ACC = 35 * LANES  #: 14 rows of accumulated sums (OUT_ columns 0..13)
N_Z = 49 * LANES


@jit(inline="always")
def _derivatives(ks, kp, inv_mc, inv_mb, z, y1, v1, y2, v2, yw, c, dv1, dv2, de):
    """Right-hand side at a stage (rows of ``z`` given by offsets): ``dv1 = −F/mc``,
    ``dv2 = (F − kp(y2 − yw))/mb``, ``de = c·vr²`` with ``F = ks·d + c·vr``."""
    for l in range(LANES):
        vr = z[v1 + l] - z[v2 + l]
        f = ks * (z[y1 + l] - z[y2 + l]) + z[c + l] * vr
        z[dv1 + l] = -f * inv_mc
        z[dv2 + l] = (f - kp * (z[y2 + l] - z[yw + l])) * inv_mb
        z[de + l] = z[c + l] * vr * vr


@jit(inline="always")
def _relative(z, y1, v1, y2, v2):
    """Rows Z_DD, Z_VR = relative displacement and velocity of the given state rows."""
    for l in range(LANES):
        z[Z_DD + l] = z[y1 + l] - z[y2 + l]
        z[Z_VR + l] = z[v1 + l] - z[v2 + l]


@jit
def run_block(law_id, p, mc, mb, ks, kp, kind, exc, inputs, rows, dt, k_offset, n_steps, k0,
              ctrl_steps, sampled, state, hist_every, hist, out):
    """Integrate ``LANES`` scenarios of one controller for ``n_steps`` RK4 steps.

    All arrays have ``LANES`` rows: ``exc`` (amplitude, f0, f1, T) per lane, ``rows`` the
    row of ``inputs`` a sampled lane reads, ``state`` (``S_*`` columns, updated in place),
    ``hist`` (``n_hist, N_HIST`` per lane) and ``out`` (``OUT_*`` columns). Steps are
    numbered globally from ``k_offset`` (``t_k = k·dt``), so chunked runs repeat the
    arithmetic of one run; samples after chunk-local step ``k0`` enter the sums.
    """
    W = LANES
    z = np.zeros(N_Z)
    acc = np.zeros(14 * W)  # OUT_ columns 0..13 accumulated per lane

    half = 0.5 * dt
    sixth = dt / 6.0
    inv_mc = 1.0 / mc
    inv_mb = 1.0 / mb
    inv_half_sq = 1.0 / (half * half)
    cmin = p[0]
    cmax = p[1]
    uses_accel = False
    for u in USES_ACCELERATION:
        if law_id == u:
            uses_accel = True
    for l in range(W):
        z[Z_Y1 + l] = state[l, S_Y1]
        z[Z_V1 + l] = state[l, S_V1]
        z[Z_Y2 + l] = state[l, S_Y2]
        z[Z_V2 + l] = state[l, S_V2]
        z[Z_A1H + l] = state[l, S_A1]
        z[Z_EN + l] = state[l, S_E]
        z[Z_C_HOLD + l] = state[l, S_CHOLD]
        z[Z_AMP + l] = exc[l, 0]
        z[Z_OMEGA + l] = 2.0 * math.pi * exc[l, 1]
        z[Z_ROT_C + l] = math.cos(z[Z_OMEGA + l] * half)
        z[Z_ROT_S + l] = math.sin(z[Z_OMEGA + l] * half)
        z[Z_ENERGY_K0 + l] = z[Z_EN + l]
    n_hist = hist.shape[1]
    n_in = inputs.shape[1]
    have_c_end = False  # c_end holds the law at the current state and held acceleration
    n_samples = 0.0
    n_ok = W

    for k in range(n_steps):
        kg = k_offset + k
        t = kg * dt
        # -- input at t, t + dt/2, t + dt
        if kind == EXC_SINE:
            if k % SINE_RESYNC_STEPS == 0:
                for l in range(W):
                    z[Z_S + l] = math.sin(z[Z_OMEGA + l] * t)
                    z[Z_CO + l] = math.cos(z[Z_OMEGA + l] * t)
            for l in range(W):
                sm = z[Z_S + l] * z[Z_ROT_C + l] + z[Z_CO + l] * z[Z_ROT_S + l]
                cm = z[Z_CO + l] * z[Z_ROT_C + l] - z[Z_S + l] * z[Z_ROT_S + l]
                se = sm * z[Z_ROT_C + l] + cm * z[Z_ROT_S + l]
                ce = cm * z[Z_ROT_C + l] - sm * z[Z_ROT_S + l]
                z[Z_YW0 + l] = z[Z_AMP + l] * z[Z_S + l]
                z[Z_YWM + l] = z[Z_AMP + l] * sm
                z[Z_YWE + l] = z[Z_AMP + l] * se
                z[Z_AW + l] = -z[Z_AMP + l] * z[Z_OMEGA + l] * z[Z_OMEGA + l] * se
                z[Z_S + l] = se
                z[Z_CO + l] = ce
        elif kind == EXC_CHIRP:
            for l in range(W):
                z[Z_YW0 + l] = _chirp(z[Z_AMP + l], exc[l, 1], exc[l, 2], exc[l, 3], t)
                z[Z_YWM + l] = _chirp(z[Z_AMP + l], exc[l, 1], exc[l, 2], exc[l, 3], t + half)
                z[Z_YWE + l] = _chirp(z[Z_AMP + l], exc[l, 1], exc[l, 2], exc[l, 3], t + dt)
                z[Z_AW + l] = _chirp_acceleration(z[Z_AMP + l], exc[l, 1], exc[l, 2], exc[l, 3], t + dt)
        else:
            j = 2 * k + 2
            for l in range(W):
                r = rows[l]
                z[Z_YW0 + l] = inputs[r, j - 2]
                z[Z_YWM + l] = inputs[r, j - 1]
                z[Z_YWE + l] = inputs[r, j]
                if j + 1 < n_in:
                    z[Z_AW + l] = (inputs[r, j + 1] - 2.0 * inputs[r, j] + inputs[r, j - 1]) * inv_half_sq
                else:
                    z[Z_AW + l] = (inputs[r, j] - 2.0 * inputs[r, j - 1] + inputs[r, j - 2]) * inv_half_sq

        if sampled:
            if kg % ctrl_steps == 0:
                _relative(z, Z_Y1, Z_V1, Z_Y2, Z_V2)
                evaluate_lanes(law_id, z, Z_DD, Z_VR, Z_V1, Z_A1H, p, Z_C_HOLD, W)
            for l in range(W):
                z[Z_C + l] = z[Z_C_HOLD + l]

        # -- stage 1 (the end-of-step law value is reused when it cannot depend on a1h)
        if not sampled:
            if have_c_end and not uses_accel:
                for l in range(W):
                    z[Z_C + l] = z[Z_C_END + l]
            else:
                _relative(z, Z_Y1, Z_V1, Z_Y2, Z_V2)
                evaluate_lanes(law_id, z, Z_DD, Z_VR, Z_V1, Z_A1H, p, Z_C, W)
        _derivatives(ks, kp, inv_mc, inv_mb, z, Z_Y1, Z_V1, Z_Y2, Z_V2, Z_YW0, Z_C, Z_DV1, Z_DV2, Z_DE)
        for l in range(W):
            z[Z_BY1 + l] = z[Z_V1 + l]
            z[Z_BV1 + l] = z[Z_DV1 + l]
            z[Z_BY2 + l] = z[Z_V2 + l]
            z[Z_BV2 + l] = z[Z_DV2 + l]
            z[Z_BE + l] = z[Z_DE + l]
            z[Z_SY1 + l] = z[Z_Y1 + l] + half * z[Z_V1 + l]
            z[Z_SV1 + l] = z[Z_V1 + l] + half * z[Z_DV1 + l]
            z[Z_SY2 + l] = z[Z_Y2 + l] + half * z[Z_V2 + l]
            z[Z_SV2 + l] = z[Z_V2 + l] + half * z[Z_DV2 + l]
        # -- stage 2
        if not sampled:
            _relative(z, Z_SY1, Z_SV1, Z_SY2, Z_SV2)
            evaluate_lanes(law_id, z, Z_DD, Z_VR, Z_SV1, Z_A1H, p, Z_C, W)
        _derivatives(ks, kp, inv_mc, inv_mb, z, Z_SY1, Z_SV1, Z_SY2, Z_SV2, Z_YWM, Z_C, Z_DV1, Z_DV2, Z_DE)
        for l in range(W):
            ty1 = z[Z_SV1 + l]
            ty2 = z[Z_SV2 + l]
            z[Z_BY1 + l] += 2.0 * ty1
            z[Z_BV1 + l] += 2.0 * z[Z_DV1 + l]
            z[Z_BY2 + l] += 2.0 * ty2
            z[Z_BV2 + l] += 2.0 * z[Z_DV2 + l]
            z[Z_BE + l] += 2.0 * z[Z_DE + l]
            z[Z_SY1 + l] = z[Z_Y1 + l] + half * ty1
            z[Z_SV1 + l] = z[Z_V1 + l] + half * z[Z_DV1 + l]
            z[Z_SY2 + l] = z[Z_Y2 + l] + half * ty2
            z[Z_SV2 + l] = z[Z_V2 + l] + half * z[Z_DV2 + l]
        # -- stage 3
        if not sampled:
            _relative(z, Z_SY1, Z_SV1, Z_SY2, Z_SV2)
            evaluate_lanes(law_id, z, Z_DD, Z_VR, Z_SV1, Z_A1H, p, Z_C, W)
        _derivatives(ks, kp, inv_mc, inv_mb, z, Z_SY1, Z_SV1, Z_SY2, Z_SV2, Z_YWM, Z_C, Z_DV1, Z_DV2, Z_DE)
        for l in range(W):
            ty1 = z[Z_SV1 + l]
            ty2 = z[Z_SV2 + l]
            z[Z_BY1 + l] += 2.0 * ty1
            z[Z_BV1 + l] += 2.0 * z[Z_DV1 + l]
            z[Z_BY2 + l] += 2.0 * ty2
            z[Z_BV2 + l] += 2.0 * z[Z_DV2 + l]
            z[Z_BE + l] += 2.0 * z[Z_DE + l]
            z[Z_SY1 + l] = z[Z_Y1 + l] + dt * ty1
            z[Z_SV1 + l] = z[Z_V1 + l] + dt * z[Z_DV1 + l]
            z[Z_SY2 + l] = z[Z_Y2 + l] + dt * ty2
            z[Z_SV2 + l] = z[Z_V2 + l] + dt * z[Z_DV2 + l]
        # -- stage 4
        if not sampled:
            _relative(z, Z_SY1, Z_SV1, Z_SY2, Z_SV2)
            evaluate_lanes(law_id, z, Z_DD, Z_VR, Z_SV1, Z_A1H, p, Z_C, W)
        _derivatives(ks, kp, inv_mc, inv_mb, z, Z_SY1, Z_SV1, Z_SY2, Z_SV2, Z_YWE, Z_C, Z_DV1, Z_DV2, Z_DE)
        for l in range(W):
            z[Z_Y1 + l] = z[Z_Y1 + l] + sixth * (z[Z_BY1 + l] + z[Z_SV1 + l])
            z[Z_V1 + l] = z[Z_V1 + l] + sixth * (z[Z_BV1 + l] + z[Z_DV1 + l])
            z[Z_Y2 + l] = z[Z_Y2 + l] + sixth * (z[Z_BY2 + l] + z[Z_SV2 + l])
            z[Z_V2 + l] = z[Z_V2 + l] + sixth * (z[Z_BV2 + l] + z[Z_DV2 + l])
            z[Z_EN + l] = z[Z_EN + l] + sixth * (z[Z_BE + l] + z[Z_DE + l])

        # -- end of step: the law at the new state, then the held acceleration
        _relative(z, Z_Y1, Z_V1, Z_Y2, Z_V2)
        if sampled:
            for l in range(W):
                z[Z_C_END + l] = z[Z_C_HOLD + l]
        else:
            evaluate_lanes(law_id, z, Z_DD, Z_VR, Z_V1, Z_A1H, p, Z_C_END, W)
            have_c_end = True
        bad = 0
        for l in range(W):
            z[Z_A1H + l] = -(ks * z[Z_DD + l] + z[Z_C_END + l] * z[Z_VR + l]) * inv_mc
            ok = (abs(z[Z_Y1 + l]) < DIVERGENCE_BOUND and abs(z[Z_V1 + l]) < DIVERGENCE_BOUND
                  and abs(z[Z_Y2 + l]) < DIVERGENCE_BOUND and abs(z[Z_V2 + l]) < DIVERGENCE_BOUND
                  and abs(z[Z_A1H + l]) < 1e12)
            bad += 0 if ok else 1
        if bad:
            n_ok = 0
            for l in range(W):
                ok = (abs(z[Z_Y1 + l]) < DIVERGENCE_BOUND and abs(z[Z_V1 + l]) < DIVERGENCE_BOUND
                      and abs(z[Z_Y2 + l]) < DIVERGENCE_BOUND and abs(z[Z_V2 + l]) < DIVERGENCE_BOUND
                      and abs(z[Z_A1H + l]) < 1e12)
                if not ok and z[Z_FAIL + l] == 0.0:
                    z[Z_FAIL + l] = kg + 1
                if z[Z_FAIL + l] == 0.0:
                    n_ok += 1
            if n_ok == 0:
                break

        if k + 1 == k0:
            for l in range(W):
                z[Z_ENERGY_K0 + l] = z[Z_EN + l]
        if k + 1 > k0:
            n_samples += 1.0
            for l in range(W):
                force = z[Z_C_END + l] * z[Z_VR + l]
                z[Z_ACC + OUT_SUM_Y1_SQ * W + l] += z[Z_Y1 + l] * z[Z_Y1 + l]
                z[Z_ACC + OUT_SUM_V1_SQ * W + l] += z[Z_V1 + l] * z[Z_V1 + l]
                z[Z_ACC + OUT_SUM_A1_SQ * W + l] += z[Z_A1H + l] * z[Z_A1H + l]
                z[Z_ACC + OUT_SUM_AW_SQ * W + l] += z[Z_AW + l] * z[Z_AW + l]
                z[Z_ACC + OUT_SUM_YW_SQ * W + l] += z[Z_YWE + l] * z[Z_YWE + l]
                z[Z_ACC + OUT_SUM_D_SQ * W + l] += z[Z_DD + l] * z[Z_DD + l]
                z[Z_ACC + OUT_SUM_F_SQ * W + l] += force * force
                z[Z_ACC + OUT_N_CMIN * W + l] += 1.0 if z[Z_C_END + l] == cmin else 0.0
                z[Z_ACC + OUT_N_CMAX * W + l] += 1.0 if z[Z_C_END + l] == cmax else 0.0
                z[Z_ACC + OUT_MAX_Y1 * W + l] = max(z[Z_ACC + OUT_MAX_Y1 * W + l], abs(z[Z_Y1 + l]))
                z[Z_ACC + OUT_MAX_V1 * W + l] = max(z[Z_ACC + OUT_MAX_V1 * W + l], abs(z[Z_V1 + l]))
                z[Z_ACC + OUT_MAX_A1 * W + l] = max(z[Z_ACC + OUT_MAX_A1 * W + l], abs(z[Z_A1H + l]))
                z[Z_ACC + OUT_MAX_D * W + l] = max(z[Z_ACC + OUT_MAX_D * W + l], abs(z[Z_DD + l]))
        if hist_every > 0 and (k + 1) % hist_every == 0:
            row = (k + 1) // hist_every - 1
            if row < n_hist:
                for l in range(W):
                    hist[l, row, 0] = t + dt
                    hist[l, row, 1] = z[Z_Y1 + l]
                    hist[l, row, 2] = z[Z_V1 + l]
                    hist[l, row, 3] = z[Z_A1H + l]
                    hist[l, row, 4] = z[Z_Y2 + l]
                    hist[l, row, 5] = z[Z_V2 + l]
                    hist[l, row, 6] = z[Z_YWE + l]
                    hist[l, row, 7] = z[Z_C_END + l]

    for l in range(W):
        for i in range(14):
            out[l, i] = z[Z_ACC + i * W + l]
        out[l, OUT_ENERGY] = z[Z_EN + l] - z[Z_ENERGY_K0 + l]
        out[l, OUT_N_SAMPLES] = n_samples
        out[l, OUT_STATUS] = STATUS_OK if z[Z_FAIL + l] == 0.0 else STATUS_DIVERGED
        out[l, OUT_FAIL_STEP] = z[Z_FAIL + l]
        state[l, S_Y1] = z[Z_Y1 + l]
        state[l, S_V1] = z[Z_V1 + l]
        state[l, S_Y2] = z[Z_Y2 + l]
        state[l, S_V2] = z[Z_V2 + l]
        state[l, S_A1] = z[Z_A1H + l]
        state[l, S_E] = z[Z_EN + l]
        state[l, S_CHOLD] = z[Z_C_HOLD + l]
    return 0


@parallel_jit
def run_batch(law_ids, law_params, model_params, exc_kind, exc_params, input_index, inputs,
              dt, k_offset, n_steps, k0, ctrl_steps, sampled, states, hist_every, hist, out,
              n_par):
    """Run every block of the batch. Block ``b`` covers scenario rows ``b·LANES`` to
    ``(b+1)·LANES``; blocks are dealt to ``n_par`` parallel workers by striding so that each
    worker gets a mix of laws and frequencies (load balance)."""
    n_blocks = law_ids.shape[0]
    for w in prange(n_par):
        for b in range(w, n_blocks, n_par):
            lo = b * LANES
            hi = lo + LANES
            run_block(law_ids[b], law_params[b], model_params[b, 0], model_params[b, 1],
                      model_params[b, 2], model_params[b, 3], exc_kind[b], exc_params[lo:hi],
                      inputs, input_index[lo:hi], dt, k_offset, n_steps, k0, ctrl_steps,
                      sampled, states[lo:hi], hist_every, hist[lo:hi], out[lo:hi])
    return 0


def _rebind(func, **replacements):
    """A copy of a (jitted) function's Python code with some globals replaced."""
    py = getattr(func, "py_func", func)
    glb = dict(py.__globals__)
    glb.update(replacements)
    return types.FunctionType(py.__code__, glb, py.__name__, py.__defaults__, py.__closure__)


def build_user_batch_kernel(user_kernel):
    """The batch kernel specialised for a user law (same source, the law swapped in).

    The user's coefficient is clipped to ``[p[0], p[1]] = [cmin, cmax]`` (NaN → cmin).
    """
    disabled = numba.config.DISABLE_JIT

    def user_evaluate(law_id, z, d, vr, v_body, a_body, p, c, n):
        # clip written out: calling the cached `clip` from this dynamic function would
        # store a cache entry that later processes cannot load
        for i in range(n):
            x = user_kernel(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
            x = x if x > p[0] else p[0]
            z[c + i] = x if x < p[1] else p[1]

    if disabled:
        block = _rebind(run_block, evaluate_lanes=user_evaluate, USES_ACCELERATION=(-1,))
        return _rebind(run_batch, run_block=block, prange=range)
    evaluate = numba.njit(nogil=True)(user_evaluate)
    # a user law may read the acceleration: never reuse the end-of-step value
    block = numba.njit(nogil=True, error_model="numpy")(
        _rebind(run_block, evaluate_lanes=evaluate, USES_ACCELERATION=(-1,)))
    return numba.njit(parallel=True, nogil=True, error_model="numpy")(
        _rebind(run_batch, run_block=block))
