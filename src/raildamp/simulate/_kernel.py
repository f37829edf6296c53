"""Batched fixed-step RK4 kernel for the lateral quarter vehicle.

Plain arrays and scalars only; no Python objects, no exceptions, no allocation per step.
Each scenario writes a row of accumulated sums (``OUT_*`` columns) and its final state;
failures are reported through the ``OUT_STATUS`` column (``STATUS_*`` codes).

State per scenario: ``y1, ẏ1, y2, ẏ2`` (RK4-integrated), the damper energy ``E`` (a fifth
RK4 state, ``Ė = c·vr²``), the held carbody acceleration ``a1h`` used by the laws, and the
held coefficient ``c_hold`` of ``sampled`` evaluation.

How it is fast
--------------
A *block* advances ``LANES`` scenarios of one controller in lock-step. One RK4 step of a
block is one loop over its lanes whose body is the whole step (:func:`_lane_step_template`):
the input (the sine advanced by an exact rotation, not a ``sin`` per stage), the four
stages with the law at each, the end-of-step law and held acceleration, the divergence
check and the metric sums. The body has no calls and no branches that depend on the lane
(the laws are written as selects), so LLVM vectorises the lane loop (8 doubles per AVX-512
register). The block's scratch is one flat array with row ``r`` of lane ``l`` at
``z[r·W + l]``: one base pointer and constant offsets let the compiler prove that rows
never alias; a built-in law reads its parameters from a tuple (:func:`_packed_tuple`), so
no other memory is touched in the loop.

The law is bound at compile time: one 8-lane block kernel per law, made from the same
source by rebinding its globals (:func:`block_kernel`), compiled on first use only and
cached on disk (a 1-lane block, not vectorised, runs every law from the id in its row).
The pieces of a step that do not depend on the law are separate functions compiled once
(``forceinline``: LLVM inlines them, numba's front end types them once), which keeps the
per-law compile short. Law-specific shortcuts, all giving the law's own values:
the end-of-step value is reused at the next step's start when the law does not read the
held acceleration; a selector law (SH–DV, new SH–DV) has its two parts evaluated once per
state and selected with the acceleration before and after the step; region laws whose
schedules have at most 5 regions run a variant that searches 5 slots, not 8. A block
whose lanes all repeat one scenario (a lone case, padded) runs a one-lane kernel.

The blocks of a batch are run by ``numba.get_num_threads()`` threads (the kernels release
the GIL), each taking the next block, the most expensive first; a prange kernel would
have to compile every law's kernel at once.

The arithmetic differs from ``tests/naive.py`` by rounding only (products by ``1/m``
instead of divisions, the velocity updates and RK4 sums associated to keep the
dependency chain short, the sine by rotation): metrics agree to ~1e-13
(``tests/test_engine_equivalence.py``).
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np
from numba import types as nbtypes
from numba.core import cgutils
from numba.extending import intrinsic

from ..control._layout import FEW_REGIONS, N_PACKED, region_count_slots
from ..control.base import law_by_id
from ..control.dispatch import law_of_row
from ..excitation.base import EXC_CHIRP, EXC_SAMPLED, EXC_SINE
from .._jit import jit, rebind as _rebind
from .._jit_cache import describe_kernel
from .batch import KernelBatch
# the status codes and the output columns are declared in .columns (one layout for both
# kernels); the block kernel writes the base columns and the extra sums below, which the
# batch maps into the layout (block_columns)
from .columns import (
    N_OUT, OUT_ENERGY, OUT_FAIL_STEP, OUT_MAX_A1, OUT_MAX_D, OUT_MAX_V1, OUT_MAX_Y1,
    OUT_N_CMAX, OUT_N_CMIN, OUT_N_SAMPLES, OUT_STATUS, OUT_SUM_A1_SQ, OUT_SUM_AW_SQ,
    OUT_SUM_D_SQ, OUT_SUM_F_SQ, OUT_SUM_V1_SQ, OUT_SUM_Y1_SQ, OUT_SUM_YW_SQ, STATUS_DIVERGED,
    STATUS_OK, history_signal_names,
)

#: A scenario diverged when |y| [m] or |ẏ| [m/s] exceeds ``max(DIVERGENCE_BOUND,
#: DIVERGENCE_PER_INPUT·A)`` or |ÿ| [m/s²] exceeds ``max(ACCELERATION_BOUND,
#: ACCELERATION_PER_INPUT·A)``, with ``A`` the largest input amplitude [m] of its block: the
#: bounds scale with the input, as the response of a linear vehicle does (5 mm: the fixed
#: values).
DIVERGENCE_BOUND = 1.0e6
ACCELERATION_BOUND = 1.0e12
DIVERGENCE_PER_INPUT = 2.0e8  #: [1/s or 1]: 1e6 at the paper's 5 mm
ACCELERATION_PER_INPUT = 2.0e14

# the excitation kind codes (EXC_SINE, EXC_CHIRP, EXC_SAMPLED) are those of excitation.base

#: Steps between exact evaluations of sin/cos in the rotation recurrence of the sine
#: (counted from step 0 of the run, so a chunked run repeats the arithmetic of one run).
SINE_RESYNC_STEPS = 1024

N_ACC = 14  #: base columns 0..13 are accumulated per step
#: After them, the block's own sums of the quarter model's other outputs (columns
#: ``N_OUT + X_*`` of a block's output), so that its results fill the whole layout.
X_SUM_Y2_SQ, X_MAX_Y2, X_SUM_V2_SQ, X_MAX_V2, X_MAX_YW = range(5)
N_EXTRA = 5

# -- state columns -------------------------------------------------------------------------
S_Y1, S_V1, S_Y2, S_V2, S_A1, S_E, S_CHOLD = range(7)
N_STATE = 7

#: Scenarios advanced in lock-step by one block (same controller, different input cases).
LANES = 8

#: The quarter model's outputs, then its one ideal damper's (columns.history_signal_names).
HISTORY_SIGNALS = history_signal_names(("y1_m", "v1_m_s", "a1_m_s2", "y2_m", "v2_m_s", "yw_m"),
                                       ("secondary",))
N_HIST = len(HISTORY_SIGNALS)

# -- rows of a block's scratch array (row r of lane l at z[r·W + l], W the block width) --
R_Y1, R_V1, R_Y2, R_V2, R_EN, R_A1H = range(6)  # state
R_C_HOLD = 6  # coefficient held by sampled evaluation
R_C_LAW = 7  # the law at the current state (and held acceleration)
R_C_END = 8  # the coefficient at the end of the last step (law or held)
R_D = 9  # relative displacement at the end of the last step
R_VR = 10  # relative velocity at the end of the last step
R_YW0, R_YWM, R_YWE, R_AW = 11, 12, 13, 14  # input at t, t + dt/2, t + dt; ÿw(t + dt)
R_SIN, R_COS = 15, 16  # A·sin, A·cos of ω·t (rotation recurrence)
R_ROT_C, R_ROT_S = 17, 18  # cos, sin of ω·dt/2
R_AMP, R_NEG_W2 = 19, 20  # A and −ω²
R_FAIL = 21  # step (1-based, global) at which a lane diverged, 0 if it did not
R_ENERGY_K0 = 22  # energy at the start of the metric window
R_C_LO, R_C_HI = 23, 24  # a selector law's two coefficients at the current state
R_ACC = 25  # N_ACC rows of accumulated metrics (OUT_ columns 0..13)
R_EXTRA = R_ACC + N_ACC  # N_EXTRA rows of the other outputs' sums (X_ columns)
N_ROWS = R_EXTRA + N_EXTRA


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


#: Capacity of the on-stack copy of a user law's parameters (longer vectors are refused).
PARAM_CAPACITY = 128


@intrinsic
def _packed_tuple(typingctx, arr):
    """The first ``N_PACKED`` entries of a float64 array as a tuple. A built-in law reads
    its parameters from this tuple: its entries are plain values to the compiler, loaded
    once before the lane loop instead of at every stage (and a load from an array inside
    the loop would need run-time aliasing checks against the scratch rows)."""
    tupty = nbtypes.UniTuple(nbtypes.float64, N_PACKED)

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        intp = context.get_value_type(nbtypes.intp)
        vals = [builder.load(builder.gep(ary.data, [intp(i)])) for i in range(N_PACKED)]
        return context.make_tuple(builder, tupty, vals)

    return tupty(arr), codegen


@intrinsic
def _stack_copy(typingctx, arr):
    """A copy of (at most ``PARAM_CAPACITY`` entries of) a float64 array on the calling
    kernel's stack, for a user law: the compiler can prove that the lane loop's stores
    never touch it."""
    arrty = nbtypes.Array(nbtypes.float64, 1, "C")

    def codegen(context, builder, sig, args):
        from numba.np.arrayobj import populate_array

        src = context.make_array(sig.args[0])(context, builder, args[0])
        intp = context.get_value_type(nbtypes.intp)
        ptr = cgutils.alloca_once(builder, context.get_value_type(nbtypes.float64),
                                  size=PARAM_CAPACITY)
        n = builder.select(builder.icmp_signed("<", src.nitems, intp(PARAM_CAPACITY)),
                           src.nitems, intp(PARAM_CAPACITY))
        cgutils.memcpy(builder, ptr, src.data, n)
        ary = context.make_array(arrty)(context, builder)
        populate_array(ary, data=ptr, shape=[n], strides=[intp(8)], itemsize=intp(8),
                       meminfo=None)
        return ary._getvalue()

    return arrty(arr), codegen


def _packed_tuple_py(p):  # the same without the JIT
    return tuple(p[:N_PACKED])


def _stack_copy_py(p):
    return p[:PARAM_CAPACITY].copy()


# -- law-independent pieces of a step, compiled once and shared by every law's kernel;
# LLVM inlines them into the lane loop (``z`` rows are addressed as ``z[row·w + l]``)

@jit
def _load(z, state, exc, n, w, half):
    """Copy the block's state and input parameters into its scratch rows."""
    for l in range(n):
        z[R_Y1 * w + l] = state[l, S_Y1]
        z[R_V1 * w + l] = state[l, S_V1]
        z[R_Y2 * w + l] = state[l, S_Y2]
        z[R_V2 * w + l] = state[l, S_V2]
        z[R_A1H * w + l] = state[l, S_A1]
        z[R_EN * w + l] = state[l, S_E]
        z[R_C_HOLD * w + l] = state[l, S_CHOLD]
        z[R_ENERGY_K0 * w + l] = state[l, S_E]
        amp = exc[l, 0]
        omega = 2.0 * math.pi * exc[l, 1]
        z[R_AMP * w + l] = amp
        z[R_NEG_W2 * w + l] = -(omega * omega)
        z[R_ROT_C * w + l] = math.cos(omega * half)
        z[R_ROT_S * w + l] = math.sin(omega * half)


