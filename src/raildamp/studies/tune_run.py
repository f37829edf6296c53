"""Running a tuning: the paper-default evaluation, the generations, the checkpoint after
each, and the result.

:func:`run_tune` locks the output folder, resumes its checkpoint (or starts from the law's
paper default, evaluation 0), drives the optimiser one generation per evaluator call (one
compiled batch, or one chunk per Dask worker), writes the checkpoint and ``history.csv``
after every generation, and finally the outputs.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
from pathlib import Path
from typing import Callable

import numpy as np

from .._io import atomic_write_bytes
from ..parameters import ParameterSet
from .tune_checkpoint import (CHECKPOINT_NAME, LEGACY_CHECKPOINT_NAME, _encode_state,
                              _folder_lock, _load_checkpoint)
from .tune_config import _FORMAT, TuneConfig, TuneResult
from .tune_optimizers import _run_cma, _run_de
from .tune_outputs import _history_row, _write_history, _write_outputs

__all__ = ["run_tune", "resolve_default"]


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
