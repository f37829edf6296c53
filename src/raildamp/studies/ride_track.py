"""The track a ride runs on: the speeds and wavelength window checked, the alignment
profile synthesized or band-limited (:func:`prepare_track`, :func:`band_limit_profile`),
and the engine input ``yw(t) = η(V·t)`` built from it for each speed (streamed in chunks
or sampled once on the engine's grid), with the track's description for the settings.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..errors import ParameterError
from ..excitation import SampledInput
from ..excitation.spectra import TrackSpectrum, get_spectrum
from ..excitation.track import TrackIrregularity, _uniform_step, synthesize_irregularity

__all__ = ["band_limit_profile", "prepare_track"]


def _check_speeds(speed_kmh) -> np.ndarray:
    from ..parameters.speed import check_speeds_kmh

    return check_speeds_kmh(speed_kmh)


def _check_window(wavelength_min_m, wavelength_max_m) -> tuple[float, float]:
    lo, hi = float(wavelength_min_m), float(wavelength_max_m)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo > 0.0 and hi > 0.0):
        raise ParameterError(
            f"wavelength window must be finite and > 0, got ({wavelength_min_m!r}, "
            f"{wavelength_max_m!r}) m")
    if hi <= lo:
        raise ParameterError(
            f"inverted wavelength window: wavelength_min_m={lo!r} >= wavelength_max_m={hi!r}")
    return lo, hi


def band_limit_profile(profile: TrackIrregularity, *, wavelength_min_m: float = 1.0,
                       wavelength_max_m: float = 120.0) -> TrackIrregularity:
    """Band-limit a (measured) profile to the wavelength window λ_min ≤ λ ≤ λ_max.

    A non-uniform profile is first resampled linearly onto a uniform grid of its median
    step. The linear trend is removed and the record extended by its mirror image, so the
    periodic FFT sees no jump at the wrap (the even extension is continuous); every bin outside
    1/λ_max ≤ n ≤ 1/λ_min [1/m] is zeroed (brick-wall) and the first half kept. λ_min must
    be at least two steps. Content just outside the band leaks in by the usual finite-record
    sidelobes (a 1 mm, 417 m wave leaves about 0.02 mm inside a 1-120 m band).

    Returns
    -------
    TrackIrregularity
        ``method="measured"``, uniform positions, ``band_wavelength_m`` set.
    """
    lo, hi = _check_window(wavelength_min_m, wavelength_max_m)
    x = profile.position_m
    step = _uniform_step(x)
    if step is None:  # resample onto a uniform grid of the median step
        step = float(np.median(np.diff(x)))
        n = int(math.floor((x[-1] - x[0]) / step * (1.0 + 1e-9))) + 1
        xu = x[0] + step * np.arange(n)
        y = np.interp(xu, x, profile.irregularity_m)
    else:
        xu, y, n = x, profile.irregularity_m, x.size
    if lo < 2.0 * step:
        raise ParameterError(
            f"wavelength_min_m={lo!r} is shorter than two sample steps ({2 * step:.4g} m) "
            "of the profile")
    if n < 16 or profile.length_m < hi:
        raise ParameterError(
            f"profile of {profile.length_m:.4g} m is too short for wavelength_max_m={hi!r}")
    y = y - np.polyval(np.polyfit(xu - xu[0], y, 1), xu - xu[0])
    mirrored = np.concatenate([y, y[::-1]])  # even extension: periodic and continuous
    spec = np.fft.rfft(mirrored)
    nu = np.fft.rfftfreq(2 * n, d=step)
    spec[(nu < 1.0 / hi) | (nu > 1.0 / lo)] = 0.0
    return TrackIrregularity(position_m=xu, irregularity_m=np.fft.irfft(spec, n=2 * n)[:n],
                             component=profile.component, method="measured",
                             band_wavelength_m=(lo, hi), unit=profile.unit)


def prepare_track(track, *, length_m: float, seed: int | None = None,
                  rng: np.random.Generator | None = None, method: str = "cosines",
                  wavelength_min_m: float = 1.0, wavelength_max_m: float = 120.0,
                  n_components: int = 4000) -> TrackIrregularity:
    """The alignment profile a ride runs on.

    Parameters
    ----------
    track : str, TrackSpectrum or TrackIrregularity
        Spectrum name or object: synthesized over ``length_m`` (step min(0.25 m, λ_min/4));
        a synthesized profile: used as given; a measured profile (``method="measured"``,
        e.g. from :func:`~raildamp.excitation.read_irregularity_csv`): band-limited to the
        window by :func:`band_limit_profile`.
    length_m : float
        Track length needed [m] (the longest V·duration).

    Raises
    ------
    ParameterError
        Inverted or non-positive window, seed given with a ready profile, non-alignment
        component, profile shorter than ``length_m``.
    """
    lo, hi = _check_window(wavelength_min_m, wavelength_max_m)
    if isinstance(track, str):
        track = get_spectrum(track, "alignment")
    if isinstance(track, TrackSpectrum):
        if track.component != "alignment":
            raise ParameterError(f"a lateral ride needs an alignment spectrum, got "
                                 f"{track.component!r}")
        dx = min(0.25, lo / 4.0)
        return synthesize_irregularity(track, length_m=length_m + 2.0 * dx, dx_m=dx,
                                       wavelength_min_m=lo, wavelength_max_m=hi, method=method,
                                       seed=seed, rng=rng, n_components=n_components)
    if not isinstance(track, TrackIrregularity):
        raise ParameterError("track must be a spectrum name, a TrackSpectrum or a "
                             "TrackIrregularity")
    if seed is not None or rng is not None:
        raise ParameterError("seed/rng apply to synthesized tracks only, not to a given profile")
    if track.component != "alignment" or track.unit != "m":
        raise ParameterError(f"a lateral ride needs an alignment profile in m, got "
                             f"{track.component!r} in {track.unit}")
    if track.method == "measured":
        track = band_limit_profile(track, wavelength_min_m=lo, wavelength_max_m=hi)
    if track.length_m < length_m * (1.0 - 1e-12):
        raise ParameterError(
            f"track is {track.length_m:.6g} m long; the ride needs {length_m:.6g} m "
            "(fastest speed × duration): shorten the duration or lower the speed")
    return track


def _streamed_input(track: TrackIrregularity, speeds_kmh: np.ndarray) -> SampledInput:
    """yw(t) = η(V·t) for each speed, evaluated for whatever times a chunk asks."""
    signals = [track.signal_at_speed(speed_m_s=v / 3.6) for v in speeds_kmh]
    lam_min = track.band_wavelength_m[0] if track.band_wavelength_m else \
        2.0 * float(np.min(np.diff(track.position_m)))
    return SampledInput(signals, labels={"speed_kmh": speeds_kmh},
                        max_frequency_hz=float(np.max(speeds_kmh)) / 3.6 / lam_min,
                        description=_track_description(track))


class _CachedSignal:
    """``yw(t)`` that returns precomputed samples on the engine's time grid."""

    def __init__(self, fn: Callable, times_s: np.ndarray):
        self._fn = fn
        self._t = times_s
        self._y = np.asarray(fn(times_s), dtype=float)

    def __call__(self, times_s):
        t = np.asarray(times_s, dtype=float)
        if t.shape == self._t.shape and np.array_equal(t, self._t):
            return self._y
        return self._fn(t)


