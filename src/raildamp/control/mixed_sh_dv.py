"""Mixed SH–DV control with a frequency selector (paper Eq. 6)."""

from .._jit import jit
from ._layout import P_CMAX, P_CMIN, P_KS, declare, selector_frequency, ratio_or_cmin
from .base import ControlLaw, register
from .displacement_velocity import dv_damping, dv_terms
from .skyhook import P_CSKY, skyhook_damping, skyhook_terms

#: The selector's slot, 2π·fc [rad/s] (shared with the other mixed laws' selectors).
P_OMEGA_SEL = declare(selector_frequency(
    "fc_hz", "selector frequency of mixed SH–DV", default=None, tune_low=0.5,
    source="the crossover of the SH and DV transmissibility curves (docs/readings.md)"))


@jit(forceinline=True)
def sh_dv_select(v_body, a_body, p):
    """Where the selector of Eq. 6 picks SH: ``FS = ÿ1² − ωc²·ẏ1² < 0``."""
    w = p[P_OMEGA_SEL]
    return a_body * a_body - w * w * v_body * v_body < 0.0


@jit(forceinline=True)
def sh_dv_parts(d, vr, v_body, p):
    """``(SH, DV)``: the two coefficients the selector chooses between at a state (they do
    not depend on ÿ1; the engine evaluates them once per state and selects twice)."""
    return skyhook_damping(d, vr, v_body, 0.0, p), dv_damping(d, vr, v_body, 0.0, p)


@jit(forceinline=True)
def sh_dv_damping(d, vr, v_body, a_body, p):
    """Mixed skyhook / displacement–velocity damping coefficient.

    Notes
    -----
    Frequency selector ``FS = ÿ1² − ωc²·ẏ1²`` with ``ωc = 2π·fc``: ``FS < 0`` → SH (Eq. 4),
    ``FS ≥ 0`` → DV (Eq. 5). For a harmonic carbody motion ``|ÿ1| = ω|ẏ1|``, so SH acts
    below ``fc`` and DV above it (on average: on a pure sine FS changes sign within each
    cycle). ``fc`` is the crossover of the SH and DV transmissibility curves. The selector
    has the form of Savaresi & Spelta's SH–ADD.

    References
    ----------
    .. [1] Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Eq. 6.
    """
    sh = sh_dv_select(v_body, a_body, p)
    # pick the component's numerator and condition, then divide once (the same value as
    # evaluating SH and DV and picking one of them)
    num_sh, on_sh = skyhook_terms(p[P_CSKY], vr, v_body)
    num_dv, on_dv = dv_terms(p[P_KS], d, vr)
    numerator = num_sh if sh else num_dv
    on = on_sh if sh else on_dv
    return ratio_or_cmin(numerator, vr, on, p[P_CMIN], p[P_CMAX])


LAW = register(ControlLaw(
    name="sh-dv", label="mixed SH–DV", law_id=3, cost_ns=8.5, uses_acceleration=True,
    split=(sh_dv_parts, sh_dv_select), kernel=sh_dv_damping,
    parameters=("csky", "secondary_stiffness", "fc_hz"),
    equation="FS = ÿ1² − (2π·fc)²·ẏ1²; FS < 0 → SH, else DV",
    references=("Shiao & Huynh (2024), Eq. 6",), components=("sh", "dv"), selector="fc_hz",
))