@jit
def _store(z, state, out, n, w, n_samples):
    """Copy the block's final state and metric sums out of its scratch rows."""
    for l in range(n):
        for i in range(N_ACC):
            out[l, i] = z[(R_ACC + i) * w + l]
        if out.shape[1] >= N_OUT + N_EXTRA:  # a caller's narrower array gets the base
            for i in range(N_EXTRA):
                out[l, N_OUT + i] = z[(R_EXTRA + i) * w + l]
        out[l, OUT_ENERGY] = z[R_EN * w + l] - z[R_ENERGY_K0 * w + l]
        out[l, OUT_N_SAMPLES] = n_samples
        out[l, OUT_STATUS] = STATUS_OK if z[R_FAIL * w + l] == 0.0 else STATUS_DIVERGED
        out[l, OUT_FAIL_STEP] = z[R_FAIL * w + l]
        state[l, S_Y1] = z[R_Y1 * w + l]
        state[l, S_V1] = z[R_V1 * w + l]
        state[l, S_Y2] = z[R_Y2 * w + l]
        state[l, S_V2] = z[R_V2 * w + l]
        state[l, S_A1] = z[R_A1H * w + l]
        state[l, S_E] = z[R_EN * w + l]
        state[l, S_CHOLD] = z[R_C_HOLD * w + l]


