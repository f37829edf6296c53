"""Frequency response from random input/output records (H1 estimator).

H1(f) = S_xy(f)/S_xx(f) with Welch auto- and cross-spectra (Bendat & Piersol, *Random Data*,
4th ed., Wiley 2010, ch. 6): unbiased by noise on the output, biased low by noise on the input.
``scipy.signal.csd(x, y)`` averages conj(X)·Y, so S_xy/S_xx is the transfer x → y.
Coherence γ² = |S_xy|²/(S_xx S_yy) in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..errors import ParameterError

__all__ = ["Transmissibility", "h1_transmissibility"]


@dataclass(frozen=True, eq=False)
class Transmissibility:
    """H1 estimate of the transfer from an input to an output record.

    Attributes
    ----------
    frequency_hz : ndarray
        Frequencies [Hz] (Welch grid, cropped to ``band_hz`` if given).
    magnitude : ndarray
        |H1| in output units per input unit (dimensionless for a transmissibility).
    phase_rad : ndarray
        arg H1 in (−π, π] [rad]; negative = output lags.
    coherence : ndarray
        Magnitude-squared coherence γ² in [0, 1].
    nperseg : int
        Welch segment length used.
    fs_hz : float
        Sampling frequency [Hz].

    Entries where S_xx = 0 are NaN.
    """

    frequency_hz: np.ndarray
    magnitude: np.ndarray
    phase_rad: np.ndarray
    coherence: np.ndarray
    nperseg: int
    fs_hz: float

    @property
    def response(self) -> np.ndarray:
        """Complex H1 = magnitude·exp(j·phase)."""
        return self.magnitude * np.exp(1j * self.phase_rad)


def h1_transmissibility(input_signal, output_signal, fs_hz: float, *,
                        nperseg: int | None = None,
                        band_hz: tuple[float, float] | None = None,
                        window: str = "hann") -> Transmissibility:
    """H1 estimate S_xy/S_xx of the linear transfer from ``input_signal`` to ``output_signal``.

    Parameters
    ----------
    input_signal, output_signal : array_like, shape (N,)
        Simultaneous records sampled at ``fs_hz`` (any consistent units).
    fs_hz : float
        Sampling frequency [Hz].
    nperseg : int, optional
        Welch segment length; default the largest power of two <= N/8 (at least 256 and at
        most N). The resolution fs/nperseg must be well below the half-power bandwidth
        2ζf_n of lightly damped modes, or the peak is under-estimated.
    band_hz : (float, float), optional
        Keep only low <= f <= high.
    window : str
        Welch window (Hann default, 50 % overlap).

    Returns
    -------
    Transmissibility
    """
    x = np.asarray(input_signal, dtype=float)
    y = np.asarray(output_signal, dtype=float)
    if x.ndim != 1 or y.shape != x.shape:
        raise ParameterError("input_signal and output_signal must be 1-D of equal length")
    if x.size < 16:
        raise ParameterError(f"need at least 16 samples, got {x.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ParameterError("signals contain NaN or inf")
    if np.ptp(x) == 0.0:
        raise ParameterError("input_signal is constant; H1 is undefined")
    fs = float(fs_hz)
    if not (math.isfinite(fs) and fs > 0.0):
        raise ParameterError(f"fs_hz must be finite and > 0, got {fs_hz!r}")
    if nperseg is None:
        nperseg = min(x.size, max(256, 1 << int(math.log2(max(x.size // 8, 1)))))
    if isinstance(nperseg, bool) or not isinstance(nperseg, (int, np.integer)) \
            or not 8 <= nperseg <= x.size:
        raise ParameterError(f"nperseg must be an integer in [8, {x.size}], got {nperseg!r}")
    if band_hz is not None:
        lo, hi = (float(v) for v in band_hz)
        if not (0.0 <= lo < hi <= fs / 2.0):
            raise ParameterError(
                f"band_hz must satisfy 0 <= low < high <= fs/2 = {fs / 2:g}, got {band_hz!r}"
            )
    kw = dict(fs=fs, window=window, nperseg=int(nperseg), detrend="constant")
    f, sxx = signal.welch(x, **kw)
    _, syy = signal.welch(y, **kw)
    _, sxy = signal.csd(x, y, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(sxx > 0, sxy / sxx, np.nan)
        coh = np.where(sxx * syy > 0, np.abs(sxy) ** 2 / (sxx * syy), np.nan)
    if band_hz is not None:
        keep = (f >= lo) & (f <= hi)
        f, h, coh = f[keep], h[keep], coh[keep]
    return Transmissibility(frequency_hz=f, magnitude=np.abs(h), phase_rad=np.angle(h),
                            coherence=np.clip(coh, 0.0, 1.0), nperseg=int(nperseg), fs_hz=fs)
