"""What a grid study is and what it gives: its variables, its resolved configuration and
its result table.

A :class:`StudyConfig` holds the base parameter set, the frequency grid, the simulation
settings, the laws and the swept :class:`StudyVariable` s; its groups are every combination
of the non-law variables (the Cartesian product, in declaration order, the last variable
fastest). A :class:`StudyResult` is the tidy table of a run, one row per group, law and
frequency, with the :data:`METRICS` columns.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ParameterError
from ..parameters import ParameterSet
from .objectives import simulation_settings

__all__ = ["StudyVariable", "StudyConfig", "StudyResult", "METRICS"]

#: Metric columns of the table, in order.
METRICS = ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
           "transmissibility", "transmissibility_displacement_per_s2", "peak_displacement_m",
           "peak_velocity_m_s", "peak_acceleration_m_s2", "rms_stroke_m", "peak_stroke_m",
           "rms_force_n", "energy_j", "share_cmin", "share_cmax")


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
