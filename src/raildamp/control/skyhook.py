"""Skyhook (SH) control, continuous form (paper Eq. 4)."""

from .._jit import jit
from ._layout import P_CMAX, P_CMIN, P_CSKY, clip
from .base import ControlLaw, register


@jit(inline="always")
def skyhook_gain(gain, vr, v_body, cmin, cmax):
    """``clip(gain·ẏ1/vr)`` if ``ẏ1·vr ≥ 0`` else ``cmin``; ``vr = 0`` gives ``cmin``."""
    c = clip(gain * v_body / vr, cmin, cmax)  # inf/NaN at vr == 0 are masked below
    return c if (v_body * vr >= 0.0 and vr != 0.0) else cmin


@jit(inline="always")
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
    name="sh", label="SH", law_id=1, kernel=skyhook_damping, parameters=("csky",),
    equation="c = clip(csky·ẏ1/vr) if ẏ1·vr ≥ 0 else cmin",
    references=("Karnopp, Crosby & Harwood (1974), J. Eng. Ind. 96(2) 619–626",
                "Shiao & Huynh (2024), Eq. 4"),
))
