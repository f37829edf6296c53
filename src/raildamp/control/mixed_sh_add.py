"""Mixed SH–ADD control (Savaresi & Spelta 2007)."""

from .._jit import jit
from ._layout import P_CMAX, P_CMIN, declare, selector_frequency
from .base import ControlLaw, register

#: The selector's slot, 2π·fsa [rad/s] (shared with the other mixed laws' selectors).
P_OMEGA_SEL = declare(selector_frequency(
    "fsa_hz", "selector frequency of mixed SH–ADD (its α/2π)", default=2.0, tune_low=0.3,
    source="raildamp: above the carbody's lateral resonance"))


@jit(forceinline=True)
def sh_add_damping(d, vr, v_body, a_body, p):
    """Mixed skyhook / acceleration-driven damping coefficient (on–off).

    Notes
    -----
    ``c = cmax`` if ``[(ÿ1² − ω²·ẏ1²) ≤ 0 and ẏ1·vr > 0]`` or
    ``[(ÿ1² − ω²·ẏ1²) > 0 and ÿ1·vr > 0]``, else ``cmin``; ``ω = 2π·fsa``. SH below the
    crossover ``fsa``, ADD above; the paper's SH–DV selector (Eq. 6) has this form.

    References
    ----------
    .. [1] Savaresi, S. M.; Spelta, C. Mixed sky-hook and ADD: approaching the filtering
       limits of a semi-active suspension. J. Dyn. Syst. Meas. Control 2007, 129(4), 382–392.
    """
    w = p[P_OMEGA_SEL]
    sky_on = v_body * vr > 0.0
    add_on = a_body * vr > 0.0
    on = sky_on if a_body * a_body - w * w * v_body * v_body <= 0.0 else add_on
    cmin = p[P_CMIN]
    cmax = p[P_CMAX]
    return cmax if on else cmin


LAW = register(ControlLaw(
    name="sh-add", label="mixed SH–ADD", law_id=10, cost_ns=6.0, uses_acceleration=True, kernel=sh_add_damping,
    parameters=("fsa_hz",),
    equation="SH on–off if ÿ1² ≤ (2π·fsa)²·ẏ1², else ADD on–off",
    references=("Savaresi & Spelta (2007), J. Dyn. Syst. Meas. Control 129(4) 382–392",),
    components=("sh", "add"), selector="fsa_hz",
))
