"""Displacement–velocity (DV) control (paper Eq. 5, after Yang et al.)."""

from .._jit import jit
from ._layout import P_CMAX, P_CMIN, P_KS, ratio_or_cmin
from .base import ControlLaw, register


@jit(forceinline=True)
def dv_terms(stiffness, d, vr):
    """``(−k·d, d·vr < 0)``: the numerator of ``c = clip(num/vr)`` and when it applies
    (the condition is false when ``vr = 0``)."""
    return -stiffness * d, d * vr < 0.0


@jit(forceinline=True)
def dv_gain(stiffness, d, vr, cmin, cmax):
    """``clip(−k·d/vr)`` if ``d·vr < 0`` else ``cmin``; ``vr = 0`` gives ``cmin``."""
    numerator, on = dv_terms(stiffness, d, vr)
    return ratio_or_cmin(numerator, vr, on, cmin, cmax)


@jit(forceinline=True)
def dv_damping(d, vr, v_body, a_body, p):
    """Displacement–velocity damping coefficient.

    Notes
    -----
    ``c = clip(−ks·d/vr)`` when ``d·vr < 0`` (the spring is being relaxed), else ``cmin``.
    There the damper force ``c·vr = −ks·d`` cancels the secondary spring force on the
    carbody; ``−ks·d/vr = ks·|d|/|vr|``. The same spring-cancelling form as Morselli &
    Zanasi's PDD and the continuous Rakheja–Sankar logic.

    References
    ----------
    .. [1] Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Eq. 5 (their ref. [8], Yang et al.).
    .. [2] Morselli, R.; Zanasi, R. Control of port Hamiltonian systems by dissipative
       devices and its application to improve the semi-active suspension behaviour.
       Mechatronics 2008, 18, 364–369.
    """
    return dv_gain(p[P_KS], d, vr, p[P_CMIN], p[P_CMAX])


LAW = register(ControlLaw(
    name="dv", label="DV", law_id=2, cost_ns=6.0, kernel=dv_damping, parameters=("secondary_stiffness",),
    equation="c = clip(−ks·d/vr) if d·vr < 0 else cmin",
    references=("Shiao & Huynh (2024), Eq. 5 (after Yang et al., their ref. [8])",),
))