@jit
def _sine_sync(z, exc, n, w, kg, dt):
    """A·sin, A·cos of ω·t_kg: exact at the last multiple of SINE_RESYNC_STEPS, then
    advanced by the same rotations as the step loop (so a chunk starting anywhere repeats
    them)."""
    k_sync = kg - kg % SINE_RESYNC_STEPS
    for l in range(n):
        omega = 2.0 * math.pi * exc[l, 1]
        amp = exc[l, 0]
        s = amp * math.sin(omega * (k_sync * dt))
        co = amp * math.cos(omega * (k_sync * dt))
        rc = z[R_ROT_C * w + l]
        rs = z[R_ROT_S * w + l]
        for _ in range(kg - k_sync):
            s, co, _sm, _cm = _rotate(s, co, rc, rs)
        z[R_SIN * w + l] = s
        z[R_COS * w + l] = co


@jit(forceinline=True)
def _rotate(s, co, rc, rs):
    """Advance (A·sin, A·cos) by two half-step rotations: (s_end, c_end, s_mid, c_mid)."""
    sm = s * rc + co * rs
    cm = co * rc - s * rs
    return sm * rc + cm * rs, cm * rc - sm * rs, sm, cm


@jit
def _chirp_rows(z, exc, n, w, t, half, dt):
    """Input rows of a chirp at t, t + dt/2, t + dt."""
    for l in range(n):
        amp = z[R_AMP * w + l]
        z[R_YW0 * w + l] = _chirp(amp, exc[l, 1], exc[l, 2], exc[l, 3], t)
        z[R_YWM * w + l] = _chirp(amp, exc[l, 1], exc[l, 2], exc[l, 3], t + half)
        z[R_YWE * w + l] = _chirp(amp, exc[l, 1], exc[l, 2], exc[l, 3], t + dt)
        z[R_AW * w + l] = _chirp_acceleration(amp, exc[l, 1], exc[l, 2], exc[l, 3], t + dt)


@jit
def _sampled_rows(z, inputs, rows, n, w, k, inv_half_sq):
    """Input rows of sampled inputs (samples at dt/2 spacing) for chunk-local step k."""
    j = 2 * k + 2
    n_in = inputs.shape[1]
    for l in range(n):
        r = rows[l]
        z[R_YW0 * w + l] = inputs[r, j - 2]
        z[R_YWM * w + l] = inputs[r, j - 1]
        z[R_YWE * w + l] = inputs[r, j]
        if j + 1 < n_in:
            z[R_AW * w + l] = (inputs[r, j + 1] - 2.0 * inputs[r, j]
                               + inputs[r, j - 1]) * inv_half_sq
        else:
            z[R_AW * w + l] = (inputs[r, j] - 2.0 * inputs[r, j - 1]
                               + inputs[r, j - 2]) * inv_half_sq


@jit(forceinline=True)
def _input(z, i, w, is_sine):
    """Input of lane ``i`` (its index in row 0) over the step: ``yw`` at t, t + dt/2,
    t + dt and ``ÿw(t + dt)``. The sine rows hold ``A·sin``, ``A·cos``, advanced here by
    a rotation; the other kinds' rows were filled before the lane loop."""
    s = z[R_SIN * w + i]
    co = z[R_COS * w + i]
    se, ce, sm, cm = _rotate(s, co, z[R_ROT_C * w + i], z[R_ROT_S * w + i])
    z[R_SIN * w + i] = se
    z[R_COS * w + i] = ce
    # both sides are loaded/computed, then selected (a load under a branch would stop
    # the lane loop from vectorising)
    return (_pick(is_sine, s, z[R_YW0 * w + i]), _pick(is_sine, sm, z[R_YWM * w + i]),
            _pick(is_sine, se, z[R_YWE * w + i]),
            _pick(is_sine, z[R_NEG_W2 * w + i] * se, z[R_AW * w + i]))


@jit(forceinline=True)
def _pick(flag, a, b):
    """``a if flag else b`` (a select)."""
    return a if flag else b


@jit(forceinline=True)
def _rhs(ks, kp, d, vr, y2, yw, c):
    """Forces at a stage: ``F = ks·d + c·vr`` (carbody: ``v̇1 = −F/mc``),
    ``G = F − kp·(y2 − yw)`` (bogie: ``v̇2 = G/mb``, the damper term added last, off the
    dependency chain) and the damper power ``c·vr²``."""
    damper = c * vr
    return ks * d + damper, damper + (ks * d - kp * (y2 - yw)), damper * vr


@jit(forceinline=True)
def _advance(h, h1, h2, y1, v1, y2, v2, ky1, ky2, f, g):
    """The next stage's state ``x + h·k``: ``y + h·ẏ`` and the velocities as
    ``v1 + F·(−h/mc)``, ``v2 + G·(h/mb)`` (``h1``, ``h2``)."""
    return y1 + h * ky1, v1 + f * h1, y2 + h * ky2, v2 + g * h2


@jit(forceinline=True)
def _sums(ky1_1, f_1, ky2_1, g_1, e_1, ky1_2, f_2, ky2_2, g_2, e_2, ky1_3, f_3, ky2_3, g_3,
          e_3):
    """``k1 + 2·(k2 + k3)`` of each RK4 component (positions, forces, power)."""
    a = ky1_2 + ky1_3
    b = f_2 + f_3
    c = ky2_2 + ky2_3
    d = g_2 + g_3
    e = e_2 + e_3
    return ky1_1 + (a + a), f_1 + (b + b), ky2_1 + (c + c), g_1 + (d + d), e_1 + (e + e)


