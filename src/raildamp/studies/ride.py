"""Ride comfort on a random track: laws × speeds on one seeded irregularity profile.

One lateral alignment profile η(x) is synthesized (or read and band-limited), and every
speed drives the quarter model with ``yw(t) = η(V·t)`` from x = 0, so all laws and all speeds
see the same track. The carbody lateral acceleration ÿ1 (``a1`` history, every step) is then
rated after the first ``settle`` seconds:

* ``rms_acceleration_m_s2``: unweighted r.m.s. of ÿ1 [m/s²];
* ``wd_rms_m_s2``: r.m.s. of the ISO 2631-1 W_d-weighted ÿ1, a_wy [m/s²] (the filter runs
  over the whole record from rest; only its output after ``settle`` is averaged);
* ``en12299_lateral``: the **lateral-only term of N_MV**, 6·a_YP95^Wd [-], with a_YP95 the
  95th percentile of the 5 s r.m.s. values Cc_y of the W_d-weighted ÿ1 (EN 12299). It is
  partial: the full N_MV = 6·sqrt(a_XP95² + a_YP95² + a_ZP95²) needs the longitudinal and
  vertical floor accelerations, which a lateral model does not have;
* ``sperling_wz``: Sperling's W_z, lateral, spectral method (B_h = 1.25·B_v, 0.5–30 Hz).

A model that declares EN 12299 floor positions (outputs ``a_floor_<pos>_m_s2``, e.g.
``front``, ``centre``, ``rear`` on ``full-lateral``; :mod:`raildamp.studies.positions`) gets,
per position, ``wd_rms_<pos>_m_s2``, ``a_yp95_<pos>_m_s2`` and ``en12299_lateral_<pos>``
(the partial N_MV there) rated as above, and with a carbody yaw output ``rms_yaw_rad``.
Each speed is checked on the model's linearisation (dampers at cmin, cs and cmax): a speed
where a mode has negative damping is run anyway (its diverged scenarios are NaN) and
reported in :attr:`RideResult.stability` with the mode.

Units: SI; speeds in km/h where named ``speed_kmh``. Conventions and the Wb/N_MV/Sperling
choices are in ``docs/ride-comfort.md`` and :mod:`raildamp.metrics.comfort`.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..control import ControlLaw, get_law
from .._io import json_default
from ..errors import ParameterError
from ..excitation import SampledInput
from ..excitation.spectra import TrackSpectrum, get_spectrum
from ..excitation.track import TrackIrregularity, _uniform_step, synthesize_irregularity
from ..metrics.comfort_stream import StreamingComfort
from ..parameters import ParameterSet
from .positions import floor_positions, yaw_output
from .selector import resolve_selector_frequencies, selector_records_dict
from .stability import speed_stability

__all__ = [
    "RIDE_COLUMNS",
    "RIDE_EXTRA_COLUMNS",
    "COLUMN_DESCRIPTIONS",
    "RideResult",
    "RandomInputResult",
    "run_ride",
    "random_input_transmissibility",
    "prepare_track",
    "band_limit_profile",
    "position_columns",
    "speed_stability",
]

#: CSV columns in order (the ``ride`` contract), then :data:`RIDE_EXTRA_COLUMNS`.
RIDE_COLUMNS = ("law", "speed_kmh", "rms_acceleration_m_s2", "wd_rms_m_s2", "sperling_wz",
                "en12299_lateral")
RIDE_EXTRA_COLUMNS = ("a_yp95_m_s2", "cc_y_max_m_s2", "rms_displacement_m", "rms_stroke_m",
                      "peak_stroke_m", "rms_force_n", "share_cmax", "track_rms_m")

#: What each metric column is, with its unit (also written into the JSON output).
COLUMN_DESCRIPTIONS = {
    "speed_kmh": "vehicle speed V [km/h]; yw(t) = alignment(V·t)",
    "rms_acceleration_m_s2": "r.m.s. of the unweighted carbody lateral acceleration after "
                             "settle [m/s^2]",
    "wd_rms_m_s2": "r.m.s. of the ISO 2631-1 W_d-weighted carbody lateral acceleration "
                   "after settle, a_wy [m/s^2]",
    "sperling_wz": "Sperling ride index W_z, lateral, spectral method: "
                   "[int 2 G_a B_h^2 df]^(1/6.67), G_a in (cm/s^2)^2/Hz, 0.5-30 Hz [-]",
    "en12299_lateral": "PARTIAL EN 12299 N_MV: lateral-only term 6*a_YP95^Wd (x and z "
                       "terms absent in a lateral model) [-]",
    "a_yp95_m_s2": "EN 12299 a_YP95^Wd: 95th percentile of the 5 s r.m.s. values Cc_y of "
                   "the W_d-weighted lateral acceleration (non-overlapping windows after "
                   "settle) [m/s^2]",
    "cc_y_max_m_s2": "largest 5 s r.m.s. value Cc_y [m/s^2]",
    "rms_displacement_m": "r.m.s. carbody lateral displacement y1 [m]",
    "rms_stroke_m": "r.m.s. suspension stroke y1 - y2 [m]",
    "peak_stroke_m": "largest |y1 - y2| [m]",
    "rms_force_n": "r.m.s. damper force c*(v1 - v2) [N]",
    "share_cmax": "share of samples with the damper at cmax [-]",
    "track_rms_m": "r.m.s. of the input yw over the evaluated window [m] (same for all laws)",
}

#: What the per-position columns are (``<pos>``: a floor position the model declares).
POSITION_COLUMN_DESCRIPTIONS = {
    "wd_rms_<pos>_m_s2": "r.m.s. of the W_d-weighted carbody floor lateral acceleration at "
                         "<pos> after settle [m/s^2]",
    "a_yp95_<pos>_m_s2": "EN 12299 a_YP95^Wd of the floor lateral acceleration at <pos> "
                         "[m/s^2]",
    "en12299_lateral_<pos>": "PARTIAL EN 12299 N_MV at <pos>: lateral-only term "
                             "6*a_YP95^Wd [-]",
    "rms_yaw_rad": "r.m.s. carbody yaw angle after settle [rad]",
}


def position_columns(model) -> tuple[str, ...]:
    """The per-position ride columns of ``model``, in table order (empty for a model
    without floor outputs, e.g. the quarter model)."""
    positions = [p for p, _ in floor_positions(model)]
    cols = tuple(f"wd_rms_{p}_m_s2" for p in positions)
    cols += tuple(f"en12299_lateral_{p}" for p in positions)
    cols += tuple(f"a_yp95_{p}_m_s2" for p in positions)
    return cols + (("rms_yaw_rad",) if yaw_output(model) else ())


def _describe_column(name: str) -> str:
    if name in COLUMN_DESCRIPTIONS:
        return COLUMN_DESCRIPTIONS[name]
    import re

    for pattern, text in POSITION_COLUMN_DESCRIPTIONS.items():
        regex = "^" + re.escape(pattern).replace(re.escape("<pos>"), "([a-z0-9]+)") + "$"
        match = re.match(regex, name)
        if match:
            return text.replace("<pos>", match.group(1)) if match.groups() else text
    return ""


_MIN_FS_HZ = 200.0  # W_d band limit f2 = 100 Hz must lie below Nyquist
_EN12299_WINDOW_S = 5.0
_SPERLING_BAND_HZ = (0.5, 30.0)


# ----------------------------------------------------------------------------- helpers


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


#: Steps simulated at once by :func:`run_ride` (131 s at 1 ms): histories of one chunk only.
RIDE_CHUNK_STEPS = 1 << 17


def _track_input(result, excitation, lo: int, hi: int, dt: float) -> np.ndarray:
    """The track input ``yw`` [m] of every scenario at steps ``lo+1 … hi`` (global): from the
    histories when the model records it, else from the excitation itself."""
    n_keep = hi - lo
    if "yw_m" in result.history_signals:
        return result.history_signal("yw_m")[:, :, result.history.shape[2] - n_keep:]
    times = (lo + 1 + np.arange(n_keep)) * dt
    rows = np.array([np.asarray(sig(times), dtype=float) for sig in excitation.signals])
    return np.broadcast_to(rows, (result.raw.shape[0],) + rows.shape)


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


# ----------------------------------------------------------------------------- results


def _fmt(v) -> str:
    return f"{v:.10g}" if isinstance(v, float) else str(v)


@dataclass(frozen=True, eq=False)
class RideResult:
    """Comfort of each law at each speed on one track.

    Attributes
    ----------
    laws, labels : tuple of str
        Law names (rows) and their legend labels.
    speed_kmh : ndarray, shape (n_speeds,)
        Speeds [km/h] (columns).
    metrics : dict of str to ndarray, shape (n_laws, n_speeds)
        Every column of :data:`RIDE_COLUMNS` (after ``law, speed_kmh``) and
        :data:`RIDE_EXTRA_COLUMNS`; see :data:`COLUMN_DESCRIPTIONS`.
    cc_y_m_s2 : ndarray, shape (n_laws, n_speeds, n_windows)
        EN 12299 continuous comfort Cc_y, one value per 5 s window [m/s²].
    window_start_s : ndarray, shape (n_windows,)
        Start time of each window [s].
    track : TrackIrregularity
        The profile driven (seed, spectrum, band, method inside).
    params : ParameterSet
        Parameters with the resolved selector frequencies (the given ones when they
        differ by speed, on a speed-dependent model: then see ``selector_frequencies``).
    selector_frequencies : dict of str to SelectorFrequency
        The fc/fcn used and where they came from
        (:func:`~raildamp.studies.selector.resolve_selector_frequencies`); one per speed,
        keyed ``"fc_hz@160km/h"``, when computed at each speed (``full-lateral``).
    settings : dict
        duration, dt, settle, evaluation, track and comfort settings.
    provenance : dict
        Versions, platform, timings.
    position_columns : tuple of str
        The per-position metric columns of a model with floor outputs (``full-lateral``:
        ``wd_rms_<pos>_m_s2`` ...); empty for the quarter model.
    stability : tuple of dict
        Per speed, the linearised vehicle's least damped mode (speed, mode, frequency,
        damping ratio): a speed above the critical speed is reported here.
    """

    laws: tuple[str, ...]
    labels: tuple[str, ...]
    speed_kmh: np.ndarray
    metrics: dict[str, np.ndarray] = field(repr=False)
    cc_y_m_s2: np.ndarray = field(repr=False)
    window_start_s: np.ndarray = field(repr=False)
    track: TrackIrregularity = field(repr=False)
    params: ParameterSet = field(repr=False)
    selector_frequencies: dict = field(repr=False)
    settings: dict = field(repr=False)
    provenance: dict = field(repr=False)
    position_columns: tuple[str, ...] = ()
    stability: tuple[dict, ...] = field(default=(), repr=False)

    def unstable_speeds(self) -> list[dict]:
        """The :attr:`stability` records of the speeds above the critical speed."""
        return [s for s in self.stability if not s["stable"]]

    def metric(self, name: str) -> np.ndarray:
        """A metric array (n_laws, n_speeds) by its column name."""
        if name not in self.metrics:
            from ..errors import did_you_mean

            raise did_you_mean(name, list(self.metrics), what="ride metric")
        return self.metrics[name]

    def index(self, law: str) -> int:
        """Row of ``law`` (name or label)."""
        for i, (name, label) in enumerate(zip(self.laws, self.labels)):
            if law in (name, label):
                return i
        from ..errors import did_you_mean

        raise did_you_mean(law, self.laws, what="law in this result")

    def records(self, *, extras: bool = True) -> list[dict]:
        """One dict per (law, speed), law-major, in the CSV column order: the
        :data:`RIDE_COLUMNS`, the model's per-position columns, then the extras."""
        cols = RIDE_COLUMNS[2:] + self.position_columns + (RIDE_EXTRA_COLUMNS if extras else ())
        rows = []
        for i, law in enumerate(self.laws):
            for j, v in enumerate(self.speed_kmh):
                row = {"law": law, "speed_kmh": float(v)}
                row.update({c: float(self.metrics[c][i, j]) for c in cols})
                rows.append(row)
        return rows

    def to_csv_text(self, *, extras: bool = True) -> str:
        """CSV: ``law, speed_kmh, rms_acceleration_m_s2, wd_rms_m_s2, sperling_wz,
        en12299_lateral``, the per-position columns (if the model has floor outputs), then
        the extras; 10 significant digits."""
        rows = self.records(extras=extras)
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(v) for k, v in row.items()})
        return buf.getvalue()

    def to_json_text(self) -> str:
        """JSON with settings, track, selector frequencies, column meanings, provenance,
        parameters, rows and the Cc_y series."""
        doc = {
            "settings": self.settings,
            "selector_frequencies": selector_records_dict(self.selector_frequencies),
            "columns": {c: _describe_column(c) for c in
                        RIDE_COLUMNS + self.position_columns + RIDE_EXTRA_COLUMNS
                        if c != "law"},
            "provenance": self.provenance,
            "parameters": self.params.to_dict(),
            "rows": self.records(),
            **({"stability": list(self.stability)}
               if self.position_columns or self.unstable_speeds() else {}),
            "cc_y_m_s2": {"window_start_s": self.window_start_s.tolist(),
                          "values": {law: self.cc_y_m_s2[i].tolist()
                                     for i, law in enumerate(self.laws)}},
        }
        return json.dumps(doc, indent=1, default=json_default, allow_nan=True)

    def save(self, path) -> None:
        """Write ``.csv`` or ``.json`` atomically (temporary file, then rename)."""
        from .._io import write_table

        write_table(path, csv_text=self.to_csv_text, json_text=self.to_json_text)

    def winners(self, metric: str, *, baseline: str | None = "passive") -> list[dict]:
        """Per speed: the law with the lowest ``metric``, the runner-up and the margins.

        Returns one dict per speed with ``speed_kmh, best, value, runner_up,
        runner_up_value, margin_pct`` (how much lower the best is than the runner-up, in %
        of the runner-up) and, if ``baseline`` is in the result, ``baseline_value`` and
        ``vs_baseline_pct`` (reduction from the baseline, in % of it).
        """
        m = self.metric(metric)
        base = None
        if baseline is not None and baseline in self.laws:
            base = self.index(baseline)
        out = []
        for j, v in enumerate(self.speed_kmh):
            order = np.argsort(m[:, j], kind="stable")
            best = int(order[0])
            row = {"speed_kmh": float(v), "metric": metric, "best": self.laws[best],
                   "value": float(m[best, j])}
            if order.size > 1:
                second = int(order[1])
                row.update(runner_up=self.laws[second], runner_up_value=float(m[second, j]),
                           margin_pct=float(100.0 * (1.0 - m[best, j] / m[second, j])))
            if base is not None:
                row.update(baseline=baseline, baseline_value=float(m[base, j]),
                           vs_baseline_pct=float(100.0 * (1.0 - m[best, j] / m[base, j])))
            out.append(row)
        return out

    def format_table(self, *, columns: Sequence[str] = RIDE_COLUMNS[2:]) -> str:
        """Markdown table, one row per (law, speed), like the CSV."""
        head = ["law", "speed_kmh", *columns]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for i, law in enumerate(self.laws):
            for j, v in enumerate(self.speed_kmh):
                vals = [f"{self.metrics[c][i, j]:.4g}" for c in columns]
                lines.append(f"| {law} | {v:g} | " + " | ".join(vals) + " |")
        return "\n".join(lines)


