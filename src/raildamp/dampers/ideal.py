"""The ideal damper: the coefficient follows the law instantly and exactly (the paper's)."""

from __future__ import annotations

from .._jit import jit
from .base import DamperModel, register_damper


@jit(forceinline=True)
def ideal_force(c_cmd, d, vr, z, iz, p):
    """``F = c·vr``: the coefficient is the law's clipped output, applied at once."""
    return c_cmd * vr, c_cmd


@jit(forceinline=True)
def ideal_derivatives(c_cmd, d, vr, z, iz, p, dz):
    """No states of its own."""
    return None


@register_damper
class IdealDamper(DamperModel):
    """``F = c·vr`` with ``c`` the law's clipped output (Shiao & Huynh 2024, Sec. 2)."""

    name = "ideal"
    description = "F = c·vr, c the law's clipped output, applied instantly"
    force = staticmethod(ideal_force)
    derivatives = staticmethod(ideal_derivatives)
    builtin = True

    def __init__(self) -> None:
        pass
