"""New mixed SH–DV control (paper Eq. 11): the selector of Eq. 6 over the new laws."""

from .._jit import jit
from ._layout import (P_CMAX, P_CMIN, P_KS, declare, selector_frequency,
                      few_regions_variant, ratio_or_cmin, scaled_region_gain)
from .base import ControlLaw, register
from .displacement_velocity import dv_terms
from .new_displacement_velocity import P_BETA, P_BETA_THRESHOLDS, new_dv_damping
from .new_skyhook import P_ALPHA, P_ALPHA_THRESHOLDS, new_skyhook_damping
from .skyhook import P_CSKY, skyhook_terms

#: The selector's slot, 2π·fcn [rad/s] (shared with the other mixed laws' selectors).
P_OMEGA_SEL = declare(selector_frequency(
    "fcn_hz", "selector frequency of new mixed SH–DV", default=None, tune_low=0.5,
    source="the crossover of the new SH and new DV transmissibility curves (docs/readings.md)"))


@jit(forceinline=True)
def new_sh_dv_select(v_body, a_body, p):
    """Where the selector of Eq. 11 picks new SH: ``FSn = ÿ1² − ωcn²·ẏ1² < 0``."""
    w = p[P_OMEGA_SEL]
    return a_body * a_body - w * w * v_body * v_body < 0.0


@jit(forceinline=True)
def new_sh_dv_parts(d, vr, v_body, p):
    """``(new SH, new DV)``: the two coefficients the selector chooses between at a state
    (they do not depend on ÿ1; the engine evaluates them once per state, selects twice)."""
    return (new_skyhook_damping(d, vr, v_body, 0.0, p),
            new_dv_damping(d, vr, v_body, 0.0, p))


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
    sh = new_sh_dv_select(v_body, a_body, p)
    # pick the component's numerator and condition, then divide once (the same value as
    # evaluating new SH and new DV and picking one of them)
    speed = abs(v_body)
    num_sh, on_sh = skyhook_terms(scaled_region_gain(speed, p, P_ALPHA, P_ALPHA_THRESHOLDS, p[P_CSKY]), vr,
                                  v_body)  # α·csky
    num_dv, on_dv = dv_terms(scaled_region_gain(speed, p, P_BETA, P_BETA_THRESHOLDS, p[P_KS]), d, vr)  # β·ks
    numerator = num_sh if sh else num_dv
    on = on_sh if sh else on_dv
    return ratio_or_cmin(numerator, vr, on, p[P_CMIN], p[P_CMAX])


def _few_regions():
    """The law and its parts with the 5-slot region search (the component laws' variants
    inside the parts)."""
    sh = few_regions_variant(new_skyhook_damping)
    dv = few_regions_variant(new_dv_damping)
    parts = few_regions_variant(new_sh_dv_parts, new_skyhook_damping=sh, new_dv_damping=dv)
    return few_regions_variant(new_sh_dv_damping), (parts, new_sh_dv_select)


LAW = register(ControlLaw(
    name="new-sh-dv", label="new mixed SH–DV", law_id=6, kernel=new_sh_dv_damping,
    cost_ns=12.0, uses_acceleration=True, region_schedules=True,
    split=(new_sh_dv_parts, new_sh_dv_select), few_regions=_few_regions,
    parameters=("csky", "alpha", "alpha_thresholds_m_s", "secondary_stiffness", "beta",
                "beta_thresholds_m_s", "fcn_hz"),
    equation="FSn = ÿ1² − (2π·fcn)²·ẏ1²; FSn < 0 → new SH, else new DV",
    references=("Shiao & Huynh (2024), Eq. 11",), components=("new-sh", "new-dv"),
    selector="fcn_hz",
))