# ----------------------------------------------------------------------------- study


def _check_common(duration, dt, settle) -> tuple[float, float, float]:
    for name, val in (("duration", duration), ("dt", dt)):
        if not (isinstance(val, (int, float, np.integer, np.floating)) and math.isfinite(val)
                and val > 0):
            raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
    duration, dt, settle = float(duration), float(dt), float(settle)
    if 1.0 / dt <= _MIN_FS_HZ:
        raise ParameterError(
            f"dt = {dt:g} s is too coarse for comfort: the W_d filter needs a sampling rate "
            f"above {_MIN_FS_HZ:g} Hz (dt < {1 / _MIN_FS_HZ:g} s)")
    if not (math.isfinite(settle) and 0.0 <= settle < duration):
        raise ParameterError(f"settle must lie in [0, duration), got {settle!r} s")
    if duration - settle < _EN12299_WINDOW_S:
        raise ParameterError(
            f"duration - settle = {duration - settle:g} s: comfort needs at least one "
            f"{_EN12299_WINDOW_S:g} s EN 12299 window after settling")
    return duration, dt, settle


def _ride_groups(law_objs, params: ParameterSet, model, speeds: np.ndarray,
                 stability: list[dict]) -> tuple[list, dict, list[dict]]:
    """The ride's batches: ``[(law rows, speed columns, parameters)]``, the selector
    records, and the (law, speed) pairs not run.

    One batch of every law and speed, unless a mixed law on a speed-dependent model needs
    its selector frequency: that is the crossover at each speed
    (:func:`~raildamp.studies.selector.resolve_selector_frequencies`), so each speed is a
    batch of its own, its records keyed ``"<field>@<V>km/h"``. At a speed above the
    critical speed there is no crossover: the laws that need one are not run there (their
    metrics NaN, listed in the third item)."""
    from ..models import get_model

    m = get_model(model)
    missing = {l.selector for l in law_objs
               if l.selector and getattr(params.control, l.selector) is None}
    every = list(range(len(law_objs)))
    if not (m.speed_dependent and missing):
        resolved, info = resolve_selector_frequencies(law_objs, params, model=model)
        return [(every, list(range(speeds.size)), resolved)], info, []
    groups, info, not_run = [], {}, []
    for j, (v, st) in enumerate(zip(speeds.tolist(), stability)):
        rows = every
        if not st["stable"]:
            rows = [i for i in every if law_objs[i].selector not in missing]
            for i in every:
                if i not in rows:
                    not_run.append({
                        "law": law_objs[i].name, "speed_kmh": v,
                        "reason": f"no {law_objs[i].selector}: the vehicle is above its "
                                  "linear critical speed there, so its sweep has no "
                                  "crossover (give the value to run the law there)"})
            if not rows:
                continue
        resolved, records = resolve_selector_frequencies([law_objs[i] for i in rows], params,
                                                         model=model, speed_kmh=v)
        for sel, record in records.items():
            info[sel if record.speed_kmh is None else f"{sel}@{v:g}km/h"] = record
        groups.append((rows, [j], resolved))
    return groups, info, not_run


