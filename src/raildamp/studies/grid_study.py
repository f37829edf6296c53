"""Grid studies: a declared product of scenarios, one tidy table, one plot per variable.

A study file (TOML) declares a base parameter set, a frequency grid, simulation settings,
the laws, and in ``[vary]`` the variables to sweep; the study runs every combination
(the Cartesian product, in declaration order, the last variable fastest)::

    [study]
    name = "load"
    laws = ["passive", "sh-dv", "new-sh-dv"]   # or vary law = [...]
    metric = "transmissibility"                # plotted as its mean over the grid

    [frequencies]          # fmin/fmax/count/log, or freqs = [...]
    fmin = 0.5
    fmax = 20.0
    count = 40

    [simulation]           # duration, dt, evaluation, controller_period, settle, model
    duration = 100.0

    [excitation]
    amplitude = 0.005

    [parameters]           # optional: file = "set.toml" and/or inline sections
    [parameters.damper]
    cmin = 3333.0

    [vary]
    carbody_mass = { relative = [0.7, 1.0, 1.3] }   # factors of the base value
    cmax = [30000.0, 50000.0, 70000.0]              # absolute values, SI units

A variable is any field of the parameter set (vehicle, damper or control, e.g.
``carbody_mass``, ``cmax``, ``csky``, ``alpha`` as a list of lists), ``amplitude`` [m], or
``law``. Every combination of the non-law variables is one *scenario group*: what one
:func:`~raildamp.studies.run_sweep` of all laws computes (with the mixed laws' selector
frequencies, unless set, the crossover under that group's parameters by the one selector
policy of :mod:`raildamp.studies.selector`); many groups run as one batched engine call
(:func:`run_groups`), here in up to 20 chunks or as a few chunks per Dask worker. The
table has one row per group, law and frequency (``results.csv``, and ``results.parquet``
when pyarrow is installed); ``plots/<variable>.png`` shows the metric's
band mean against each variable, the other variables held at their reference (base) value;
``plots/frequency.png`` the metric against frequency at the reference.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..errors import ConfigError, ParameterError, RaildampError, did_you_mean
from ..parameters import ParameterSet
from .objectives import simulation_settings

__all__ = ["StudyVariable", "StudyConfig", "StudyResult", "load_study", "study_from_dict",
           "run_study", "run_group", "run_groups", "METRICS"]

#: Metric columns of the table, in order.
METRICS = ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
           "transmissibility", "transmissibility_displacement_per_s2", "peak_displacement_m",
           "peak_velocity_m_s", "peak_acceleration_m_s2", "rms_stroke_m", "peak_stroke_m",
           "rms_force_n", "energy_j", "share_cmin", "share_cmax")

_SECTIONS = {
    "study": ("name", "laws", "metric"),
    "frequencies": ("fmin", "fmax", "count", "log", "freqs"),
    "simulation": ("duration", "dt", "evaluation", "controller_period", "settle", "model"),
    "excitation": ("amplitude",),
    "parameters": ("file", "source", "vehicle", "damper", "control"),
    "vary": None,
}


def _fmt(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class StudyVariable:
    """One swept variable: its name, its values, and the factors if declared relatively."""

    name: str
    values: tuple
    relative: tuple[float, ...] | None = None

    @property
    def is_law(self) -> bool:
        """Whether this variable is the law (a column of its own, not a group)."""
        return self.name == "law"

    def label(self, i: int):
        """The table value of the ``i``-th value (vectors as text)."""
        v = self.values[i]
        return ", ".join(f"{x:g}" for x in v) if isinstance(v, tuple) else v


@dataclass(frozen=True)
class StudyConfig:
    """A resolved study: base parameters, grid, settings, laws and variables."""

    name: str
    laws: tuple[str, ...]
    variables: tuple[StudyVariable, ...]
    frequency_hz: tuple[float, ...]
    amplitude: float = 0.005
    simulation: dict = field(default_factory=simulation_settings)
    base: ParameterSet = field(default_factory=ParameterSet)
    metric: str = "transmissibility"

    @property
    def group_variables(self) -> tuple[StudyVariable, ...]:
        """The varied parameters that make the groups (the law excluded)."""
        return tuple(v for v in self.variables if not v.is_law)

    @property
    def law_values(self) -> tuple[str, ...]:
        """The laws run in each group."""
        for v in self.variables:
            if v.is_law:
                return tuple(v.values)
        return self.laws

    def groups(self) -> list[dict]:
        """Every combination of the non-law variables: index, value indices, params."""
        out = []
        gv = self.group_variables
        for idx in itertools.product(*(range(len(v.values)) for v in gv)):
            changes, amplitude = {}, self.amplitude
            for v, i in zip(gv, idx):
                if v.name == "amplitude":
                    amplitude = float(v.values[i])
                else:
                    changes[v.name] = v.values[i]
            try:
                params = self.base.replace(**changes) if changes else self.base
            except ParameterError as exc:
                where = ", ".join(f"{v.name}={_fmt(v.label(i))}" for v, i in zip(gv, idx))
                raise ParameterError(f"study scenario ({where}): {exc}") from None
            out.append({"index": len(out), "values": idx, "params": params,
                        "amplitude": amplitude})
        return out

    def describe(self) -> dict:
        """A JSON-able description of the study (for ``study.json``)."""
        return {"name": self.name, "laws": list(self.law_values), "metric": self.metric,
                "frequency_hz": list(self.frequency_hz), "amplitude_m": self.amplitude,
                "simulation": self.simulation, "base_parameters": self.base.to_dict(),
                "vary": {v.name: {"values": [list(x) if isinstance(x, tuple) else x
                                             for x in v.values],
                                  "relative": None if v.relative is None else list(v.relative)}
                         for v in self.variables}}


@dataclass(frozen=True)
class StudyResult:
    """The tidy table (one dict per group × law × frequency) and where it was written.

    Attributes
    ----------
    config : StudyConfig
        The study run.
    rows : list of dict
        One row per group × law × frequency.
    columns : tuple of str
        The column names, in order (``docs/outputs.md``).
    out_dir : Path or None
        Where ``results.csv`` was written.
    wall_time_s : float
        Elapsed time [s].
    selector_frequencies : list of dict
        Per group, how each selector frequency was fixed.
    parquet : bool
        Whether ``results.parquet`` was written too.
    """

    config: StudyConfig
    rows: list[dict] = field(repr=False)
    columns: tuple[str, ...]
    out_dir: Path | None
    wall_time_s: float
    #: per group, how each selector frequency was fixed: the records of
    #: :func:`~raildamp.studies.selector.resolve_selector_frequencies` with a ``group`` key
    selector_frequencies: list[dict] = field(repr=False, default_factory=list)
    parquet: bool = False  # results.parquet was written beside results.csv

    def column(self, name: str) -> list:
        """The values of column ``name``, one per row."""
        return [r[name] for r in self.rows]

    def to_pandas(self):
        """The table as a :class:`pandas.DataFrame` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.rows, columns=list(self.columns))


