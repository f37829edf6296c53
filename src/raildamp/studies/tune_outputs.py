"""What a tuning run writes besides its checkpoint: ``history.csv``, ``summary.json``,
``best.toml`` and ``convergence.png``.

``history.csv`` has one row per evaluation (evaluation 0 is the paper default) with the
best objective so far; ``summary.json`` the default and best parameters, their objectives
and the run's record; ``best.toml`` the best parameter set with its provenance.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from pathlib import Path

from .._io import atomic_path, atomic_write_text
from .objectives import DIVERGED_PENALTY
from .tune_config import TuneResult
from .tune_space import SearchSpace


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
