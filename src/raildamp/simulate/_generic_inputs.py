"""The generic engine's track inputs: :func:`excite` (a sine, a chirp or a sampled row at
any time), every input of a model delayed by its own ``τ_i`` (:func:`_inputs_template`),
and a sine's inputs over a step advanced by exact rotations from a sin/cos taken every
``SINE_RESYNC_STEPS`` global steps, on the lanes of the block buffer.
"""

from __future__ import annotations

import math

from ..excitation.base import EXC_CHIRP, EXC_SINE
from .._jit import jit
from . import _kernel_steps as K
from ._generic_slots import (
    EXCITE, LANES, NIN, R_AW, R_COS, R_OMEGA, R_ROT_C, R_ROT_S, R_SIN, R_U, R_U0, R_UD, R_UD0,
    R_UDM, R_UM,
)


@jit(forceinline=True)
def excite(kind, e, inputs, row, t, t_local, inv_half):
    """Track input ``(w, ẇ, ẅ)`` at time ``t`` [s] (``t_local``: since the first sample of
    a sampled row). Sine and chirp are functions of time (a chirp is 0 before it starts);
    a sampled row is interpolated linearly (its slope as the rate, the central second
    difference at the nearest sample as the acceleration) and held at its first sample
    before it starts."""
    amp = e[0]
    if kind == EXC_SINE:
        w = 2.0 * math.pi * e[1]
        s = math.sin(w * t)
        return amp * s, amp * w * math.cos(w * t), -amp * w * w * s
    if kind == EXC_CHIRP:
        if t < 0.0:
            return 0.0, 0.0, 0.0
        rate = (e[2] - e[1]) / e[3]
        phase = 2.0 * math.pi * (e[1] * t + 0.5 * rate * t * t)
        dphase = 2.0 * math.pi * (e[1] + rate * t)
        s = math.sin(phase)
        co = math.cos(phase)
        return amp * s, amp * dphase * co, amp * (2.0 * math.pi * rate * co - dphase * dphase * s)
    n = inputs.shape[1]
    pos = t_local * inv_half
    j = int(math.floor(pos + 0.5))
    if abs(pos - j) < 1e-9:
        pos = float(j)
    if pos <= 0.0:
        y0 = inputs[row, 0]
        return y0, 0.0, 0.0
    i = int(math.floor(pos))
    if i > n - 2:
        i = n - 2
    frac = pos - i
    a = inputs[row, i]
    b = inputs[row, i + 1]
    y = a + frac * (b - a)
    j = min(max(j, 1), n - 1)
    if j + 1 < n:
        acc = (inputs[row, j + 1] - 2.0 * inputs[row, j] + inputs[row, j - 1])
    else:
        acc = (inputs[row, j] - 2.0 * inputs[row, j - 1] + inputs[row, j - 2])
    return y, (b - a) * inv_half, acc * inv_half * inv_half


@jit(forceinline=True, _nrt=False)
def _sine_sync(e, delays, kg, dt, rot_c, rot_s, sin_u, cos_u):
    """``A·sin``, ``A·cos`` of ``ω(t_kg − τ_i)`` per input: exact at the last multiple of
    ``SINE_RESYNC_STEPS``, then advanced by the step loop's rotations."""
    amp = e[0]
    omega = 2.0 * math.pi * e[1]
    k_sync = kg - kg % K.SINE_RESYNC_STEPS
    for i in range(sin_u.shape[0]):
        phase = omega * (k_sync * dt - delays[i])
        s = amp * math.sin(phase)
        co = amp * math.cos(phase)
        for _ in range(kg - k_sync):
            s, co, _sm, _cm = K._rotate(s, co, rot_c, rot_s)
        sin_u[i] = s
        cos_u[i] = co


def _sine_inputs_template(w, nl):
    """A sine's inputs at the step's start, middle and end (as :func:`excite` gives them)
    from ``A·sin``, ``A·cos`` at its start, which are advanced to its end; input 0's
    acceleration at the end into row ``R_AW``."""
    for i in range(NIN):
        for l in range(nl):
            omega = w[R_OMEGA * LANES + l]
            s = w[(R_SIN + i) * LANES + l]
            co = w[(R_COS + i) * LANES + l]
            se, ce, sm, cm = K._rotate(s, co, w[R_ROT_C * LANES + l], w[R_ROT_S * LANES + l])
            w[(R_U0 + i) * LANES + l] = s
            w[(R_UD0 + i) * LANES + l] = omega * co
            w[(R_UM + i) * LANES + l] = sm
            w[(R_UDM + i) * LANES + l] = omega * cm
            w[(R_U + i) * LANES + l] = se
            w[(R_UD + i) * LANES + l] = omega * ce
            if i == 0:
                w[R_AW * LANES + l] = -omega * omega * se
            w[(R_SIN + i) * LANES + l] = se
            w[(R_COS + i) * LANES + l] = ce


def _inputs_template(kind, e, inputs, row, delays, t, t_local, inv_half, u, ud):
    """Every track input at time ``t``, each delayed by its own ``τ_i``, into ``u``,
    ``ud``; returns input 0's acceleration (for the transmissibility)."""
    aw = 0.0
    for i in range(NIN):
        y, yd, ydd = EXCITE(kind, e, inputs, row, t - delays[i], t_local - delays[i], inv_half)
        u[i] = y
        ud[i] = yd
        if i == 0:
            aw = ydd
    return aw
