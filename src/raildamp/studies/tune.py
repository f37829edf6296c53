"""Tuning a law's free parameters with CMA-ES or differential evolution, resumably.

The optimiser works in the unit box ``[0, 1]^n``; :class:`SearchSpace` maps a point of the
box to a valid :class:`~raildamp.parameters.ParameterSet`, so every point is a law the paper
allows:

* scalar gains and frequencies (``csky``, ``cgnd``, ``fc_hz``, ``fcn_hz``, ``fsa_hz``) are
  log-scaled between their bounds, ``hybrid_weight`` linear;
* region gains (new SH ``alpha``, new DV ``beta``) are monotone in carbody speed and >= 1 by
  construction: ``g1 = lo + u1·(hi − lo)`` and ``g_k = g_{k−1} + u_k·(hi − g_{k−1})``
  (each next gain takes a share ``u_k`` of the headroom left), with ``lo >= 1``;
* region thresholds (``--tune-thresholds``) are log-scaled, then sorted (strictly
  increasing, positive).

Every generation is one call of the evaluator (one compiled batch, or one chunk per Dask
worker). After each generation a checkpoint (every evaluation so far and the run's state,
as data: one ``.npz`` of arrays with the state as JSON text, read with
``allow_pickle=False``) is written atomically to ``checkpoint.npz``; running the same
configuration again continues from it. CMA-ES is not stored but rebuilt: a fresh optimiser
of the same seed is asked and told the saved generations again (each asked point checked
against the saved one), which gives it exactly the state it had. The
configuration hash covers everything that changes the numbers (law, objective, grid,
simulation settings, base parameters, bounds, optimiser, population, seed) but not the
budget, so a larger ``budget`` extends a finished run. Differential evolution
(``scipy.optimize.differential_evolution``) has no resumable state: on resume it is run
again from its seed and served the saved values of the generations already evaluated
(each checked to be the same population), then continues.

Checkpoints of earlier raildamp versions were pickles (``checkpoint.pkl``); they are
refused, never loaded (a pickle can run code). A run holds an exclusive lock on ``tune.lock`` in its folder
(``fcntl.flock``), so a second run on the same folder stops with the holder's PID.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .._io import atomic_path, atomic_write_bytes, atomic_write_text
from ..control import declared_parameters, get_law
from ..errors import ConfigError, ParameterError, SimulationError, did_you_mean
from ..parameters import ParameterSet
from .objectives import DIVERGED_PENALTY, simulation_settings

__all__ = ["Variable", "SearchSpace", "build_search_space", "TuneConfig", "TuneResult",
           "run_tune", "check_resumable", "read_checkpoint", "OPTIMIZERS", "DEFAULT_BOUNDS",
           "CHECKPOINT_NAME", "LOCK_NAME"]

OPTIMIZERS = ("cma", "de")
CHECKPOINT_NAME = "checkpoint.npz"
LEGACY_CHECKPOINT_NAME = "checkpoint.pkl"
LOCK_NAME = "tune.lock"
#: 3: data-only checkpoint.npz; 2: the default's fc/fcn by the one selector policy
_FORMAT = 3
_MAX_SEED = 2 ** 32 - 1  # numpy.random.RandomState, which CMA-ES draws from

#: Tunable LawParameters fields: (kind, lower, upper) in SI units, in search-space order:
#: the ``tune`` bounds of the laws' parameter declarations, in the order of declaration.
DEFAULT_BOUNDS: dict[str, tuple[str, float, float]] = {
    name: (p.tune.scale, p.tune.low, p.tune.high)
    for name, p in declared_parameters().items() if p.tune is not None
}
#: A schedule's gains and their thresholds (tuned with ``tune_thresholds``).
_THRESHOLDS = {name: p.schedule for name, p in declared_parameters().items()
               if p.kind == "gains"}


# -- search space --------------------------------------------------------------------------
@dataclass(frozen=True)
class Variable:
    """One tuned field of :class:`~raildamp.parameters.LawParameters`.

    ``kind`` is ``"log"``, ``"linear"`` (one value), ``"gains"`` (``size`` monotone gains
    in ``[lower, upper]``) or ``"thresholds"`` (``size`` sorted positive values).
    """

    name: str
    kind: str
    lower: float
    upper: float
    size: int = 1

    def __post_init__(self) -> None:
        lo, hi = float(self.lower), float(self.upper)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ParameterError(f"bounds of {self.name} must be finite with lower < upper, "
                                 f"got {lo!r}:{hi!r}")
        if self.kind in ("log", "thresholds") and lo <= 0:
            raise ParameterError(f"the lower bound of {self.name} must be positive, got {lo!r}")
        if self.kind == "gains" and lo < 1.0:
            raise ParameterError(f"the gains {self.name} must stay >= 1 (the paper's "
                                 f"condition); lower bound {lo!r} < 1")
        declared = declared_parameters().get(self.name)
        if declared is not None and not (declared.low <= lo and hi <= declared.high):
            raise ParameterError(f"{self.name} bounds must lie in {declared.range_text} "
                                 f"({declared.reason})")

    @property
    def scalar(self) -> bool:
        """Whether the variable is one number (``log`` or ``linear``)."""
        return self.kind in ("log", "linear")

    def columns(self) -> list[str]:
        """Its column names in ``history.csv``."""
        if self.scalar:
            return [self.name]
        return [f"{self.name}_{i + 1}" for i in range(self.size)]

    def decode(self, u: np.ndarray):
        """The value at unit coordinates ``u`` (clipped to [0, 1])."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        lo, hi = self.lower, self.upper
        if self.kind == "log":
            return float(lo * (hi / lo) ** u[0])
        if self.kind == "linear":
            return float(lo + u[0] * (hi - lo))
        if self.kind == "gains":
            gains = [lo + u[0] * (hi - lo)]
            for uk in u[1:]:
                gains.append(gains[-1] + uk * (hi - gains[-1]))
            return tuple(float(g) for g in gains)
        t = np.sort(lo * (hi / lo) ** u)
        for i in range(1, t.size):  # strictly increasing, as LawParameters requires
            t[i] = max(t[i], t[i - 1] * (1.0 + 1e-9))
        return tuple(float(x) for x in t)

    def encode(self, value) -> np.ndarray:
        """The box coordinates of ``value`` (clipped into the box)."""
        lo, hi = self.lower, self.upper
        v = np.atleast_1d(np.asarray(value, dtype=float))
        if self.kind in ("log", "thresholds"):
            u = np.log(np.maximum(v, 1e-300) / lo) / math.log(hi / lo)
        elif self.kind == "linear":
            u = (v - lo) / (hi - lo)
        else:
            u = np.empty(v.size)
            u[0] = (v[0] - lo) / (hi - lo)
            for k in range(1, v.size):
                prev = min(max(v[k - 1], lo), hi)
                room = hi - prev
                u[k] = (v[k] - prev) / room if room > 0 else 0.0
        return np.clip(u, 0.0, 1.0)

    def flat(self, value) -> list[float]:
        """``value`` as a flat list of floats."""
        return [float(value)] if self.scalar else [float(x) for x in value]

    def describe(self) -> dict:
        """A JSON-able description (name, kind, bounds, size)."""
        return {"name": self.name, "kind": self.kind, "lower": self.lower,
                "upper": self.upper, "size": self.size}