@jit(forceinline=True)
def _last(sixth, c1, c2, y1, v1, y2, v2, en, sy1, sf, sy2, sg, se, ky1, ky2, f, g, e):
    """After stage 4, ``x + dt/6·(k1 + 2k2 + 2k3 + k4)`` with the sums ``s = k1 + 2k2 +
    2k3``; the velocities as ``(v1 + c1·sF) + F4·c1`` with ``c1 = −dt/(6 mc)`` (and
    ``c2 = dt/(6 mb)``), so that two operations follow the last force."""
    return (y1 + sixth * (sy1 + ky1), (v1 + c1 * sf) + f * c1, y2 + sixth * (sy2 + ky2),
            (v2 + c2 * sg) + g * c2, en + sixth * (se + e))


@jit(forceinline=True)
def _finish(z, i, w, y1, v1, y2, v2, en, d, vr, c_law, c_end, ks, neg_inv_mc, aw, ywe, cmin,
            cmax, bound, a_bound):
    """End of a step of lane ``i``: the held acceleration, the state and the metric sums
    into the scratch rows; 1 if the lane diverged. The sums run from the first step; the
    block clears them at the end of the settling time (:func:`_clear_sums`)."""
    a1h = (ks * d + c_end * vr) * neg_inv_mc
    z[R_Y1 * w + i] = y1
    z[R_V1 * w + i] = v1
    z[R_Y2 * w + i] = y2
    z[R_V2 * w + i] = v2
    z[R_EN * w + i] = en
    z[R_A1H * w + i] = a1h
    z[R_C_LAW * w + i] = c_law
    z[R_C_END * w + i] = c_end
    z[R_YWE * w + i] = ywe
    force = c_end * vr
    a = R_ACC * w + i
    z[a + OUT_SUM_Y1_SQ * w] += y1 * y1
    z[a + OUT_SUM_V1_SQ * w] += v1 * v1
    z[a + OUT_SUM_A1_SQ * w] += a1h * a1h
    z[a + OUT_SUM_AW_SQ * w] += aw * aw
    z[a + OUT_SUM_YW_SQ * w] += ywe * ywe
    z[a + OUT_SUM_D_SQ * w] += d * d
    z[a + OUT_SUM_F_SQ * w] += force * force
    z[a + OUT_N_CMIN * w] += 1.0 if c_end == cmin else 0.0
    z[a + OUT_N_CMAX * w] += 1.0 if c_end == cmax else 0.0
    m = z[a + OUT_MAX_Y1 * w]
    z[a + OUT_MAX_Y1 * w] = abs(y1) if abs(y1) > m else m
    m = z[a + OUT_MAX_V1 * w]
    z[a + OUT_MAX_V1 * w] = abs(v1) if abs(v1) > m else m
    m = z[a + OUT_MAX_A1 * w]
    z[a + OUT_MAX_A1 * w] = abs(a1h) if abs(a1h) > m else m
    m = z[a + OUT_MAX_D * w]
    z[a + OUT_MAX_D * w] = abs(d) if abs(d) > m else m
    # the largest |state| (a NaN in the state that the selects drop makes a1h NaN too)
    m = _pick(abs(y1) > abs(v1), abs(y1), abs(v1))
    m = _pick(abs(y2) > m, abs(y2), m)
    m = _pick(abs(v2) > m, abs(v2), m)
    ok = (m < bound) & (abs(a1h) < a_bound)
    return 0 if ok else 1


@jit(forceinline=True)
def _finish_extras(z, i, w, y2, v2, ywe):
    """The sums of the quarter model's other outputs (``X_*`` rows) at the end of a step of
    lane ``i``: the kernels for any input run it; the stage-evaluated sine of the sweeps
    leaves it out (it costs that kernel about a fifth)."""
    x = R_EXTRA * w + i
    z[x + X_SUM_Y2_SQ * w] += y2 * y2
    z[x + X_SUM_V2_SQ * w] += v2 * v2
    m = z[x + X_MAX_Y2 * w]
    z[x + X_MAX_Y2 * w] = abs(y2) if abs(y2) > m else m
    m = z[x + X_MAX_V2 * w]
    z[x + X_MAX_V2 * w] = abs(v2) if abs(v2) > m else m
    m = z[x + X_MAX_YW * w]
    z[x + X_MAX_YW * w] = abs(ywe) if abs(ywe) > m else m


@jit
def input_scale(kind, exc, inputs, rows, n):
    """The largest input amplitude [m] of ``n`` scenarios (a sampled input: its largest
    |sample|), what the divergence bounds scale with."""
    scale = 0.0
    for l in range(n):
        if kind == EXC_SAMPLED:
            r = rows[l]
            for j in range(inputs.shape[1]):
                scale = max(scale, abs(inputs[r, j]))
        else:
            scale = max(scale, abs(exc[l, 0]))
    return scale


@jit
def divergence_bounds(scale):
    """``(state bound, acceleration bound)`` for an input of amplitude ``scale`` [m]."""
    return (max(DIVERGENCE_BOUND, DIVERGENCE_PER_INPUT * scale),
            max(ACCELERATION_BOUND, ACCELERATION_PER_INPUT * scale))


@jit
def _clear_sums(z, w):
    """Clear the metric sums (the samples so far were in the settling time)."""
    for i in range((N_ACC + N_EXTRA) * w):  # the extra rows follow the accumulated ones
        z[R_ACC * w + i] = 0.0


@jit
def _mark_failures(z, n, w, kg, bound, a_bound):
    """Record the first failing step of lanes that diverged; the number still running."""
    n_ok = 0
    for l in range(n):
        ok = (abs(z[R_Y1 * w + l]) < bound
              and abs(z[R_V1 * w + l]) < bound
              and abs(z[R_Y2 * w + l]) < bound
              and abs(z[R_V2 * w + l]) < bound
              and abs(z[R_A1H * w + l]) < a_bound)
        if not ok and z[R_FAIL * w + l] == 0.0:
            z[R_FAIL * w + l] = kg + 1
        if z[R_FAIL * w + l] == 0.0:
            n_ok += 1
    return n_ok


