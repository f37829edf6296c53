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


@jit(inline="always")
def clip(x, cmin, cmax):
    """``max(cmin, min(cmax, x))``; NaN maps to ``cmin``. Written as two selects so that a
    loop over scenarios stays vectorisable."""
    y = x if x > cmin else cmin
    return y if y < cmax else cmax


@jit(inline="always")
def region_gain(speed, p, gains_index, thresholds_index):
    """Gain of the velocity region holding ``speed`` (borders belong to the lower region).

    Regions: ``speed ≤ T1 → g1``, ``T1 < speed ≤ T2 → g2``, …, ``speed > T_{n−1} → g_n``.
    Unused threshold slots are packed as +inf, so the fixed-length loop below (unrolled
    into selects by the compiler) never leaves the last used region.
    """
    g = p[gains_index]
    for i in range(MAX_REGIONS - 1):
        g = p[gains_index + i + 1] if speed > p[thresholds_index + i] else g
    return g


def empty_packed() -> np.ndarray:
    """A zeroed packed vector."""
    return np.zeros(N_PACKED)
