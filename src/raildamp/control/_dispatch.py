"""Compiled dispatch from a law id to the built-in law kernels, over a block of lanes.

The engine advances ``LANES`` scenarios of one controller in lock-step; the law is picked
once per call and its (inlined, branch-free) body runs in a loop over the lanes that the
compiler vectorises. One switch is compiled once (and cached) instead of one engine per law.
"""

from .._jit import jit
from .acceleration_driven import add_damping
from .displacement_velocity import dv_damping
from .groundhook import groundhook_damping
from .hybrid_sh_gh import sh_gh_damping
from .mixed_sh_add import sh_add_damping
from .mixed_sh_dv import sh_dv_damping
from .new_displacement_velocity import new_dv_damping
from .new_mixed_sh_dv import new_sh_dv_damping
from .new_skyhook import new_skyhook_damping
from .passive import passive_damping
from .skyhook import skyhook_damping

#: Law ids whose coefficient depends on the carbody acceleration (the mixed laws, ADD).
USES_ACCELERATION = (3, 6, 9, 10)


@jit
def evaluate_lanes(law_id, z, d, vr, v_body, a_body, p, c, n):
    """``z[c + l] = law(z[d + l], z[vr + l], z[v_body + l], z[a_body + l], p)`` for the
    ``n`` lanes of a block (rows of the flat scratch array ``z`` given by their offsets;
    offsets instead of array views keep the engine free of reference counting)."""
    if law_id == 0:
        for i in range(n):
            z[c + i] = passive_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 1:
        for i in range(n):
            z[c + i] = skyhook_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 2:
        for i in range(n):
            z[c + i] = dv_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 3:
        for i in range(n):
            z[c + i] = sh_dv_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 4:
        for i in range(n):
            z[c + i] = new_skyhook_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 5:
        for i in range(n):
            z[c + i] = new_dv_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 6:
        for i in range(n):
            z[c + i] = new_sh_dv_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 7:
        for i in range(n):
            z[c + i] = groundhook_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 8:
        for i in range(n):
            z[c + i] = sh_gh_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    elif law_id == 9:
        for i in range(n):
            z[c + i] = add_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)
    else:
        for i in range(n):
            z[c + i] = sh_add_damping(z[d + i], z[vr + i], z[v_body + i], z[a_body + i], p)


@jit
def evaluate_law(law_id, d, vr, v_body, a_body, p):
    """Scalar form: the coefficient [N·s/m] of built-in law ``law_id`` at one state."""
    if law_id == 0:
        return passive_damping(d, vr, v_body, a_body, p)
    if law_id == 1:
        return skyhook_damping(d, vr, v_body, a_body, p)
    if law_id == 2:
        return dv_damping(d, vr, v_body, a_body, p)
    if law_id == 3:
        return sh_dv_damping(d, vr, v_body, a_body, p)
    if law_id == 4:
        return new_skyhook_damping(d, vr, v_body, a_body, p)
    if law_id == 5:
        return new_dv_damping(d, vr, v_body, a_body, p)
    if law_id == 6:
        return new_sh_dv_damping(d, vr, v_body, a_body, p)
    if law_id == 7:
        return groundhook_damping(d, vr, v_body, a_body, p)
    if law_id == 8:
        return sh_gh_damping(d, vr, v_body, a_body, p)
    if law_id == 9:
        return add_damping(d, vr, v_body, a_body, p)
    return sh_add_damping(d, vr, v_body, a_body, p)
