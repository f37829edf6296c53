"""The built-in law kernels by id, and a scalar dispatch over them.

The engine compiles one block kernel per law (``simulate._kernel.block_kernel``) with the
law's scalar kernel inlined into its lane loop, so there is no switch in the inner loop.
"""

from .._jit import jit
from .acceleration_driven import add_damping
from .displacement_velocity import dv_damping
from .groundhook import groundhook_damping
from .hybrid_sh_gh import sh_gh_damping
from .mixed_sh_add import sh_add_damping
from .mixed_sh_dv import sh_dv_damping, sh_dv_parts, sh_dv_select
from .new_displacement_velocity import new_dv_damping
from .new_mixed_sh_dv import new_sh_dv_damping, new_sh_dv_parts, new_sh_dv_select
from .new_skyhook import new_skyhook_damping
from .passive import passive_damping
from .skyhook import skyhook_damping

#: Scalar kernel of each built-in law, indexed by its ``law_id``.
LAW_KERNELS = (passive_damping, skyhook_damping, dv_damping, sh_dv_damping,
               new_skyhook_damping, new_dv_damping, new_sh_dv_damping, groundhook_damping,
               sh_gh_damping, add_damping, sh_add_damping)

#: Law ids whose coefficient depends on the carbody acceleration (the mixed laws, ADD).
USES_ACCELERATION = (3, 6, 9, 10)

#: Law ids whose coefficient depends on velocity-region schedules (new SH, new DV, new
#: mixed SH–DV): the engine has a faster variant for schedules of few regions.
REGION_LAWS = (4, 5, 6)

#: Selector laws as ``(parts, select)``: ``parts(d, vr, v_body, p)`` gives the two
#: coefficients, ``select(v_body, a_body, p)`` is True for the first. The law equals
#: ``parts[0] if select else parts[1]``; the engine evaluates the parts once per state and
#: selects with the acceleration held before and after the step.
SPLIT_LAWS = {3: (sh_dv_parts, sh_dv_select), 6: (new_sh_dv_parts, new_sh_dv_select)}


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
