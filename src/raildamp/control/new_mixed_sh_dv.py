"""New mixed SH–DV control (paper Eq. 11): the selector of Eq. 6 over the new laws."""

from .._jit import jit
from ._layout import (P_ALPHA, P_BETA, P_CMAX, P_CMIN, P_CSKY, P_KS, P_L, P_OMEGA_SEL, P_T,
                      ratio_or_cmin, region_gain)
from .base import ControlLaw, register
from .displacement_velocity import dv_terms
from .skyhook import skyhook_terms


@jit(forceinline=True)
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
    sh = a_body * a_body - w * w * v_body * v_body < 0.0
    # pick the component's numerator and condition, then divide once (the same value as
    # evaluating new SH and new DV and picking one of them)
    speed = abs(v_body)
    alpha = region_gain(speed, p, P_ALPHA, P_T)
    beta = region_gain(speed, p, P_BETA, P_L)
    num_sh, on_sh = skyhook_terms(alpha * p[P_CSKY], vr, v_body)
    num_dv, on_dv = dv_terms(beta * p[P_KS], d, vr)
    numerator = num_sh if sh else num_dv
    on = on_sh if sh else on_dv
    return ratio_or_cmin(numerator, vr, on, p[P_CMIN], p[P_CMAX])


LAW = register(ControlLaw(
    name="new-sh-dv", label="new mixed SH–DV", law_id=6, kernel=new_sh_dv_damping,
    parameters=("csky", "alpha", "alpha_thresholds_m_s", "secondary_stiffness", "beta",
                "beta_thresholds_m_s", "fcn_hz"),
    equation="FSn = ÿ1² − (2π·fcn)²·ẏ1²; FSn < 0 → new SH, else new DV",
    references=("Shiao & Huynh (2024), Eq. 11",), components=("new-sh", "new-dv"),
    selector="fcn_hz",
))