def run_ride(laws: Sequence[str | ControlLaw], speed_kmh, *, track="german-low",
             params: ParameterSet | None = None, duration: float = 120.0, dt: float = 1e-3,
             settle: float = 10.0, evaluation: str = "stage",
             controller_period: float | None = None, seed: int | None = None,
             rng: np.random.Generator | None = None, method: str = "cosines",
             wavelength_min_m: float = 1.0, wavelength_max_m: float = 120.0,
             n_components: int = 4000, model=None,
             progress: Callable[[int, int], None] | None = None) -> RideResult:
    """Ride comfort of ``laws`` at each speed on one seeded track.

    Parameters
    ----------
    laws : sequence of str or ControlLaw
        Rows of the result, e.g. :data:`raildamp.control.PAPER_LAWS`.
    model : str or VehicleModel, optional
        The vehicle model (default ``quarter-lateral``); the comfort is computed from its
        reference acceleration output (the carbody's).
    speed_kmh : float or sequence of float
        Speeds [km/h], > 0 (columns).
    track : str, TrackSpectrum or TrackIrregularity
        Alignment spectrum name (``german-low``, ``german-high``, ``china-hsr``,
        ``fra-1`` … ``fra-6``) or object, synthesized once over the longest V·duration;
        or a ready profile (see :func:`prepare_track`).
    params : ParameterSet, optional
        Default: the paper's. Missing fc/fcn are resolved by the selector policy
        (:func:`~raildamp.studies.selector.resolve_selector_frequencies`); on a
        speed-dependent model (``full-lateral``) at each speed, each speed then a batch of
        its own (a speed above the critical speed has no crossover: the laws that need one
        are not run there, their metrics NaN, ``settings["not_run"]``).
    duration, dt : float
        Simulated time per scenario and RK4 step [s]; 1/dt must exceed 200 Hz (W_d).
        The input's top frequency V/λ_min needs at least 10 steps per period.
    settle : float
        Initial time left out of every metric [s] (default 10: the model starts at rest
        while yw(0) ≠ 0).
    evaluation, controller_period
        As in :func:`raildamp.simulate.simulate`.
    seed, rng
        Random phases and bin jitter of the synthesis (seed recorded).
    method : {"cosines", "ifft"}
        Synthesis method (:func:`~raildamp.excitation.synthesize_irregularity`).
    wavelength_min_m, wavelength_max_m : float
        Wavelength window [m] of the synthesis (or of the band-limiting of a measured
        profile), default 1–120 m.
    n_components : int
        Cosines of the ``"cosines"`` synthesis.
    progress : callable, optional
        ``progress(done, total)`` in time chunks (:data:`RIDE_CHUNK_STEPS` steps each, all
        laws and speeds at once; one chunk for a model with delayed inputs, e.g.
        ``full-lateral``).

    Returns
    -------
    RideResult

    Raises
    ------
    ParameterError, UnknownNameError, StepSizeError

    Examples
    --------
    >>> from raildamp.studies.ride import run_ride
    >>> r = run_ride(["passive", "sh"], [160.0], duration=20.0, settle=5.0, seed=1)
    >>> r.metric("wd_rms_m_s2").shape
    (2, 1)
    """
    from ..simulate import Controller, simulate
    from ..simulate.result import provenance as _provenance

    t_start = time.perf_counter()
    law_objs = [get_law(l) for l in laws]
    if not law_objs:
        raise ParameterError("no law given")
    speeds = _check_speeds(speed_kmh)
    duration, dt, settle = _check_common(duration, dt, settle)
    params = ParameterSet() if params is None else params
    if not isinstance(params, ParameterSet):
        raise ParameterError("params must be a ParameterSet")
    length = float(np.max(speeds)) / 3.6 * duration
    trk = prepare_track(track, length_m=length, seed=seed, rng=rng, method=method,
                        wavelength_min_m=wavelength_min_m, wavelength_max_m=wavelength_max_m,
                        n_components=n_components)
    exc = _streamed_input(trk, speeds)
    from ..simulate import check_step_size

    for v in speeds:  # before fc/fcn; a speed-dependent model's modes move with V
        check_step_size([params], dt, exc.max_frequency_hz(), model=model, speed_kmh=float(v))
    stability = speed_stability(model, params, speeds)
    unstable = [s for s in stability if not s["stable"]]
    groups, selector_info, not_run = _ride_groups(law_objs, params, model, speeds, stability)
    positions = floor_positions(model)
    yaw_name = yaw_output(model)
    pos_cols = position_columns(model)

    fs = 1.0 / dt
    k0 = int(round(settle / dt))
    n_steps = int(round(duration / dt))
    ctrl_steps = 1 if controller_period is None else max(1, int(round(controller_period / dt)))
    chunk = max(ctrl_steps, (RIDE_CHUNK_STEPS // ctrl_steps) * ctrl_steps)
    from ..models import get_model

    if any(i.position_m for i in get_model(model).inputs):
        # a continued run cannot delay a sampled input (its samples before the chunk are
        # gone): a model with inputs behind the first runs in one chunk
        chunk = n_steps
    n_l, n_v = len(law_objs), speeds.size
    names = RIDE_COLUMNS[2:] + pos_cols + RIDE_EXTRA_COLUMNS
    metrics = {c: np.full((n_l, n_v), np.nan) for c in names}
    window_start = np.zeros(0)
    sim_wall = kernel = 0.0
    sim_settings = {}
    # time chunks of at most RIDE_CHUNK_STEPS steps, each continuing the last, every law in
    # one batch (the track input is evaluated once per chunk): the histories and inputs
    # held at once do not grow with the duration
    streams = [[StreamingComfort(fs, n_steps, discard=k0, window_s=_EN12299_WINDOW_S,
                                 band_hz=_SPERLING_BAND_HZ) for _ in range(n_v)]
               for _ in range(n_l)]
    pos_streams = {pos: [[StreamingComfort(fs, n_steps, discard=k0, window_s=_EN12299_WINDOW_S,
                                           band_hz=_SPERLING_BAND_HZ) for _ in range(n_v)]
                         for _ in range(n_l)] for pos, _ in positions}
    yw_sq = np.zeros((n_l, n_v))
    ran = np.zeros((n_l, n_v), dtype=bool)
    diverged = np.zeros((n_l, n_v), dtype=bool)
    # one group of laws × speeds per parameter set: all of them at once, unless a mixed law
    # on a speed-dependent model has its selector frequency from each speed's crossover
    n_chunks = len(range(0, n_steps, chunk)) * len(groups)
    done = 0
    for rows_g, cols_g, resolved_g in groups:
        ran[np.ix_(rows_g, cols_g)] = True
        exc_g = exc if len(cols_g) == n_v else _streamed_input(trk, speeds[cols_g])
        controllers = [Controller(law_objs[i], resolved_g) for i in rows_g]
        res, raw_parts = None, []
        for start in range(0, n_steps, chunk):
            stop = min(n_steps, start + chunk)
            local_k0 = min(max(k0 - start, 0), stop - start)
            res = simulate(controllers, exc_g, duration=(stop - start) * dt, dt=dt,
                           evaluation=evaluation, controller_period=controller_period,
                           settle=local_k0 * dt if local_k0 < stop - start else 0.0,
                           history_every=1, continue_from=res, model=model,
                           on_divergence="keep" if unstable else "raise")
            sim_wall += res.provenance["wall_time_s"]
            kernel += res.provenance["kernel_time_s"]
            if local_k0 < stop - start:  # the chunk reaches into the metric window
                raw_parts.append(res.raw)
            accel = res.history_signal(res.reference_outputs[2])  # the carbody's ÿ
            track_input = _track_input(res, exc_g, start + local_k0, stop, dt)
            for a, i in enumerate(rows_g):
                for b, j in enumerate(cols_g):
                    streams[i][j].feed(accel[a, b])
                    yw = track_input[a, b]
                    yw_sq[i, j] += float(np.sum(yw * yw))
            for pos, name in positions:
                floor = res.history_signal(name)
                for a, i in enumerate(rows_g):
                    for b, j in enumerate(cols_g):
                        pos_streams[pos][i][j].feed(floor[a, b])
            # the chunk's histories go before the next chunk runs (the signals above are
            # views of them: two chunks' histories at once would double the peak)
            res = dataclasses.replace(res, history=None)
            accel = track_input = floor = yw = None
            done += 1
            if progress is not None:
                progress(done, n_chunks)
        sim_settings = {k: v for k, v in res.settings.items() if k != "excitation"}
        whole = dataclasses.replace(res, raw=res.layout.merge(raw_parts))
        block = np.ix_(rows_g, cols_g)
        for name in ("rms_acceleration_m_s2", "rms_displacement_m", "rms_stroke_m",
                     "peak_stroke_m", "rms_force_n", "share_cmax"):
            with np.errstate(invalid="ignore", divide="ignore"):  # a scenario diverged early
                metrics[name][block] = getattr(whole, name)
        if yaw_name is not None:
            with np.errstate(invalid="ignore", divide="ignore"):
                metrics["rms_yaw_rad"][block] = whole.signal_rms(yaw_name)
        diverged[block] = whole.status != 0
    sim_settings.update(duration_s=duration, settle_s=settle, start_time_s=0.0)
    cc_rows: list[list[np.ndarray]] = []
    n_windows = max((st.cc_y_m_s2.size for i in range(n_l)
                     for j, st in enumerate(streams[i]) if ran[i, j]), default=0)
    for i in range(n_l):
        cc_law = []
        for j, st in enumerate(streams[i]):
            if not ran[i, j]:  # not run (no selector frequency at this speed): NaN
                cc_law.append(np.full(n_windows, np.nan))
                continue
            metrics["wd_rms_m_s2"][i, j] = st.wd_rms_m_s2
            metrics["sperling_wz"][i, j] = st.sperling_wz
            metrics["en12299_lateral"][i, j] = st.en12299_lateral
            metrics["a_yp95_m_s2"][i, j] = st.a_yp95_m_s2
            metrics["cc_y_max_m_s2"][i, j] = float(np.max(st.cc_y_m_s2))
            metrics["track_rms_m"][i, j] = float(np.sqrt(yw_sq[i, j] / (n_steps - k0)))
            cc_law.append(st.cc_y_m_s2)
            window_start = st.window_start_s
            for pos, _ in positions:
                ps = pos_streams[pos][i][j]
                metrics[f"wd_rms_{pos}_m_s2"][i, j] = ps.wd_rms_m_s2
                metrics[f"en12299_lateral_{pos}"][i, j] = ps.en12299_lateral
                metrics[f"a_yp95_{pos}_m_s2"][i, j] = ps.a_yp95_m_s2
        cc_rows.append(cc_law)
    if diverged.any():  # above the critical speed: no comfort to rate
        for values in metrics.values():
            values[diverged] = np.nan
    resolved = groups[0][2] if len(groups) == 1 else params
    t_end = time.perf_counter()

    settings = {
        **sim_settings,
        "track": _track_description(trk),
        "comfort": {"weighting": "wd (ISO 2631-1 / ISO 8041, matched digital design)",
                    "en12299_window_s": _EN12299_WINDOW_S, "en12299_overlap": 0.0,
                    "en12299_percentile": 95.0,
                    "en12299_lateral": "6*a_YP95^Wd, partial N_MV (lateral term only)",
                    "sperling_band_hz": list(_SPERLING_BAND_HZ),
                    "sperling_method": "spectral, Welch Hann 10 s segments, B_h = 1.25 B_v",
                    "sampling_rate_hz": fs},
        "speed_kmh": speeds.tolist(),
    }
    if positions:
        settings["comfort"]["positions"] = {pos: name for pos, name in positions}
    if not_run:
        settings["not_run"] = not_run
    prov = _provenance(wall_time_s=t_end - t_start, simulate_wall_time_s=sim_wall,
                       kernel_time_s=kernel, scenario_steps=n_l * n_v * int(round(duration / dt)))
    return RideResult(
        laws=tuple(l.name for l in law_objs), labels=tuple(l.label for l in law_objs),
        speed_kmh=speeds, metrics=metrics, cc_y_m_s2=np.array(cc_rows),
        window_start_s=np.asarray(window_start), track=trk, params=resolved,
        selector_frequencies=selector_info, settings=settings, provenance=prov,
        position_columns=pos_cols, stability=tuple(stability))


# ------------------------------------------------------------------ random-input H1


@dataclass(frozen=True, eq=False)
class RandomInputResult:
    """H1 transmissibility Y1/Yw of each law driven by a track at one speed.

    Attributes
    ----------
    laws : tuple of str
    speed_kmh : float
    transmissibility : tuple of Transmissibility
        One per law (:class:`raildamp.metrics.random_input.Transmissibility`): |H1| of the
        carbody lateral displacement over the input displacement, equal to the
        acceleration transmissibility |Ÿ1/Ÿw|.
    track : TrackIrregularity
    settings : dict
    """

    laws: tuple[str, ...]
    speed_kmh: float
    transmissibility: tuple
    track: TrackIrregularity = field(repr=False)
    settings: dict = field(repr=False)

    def of(self, law: str):
        """The Transmissibility of ``law``."""
        if law not in self.laws:
            from ..errors import did_you_mean

            raise did_you_mean(law, self.laws, what="law in this result")
        return self.transmissibility[self.laws.index(law)]


def random_input_transmissibility(laws: Sequence[str | ControlLaw] = ("passive",), *,
                                  speed_kmh: float = 200.0, track="german-low",
                                  params: ParameterSet | None = None, duration: float = 200.0,
                                  dt: float = 1e-3, settle: float = 10.0,
                                  seed: int | None = None, method: str = "cosines",
                                  wavelength_min_m: float = 1.0,
                                  wavelength_max_m: float = 120.0,
                                  nperseg: int | None = None,
                                  band_hz: tuple[float, float] | None = None
                                  ) -> RandomInputResult:
    """H1 = S_{yw,y1}/S_{yw,yw} from the engine driven by a track at ``speed_kmh``.

    The histories y1(t), yw(t) after ``settle`` (every step) go to
    :func:`raildamp.metrics.random_input.h1_transmissibility`. For the passive (linear) law
    H1 estimates the closed form :meth:`QuarterLateralModel.frequency_response`; for a
    semi-active law it is the best linear fit at this input level (input-dependent).
    ``nperseg`` default: 2^14 samples (resolution 1/(2^14·dt), 0.061 Hz at 1 ms), or the
    record if shorter.
    """
    from ..metrics.random_input import h1_transmissibility
    from ..simulate import Controller, simulate

    law_objs = [get_law(l) for l in laws]
    if not law_objs:
        raise ParameterError("no law given")
    speeds = _check_speeds(speed_kmh)
    if speeds.size != 1:
        raise ParameterError("random_input_transmissibility takes one speed")
    for name, val in (("duration", duration), ("dt", dt)):
        if not (math.isfinite(float(val)) and float(val) > 0):
            raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
    if not (0.0 <= float(settle) < float(duration)):
        raise ParameterError(f"settle must lie in [0, duration), got {settle!r} s")
    params = ParameterSet() if params is None else params
    trk = prepare_track(track, length_m=float(speeds[0]) / 3.6 * duration, seed=seed,
                        method=method, wavelength_min_m=wavelength_min_m,
                        wavelength_max_m=wavelength_max_m)
    exc = _sampled_input(trk, speeds, duration=duration, dt=dt)
    resolved, selectors = resolve_selector_frequencies(law_objs, params)
    res = simulate([Controller(l, resolved) for l in law_objs], exc, duration=duration, dt=dt,
                   settle=settle, history_every=1)
    k0 = int(round(settle / dt))
    y_in, y_out = res.history_signal("yw_m")[:, 0, k0:], res.history_signal("y1_m")[:, 0, k0:]
    seg = int(nperseg) if nperseg is not None else min(y_in.shape[1], 1 << 14)
    out = tuple(h1_transmissibility(y_in[i], y_out[i], 1.0 / dt, nperseg=seg, band_hz=band_hz)
                for i in range(len(law_objs)))
    settings = {"duration_s": duration, "dt_s": dt, "settle_s": settle, "nperseg": seg,
                "signals": "input yw_m, output y1_m", "track": _track_description(trk),
                "parameters": resolved.to_dict(),
                "selector_frequencies": selector_records_dict(selectors)}
    return RandomInputResult(laws=tuple(l.name for l in law_objs), speed_kmh=float(speeds[0]),
                             transmissibility=out, track=trk, settings=settings)
