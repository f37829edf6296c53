"""What a grid study writes: ``results.csv``, ``results.parquet``, ``study.json`` and its
plots.

``plots/<variable>.png`` shows the metric's band mean against each variable, the other
variables held at their reference (base) value; ``plots/frequency.png`` the metric against
frequency at the reference. ``results.parquet`` needs pyarrow.
"""

from __future__ import annotations

import csv
import io
import json

import numpy as np

from ..errors import ConfigError
from ..parameters import ParameterSet
from .study_config import StudyResult, StudyVariable, _fmt

__all__ = ["study_plots", "metric_unit"]


def _have_pyarrow() -> bool:
    import importlib.util

    return importlib.util.find_spec("pyarrow") is not None


def _require_pyarrow() -> None:
    """Raise :class:`ConfigError` unless pyarrow (for ``results.parquet``) is importable."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise ConfigError("--parquet needs pyarrow: pip install 'raildamp[parquet]' "
                          "(results.csv is written without it)") from None


def _write(result: StudyResult, executor, *, plot: bool) -> None:
    from .._io import OutputFolder
    from ..simulate.result import provenance

    with OutputFolder(result.out_dir, command="study") as folder:
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(result.columns), lineterminator="\n")
        writer.writeheader()
        for row in result.rows:
            writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v)
                             for k, v in row.items()})
        folder.write("results.csv", buf.getvalue())
        if result.parquet:
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pa.table({c: [r[c] for r in result.rows] for c in result.columns})
            with folder.writer("results.parquet") as tmp:
                pq.write_table(table, tmp)
        doc = {"study": result.config.describe(),
               "selector_frequencies": result.selector_frequencies,
               "rows": len(result.rows), "columns": list(result.columns),
               "executor": executor.describe(),
               "provenance": provenance(wall_time_s=result.wall_time_s)}
        folder.write("study.json", json.dumps(doc, indent=1, allow_nan=True) + "\n")
        if plot:
            for name, (fig, _) in study_plots(result).items():
                with folder.writer(f"plots/{name}.png") as tmp:
                    fig.savefig(tmp, dpi=110, format="png")


def _reference_index(v: StudyVariable, base: ParameterSet) -> int:
    """Index of the value equal to the base value (factor 1), else the middle one."""
    if v.relative is not None and 1.0 in v.relative:
        return v.relative.index(1.0)
    if v.name not in ("law", "amplitude"):
        section = next(s for s in (base.vehicle, base.damper, base.control) if hasattr(s, v.name))
        b = getattr(section, v.name)
        if b in v.values:
            return v.values.index(b)
    return (len(v.values) - 1) // 2


_METRIC_UNITS = {"transmissibility": "-", "transmissibility_displacement_per_s2": "s⁻²",
                 "share_cmin": "-", "share_cmax": "-"}
_SUFFIX_UNITS = (("_per_s2", "s⁻²"), ("_m_s2", "m/s²"), ("_m_s", "m/s"), ("_m", "m"),
                 ("_n", "N"), ("_j", "J"))


def metric_unit(name: str) -> str:
    """Unit of a study metric from its name (``"-"``: dimensionless)."""
    if name in _METRIC_UNITS:
        return _METRIC_UNITS[name]
    return next((u for suffix, u in _SUFFIX_UNITS if name.endswith(suffix)), "-")


def _unit_of(name: str) -> str:
    """SI unit of a swept variable (``"-"``: dimensionless)."""
    from ..parameters import PARAMETER_UNITS

    return "m" if name == "amplitude" else PARAMETER_UNITS.get(name, "-")


def _unit_suffix(name: str) -> str:
    unit = _unit_of(name)
    return "" if unit == "-" else f" {unit}"


def _variable_label(v: StudyVariable) -> str:
    if v.relative is not None:
        return f"{v.name} [factor of the base value]"
    if v.is_law:
        return "law"
    return f"{v.name} [{_unit_of(v.name)}]"


def study_plots(result: StudyResult) -> dict:
    """``{name: (figure, axes)}``: one plot per swept variable, and ``frequency``."""
    from ..plotting.tuning import plot_study_variable

    cfg = result.config
    metric = cfg.metric
    gv = cfg.group_variables
    ref = {v.name: _reference_index(v, cfg.base) for v in gv}
    laws = cfg.law_values
    groups = {}
    for r in result.rows:
        groups.setdefault(r["group"], []).append(r)
    combos = {g["index"]: g["values"] for g in cfg.groups()}

    def band_mean(group: int, law: str) -> float:
        vals = [r[metric] for r in groups[group] if r["law"] == law]
        return float(np.mean(vals))

    def group_with(overrides: dict) -> int:
        want = tuple(overrides.get(v.name, ref[v.name]) for v in gv)
        return next(i for i, idx in combos.items() if idx == want)

    def note(skip: str | None) -> str:
        parts = [f"{v.name} = {_fmt(v.label(ref[v.name]))}{_unit_suffix(v.name)}" for v in gv
                 if v.name != skip]
        return ("others at " + ", ".join(parts)) if parts else ""

    unit = metric_unit(metric)
    lo, hi = min(cfg.frequency_hz), max(cfg.frequency_hz)
    mean_label = f"{metric} [{unit}], mean over {lo:g}–{hi:g} Hz"
    plots = {}
    for v in gv:
        series = {law: [band_mean(group_with({v.name: i}), law) for i in range(len(v.values))]
                  for law in laws}
        xs = list(v.relative) if v.relative is not None else [v.label(i) for i in
                                                              range(len(v.values))]
        plots[v.name] = plot_study_variable(xs, series, variable=_variable_label(v),
                                            metric=mean_label, note=note(v.name))
    g0 = group_with({})
    if any(v.is_law for v in cfg.variables):
        plots["law"] = plot_study_variable(list(laws), {"band mean": [band_mean(g0, l)
                                                                      for l in laws]},
                                           variable="law", metric=mean_label,
                                           note=note(None))
    freqs = list(cfg.frequency_hz)
    series = {law: [r[metric] for r in groups[g0] if r["law"] == law] for law in laws}
    plots["frequency"] = plot_study_variable(freqs, series, variable="frequency [Hz]",
                                             metric=f"{metric} [{unit}]", note=note(None),
                                             log_y=True)
    return plots
