"""Skyhook (SH) control, continuous form (paper Eq. 4)."""

from .._jit import jit
from ..declarations import Parameter, TuneBounds
from ._layout import P_CMAX, P_CMIN, declare, ratio_or_cmin
from .base import ControlLaw, register

#: Slot of the skyhook constant (read by every law with a skyhook part).
P_CSKY = declare(Parameter(
    "csky", "N·s/m", 50000.0, "skyhook constant (the gain of every skyhook part)",
    low=0.0, high=1e12, reason="a damping constant: 0 leaves the damper at cmin; above "
    "1e12 N·s/m the kernels' products lose every digit",
    tune=TuneBounds("log", 5.0e3, 2.0e5), source="Shiao & Huynh (2024), Table 1"))


@jit(forceinline=True)
def skyhook_terms(gain, vr, v_body):
    """``(gain·ẏ1, ẏ1·vr ≥ 0 and vr ≠ 0)``: the numerator of ``c = clip(num/vr)`` and
    when it applies (see :func:`~raildamp.control._layout.ratio_or_cmin`)."""
    return gain * v_body, (v_body * vr >= 0.0) & (vr != 0.0)


@jit(forceinline=True)
def skyhook_gain(gain, vr, v_body, cmin, cmax):
    """``clip(gain·ẏ1/vr)`` if ``ẏ1·vr ≥ 0`` else ``cmin``; ``vr = 0`` gives ``cmin``."""
    numerator, on = skyhook_terms(gain, vr, v_body)
    return ratio_or_cmin(numerator, vr, on, cmin, cmax)  # inf/NaN at vr == 0 are masked


@jit(forceinline=True)
def skyhook_damping(d, vr, v_body, a_body, p):
    """Skyhook damping coefficient.

    Notes
    -----
    ``c = clip(csky·ẏ1/vr)`` when ``ẏ1·vr ≥ 0``, else ``cmin``; ``clip`` limits to
    [cmin, cmax]; ``vr = ẏ1 − ẏ2``. The damper then produces the force ``csky·ẏ1`` of a
    damper hooked to the sky whenever it can (Karnopp et al. 1974).

    References
    ----------
    .. [1] Karnopp, D.; Crosby, M. J.; Harwood, R. A. Vibration control using semi-active
       force generators. J. Eng. Ind. 1974, 96(2), 619–626.
    .. [2] Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Eq. 4.
    """
    return skyhook_gain(p[P_CSKY], vr, v_body, p[P_CMIN], p[P_CMAX])


LAW = register(ControlLaw(
    name="sh", label="SH", law_id=1, cost_ns=6.0, kernel=skyhook_damping, parameters=("csky",),
    equation="c = clip(csky·ẏ1/vr) if ẏ1·vr ≥ 0 else cmin",
    references=("Karnopp, Crosby & Harwood (1974), J. Eng. Ind. 96(2) 619–626",
                "Shiao & Huynh (2024), Eq. 4"),
))
