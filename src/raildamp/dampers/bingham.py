"""The Bingham MR damper: a viscous part and a field-dependent yield force.

Stanway, Sproston & Stevens (1987), J. Electrostatics 20(2) 167–184; the MR form with a
command lag as in Spencer et al. (1997), J. Eng. Mech. 123(3) 230–238, Sec. "Bingham
model"::

    F     = c0·vr + fy(u)·tanh(vr / v_eps)
    fy(u) = fy0 + (fy_max − fy0)·u / v_max
    du/dt = (v − u) / tau_s,      u(0) = 0

``sign(vr)`` is regularised as ``tanh(vr/v_eps)`` (``v_eps`` the regularisation velocity
[m/s]; the force reaches 99.5 % of the yield force at ``|vr| = 3·v_eps``), so the force is
smooth and its slope at ``vr = 0`` is ``c0 + fy/v_eps``. ``u`` is the filtered command
[V], ``v`` the command the inverse model sets (:mod:`raildamp.dampers.inverse`). Since
``fy >= 0`` and ``vr·tanh(vr/v_eps) >= 0``, ``F·vr >= 0``: the damper never injects energy.

Default set (railway scale): at the reference motion (10 mm at 2.5 Hz, peak velocity
``v_ref = 0.157 m/s``) the equivalent coefficient ``c0 + fy(u)·tanh(v_ref/v_eps)/v_ref`` is
the paper's ``cmin = 3333`` N·s/m at 0 V (``fy0 = 0``, ``c0 = 3333``) and its ``cmax =
50000`` N·s/m at ``v_max = 2.25`` V: ``fy_max = (50000 − 3333)·v_ref / tanh(v_ref/v_eps)
= 7330.6 N`` with ``v_eps = 0.01`` m/s. The command lag ``tau_s = 0.02`` s is the 10–30 ms
response of an MR damper (Spencer et al. 1997, Fig. 9).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from ..errors import ParameterError
from ..signals import Signal
from .base import register_damper
from .commanded import REFERENCE_VELOCITY_M_S, CommandedDamper
from .inverse import direct_command

# packed parameters
P_C0, P_FY0, P_FY_SLOPE, P_VMAX, P_RATE, P_VEPS, P_INVERSE = range(7)


@jit(forceinline=True)
def bingham_force(c_cmd, d, vr, z, iz, p):
    """``F = c0·vr + fy(u)·tanh(vr/v_eps)`` with the filtered command ``u = z[iz]``."""
    u = min(max(z[iz], 0.0), p[P_VMAX])
    f = p[P_C0] * vr + (p[P_FY0] + p[P_FY_SLOPE] * u) * math.tanh(vr / p[P_VEPS])
    ce = f / vr if abs(vr) > 1e-9 else p[P_C0] + (p[P_FY0] + p[P_FY_SLOPE] * u) / p[P_VEPS]
    return f, ce


@jit(forceinline=True)
def bingham_command(c_cmd, f, vr, p):
    """The command voltage [V] the inverse model (``p[P_INVERSE]``) sets."""
    vmax = p[P_VMAX]
    v = direct_command(p[P_INVERSE], c_cmd, f, vr, vmax)
    if v >= 0.0:
        return v
    # continuous: fy(v)·tanh(vr/v_eps) = (c_cmd − c0)·vr, i.e. fy = (c_cmd − c0)·r with
    # r = vr/tanh(vr/v_eps) (-> v_eps as vr -> 0: the map is smooth through vr = 0)
    x = vr / p[P_VEPS]
    r = p[P_VEPS] * (1.0 + x * x / 3.0) if abs(x) < 1e-4 else vr / math.tanh(x)
    fy = (c_cmd - p[P_C0]) * r
    if p[P_FY_SLOPE] <= 0.0:
        return 0.0
    v = (fy - p[P_FY0]) / p[P_FY_SLOPE]
    return min(max(v, 0.0), vmax)


@jit(forceinline=True)
def bingham_derivatives(c_cmd, d, vr, z, iz, p, dz):
    """``du/dt = (v − u)/tau_s``, ``v`` from the inverse model at the present force."""
    f, ce = bingham_force(c_cmd, d, vr, z, iz, p)
    dz[iz] = (bingham_command(c_cmd, f, vr, p) - z[iz]) * p[P_RATE]


@register_damper
class BinghamDamper(CommandedDamper):
    """Bingham MR damper with a field-dependent yield force and a command lag (see the
    module docstring for the equations, the regularised sign and the default set).

    Parameters
    ----------
    c0 : float
        Viscous (post-yield) coefficient [N·s/m] (default 3333).
    fy0, fy_max : float
        Yield force at 0 V and at ``v_max`` [N] (defaults 0, 7330.6); ``fy_max >= fy0``.
    v_max : float
        Command saturation [V] (default 2.25).
    tau_s : float
        Time constant of the command lag [s] (default 0.02).
    v_eps : float
        Regularisation velocity of ``sign(vr)`` [m/s] (default 0.01).
    inverse : {"continuous", "clipped", "none"}
        How the law's coefficient becomes the command (:mod:`raildamp.dampers.inverse`).
    """

    name = "bingham"
    description = "F = c0·vr + fy(u)·tanh(vr/v_eps), first-order lag of the command u"
    state_signals = (Signal("u", "V", "filtered command voltage"),)
    force = staticmethod(bingham_force)
    derivatives = staticmethod(bingham_derivatives)
    builtin = True
    defaults = {"c0": 3333.0, "fy0": 0.0,
                "fy_max": (50000.0 - 3333.0) * REFERENCE_VELOCITY_M_S
                / math.tanh(REFERENCE_VELOCITY_M_S / 0.01),
                "v_max": 2.25, "tau_s": 0.02, "v_eps": 0.01}
    positive = ("v_max", "tau_s", "v_eps")

    def _validate(self) -> None:
        if self.fy_max < self.fy0:
            raise ParameterError(
                f"bingham damper: cmin > cmax after the inverse model: fy_max "
                f"({self.fy_max:g} N) < fy0 ({self.fy0:g} N)")

    def pack(self, params) -> np.ndarray:
        """``[c0, fy0, fy slope, v_max, 1/τ, v_eps, inverse]`` (SI units, V)."""
        v = self.values
        return np.array([v["c0"], v["fy0"], (v["fy_max"] - v["fy0"]) / v["v_max"], v["v_max"],
                         1.0 / v["tau_s"], v["v_eps"], float(self.inverse_code)])

    def fastest_rate(self, params) -> float:
        """The command lag's rate ``1/τ`` [1/s]."""
        return 1.0 / self.tau_s

    def step_check_coefficients(self, params) -> tuple[float, ...]:
        """The force's slope at ``vr = 0`` at full field, ``c0 + fy_max/v_eps`` [N·s/m]."""
        # the force's slope at vr = 0 with full field: the stiffest damping it applies
        return (self.c0 + self.fy_max / self.v_eps,)

    def equivalent_coefficients(self) -> tuple[float, float]:
        """Equivalent coefficients [N·s/m] at 0 V and at ``v_max``, at the reference velocity."""
        v = REFERENCE_VELOCITY_M_S
        t = math.tanh(v / self.v_eps) / v
        return self.c0 + self.fy0 * t, self.c0 + self.fy_max * t
