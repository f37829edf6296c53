"""Ride comfort: ISO 2631-1 / ISO 8041 frequency weightings, EN 12299 and Sperling W_z.

Units: accelerations in m/s² (Sperling converts to cm/s² internally), frequencies in Hz.
PSDs are one-sided (``scipy.signal.welch`` default).

Weightings (ISO 2631-1:1997 Annex A, constants of ISO 8041; docs/ride-comfort.md, Sources),
s = j2πf, ω_i = 2πf_i,
Q₁ = Q₂ = 1/√2::

    H_h = s²/(s² + ω₁s/Q₁ + ω₁²)                  band-limiting high-pass
    H_l = ω₂²/(s² + ω₂s/Q₂ + ω₂²)                 band-limiting low-pass
    H_t = (1 + s/ω₃)/(1 + s/(Q₄ω₄) + s²/ω₄²)      acceleration-velocity transition
    H_s = (s² + ω₅s/Q₅ + ω₅²)/(s² + ω₆s/Q₆ + ω₆²) upward step, high-frequency gain 1
    W   = K·H_h·H_l·H_t·H_s

Digital filters (:func:`weighting_sos`), default ``design="matched"``: every analog biquad
becomes one digital biquad.

* High-pass (H_h) and step (H_s) sections, flat at high frequency, use the bilinear
  transform pre-warped at the section's own natural frequency (exact there, DC zeros kept).
* Low-pass-type sections (H_l, H_t, and W_f's sections) keep the analog poles exactly
  (z = e^{sT}, matched z-transform) and get numerator coefficients fitted so that |H(e^{jωT})|
  matches the analog magnitude in least squares (relative error, 0.01·f_n … 0.35·fs),
  following the magnitude-matching idea of M. Vicanek, "Matched Second Order Digital
  Filters" (2016). The bilinear transform compresses the falling tails (pre-warped per
  section, |W_d| is 3 % low at 0.1·fs and 65 % low at 0.3·fs for fs = 1 kHz); this design
  stays within 1 % of the analog magnitude up to 0.3·fs for any fs > 2·f₂ (tested at
  1 kHz and 250 Hz for every weighting). The phase is not matched (error about 0.4 rad
  at 0.1·fs, from the 100 Hz band limit), which is irrelevant for r.m.s. metrics.

``design="bilinear"`` (all sections pre-warped bilinear) is kept for comparison.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..errors import ParameterError, did_you_mean

__all__ = [
    "WEIGHTINGS",
    "WB_VARIANTS",
    "WeightingParameters",
    "EN12299LateralResult",
    "weighting_parameters",
    "weighting_response",
    "weighting_sos",
    "apply_weighting",
    "weighted_rms",
    "en12299_lateral",
    "sperling_b",
    "sperling_wz",
    "sperling_wz_tone",
    "sperling_total",
]

_INF = math.inf
_Q = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class WeightingParameters:
    """Corner frequencies [Hz], quality factors and gain of one ISO 8041 weighting.

    ``f1_hz = 0`` means no high-pass; ``f3_hz = inf`` a pure low-pass H_t (or none if
    ``f4_hz`` is also inf); ``f5_hz = None`` no upward step.
    """

    name: str
    f1_hz: float
    f2_hz: float
    f3_hz: float
    f4_hz: float
    q4: float | None
    f5_hz: float | None
    q5: float | None
    f6_hz: float | None
    q6: float | None
    gain: float
    source: str


_ISO = "ISO 2631-1:1997 Annex A / ISO 8041 (table in Larson Davis HVM200 manual)"
_TABLE = {
    "wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0, "horizontal (x, y)"),
    "wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0, "vertical (z)"),
    "wc": (0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None, 1.0, "seat back x"),
    "we": (0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None, 1.0, "rotational"),
    "wj": (0.4, 100.0, _INF, _INF, None, 3.75, 0.91, 5.32, 0.91, 1.0, "head"),
    "wf": (0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0, "motion sickness"),
    "wp": (0.0, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0,
           "EN 12299 P_CT, W_d without high-pass (comfpy Wp)"),
}
#: W_b: railway vertical (ISO 2631-4, BS 6841); K = 1.024 at HF equals 0.4 at DC.
_WB = {
    "iso8041": (0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024,
                "W_b per ISO 8041 / BS 6841 (Q4 = 0.55, Q5 = 0.9, Q6 = 0.95)"),
    "en12299_impl": (0.4, 100.0, 16.0, 16.0, 0.63, 2.5, 0.8, 4.0, 0.8, 1.024,
                     "W_b as implemented in open EN/ENV 12299 codes (janiex/SimulinkMatlab "
                     "env12299.m, comfpy filters.Wb): Q4 = 0.63, Q5 = Q6 = 0.8"),
}
WEIGHTINGS = ("wb", "wc", "wd", "we", "wf", "wj", "wk", "wp")
WB_VARIANTS = tuple(_WB)
_DESIGNS = ("matched", "bilinear")


def weighting_parameters(name: str, *, wb_variant: str = "iso8041") -> WeightingParameters:
    """Parameters of weighting ``name`` (``"wd"``, ``"wk"``, ``"wb"``, ... ; case-free).

    ``wb_variant`` (``"iso8041"`` or ``"en12299_impl"``, docs/ride-comfort.md, "W_b ambiguity")
    selects the W_b set; it is validated for every weighting and only used for ``"wb"``.
    """
    if wb_variant not in _WB:
        raise did_you_mean(wb_variant, WB_VARIANTS, what="wb_variant")
    key = str(name).strip().lower().replace("_", "")
    if key not in WEIGHTINGS:
        raise did_you_mean(key, WEIGHTINGS, what="frequency weighting")
    if key == "wb":
        *vals, use = _WB[wb_variant]
        src = f"{use}; railway vertical"
    else:
        *vals, use = _TABLE[key]
        src = f"{_ISO}; {use}"
    return WeightingParameters(key, *vals, source=src)


def _analog_sections(p: WeightingParameters) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Analog biquads (kind, b, a), polynomials in s, highest power first."""
    w = _omega
    secs = []
    if p.f1_hz > 0:
        w1 = w(p.f1_hz)
        secs.append(("hp", np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / _Q, w1**2])))
    w2 = w(p.f2_hz)
    secs.append(("lp", np.array([0.0, 0.0, w2**2]), np.array([1.0, w2 / _Q, w2**2])))
    if math.isfinite(p.f4_hz):
        w4 = w(p.f4_hz)
        b1 = w4**2 / w(p.f3_hz) if math.isfinite(p.f3_hz) else 0.0
        secs.append(("lp", np.array([0.0, b1, w4**2]), np.array([1.0, w4 / p.q4, w4**2])))
    if p.f5_hz is not None:
        w5, w6 = w(p.f5_hz), w(p.f6_hz)
        secs.append(("shelf", np.array([1.0, w5 / p.q5, w5**2]),
                     np.array([1.0, w6 / p.q6, w6**2])))
    return secs