# -- reading a study file ------------------------------------------------------------------
def load_study(path: str | os.PathLike) -> StudyConfig:
    """Read and resolve a study TOML file (unknown keys are errors with a hint).

    Parameters
    ----------
    path : str or path-like
        The study TOML file.

    Returns
    -------
    StudyConfig
        The resolved study (groups, laws, frequencies, simulation settings).
    """
    from ..parameters.toml_io import read_toml

    path = Path(path)
    data = read_toml(path, what="study")
    try:
        return study_from_dict(data, base_dir=path.parent, default_name=path.stem)
    except RaildampError as exc:
        raise type(exc)(f"{path.name}: {exc}") from None


def _number(where: str, value, *, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or (positive and value <= 0):
        raise ConfigError(f"{where} must be a {'positive ' if positive else ''}finite number, "
                          f"got {value!r}")
    return value


def _boolean(where: str, value) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(f"{where} must be true or false, got {value!r}")
    return value


def _safe_name(name) -> str:
    """A study name is a plain file name: it names the default output folder study-NAME."""
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", name):
        raise ConfigError(f"[study] name must be a plain file name (letters, digits, '.', '_', "
                          f"'-'; no '/' or '..'), got {name!r}")
    return name


def study_from_dict(data: dict, *, base_dir: str | os.PathLike = ".",
                    default_name: str = "study") -> StudyConfig:
    """Resolve a study from its TOML content (see the module docstring)."""
    from ..control import get_law
    from ..excitation import frequency_grid
    from ..parameters import load_parameters, parameters_from_dict

    for key, value in data.items():
        if key not in _SECTIONS:
            raise ConfigError(str(did_you_mean(key, list(_SECTIONS), what="section")))
        if not isinstance(value, dict):
            raise ConfigError(f"[{key}] must be a table")
        allowed = _SECTIONS[key]
        for sub in value if allowed is not None else ():
            if sub not in allowed:
                raise ConfigError(f"[{key}] " + str(did_you_mean(sub, allowed, what="key")))
    study = data.get("study", {})
    name = _safe_name(study["name"]) if "name" in study else \
        re.sub(r"[^A-Za-z0-9._-]+", "-", str(default_name)).strip(".-") or "study"
    metric = study.get("metric", "transmissibility")
    if metric not in METRICS:
        raise did_you_mean(metric, METRICS, what="metric")

    pdata = dict(data.get("parameters", {}))
    base = ParameterSet()
    if "file" in pdata:
        file = Path(base_dir) / str(pdata.pop("file"))
        base = load_parameters(file)
    if pdata:
        base = parameters_from_dict(pdata, base=base)

    fdata = data.get("frequencies", {})
    if "freqs" in fdata:
        if set(fdata) - {"freqs"}:
            raise ConfigError("[frequencies] takes freqs or fmin/fmax/count/log, not both")
        freqs = fdata["freqs"]
        if not isinstance(freqs, list) or not freqs:
            raise ConfigError("[frequencies] freqs must be a non-empty list of numbers")
        grid = [_number("[frequencies] freqs", f) for f in freqs]
    else:
        count = fdata.get("count", 40)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ConfigError(f"[frequencies] count must be a positive integer, got {count!r}")
        grid = frequency_grid(_number("[frequencies] fmin", fdata.get("fmin", 0.5)),
                              _number("[frequencies] fmax", fdata.get("fmax", 20.0)), count,
                              log=_boolean("[frequencies] log", fdata.get("log", False))
                              ).tolist()

    sdata = dict(data.get("simulation", {}))
    for key in ("duration", "dt", "controller_period"):
        if key in sdata:
            sdata[key] = _number(f"[simulation] {key}", sdata[key])
    if "settle" in sdata:
        sdata["settle"] = _number("[simulation] settle", sdata["settle"], positive=False)
    if "evaluation" in sdata:
        from ..simulate import EVALUATION_MODES

        if sdata["evaluation"] not in EVALUATION_MODES:
            raise did_you_mean(sdata["evaluation"], EVALUATION_MODES, what="evaluation mode")
    if "model" in sdata:
        from ..models import get_model

        sdata["model"] = get_model(str(sdata["model"])).name  # a registered model, by name
    sim = simulation_settings(**sdata)
    amplitude = _number("[excitation] amplitude",
                        data.get("excitation", {}).get("amplitude", 0.005))

    variables = []
    fields = base.field_names()
    for vname, spec in data.get("vary", {}).items():
        variables.append(_variable(vname, spec, base, fields, get_law))
    laws_given = "laws" in study
    law_var = any(v.is_law for v in variables)
    if laws_given and law_var:
        raise ConfigError("give the laws either in [study] laws or in [vary] law, not both")
    laws: tuple[str, ...] = ()
    if laws_given:
        raw = study["laws"]
        if isinstance(raw, str):
            raw = [raw]
        if not isinstance(raw, list) or not raw:
            raise ConfigError("[study] laws must be a non-empty list of law names")
        laws = tuple(dict.fromkeys(get_law(str(l)).name for l in raw))
    elif not law_var:
        raise ConfigError("no law: give [study] laws = [...] or [vary] law = [...]")
    return StudyConfig(name=name, laws=laws, variables=tuple(variables),
                       frequency_hz=tuple(float(f) for f in grid), amplitude=amplitude,
                       simulation=sim, base=base, metric=metric)


def _variable(name: str, spec, base: ParameterSet, fields: list[str], get_law) -> StudyVariable:
    where = f"[vary] {name}"
    if name == "law":
        if not isinstance(spec, list) or not spec:
            raise ConfigError(f"{where} must be a non-empty list of law names")
        return StudyVariable("law", tuple(dict.fromkeys(get_law(str(l)).name for l in spec)))
    if name != "amplitude" and name not in fields:
        raise ConfigError(str(did_you_mean(name, ["law", "amplitude", *fields],
                                           what="study variable")))
    if name == "amplitude":
        base_value = None
    else:
        section = next(s for s in (base.vehicle, base.damper, base.control)
                       if hasattr(s, name))
        base_value = getattr(section, name)
    relative = None
    if isinstance(spec, dict):
        if set(spec) != {"relative"}:
            raise ConfigError(f"{where}: a table takes one key, relative = [factors]")
        relative = spec["relative"]
        if not isinstance(relative, list) or not relative:
            raise ConfigError(f"{where}: relative must be a non-empty list of factors")
        relative = tuple(_number(f"{where} relative", r) for r in relative)
        if name == "amplitude":
            raise ConfigError(f"{where}: give amplitudes in metres, not relative")
        if base_value is None:
            raise ConfigError(f"{where}: the base value is unset; give absolute values")
        if isinstance(base_value, tuple):
            values = tuple(tuple(r * x for x in base_value) for r in relative)
        else:
            values = tuple(r * float(base_value) for r in relative)
    elif isinstance(spec, list) and spec:
        if isinstance(base_value, tuple):
            if not all(isinstance(v, list) for v in spec):
                raise ConfigError(f"{where}: {name} is a list; give a list of lists")
            values = tuple(tuple(_number(where, x, positive=False) for x in v) for v in spec)
        else:
            values = tuple(_number(where, v, positive=False) for v in spec)
    else:
        raise ConfigError(f"{where} must be a non-empty list of values or "
                          f"{{ relative = [factors] }}")
    if len(set(values)) != len(values):
        raise ConfigError(f"{where} repeats a value")
    return StudyVariable(name, values, relative)


# -- running -------------------------------------------------------------------------------
#: Scenarios (groups × laws × frequencies) per engine call of :func:`run_groups`: one call
#: holds many small groups (the engine's throughput), and the memory stays bounded.
SCENARIOS_PER_CALL = 65536


def run_group(item: tuple) -> dict:
    """One scenario group ``(index, laws, freqs, params, amplitude, sim)``: see
    :func:`run_groups`.

    Returns ``{"index", "rows", "selector_frequencies"}``, rows in law-then-frequency order.
    """
    return run_groups([item])[0]


def run_groups(items) -> list[dict]:
    """Worker task: scenario groups ``(index, laws, freqs, params, amplitude, sim)`` of one
    study, run as few batched engine calls (every law of every group of one amplitude,
    model variant, damper model and sensor chain in one :func:`~raildamp.simulate.simulate`
    of ``(law, parameters)`` controllers, at most :data:`SCENARIOS_PER_CALL` scenarios
    each), not one call per group. Each group's mixed laws get their selector frequencies
    from that group's parameters (:func:`~raildamp.studies.selector.resolve_selector_frequencies`,
    as :func:`~raildamp.studies.run_sweep` does).

    Returns
    -------
    list of dict
        Per item, in order: ``{"index", "rows", "selector_frequencies"}``, rows in
        law-then-frequency order.
    """
    from ..control import get_law
    from ..excitation import SteppedSine
    from ..models import get_model
    from ..simulate import Controller, simulate
    from .selector import resolve_selector_frequencies

    items = list(items)
    resolved = []
    for index, laws, _freqs, params, _amplitude, sim in items:
        laws = [get_law(name) for name in laws]
        r_params, selectors = resolve_selector_frequencies(laws, params, model=sim.get("model"))
        resolved.append((laws, r_params, [{"group": index, **r.to_dict()}
                                          for r in selectors.values()]))
    # one engine call per kind of batch (what one batch must share) and bounded size
    buckets: dict[tuple, list[int]] = {}
    for k, (_index, _laws, freqs, params, amplitude, sim) in enumerate(items):
        model = get_model(sim.get("model")).for_parameters(params)
        key = (float(amplitude), tuple(freqs), tuple(sorted(sim.items(), key=str)), id(model),
               params.damper_model, params.sensors, tuple(l.name for l in resolved[k][0]))
        buckets.setdefault(key, []).append(k)
    parts: list[dict | None] = [None] * len(items)
    for (amplitude, freqs, _sim, _model, _dm, _sn, _laws), members in buckets.items():
        sim = items[members[0]][5]
        laws = resolved[members[0]][0]
        per_group = max(1, len(laws) * len(freqs))
        step = max(1, SCENARIOS_PER_CALL // per_group)
        for lo in range(0, len(members), step):
            chunk = members[lo:lo + step]
            controllers = [Controller(law, resolved[k][1]) for k in chunk for law in laws]
            res = simulate(controllers, SteppedSine(list(freqs), amplitude=amplitude), **sim)
            arrays = {m: getattr(res, m) for m in METRICS}
            status = res.status
            for g, k in enumerate(chunk):
                rows = []
                r_params = resolved[k][1]
                for i, law in enumerate(laws):
                    sel_hz = getattr(r_params.control, law.selector) if law.selector else None
                    row_i = g * len(laws) + i
                    for j, f in enumerate(res.frequency_hz):
                        row = {"law": law.name, "frequency_hz": float(f),
                               "selector_hz": float("nan") if sel_hz is None else float(sel_hz)}
                        row.update({m: float(arrays[m][row_i, j]) for m in METRICS})
                        row["status"] = int(status[row_i, j])
                        rows.append(row)
                parts[k] = {"index": items[k][0], "rows": rows,
                            "selector_frequencies": resolved[k][2]}
    return parts  # type: ignore[return-value]


def run_study(config: StudyConfig, out_dir=None, *, executor=None,
              progress: Callable[[int, int], None] | None = None,
              plot: bool = True, parquet: bool | None = None) -> StudyResult:
    """Run every scenario of ``config``; write the table and plots to ``out_dir``.

    Parameters
    ----------
    config : StudyConfig
    out_dir : path, optional
        Written: ``results.csv``, ``study.json``, ``plots/*.png`` and, see ``parquet``,
        ``results.parquet``. ``None``: nothing is written.
    executor : LocalExecutor or DaskExecutor, optional
        Where the scenario groups run (default: here, one after the other).
    progress : callable, optional
        ``progress(groups_done, groups_total)``.
    plot : bool
        Write the plots (default True).
    parquet : bool, optional
        ``None`` (default): also write ``results.parquet`` when pyarrow is installed.
        ``True``: write it, and raise :class:`~raildamp.errors.ConfigError` before running
        anything if pyarrow is missing. ``False``: CSV only.

    Returns
    -------
    StudyResult
    """
    from ..simulate import check_step_size
    from .distributed import LocalExecutor, split_evenly

    executor = executor or LocalExecutor()
    if out_dir is not None and parquet:
        _require_pyarrow()
    write_parquet = out_dir is not None and (parquet if parquet is not None
                                             else _have_pyarrow())
    t0 = time.perf_counter()
    groups = config.groups()
    sim = config.simulation
    check_step_size([g["params"] for g in groups], sim["dt"], max(config.frequency_hz),
                    model=sim.get("model"))
    laws = config.law_values
    items = [(g["index"], laws, config.frequency_hz, g["params"], g["amplitude"], sim)
             for g in groups]
    # many small groups become a few batched engine calls (run_groups): locally in up to
    # 20 chunks, for the progress line; on Dask a few chunks per worker
    n_chunks = 20 if isinstance(executor, LocalExecutor) else 4 * executor.n_workers
    bounds = split_evenly(len(items), min(len(items), n_chunks))
    chunks = [items[a:b] for a, b in bounds]
    if isinstance(executor, LocalExecutor):
        parts = []
        for chunk in chunks:
            parts.extend(run_groups(chunk))
            if progress:
                progress(len(parts), len(items))
    else:
        parts = [p for chunk in executor.map(run_groups, chunks) for p in chunk]
        if progress:
            progress(len(items), len(items))
    gv = config.group_variables
    var_columns = []
    for v in gv:
        var_columns.append(v.name)
        if v.relative is not None:
            var_columns.append(f"{v.name}_relative")
    columns = ("group", *var_columns, "law", "frequency_hz", "selector_hz", *METRICS,
               "status")
    rows, selectors = [], []
    for g, part in zip(groups, parts):
        fixed: dict[str, Any] = {"group": g["index"]}
        for v, i in zip(gv, g["values"]):
            fixed[v.name] = v.label(i)
            if v.relative is not None:
                fixed[f"{v.name}_relative"] = v.relative[i]
        for r in part["rows"]:
            rows.append({**fixed, **r})
        selectors.extend(part["selector_frequencies"])
    result = StudyResult(config=config, rows=rows, columns=columns,
                         out_dir=None if out_dir is None else Path(out_dir),
                         wall_time_s=time.perf_counter() - t0, selector_frequencies=selectors,
                         parquet=bool(write_parquet))
    if out_dir is not None:
        _write(result, executor, plot=plot)
    return result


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
