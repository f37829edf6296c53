"""New skyhook control with velocity-region contribution coefficients (paper Eq. 7–8)."""

from .._jit import jit
from ._layout import (P_CMAX, P_CMIN, declare, few_regions_variant, velocity_schedule,
                      scaled_region_gain)
from .base import ControlLaw, register
from .skyhook import P_CSKY, skyhook_gain

_GAINS, _THRESHOLDS = velocity_schedule(
    "alpha", "csky", gains=(1.0, 3.0, 6.0, 8.0), thresholds=(0.0075, 0.025, 0.1), tune_high=16.0,
    source="raildamp's reading of Shiao & Huynh (2024), Eq. 8 (docs/readings.md)")
P_ALPHA = declare(_GAINS)
P_ALPHA_THRESHOLDS = declare(_THRESHOLDS)


@jit(forceinline=True)
def new_skyhook_damping(d, vr, v_body, a_body, p):
    """New skyhook damping coefficient.

    Notes
    -----
    ``c = clip(α·csky·ẏ1/vr)`` when ``ẏ1·vr ≥ 0``, else ``cmin``, where the contribution
    coefficient ``α`` is picked by the carbody speed ``|ẏ1|``: ``|ẏ1| ≤ T1 → α1``,
    ``T1 < |ẏ1| ≤ T2 → α2``, ``T2 < |ẏ1| ≤ T3 → α3``, ``|ẏ1| > T3 → α4``. Defaults (the
    project's reading, ``docs/readings.md``, "Open points and the defaults"):
    ``T = (0.0075, 0.025, 0.1)`` m/s, ``α = (1, 3, 6, 8)`` (α2 is not stated in the paper).
    With ``csky = cmax`` conventional SH already saturates whenever
    ``ẏ1/vr ≥ 1``; α > 1 acts where that ratio is below 1, near the bogie mode.

    References
    ----------
    .. [1] Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Eq. 7–8 and Fig. 2.
    """
    gain = scaled_region_gain(abs(v_body), p, P_ALPHA, P_ALPHA_THRESHOLDS, p[P_CSKY])  # α·csky
    return skyhook_gain(gain, vr, v_body, p[P_CMIN], p[P_CMAX])


LAW = register(ControlLaw(
    name="new-sh", label="new SH", law_id=4, cost_ns=8.5, region_schedules=True,
    few_regions=lambda: (few_regions_variant(new_skyhook_damping), None), kernel=new_skyhook_damping,
    parameters=("csky", "alpha", "alpha_thresholds_m_s"),
    equation="c = clip(α(|ẏ1|)·csky·ẏ1/vr) if ẏ1·vr ≥ 0 else cmin",
    references=("Shiao & Huynh (2024), Eq. 7–8, Fig. 2",),
))
