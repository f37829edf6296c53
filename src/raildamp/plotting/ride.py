"""Figures of the ride study: track PSD over its target spectrum, comfort against speed.

matplotlib is imported lazily, figures are built without pyplot on an Agg canvas, and every
function returns ``(fig, axes)`` without showing anything.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..errors import ParameterError

__all__ = ["plot_track_psd", "plot_comfort_vs_speed", "METRIC_LABELS"]

#: Axis label of each ride metric.
METRIC_LABELS = {
    "rms_acceleration_m_s2": "r.m.s. carbody lateral acceleration [m/s²]",
    "wd_rms_m_s2": "$W_d$-weighted r.m.s. $a_{wy}$ [m/s²]",
    "sperling_wz": "Sperling $W_z$, lateral [-]",
    "en12299_lateral": "EN 12299 partial $N_{MV}$, 6·$a_{YP95}$ [-]",
    "a_yp95_m_s2": "EN 12299 $a_{YP95}$ [m/s²]",
    "rms_stroke_m": "r.m.s. stroke [m]",
}


def _new_figure(n_axes: int = 1, *, size=(6.4, 4.2), ncols: int | None = None):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    ncols = n_axes if ncols is None else ncols
    nrows = -(-n_axes // ncols)
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()[:n_axes]
    return fig, list(axes)


def _reciprocal_2pi(x):
    """2π/x (Ω ↔ λ), quiet at 0 (matplotlib probes the axis limits)."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return 2.0 * math.pi / x


def plot_track_psd(track, spectrum=None, *, speed_kmh: float | None = None,
                   nperseg: int | None = None, ax=None):
    """Welch PSD of a profile over its target one-sided spectrum, S(Ω) against Ω.

    Parameters
    ----------
    track : TrackIrregularity
        Uniformly sampled profile.
    spectrum : TrackSpectrum or str, optional
        Target; default the profile's own (``track.spectrum_name``, its component).
    speed_kmh : float, optional
        Adds a top axis in temporal frequency f = V·Ω/2π [Hz]; otherwise the top axis is
        the wavelength λ = 2π/Ω [m].
    nperseg : int, optional
        Welch segment length (default of :meth:`TrackIrregularity.welch_psd`).
    ax : matplotlib Axes, optional

    Returns
    -------
    fig, ax
    """
    from ..excitation.spectra import get_spectrum

    if spectrum is None and track.spectrum_name is not None:
        spectrum = get_spectrum(track.spectrum_name, track.component)
    elif isinstance(spectrum, str):
        spectrum = get_spectrum(spectrum, track.component)
    if speed_kmh is not None and not (math.isfinite(speed_kmh) and speed_kmh > 0):
        raise ParameterError(f"speed_kmh must be finite and > 0, got {speed_kmh!r}")
    if ax is None:
        fig, (ax,) = _new_figure(1)
    else:
        fig = ax.figure
    est = track.welch_psd(nperseg=nperseg)
    keep = est.omega_rad_m > 0
    om, s = est.omega_rad_m[keep], est.psd[keep]
    unit = "m²/(rad/m)" if track.unit == "m" else "rad²/(rad/m)"
    ax.loglog(om, np.where(s > 0, s, np.nan), lw=0.8, color="C0",
              label="Welch estimate of the profile")
    band = track.band_wavelength_m
    if band is not None:
        lo, hi = 2 * math.pi / band[1], 2 * math.pi / band[0]
        ax.axvspan(lo, hi, color="0.92", zorder=0, label=f"band λ {band[0]:g}–{band[1]:g} m")
    if spectrum is not None:
        grid = np.geomspace(om[0], om[-1], 400)
        target = spectrum.psd(grid)
        ax.loglog(grid, target, color="k", lw=1.2, ls="--" if band else "-",
                  label=f"target {spectrum.name} {spectrum.component}")
        if band is not None:
            inside = (grid >= lo) & (grid <= hi)
            ax.loglog(grid[inside], target[inside], color="k", lw=1.6)
        pos = s[s > 0]
        if pos.size:
            ax.set_ylim(max(pos.min(), target.min()) * 0.3, max(pos.max(), target.max()) * 3)
    ax.set_xlabel("spatial angular frequency Ω [rad/m]")
    ax.set_ylabel(f"one-sided PSD S(Ω) [{unit}]")
    rms = track.rms_m * 1e3
    title = f"{track.spectrum_name or 'measured'} {track.component}: rms {rms:.3g} " \
            f"{'mm' if track.unit == 'm' else 'mrad'}"
    if track.seed is not None:
        title += f", seed {track.seed}"
    ax.set_title(title, fontsize=10)
    if speed_kmh is not None:
        v = speed_kmh / 3.6
        top = ax.secondary_xaxis("top", functions=(lambda x: x * v / (2 * math.pi),
                                                   lambda f: f * 2 * math.pi / v))
        top.set_xlabel(f"temporal frequency at {speed_kmh:g} km/h [Hz]")
    else:
        top = ax.secondary_xaxis("top", functions=(_reciprocal_2pi, _reciprocal_2pi))
        top.set_xlabel("wavelength λ [m]")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    return fig, ax


def plot_comfort_vs_speed(result, *, metrics: Sequence[str] = ("wd_rms_m_s2", "sperling_wz",
                                                               "en12299_lateral"),
                          axes=None):
    """Comfort indices against speed, one line per law.

    Parameters
    ----------
    result : RideResult
    metrics : sequence of str
        Columns of the result, one panel each.
    axes : sequence of matplotlib Axes, optional
        One per metric.

    Returns
    -------
    fig, axes : Figure, list of Axes
    """
    metrics = list(metrics)
    if not metrics:
        raise ParameterError("metrics must name at least one column")
    for m in metrics:
        result.metric(m)  # unknown names raise with a hint
    if axes is None:
        fig, axes = _new_figure(len(metrics), size=(4.2 * len(metrics), 4.0))
    else:
        axes = list(axes)
        if len(axes) != len(metrics):
            raise ParameterError(f"need {len(metrics)} axes, got {len(axes)}")
        fig = axes[0].figure
    v = result.speed_kmh
    for ax, m in zip(axes, metrics):
        values = result.metric(m)
        for i, (law, label) in enumerate(zip(result.laws, result.labels)):
            style = dict(color="k", ls="--") if law == "passive" else {}
            ax.plot(v, values[i], marker="o", ms=4, label=label, **style)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel(METRIC_LABELS.get(m, m))
        ax.grid(True, lw=0.3, alpha=0.5)
    trk = result.settings.get("track", {})
    band = trk.get("track_band_wavelength_m") or []
    where = f"{trk.get('track_spectrum') or 'measured'} track"
    if band:
        where += f", λ {band[0]:g}–{band[1]:g} m"
    if trk.get("track_seed") is not None:
        where += f", seed {trk['track_seed']}"
    fig.suptitle(f"Ride comfort against speed ({where})", fontsize=10)
    axes[0].legend(fontsize=8)
    return fig, axes