@jit
def _record(z, hist, n, w, row, t):
    """One history row (``HISTORY_SIGNALS``) per lane."""
    for l in range(n):
        hist[l, row, 0] = t
        hist[l, row, 1] = z[R_Y1 * w + l]
        hist[l, row, 2] = z[R_V1 * w + l]
        hist[l, row, 3] = z[R_A1H * w + l]
        hist[l, row, 4] = z[R_Y2 * w + l]
        hist[l, row, 5] = z[R_V2 * w + l]
        hist[l, row, 6] = z[R_YWE * w + l]
        c = z[R_C_END * w + l]  # the ideal damper delivers what the law commands
        stroke = z[R_Y1 * w + l] - z[R_Y2 * w + l]
        vr = z[R_V1 * w + l] - z[R_V2 * w + l]
        hist[l, row, 7] = c
        hist[l, row, 8] = c
        hist[l, row, 9] = c * vr
        hist[l, row, 10] = stroke
        hist[l, row, 11] = vr


def _law_placeholder(d, vr, v_body, a_body, p):  # pragma: no cover - rebound per law
    return p[0]


#: Globals of the templates below that :func:`_specialise` rebinds.
LAW = _law_placeholder  #: the law kernel, ``c = LAW(d, vr, v_body, a_body, p)``
USES_ACCEL = True  #: whether LAW reads ``a_body`` (else the end-of-step value is reused)
SPLIT = False  #: LAW is ``PARTS`` selected by ``SELECT`` (``ControlLaw.split``)
PARTS = _law_placeholder
SELECT = _law_placeholder
W = LANES  #: block width (lanes), fixes the scratch layout
GENERIC = True  #: False: ``stage`` evaluation of a stepped sine only (constants fold)
LANE_STEP = None  #: the law's :func:`_lane_step_template`
PARAMS = _packed_tuple  #: how the law receives ``p``: :func:`_packed_tuple` or :func:`_stack_copy`


def _lane_step_template(z, i, p, ks, kp, neg_inv_mc, inv_mb, half, dt, sixth, is_sine, sampled,
                        update_hold, cmin, cmax, bound, a_bound):
    """One RK4 step of lane ``i``: the law at every stage (the law's value at the end of a
    step is reused at the next step's start when it cannot depend on the held
    acceleration); ``sampled`` evaluation holds ``c_hold`` instead. 1 if it diverged."""
    h1 = half * neg_inv_mc
    h2 = half * inv_mb
    d1 = dt * neg_inv_mc
    d2 = dt * inv_mb
    y1 = z[R_Y1 * W + i]
    v1 = z[R_V1 * W + i]
    y2 = z[R_Y2 * W + i]
    v2 = z[R_V2 * W + i]
    a1h = z[R_A1H * W + i]
    yw0, ywm, ywe, aw = _input(z, i, W, is_sine)
    # stage 1, at the step's start
    d = y1 - y2
    vr = v1 - v2
    if SPLIT:  # the parts at this state are from the last step; select with the new ÿ1
        c_state = _pick(SELECT(v1, a1h, p), z[R_C_LO * W + i], z[R_C_HI * W + i])
    elif USES_ACCEL:
        c_state = LAW(d, vr, v1, a1h, p)
    else:
        c_state = z[R_C_LAW * W + i]  # the law at this state, from the last step
    c_hold = _pick(update_hold, c_state, z[R_C_HOLD * W + i])
    z[R_C_HOLD * W + i] = c_hold
    f1, g1, e1 = _rhs(ks, kp, d, vr, y2, yw0, _pick(sampled, c_hold, c_state))
    sy1, sv1, sy2, sv2 = _advance(half, h1, h2, y1, v1, y2, v2, v1, v2, f1, g1)
    # stage 2
    d = sy1 - sy2
    vr = sv1 - sv2
    f2, g2, e2 = _rhs(ks, kp, d, vr, sy2, ywm, _pick(sampled, c_hold, LAW(d, vr, sv1, a1h, p)))
    k2y1 = sv1
    k2y2 = sv2
    sy1, sv1, sy2, sv2 = _advance(half, h1, h2, y1, v1, y2, v2, sv1, sv2, f2, g2)
    # stage 3
    d = sy1 - sy2
    vr = sv1 - sv2
    f3, g3, e3 = _rhs(ks, kp, d, vr, sy2, ywm, _pick(sampled, c_hold, LAW(d, vr, sv1, a1h, p)))
    s_y1, s_f, s_y2, s_g, s_e = _sums(v1, f1, v2, g1, e1, k2y1, f2, k2y2, g2, e2, sv1, f3,
                                      sv2, g3, e3)
    sy1, sv1, sy2, sv2 = _advance(dt, d1, d2, y1, v1, y2, v2, sv1, sv2, f3, g3)
    # stage 4
    d = sy1 - sy2
    vr = sv1 - sv2
    f4, g4, e4 = _rhs(ks, kp, d, vr, sy2, ywe, _pick(sampled, c_hold, LAW(d, vr, sv1, a1h, p)))
    y1, v1, y2, v2, en = _last(sixth, sixth * neg_inv_mc, sixth * inv_mb, y1, v1, y2, v2,
                               z[R_EN * W + i], s_y1, s_f, s_y2, s_g, s_e, sv1, sv2, f4, g4, e4)
    # end of step: the law at the new state, the held acceleration, the sums
    d = y1 - y2
    vr = v1 - v2
    if SPLIT:
        c_lo, c_hi = PARTS(d, vr, v1, p)
        z[R_C_LO * W + i] = c_lo
        z[R_C_HI * W + i] = c_hi
        c_law = _pick(SELECT(v1, a1h, p), c_lo, c_hi)
    else:
        c_law = LAW(d, vr, v1, a1h, p)
    if GENERIC:  # a constant: the stage-evaluated sine's kernel has no such code
        _finish_extras(z, i, W, y2, v2, ywe)
    return _finish(z, i, W, y1, v1, y2, v2, en, d, vr, c_law,
                   _pick(sampled, c_hold, c_law), ks, neg_inv_mc, aw, ywe, cmin, cmax, bound,
                   a_bound)


