"""Acceleration-driven damping (ADD) control (Savaresi, Silani & Bittanti 2005)."""

from .._jit import jit
from ._layout import P_CMAX, P_CMIN
from .base import ControlLaw, register


@jit(forceinline=True)
def add_damping(d, vr, v_body, a_body, p):
    """Acceleration-driven damping coefficient (on–off).

    Notes
    -----
    ``c = cmax`` if ``ÿ1·vr > 0``, else ``cmin`` (so ``vr = 0`` gives ``cmin``). ADD
    minimises carbody acceleration above the body resonance; ``ÿ1`` is the measured
    carbody acceleration (held from the previous step in raildamp's engine).

    References
    ----------
    .. [1] Savaresi, S. M.; Silani, E.; Bittanti, S. Acceleration-driven-damper (ADD): an
       optimal control algorithm for comfort-oriented semiactive suspensions. J. Dyn. Syst.
       Meas. Control 2005, 127(2), 218–229.
    """
    cmin = p[P_CMIN]
    cmax = p[P_CMAX]
    return cmax if a_body * vr > 0.0 else cmin


LAW = register(ControlLaw(
    name="add", label="ADD", law_id=9, kernel=add_damping, parameters=(), cost_ns=5.0,
    uses_acceleration=True,
    equation="c = cmax if ÿ1·vr > 0 else cmin",
    references=("Savaresi, Silani & Bittanti (2005), J. Dyn. Syst. Meas. Control 127(2) 218–229",),
))
