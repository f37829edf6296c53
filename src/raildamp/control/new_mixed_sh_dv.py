"""New mixed SH–DV control (paper Eq. 11): the selector of Eq. 6 over the new laws."""

from .._jit import jit
from ._layout import P_OMEGA_SEL
from .base import ControlLaw, register
from .new_displacement_velocity import new_dv_damping
from .new_skyhook import new_skyhook_damping


@jit(inline="always")
def new_sh_dv_damping(d, vr, v_body, a_body, p):
    """New mixed skyhook / displacement–velocity damping coefficient.

    Notes
    -----
    ``FSn = ÿ1² − ωcn²·ẏ1²``, ``ωcn = 2π·fcn``: ``FSn < 0`` → new SH (Eq. 7–8), otherwise
    new DV (Eq. 9–10). ``fcn`` is the crossover of the new SH and new DV transmissibility
    curves.

    References
    ----------
    .. [1] Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Eq. 11.
    """
    w = p[P_OMEGA_SEL]
    low = new_skyhook_damping(d, vr, v_body, a_body, p)
    high = new_dv_damping(d, vr, v_body, a_body, p)
    return low if a_body * a_body - w * w * v_body * v_body < 0.0 else high


LAW = register(ControlLaw(
    name="new-sh-dv", label="new mixed SH–DV", law_id=6, kernel=new_sh_dv_damping,
    parameters=("csky", "alpha", "alpha_thresholds_m_s", "secondary_stiffness", "beta",
                "beta_thresholds_m_s", "fcn_hz"),
    equation="FSn = ÿ1² − (2π·fcn)²·ẏ1²; FSn < 0 → new SH, else new DV",
    references=("Shiao & Huynh (2024), Eq. 11",), components=("new-sh", "new-dv"),
    selector="fcn_hz",
))