def _block_template(p, mc, mb, ks, kp, kind, exc, inputs, rows, dt, k_offset, n_steps, k0,
                    ctrl_steps, sampled, state, hist_every, hist, out, n):
    """Integrate the lanes of a block for ``n_steps`` RK4 steps.

    ``p`` is the controller's packed parameter vector. The arrays have ``n == W`` rows
    (blocks are always full; padding lanes repeat a case): ``exc`` (amplitude, f0, f1, T)
    per lane, ``rows`` the row of ``inputs`` a sampled lane reads, ``state`` (``S_*``
    columns, updated in place), ``hist`` (``n_hist, N_HIST`` per lane) and ``out``
    (``OUT_*`` columns). Steps
    are numbered globally from ``k_offset`` (``t_k = k·dt``), so chunked runs repeat the
    arithmetic of one run; samples after chunk-local step ``k0`` enter the sums. Returns 0.
    """
    if not GENERIC:  # the kernel for stage evaluation of a sine (see block_kernel)
        sampled = False
        kind = EXC_SINE
    z = np.zeros(N_ROWS * W)
    q = PARAMS(p)  # what the law reads: a tuple (built-in laws) or a stack copy (user)
    half = 0.5 * dt
    sixth = dt / 6.0
    neg_inv_mc = -(1.0 / mc)
    inv_mb = 1.0 / mb
    inv_half_sq = 1.0 / (half * half)
    cmin = q[0]
    cmax = q[1]
    is_sine = kind == EXC_SINE
    bound, a_bound = divergence_bounds(input_scale(kind, exc, inputs, rows, n))
    n_hist = hist.shape[1]
    _load(z, state, exc, n, W, half)
    for l in range(W):
        y1 = z[R_Y1 * W + l]
        v1 = z[R_V1 * W + l]
        d = y1 - z[R_Y2 * W + l]
        vr = v1 - z[R_V2 * W + l]
        z[R_C_LAW * W + l] = LAW(d, vr, v1, z[R_A1H * W + l], q)
        if SPLIT:
            c_lo, c_hi = PARTS(d, vr, v1, q)
            z[R_C_LO * W + l] = c_lo
            z[R_C_HI * W + l] = c_hi
    k_done = 0
    for k in range(n_steps):
        kg = k_offset + k
        k_done = k + 1
        if is_sine:
            if k == 0 or kg % SINE_RESYNC_STEPS == 0:
                _sine_sync(z, exc, n, W, kg, dt)
        elif kind == EXC_CHIRP:
            _chirp_rows(z, exc, n, W, kg * dt, half, dt)
        else:
            _sampled_rows(z, inputs, rows, n, W, k, inv_half_sq)
        update_hold = sampled and kg % ctrl_steps == 0

        bad = 0
        for l in range(W):
            bad += LANE_STEP(z, l, q, ks, kp, neg_inv_mc, inv_mb, half, dt, sixth, is_sine,
                             sampled, update_hold, cmin, cmax, bound, a_bound)

        if bad and _mark_failures(z, n, W, kg, bound, a_bound) == 0:
            break
        if k + 1 == k0:  # the metric window starts
            _clear_sums(z, W)
            for l in range(W):
                z[R_ENERGY_K0 * W + l] = z[R_EN * W + l]
        if hist_every > 0 and (k + 1) % hist_every == 0:
            row = (k + 1) // hist_every - 1
            if row < n_hist:
                _record(z, hist, n, W, row, kg * dt + dt)
    if k_done < k0:
        _clear_sums(z, W)
    _store(z, state, out, n, W, float(max(0, k_done - k0)))
    return 0


def _specialise(law, uses_accel, name, *, width=LANES, user=False, cache=True, split=None,
                generic=True):
    """The block kernel of ``width`` lanes with ``law`` (a ``forceinline`` kernel) in it."""
    jitted = not numba.config.DISABLE_JIT
    if user:
        params = _stack_copy if jitted else _stack_copy_py
    else:
        params = _packed_tuple if jitted else _packed_tuple_py
    fixed = dict(LAW=law, USES_ACCEL=bool(uses_accel), W=int(width))
    if split is not None:
        fixed.update(SPLIT=True, PARTS=split[0], SELECT=split[1])
    fixed["GENERIC"] = bool(generic)  # the lane step sums the other outputs in that one
    step = _rebind(_lane_step_template,
                   f"{name}_w{width}" + ("" if generic else "_stage_sine") + "_lane", **fixed)
    if jitted:
        step = jit(step, cache=cache, forceinline=True)
    block = _rebind(_block_template, f"{name}_w{width}" + ("" if generic else "_stage_sine"),
                    LANE_STEP=step, PARAMS=params, **fixed)
    return jit(block, cache=cache) if jitted else block


_BLOCKS: dict[tuple[int, int, int, bool], object] = {}
_BLOCKS_LOCK = threading.Lock()


def block_kernel(law_id: int, width: int = LANES, regions: int = FEW_REGIONS,
                 generic: bool = False):
    """The block kernel of built-in law ``law_id`` over ``width`` lanes (``LANES``, or 1
    for a block whose lanes are all the same scenario), for schedules of up to ``regions``
    velocity regions (``FEW_REGIONS``, or ``MAX_REGIONS``; region laws only), either for
    ``stage`` evaluation of a stepped sine (``generic=False``: the sweeps, the tuner) or
    for any evaluation and input. Made on first use, compiled on its first call or loaded
    from numba's on-disk cache: a run compiles only the variants it needs.

    A one-lane block is not vectorised, so one kernel runs every built-in law there, read
    from its row (``p`` with the law id in slot ``LAW_ID_SLOT``:
    :func:`raildamp.control.dispatch.pack_row`): a lone scenario of any law compiles
    nothing more."""
    if int(width) == 1:
        key = (-1, 1, 0, bool(generic))
        with _BLOCKS_LOCK:
            if key not in _BLOCKS:
                name = "run_block_laws"
                describe_kernel(f"{name}_w1" + ("" if generic else "_stage_sine"),
                                "quarter-vehicle block of every built-in law (1 lane"
                                + (", any input" if generic else ", stage-evaluated sine") + ")")
                _BLOCKS[key] = _specialise(law_of_row(), True, name, width=1, user=True,
                                           generic=bool(generic))
            return _BLOCKS[key]
    law = law_by_id(law_id)
    regions = int(regions) if law.region_schedules else 0
    few = law.region_schedules and regions <= FEW_REGIONS
    key = (law.law_id, int(width), FEW_REGIONS if few else regions, bool(generic))
    with _BLOCKS_LOCK:
        if key not in _BLOCKS:
            kernel, split = law.variant(regions) if law.region_schedules else (law.kernel,
                                                                                law.split)
            name = f"run_block_law{law.law_id}" + (f"_r{FEW_REGIONS}" if few else "")
            describe_kernel(f"{name}_w{key[1]}" + ("" if key[3] else "_stage_sine"),
                            f"quarter-vehicle block of law {law.name!r} ({key[1]} lanes"
                            + (", any input" if key[3] else ", stage-evaluated sine") + ")")
            _BLOCKS[key] = _specialise(kernel, law.uses_acceleration, name, width=key[1],
                                       split=split, generic=key[3])
        return _BLOCKS[key]


