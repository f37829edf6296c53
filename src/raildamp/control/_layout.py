"""Packed parameter vector shared by every built-in law kernel, and shared helpers.

A built-in law kernel has the signature ``c = law(d, vr, v_body, a_body, p)`` with
``d = y1 − y2`` [m], ``vr = ẏ1 − ẏ2`` [m/s], ``v_body = ẏ1`` [m/s], ``a_body = ÿ1`` [m/s²]
(held from the end of the previous step) and ``p`` a float64 vector laid out as below.
User laws receive the same first two entries (cmin, cmax) followed by their own values.
"""

from __future__ import annotations

import numpy as np

from ..parameters import MAX_REGIONS
from .._jit import jit, rebind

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
def _pick(flag, a, b):
    """``a if flag else b`` on values already loaded (a select, not a branch)."""
    return a if flag else b


@jit(forceinline=True)
def region_gain(speed, p, gains_index, thresholds_index):
    """Gain of the velocity region holding ``speed`` (borders belong to the lower region).

    Regions: ``speed ≤ T1 → g1``, ``T1 < speed ≤ T2 → g2``, …, ``speed > T_{n−1} → g_n``.
    Unused threshold slots are packed as +inf (and their gains repeat the last one), so
    the region is ``g[i]`` with ``i`` the number of thresholds below ``speed``. The
    thresholds increase (``ParameterSet`` checks it), so the 7 comparisons (independent
    of each other) pick ``g[i]`` through a 3-level tree of selects: a short dependency
    chain, and all on values loaded first (a load under a branch would stop the engine's
    lane loop from vectorising). A NaN speed gives ``g[0]``.
    """
    return scaled_region_gain(speed, p, gains_index, thresholds_index, 1.0)


@jit(forceinline=True)
def scaled_region_gain(speed, p, gains_index, thresholds_index, scale):
    """``region_gain(...)·scale``, picked among the products ``g[i]·scale`` (the same
    values; in the engine the products do not depend on the scenario, so they are
    computed once per block and the multiplication leaves the dependency chain)."""
    m0 = speed > p[thresholds_index]
    m1 = speed > p[thresholds_index + 1]
    m2 = speed > p[thresholds_index + 2]
    m3 = speed > p[thresholds_index + 3]
    m4 = speed > p[thresholds_index + 4]
    m5 = speed > p[thresholds_index + 5]
    m6 = speed > p[thresholds_index + 6]
    g_hi = _pick(m5, _pick(m6, p[gains_index + 7] * scale, p[gains_index + 6] * scale),
                 _pick(m4, p[gains_index + 5] * scale, p[gains_index + 4] * scale))
    g_lo = _pick(m1, _pick(m2, p[gains_index + 3] * scale, p[gains_index + 2] * scale),
                 _pick(m0, p[gains_index + 1] * scale, p[gains_index] * scale))
    return _pick(m3, g_hi, g_lo)


@jit(forceinline=True)
def scaled_region_gain5(speed, p, gains_index, thresholds_index, scale):
    """:func:`scaled_region_gain` for schedules of at most 5 regions (the paper's 4 and 5):
    4 comparisons and a select tree over the first 5 slots (the others are copies of the
    last gain behind +inf thresholds, so they cannot be reached). The engine picks this
    variant for a controller whose schedules fit."""
    m0 = speed > p[thresholds_index]
    m1 = speed > p[thresholds_index + 1]
    m2 = speed > p[thresholds_index + 2]
    m3 = speed > p[thresholds_index + 3]
    g_hi = _pick(m2, _pick(m3, p[gains_index + 4] * scale, p[gains_index + 3] * scale),
                 p[gains_index + 2] * scale)
    g_lo = _pick(m0, p[gains_index + 1] * scale, p[gains_index] * scale)
    return _pick(m1, g_hi, g_lo)


#: Region count up to which :func:`scaled_region_gain5` may replace the general one.
FEW_REGIONS = 5


def few_regions_variant(func, **replacements):
    """``func`` (a law kernel, or a helper of one) with :func:`scaled_region_gain5` in place
    of :func:`scaled_region_gain`, and any other ``replacements`` of its globals: the law's
    own code, compiled (and cached) under the name ``<name>_r5``."""
    import numba

    name = getattr(func, "py_func", func).__name__
    py = rebind(func, f"{name}_r{FEW_REGIONS}", scaled_region_gain=scaled_region_gain5,
                **replacements)
    return py if numba.config.DISABLE_JIT else jit(py, forceinline=True)

assert MAX_REGIONS == 8, "region_gain is written out for 8 regions"


def empty_packed() -> np.ndarray:
    """A zeroed packed vector."""
    return np.zeros(N_PACKED)
