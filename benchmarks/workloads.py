"""The benchmark workloads of ``raildamp bench``, and how each one is run by the engine and
by the two baselines (``baseline_numpy.py``, ``baseline_scipy.py``).

W1  the paper grid: the 7 laws × 200 frequencies (0.1–20 Hz, the ``raildamp sweep``
    grid) × 100 s at 1 ms, ``stage`` evaluation: 140 M scenario-steps.
W2  a tuning-style batch: one law (new mixed SH–DV) with 512 parameter variants (its α, β
    schedules and selector frequency drawn at random, seeded) × 40 frequencies × 30 s:
    614 M scenario-steps.
W3  one long single scenario: SH at 14.6 Hz (the bogie resonance of the paper's claims),
    one hour of simulated time at 1 ms: 3.6 M steps, no batch to hide latency behind.
W1g W1 forced through the general engine path (``simulate(..., engine="generic")``: the
    kernel every model, damper and sensor chain runs on), 10 s per scenario instead of
    100 s (14 M scenario-steps), timed against W1 per scenario-step (target ≤ 1.2×); no
    baselines of its own (W1's apply), no parallel-efficiency line.
W4  a realistic damper: the paper grid (7 laws × 200 frequencies at 1 ms) with the
    Bouc–Wen MR damper (its default set, continuous inverse) and the typical sensors
    (``integrate`` estimator), 10 s per scenario: 14 M scenario-steps, timed against W1 per
    scenario-step (target ≤ 10×).
W4t a realistic chain on track: the 7 laws × 20 track seeds × 120 s at 1 ms (German
    low-interference alignment, 250 km/h, synthesized by inverse FFT, one case per seed)
    on the quarter model with the Bouc–Wen damper and the typical sensors (``kalman``
    estimator): 16.8 M scenario-steps, timed against the same ride with the ideal damper
    and perfect sensors in the same run (target ≤ 5×); no baselines.

``quick`` versions keep the batch shapes and shorten the simulated time (W2 also has
fewer variants, W4t fewer seeds), for a run of a few seconds. Baselines are timed on a part
of each workload in the same run and scaled to the whole; :func:`Workload.numpy_plan` and
:func:`Workload.scipy_plan` state how.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

#: Selector frequencies [Hz] used by every workload (about the crossovers the sweep finds:
#: fc = 1.766, fcn = 1.734), fixed so that no crossover search is timed.
FC_HZ = 1.77
FCN_HZ = 1.73
W1_FREQUENCIES_HZ = np.linspace(0.1, 20.0, 200)


@dataclass(frozen=True)
class Workload:
    """A batch of stepped-sine scenarios: ``controllers`` × ``frequencies``.

    Attributes
    ----------
    key, title : str
        ``"W1"`` and a one-line description.
    laws : tuple of str
        Law of each controller (``len(laws) == n_controllers``).
    frequency_hz : ndarray
        Frequencies of every controller [Hz].
    duration_s, dt_s : float
        Simulated time per scenario and step [s].
    variants : tuple of dict, optional
        Parameter changes (``ParameterSet.replace`` keywords) of each controller.
    numpy_duration_s, scipy_duration_s : float
        Simulated time of the part of the workload the baselines run.
    scipy_frequencies_hz : tuple of float
        Frequencies of the ``solve_ivp`` subset.
    engine : {"auto", "generic"}
        ``simulate``'s ``engine`` (``"generic"``: W1g, the general path forced).
    baselines : bool
        Whether the numpy and solve_ivp baselines run (W1g: no, W1's apply).
    scaled : str
        What was shortened against the workload it is compared with (printed).
    """

    key: str
    title: str
    laws: tuple[str, ...]
    frequency_hz: np.ndarray = field(repr=False)
    duration_s: float
    dt_s: float = 1e-3
    variants: tuple[dict, ...] | None = field(default=None, repr=False)
    numpy_duration_s: float = 1.0
    scipy_duration_s: float = 1.0
    scipy_frequencies_hz: tuple[float, ...] = (0.5, 1.5, 6.6, 14.6)
    #: The damper model (None: the ideal damper of the paper) and what the laws see.
    damper: str | None = None
    sensors: str = "perfect"
    #: Engine repeats (None: the suite's); a workload of minutes runs once.
    repeats: int | None = None
    engine: str = "auto"
    baselines: bool = True
    scaled: str = ""

    @property
    def generic(self) -> bool:
        """Runs on the generic kernel by request (no lane step to count, no 1-thread run)."""
        return self.engine == "generic"

    @property
    def n_scenarios(self) -> int:
        return len(self.laws) * len(self.frequency_hz)

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s / self.dt_s))

    @property
    def scenario_steps(self) -> int:
        return self.n_scenarios * self.n_steps

    def describe(self) -> str:
        n_ctrl = len(self.laws)
        tail = (f"{self.duration_s:g} s at {self.dt_s * 1e3:g} ms = "
                f"{self.scenario_steps / 1e6:.4g} M scenario-steps")
        if self.n_scenarios == 1:
            return f"{self.laws[0]} at {self.frequency_hz[0]:g} Hz, {tail}"
        what = (f"{len(set(self.laws))} laws" if self.variants is None else
                f"{self.laws[0]}, {n_ctrl} parameter variants")
        if self.damper is not None:
            what += f" with the {self.damper} damper and {self.sensors} sensors"
        where = ', on the generic kernel (engine="generic")' if self.generic else ""
        return f"{what} × {len(self.frequency_hz)} frequencies × {tail}{where}"

    # -- the engine -------------------------------------------------------------------------
    def controllers(self):
        import raildamp as rd

        base = rd.ParameterSet().replace(fc_hz=FC_HZ, fcn_hz=FCN_HZ)
        if self.variants is None:
            return [rd.Controller(law, base) for law in self.laws]
        return [rd.Controller(law, base.replace(**v)) for law, v in zip(self.laws, self.variants)]

    def run_engine(self, *, duration_s: float | None = None):
        """The workload through ``raildamp.simulate`` (``stage`` evaluation)."""
        import raildamp as rd

        return rd.simulate(self.controllers(), rd.SteppedSine(self.frequency_hz),
                           duration=self.duration_s if duration_s is None else duration_s,
                           dt=self.dt_s, evaluation="stage", damper=self.damper,
                           sensors=self.sensors, engine=self.engine)

    # -- the numpy baseline ---------------------------------------------------------------
    def numpy_plan(self) -> str:
        if not self.baselines:
            return "not run (compared with W1 only, whose baselines apply)"
        who = ("the scenario" if self.n_scenarios == 1 else
               f"all {self.n_scenarios} scenarios in one vectorised batch")
        if self.damper is not None:
            return (f"{who} (baseline_numpy_bouc_wen.py: the engine's scheme, each scenario "
                    f"with its own sub-steps under masks) for {self.numpy_duration_s:g} s from "
                    f"rest of the {self.duration_s:g} s, scaled by the number of steps; the "
                    f"sub-steps are fewest from rest, so this underestimates the baseline"
                    + ("; perfect sensors (the baseline has no sensor chain: an underestimate "
                       "too)" if self.sensors != "perfect" else ""))
        return (f"{who} for {self.numpy_duration_s:g} s of the {self.duration_s:g} s, scaled by the "
                f"number of steps (its cost per step does not change along a run)"
                + ("; one parameter set for all variants (per-scenario parameters would only "
                   "add work)" if self.variants is not None else ""))

    def run_numpy(self) -> float | None:
        """Wall time [s] of the numpy baseline on its part of the workload, scaled (None:
        not run)."""
        if not self.baselines:
            return None
        import baseline_numpy
        import baseline_numpy_bouc_wen

        law_ids = np.repeat(baseline_numpy.law_ids_from_names(list(self.laws)),
                            len(self.frequency_hz))
        freqs = np.tile(self.frequency_hz, len(self.laws))
        run = (baseline_numpy.run_numpy_batch if self.damper is None else
               baseline_numpy_bouc_wen.run_numpy_bouc_wen_batch)
        start = time.perf_counter()
        run(law_ids, freqs, duration_s=self.numpy_duration_s, dt_s=self.dt_s, fc_hz=FC_HZ,
            fcn_hz=FCN_HZ)
        wall = time.perf_counter() - start
        return wall * self.duration_s / self.numpy_duration_s

    # -- the solve_ivp baseline ------------------------------------------------------------
    def scipy_plan(self) -> str:
        if not self.baselines:
            return "not run (compared with W1 only, whose baselines apply)"
        if self.damper is not None:
            return "not run (baseline_scipy.py has the ideal damper only)"
        import baseline_scipy

        unsupported = sorted(set(self.laws) - set(baseline_scipy.SUPPORTED_LAWS))
        n_f = len(self.scipy_frequencies_hz)
        text = (f"each law of the workload at {n_f} frequenc{'y' if n_f == 1 else 'ies'} "
                f"({', '.join(f'{f:g}' for f in self.scipy_frequencies_hz)} Hz) × "
                f"{self.scipy_duration_s:g} s, one solve_ivp call (RK45, rtol 1e-6, "
                f"atol 1e-9, max_step = dt) per scenario; scaled to the workload by "
                f"simulated time, law by law (scale_to_grid)")
        if unsupported:
            text += (f"; {', '.join(unsupported)} (reads the held acceleration, not supported) "
                     f"charged the mean cost of its two component laws")
        return text

    def run_scipy(self) -> float | None:
        """Wall time [s] of the solve_ivp baseline on its subset, scaled to the workload
        (None: not run)."""
        if self.damper is not None or not self.baselines:
            return None
        import baseline_scipy

        from raildamp.control import get_law

        cost: dict[str, float] = {}  # wall time per simulated second, by law

        def measure(law: str) -> float:
            if law not in cost:
                wall = sum(baseline_scipy.run_scipy(law, f, duration_s=self.scipy_duration_s,
                                                    dt_s=self.dt_s)["wall_time_s"]
                           for f in self.scipy_frequencies_hz)
                cost[law] = baseline_scipy.scale_to_grid(
                    wall, self.scipy_duration_s * len(self.scipy_frequencies_hz), 1.0)
            return cost[law]

        total = 0.0
        per_controller_s = len(self.frequency_hz) * self.duration_s
        for law in self.laws:
            if law in baseline_scipy.SUPPORTED_LAWS:
                total += measure(law) * per_controller_s
            else:
                parts = get_law(law).components
                total += 0.5 * (measure(parts[0]) + measure(parts[1])) * per_controller_s
        return total


#: W4t: the track, the speed and the seeds of its cases.
W4T_TRACK = "german-low"
W4T_SPEED_KMH = 250.0
W4T_SEEDS = tuple(range(1, 21))


@dataclass(frozen=True)
class TrackWorkload:
    """A ride on seeded tracks: ``laws`` × ``seeds`` (one case per seed) at one speed, with a
    damper model and a sensor chain, timed against the same ride with the ideal damper and
    perfect sensors (:meth:`run_reference`) in the same run.

    Attributes
    ----------
    key, title : str
        ``"W4t"`` and a one-line description.
    laws : tuple of str
        Law of each controller.
    seeds : tuple of int
        Seeds of the track synthesis, one case (column) each.
    duration_s, dt_s : float
        Simulated time per scenario and step [s].
    settle_s : float
        Start left out of the metrics [s], as the ride study's ``settle`` (0 if the run is
        not longer).
    speed_kmh : float
        Vehicle speed [km/h]: ``yw(t) = η(V·t)``.
    track : str
        Alignment spectrum (:func:`raildamp.excitation.get_spectrum`).
    method : str
        Track synthesis (``"ifft"``: interpolated on the FFT grid, cheap to evaluate).
    model, damper, sensors, estimator : str
        The chain timed: ``simulate(..., model=model, damper=damper,
        sensors=get_sensors(sensors, estimator=estimator))``.
    repeats : int, optional
        Repeats of the chain timed (None: the suite's); the ideal ride takes the suite's.

    Notes
    -----
    The tracks are synthesized and sampled on the engine's time grid before the timing (in
    both rides alike), so what is timed is the simulation, not the track's evaluation.
    """

    key: str
    title: str
    laws: tuple[str, ...]
    seeds: tuple[int, ...]
    duration_s: float
    dt_s: float = 1e-3
    settle_s: float = 10.0
    speed_kmh: float = W4T_SPEED_KMH
    track: str = W4T_TRACK
    method: str = "ifft"
    model: str = "quarter-lateral"
    damper: str | None = "bouc-wen"
    sensors: str = "typical"
    estimator: str = "kalman"
    repeats: int | None = None
    generic: bool = True  #: the chain runs on the generic kernel (no lane step to count)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def frequency_hz(self) -> np.ndarray:  # the cases of the batch: one per seed
        return np.asarray(self.seeds, dtype=float)

    # laws × cases (the seeds), steps per scenario: as a stepped-sine workload counts them
    n_scenarios = Workload.n_scenarios
    n_steps = Workload.n_steps
    scenario_steps = Workload.scenario_steps

    def describe(self) -> str:
        return (f"{len(set(self.laws))} laws × {len(self.seeds)} track seeds ({self.track}, "
                f"{self.speed_kmh:g} km/h) × {self.duration_s:g} s at {self.dt_s * 1e3:g} ms on "
                f"{self.model} with the {self.damper} damper and {self.sensors} sensors "
                f"({self.estimator} estimator) = {self.scenario_steps / 1e6:.4g} M "
                f"scenario-steps")

    def reference_description(self) -> str:
        return "the same ride with the ideal damper and perfect sensors"

    # -- the engine -------------------------------------------------------------------------
    def controllers(self):
        import raildamp as rd

        base = rd.ParameterSet().replace(fc_hz=FC_HZ, fcn_hz=FCN_HZ)
        return [rd.Controller(law, base) for law in self.laws]

    def excitation(self, duration_s: float | None = None):
        """One case per seed: ``yw(t)`` of the seed's track at ``speed_kmh``, sampled on the
        engine's grid for ``duration_s`` (default the workload's)."""
        from raildamp.excitation import SampledInput
        from raildamp.studies.ride_track import _CachedSignal, prepare_track  # sampled once

        duration = self.duration_s if duration_s is None else duration_s
        v = self.speed_kmh / 3.6
        if "tracks" not in self._cache:  # one profile per seed, over the whole ride
            self._cache["tracks"] = [prepare_track(self.track, length_m=v * self.duration_s,
                                                   seed=seed, method=self.method)
                                     for seed in self.seeds]
        key = ("excitation", duration)
        if key not in self._cache:
            n = int(round(duration / self.dt_s))
            times = (0 + 0.5 * np.arange(2 * n + 1)) * self.dt_s  # as SampledInput.pack
            tracks = self._cache["tracks"]
            lam_min = tracks[0].band_wavelength_m[0]
            self._cache[key] = SampledInput(
                [_CachedSignal(t.signal_at_speed(speed_m_s=v), times) for t in tracks],
                labels={"track_seed": np.asarray(self.seeds)}, max_frequency_hz=v / lam_min,
                description={"track_spectrum": self.track, "track_method": self.method,
                             "speed_kmh": self.speed_kmh})
        return self._cache[key]

    def _ride(self, duration_s: float | None, damper, sensors):
        import raildamp as rd

        duration = self.duration_s if duration_s is None else duration_s
        return rd.simulate(self.controllers(), self.excitation(duration), model=self.model,
                           duration=duration, dt=self.dt_s, evaluation="stage",
                           settle=self.settle_s if duration > self.settle_s else 0.0,
                           damper=damper, sensors=sensors)

    def run_engine(self, *, duration_s: float | None = None):
        """The ride with the workload's damper and sensor chain."""
        from raildamp.sensors import get_sensors

        return self._ride(duration_s, self.damper,
                          get_sensors(self.sensors, estimator=self.estimator))

    def run_reference(self, *, duration_s: float | None = None):
        """The same ride with the ideal damper and perfect sensors (the paper's chain)."""
        return self._ride(duration_s, "ideal", "perfect")

    # -- no baselines -----------------------------------------------------------------------
    def numpy_plan(self) -> str:
        return "not run (timed against the ideal-chain ride only)"

    def run_numpy(self) -> None:
        return None

    def scipy_plan(self) -> str:
        return self.numpy_plan()

    def run_scipy(self) -> None:
        return None


