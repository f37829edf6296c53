"""Inverse models: how an MR damper's controller turns the law's coefficient into a command.

The law sets a desired coefficient ``c``; the desired force is ``F_des = c·vr``. A damper
driven by a voltage (``bingham``, ``bouc-wen``) computes its command voltage ``v`` from
``F_des``, its present force ``F`` and the relative velocity ``vr``, inside its compiled
``derivatives`` (the damper's states are at hand there), and its command filter follows
``v``:

``clipped``
    On/off clipped-optimal control after Dyke, Spencer, Sain & Carlson (1996), Smart
    Mater. Struct. 5(5) 565–575: ``v = v_max·H((F_des − F)·F)``, with ``H`` the unit step
    (``H(0) = 0``): full field while the damper force is smaller than the desired one and of
    the same sign, else none.
``continuous``
    The inversion of the damper's force–command map at the current velocity (and, for
    ``bouc-wen``, the current internal states): the ``v`` in ``[0, v_max]`` whose force,
    once the command filter has settled, is ``F_des``; the nearer end of the range where
    ``F_des`` is not reachable.
``none``
    No inverse: the law's output is the command voltage itself [V] (clipped to
    ``[0, v_max]``). What ``raildamp damper --voltage-v`` uses.
"""

from __future__ import annotations

from .._jit import jit
from ..errors import did_you_mean

__all__ = ["INVERSE_MODELS", "DEFAULT_INVERSE", "inverse_code", "direct_command"]

#: Inverse model names and their codes in a damper's packed parameters.
INVERSE_MODELS = {"none": 0, "clipped": 1, "continuous": 2}
INV_NONE, INV_CLIPPED, INV_CONTINUOUS = 0, 1, 2

#: The inverse a voltage-driven damper uses unless told otherwise.
DEFAULT_INVERSE = "continuous"


def inverse_code(name) -> int:
    """The code of an inverse model by name (did-you-mean for an unknown one)."""
    key = str(name).strip().lower()
    if key not in INVERSE_MODELS:
        raise did_you_mean(str(name), list(INVERSE_MODELS), what="inverse model")
    return INVERSE_MODELS[key]


@jit(forceinline=True)
def direct_command(code, c_cmd, f, vr, vmax):
    """The command [V] of the ``none`` and ``clipped`` inverse models (``code`` 0, 1), the
    same for every damper; -1 for ``continuous``, which is the damper's own inversion."""
    if code == 0.0:  # none: the law's output is the voltage
        return min(max(c_cmd, 0.0), vmax)
    if code == 1.0:  # clipped-optimal (Dyke et al. 1996)
        return vmax if (c_cmd * vr - f) * f > 0.0 else 0.0
    return -1.0