def _omega(f_hz: float) -> float:
    return 2.0 * math.pi * f_hz


def weighting_response(name: str, frequency_hz, *, wb_variant: str = "iso8041"):
    """Complex analog response W(j2πf) of weighting ``name`` at ``frequency_hz`` [Hz].

    Formula in the module docstring (ISO 2631-1 Annex A, ISO 8041). Reference magnitudes:
    |W_d| = 1.011, 0.512, 0.100 at 1, 4, 20 Hz; |W_k(6.3 Hz)| = 1.054.
    """
    p = weighting_parameters(name, wb_variant=wb_variant)
    f = np.asarray(frequency_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ParameterError("frequency_hz must be finite and >= 0")
    s = 2j * math.pi * f
    h = np.full(f.shape, p.gain, dtype=complex)
    for _, b, a in _analog_sections(p):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return h[()] if h.ndim == 0 else h


def _bilinear_biquad(b, a, fs_hz: float, f_warp_hz: float):
    """Bilinear transform s = K(1 − z⁻¹)/(1 + z⁻¹), K = ω_p/tan(ω_p/(2fs)) (pre-warped)."""
    wp = _omega(f_warp_hz)
    k = wp / math.tan(wp / (2.0 * fs_hz))

    def tr(c):
        c2, c1, c0 = c
        return np.array([c2 * k * k + c1 * k + c0, 2.0 * (c0 - c2 * k * k),
                         c2 * k * k - c1 * k + c0])

    bz, az = tr(b), tr(a)
    return bz / az[0], az / az[0]


def _matched_biquad(b, a, fs_hz: float):
    """Poles by z = e^{pT}; numerator fitted to the analog magnitude (see module docstring).

    |B(e^{jω})|² = B0 φ0 + B1 φ1 + B2 φ2 with φ1 = sin²(ω/2), φ0 = 1 − φ1, φ2 = 4φ0φ1,
    B0 = (b0+b1+b2)², B1 = (b0−b1+b2)², B2 = −4b0b2 (Vicanek 2016); B is linear in the data,
    solved by relative least squares, then factored into a minimum-phase b.
    """
    t = 1.0 / fs_hz
    az = np.real(np.poly(np.exp(np.roots(a) * t)))
    a0, a1, a2 = az
    f_n = math.sqrt(a[2] / a[0]) / (2.0 * math.pi)
    f = np.geomspace(min(f_n, fs_hz) / 100.0, 0.35 * fs_hz, 256)
    om = 2.0 * math.pi * f * t
    ph1 = np.sin(om / 2.0) ** 2
    ph0 = 1.0 - ph1
    ph2 = 4.0 * ph0 * ph1
    s = 2j * math.pi * f
    target = np.abs(np.polyval(b, s) / np.polyval(a, s)) ** 2 * (
        (a0 + a1 + a2) ** 2 * ph0 + (a0 - a1 + a2) ** 2 * ph1 - 4.0 * a0 * a2 * ph2)
    m = np.column_stack([ph0, ph1, ph2]) / target[:, None]
    b0_, b1_, b2_ = np.linalg.lstsq(m, np.ones_like(f), rcond=None)[0]
    r0, r1 = math.sqrt(max(b0_, 0.0)), math.sqrt(max(b1_, 0.0))
    w_ = 0.5 * (r0 + r1)
    c0 = 0.5 * (w_ + math.sqrt(max(w_ * w_ + b2_, 0.0)))
    bz = np.array([c0, 0.5 * (r0 - r1), -b2_ / (4.0 * c0)])
    return bz, az


def _check_fs(fs_hz, p: WeightingParameters) -> float:
    fs = float(fs_hz)
    if not (math.isfinite(fs) and fs > 2.0 * p.f2_hz):
        raise ParameterError(
            f"fs_hz={fs_hz!r} too low for {p.name}: must exceed 2·f2 = {2 * p.f2_hz:g} Hz "
            "(band limit below Nyquist); upsample, e.g. scipy.signal.resample_poly"
        )
    return fs


def weighting_sos(name: str, fs_hz: float, *, wb_variant: str = "iso8041",
                  design: str = "matched") -> np.ndarray:
    """Digital weighting filter as second-order sections (``scipy.signal.sosfilt``).

    Parameters
    ----------
    name : str
        Weighting (see :data:`WEIGHTINGS`).
    fs_hz : float
        Sampling frequency [Hz]; must exceed 2·f₂ (200 Hz for all but W_f).
    wb_variant : {"iso8041", "en12299_impl"}
        W_b parameter set.
    design : {"matched", "bilinear"}
        See the module docstring; ``"matched"`` is within 1 % of the analog magnitude up to
        0.3·fs, ``"bilinear"`` within about 3 % up to 0.1·fs only.

    Returns
    -------
    ndarray, shape (n_sections, 6)
    """
    p = weighting_parameters(name, wb_variant=wb_variant)
    if design not in _DESIGNS:
        raise did_you_mean(design, _DESIGNS, what="filter design")
    fs = _check_fs(fs_hz, p)
    rows = []
    for kind, b, a in _analog_sections(p):
        f_n = math.sqrt(a[2]) / (2.0 * math.pi)
        if design == "bilinear" or kind != "lp":
            bz, az = _bilinear_biquad(b, a, fs, f_n)
        else:
            bz, az = _matched_biquad(b, a, fs)
        rows.append(np.concatenate([bz, az]))
    sos = np.array(rows)
    sos[0, :3] *= p.gain
    return sos


def _check_signal(x, fs_hz, *, what: str = "acceleration_m_s2") -> tuple[np.ndarray, float]:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1 or arr.size < 2:
        raise ParameterError(f"{what} must be a 1-D array with at least 2 samples")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{what} contains NaN or inf")
    fs = float(fs_hz)
    if not (math.isfinite(fs) and fs > 0):
        raise ParameterError(f"fs_hz must be finite and > 0, got {fs_hz!r}")
    return arr, fs


def apply_weighting(acceleration_m_s2, fs_hz: float, *, weighting: str = "wd",
                    wb_variant: str = "iso8041") -> np.ndarray:
    """Frequency-weighted acceleration [m/s²] (causal ``sosfilt``, zero initial state)."""
    a, fs = _check_signal(acceleration_m_s2, fs_hz)
    return signal.sosfilt(weighting_sos(weighting, fs, wb_variant=wb_variant), a)


def weighted_rms(acceleration_m_s2, fs_hz: float, *, weighting: str = "wd",
                 wb_variant: str = "iso8041") -> float:
    """Overall r.m.s. [m/s²] of the weighted acceleration (ISO 2631-1 §6.1, a_w).

    The signal must last at least 1/f₁ (2.5 s for W_d), the period of the lowest weighting
    corner; the filter starts from rest, so its transient is included.
    """
    a, fs = _check_signal(acceleration_m_s2, fs_hz)
    p = weighting_parameters(weighting, wb_variant=wb_variant)
    f_low = p.f1_hz if p.f1_hz > 0 else p.f2_hz
    if a.size / fs < 1.0 / f_low:
        raise ParameterError(
            f"signal lasts {a.size / fs:.3g} s, need at least 1/f1 = {1 / f_low:.3g} s"
        )
    aw = apply_weighting(a, fs, weighting=weighting, wb_variant=wb_variant)
    return float(np.sqrt(np.mean(aw**2)))


@dataclass(frozen=True, eq=False)
class EN12299LateralResult:
    """Lateral comfort indices after EN 12299 (floor, y direction, W_d).

    Attributes
    ----------
    cc_y_m_s2 : ndarray
        Continuous comfort Cc_y: r.m.s. of W_d-weighted lateral acceleration over each
        window [m/s²].
    window_start_s : ndarray
        Start time of each window [s].
    a_yp95_m_s2 : float
        95th percentile of ``cc_y_m_s2`` (``numpy.percentile``, linear) [m/s²].
    n_mv_lateral : float
        6·a_yp95 — the lateral-only term of N_MV. **Partial**: the full
        N_MV = 6·sqrt(a_XP95² + a_YP95² + a_ZP95²) needs x and z as well.
    is_partial : bool
        Always True (see ``n_mv_lateral``).
    window_s, overlap, fs_hz, discard_s : float
        Settings used.
    """

    cc_y_m_s2: np.ndarray
    window_start_s: np.ndarray
    a_yp95_m_s2: float
    n_mv_lateral: float
    window_s: float
    overlap: float
    fs_hz: float
    discard_s: float = 0.0
    is_partial: bool = True
    note: str = "lateral-only term of N_MV (6·a_YP95^Wd); partial, not the full N_MV"


def en12299_lateral(acceleration_m_s2, fs_hz: float, *, window_s: float = 5.0,
                    overlap: float = 0.0, discard_s: float = 0.0) -> EN12299LateralResult:
    """Cc_y, a_YP95 and the lateral-only N_MV term of EN 12299:2009.

    See docs/ride-comfort.md, "EN 12299, lateral".

    Parameters
    ----------
    acceleration_m_s2 : array_like
        Lateral floor acceleration [m/s²], sampled at ``fs_hz`` (> 200 Hz, W_d band limit).
    window_s : float
        Window length [s], 5 s in EN 12299.
    overlap : float
        Fraction of window overlap in [0, 1); 0 (default) gives non-overlapping windows.
    discard_s : float
        Initial time [s] left out of the windows (the filter still runs over it), e.g. to
        skip the start-up transient of a simulation; window start times stay absolute.

    Notes
    -----
    The percentile is taken over all windows of the record (EN 12299 uses 5-min zones, i.e.
    60 values of 5 s); a trailing part shorter than one window is ignored. The W_d filter
    starts from rest; its transient (about 2 s) falls into the first window unless
    ``discard_s`` skips it.
    """
    a, fs = _check_signal(acceleration_m_s2, fs_hz)
    win = float(window_s)
    if not (math.isfinite(win) and win > 0):
        raise ParameterError(f"window_s must be finite and > 0, got {window_s!r}")
    ov = float(overlap)
    if not (0.0 <= ov < 1.0):
        raise ParameterError(f"overlap must be in [0, 1), got {overlap!r}")
    n_win = int(round(win * fs))
    if n_win < 2 or a.size < n_win:
        raise ParameterError(
            f"signal lasts {a.size / fs:.4g} s; EN 12299 needs at least one {win:g} s window"
        )
    aw = apply_weighting(a, fs, weighting="wd")
    step = max(1, int(round(n_win * (1.0 - ov))))
    skip = float(discard_s)
    if not (math.isfinite(skip) and skip >= 0.0):
        raise ParameterError(f"discard_s must be finite and >= 0, got {discard_s!r}")
    first = int(round(skip * fs))
    if a.size - first < n_win:
        raise ParameterError(
            f"after discard_s={skip:g} s the signal lasts {(a.size - first) / fs:.4g} s; "
            f"EN 12299 needs at least one {win:g} s window"
        )
    starts = np.arange(first, a.size - n_win + 1, step)
    csum = np.concatenate([[0.0], np.cumsum(aw * aw)])
    cc = np.sqrt(np.maximum((csum[starts + n_win] - csum[starts]) / n_win, 0.0))
    p95 = float(np.percentile(cc, 95.0))
    return EN12299LateralResult(cc_y_m_s2=cc, window_start_s=starts / fs, a_yp95_m_s2=p95,
                                n_mv_lateral=6.0 * p95, window_s=win, overlap=ov, fs_hz=fs,
                                discard_s=skip)


# ------------------------------------------------------------------------- Sperling

_DIRECTIONS = ("lateral", "vertical")


def _check_direction(direction: str) -> str:
    if direction not in _DIRECTIONS:
        raise did_you_mean(direction, _DIRECTIONS, what="Sperling direction")
    return direction


def sperling_b(frequency_hz, *, direction: str):
    """Sperling weighting B(f): B_v (vertical), B_h = 1.25·B_v (lateral).

    B_v = 0.588·sqrt[(1.911 f² + (0.25 f²)²) / ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²)],
    with 0.277 (not 0.2777) as in tobias-bettinger/comfpy ``filters.py`` (docs/ride-comfort.md,
    Sources).
    """
    _check_direction(direction)
    f = np.asarray(frequency_hz, dtype=float)
    f2 = f * f
    bv = 0.588 * np.sqrt((1.911 * f2 + (0.25 * f2) ** 2)
                         / ((1.0 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f2 * f) ** 2))
    return 1.25 * bv if direction == "lateral" else bv


def sperling_wz(acceleration_m_s2, fs_hz: float, *, direction: str = "lateral",
                band_hz: tuple[float, float] = (0.5, 30.0), nperseg: int | None = None) -> float:
    """Sperling ride index W_z by the spectral method (docs/ride-comfort.md, "Sperling W_z").

    W_z = [∫ 2·G_a(f)·B²(f) df]^(1/6.67) over ``band_hz``, G_a the one-sided Welch PSD
    (Hann, ``nperseg`` default 10 s or the whole record) of the acceleration in cm/s²,
    B as in :func:`sperling_b`. The factor 2 makes a tone of peak A give (A·B)^0.3, the
    discrete formula (comfpy ``weighting.py``: ``(2*trapz(cWz))**0.15``).

    Requires fs > 2·band_hz[1] and a record of at least 4 s (resolution <= 0.25 Hz).
    """
    _check_direction(direction)
    a, fs = _check_signal(acceleration_m_s2, fs_hz)
    lo, hi = (float(v) for v in band_hz)
    if not (0.0 <= lo < hi):
        raise ParameterError(f"band_hz must satisfy 0 <= low < high, got {band_hz!r}")
    if fs <= 2.0 * hi:
        raise ParameterError(f"fs_hz={fs:g} too low: must exceed 2·{hi:g} Hz")
    if a.size / fs < 4.0:
        raise ParameterError(f"signal lasts {a.size / fs:.3g} s; Sperling W_z needs >= 4 s")
    if nperseg is None:
        nperseg = min(a.size, int(round(10.0 * fs)))
    if not (isinstance(nperseg, (int, np.integer)) and 4.0 * fs <= nperseg <= a.size):
        raise ParameterError(f"nperseg must be an integer in [4·fs, {a.size}], got {nperseg!r}")
    f, g = signal.welch(100.0 * a, fs=fs, window="hann", nperseg=int(nperseg))
    m = (f >= lo) & (f <= hi)
    total = 2.0 * np.sum(g[m] * sperling_b(f[m], direction=direction) ** 2) * (f[1] - f[0])
    return float(total ** (1.0 / 6.67))


def sperling_wz_tone(peak_acc_cm_s2, frequency_hz, *, direction: str):
    """Discrete Sperling index of a harmonic: W_z = 0.896·(A³·F(f)/f)^(1/10).

    A peak acceleration [cm/s²], f [Hz] >= 0.5. Vertical F = 0.325 f² (< 5.9 Hz),
    400/f² (5.9-20 Hz), 1 (>= 20 Hz); lateral F = 0.8 f² (< 5.4 Hz), 650/f² (5.4-26 Hz),
    1 (>= 26 Hz) (GB 5599 form, from the literature, unverified; docs/ride-comfort.md,
    Sources).
    """
    _check_direction(direction)
    amp = np.asarray(peak_acc_cm_s2, dtype=float)
    f = np.asarray(frequency_hz, dtype=float)
    if not (np.all(np.isfinite(amp)) and np.all(amp >= 0)):
        raise ParameterError("peak_acc_cm_s2 must be finite and >= 0")
    if not (np.all(np.isfinite(f)) and np.all(f >= 0.5)):
        raise ParameterError("frequency_hz must be finite and >= 0.5 Hz")
    c_lo, f_a, c_hi, f_b = (0.325, 5.9, 400.0, 20.0) if direction == "vertical" else \
        (0.8, 5.4, 650.0, 26.0)
    big_f = np.where(f < f_a, c_lo * f * f, np.where(f < f_b, c_hi / (f * f), 1.0))
    out = 0.896 * (amp**3 * big_f / f) ** 0.1
    return float(out) if out.ndim == 0 else out


def sperling_total(values) -> float:
    """Combined index (Σ W_z,i^10)^(1/10) of several components or frequencies."""
    w = np.asarray(values, dtype=float)
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ParameterError("values must be a non-empty set of finite W_z >= 0")
    return float(np.sum(w**10) ** 0.1)
