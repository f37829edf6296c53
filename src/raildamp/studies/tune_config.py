"""What a tuning run depends on and what it gives: :class:`TuneConfig` and :class:`TuneResult`.

The configuration validates the optimiser's settings (optimizer, population, budget, seed,
initial step) and the simulation settings, and hashes everything that changes the numbers
(law, objective, grid, simulation settings, base parameters, bounds, optimiser, population,
seed) but not the budget: a checkpoint resumes only a run of the same hash, and a larger
``budget`` extends a finished run.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ParameterError, did_you_mean
from ..parameters import ParameterSet
from .objectives import simulation_settings
from .tune_space import SearchSpace

__all__ = ["TuneConfig", "TuneResult", "OPTIMIZERS"]

OPTIMIZERS = ("cma", "de")
#: 3: data-only checkpoint.npz; 2: the default's fc/fcn by the one selector policy
_FORMAT = 3
_MAX_SEED = 2 ** 32 - 1  # numpy.random.RandomState, which CMA-ES draws from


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
