"""Groundhook (GH) control, continuous form."""

from .._jit import jit
from ..declarations import Parameter, TuneBounds
from ._layout import P_CMAX, P_CMIN, clip, declare
from .base import ControlLaw, register

P_CGND = declare(Parameter(
    "cgnd", "N·s/m", 50000.0, "groundhook constant",
    low=0.0, high=1e12, reason="a damping constant: 0 leaves the damper at cmin; above "
    "1e12 N·s/m the kernels' products lose every digit",
    tune=TuneBounds("log", 1.0e3, 2.0e5), source="raildamp: the paper's csky"))


@jit(forceinline=True)
def groundhook_damping(d, vr, v_body, a_body, p):
    """Groundhook damping coefficient (continuous form, like the paper's Eq. 4 skyhook).

    Notes
    -----
    With the bogie velocity ``ẏ2 = ẏ1 − vr``: ``c = clip(cgnd·(−ẏ2)/vr)`` when
    ``−ẏ2·vr ≥ 0``, else ``cmin``; ``vr = 0`` gives ``cmin``. The damper emulates a damper
    between the bogie and the ground (track), which damps the bogie (wheel-hop) mode at the
    expense of carbody isolation. Valášek et al. state the on–off form (``cmax`` instead of
    the clipped ratio); a large ``cgnd`` approaches it.

    References
    ----------
    .. [1] Valášek, M.; Novák, M.; Šika, Z.; Vaculín, O. Extended ground-hook — new concept
       of semi-active control of truck's suspension. Veh. Syst. Dyn. 1997, 27, 289–303.
    """
    v_bogie = v_body - vr
    cmin = p[P_CMIN]
    c = clip(-p[P_CGND] * v_bogie / vr, cmin, p[P_CMAX])
    return c if (-v_bogie * vr >= 0.0 and vr != 0.0) else cmin


LAW = register(ControlLaw(
    name="gh", label="GH", law_id=7, cost_ns=6.0, kernel=groundhook_damping, parameters=("cgnd",),
    equation="c = clip(−cgnd·ẏ2/vr) if −ẏ2·vr ≥ 0 else cmin",
    references=("Valášek, Novák, Šika & Vaculín (1997), Veh. Syst. Dyn. 27 289–303",),
))
