"""The modified Bouc–Wen MR damper of Spencer, Dyke, Sain & Carlson (1997).

Spencer, B.F.; Dyke, S.J.; Sain, M.K.; Carlson, J.D. Phenomenological model for
magnetorheological dampers. J. Eng. Mech. 1997, 123(3), 230–238, Eqs. (9)–(14)::

    F  = c1·ẏ + k1·(x − x0)
    ż  = −γ·|ẋ − ẏ|·z·|z|^(n−1) − β·(ẋ − ẏ)·|z|^n + A·(ẋ − ẏ)
    ẏ  = [α·z + c0·ẋ + k0·(x − y)] / (c0 + c1)
    α  = α_a + α_b·u,   c1 = c1a + c1b·u,   c0 = c0a + c0b·u
    u̇  = −η·(u − v)

``x = d`` and ``ẋ = vr`` are the relative displacement and velocity across the damper, ``z``
[m] the evolutionary (hysteretic) variable, ``y`` [m] the internal displacement, ``u`` [V]
the filtered command and ``v`` [V] the command the inverse model sets
(:mod:`raildamp.dampers.inverse`), saturated to ``[0, v_max]``. All states start at 0.
``k1·(x − x0)`` is the accumulator: at ``x = 0`` it is a constant force ``−k1·x0``.

Parameters carry the literature's names in SI units (N, m, s, V): ``c0a, c0b, k0, c1a, c1b,
k1, x0, alpha_a, alpha_b, gamma, beta, a`` (= A), ``n, eta`` and ``v_max``.

**Default set: Spencer's identified set scaled to railway size.** Spencer et al. (1997)
identified, for a 0–2.25 V damper of about 1.5 kN (Table 1, converted to SI): c0a = 2100
N·s/m, c0b = 350 N·s/(m·V), k0 = 4690 N/m, c1a = 28300 N·s/m, c1b = 295 N·s/(m·V), k1 = 500
N/m, x0 = 0.143 m, α_a = 14000 N/m, α_b = 69500 N/(m·V), γ = β = 3.63e6 m⁻², A = 301, n = 2,
η = 190 s⁻¹. Scaled:

- every force parameter of the model at 0 V (c0a, k0, c1a, k1, α_a) is multiplied by
  ``S_a``; if every force parameter is multiplied by one factor, ẏ and z are unchanged and
  the force scales by exactly that factor;
- the field-dependent parts (c0b, c1b, α_b) are multiplied by ``S_b``;
- the kinematic parameters (x0, γ, β, A, n), η and v_max = 2.25 V are Spencer's.

``S_a`` and ``S_b`` make the equivalent coefficient (:meth:`DamperLoop.equivalent_coefficient`:
``(F(+v̂) − F(−v̂))/(2v̂)`` over the 4th cycle of ``x = X·sin(2πft)``) at the reference motion
``X = 10 mm, f = 2.5 Hz`` (``v̂ = 0.157 m/s``) equal the paper's range: 3333 N·s/m at 0 V
and 50000 N·s/m at 2.25 V. Spencer's own set gives 2491.8 and 8978.6 N·s/m there, so
``S_a = 3333 / 2491.8 = 1.3376`` (exact: the 0 V force scales linearly) and ``S_b = 18.300``
(solved numerically: at 2.25 V the force is not linear in ``S_b``).
:func:`spencer_scaled_defaults` recomputes both; ``tests/test_dampers.py`` checks the
result.

**Stiffness, and how the states are integrated.** The hysteretic variable yields within
``z_max/A ≈ 21 µm`` of relative motion (``z_max = (A/(γ+β))^(1/n)``), so its rate is
``∂ż/∂z ≈ (γ+β)·n·z_max^(n−1)·|ẋ−ẏ|``, proportional to the velocity across the damper: about
1.4e4 s⁻¹ at 0.157 m/s and 2e6 s⁻¹ at the 22 m/s the paper's grid reaches near 14.6 Hz; the
pre-yield coupling through ẏ adds ``A·α/(c0 + c1)`` (1.3e4 s⁻¹ at 2.25 V). Explicit RK4
of these states with the body's would need ``dt`` of 1e-6 s. So the damper advances its
states itself (``advances_states``; :func:`bouc_wen_advance`), outside the body's RK4:

- over an interval ``h`` (a stage's offset in the step, or the whole step at its end) along
  the cubic Hermite path through the relative motion ``(x, ẋ)`` at its two ends (``ẋ`` is
  the path's own derivative, so ``x`` and ``ẋ`` stay consistent inside the interval), the
  law's coefficient going linearly between its values at the ends;
- in sub-steps of the two-stage Rosenbrock method ROS2 of Verwer, Spee, Blom & Hundsdorfer
  (1999, SIAM J. Sci. Comput. 20(4) 1456–1480), with the scalar Jacobian ``∂ż/∂z`` (its
  stable part, ``min(∂ż/∂z, 0)``) on ``z`` and explicit on ``y`` and ``u``, which are not
  stiff (``k0/(c0+c1) ≈ 0.1 s⁻¹``, ``η·dt = 0.19``). ROS2 is second order for any Jacobian
  (a W-method) and L-stable with the exact one: a sub-step far longer than ``1/rate``
  relaxes ``z`` onto its yield plateau instead of oscillating;
- the sub-step length follows the local error: the embedded first-order solution gives an
  estimate (filtered once by ``(1 − γh·∂ż/∂z)⁻¹``, as for stiff problems), held below
  ``tolerance·z_max`` on ``z`` and ``tolerance·(z_max + |y|)`` on ``y``. Long sub-steps on
  the plateaus and through pre-yield, short ones through the yield transitions; the last
  sub-step is kept as the next interval's first guess (state ``h_substep``);
- ``|z| <= z_max`` is invariant for ``γ >= 0`` (and states start at 0); a sub-step is
  clipped to it.

The accuracy is measured in ``tests/test_bouc_wen_substeps.py`` against ``solve_ivp``
(Radau, rtol 1e-10) on loops from 0.16 to 22 m/s at 0–2.25 V: with the default ``tolerance``
of 1e-4 the energy per cycle at dt = 1 ms and 0.5 ms is within 0.03 % of the reference.
An interval that would need more than ``max_substeps`` sub-steps is finished in one
(L-stable) sub-step and marked (state ``shortfall``); :meth:`BoucWenDamper.check_final_states`
then refuses the run (:class:`~raildamp.errors.StepSizeError`, naming the ``dt`` and the
``max_substeps`` that work) instead of returning it.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from ..errors import StepSizeError
from ..signals import Signal
from .base import register_damper
from .commanded import CommandedDamper
from .inverse import direct_command

#: Spencer et al. (1997), Table 1, in SI units (N, m, s, V).
SPENCER_1997 = {"c0a": 2100.0, "c0b": 350.0, "k0": 4690.0, "c1a": 28300.0, "c1b": 295.0,
                "k1": 500.0, "x0": 0.143, "alpha_a": 14000.0, "alpha_b": 69500.0,
                "gamma": 3.63e6, "beta": 3.63e6, "a": 301.0, "n": 2.0, "eta": 190.0,
                "v_max": 2.25}

#: The 0 V force parameters and the field-dependent ones (scaled by S_a and S_b).
_SCALE_A = ("c0a", "k0", "c1a", "k1", "alpha_a")
_SCALE_B = ("c0b", "c1b", "alpha_b")

#: The scale factors of the default set (see the module docstring; recomputed by
#: :func:`spencer_scaled_defaults`, checked in the tests).
SCALE_A = 1.3375783
SCALE_B = 18.299985

# packed parameters
(P_C0A, P_C0B, P_K0, P_C1A, P_C1B, P_K1, P_X0, P_AA, P_AB, P_GAMMA, P_BETA, P_A, P_N, P_ETA,
 P_VMAX, P_INVERSE, P_HYST, P_ZCLIP, P_MAXSUB, P_TOL, P_ZTOL) = range(21)
_ORDER = ("c0a", "c0b", "k0", "c1a", "c1b", "k1", "x0", "alpha_a", "alpha_b", "gamma", "beta",
          "a", "n", "eta", "v_max")

#: ``|λ|·h`` of the first sub-step of a run, at the bound on the damper's fastest rate over
#: the interval (later sub-steps follow the local error).
SUBSTEP_RATE_DT = 8.0
#: ROS2's γ (Verwer, Spee, Blom & Hundsdorfer 1999): L-stable for the exact Jacobian.
_ROS2_GAMMA = 1.0 + 1.0 / math.sqrt(2.0)


def scaled(scale_a: float, scale_b: float, base: dict | None = None) -> dict:
    """``base`` (Spencer's set) with the 0 V force parameters times ``scale_a`` and the
    field-dependent ones times ``scale_b``."""
    out = dict(SPENCER_1997 if base is None else base)
    for k in _SCALE_A:
        out[k] *= scale_a
    for k in _SCALE_B:
        out[k] *= scale_b
    return out


@jit(forceinline=True)
def _parts(d, vr, z, iz, p):
    """``(u, c0, c1, ẏ)`` at the present states."""
    u = min(max(z[iz + 2], 0.0), p[P_VMAX])
    c0 = p[P_C0A] + p[P_C0B] * u
    c1 = p[P_C1A] + p[P_C1B] * u
    alpha = p[P_AA] + p[P_AB] * u
    ydot = (alpha * z[iz] + c0 * vr + p[P_K0] * (d - z[iz + 1])) / (c0 + c1)
    return u, c0, c1, ydot


@jit(forceinline=True)
def bouc_wen_force(c_cmd, d, vr, z, iz, p):
    """``F = c1·ẏ + k1·(x − x0)`` at the states ``(z, y, u) = z[iz:iz + 3]``."""
    u, c0, c1, ydot = _parts(d, vr, z, iz, p)
    f = c1 * ydot + p[P_K1] * (d - p[P_X0])
    ce = f / vr if abs(vr) > 1e-9 else c_cmd
    return f, ce


@jit(forceinline=True)
def bouc_wen_command(c_cmd, f, d, vr, z, iz, p):
    """The command voltage [V] the inverse model (``p[P_INVERSE]``) sets."""
    return _command(c_cmd, f, d, vr, z[iz], z[iz + 1], p)


@jit(forceinline=True)
def _command(c_cmd, f, d, vr, zz, yy, p):
    """:func:`bouc_wen_command` at the scalar states ``z = zz``, ``y = yy``."""
    vmax = p[P_VMAX]
    v = direct_command(p[P_INVERSE], c_cmd, f, vr, vmax)
    if v >= 0.0:
        return v
    f_des = c_cmd * vr
    # continuous: F(v) = c1(v)·N(v)/D(v) + k1(x − x0) at the present z, y, with N, D linear
    # in v: solve c1(v)·N(v) − G·D(v) = 0 (G = F_des − k1(x − x0)) on [0, v_max]
    g = f_des - p[P_K1] * (d - p[P_X0])
    n0 = p[P_AA] * zz + p[P_C0A] * vr + p[P_K0] * (d - yy)
    n1 = p[P_AB] * zz + p[P_C0B] * vr
    d0 = p[P_C0A] + p[P_C1A]
    d1 = p[P_C0B] + p[P_C1B]
    qa = p[P_C1B] * n1
    qb = p[P_C1A] * n1 + p[P_C1B] * n0 - g * d1
    qc = p[P_C1A] * n0 - g * d0
    best = -1.0
    if abs(qa) > 1e-12 * (abs(qb) + abs(qc)) * (1.0 + vmax):
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            s = math.sqrt(disc)
            # the numerically stable pair of roots
            qq = -0.5 * (qb + s) if qb >= 0.0 else -0.5 * (qb - s)
            r1 = qq / qa
            r2 = qc / qq if qq != 0.0 else r1
            for r in (r1, r2):
                if 0.0 <= r <= vmax and (best < 0.0 or r < best):
                    best = r
    elif qb != 0.0:
        r = -qc / qb
        if 0.0 <= r <= vmax:
            best = r
    if best >= 0.0:
        return best
    # not reachable: the end of the range whose force is nearer
    f0 = p[P_C1A] * n0 / d0
    f1 = (p[P_C1A] + p[P_C1B] * vmax) * (n0 + n1 * vmax) / (d0 + d1 * vmax)
    return 0.0 if abs(f0 - g) <= abs(f1 - g) else vmax


@jit(forceinline=True)
def bouc_wen_rates(c_cmd, d, vr, zz, yy, uu, p):
    """``(ż, ẏ, u̇, ∂ż/∂z)`` at the states ``(zz, yy, uu)`` (scalars) and the motion
    ``(d, vr)``; ``∂ż/∂z`` includes the pre-yield coupling through ``ẏ``."""
    u = min(max(uu, 0.0), p[P_VMAX])
    c0 = p[P_C0A] + p[P_C0B] * u
    c1 = p[P_C1A] + p[P_C1B] * u
    alpha = p[P_AA] + p[P_AB] * u
    s = c0 + c1
    ydot = (alpha * zz + c0 * vr + p[P_K0] * (d - yy)) / s
    f = c1 * ydot + p[P_K1] * (d - p[P_X0])
    w = vr - ydot
    az = abs(zz)
    n = p[P_N]
    zn1 = az if n == 2.0 else az ** (n - 1.0)
    sw = 1.0 if w >= 0.0 else -1.0
    sz = 1.0 if zz >= 0.0 else -1.0
    g = p[P_A] - p[P_BETA] * zn1 * az - p[P_GAMMA] * sw * zz * zn1  # ż = w·g
    dzdz = -alpha / s * g - n * zn1 * (p[P_BETA] * w * sz + p[P_GAMMA] * abs(w))
    # the command the inverse model sets, from the present force (its own 3 states)
    v = _command(c_cmd, f, d, vr, zz, yy, p)
    return w * g, ydot, -p[P_ETA] * (uu - v), dzdz


@jit(forceinline=True)
def bouc_wen_derivatives(c_cmd, d, vr, z, iz, p, dz):
    """``ż, ẏ, u̇`` as ordinary ODE states (the explicit form of the model, for a reference
    integration; the engine advances the states with :func:`bouc_wen_advance`)."""
    zd, yd, ud, _ = bouc_wen_rates(c_cmd, d, vr, z[iz], z[iz + 1], z[iz + 2], p)
    dz[iz] = zd
    dz[iz + 1] = yd
    dz[iz + 2] = ud


@jit(forceinline=True)
def _hermite(d0, vr0, d1, vr1, h, s):
    """The cubic Hermite path through ``(d0, vr0)`` and ``(d1, vr1)`` over a time ``h``, at
    the fraction ``s`` of it: ``(x, ẋ)``."""
    s2 = s * s
    s3 = s2 * s
    x = ((2.0 * s3 - 3.0 * s2 + 1.0) * d0 + (s3 - 2.0 * s2 + s) * h * vr0
         + (3.0 * s2 - 2.0 * s3) * d1 + (s3 - s2) * h * vr1)
    xd = ((6.0 * s2 - 6.0 * s) * (d0 - d1) / h + (3.0 * s2 - 4.0 * s + 1.0) * vr0
          + (3.0 * s2 - 2.0 * s) * vr1)
    return x, xd


@jit(forceinline=True)
def _pre_yield_rate(u, p):
    """``A·α/(c0 + c1)`` at the command ``u`` [1/s]."""
    u = min(max(u, 0.0), p[P_VMAX])
    return p[P_A] * (p[P_AA] + p[P_AB] * u) / (p[P_C0A] + p[P_C1A] + (p[P_C0B] + p[P_C1B]) * u)


@jit(forceinline=True)
def bouc_wen_substeps(d0, vr0, d1, vr1, h, u0, p):
    """Sub-steps the interval needs: ``ceil(λ·h / SUBSTEP_RATE_DT)`` with ``λ`` a bound on
    the fastest rate of the damper's states along the path (module docstring)."""
    mean = (d1 - d0) / h
    vbound = max(abs(vr0), abs(vr1)) + 1.5 * abs(mean - 0.5 * (vr0 + vr1))
    u_hi = u0 + p[P_ETA] * h * p[P_VMAX]  # u cannot rise faster than η·v_max
    rate = (p[P_HYST] * vbound + max(_pre_yield_rate(u0, p), _pre_yield_rate(u_hi, p))
            + p[P_ETA])
    return max(1.0, math.ceil(rate * h / SUBSTEP_RATE_DT))


@jit(forceinline=True)
def bouc_wen_advance(c_a, c_b, d0, vr0, d1, vr1, h, z, iz, p):
    """Advance the states ``z[iz:iz + 5]`` over the time ``h`` along the cubic Hermite path
    from ``(d0, vr0)`` to ``(d1, vr1)``, the law's coefficient going linearly from ``c_a``
    to ``c_b``: ROS2 sub-steps with the Jacobian ``∂ż/∂z``, their length set by the local
    error (module docstring). ``z[iz + 3]`` keeps the largest shortfall (> 1: an interval
    needed more than ``max_substeps``), ``z[iz + 4]`` the last sub-step, the next guess."""
    zz = z[iz]
    yy = z[iz + 1]
    uu = z[iz + 2]
    h_try = z[iz + 4]
    if not h_try > 0.0:  # the first interval: from the bound on the rate
        h_try = h / bouc_wen_substeps(d0, vr0, d1, vr1, h, uu, p)
    gam = _ROS2_GAMMA
    zclip = p[P_ZCLIP]
    tol_z = p[P_TOL] * p[P_ZTOL]
    max_sub = p[P_MAXSUB]
    t = 0.0
    count = 0.0
    xa, xda = _hermite(d0, vr0, d1, vr1, h, 0.0)
    while t < h:
        last = h_try >= h - t
        hs = h - t if last else h_try
        if count >= max_sub:  # refused by check_final_states; finish stably
            # the sub-steps needed, projected at the present sub-step length
            shortfall = 1.0 + (h - t) / (h_try * max_sub)
            if shortfall > z[iz + 3]:
                z[iz + 3] = shortfall
            hs = h - t
            last = True
        sb = 1.0 if last else (t + hs) / h
        sa = t / h
        xb, xdb = _hermite(d0, vr0, d1, vr1, h, sb)
        ca = c_a + (c_b - c_a) * sa
        cb = c_a + (c_b - c_a) * sb
        kz, ky, ku, jac = bouc_wen_rates(ca, xa, xda, zz, yy, uu, p)
        wi = 1.0 / (1.0 - gam * hs * min(jac, 0.0))
        kz *= wi
        fz, fy, fu, _ = bouc_wen_rates(cb, xb, xdb, zz + hs * kz, yy + hs * ky, uu + hs * ku, p)
        lz = (fz - 2.0 * kz) * wi
        # the embedded first-order solution is x + hs·k1: the error estimate is the rest
        err = max(abs(0.5 * hs * (kz + lz) * wi) / tol_z,
                  abs(0.5 * hs * (fy - ky)) / (tol_z + p[P_TOL] * abs(yy)))
        count += 1.0
        if err <= 1.0 or count >= max_sub:
            zz += hs * (1.5 * kz + 0.5 * lz)
            yy += hs * (0.5 * ky + 0.5 * fy)
            uu += hs * (0.5 * ku + 0.5 * fu)
            # |z| <= z_max is invariant for γ >= 0: keep a long sub-step inside it
            zz = min(max(zz, -zclip), zclip)
            t = h if last else t + hs
            xa = xb
            xda = xdb
        # the next sub-step from the error (second order: the square root)
        grow = 0.9 / math.sqrt(err) if err > 1e-12 else 4.0
        h_try = hs * min(4.0, max(0.2, grow))
    z[iz] = zz
    z[iz + 1] = yy
    z[iz + 2] = uu
    z[iz + 4] = h_try


@jit(forceinline=True)
def _no_derivatives(c_cmd, d, vr, z, iz, p, dz):
    """The states are advanced by :func:`bouc_wen_advance`, not by the body's RK4."""
    return None


#: Ranges of the settings and rates that bound a run's work: (lowest, highest, why). Inside
#: them a sub-step count stays within ``max_substeps`` and a run ends in minutes.
LIMITS = {
    "tolerance": (1e-8, 0.5, "the sub-steps' local error; 1e-4 by default"),
    "max_substeps": (1.0, 1e6, "sub-steps per step; 4000 by default"),
    "eta": (1e-3, 1e5, "the command filter's rate [1/s]: MR dampers' are 50-200 1/s"),
}


@register_damper
class BoucWenDamper(CommandedDamper):
    """Modified Bouc–Wen MR damper (Spencer et al. 1997), see the module docstring for the
    equations, the default set and its scaling, and how its states are integrated.

    Parameters
    ----------
    c0a, c0b, k0, c1a, c1b, k1, x0, alpha_a, alpha_b, gamma, beta, a, n, eta : float
        The model's parameters under the literature's names (N, m, s, V); ``a`` is ``A``.
    v_max : float
        Command saturation [V] (default 2.25).
    tolerance : float
        Local error per sub-step of the damper's states, relative to ``z_max`` (default
        1e-4; see the module docstring for what it buys).
    max_substeps : float
        Most sub-steps (tried) of the damper's states per interval (default 4000; the
        paper's grid needs between 400 and 600 at dt = 1 ms); a run that needs more is
        refused.
    inverse : {"continuous", "clipped", "none"}
        How the law's coefficient becomes the command (:mod:`raildamp.dampers.inverse`).
    """

    name = "bouc-wen"
    description = "modified Bouc–Wen MR damper (Spencer et al. 1997), states z, y, u"
    state_signals = (Signal("z", "m", "evolutionary variable"),
                     Signal("y", "m", "internal displacement"),
                     Signal("u", "V", "filtered command voltage"),
                     Signal("shortfall", "-", "> 1: an interval needed more than max_substeps"),
                     Signal("h_substep", "s", "the last sub-step"))
    force = staticmethod(bouc_wen_force)
    derivatives = staticmethod(_no_derivatives)
    advance = staticmethod(bouc_wen_advance)
    advances_states = True
    builtin = True
    defaults = {**scaled(SCALE_A, SCALE_B), "tolerance": 1e-4, "max_substeps": 4000.0}
    positive = ("c0a", "c1a", "a", "n", "eta", "v_max", "tolerance", "max_substeps")

    def _validate(self) -> None:
        from ..errors import ParameterError

        for name, (low, high, why) in LIMITS.items():
            value = getattr(self, name)
            if not low <= value <= high:
                raise ParameterError(f"bouc-wen {name} must lie in [{low:g}, {high:g}] ({why}), "
                                     f"got {value!r}")
        if self.n < 1.0:
            raise ParameterError(f"bouc-wen n must be >= 1, got {self.n!r}")
        if self.gamma + self.beta <= 0.0:
            raise ParameterError("bouc-wen gamma + beta must be positive")
        if self.max_substeps != int(self.max_substeps):
            raise ParameterError(f"bouc-wen max_substeps must be a whole number, got "
                                 f"{self.max_substeps!r}")

    def pack(self, params) -> np.ndarray:
        """The model's parameters (literature order), the inverse code and the design velocity."""
        v = self.values
        zclip = self.z_max if self.gamma >= 0.0 else math.inf
        return np.array([v[k] for k in _ORDER] + [float(self.inverse_code), self.hysteretic_gain,
                                                  zclip, v["max_substeps"], v["tolerance"],
                                                  self.z_max])

    @property
    def z_max(self) -> float:
        """The yield value of ``z``: ``(A/(γ+β))^(1/n)`` [m]."""
        return (self.a / (self.gamma + self.beta)) ** (1.0 / self.n)

    @property
    def hysteretic_gain(self) -> float:
        """``(γ+β)·n·z_max^(n−1)`` [1/m]: the hysteretic rate per unit relative velocity."""
        return (self.gamma + self.beta) * self.n * self.z_max ** (self.n - 1.0)

    def motion_rate(self, params, velocity_m_s: float) -> float:
        """The fastest rate of the damper's states [1/s] at relative velocities up to
        ``velocity_m_s``: the hysteretic variable's (proportional to the velocity), the
        pre-yield rate ``A·α/(c0 + c1)`` at full field, and the command filter's η. It sets
        the sub-steps; the body's RK4 does not see it (:meth:`fastest_rate` is 0)."""
        vm = self.v_max
        alpha = self.alpha_a + self.alpha_b * vm
        c01 = self.c0a + self.c1a + (self.c0b + self.c1b) * vm
        return self.hysteretic_gain * abs(velocity_m_s) + self.a * alpha / c01 + self.eta

    def fastest_rate(self, params) -> float:
        """Zero: the states are advanced by the damper itself, outside the body's RK4."""
        return 0.0  # the states are advanced by the damper, outside the body's RK4

    def step_check_coefficients(self, params) -> tuple[float, ...]:
        """The damping at full field, pre-yield ``c1`` and post-yield ``c0·c1/(c0 + c1)`` [N·s/m]."""
        vm = self.v_max
        c0, c1 = self.c0a + self.c0b * vm, self.c1a + self.c1b * vm
        return (c1, c0 * c1 / (c0 + c1))

    def check_final_states(self, z_final: np.ndarray, dt: float) -> None:
        """Refuse a run in which an interval needed more sub-steps than ``max_substeps``
        (``z_final``: the damper's final states, one row per damper and scenario)."""
        ratio = float(np.max(z_final[..., 3])) if z_final.size else 0.0
        if ratio > 1.0:
            need = int(math.ceil(ratio * self.max_substeps))
            raise StepSizeError(
                f"the bouc-wen damper needed about {need} sub-steps in a step of dt = {dt:g} s, "
                f"more than max_substeps = {self.max_substeps:g}: the result may be "
                f"inaccurate and is not returned; use dt <= {dt / ratio:.3g} s or "
                f"max_substeps >= {need}")

    def equivalent_coefficients(self) -> tuple[float, float]:
        """Equivalent coefficients [N·s/m] at 0 V and at ``v_max`` (cached per parameter set)."""
        key = tuple(sorted((k, v) for k, v in self.values.items() if k not in _NUMERICAL))
        if key not in _EQUIVALENT:
            _EQUIVALENT[key] = tuple(_equivalent(self.values, u) for u in (0.0, self.v_max))
        return _EQUIVALENT[key]


_EQUIVALENT: dict = {}
#: Settings of the integration, not of the model.
_NUMERICAL = ("tolerance", "max_substeps")


def _equivalent(values: dict, voltage: float) -> float:
    """The equivalent coefficient [N·s/m] of a set at a constant voltage, at the reference
    motion (4 cycles from rest, the last one's)."""
    from .characterise import characterise
    from .commanded import REFERENCE_AMPLITUDE_M, REFERENCE_FREQUENCY_HZ

    # the model's parameters, integrated far tighter than a simulation needs: the
    # coefficients describe the model, not its integration
    model = {k: v for k, v in values.items() if k not in _NUMERICAL}
    damper = BoucWenDamper(inverse="none", tolerance=1e-7, max_substeps=1e5, **model)
    loop = characterise(damper, amplitude_m=REFERENCE_AMPLITUDE_M,
                        frequency_hz=REFERENCE_FREQUENCY_HZ, command=voltage, cycles=4)
    return loop.equivalent_coefficient()


def spencer_scaled_defaults(cmin: float = 3333.0, cmax: float = 50000.0) -> tuple[float, float]:
    """The factors ``(S_a, S_b)`` that give Spencer's set the equivalent coefficients
    ``cmin`` at 0 V and ``cmax`` at 2.25 V at the reference motion (module docstring)."""
    from scipy.optimize import brentq

    s_a = cmin / _equivalent(dict(SPENCER_1997), 0.0)

    def gap(s_b):
        return _equivalent(scaled(s_a, s_b), SPENCER_1997["v_max"]) - cmax

    return s_a, brentq(gap, 1.0, 50.0, xtol=1e-7)
