"""Hybrid skyhook–groundhook (SH–GH) control (Goncalves & Ahmadian 2003)."""

from .._jit import jit
from ._layout import P_CMAX, P_CMIN, P_CSKY, P_HYBRID_WEIGHT, clip
from .base import ControlLaw, register


@jit(forceinline=True)
def sh_gh_damping(d, vr, v_body, a_body, p):
    """Hybrid skyhook–groundhook damping coefficient.

    Notes
    -----
    ``σsky = ẏ1`` if ``ẏ1·vr ≥ 0`` else 0; ``σgnd = −ẏ2`` if ``−ẏ2·vr ≥ 0`` else 0;
    target force ``F = G·[w·σsky + (1 − w)·σgnd]`` with ``G = csky`` and ``w`` the
    ``hybrid_weight`` in [0, 1]; ``c = clip(F/vr)``; ``vr = 0`` gives ``cmin``. ``w = 1``
    is skyhook (Eq. 4), ``w = 0`` is groundhook with ``cgnd = csky``.

    References
    ----------
    .. [1] Goncalves, F. D.; Ahmadian, M. A hybrid control policy for semi-active vehicle
       suspensions. Shock and Vibration 2003, 10(1), 59–69.
    """
    v_bogie = v_body - vr
    sigma_sky = v_body if v_body * vr >= 0.0 else 0.0
    sigma_gnd = -v_bogie if -v_bogie * vr >= 0.0 else 0.0
    w = p[P_HYBRID_WEIGHT]
    force = p[P_CSKY] * (w * sigma_sky + (1.0 - w) * sigma_gnd)
    cmin = p[P_CMIN]
    c = clip(force / vr, cmin, p[P_CMAX])
    return c if vr != 0.0 else cmin


LAW = register(ControlLaw(
    name="sh-gh", label="hybrid SH–GH", law_id=8, cost_ns=7.0, kernel=sh_gh_damping,
    parameters=("csky", "hybrid_weight"),
    equation="c = clip(csky·[w·σsky + (1−w)·σgnd]/vr)",
    references=("Goncalves & Ahmadian (2003), Shock and Vibration 10(1) 59–69",),
))
