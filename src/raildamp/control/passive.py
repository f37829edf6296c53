"""Passive secondary damper: a constant coefficient ``c = cs``."""

from .._jit import jit
from ._layout import P_CS
from .base import ControlLaw, register


@jit(forceinline=True)
def passive_damping(d, vr, v_body, a_body, p):
    """Passive damping coefficient.

    ``c = cs`` [N·s/m], the vehicle's secondary lateral damping (paper Table 1: 2·10⁴).
    It is not limited to [cmin, cmax]: the passive damper is not the MR damper.
    """
    return p[P_CS]


LAW = register(ControlLaw(
    name="passive", label="passive", law_id=0, cost_ns=4.0, kernel=passive_damping,
    parameters=("secondary_damping",), equation="c = cs",
    references=("Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Table 1",),
))