@dataclass(frozen=True)
class SearchSpace:
    """The tuned variables of one law around a base parameter set."""

    law: str
    variables: tuple[Variable, ...]
    base: ParameterSet

    @property
    def dimension(self) -> int:
        """Number of unit coordinates of the space."""
        return sum(v.size for v in self.variables)

    def _slices(self):
        i = 0
        for v in self.variables:
            yield v, slice(i, i + v.size)
            i += v.size

    def decode(self, u) -> ParameterSet:
        """The parameter set at unit coordinates ``u``."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.dimension,):
            raise ParameterError(f"expected {self.dimension} coordinates, got shape {u.shape}")
        return self.base.replace(**{v.name: v.decode(u[s]) for v, s in self._slices()})

    def encode(self, params: ParameterSet) -> np.ndarray:
        """The unit coordinates of ``params``."""
        return np.concatenate([v.encode(getattr(params.control, v.name))
                               for v in self.variables])

    def contains(self, params: ParameterSet) -> bool:
        """Whether ``params`` lies inside the bounds (its coordinates are not clipped)."""
        inside = self.flat(self.decode(self.encode(params)))
        given = self.flat(params)
        return bool(np.allclose(inside, given, rtol=1e-9, atol=0.0))

    def columns(self) -> list[str]:
        """The column names of the tuned values in ``history.csv``."""
        return [c for v in self.variables for c in v.columns()]

    def values(self, params: ParameterSet) -> dict[str, Any]:
        """The tuned fields of ``params`` (tuples as lists)."""
        out = {}
        for v in self.variables:
            value = getattr(params.control, v.name)
            out[v.name] = float(value) if v.scalar else [float(x) for x in value]
        return out

    def flat(self, params: ParameterSet) -> list[float]:
        """The tuned values of ``params`` as a flat list of floats."""
        return [x for v in self.variables for x in v.flat(getattr(params.control, v.name))]

    def describe(self) -> list[dict]:
        """A JSON-able description of each variable."""
        return [v.describe() for v in self.variables]


def build_search_space(law: str, base: ParameterSet | None = None, *,
                       vary: Sequence[str] | None = None, tune_thresholds: bool = False,
                       bounds: dict[str, tuple[float, float]] | None = None) -> SearchSpace:
    """The search space of ``law``: the tunable fields it reads, with bounds.

    Parameters
    ----------
    law : str
        Law name.
    base : ParameterSet, optional
        Values of everything not tuned, and the number of regions of ``alpha``/``beta``.
    vary : sequence of str, optional
        Tune only these fields (default: every tunable field the law reads, thresholds
        only with ``tune_thresholds``).
    tune_thresholds : bool
        Also tune the region thresholds of the gains that are tuned.
    bounds : dict of str to (float, float), optional
        Replace the bounds of :data:`DEFAULT_BOUNDS` for some fields (SI units).

    Raises
    ------
    ParameterError
        A field the law does not read, bounds of a field not tuned, or no field at all.
    """
    base = ParameterSet() if base is None else base
    spec = get_law(law)
    readable = [f for f in DEFAULT_BOUNDS if f in spec.parameters]
    if vary is None:
        chosen = [f for f in readable if f not in _THRESHOLDS.values()]
    else:
        chosen = []
        for name in vary:
            if name not in DEFAULT_BOUNDS:
                raise ParameterError(str(did_you_mean(name, list(DEFAULT_BOUNDS),
                                                      what="tunable parameter")))
            if name not in readable:
                raise ParameterError(f"law {spec.name!r} does not read {name!r}; it reads "
                                     f"{', '.join(readable) or 'no tunable parameter'}")
            if name not in chosen:
                chosen.append(name)
    if tune_thresholds:
        added = [_THRESHOLDS[g] for g in _THRESHOLDS if g in chosen]
        if not added:
            raise ParameterError(f"--tune-thresholds: law {spec.name!r} has no tuned region "
                                 f"gains (alpha or beta)")
        chosen += [t for t in added if t not in chosen]
    bounds = dict(bounds or {})
    for name in bounds:
        if name not in chosen:
            raise ParameterError(f"bounds given for {name!r}, which is not tuned (tuned: "
                                 f"{', '.join(chosen) or 'nothing'})")
    variables = []
    for name in DEFAULT_BOUNDS:
        if name not in chosen:
            continue
        kind, lo, hi = DEFAULT_BOUNDS[name]
        lo, hi = bounds.get(name, (lo, hi))
        size = 1
        if kind == "gains":
            size = len(getattr(base.control, name))
        elif kind == "thresholds":
            size = len(getattr(base.control, name))
            if size == 0:
                continue
        variables.append(Variable(name, kind, float(lo), float(hi), size))
    if not variables:
        raise ParameterError(f"law {spec.name!r} has no free parameter to tune (it reads "
                             f"{', '.join(spec.parameters) or 'nothing'}; tunable: "
                             f"{', '.join(DEFAULT_BOUNDS)})")
    return SearchSpace(spec.name, tuple(variables), base)


# -- configuration ---------------------------------------------------------------------------
@dataclass(frozen=True)
class TuneConfig:
    """Everything a tuning run depends on.

    Parameters
    ----------
    space : SearchSpace
    objective : FrequencyObjective or ComfortObjective
    optimizer : {"cma", "de"}
    budget : int
        Largest number of evaluations after the paper-default one (whole generations).
    seed : int
        Seed of the optimiser.
    popsize : int, optional
        Evaluations per generation (CMA-ES default ``4 + floor(3 ln n)``; differential
        evolution default ``max(10, 2n)``).
    sigma0 : float
        CMA-ES initial step in box coordinates (default 0.25).
    simulation : dict
        :func:`~raildamp.studies.objectives.simulation_settings`.
    """

    space: SearchSpace
    objective: Any
    optimizer: str = "cma"
    budget: int = 200
    seed: int = 0
    popsize: int | None = None
    sigma0: float = 0.25
    simulation: dict = field(default_factory=simulation_settings)

    def __post_init__(self) -> None:
        if self.optimizer not in OPTIMIZERS:
            raise did_you_mean(self.optimizer, OPTIMIZERS, what="optimizer")
        n = self.space.dimension
        if self.optimizer == "cma" and n < 2:
            raise ParameterError(f"CMA-ES needs at least 2 tuned variables, {self.space.law!r} "
                                 f"has {n} ({self.space.variables[0].name}); use the de "
                                 f"optimizer")
        pop = self.popsize
        if pop is None:
            pop = 4 + int(3 * math.log(n)) if self.optimizer == "cma" else max(10, 2 * n)
        if isinstance(pop, bool) or int(pop) != pop or pop < (2 if self.optimizer == "cma" else 5):
            raise ParameterError(f"popsize must be an integer >= "
                                 f"{2 if self.optimizer == 'cma' else 5}, got {pop!r}")
        object.__setattr__(self, "popsize", int(pop))
        for key, low in (("budget", 1), ("seed", 0)):
            value = getattr(self, key)
            if isinstance(value, bool) or int(value) != value or value < low:
                raise ParameterError(f"{key} must be an integer >= {low}, got {value!r}")
            object.__setattr__(self, key, int(value))
        if self.seed > _MAX_SEED:
            raise ParameterError(f"seed must be at most {_MAX_SEED} (2**32 - 1), got "
                                 f"{self.seed}")
        if self.budget < self.popsize:
            raise ParameterError(f"budget ({self.budget}) must allow one generation of "
                                 f"{self.popsize} evaluations")
        if not (0 < float(self.sigma0) <= 1):
            raise ParameterError(f"sigma0 must lie in (0, 1], got {self.sigma0!r}")
        object.__setattr__(self, "sigma0", float(self.sigma0))
        sim = simulation_settings(**self.simulation)
        object.__setattr__(self, "simulation", sim)
        if self.objective.name == "comfort" and sim["duration"] - sim["settle"] < 2.5:
            raise ParameterError("the comfort objective needs at least 2.5 s after --settle "
                                 "(the W_d weighting's lowest corner is 0.4 Hz)")

    @property
    def law(self) -> str:
        """The law tuned (its CLI name)."""
        return self.space.law

    def identity(self) -> dict:
        """What the numbers depend on (everything but the budget), as plain data."""
        return {"format": _FORMAT, "law": self.law, "objective": self.objective.describe(),
                "optimizer": self.optimizer, "seed": self.seed, "popsize": self.popsize,
                "sigma0": self.sigma0 if self.optimizer == "cma" else None,
                "simulation": self.simulation, "base_parameters": self.space.base.to_dict(),
                "space": self.space.describe()}

    def config_hash(self) -> str:
        """A short hash of what makes two runs the same (a checkpoint resumes only the same)."""
        text = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def check_step_size(self) -> None:
        """Raise :class:`~raildamp.errors.StepSizeError` now rather than mid-run."""
        from ..simulate import check_step_size

        check_step_size([self.space.base], self.simulation["dt"],
                        self.objective.max_frequency_hz(), model=self.simulation.get("model"),
                        speed_kmh=getattr(self.objective, "speed_kmh", None))


@dataclass(frozen=True)
class TuneResult:
    """Outcome of :func:`run_tune` (also written to the output directory).

    Attributes
    ----------
    config : TuneConfig
        What was tuned.
    default_params, best_params : ParameterSet
        The starting (paper) parameters and the best found.
    objective_default, objective_best : float
        Their objectives (lower is better).
    evaluations, generations : int
        Evaluations (the default's included) and optimiser generations run.
    stopped : str
        Why the run stopped (the optimiser's criterion, ``budget`` or ``interrupted``).
    resumed : bool
        Whether the run went on from a checkpoint.
    out_dir : Path
        The output folder.
    wall_time_s : float
        Elapsed time [s].
    history : list of dict
        Every evaluation (the rows of ``history.csv``).
    selector_frequencies : dict
        The default's fc/fcn and where they came from (as in ``summary.json``).
    best_evaluation : int
        The evaluation that gave ``best_params`` (0: the default).
    default_in_bounds : bool
        Whether the default lies inside the bounds. If not, it is the reference the
        improvement is measured against, not a candidate: the best is the best evaluation
        inside the bounds.
    """

    config: TuneConfig
    default_params: ParameterSet
    best_params: ParameterSet
    objective_default: float
    objective_best: float
    evaluations: int  #: including the paper-default evaluation
    generations: int
    stopped: str
    resumed: bool
    out_dir: Path
    wall_time_s: float
    history: list[dict] = field(repr=False)
    #: fc/fcn of the default and where they came from (plain dicts, as in summary.json)
    selector_frequencies: dict = field(repr=False, default_factory=dict)
    best_evaluation: int = 0
    default_in_bounds: bool = True

    @property
    def improvement_percent(self) -> float:
        """``100·(1 − best/default)`` [%]: how much lower the best objective is."""
        return 100.0 * (1.0 - self.objective_best / self.objective_default)


# -- checkpoint ------------------------------------------------------------------------------
def _encode_state(state: dict) -> bytes:
    """The run state as an ``.npz``: the evaluations as arrays, the rest as JSON text."""
    records = state["records"]
    meta = {k: v for k, v in state.items() if k != "records"}
    arrays = {
        "state_json": np.frombuffer(json.dumps(meta, allow_nan=True).encode(), dtype=np.uint8),
        "evaluation": np.array([r["evaluation"] for r in records], dtype=np.int64),
        "generation": np.array([r["generation"] for r in records], dtype=np.int64),
        "objective": np.array([r["objective"] for r in records], dtype=float),
        "diverged": np.array([r["diverged"] for r in records], dtype=bool),
        "x": np.array([r["x"] for r in records], dtype=float),
        "values": np.array([r["values"] for r in records], dtype=float),
    }
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def read_checkpoint(path) -> dict:
    """The state a checkpoint holds (data only: never unpickles anything).

    Raises
    ------
    ConfigError
        If the file is not a raildamp checkpoint of this format.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(z["state_json"].tobytes().decode("utf-8"))
            cols = {k: z[k] for k in ("evaluation", "generation", "objective", "diverged",
                                      "x", "values")}
    except (OSError, ValueError, KeyError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path} is not a readable raildamp checkpoint ({exc}); "
                          f"use another --out or --restart") from None
    if not isinstance(meta, dict) or meta.get("format") != _FORMAT:
        raise ConfigError(f"{path} is not a raildamp tune checkpoint of this version; "
                          f"use another --out or --restart")
    meta["records"] = [
        {"evaluation": int(e), "generation": int(g), "objective": float(o),
         "diverged": bool(d), "x": np.array(x, dtype=float), "values": [float(v) for v in vals]}
        for e, g, o, d, x, vals in zip(*(cols[k].tolist() if k != "x" else cols[k]
                                         for k in ("evaluation", "generation", "objective",
                                                   "diverged", "x", "values")))]
    return meta


def _load_checkpoint(out_dir: Path, config: TuneConfig) -> dict | None:
    legacy = out_dir / LEGACY_CHECKPOINT_NAME
    if legacy.exists():
        raise ConfigError(f"{legacy} is a checkpoint of an older raildamp, a pickle: it is not "
                          f"loaded (a pickle can run code); use --restart to start over (it is "
                          f"then deleted) or another --out")
    path = out_dir / CHECKPOINT_NAME
    if not path.exists():
        return None
    state = read_checkpoint(path)
    if state["config_hash"] != config.config_hash():
        old = state["config"]
        new = json.loads(json.dumps(config.identity()))  # tuples as JSON lists, as stored
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        raise ConfigError(f"{out_dir} holds a checkpoint of a different tuning configuration "
                          f"(differs in: {', '.join(diff)}); use another --out, the same "
                          f"options, or --restart to discard it")
    return state


@contextlib.contextmanager
def _folder_lock(out_dir: Path):
    """Hold an exclusive ``flock`` on ``out_dir/tune.lock`` (which names the holder's PID)."""
    import fcntl

    from .._io import os_reason
    from ..errors import OutputError

    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(out_dir / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise OutputError(out_dir, os_reason(exc)) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
            raise ConfigError(f"{out_dir} is in use by another raildamp tune (PID {holder}); "
                              f"wait for it to finish or use another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock; the file stays (unlinking it would race)


def check_resumable(config: TuneConfig, out_dir) -> bool:
    """True if ``out_dir`` holds a checkpoint of ``config``; raise if of another one.

    Raises
    ------
    ConfigError
        If the checkpoint belongs to a different configuration (the message names the
        differing keys) or is not a raildamp checkpoint.
    """
    return _load_checkpoint(Path(out_dir), config) is not None


# -- the run ---------------------------------------------------------------------------------
def resolve_default(config: TuneConfig) -> tuple[ParameterSet, dict]:
    """The paper-default parameters of the law, with its selector frequency if unset.

    A mixed law's unset ``fc_hz``/``fcn_hz`` is fixed by the selector policy
    (:func:`~raildamp.studies.selector.resolve_selector_frequencies`: the crossover of its
    component laws on the paper's protocol, whatever the objective; on a speed-dependent
    model, at the comfort objective's speed), so the tuning starts from the fc/fcn every
    other command runs the law with.

    Returns
    -------
    params : ParameterSet
    selectors : dict
        ``{parameter: record}`` as plain dicts (``value_hz``, ``source``, ...).
    """
    from .selector import resolve_selector_frequencies, selector_records_dict

    params, records = resolve_selector_frequencies(
        [config.law], config.space.base, model=config.simulation.get("model"),
        speed_kmh=getattr(config.objective, "speed_kmh", None))
    return params, selector_records_dict(records)


def _record(evaluation, generation, x, params, value, diverged, space) -> dict:
    return {"evaluation": int(evaluation), "generation": int(generation),
            "objective": float(value), "diverged": bool(diverged),
            "x": np.asarray(x, dtype=float).copy(), "values": space.flat(params)}


def _remove_stale_temporaries(out_dir: Path) -> None:
    """Delete the temporary files a killed run left mid-write (``.<output>.<random>.tmp``,
    see ``raildamp._io``); the outputs themselves are always whole."""
    for name in (CHECKPOINT_NAME, "history.csv", "summary.json", "best.toml", "convergence.png"):
        for stale in out_dir.glob(f".{name}.*.tmp"):
            stale.unlink(missing_ok=True)


def run_tune(config: TuneConfig, out_dir, *, executor=None, restart: bool = False,
             progress: Callable[[int, int, float], None] | None = None,
             plot: bool = True, on_start: Callable[[], None] | None = None) -> TuneResult:
    """Tune ``config.law``; write the outputs to ``out_dir``; resume from its checkpoint.

    Parameters
    ----------
    config : TuneConfig
    out_dir : path
        Created if needed. Holds ``checkpoint.npz`` (after every generation),
        ``history.csv`` (every evaluation; evaluation 0 is the paper default),
        ``summary.json``, ``best.toml`` and ``convergence.png``.
    executor : LocalExecutor or DaskExecutor, optional
        Where generations run (default: this process, one batch per generation).
    restart : bool
        Discard a checkpoint in ``out_dir`` instead of resuming it.
    progress : callable, optional
        ``progress(done, total, best)`` after each generation (evaluations so far, planned
        evaluations, best objective so far).
    plot : bool
        Write ``convergence.png`` (needs matplotlib).
    on_start : callable, optional
        Called once the folder is locked and its checkpoint accepted, before evaluating.

    Returns
    -------
    TuneResult
        The default and best parameters, their objectives and the run's record.

    Raises
    ------
    ConfigError
        If ``out_dir`` holds a checkpoint of a different configuration, an old pickle
        checkpoint, or is locked by another run (the message names its PID).
    """
    out_dir = Path(out_dir)
    config.check_step_size()
    with _folder_lock(out_dir):
        return _run_locked(config, out_dir, executor=executor, restart=restart,
                           progress=progress, plot=plot, on_start=on_start)


def _run_locked(config, out_dir, *, executor, restart, progress, plot, on_start) -> TuneResult:
    from .distributed import LocalExecutor, evaluate_generation

    executor = executor or LocalExecutor()
    session_start = time.perf_counter()
    state = None if restart else _load_checkpoint(out_dir, config)
    if on_start is not None:
        on_start()
    resumed = state is not None
    _remove_stale_temporaries(out_dir)
    space, objective, sim = config.space, config.objective, config.simulation

    def evaluate(param_sets):
        return evaluate_generation(config.law, param_sets, objective, sim, executor)

    if state is None:
        default, selectors = resolve_default(config)
        (value,), (bad,) = evaluate([default])
        state = {"format": _FORMAT, "config_hash": config.config_hash(),
                 "config": config.identity(), "default_params": default.to_dict(),
                 "selector_frequencies": selectors,
                 "records": [_record(0, 0, space.encode(default), default, value, bad, space)],
                 "generations": 0, "converged": None, "wall_time_s": 0.0, "sessions": 0}
        if restart:
            for name in ("history.csv", "summary.json", "best.toml", "convergence.png",
                         LEGACY_CHECKPOINT_NAME):
                with contextlib.suppress(FileNotFoundError):
                    (out_dir / name).unlink()
    for stale in out_dir.glob(f".{CHECKPOINT_NAME}.*.tmp"):  # left by a killed run
        with contextlib.suppress(OSError):
            stale.unlink()
    state["sessions"] += 1
    wall_before = state["wall_time_s"]

    from ..parameters import parameters_from_dict

    default = parameters_from_dict(state["default_params"])
    # untuned fields, an unset selector frequency included, take the default's values
    space = dataclasses.replace(space, base=default)
    planned = 1 + (config.budget // config.popsize) * config.popsize

    def best_value() -> float:
        return min(r["objective"] for r in state["records"])

    def save() -> None:
        state["wall_time_s"] = wall_before + (time.perf_counter() - session_start)
        atomic_write_bytes(out_dir / CHECKPOINT_NAME, _encode_state(state))
        _write_history(out_dir / "history.csv", state["records"], space)

    def finish_generation(x, param_sets, values, bad):
        g = state["generations"] + 1
        n0 = len(state["records"])
        for k, (xi, p, v, b) in enumerate(zip(x, param_sets, values, bad)):
            state["records"].append(_record(n0 + k, g, xi, p, v, b, space))
        state["generations"] = g

    save()
    if progress:
        progress(len(state["records"]), planned, best_value())
    if config.optimizer == "cma":
        _run_cma(config, space, state, default, evaluate, finish_generation, save,
                 lambda: progress and progress(len(state["records"]), planned, best_value()))
    else:
        _run_de(config, space, state, default, evaluate, finish_generation, save,
                lambda: progress and progress(len(state["records"]), planned, best_value()))
    save()
    result = _result(config, space, state, default, resumed, out_dir)
    _write_outputs(result, state, plot=plot, executor=executor)
    return result


def _run_cma(config, space, state, default, evaluate, finish_generation, save,
             report) -> None:
    import warnings

    import cma

    # CMA-ES draws from its own seeded generator, not numpy's global one
    randn = np.random.RandomState(config.seed).randn
    opts = {"bounds": [0.0, 1.0], "popsize": config.popsize, "seed": float("nan"),
            "randn": randn, "verbose": -9, "verb_log": 0, "verb_disp": 0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # cma's notes, e.g. on bounds
        es = cma.CMAEvolutionStrategy(space.encode(default), config.sigma0, opts)
    # resume: ask and tell the saved generations again; the same seeded draws and the same
    # values give the optimiser exactly the state it had (checked point by point)
    for g in range(1, state["generations"] + 1):
        rows = [r for r in state["records"] if r["generation"] == g]
        asked = es.ask()
        x = np.clip(np.array(asked, dtype=float), 0.0, 1.0)
        if len(rows) != len(x) or not all(np.array_equal(r["x"], xi) for r, xi in zip(rows, x)):
            raise SimulationError(
                f"replaying the checkpoint, CMA-ES asked generation {g} for other points than "
                f"it holds (another cma version?); rerun with --restart")
        es.tell(asked, [r["objective"] for r in rows])
        es.stop()  # as in the run: the stop test is part of the state
    while state["converged"] is None:
        done = len(state["records"]) - 1
        if done + config.popsize > config.budget:
            break
        asked = es.ask()
        x = np.clip(np.array(asked, dtype=float), 0.0, 1.0)
        param_sets = [space.decode(xi) for xi in x]
        values, bad = evaluate(param_sets)
        es.tell(asked, [float(v) for v in values])
        stop = {k: v for k, v in es.stop().items() if k not in ("maxfevals", "maxiter")}
        finish_generation(x, param_sets, values, bad)
        if stop:
            state["converged"] = "cma: " + ", ".join(sorted(stop))
        save()
        report()


def _run_de(config, space, state, default, evaluate, finish_generation, save,
            report) -> None:
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    n, pop = space.dimension, config.popsize
    init = qmc.LatinHypercube(d=n, rng=np.random.default_rng(config.seed)).random(pop)
    init[0] = space.encode(default)
    saved = {}
    for r in state["records"][1:]:
        saved.setdefault(r["generation"], []).append(r)
    calls = [0]

    def func(x_t):
        x = np.ascontiguousarray(np.asarray(x_t, dtype=float).T)
        g = calls[0] + 1
        calls[0] = g
        if g in saved:
            rows = saved[g]
            if len(rows) != len(x) or not all(np.array_equal(r["x"], xi)
                                              for r, xi in zip(rows, x)):
                raise SimulationError(
                    f"the resumed differential evolution asked generation {g} for other "
                    f"points than the checkpoint holds; rerun with --restart")
            return np.array([r["objective"] for r in rows])
        param_sets = [space.decode(xi) for xi in x]
        values, bad = evaluate(param_sets)
        finish_generation(x, param_sets, values, bad)
        save()
        report()
        return values

    generations = config.budget // pop
    res = differential_evolution(func, [(0.0, 1.0)] * n, maxiter=max(0, generations - 1),
                                 init=init, rng=np.random.default_rng(config.seed),
                                 polish=False, vectorized=True, updating="deferred")
    if calls[0] < generations:
        state["converged"] = f"de: {res.message}"


def _result(config, space, state, default, resumed, out_dir) -> TuneResult:
    records = state["records"]
    ok = [r for r in records if not r["diverged"]] or records
    inside = space.contains(default)
    # a default outside the bounds is the reference, not a candidate
    candidates = [r for r in ok if inside or r["evaluation"]] or ok
    best = min(candidates, key=lambda r: (r["objective"], r["evaluation"]))
    best_params = space.decode(best["x"]) if best["evaluation"] else default
    done = len(records) - 1
    if state["converged"]:
        stopped = state["converged"]
    elif done + config.popsize > config.budget:
        stopped = "budget"
    else:
        stopped = "interrupted"
    return TuneResult(config=config, default_params=default, best_params=best_params,
                      objective_default=records[0]["objective"],
                      objective_best=best["objective"], evaluations=len(records),
                      generations=state["generations"], stopped=stopped, resumed=resumed,
                      out_dir=out_dir, wall_time_s=state["wall_time_s"],
                      history=[_history_row(r, config.space) for r in records],
                      selector_frequencies=state["selector_frequencies"],
                      best_evaluation=int(best["evaluation"]), default_in_bounds=inside)


# -- outputs ---------------------------------------------------------------------------------
def _history_row(r: dict, space: SearchSpace) -> dict:
    row = {"evaluation": r["evaluation"], "generation": r["generation"],
           "objective": r["objective"], "diverged": int(r["diverged"])}
    row.update(zip(space.columns(), r["values"]))
    return row


def _write_history(path: Path, records: list[dict], space: SearchSpace) -> None:

    buf = io.StringIO()
    columns = ["evaluation", "generation", "objective", "best_so_far", "diverged",
               *space.columns()]
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    best = math.inf
    for r in records:
        best = min(best, r["objective"])
        writer.writerow([r["evaluation"], r["generation"], repr(r["objective"]), repr(best),
                         int(r["diverged"]), *(repr(v) for v in r["values"])])
    atomic_write_text(path, buf.getvalue())


def _write_outputs(result: TuneResult, state: dict, *, plot: bool, executor) -> None:
    from ..parameters import save_parameters

    config, out = result.config, result.out_dir
    space = config.space
    best_row = next(r for r in result.history if r["evaluation"] == result.best_evaluation)
    source = (f"raildamp tune: law {config.law}, objective {config.objective.name}, "
              f"optimizer {config.optimizer}, seed {config.seed}, evaluation "
              f"{best_row['evaluation']} of {result.evaluations} (config {config.config_hash()})")
    save_parameters(dataclasses.replace(result.best_params, source=source), out / "best.toml")
    summary = {
        "law": config.law,
        "objective": config.objective.name,
        "objective_unit": config.objective.unit,
        "objective_default": result.objective_default,
        "objective_best": result.objective_best,
        "improvement_percent": result.improvement_percent,
        "default_parameters": space.values(result.default_params),
        "best_parameters": space.values(result.best_params),
        "best_evaluation": best_row["evaluation"],
        "default_in_bounds": result.default_in_bounds,
        "best_generation": best_row["generation"],
        "evaluations": result.evaluations,
        "generations": result.generations,
        "budget": config.budget,
        "stopped": result.stopped,
        "diverged_evaluations": sum(r["diverged"] for r in result.history),
        "diverged_penalty": DIVERGED_PENALTY,
        "selector_frequencies": state["selector_frequencies"],
        "config_hash": config.config_hash(),
        "config": config.identity(),
        "executor": executor.describe(),
        "sessions": state["sessions"],
        "wall_time_s": result.wall_time_s,
    }
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1, allow_nan=True) + "\n")
    if plot:
        from ..plotting.tuning import plot_convergence

        fig, _ = plot_convergence([r["objective"] for r in result.history],
                                  generation=[r["generation"] for r in result.history],
                                  objective=f"{config.objective.name} [{config.objective.unit}]",
                                  title=f"{config.law}: {config.optimizer}, seed {config.seed}")
        with atomic_path(out / "convergence.png") as tmp:
            fig.savefig(tmp, dpi=120, format="png")
