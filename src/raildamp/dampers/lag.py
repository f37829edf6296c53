"""A damper whose coefficient follows the command through a first-order lag."""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from ..errors import ParameterError
from ..signals import Signal
from .base import DamperModel, register_damper


@jit(forceinline=True)
def lag_force(c_cmd, d, vr, z, iz, p):
    """``F = c·vr`` with the state ``c = z[iz]``."""
    return z[iz] * vr, z[iz]


@jit(forceinline=True)
def lag_derivatives(c_cmd, d, vr, z, iz, p, dz):
    """``dc/dt = (c_cmd − c)/τ`` with ``p[0] = 1/τ``."""
    dz[iz] = (c_cmd - z[iz]) * p[0]


@register_damper
class LagDamper(DamperModel):
    """First-order lag of the damping coefficient.

    ``dc/dt = (c_cmd − c)/τ``, ``c(0) = cmin``, ``F = c·vr``; ``c`` is a state integrated
    by RK4 with the body states. ``c_cmd`` is the law's clipped output (evaluated at every
    RK4 stage under ``stage`` evaluation, held over the controller period under
    ``sampled``). As ``τ → 0`` it tends to the ideal damper. An MR damper's response to a
    step of current is of this order, 10–30 ms (Spencer et al. 1997, J. Eng. Mech.
    123(3) 230–238, Fig. 9).

    Parameters
    ----------
    tau_s : float
        Time constant ``τ`` [s] (default 0.02).
    """

    name = "lag"
    description = "first-order lag of the coefficient, dc/dt = (c_cmd − c)/τ"
    state_signals = (Signal("c", "N·s/m", "damping coefficient"),)
    force = staticmethod(lag_force)
    derivatives = staticmethod(lag_derivatives)
    builtin = True

    def __init__(self, tau_s: float = 0.02) -> None:
        try:
            tau_s = float(tau_s)
        except (TypeError, ValueError):
            raise ParameterError(f"tau_s must be a number, got {tau_s!r}") from None
        if not (math.isfinite(tau_s) and tau_s > 0):
            raise ParameterError(f"tau_s must be positive, got {tau_s!r} s")
        self.tau_s = tau_s

    def pack(self, params) -> np.ndarray:
        """``[1/τ]`` [1/s]."""
        return np.array([1.0 / self.tau_s])

    def initial_state(self, params) -> np.ndarray:
        """The lagged coefficient starts at ``cmin`` [N·s/m]."""
        return np.array([params.damper.cmin])

    def fastest_rate(self, params) -> float:
        """The lag's rate ``1/τ`` [1/s]."""
        return 1.0 / self.tau_s

    def options(self) -> dict:
        """``{"tau_s": τ}`` [s]."""
        return {"tau_s": self.tau_s}

    def describe(self) -> dict:
        """A JSON-able description, with ``tau_s`` [s]."""
        return {**super().describe(), "tau_s": self.tau_s}
