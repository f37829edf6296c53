"""Objectives for tuning: one number per parameter set, lower is better.

An objective names its excitation (the columns of one batch), how to reduce a
:class:`~raildamp.simulate.SimulationResult` to one value per controller (row), and a plain
description used in configuration hashes and summaries.

========================= ========================================================= =======
name                      value per parameter set                                   unit
========================= ========================================================= =======
``mean-transmissibility`` mean of ``H(f)`` over the stepped-sine grid                -
``max-transmissibility``  max of ``H(f)`` over the grid                              -
``rms-acceleration``      ``sqrt(Σ w_j a_j² / Σ w_j)``, ``a_j`` the carbody RMS        m/s²
                          acceleration at ``f_j`` (weights ``w_j``, default 1)
``comfort``               mean over seeded track sections of the W_d-weighted RMS    m/s²
                          carbody lateral acceleration (ISO 2631-1 a_w) at a speed
========================= ========================================================= =======

A scenario that diverged (engine status nonzero) gives its parameter set the value
:data:`DIVERGED_PENALTY`, so an optimiser steers away from it without seeing NaN.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import ParameterError, did_you_mean

__all__ = ["OBJECTIVES", "DIVERGED_PENALTY", "FrequencyObjective", "ComfortObjective",
           "make_objective", "evaluate_parameter_sets", "simulation_settings"]

OBJECTIVES = ("mean-transmissibility", "max-transmissibility", "rms-acceleration", "comfort")

#: Objective value of a parameter set with a diverged scenario (finite, far above any H).
DIVERGED_PENALTY = 1.0e6

#: Largest time-history buffer one batch may allocate for the ``comfort`` objective [bytes];
#: bigger generations are run as several batches of whole rows (same numbers).
HISTORY_BYTES_PER_BATCH = 64e6

_SIM_KEYS = ("duration", "dt", "evaluation", "controller_period", "settle", "model")


def simulation_settings(*, duration: float = 100.0, dt: float = 1e-3, evaluation: str = "stage",
                        controller_period: float | None = None, settle: float = 0.0,
                        model: str | None = None) -> dict:
    """The simulation keywords an objective is evaluated with, as a plain dict (the model
    by its registered name, so that the dict travels to Dask workers)."""
    from ..models import DEFAULT_MODEL

    return {"duration": float(duration), "dt": float(dt), "evaluation": str(evaluation),
            "controller_period": None if controller_period is None else float(controller_period),
            "settle": float(settle), "model": str(model or DEFAULT_MODEL)}


@dataclass(frozen=True)
class FrequencyObjective:
    """A stepped-sine objective over a frequency grid (the paper's protocol).

    Parameters
    ----------
    name : {"mean-transmissibility", "max-transmissibility", "rms-acceleration"}
    frequency_hz : tuple of float
        The grid [Hz].
    amplitude : float
        Input amplitude [m] (default 0.005, the paper's).
    weights : tuple of float, optional
        ``rms-acceleration`` only: one non-negative weight per frequency (default all 1).
    """

    name: str
    frequency_hz: tuple[float, ...]
    amplitude: float = 0.005
    weights: tuple[float, ...] | None = None
    history_every: int | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        if self.name not in OBJECTIVES[:3]:
            raise did_you_mean(self.name, OBJECTIVES[:3], what="frequency objective")
        f = tuple(float(x) for x in np.atleast_1d(np.asarray(self.frequency_hz, dtype=float)))
        if not f or not all(math.isfinite(x) and x > 0 for x in f):
            raise ParameterError("the objective's frequencies must be positive and finite")
        object.__setattr__(self, "frequency_hz", f)
        amp = float(self.amplitude)
        if not (math.isfinite(amp) and amp > 0):
            raise ParameterError(f"amplitude must be positive, got {self.amplitude!r} m")
        object.__setattr__(self, "amplitude", amp)
        if self.weights is not None:
            if self.name != "rms-acceleration":
                raise ParameterError(f"weights apply to the rms-acceleration objective only, "
                                     f"not {self.name!r}")
            w = tuple(float(x) for x in self.weights)
            if len(w) != len(f):
                raise ParameterError(f"weights must have one value per frequency ({len(f)}), "
                                     f"got {len(w)}")
            if not all(math.isfinite(x) and x >= 0 for x in w) or sum(w) <= 0:
                raise ParameterError("weights must be non-negative, finite and not all zero")
            object.__setattr__(self, "weights", w)

    @property
    def unit(self) -> str:
        """The objective's unit (``m/s²`` or ``-``)."""
        return "m/s²" if self.name == "rms-acceleration" else "-"

    def excitation(self, *, duration: float, dt: float):
        """The stepped sine this objective is evaluated on."""
        from ..excitation import SteppedSine

        return SteppedSine(self.frequency_hz, amplitude=self.amplitude)

    def max_frequency_hz(self) -> float:
        """The highest excitation frequency [Hz]."""
        return max(self.frequency_hz)

    def reduce(self, result) -> np.ndarray:
        """One value per row of ``result`` (diverged rows are handled by the caller)."""
        if self.name == "mean-transmissibility":
            return result.transmissibility.mean(axis=1)
        if self.name == "max-transmissibility":
            return result.transmissibility.max(axis=1)
        a = result.rms_acceleration_m_s2
        w = np.ones(a.shape[1]) if self.weights is None else np.asarray(self.weights)
        return np.sqrt((a * a) @ w / w.sum())

    def describe(self) -> dict:
        """A JSON-able description (for ``summary.json``)."""
        return {"name": self.name, "frequency_hz": list(self.frequency_hz),
                "amplitude_m": self.amplitude,
                "weights": None if self.weights is None else list(self.weights)}


@dataclass(frozen=True)
class ComfortObjective:
    """Ride comfort on random track irregularity: mean W_d-weighted RMS acceleration.

    Each of ``tracks`` alignment profiles is synthesized from ``spectrum`` (method
    ``"ifft"``, wavelengths 1–120 m) with a generator spawned from ``track_seed``, run at
    ``speed_kmh`` as one input case; the carbody lateral acceleration (recorded every
    ``history_every`` steps, after the simulation's ``settle`` time) is weighted with
    ISO 2631-1 W_d and reduced to its RMS ``a_w`` [m/s²]; the objective is the mean of
    ``a_w`` over the tracks. On a model with EN 12299 floor positions (outputs
    ``a_floor_<pos>_m_s2`` or ``a_<front|centre|rear>_m_s2``, e.g. ``full-lateral``;
    :mod:`raildamp.studies.positions`) ``a_w`` is the mean over the positions: the
    carbody's ends, where yaw adds to the lateral motion, count as much as its centre.
    The track inputs behind the first are delayed by ``a_i/V``.

    Parameters
    ----------
    speed_kmh : float
        Vehicle speed [km/h] (default 200).
    spectrum : str
        Track spectrum name (default ``"german-low"``, the German low-interference track).
    track_seed : int
        Seed of the track synthesis (default 0); the optimiser's seed is separate.
    tracks : int
        Number of independent track sections (input cases; default 8, one engine block).
    history_every : int
        Decimation of the recorded acceleration (default 2: 500 Hz at dt = 1 ms).
    """

    speed_kmh: float = 200.0
    spectrum: str = "german-low"
    track_seed: int = 0
    tracks: int = 8
    history_every: int = 2
    name: str = field(default="comfort", init=False)

    def __post_init__(self) -> None:
        from ..excitation import list_spectra

        from ..parameters.speed import check_speeds_kmh

        v = float(check_speeds_kmh(self.speed_kmh)[0])
        object.__setattr__(self, "speed_kmh", v)
        if self.spectrum not in list_spectra():
            raise did_you_mean(self.spectrum, list_spectra(), what="track spectrum")
        for key in ("track_seed", "tracks", "history_every"):
            value = getattr(self, key)
            low = 0 if key == "track_seed" else 1
            if isinstance(value, bool) or int(value) != value or value < low:
                raise ParameterError(f"{key} must be an integer >= {low}, got {value!r}")
            object.__setattr__(self, key, int(value))

    unit = "m/s²"

    WAVELENGTH_M = (1.0, 120.0)

    @property
    def speed_m_s(self) -> float:
        """The speed [m/s]."""
        return self.speed_kmh / 3.6

    def max_frequency_hz(self) -> float:
        """The track input's highest frequency at this speed [Hz]."""
        return self.speed_m_s / self.WAVELENGTH_M[0]

    def excitation(self, *, duration: float, dt: float):
        """The synthesized track inputs at this speed."""
        return _comfort_excitation(self, float(duration), float(dt))

    def reduce(self, result) -> np.ndarray:
        """The W_d-weighted r.m.s. carbody acceleration of each row [m/s²]."""
        from ..metrics.comfort import weighted_rms

        dt = result.settings["dt_s"]
        fs = 1.0 / (dt * self.history_every)
        from .positions import floor_signal_names

        floors = floor_signal_names(result.signals) if result.signals else ()
        names = [n for _, n in floors] or [result.reference_outputs[2]]  # carbody ÿ
        accels = [result.history_signal(n) for n in names]
        t = result.history_signal("time_s")[0, 0]
        keep = t > result.settings["settle_s"] + result.settings["start_time_s"] + 1e-12
        out = np.empty(accels[0].shape[0])
        for i in range(accels[0].shape[0]):
            a_w = []
            for j in range(accels[0].shape[1]):
                per_position = []
                for accel in accels:
                    a = accel[i, j, keep]
                    per_position.append(weighted_rms(a, fs, weighting="wd")
                                        if np.all(np.isfinite(a)) else np.nan)
                a_w.append(np.mean(per_position))
            out[i] = np.mean(a_w)
        return out

    def describe(self) -> dict:
        """A JSON-able description (for ``summary.json``)."""
        return {"name": self.name, "speed_kmh": self.speed_kmh, "spectrum": self.spectrum,
                "track_seed": self.track_seed, "tracks": self.tracks,
                "history_every": self.history_every, "weighting": "wd",
                "wavelength_m": list(self.WAVELENGTH_M), "synthesis": "ifft"}


@functools.lru_cache(maxsize=4)
def _comfort_excitation(objective: ComfortObjective, duration: float, dt: float):
    from ..excitation import SampledInput, synthesize_irregularity

    length = objective.speed_m_s * (duration + 2 * dt) + 1.0
    children = np.random.SeedSequence(objective.track_seed).spawn(objective.tracks)
    signals = []
    for child in children:
        track = synthesize_irregularity(
            objective.spectrum, length_m=length, dx_m=0.05,
            wavelength_min_m=objective.WAVELENGTH_M[0],
            wavelength_max_m=objective.WAVELENGTH_M[1], method="ifft",
            rng=np.random.default_rng(child))
        signals.append(track.signal_at_speed(speed_m_s=objective.speed_m_s))
    # the speed label delays a model's track inputs behind the first by a_i/V
    return SampledInput(signals, labels={"track": np.arange(objective.tracks),
                                         "speed_kmh": np.full(objective.tracks,
                                                              objective.speed_kmh)},
                        max_frequency_hz=objective.max_frequency_hz(),
                        description={"spectrum": objective.spectrum,
                                     "speed_kmh": objective.speed_kmh,
                                     "track_seed": objective.track_seed})


def make_objective(name: str, *, frequency_hz: Sequence[float] | None = None,
                   amplitude: float = 0.005, weights: Sequence[float] | None = None,
                   speed_kmh: float = 200.0, spectrum: str = "german-low", track_seed: int = 0,
                   tracks: int = 8):
    """Build the objective called ``name`` (see :data:`OBJECTIVES`).

    Raises
    ------
    UnknownNameError
        For an unknown name (with a "did you mean").
    ParameterError
        For invalid settings (e.g. weights of the wrong length).
    """
    if name not in OBJECTIVES:
        raise did_you_mean(name, OBJECTIVES, what="objective")
    if name == "comfort":
        if weights is not None:
            raise ParameterError("weights apply to the rms-acceleration objective only")
        return ComfortObjective(speed_kmh=speed_kmh, spectrum=spectrum, track_seed=track_seed,
                                tracks=tracks)
    if frequency_hz is None:
        raise ParameterError(f"objective {name!r} needs a frequency grid")
    return FrequencyObjective(name, tuple(frequency_hz), amplitude=amplitude,
                              weights=None if weights is None else tuple(weights))


def evaluate_parameter_sets(law: str, param_sets: Sequence, objective, sim: dict
                            ) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate ``objective`` for ``law`` under each parameter set, as compiled batches.

    Parameters
    ----------
    law : str
        Law name.
    param_sets : sequence of ParameterSet
        One row each.
    objective : FrequencyObjective or ComfortObjective
    sim : dict
        Simulation settings (:func:`simulation_settings`).

    Returns
    -------
    values : ndarray, shape (n,)
        Objective values; :data:`DIVERGED_PENALTY` where a scenario diverged.
    diverged : ndarray of bool, shape (n,)

    Notes
    -----
    All rows run in one :func:`~raildamp.simulate.simulate` call, except for the ``comfort``
    objective, whose time histories are split into batches of whole rows of at most
    :data:`HISTORY_BYTES_PER_BATCH`. Rows are independent in the engine, so the split does
    not change any number.
    """
    from ..simulate import Controller, simulate
    from ..simulate.limits import controller_history_bytes

    sim = simulation_settings(**{k: sim[k] for k in _SIM_KEYS if k in sim})
    excitation = objective.excitation(duration=sim["duration"], dt=sim["dt"])
    controllers = [Controller(law, p) for p in param_sets]
    n = len(controllers)
    rows_per_batch = n
    if objective.history_every:
        n_hist = int(round(sim["duration"] / sim["dt"])) // objective.history_every
        per_row = controller_history_bytes(excitation.n_cases, n_hist)
        rows_per_batch = max(1, int(HISTORY_BYTES_PER_BATCH // per_row))
    values = np.empty(n)
    diverged = np.zeros(n, dtype=bool)
    for a in range(0, n, rows_per_batch):
        b = min(n, a + rows_per_batch)
        res = simulate(controllers[a:b], excitation, on_divergence="keep",
                       history_every=objective.history_every, **sim)
        bad = np.any(res.status != 0, axis=1)
        with np.errstate(invalid="ignore"):
            v = np.asarray(objective.reduce(res), dtype=float)
        bad |= ~np.isfinite(v)
        values[a:b] = np.where(bad, DIVERGED_PENALTY, v)
        diverged[a:b] = bad
    return values, diverged
