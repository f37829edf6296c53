"""New displacement–velocity control with velocity-region coefficients (paper Eq. 9–10)."""

from .._jit import jit
from ._layout import (P_CMAX, P_CMIN, P_KS, declare, few_regions_variant, velocity_schedule,
                      scaled_region_gain)
from .base import ControlLaw, register
from .displacement_velocity import dv_gain

_GAINS, _THRESHOLDS = velocity_schedule(
    "beta", "ks", gains=(1.0, 1.25, 1.5, 1.75, 2.0), thresholds=(0.0075, 0.025, 0.05, 0.1), tune_high=4.0,
    source="raildamp's reading of Shiao & Huynh (2024), Eq. 10 (docs/readings.md)")
P_BETA = declare(_GAINS)
P_BETA_THRESHOLDS = declare(_THRESHOLDS)


@jit(forceinline=True)
def new_dv_damping(d, vr, v_body, a_body, p):
    """New displacement–velocity damping coefficient.

    Notes
    -----
    ``c = clip(−β·ks·d/vr)`` when ``d·vr < 0``, else ``cmin``, with ``β`` picked by the
    carbody speed ``|ẏ1|`` in five regions split at ``L = (0.0075, 0.025, 0.05, 0.1)`` m/s
    (borders belong to the lower region). Default ``β = (1, 1.25, 1.5, 1.75, 2)`` (the
    project's reading, ``docs/readings.md``, "Open points and the defaults": the paper's
    Fig. 5 gives only ×1.75 near the 2nd and ×2 near the 1st resonance).

    References
    ----------
    .. [1] Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Eq. 9–10 and Fig. 5.
    """
    stiffness = scaled_region_gain(abs(v_body), p, P_BETA, P_BETA_THRESHOLDS, p[P_KS])  # β·ks
    return dv_gain(stiffness, d, vr, p[P_CMIN], p[P_CMAX])


LAW = register(ControlLaw(
    name="new-dv", label="new DV", law_id=5, cost_ns=8.5, region_schedules=True,
    few_regions=lambda: (few_regions_variant(new_dv_damping), None), kernel=new_dv_damping,
    parameters=("secondary_stiffness", "beta", "beta_thresholds_m_s"),
    equation="c = clip(−β(|ẏ1|)·ks·d/vr) if d·vr < 0 else cmin",
    references=("Shiao & Huynh (2024), Eq. 9–10, Fig. 5",),
))