def regions_of(p) -> int:
    """The number of velocity regions a controller's packed parameters use (the larger of
    its two schedules)."""
    slots = region_count_slots()
    if p.shape[0] <= max(slots):  # a user law's vector
        return 0
    return int(max(p[slot] for slot in slots))


def _cost_ns(law_id: int) -> float:
    """A law's rough cost per scenario-step (a user law: 10 ns), to hand out the
    expensive blocks first: the last blocks to finish are then short ones."""
    return law_by_id(law_id).cost_ns if law_id >= 0 else 10.0


def _same_scenario(lo, hi, exc_params, input_index, states):
    """Whether rows ``lo:hi`` of a block are copies of one scenario (a padded block)."""
    e, s = exc_params[lo:hi], states[lo:hi]
    return bool((e == e[0]).all() and (input_index[lo:hi] == input_index[lo]).all()
                and (s == s[0]).all())


def run_blocks(kernel_of, batch: KernelBatch, n_threads: int) -> int:
    """Run every block of ``batch``; block ``b`` covers scenario rows ``b·LANES`` to
    ``(b+1)·LANES`` and is run by ``kernel_of(law_id, width, regions, generic)``.

    A block whose lanes are all one scenario (one case, padded) runs one lane and copies
    it: a lone scenario costs one lane, not ``LANES``. ``n_threads`` threads take the
    blocks one at a time, the most expensive first (so that the last to finish are short).
    """
    n_blocks = batch.n_blocks
    if batch.law_params.shape[1] > PARAM_CAPACITY:
        from ..errors import ParameterError

        raise ParameterError(f"a law may have at most {PARAM_CAPACITY - 2} parameters")
    plan = block_plan(kernel_of, batch)
    cost = [_cost_ns(int(batch.law_ids[b])) * width for b, _, width, _ in plan]
    plan = [plan[b] for b in sorted(range(n_blocks), key=lambda b: -cost[b])]

    def one(task):
        b, lo, width, kernel = task
        kernel(*batch.block_arguments(b, lo, lo + width), width)
        if width < LANES:  # copy the lone scenario to the block's padding lanes
            batch.copy_lane(lo, lo + width, lo + LANES)

    loader = _preload([(k, batch.block_arguments(b, lo, lo + w) + (w,))
                       for b, lo, w, k in plan])
    run_tasks(one, plan, n_threads, work=sum(w for _, _, w, _ in plan) * int(batch.n_steps))
    if loader is not None:
        loader.join()
    return 0


def block_plan(kernel_of, batch: KernelBatch) -> list:
    """``(block, first row, width, kernel)`` of every block of ``batch``: one lane for a
    block whose lanes are all one scenario, else ``LANES``; the kernel from
    ``kernel_of(law_id, width, regions, generic)``."""
    plan = []
    for b in range(batch.n_blocks):
        lo = b * LANES
        width = 1 if _same_scenario(lo, lo + LANES, batch.exc_params, batch.input_index,
                                    batch.states) else LANES
        generic = batch.sampled or batch.exc_kind[b] != EXC_SINE
        plan.append((b, lo, width, kernel_of(batch.law_ids[b], width,
                                             regions_of(batch.law_params[b]), generic)))
    return plan


def _preload(calls):
    """Load (or compile) the kernels of a plan after its first, in a thread of their own, in
    the order the plan needs them: loading a cached kernel takes the GIL for tens of ms,
    which then overlaps the blocks already running (compiled code releases the GIL)."""
    seen, todo = set(), []
    for kernel, args in calls:
        if id(kernel) not in seen:
            seen.add(id(kernel))
            todo.append((kernel, args))
    if numba.config.DISABLE_JIT or len(todo) < 2:
        return None

    def load():
        for kernel, args in todo[1:]:
            try:
                kernel.compile(tuple(numba.typeof(a) for a in args))
            except Exception:  # pragma: no cover - the call itself will compile or raise
                return

    thread = threading.Thread(target=load, daemon=True)
    thread.start()
    return thread


#: Tasks of fewer scenario-steps than this run on the calling thread (no thread to start).
INLINE_WORK = 2_000_000


def run_tasks(one, tasks, n_threads: int, *, work: float = math.inf) -> None:
    """``one(task)`` for every task, on ``n_threads`` threads taking the next task in
    order (the kernels release the GIL); the first exception is re-raised.

    The calling thread only waits, so that an interrupt (Ctrl-C) is raised in it at once,
    not when a compiled task ends: then no further task starts, and the command line ends
    the process (a task already running finishes in the background of a Python session).
    ``work`` (scenario-steps of all the tasks) below :data:`INLINE_WORK` runs them on the
    calling thread instead: a short call is not worth a thread."""
    n_threads = max(1, min(int(n_threads), len(tasks)))
    if numba.config.DISABLE_JIT:  # plain Python: IEEE division as in compiled code
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for task in tasks:
                one(task)
        return
    if work < INLINE_WORK:
        for task in tasks:
            one(task)
        return
    queue = iter(tasks)
    lock = threading.Lock()
    errors: list[BaseException] = []

    def worker():
        while not errors:
            with lock:
                task = next(queue, None)
            if task is None:
                return
            try:
                one(task)
            except BaseException as exc:  # pragma: no cover - kernels do not raise
                errors.append(exc)

    threads = [threading.Thread(target=worker, daemon=True) for _ in range(n_threads)]
    for th in threads:
        th.start()
    try:
        for th in threads:
            th.join()  # interruptible: a signal is handled while the workers compute
    except BaseException:
        errors.append(KeyboardInterrupt())  # the workers take no new task
        raise
    if errors:  # pragma: no cover
        raise errors[0]


