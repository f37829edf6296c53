"""Hybrid skyhook–groundhook (SH–GH) control (Goncalves & Ahmadian 2003)."""

from .._jit import jit
from ..declarations import Parameter, TuneBounds
from ._layout import P_CMAX, P_CMIN, clip, declare
from .base import ControlLaw, register
from .skyhook import P_CSKY

P_HYBRID_WEIGHT = declare(Parameter(
    "hybrid_weight", "-", 0.5, "skyhook share of the hybrid SH–GH law",
    low=0.0, high=1.0, reason="a share of the blend: 0 is groundhook, 1 skyhook",
    tune=TuneBounds("linear", 0.0, 1.0),
    source="Goncalves & Ahmadian (2003): an even blend"))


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
