"""Plain-numpy baseline: classical RK4 vectorised over a batch of scenarios.

This is the best straightforward numpy implementation of the raildamp
quarter-vehicle lateral model, kept independent of the raildamp engine (it
imports nothing from ``raildamp``). Every state variable is an array of shape
``(n_scenarios,)``; one numpy expression per arithmetic operation; the control
laws use :func:`numpy.where` and :func:`numpy.divide` with ``where=`` so that
no division by zero ever happens. The seven laws are selectable per scenario
through an integer law-id array (see :data:`LAW_IDS`).

The arithmetic is written in the same order as the naive oracle
``tests/naive.py`` (same operands, same association, no constant folding such
as replacing ``/mc`` by ``*(1/mc)``), so both agree to rounding; in practice
they agree bit for bit.

Units are SI throughout: m, m/s, m/s**2, N/m, N*s/m, kg, s, Hz, J.

Run ``python benchmarks/baseline_numpy.py`` to time the 7 laws x 20
frequencies x 10 s grid at dt = 1 ms.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["LAW_IDS", "LAW_NAMES", "DEFAULT_PARAMS", "law_ids_from_names", "run_numpy_batch"]

#: Law name -> integer id used in ``law_ids``.
LAW_IDS: dict[str, int] = {
    "passive": 0,
    "sh": 1,
    "dv": 2,
    "new-sh": 3,
    "new-dv": 4,
    "sh-dv": 5,
    "new-sh-dv": 6,
}
#: Law names indexed by id.
LAW_NAMES: tuple[str, ...] = tuple(sorted(LAW_IDS, key=LAW_IDS.__getitem__))

#: Default parameters (paper Table 1 and the readings of docs/readings.md). Masses in kg,
#: stiffnesses in N/m, damping in N*s/m, thresholds in m/s, gains in [-].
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


def law_ids_from_names(names: Sequence[str] | str) -> np.ndarray:
    """Convert law names to the integer ids of :data:`LAW_IDS`.

    Parameters
    ----------
    names : str or sequence of str
        Law names such as ``"sh"`` or ``["passive", "new-sh-dv"]``.

    Returns
    -------
    numpy.ndarray
        ``int64`` ids, shape ``(len(names),)`` (or ``(1,)`` for a single name).
    """
    if isinstance(names, str):
        names = [names]
    try:
        return np.array([LAW_IDS[n] for n in names], dtype=np.int64)
    except KeyError as exc:
        raise ValueError(f"unknown law {exc.args[0]!r}; expected one of {LAW_NAMES}") from None


def _params(params: Mapping[str, Any] | None) -> dict[str, Any]:
    p = dict(DEFAULT_PARAMS)
    if params is not None:
        for key in DEFAULT_PARAMS:
            if key in params:
                p[key] = params[key]
    for key in ("mc", "mb", "ks", "kp", "cs", "cmin", "cmax", "csky"):
        p[key] = float(p[key])
    for key in ("alpha_thresholds", "alpha", "beta_thresholds", "beta"):
        p[key] = tuple(float(v) for v in p[key])
    if len(p["alpha"]) != len(p["alpha_thresholds"]) + 1:
        raise ValueError("need one more alpha gain than alpha thresholds")
    if len(p["beta"]) != len(p["beta_thresholds"]) + 1:
        raise ValueError("need one more beta gain than beta thresholds")
    return p


def _region_gain(speed: np.ndarray, thresholds: tuple[float, ...],
                 gains: tuple[float, ...]) -> np.ndarray:
    """Gain of the region of each ``speed`` (a threshold belongs to the lower region)."""
    out = np.full(speed.shape, gains[-1])
    # walk from the top region down so the lowest matching region wins
    for threshold, gain in zip(reversed(thresholds), reversed(gains[:-1])):
        out = np.where(speed <= threshold, gain, out)
    return out


class _LawBatch:
    """Vectorised evaluation of all seven laws, selected per scenario.

    Per scenario the law reduces to one of: passive (``cs``), a skyhook
    branch with gain ``g_sh*csky`` or a DV branch with stiffness
    ``g_dv*ks``, where ``g_sh = alpha(|v1|)`` for the "new" laws and 1.0
    otherwise (``1.0*csky == csky`` exactly, so the plain laws are not
    perturbed), likewise ``g_dv``. The mixed laws pick the branch by
    ``FS = a1h**2 - wc**2*v1**2 < 0``.
    """

    def __init__(self, law_ids: np.ndarray, p: dict[str, Any], wc2: np.ndarray):
        self.p = p
        self.is_passive = law_ids == LAW_IDS["passive"]
        self.is_new = (law_ids == LAW_IDS["new-sh"]) | (law_ids == LAW_IDS["new-dv"]) | (
            law_ids == LAW_IDS["new-sh-dv"])
        self.is_mixed = (law_ids == LAW_IDS["sh-dv"]) | (law_ids == LAW_IDS["new-sh-dv"])
        self.is_sh = (law_ids == LAW_IDS["sh"]) | (law_ids == LAW_IDS["new-sh"])
        self.wc2 = wc2  # per scenario (fc for sh-dv, fcn for new-sh-dv)
        self.any_new = bool(self.is_new.any())
        self.any_mixed = bool(self.is_mixed.any())
        self.cs = np.full(law_ids.shape, p["cs"])

    def __call__(self, d: np.ndarray, vr: np.ndarray, v1: np.ndarray,
                 a1h: np.ndarray) -> np.ndarray:
        p = self.p
        cmin = p["cmin"]
        cmax = p["cmax"]
        nz = vr != 0.0
        if self.any_new:
            speed = np.abs(v1)
            alpha = np.where(self.is_new, _region_gain(speed, p["alpha_thresholds"], p["alpha"]), 1.0)
            beta = np.where(self.is_new, _region_gain(speed, p["beta_thresholds"], p["beta"]), 1.0)
            gain_sh = alpha * p["csky"]
            stiff_dv = beta * p["ks"]
        else:
            gain_sh = p["csky"]
            stiff_dv = p["ks"]
        with np.errstate(over="ignore"):
            # skyhook branch: clip(g*csky*v1/vr) where v1*vr >= 0 and vr != 0
            num_sh = gain_sh * v1
            ratio_sh = np.divide(num_sh, vr, out=np.zeros_like(vr), where=nz)
            on_sh = nz & (v1 * vr >= 0.0)
            c_sh = np.where(on_sh, np.maximum(cmin, np.minimum(cmax, ratio_sh)), cmin)
            # DV branch: clip(-g*ks*d/vr) where d*vr < 0 and vr != 0
            num_dv = -stiff_dv * d
            ratio_dv = np.divide(num_dv, vr, out=np.zeros_like(vr), where=nz)
            on_dv = nz & (d * vr < 0.0)
            c_dv = np.where(on_dv, np.maximum(cmin, np.minimum(cmax, ratio_dv)), cmin)
        use_sh = self.is_sh
        if self.any_mixed:
            fs = a1h * a1h - self.wc2 * (v1 * v1)
            use_sh = use_sh | (self.is_mixed & (fs < 0.0))
        c = np.where(use_sh, c_sh, c_dv)
        return np.where(self.is_passive, self.cs, c)


def run_numpy_batch(law_ids: Sequence[int] | Sequence[str] | np.ndarray,
                    frequency_hz: float | Sequence[float] | np.ndarray, *,
                    duration_s: float, dt_s: float = 1e-3, amplitude_m: float = 0.005,
                    fc_hz: float = 1.74, fcn_hz: float | None = None,
                    evaluation: str = "stage", controller_period_steps: int = 1,
                    settle_s: float = 0.0,
                    params: Mapping[str, Any] | None = None) -> dict[str, np.ndarray]:
    """Simulate a batch of stepped-sine scenarios with numpy-vectorised RK4.

    All scenarios share ``duration_s``, ``dt_s``, ``amplitude_m`` and the
    parameters; the law and the excitation frequency vary per scenario.
    Semantics (held acceleration ``a1h``, ``"stage"``/``"sampled"``
    evaluation, samples after each step, metric window ``k > round(settle/dt)``)
    are exactly those of ``tests/naive.py``.

    Parameters
    ----------
    law_ids : array_like of int or sequence of str
        Law per scenario, ids of :data:`LAW_IDS` or names.
    frequency_hz : float or array_like
        Excitation frequency per scenario [Hz], > 0; broadcast against
        ``law_ids``.
    duration_s : float
        Simulated time [s]; ``N = round(duration/dt)`` steps.
    dt_s : float
        Fixed RK4 step [s].
    amplitude_m : float
        Input amplitude ``A`` [m].
    fc_hz : float
        Crossover frequency [Hz] of the SH-DV selector.
    fcn_hz : float or None
        Crossover frequency [Hz] of the new SH-DV selector (``None``: same as
        ``fc_hz``).
    evaluation : {"stage", "sampled"}
        Law evaluated at every RK4 stage with ``a1h`` held, or once per
        controller period and held.
    controller_period_steps : int
        Controller period in steps for ``"sampled"``.
    settle_s : float
        Settling time [s] excluded from the metrics.
    params : mapping or None
        Overrides of :data:`DEFAULT_PARAMS`.

    Returns
    -------
    dict of numpy.ndarray
        Shape ``(n_scenarios,)``: ``rms_displacement_m`` [m],
        ``rms_velocity_m_s`` [m/s], ``rms_acceleration_m_s2`` [m/s**2],
        ``transmissibility`` [-], ``energy_j`` [J] (whole run),
        ``share_cmin``, ``share_cmax`` [-] (over the metric window); and
        ``final_state`` of shape ``(n_scenarios, 4)`` = ``(y1, v1, y2, v2)``.
    """
    if evaluation not in ("stage", "sampled"):
        raise ValueError(f"evaluation must be 'stage' or 'sampled', not {evaluation!r}")
    if controller_period_steps < 1:
        raise ValueError("controller_period_steps must be >= 1")
    ids = np.asarray(law_ids)
    if ids.dtype.kind in "US" or ids.dtype == object:
        ids = law_ids_from_names(list(ids.ravel()))
    ids = np.atleast_1d(ids).astype(np.int64)
    if ids.ndim != 1 or ids.min() < 0 or ids.max() >= len(LAW_NAMES):
        raise ValueError("law_ids must be a 1-D array of ids in LAW_IDS")
    freq = np.asarray(frequency_hz, dtype=np.float64)
    ids, freq = np.broadcast_arrays(ids, freq)
    ids = np.ascontiguousarray(ids)
    freq = np.ascontiguousarray(freq)
    if ids.ndim != 1:
        raise ValueError("law_ids and frequency_hz must broadcast to 1-D")
    if not np.all(freq > 0.0):
        raise ValueError("frequency_hz must be > 0")
    p = _params(params)
    dt = float(dt_s)
    n_steps = round(duration_s / dt)
    k0 = round(settle_s / dt)
    if n_steps < 1 or k0 >= n_steps:
        raise ValueError("need at least one step and one sample after the settling time")
    if fcn_hz is None:
        fcn_hz = fc_hz
    wc = 2.0 * math.pi * float(fc_hz)
    wcn = 2.0 * math.pi * float(fcn_hz)
    wc2 = np.where(ids == LAW_IDS["new-sh-dv"], wcn * wcn, wc * wc)
    law = _LawBatch(ids, p, wc2)

    n = ids.shape[0]
    amplitude = float(amplitude_m)
    omega = 2.0 * math.pi * freq
    neg_a_w2 = -amplitude * omega * omega  # same association as -A*w*w in the oracle
    half = 0.5 * dt
    sixth = dt / 6.0
    ks, kp, mc, mb = p["ks"], p["kp"], p["mc"], p["mb"]
    cmin, cmax = p["cmin"], p["cmax"]
    sampled = evaluation == "sampled"

    def rhs(t, y1, v1, y2, v2, c):
        d = y1 - y2
        vr = v1 - v2
        force = ks * d + c * vr
        yw = amplitude * np.sin(omega * t)
        dv1 = -force / mc
        dv2 = (force - kp * (y2 - yw)) / mb
        de = c * vr * vr
        return v1, dv1, v2, dv2, de

    y1 = np.zeros(n)
    v1 = np.zeros(n)
    y2 = np.zeros(n)
    v2 = np.zeros(n)
    energy = np.zeros(n)
    a1h = np.zeros(n)
    c_hold = np.zeros(n)
    sum_y1 = np.zeros(n)
    sum_v1 = np.zeros(n)
    sum_a1 = np.zeros(n)
    sum_aw = np.zeros(n)
    n_cmin = np.zeros(n, dtype=np.int64)
    n_cmax = np.zeros(n, dtype=np.int64)

    for k in range(n_steps):
        t = k * dt
        if sampled and k % controller_period_steps == 0:
            c_hold = law(y1 - y2, v1 - v2, v1, a1h)

        c = c_hold if sampled else law(y1 - y2, v1 - v2, v1, a1h)
        k1 = rhs(t, y1, v1, y2, v2, c)
        s_y1 = y1 + half * k1[0]
        s_v1 = v1 + half * k1[1]
        s_y2 = y2 + half * k1[2]
        s_v2 = v2 + half * k1[3]
        c = c_hold if sampled else law(s_y1 - s_y2, s_v1 - s_v2, s_v1, a1h)
        k2 = rhs(t + half, s_y1, s_v1, s_y2, s_v2, c)
        s_y1 = y1 + half * k2[0]
        s_v1 = v1 + half * k2[1]
        s_y2 = y2 + half * k2[2]
        s_v2 = v2 + half * k2[3]
        c = c_hold if sampled else law(s_y1 - s_y2, s_v1 - s_v2, s_v1, a1h)
        k3 = rhs(t + half, s_y1, s_v1, s_y2, s_v2, c)
        s_y1 = y1 + dt * k3[0]
        s_v1 = v1 + dt * k3[1]
        s_y2 = y2 + dt * k3[2]
        s_v2 = v2 + dt * k3[3]
        c = c_hold if sampled else law(s_y1 - s_y2, s_v1 - s_v2, s_v1, a1h)
        k4 = rhs(t + dt, s_y1, s_v1, s_y2, s_v2, c)

        y1 = y1 + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        v1 = v1 + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        y2 = y2 + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        v2 = v2 + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
        energy = energy + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])

        d = y1 - y2
        vr = v1 - v2
        c_end = c_hold if sampled else law(d, vr, v1, a1h)
        a1h = -(ks * d + c_end * vr) / mc

        if k + 1 > k0:
            aw = neg_a_w2 * np.sin(omega * ((k + 1) * dt))
            sum_y1 = sum_y1 + y1 * y1
            sum_v1 = sum_v1 + v1 * v1
            sum_a1 = sum_a1 + a1h * a1h
            sum_aw = sum_aw + aw * aw
            n_cmin += c_end == cmin
            n_cmax += c_end == cmax

    n_samples = n_steps - k0
    rms_a1 = np.sqrt(sum_a1 / n_samples)
    rms_aw = np.sqrt(sum_aw / n_samples)
    return {
        "rms_displacement_m": np.sqrt(sum_y1 / n_samples),
        "rms_velocity_m_s": np.sqrt(sum_v1 / n_samples),
        "rms_acceleration_m_s2": rms_a1,
        "transmissibility": rms_a1 / rms_aw,
        "energy_j": energy,
        "share_cmin": n_cmin / n_samples,
        "share_cmax": n_cmax / n_samples,
        "final_state": np.stack([y1, v1, y2, v2], axis=1),
    }


def time_grid(n_frequencies: int = 20, duration_s: float = 10.0, dt_s: float = 1e-3,
              f_min_hz: float = 0.1, f_max_hz: float = 20.0, fc_hz: float = 1.74,
              fcn_hz: float | None = None, evaluation: str = "stage") -> float:
    """Wall time [s] of one batch: all 7 laws x ``n_frequencies`` log-spaced frequencies.

    Parameters
    ----------
    n_frequencies : int
        Number of frequencies, geometrically spaced in ``[f_min_hz, f_max_hz]``.
    duration_s, dt_s : float
        Run length and step [s].
    f_min_hz, f_max_hz : float
        Frequency range [Hz].
    fc_hz, fcn_hz : float
        Crossover frequencies [Hz].
    evaluation : {"stage", "sampled"}
        Law evaluation mode.

    Returns
    -------
    float
        Wall time [s] measured with :func:`time.perf_counter`.
    """
    freqs = np.geomspace(f_min_hz, f_max_hz, n_frequencies)
    law_grid, freq_grid = np.meshgrid(np.arange(len(LAW_NAMES)), freqs, indexing="ij")
    start = time.perf_counter()
    run_numpy_batch(law_grid.ravel(), freq_grid.ravel(), duration_s=duration_s, dt_s=dt_s,
                    fc_hz=fc_hz, fcn_hz=fcn_hz, evaluation=evaluation)
    return time.perf_counter() - start


if __name__ == "__main__":
    wall = time_grid()
    print(f"numpy baseline, 7 laws x 20 frequencies x 10 s at 1 ms (stage): {wall:.2f} s")