def run_batch(batch: KernelBatch, n_par: int) -> int:
    """Run every block of the batch with the built-in laws' kernels on
    ``numba.get_num_threads()`` threads (at most ``n_par``)."""
    n_threads = min(numba.get_num_threads(), max(1, int(n_par)))
    return run_blocks(block_kernel, batch, n_threads)


def build_user_batch_kernel(user_kernel):
    """The batch kernel specialised for a user law (same source, the law swapped in;
    compiled in-process, not cached).

    The user's coefficient is clipped to ``[p[0], p[1]] = [cmin, cmax]`` (NaN → cmin). A
    user law may read the acceleration, so the end-of-step value is never reused.
    """
    def user_law(d, vr, v_body, a_body, p):
        # clip written out: calling the cached `clip` from this dynamic function would
        # store a cache entry that later processes cannot load
        x = user_kernel(d, vr, v_body, a_body, p)
        x = x if x > p[0] else p[0]
        return x if x < p[1] else p[1]

    if not numba.config.DISABLE_JIT:
        user_law = numba.njit(nogil=True, forceinline=True)(user_law)
    blocks = {}

    def kernel_of(_law_id, width, _regions, _generic):
        if width not in blocks:
            blocks[width] = _specialise(user_law, True, "run_block_user", width=width,
                                        user=True, cache=False)
        return blocks[width]

    def run_user_batch(batch: KernelBatch, n_par: int) -> int:
        n_threads = min(numba.get_num_threads(), max(1, int(n_par)))
        return run_blocks(kernel_of, batch, n_threads)

    return run_user_batch


def _stage_sine_step_template(z, i, p, ks, kp, neg_inv_mc, inv_mb, half, dt, sixth, cmin,
                              cmax):
    return LANE_STEP(z, i, p, ks, kp, neg_inv_mc, inv_mb, half, dt, sixth, True, False, False,
                     cmin, cmax, DIVERGENCE_BOUND, ACCELERATION_BOUND)


def lane_step(law_id: int, regions: int = FEW_REGIONS):
    """One lane's RK4 step of built-in law ``law_id`` (the variant for ``regions``
    velocity regions, ``stage`` evaluation of a sine) as a function of its own (one lane,
    not cached), to inspect what the engine computes per scenario-step
    (``raildamp.studies.bench.count_operations``). Arguments: those of
    :func:`_lane_step_template` without ``is_sine, sampled, update_hold``."""
    spec = law_by_id(law_id)
    law_id = spec.law_id
    law, split = spec.variant(int(regions)) if spec.region_schedules else (spec.kernel,
                                                                            spec.split)
    extra = {} if split is None else dict(SPLIT=True, PARTS=split[0], SELECT=split[1])
    step = _rebind(_lane_step_template, f"lane_step_law{law_id}_inner", LAW=law,
                   USES_ACCEL=spec.uses_acceleration, W=1, GENERIC=False, **extra)
    if not numba.config.DISABLE_JIT:
        step = jit(step, cache=False, forceinline=True)
    py = _rebind(_stage_sine_step_template, f"lane_step_law{law_id}", LANE_STEP=step)
    return py if numba.config.DISABLE_JIT else jit(py, cache=False)


#: Where a block's output holds each quarter-model output's (sum of squares, peak), and the
#: damper's columns: how :func:`block_columns` fills the layout.
_BLOCK_SIGNALS = {"y1_m": (OUT_SUM_Y1_SQ, OUT_MAX_Y1), "v1_m_s": (OUT_SUM_V1_SQ, OUT_MAX_V1),
                  "a1_m_s2": (OUT_SUM_A1_SQ, OUT_MAX_A1),
                  "y2_m": (N_OUT + X_SUM_Y2_SQ, N_OUT + X_MAX_Y2),
                  "v2_m_s": (N_OUT + X_SUM_V2_SQ, N_OUT + X_MAX_V2),
                  "yw_m": (OUT_SUM_YW_SQ, N_OUT + X_MAX_YW)}
_BLOCK_DAMPER = {"energy": OUT_ENERGY, "sum_d_sq": OUT_SUM_D_SQ, "max_d": OUT_MAX_D,
                 "sum_f_sq": OUT_SUM_F_SQ, "n_cmin": OUT_N_CMIN, "n_cmax": OUT_N_CMAX}


def block_columns(block_out, layout, *, extras: bool):
    """The block kernel's output rows (``N_OUT + N_EXTRA`` columns) in the engine's layout
    (:class:`~raildamp.simulate.columns.OutputLayout` of the quarter model), and the
    layout's columns it did not sum (NaN there): none with ``extras`` (the kernels for any
    input), else those of the ``X_*`` rows (the stage-evaluated sine's)."""
    out = np.zeros(block_out.shape[:-1] + (layout.width,))
    out[..., :N_OUT] = block_out[..., :N_OUT]
    missing = []
    for name in layout.signals:
        for column, source in zip(("sum_sq", "max"), _BLOCK_SIGNALS[name]):
            if source >= N_OUT and not extras:
                missing.append(f"{name}.{column}")
                out[..., layout.signal(name, column)] = np.nan
            else:
                out[..., layout.signal(name, column)] = block_out[..., source]
    for column, source in _BLOCK_DAMPER.items():
        out[..., layout.damper(0, column)] = block_out[..., source]
    return out, tuple(missing)