def _sampled_input(track: TrackIrregularity, speeds_kmh: np.ndarray, *, duration: float,
                   dt: float) -> SampledInput:
    n_steps = int(round(duration / dt))
    times = 0.5 * np.arange(2 * n_steps + 1) * dt  # the engine's sampling grid (k_offset 0)
    signals = [_CachedSignal(track.signal_at_speed(speed_m_s=v / 3.6), times)
               for v in speeds_kmh]
    lam_min = track.band_wavelength_m[0] if track.band_wavelength_m else \
        2.0 * float(np.min(np.diff(track.position_m)))
    return SampledInput(signals, labels={"speed_kmh": speeds_kmh},
                        max_frequency_hz=float(np.max(speeds_kmh)) / 3.6 / lam_min,
                        description=_track_description(track))


def _track_description(track: TrackIrregularity) -> dict:
    d = {"track_spectrum": track.spectrum_name, "track_component": track.component,
         "track_method": track.method, "track_seed": track.seed,
         "track_band_wavelength_m": list(track.band_wavelength_m or ()),
         "track_length_m": track.length_m, "track_rms_m": track.rms_m,
         "track_target_rms_m": track.target_rms_m}
    if track.amplitudes_m is not None:
        d["track_n_components"] = int(track.amplitudes_m.size)
    return d
