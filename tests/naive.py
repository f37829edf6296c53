"""Naive reference implementation of the raildamp quarter-vehicle lateral model.

This module is an *independent oracle*: it does not import anything from
``raildamp``. It is written to be obviously correct rather than fast: plain
Python floats, one explicit loop over the time steps, one scenario at a time,
and each control law a small function.

Model (``docs``/spec ``paper-model.md`` section 1), SI units throughout::

    mc*y1'' + ks*(y1 - y2) + c*(y1' - y2') = 0
    mb*y2'' - ks*(y1 - y2) - c*(y1' - y2') + kp*(y2 - yw) = 0

with the wheel/rail input ``yw(t) = A*sin(2*pi*f*t)``. The state is
``x = (y1, v1, y2, v2)`` [m, m/s, m, m/s], at rest at ``t = 0``, integrated by
the classical fixed-step fourth-order Runge-Kutta method. The dissipated damper
energy ``E' = c*vr**2`` [J] is integrated as a fifth RK4 state.

Control-law evaluation (docs/readings.md):

``"stage"``
    The law is evaluated at each of the four RK4 stages from that stage's
    state; the carbody acceleration fed to the frequency selector is the
    *held* value ``a1h`` from the end of the previous step (0 at ``t = 0``).
    At the end of each step ``c_end = law(new state, a1h_old)`` and
    ``a1h_new = -(ks*d + c_end*vr)/mc``.
``"sampled"``
    At the start of every controller period (``controller_period_steps``
    steps) ``c_hold = law(state, a1h)``; it is used in every stage of every
    step of the period, and at the end of each step ``c_end = c_hold`` and
    ``a1h_new = -(ks*d + c_hold*vr)/mc``.

Samples are taken after each step ``k = 1..N`` (the state at ``t = 0`` is not a
sample): ``y1``, ``v1``, ``a1 = a1h_new`` and the input acceleration
``aw = -A*omega**2*sin(omega*t_k)``, ``t_k = k*dt``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Callable

__all__ = [
    "DEFAULT_PARAMS",
    "LAWS",
    "make_params",
    "law_passive",
    "law_sh",
    "law_dv",
    "law_new_sh",
    "law_new_dv",
    "law_sh_dv",
    "law_new_sh_dv",
    "simulate_naive",
    "passive_closed_form_response",
    "passive_closed_form_transmissibility",
]

#: Default parameters (paper Table 1 and the readings of docs/readings.md).
#: Masses in kg, stiffnesses in N/m, damping coefficients in N*s/m,
#: velocity thresholds in m/s, gains dimensionless.
DEFAULT_PARAMS: dict[str, Any] = {
    "mc": 9308.0,
    "mb": 1981.0,
    "ks": 9.0e5,
    "kp": 15.69e6,
    "cs": 2.0e4,
    "cmin": 3333.0,
    "cmax": 50000.0,
    "csky": 50000.0,
    "alpha_thresholds": (0.0075, 0.025, 0.1),
    "alpha": (1.0, 3.0, 6.0, 8.0),
    "beta_thresholds": (0.0075, 0.025, 0.05, 0.1),
    "beta": (1.0, 1.25, 1.5, 1.75, 2.0),
}


def make_params(params: Mapping[str, Any] | Any | None = None, *, fc_hz: float = 1.74,
                fcn_hz: float | None = None) -> dict[str, Any]:
    """Build the plain parameter dictionary used by the naive laws.

    Parameters
    ----------
    params : mapping or object or None
        Overrides of :data:`DEFAULT_PARAMS`. A mapping is read by key; any
        other object is read by attribute (missing names keep their default).
    fc_hz : float
        Crossover frequency ``fc`` [Hz] of the SH-DV selector.
    fcn_hz : float or None
        Crossover frequency ``fcn`` [Hz] of the new SH-DV selector; ``None``
        means "same as ``fc_hz``".

    Returns
    -------
    dict
        All keys of :data:`DEFAULT_PARAMS` plus ``wc2`` and ``wcn2``, the
        squared crossover angular frequencies [rad**2/s**2].
    """
    p = dict(DEFAULT_PARAMS)
    if params is not None:
        for key in DEFAULT_PARAMS:
            if isinstance(params, Mapping):
                if key in params:
                    p[key] = params[key]
            elif hasattr(params, key):
                p[key] = getattr(params, key)
    for key in ("mc", "mb", "ks", "kp", "cs", "cmin", "cmax", "csky"):
        p[key] = float(p[key])
    for key in ("alpha_thresholds", "alpha", "beta_thresholds", "beta"):
        p[key] = tuple(float(v) for v in p[key])
    if len(p["alpha"]) != len(p["alpha_thresholds"]) + 1:
        raise ValueError("need one more alpha gain than alpha thresholds")
    if len(p["beta"]) != len(p["beta_thresholds"]) + 1:
        raise ValueError("need one more beta gain than beta thresholds")
    if fcn_hz is None:
        fcn_hz = fc_hz
    wc = 2.0 * math.pi * float(fc_hz)
    wcn = 2.0 * math.pi * float(fcn_hz)
    p["wc2"] = wc * wc
    p["wcn2"] = wcn * wcn
    return p


# ---------------------------------------------------------------------------
# Control laws: c = law(d, vr, v1, a1h, p), all in N*s/m.
#   d   relative displacement y1 - y2 [m]
#   vr  relative velocity v1 - v2 [m/s]
#   v1  carbody velocity [m/s]
#   a1h held carbody acceleration [m/s**2]
#   p   parameter dict from make_params
# ---------------------------------------------------------------------------


def _clip(x: float, p: dict[str, Any]) -> float:
    """Return ``max(cmin, min(cmax, x))``."""
    return max(p["cmin"], min(p["cmax"], x))


def _region_gain(speed: float, thresholds: tuple[float, ...], gains: tuple[float, ...]) -> float:
    """Gain of the region containing ``speed`` [m/s].

    Region ``i`` is ``thresholds[i-1] < speed <= thresholds[i]``: a speed
    exactly on a threshold belongs to the lower region.
    """
    for threshold, gain in zip(thresholds, gains):
        if speed <= threshold:
            return gain
    return gains[-1]


def _skyhook(d: float, vr: float, v1: float, gain: float, p: dict[str, Any]) -> float:
    """Skyhook with constant ``gain`` [N*s/m] in place of ``csky``."""
    if vr == 0.0:
        return p["cmin"]
    if v1 * vr >= 0.0:
        return _clip(gain * v1 / vr, p)
    return p["cmin"]


def _displacement_velocity(d: float, vr: float, v1: float, stiffness: float,
                           p: dict[str, Any]) -> float:
    """DV law with ``stiffness`` [N/m] in place of ``ks``."""
    if vr == 0.0:
        return p["cmin"]
    if d * vr < 0.0:
        return _clip(-stiffness * d / vr, p)
    return p["cmin"]


def law_passive(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """Passive damper: ``c = cs``."""
    return p["cs"]


def law_sh(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """Skyhook (Karnopp): ``clip(csky*v1/vr)`` if ``v1*vr >= 0`` else ``cmin``."""
    return _skyhook(d, vr, v1, p["csky"], p)


def law_dv(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """Displacement-velocity: ``clip(-ks*d/vr)`` if ``d*vr < 0`` else ``cmin``."""
    return _displacement_velocity(d, vr, v1, p["ks"], p)


def law_new_sh(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """New skyhook: skyhook with ``alpha(|v1|)*csky``."""
    alpha = _region_gain(abs(v1), p["alpha_thresholds"], p["alpha"])
    return _skyhook(d, vr, v1, alpha * p["csky"], p)


def law_new_dv(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """New DV: DV with ``beta(|v1|)*ks``."""
    beta = _region_gain(abs(v1), p["beta_thresholds"], p["beta"])
    return _displacement_velocity(d, vr, v1, beta * p["ks"], p)


def law_sh_dv(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """Mixed SH-DV: ``FS = a1h**2 - wc**2*v1**2``; ``FS < 0`` -> SH, else DV."""
    fs = a1h * a1h - p["wc2"] * (v1 * v1)
    if fs < 0.0:
        return law_sh(d, vr, v1, a1h, p)
    return law_dv(d, vr, v1, a1h, p)


def law_new_sh_dv(d: float, vr: float, v1: float, a1h: float, p: dict[str, Any]) -> float:
    """New mixed SH-DV: ``FSn = a1h**2 - wcn**2*v1**2``; ``< 0`` -> new SH, else new DV."""
    fs = a1h * a1h - p["wcn2"] * (v1 * v1)
    if fs < 0.0:
        return law_new_sh(d, vr, v1, a1h, p)
    return law_new_dv(d, vr, v1, a1h, p)


#: Control laws by name.
LAWS: dict[str, Callable[[float, float, float, float, dict[str, Any]], float]] = {
    "passive": law_passive,
    "sh": law_sh,
    "dv": law_dv,
    "new-sh": law_new_sh,
    "new-dv": law_new_dv,
    "sh-dv": law_sh_dv,
    "new-sh-dv": law_new_sh_dv,
}


# ---------------------------------------------------------------------------
# Simulation
# ---------------------------------------------------------------------------


def _derivatives(t: float, y1: float, v1: float, y2: float, v2: float, c: float,
                 amplitude: float, omega: float, p: dict[str, Any]):
    """Right-hand side at time ``t`` [s] with damping ``c`` [N*s/m].

    Returns ``(dy1, dv1, dy2, dv2, de)``, ``de = c*vr**2`` [W] being the damper
    power.
    """
    d = y1 - y2
    vr = v1 - v2
    force = p["ks"] * d + c * vr
    yw = amplitude * math.sin(omega * t)
    dy1 = v1
    dv1 = -force / p["mc"]
    dy2 = v2
    dv2 = (force - p["kp"] * (y2 - yw)) / p["mb"]
    de = c * vr * vr
    return dy1, dv1, dy2, dv2, de


def simulate_naive(law: str, frequency_hz: float, *, duration_s: float, dt_s: float = 1e-3,
                   amplitude_m: float = 0.005, evaluation: str = "stage",
                   controller_period_steps: int = 1, settle_s: float = 0.0,
                   fc_hz: float = 1.74, fcn_hz: float | None = None,
                   params: Mapping[str, Any] | Any | None = None) -> dict[str, Any]:
    """Simulate one stepped-sine scenario with plain Python RK4.

    Parameters
    ----------
    law : str
        One of ``"passive"``, ``"sh"``, ``"dv"``, ``"new-sh"``, ``"new-dv"``,
        ``"sh-dv"``, ``"new-sh-dv"``.
    frequency_hz : float
        Excitation frequency ``f`` [Hz], > 0.
    duration_s : float
        Simulated time ``T`` [s]; ``N = round(T/dt)`` steps.
    dt_s : float
        Fixed RK4 step [s].
    amplitude_m : float
        Input amplitude ``A`` [m] of ``yw = A*sin(2*pi*f*t)``.
    evaluation : {"stage", "sampled"}
        How the law is evaluated (see the module docstring).
    controller_period_steps : int
        Controller period in steps (``"sampled"`` only; ignored by
        ``"stage"``).
    settle_s : float
        Settling time [s]; metrics use the samples ``k > round(settle/dt)``.
    fc_hz : float
        Crossover frequency [Hz] of the SH-DV selector (``"sh-dv"``), and of
        the new SH-DV selector too unless ``fcn_hz`` is given.
    fcn_hz : float or None
        Crossover frequency [Hz] of the new SH-DV selector (``"new-sh-dv"``).
    params : mapping or object or None
        Parameter overrides, see :func:`make_params`.

    Returns
    -------
    dict
        ``rms_displacement_m`` [m], ``rms_velocity_m_s`` [m/s] and
        ``rms_acceleration_m_s2`` [m/s**2] of the carbody over the metric
        window; ``transmissibility`` = RMS(a1)/RMS(aw) [-] over the same
        window; ``energy_j`` [J], the damper energy dissipated over the whole
        run ``[0, T]``; ``share_cmin`` and ``share_cmax`` [-], the fractions of
        the window's samples whose ``c_end`` equals ``cmin`` / ``cmax``;
        ``final_state``, the tuple ``(y1, v1, y2, v2)`` at ``t = N*dt``.
    """
    if law not in LAWS:
        raise ValueError(f"unknown law {law!r}; expected one of {sorted(LAWS)}")
    if evaluation not in ("stage", "sampled"):
        raise ValueError(f"evaluation must be 'stage' or 'sampled', not {evaluation!r}")
    if controller_period_steps < 1:
        raise ValueError("controller_period_steps must be >= 1")
    if not frequency_hz > 0.0:
        raise ValueError("frequency_hz must be > 0")
    law_fn = LAWS[law]
    p = make_params(params, fc_hz=fc_hz, fcn_hz=fcn_hz)
    dt = float(dt_s)
    n_steps = round(duration_s / dt)
    k0 = round(settle_s / dt)
    if n_steps < 1 or k0 >= n_steps:
        raise ValueError("need at least one step and one sample after the settling time")
    amplitude = float(amplitude_m)
    omega = 2.0 * math.pi * float(frequency_hz)
    half = 0.5 * dt
    sixth = dt / 6.0
    ks = p["ks"]
    mc = p["mc"]
    sampled = evaluation == "sampled"

    y1 = v1 = y2 = v2 = 0.0
    energy = 0.0
    a1h = 0.0
    c_hold = 0.0
    sum_y1 = sum_v1 = sum_a1 = sum_aw = 0.0
    n_cmin = n_cmax = 0

    for k in range(n_steps):
        t = k * dt
        if sampled and k % controller_period_steps == 0:
            c_hold = law_fn(y1 - y2, v1 - v2, v1, a1h, p)

        # stage 1
        c = c_hold if sampled else law_fn(y1 - y2, v1 - v2, v1, a1h, p)
        k1 = _derivatives(t, y1, v1, y2, v2, c, amplitude, omega, p)
        # stage 2
        s_y1 = y1 + half * k1[0]
        s_v1 = v1 + half * k1[1]
        s_y2 = y2 + half * k1[2]
        s_v2 = v2 + half * k1[3]
        c = c_hold if sampled else law_fn(s_y1 - s_y2, s_v1 - s_v2, s_v1, a1h, p)
        k2 = _derivatives(t + half, s_y1, s_v1, s_y2, s_v2, c, amplitude, omega, p)
        # stage 3
        s_y1 = y1 + half * k2[0]
        s_v1 = v1 + half * k2[1]
        s_y2 = y2 + half * k2[2]
        s_v2 = v2 + half * k2[3]
        c = c_hold if sampled else law_fn(s_y1 - s_y2, s_v1 - s_v2, s_v1, a1h, p)
        k3 = _derivatives(t + half, s_y1, s_v1, s_y2, s_v2, c, amplitude, omega, p)
        # stage 4
        s_y1 = y1 + dt * k3[0]
        s_v1 = v1 + dt * k3[1]
        s_y2 = y2 + dt * k3[2]
        s_v2 = v2 + dt * k3[3]
        c = c_hold if sampled else law_fn(s_y1 - s_y2, s_v1 - s_v2, s_v1, a1h, p)
        k4 = _derivatives(t + dt, s_y1, s_v1, s_y2, s_v2, c, amplitude, omega, p)

        # RK4 update
        y1 = y1 + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        v1 = v1 + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        y2 = y2 + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        v2 = v2 + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
        energy = energy + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])

        # end of step: damping at the new state and the held acceleration
        d = y1 - y2
        vr = v1 - v2
        c_end = c_hold if sampled else law_fn(d, vr, v1, a1h, p)
        a1h = -(ks * d + c_end * vr) / mc

        # sample k + 1
        if k + 1 > k0:
            t_k = (k + 1) * dt
            aw = -amplitude * omega * omega * math.sin(omega * t_k)
            sum_y1 += y1 * y1
            sum_v1 += v1 * v1
            sum_a1 += a1h * a1h
            sum_aw += aw * aw
            if c_end == p["cmin"]:
                n_cmin += 1
            if c_end == p["cmax"]:
                n_cmax += 1

    n_samples = n_steps - k0
    rms_a1 = math.sqrt(sum_a1 / n_samples)
    rms_aw = math.sqrt(sum_aw / n_samples)
    return {
        "rms_displacement_m": math.sqrt(sum_y1 / n_samples),
        "rms_velocity_m_s": math.sqrt(sum_v1 / n_samples),
        "rms_acceleration_m_s2": rms_a1,
        "transmissibility": rms_a1 / rms_aw,
        "energy_j": energy,
        "share_cmin": n_cmin / n_samples,
        "share_cmax": n_cmax / n_samples,
        "final_state": (y1, v1, y2, v2),
    }


def passive_closed_form_response(frequency_hz: float,
                                 params: Mapping[str, Any] | Any | None = None) -> complex:
    """Complex frequency response ``Y1/Yw`` of the passive linear 2-DOF model.

    With ``s = j*omega`` the equations of motion give
    ``Y1 = G*Y2``, ``G = (ks + cs*s)/(mc*s**2 + ks + cs*s)`` and
    ``(mb*s**2 + (ks + cs*s)*(1 - G) + kp)*Y2 = kp*Yw``, so
    ``Y1/Yw = G*kp/(mb*s**2 + (ks + cs*s)*(1 - G) + kp)``.

    Parameters
    ----------
    frequency_hz : float
        Excitation frequency [Hz].
    params : mapping or object or None
        Parameter overrides, see :func:`make_params` (uses mc, mb, ks, kp, cs).

    Returns
    -------
    complex
        ``Y1/Yw`` [-] (use :func:`cmath.phase` for the phase in rad).
    """
    p = make_params(params)
    s = 1j * 2.0 * math.pi * float(frequency_hz)
    z = p["ks"] + p["cs"] * s
    g = z / (p["mc"] * s * s + z)
    return complex(g * p["kp"] / (p["mb"] * s * s + z * (1.0 - g) + p["kp"]))


def passive_closed_form_transmissibility(frequency_hz: float,
                                         params: Mapping[str, Any] | Any | None = None) -> float:
    """Steady-state transmissibility ``|Y1/Yw|`` [-] of the passive linear model.

    For a sine input the carbody-to-wheel *acceleration* ratio equals the
    displacement ratio ``|Y1/Yw|`` (both pick up the same factor
    ``-omega**2``), and in steady state it equals RMS(a1)/RMS(aw) taken over
    a whole number of periods. See :func:`passive_closed_form_response`.

    Parameters
    ----------
    frequency_hz : float
        Excitation frequency [Hz].
    params : mapping or object or None
        Parameter overrides, see :func:`make_params`.

    Returns
    -------
    float
        ``|Y1/Yw|`` [-].
    """
    return abs(passive_closed_form_response(frequency_hz, params))
