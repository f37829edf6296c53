"""Packed parameter vector shared by every built-in law kernel, and shared helpers.

A built-in law kernel has the signature ``c = law(d, vr, v_body, a_body, p)`` with
``d = y1 − y2`` [m], ``vr = ẏ1 − ẏ2`` [m/s], ``v_body = ẏ1`` [m/s], ``a_body = ÿ1`` [m/s²]
(held from the end of the previous step) and ``p`` a float64 vector laid out as below.
User laws receive the same first two entries (cmin, cmax) followed by their own values.
"""

from __future__ import annotations

import numpy as np

from ..parameters import MAX_REGIONS
from .._jit import jit

P_CMIN = 0  #: N·s/m
P_CMAX = 1  #: N·s/m
P_CSKY = 2  #: N·s/m
P_KS = 3  #: N/m, the vehicle's secondary stiffness (DV cancels this spring)
P_CS = 4  #: N·s/m, passive damping
P_OMEGA_SEL = 5  #: rad/s, selector frequency of a mixed law
P_CGND = 6  #: N·s/m
P_HYBRID_WEIGHT = 7  #: -, skyhook share of SH–GH
P_N_ALPHA = 8  #: number of new-SH regions
P_ALPHA = 9  #: MAX_REGIONS slots
P_T = P_ALPHA + 8  #: MAX_REGIONS − 1 slots, m/s
P_N_BETA = P_T + 7
P_BETA = P_N_BETA + 1
P_L = P_BETA + 8
N_PACKED = P_L + 7


@jit(forceinline=True)
def clip(x, cmin, cmax):
    """``max(cmin, min(cmax, x))``; NaN maps to ``cmin``. Written as two selects so that a
    loop over scenarios stays vectorisable."""
    y = x if x > cmin else cmin
    return y if y < cmax else cmax


@jit(forceinline=True)
def ratio_or_cmin(numerator, vr, on, cmin, cmax):
    """``clip(numerator/vr)`` if ``on`` else ``cmin``: the common tail of the ratio laws
    (SH, DV and their variants). A mixed law selects its component's ``numerator`` and
    ``on`` first and divides once. The division runs even when ``on`` is false (its
    inf/NaN at ``vr = 0`` is then discarded by the select)."""
    c = clip(numerator / vr, cmin, cmax)
    return c if on else cmin


@jit(forceinline=True)
def _above(speed, threshold, gain_above, gain):
    """``gain_above`` if ``speed > threshold`` else ``gain`` (operands loaded first: a load
    under a branch would keep the engine's lane loop from vectorising)."""
    return gain_above if speed > threshold else gain


@jit(forceinline=True)
def region_gain(speed, p, gains_index, thresholds_index):
    """Gain of the velocity region holding ``speed`` (borders belong to the lower region).

    Regions: ``speed ≤ T1 → g1``, ``T1 < speed ≤ T2 → g2``, …, ``speed > T_{n−1} → g_n``.
    Unused threshold slots are packed as +inf, so the fixed chain of selects below (one
    per threshold slot, written out so that the engine's lane loop stays a flat,
    vectorisable body) never leaves the last used region.
    """
    g = p[gains_index]
    g = _above(speed, p[thresholds_index], p[gains_index + 1], g)
    g = _above(speed, p[thresholds_index + 1], p[gains_index + 2], g)
    g = _above(speed, p[thresholds_index + 2], p[gains_index + 3], g)
    g = _above(speed, p[thresholds_index + 3], p[gains_index + 4], g)
    g = _above(speed, p[thresholds_index + 4], p[gains_index + 5], g)
    g = _above(speed, p[thresholds_index + 5], p[gains_index + 6], g)
    g = _above(speed, p[thresholds_index + 6], p[gains_index + 7], g)
    return g


assert MAX_REGIONS == 8, "region_gain is written out for 8 regions"


def empty_packed() -> np.ndarray:
    """A zeroed packed vector."""
    return np.zeros(N_PACKED)