def _w2_variants(n: int, seed: int = 2024) -> tuple[dict, ...]:
    """``n`` parameter variants of the new mixed law, as a tuner would propose them."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        alpha = np.sort(rng.uniform(1.0, 8.0, 4))
        beta = np.sort(rng.uniform(1.0, 2.0, 5))
        t_alpha = np.sort(rng.uniform(0.003, 0.15, 3))
        t_beta = np.sort(rng.uniform(0.003, 0.15, 4))
        out.append({"alpha": tuple(alpha), "beta": tuple(beta),
                    "alpha_thresholds_m_s": tuple(t_alpha),
                    "beta_thresholds_m_s": tuple(t_beta),
                    "fcn_hz": float(rng.uniform(1.5, 2.5))})
    return tuple(out)


def workloads(*, quick: bool = False) -> list:
    """W1, W1g, W2, W3, W4, W4t (full, or their ``quick`` versions)."""
    from raildamp.control import PAPER_LAWS

    n_var = 64 if quick else 512
    w1_s = 10.0 if quick else 100.0
    w1g_s = 2.0 if quick else 10.0
    return [
        Workload("W1", "the paper grid", tuple(PAPER_LAWS), W1_FREQUENCIES_HZ,
                 duration_s=w1_s, numpy_duration_s=1.0 if quick else 5.0,
                 scipy_duration_s=0.2 if quick else 1.0),
        Workload("W1g", "the paper grid on the general engine path", tuple(PAPER_LAWS),
                 W1_FREQUENCIES_HZ, duration_s=w1g_s, engine="generic", baselines=False,
                 scaled=f"{w1g_s:g} s per scenario instead of W1's {w1_s:g} s"),
        Workload("W2", "a tuning-style batch", ("new-sh-dv",) * n_var,
                 np.linspace(0.5, 20.0, 40), duration_s=2.0 if quick else 30.0,
                 variants=_w2_variants(n_var), numpy_duration_s=0.2 if quick else 1.0,
                 scipy_duration_s=0.2 if quick else 1.0, scipy_frequencies_hz=(1.5, 14.6)),
        Workload("W3", "one long single scenario", ("sh",), np.array([14.6]),
                 duration_s=600.0 if quick else 3600.0, numpy_duration_s=1.0 if quick else 5.0,
                 scipy_duration_s=1.0 if quick else 5.0, scipy_frequencies_hz=(14.6,)),
        Workload("W4", "a realistic damper", tuple(PAPER_LAWS), W1_FREQUENCIES_HZ,
                 duration_s=1.0 if quick else 10.0, numpy_duration_s=0.01 if quick else 0.03,
                 damper="bouc-wen", sensors="typical", repeats=1 if quick else 3),
        TrackWorkload("W4t", "a realistic chain on track", tuple(PAPER_LAWS),
                      W4T_SEEDS[:4] if quick else W4T_SEEDS, duration_s=20.0 if quick else 120.0,
                      settle_s=5.0 if quick else 10.0, repeats=1),
    ]


#: Rows of the results-writer line (writing them must be faster than simulating them).
WRITE_ROWS = 1_000_000
WRITE_ROWS_QUICK = 200_000
WRITE_ROWS_TINY = 2_000


def tiny_workloads() -> list:
    """Miniature versions (a few ms each) for the test of the benchmark machinery."""
    return [
        Workload("W1", "the paper grid (tiny)", ("passive", "sh", "new-sh-dv"),
                 np.array([1.0, 6.6, 14.6]), duration_s=0.05, numpy_duration_s=0.01,
                 scipy_duration_s=0.01, scipy_frequencies_hz=(1.5,)),
        Workload("W1g", "the paper grid on the general engine path (tiny)",
                 ("passive", "sh", "new-sh-dv"), np.array([1.0, 6.6, 14.6]), duration_s=0.02,
                 engine="generic", baselines=False,
                 scaled="0.02 s per scenario instead of W1's 0.05 s"),
        Workload("W2", "a tuning-style batch (tiny)", ("new-sh-dv",) * 3, np.array([1.5, 9.0]),
                 duration_s=0.05, variants=_w2_variants(3), numpy_duration_s=0.01,
                 scipy_duration_s=0.01, scipy_frequencies_hz=(1.5,)),
        Workload("W3", "one long single scenario (tiny)", ("sh",), np.array([14.6]),
                 duration_s=0.1, numpy_duration_s=0.01, scipy_duration_s=0.01,
                 scipy_frequencies_hz=(14.6,)),
        Workload("W4", "a realistic damper (tiny)", ("passive", "sh"), np.array([1.5, 14.6]),
                 duration_s=0.02, numpy_duration_s=0.003, damper="bouc-wen", repeats=1),
        TrackWorkload("W4t", "a realistic chain on track (tiny)", ("passive", "sh"), (1, 2),
                      duration_s=2.0, settle_s=0.5, repeats=1),
    ]


def steps_per_second(workload: Workload, wall_s: float) -> float:
    return workload.scenario_steps / wall_s if wall_s > 0 else math.inf
