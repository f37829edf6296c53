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

The work is split by job: the search space (:mod:`.tune_space`), the configuration and
result (:mod:`.tune_config`), the checkpoint and folder lock (:mod:`.tune_checkpoint`), the
optimisers (:mod:`.tune_optimizers`), the outputs (:mod:`.tune_outputs`) and the run
(:mod:`.tune_run`); this module re-exports their public names.
"""

from __future__ import annotations

from .tune_checkpoint import (
    CHECKPOINT_NAME as CHECKPOINT_NAME,
    LEGACY_CHECKPOINT_NAME as LEGACY_CHECKPOINT_NAME,
    LOCK_NAME as LOCK_NAME,
    check_resumable as check_resumable,
    read_checkpoint as read_checkpoint,
)
from .tune_config import (
    OPTIMIZERS as OPTIMIZERS,
    TuneConfig as TuneConfig,
    TuneResult as TuneResult,
)
from .tune_run import (
    resolve_default as resolve_default,
    run_tune as run_tune,
)
from .tune_space import (
    DEFAULT_BOUNDS as DEFAULT_BOUNDS,
    SearchSpace as SearchSpace,
    Variable as Variable,
    build_search_space as build_search_space,
)

__all__ = ["Variable", "SearchSpace", "build_search_space", "TuneConfig", "TuneResult",
           "run_tune", "check_resumable", "read_checkpoint", "OPTIMIZERS", "DEFAULT_BOUNDS",
           "CHECKPOINT_NAME", "LOCK_NAME", "LEGACY_CHECKPOINT_NAME", "resolve_default"]
