"""``scipy.integrate.solve_ivp`` baseline: one scenario per call.

This baseline is independent of the raildamp engine (it imports nothing from
``raildamp``). It integrates the quarter-vehicle lateral model as an ordinary
continuous-time ODE with an adaptive general-purpose solver:

* method ``"RK45"`` (default, Dormand-Prince 5(4)) with ``rtol=1e-6``,
  ``atol=1e-9`` and ``max_step=dt``; or
* method ``"LSODA"`` (same tolerances and ``max_step``).

The state is ``(y1, v1, y2, v2, E)`` [m, m/s, m, m/s, J], ``E' = c*vr**2``.
The control law is evaluated inside the right-hand side from the current
state (the continuous-time counterpart of the ``"stage"`` evaluation). Only
laws that do not read the carbody acceleration are supported — ``"passive"``,
``"sh"``, ``"dv"``, ``"new-sh"``, ``"new-dv"`` — because the held
acceleration ``a1h`` of the mixed laws is a property of the fixed-step scheme
and has no counterpart in an adaptive solver. The benchmark's semi-active
representative is ``"sh"``.

Metrics are computed on the same sample grid as the fixed-step engine:
``t_k = k*dt``, ``k = 1..N`` (``t_eval``, via the solver's dense output),
with ``a1 = -(ks*d + c(x_k)*vr)/mc`` and ``aw = -A*omega**2*sin(omega*t_k)``.

Scaling rule (timing a subset and extrapolating)
------------------------------------------------
With ``max_step = dt`` the solver takes at least ``T/dt`` steps per
scenario, and its cost (wall time and RHS evaluations, ``nfev``) grows
linearly with the simulated time ``T`` and does not depend on the other
scenarios (they are solved one after another). So time a subset ``S`` of the
grid, for each law class separately (passive, semi-active), with the
subset's frequencies spread over the grid's range, and extrapolate::

    wall_full ~= sum over law classes L of
                 wall(S_L) * (sum_{s in grid_L} T_s) / (sum_{s in S_L} T_s)

and the same with ``nfev`` in place of ``wall``. For a grid of
``n_laws x n_freq`` runs of equal length ``T`` from a subset of ``m``
frequencies per law class of length ``T_sub`` this is
``wall_full ~= sum_L wall(S_L) * n_laws_L * n_freq * T / (m * T_sub)``.
:func:`scale_to_grid` applies the rule for one class. The rule holds as long
as ``max_step`` binds; at high frequencies the error control may shorten the
steps, which is why the subset must span the frequency range.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["SUPPORTED_LAWS", "DEFAULT_PARAMS", "run_scipy", "scale_to_grid"]

#: Default parameters (paper Table 1 and the readings of docs/readings.md), SI units.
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

#: Laws this baseline can run (none reads the carbody acceleration).
SUPPORTED_LAWS: tuple[str, ...] = ("passive", "sh", "dv", "new-sh", "new-dv")


def _gain(speed: float, thresholds: tuple[float, ...], gains: tuple[float, ...]) -> float:
    for threshold, gain in zip(thresholds, gains):
        if speed <= threshold:
            return gain
    return gains[-1]


def _make_law(law: str, p: dict[str, Any]):
    cmin, cmax, cs, csky, ks = p["cmin"], p["cmax"], p["cs"], p["csky"], p["ks"]

    def clip(x: float) -> float:
        return max(cmin, min(cmax, x))

    def passive(d: float, vr: float, v1: float) -> float:
        return cs

    def sh(d: float, vr: float, v1: float, gain: float = 1.0) -> float:
        if vr != 0.0 and v1 * vr >= 0.0:
            return clip(gain * csky * v1 / vr)
        return cmin

    def dv(d: float, vr: float, v1: float, gain: float = 1.0) -> float:
        if vr != 0.0 and d * vr < 0.0:
            return clip(-(gain * ks) * d / vr)
        return cmin

    def new_sh(d: float, vr: float, v1: float) -> float:
        return sh(d, vr, v1, _gain(abs(v1), p["alpha_thresholds"], p["alpha"]))

    def new_dv(d: float, vr: float, v1: float) -> float:
        return dv(d, vr, v1, _gain(abs(v1), p["beta_thresholds"], p["beta"]))

    return {"passive": passive, "sh": sh, "dv": dv, "new-sh": new_sh, "new-dv": new_dv}[law]


def run_scipy(law: str, frequency_hz: float, *, duration_s: float, dt_s: float = 1e-3,
              amplitude_m: float = 0.005, method: str = "RK45", rtol: float = 1e-6,
              atol: float = 1e-9, settle_s: float = 0.0,
              params: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Integrate one scenario with :func:`scipy.integrate.solve_ivp` and time it.

    Parameters
    ----------
    law : str
        One of :data:`SUPPORTED_LAWS`.
    frequency_hz : float
        Excitation frequency [Hz], > 0.
    duration_s : float
        Simulated time ``T`` [s]; samples at ``k*dt``, ``k = 1..round(T/dt)``.
    dt_s : float
        Sample period and ``max_step`` [s].
    amplitude_m : float
        Input amplitude ``A`` [m].
    method : {"RK45", "LSODA"}
        Solver method.
    rtol, atol : float
        Relative [-] and absolute (in the state's units) tolerances.
    settle_s : float
        Settling time [s] excluded from the metrics.
    params : mapping or None
        Overrides of :data:`DEFAULT_PARAMS`.

    Returns
    -------
    dict
        ``wall_time_s`` [s] of the ``solve_ivp`` call alone; ``nfev``, the
        number of right-hand-side evaluations (``njev`` too for LSODA);
        ``method``; ``n_samples``; the metrics ``rms_displacement_m`` [m],
        ``rms_velocity_m_s`` [m/s], ``rms_acceleration_m_s2`` [m/s**2],
        ``transmissibility`` [-], ``energy_j`` [J] (whole run); and
        ``final_state`` ``(y1, v1, y2, v2)``.
    """
    if law not in SUPPORTED_LAWS:
        raise ValueError(f"law {law!r} is not supported; expected one of {SUPPORTED_LAWS}")
    if method not in ("RK45", "LSODA"):
        raise ValueError("method must be 'RK45' or 'LSODA'")
    if not frequency_hz > 0.0:
        raise ValueError("frequency_hz must be > 0")
    p = dict(DEFAULT_PARAMS)
    if params is not None:
        p.update({k: v for k, v in params.items() if k in DEFAULT_PARAMS})
    law_fn = _make_law(law, p)
    mc, mb, ks, kp = float(p["mc"]), float(p["mb"]), float(p["ks"]), float(p["kp"])
    amplitude = float(amplitude_m)
    omega = 2.0 * math.pi * float(frequency_hz)
    dt = float(dt_s)
    n_steps = round(duration_s / dt)
    k0 = round(settle_s / dt)
    if n_steps < 1 or k0 >= n_steps:
        raise ValueError("need at least one step and one sample after the settling time")
    t_end = n_steps * dt

    def rhs(t: float, x: np.ndarray) -> list[float]:
        y1, v1, y2, v2 = x[0], x[1], x[2], x[3]
        d = y1 - y2
        vr = v1 - v2
        c = law_fn(d, vr, v1)
        force = ks * d + c * vr
        yw = amplitude * math.sin(omega * t)
        return [v1, -force / mc, v2, (force - kp * (y2 - yw)) / mb, c * vr * vr]

    t_eval = dt * np.arange(1, n_steps + 1)
    t_eval[-1] = t_end
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, t_end), [0.0, 0.0, 0.0, 0.0, 0.0], method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol, max_step=dt)
    wall = time.perf_counter() - start
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")

    y1, v1, y2, v2, energy = sol.y
    d = y1 - y2
    vr = v1 - v2
    c = np.array([law_fn(di, vri, v1i) for di, vri, v1i in zip(d, vr, v1)])
    a1 = -(ks * d + c * vr) / mc
    aw = -amplitude * omega * omega * np.sin(omega * sol.t)
    window = slice(k0, None)
    rms_a1 = float(np.sqrt(np.mean(a1[window] ** 2)))
    rms_aw = float(np.sqrt(np.mean(aw[window] ** 2)))
    out: dict[str, Any] = {
        "wall_time_s": wall,
        "nfev": int(sol.nfev),
        "method": method,
        "n_samples": n_steps - k0,
        "rms_displacement_m": float(np.sqrt(np.mean(y1[window] ** 2))),
        "rms_velocity_m_s": float(np.sqrt(np.mean(v1[window] ** 2))),
        "rms_acceleration_m_s2": rms_a1,
        "transmissibility": rms_a1 / rms_aw,
        "energy_j": float(energy[-1]),
        "final_state": (float(y1[-1]), float(v1[-1]), float(y2[-1]), float(v2[-1])),
    }
    if method == "LSODA":
        out["njev"] = int(sol.njev)
    return out


def scale_to_grid(measured: float, subset_simulated_s: float, grid_simulated_s: float) -> float:
    """Extrapolate a cost measured on a subset to a full grid (linear in simulated time).

    Parameters
    ----------
    measured : float
        Wall time [s] (or ``nfev``) summed over the subset's runs.
    subset_simulated_s : float
        Total simulated time [s] of the subset's runs.
    grid_simulated_s : float
        Total simulated time [s] of the full grid's runs of the same law class.

    Returns
    -------
    float
        ``measured * grid_simulated_s / subset_simulated_s``.
    """
    if subset_simulated_s <= 0.0:
        raise ValueError("subset_simulated_s must be > 0")
    return measured * grid_simulated_s / subset_simulated_s


if __name__ == "__main__":
    for name in ("passive", "sh"):
        for f in (0.5, 1.5, 5.0, 14.6):
            r = run_scipy(name, f, duration_s=2.0)
            print(f"{name:8s} f={f:5.2f} Hz  wall={r['wall_time_s']:.3f} s  nfev={r['nfev']}")
