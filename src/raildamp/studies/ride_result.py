"""The ride's table: its columns and what each means (:data:`RIDE_COLUMNS`,
:data:`RIDE_EXTRA_COLUMNS`, :data:`COLUMN_DESCRIPTIONS`, the per-position columns of a
model with floor outputs), and :class:`RideResult`, which holds the metrics of every law at
every speed and writes them as CSV, JSON or a markdown table.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .._io import json_default
from ..excitation.track import TrackIrregularity
from ..parameters import ParameterSet
from .positions import floor_positions, yaw_output
from .selector import selector_records_dict

__all__ = ["RIDE_COLUMNS", "RIDE_EXTRA_COLUMNS", "COLUMN_DESCRIPTIONS",
           "POSITION_COLUMN_DESCRIPTIONS", "position_columns", "RideResult"]

#: CSV columns in order (the ``ride`` contract), then :data:`RIDE_EXTRA_COLUMNS`.
RIDE_COLUMNS = ("law", "speed_kmh", "rms_acceleration_m_s2", "wd_rms_m_s2", "sperling_wz",
                "en12299_lateral")
RIDE_EXTRA_COLUMNS = ("a_yp95_m_s2", "cc_y_max_m_s2", "rms_displacement_m", "rms_stroke_m",
                      "peak_stroke_m", "rms_force_n", "share_cmax", "track_rms_m")

#: What each metric column is, with its unit (also written into the JSON output).
COLUMN_DESCRIPTIONS = {
    "speed_kmh": "vehicle speed V [km/h]; yw(t) = alignment(V·t)",
    "rms_acceleration_m_s2": "r.m.s. of the unweighted carbody lateral acceleration after "
                             "settle [m/s^2]",
    "wd_rms_m_s2": "r.m.s. of the ISO 2631-1 W_d-weighted carbody lateral acceleration "
                   "after settle, a_wy [m/s^2]",
    "sperling_wz": "Sperling ride index W_z, lateral, spectral method: "
                   "[int 2 G_a B_h^2 df]^(1/6.67), G_a in (cm/s^2)^2/Hz, 0.5-30 Hz [-]",
    "en12299_lateral": "PARTIAL EN 12299 N_MV: lateral-only term 6*a_YP95^Wd (x and z "
                       "terms absent in a lateral model) [-]",
    "a_yp95_m_s2": "EN 12299 a_YP95^Wd: 95th percentile of the 5 s r.m.s. values Cc_y of "
                   "the W_d-weighted lateral acceleration (non-overlapping windows after "
                   "settle) [m/s^2]",
    "cc_y_max_m_s2": "largest 5 s r.m.s. value Cc_y [m/s^2]",
    "rms_displacement_m": "r.m.s. carbody lateral displacement y1 [m]",
    "rms_stroke_m": "r.m.s. suspension stroke y1 - y2 [m]",
    "peak_stroke_m": "largest |y1 - y2| [m]",
    "rms_force_n": "r.m.s. damper force c*(v1 - v2) [N]",
    "share_cmax": "share of samples with the damper at cmax [-]",
    "track_rms_m": "r.m.s. of the input yw over the evaluated window [m] (same for all laws)",
}

#: What the per-position columns are (``<pos>``: a floor position the model declares).
POSITION_COLUMN_DESCRIPTIONS = {
    "wd_rms_<pos>_m_s2": "r.m.s. of the W_d-weighted carbody floor lateral acceleration at "
                         "<pos> after settle [m/s^2]",
    "a_yp95_<pos>_m_s2": "EN 12299 a_YP95^Wd of the floor lateral acceleration at <pos> "
                         "[m/s^2]",
    "en12299_lateral_<pos>": "PARTIAL EN 12299 N_MV at <pos>: lateral-only term "
                             "6*a_YP95^Wd [-]",
    "rms_yaw_rad": "r.m.s. carbody yaw angle after settle [rad]",
}


def position_columns(model) -> tuple[str, ...]:
    """The per-position ride columns of ``model``, in table order (empty for a model
    without floor outputs, e.g. the quarter model)."""
    positions = [p for p, _ in floor_positions(model)]
    cols = tuple(f"wd_rms_{p}_m_s2" for p in positions)
    cols += tuple(f"en12299_lateral_{p}" for p in positions)
    cols += tuple(f"a_yp95_{p}_m_s2" for p in positions)
    return cols + (("rms_yaw_rad",) if yaw_output(model) else ())


def _describe_column(name: str) -> str:
    if name in COLUMN_DESCRIPTIONS:
        return COLUMN_DESCRIPTIONS[name]
    import re

    for pattern, text in POSITION_COLUMN_DESCRIPTIONS.items():
        regex = "^" + re.escape(pattern).replace(re.escape("<pos>"), "([a-z0-9]+)") + "$"
        match = re.match(regex, name)
        if match:
            return text.replace("<pos>", match.group(1)) if match.groups() else text
    return ""


def _fmt(v) -> str:
    return f"{v:.10g}" if isinstance(v, float) else str(v)


@dataclass(frozen=True, eq=False)
class RideResult:
    """Comfort of each law at each speed on one track.

    Attributes
    ----------
    laws, labels : tuple of str
        Law names (rows) and their legend labels.
    speed_kmh : ndarray, shape (n_speeds,)
        Speeds [km/h] (columns).
    metrics : dict of str to ndarray, shape (n_laws, n_speeds)
        Every column of :data:`RIDE_COLUMNS` (after ``law, speed_kmh``) and
        :data:`RIDE_EXTRA_COLUMNS`; see :data:`COLUMN_DESCRIPTIONS`.
    cc_y_m_s2 : ndarray, shape (n_laws, n_speeds, n_windows)
        EN 12299 continuous comfort Cc_y, one value per 5 s window [m/s²].
    window_start_s : ndarray, shape (n_windows,)
        Start time of each window [s].
    track : TrackIrregularity
        The profile driven (seed, spectrum, band, method inside).
    params : ParameterSet
        Parameters with the resolved selector frequencies (the given ones when they
        differ by speed, on a speed-dependent model: then see ``selector_frequencies``).
    selector_frequencies : dict of str to SelectorFrequency
        The fc/fcn used and where they came from
        (:func:`~raildamp.studies.selector.resolve_selector_frequencies`); one per speed,
        keyed ``"fc_hz@160km/h"``, when computed at each speed (``full-lateral``).
    settings : dict
        duration, dt, settle, evaluation, track and comfort settings.
    provenance : dict
        Versions, platform, timings.
    position_columns : tuple of str
        The per-position metric columns of a model with floor outputs (``full-lateral``:
        ``wd_rms_<pos>_m_s2`` ...); empty for the quarter model.
    stability : tuple of dict
        Per speed, the linearised vehicle's least damped mode (speed, mode, frequency,
        damping ratio): a speed above the critical speed is reported here.
    """

    laws: tuple[str, ...]
    labels: tuple[str, ...]
    speed_kmh: np.ndarray
    metrics: dict[str, np.ndarray] = field(repr=False)
    cc_y_m_s2: np.ndarray = field(repr=False)
    window_start_s: np.ndarray = field(repr=False)
    track: TrackIrregularity = field(repr=False)
    params: ParameterSet = field(repr=False)
    selector_frequencies: dict = field(repr=False)
    settings: dict = field(repr=False)
    provenance: dict = field(repr=False)
    position_columns: tuple[str, ...] = ()
    stability: tuple[dict, ...] = field(default=(), repr=False)

    def unstable_speeds(self) -> list[dict]:
        """The :attr:`stability` records of the speeds above the critical speed."""
        return [s for s in self.stability if not s["stable"]]

    def metric(self, name: str) -> np.ndarray:
        """A metric array (n_laws, n_speeds) by its column name."""
        if name not in self.metrics:
            from ..errors import did_you_mean

            raise did_you_mean(name, list(self.metrics), what="ride metric")
        return self.metrics[name]

    def index(self, law: str) -> int:
        """Row of ``law`` (name or label)."""
        for i, (name, label) in enumerate(zip(self.laws, self.labels)):
            if law in (name, label):
                return i
        from ..errors import did_you_mean

        raise did_you_mean(law, self.laws, what="law in this result")

    def records(self, *, extras: bool = True) -> list[dict]:
        """One dict per (law, speed), law-major, in the CSV column order: the
        :data:`RIDE_COLUMNS`, the model's per-position columns, then the extras."""
        cols = RIDE_COLUMNS[2:] + self.position_columns + (RIDE_EXTRA_COLUMNS if extras else ())
        rows = []
        for i, law in enumerate(self.laws):
            for j, v in enumerate(self.speed_kmh):
                row = {"law": law, "speed_kmh": float(v)}
                row.update({c: float(self.metrics[c][i, j]) for c in cols})
                rows.append(row)
        return rows

    def to_csv_text(self, *, extras: bool = True) -> str:
        """CSV: ``law, speed_kmh, rms_acceleration_m_s2, wd_rms_m_s2, sperling_wz,
        en12299_lateral``, the per-position columns (if the model has floor outputs), then
        the extras; 10 significant digits."""
        rows = self.records(extras=extras)
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(v) for k, v in row.items()})
        return buf.getvalue()

    def to_json_text(self) -> str:
        """JSON with settings, track, selector frequencies, column meanings, provenance,
        parameters, rows and the Cc_y series."""
        doc = {
            "settings": self.settings,
            "selector_frequencies": selector_records_dict(self.selector_frequencies),
            "columns": {c: _describe_column(c) for c in
                        RIDE_COLUMNS + self.position_columns + RIDE_EXTRA_COLUMNS
                        if c != "law"},
            "provenance": self.provenance,
            "parameters": self.params.to_dict(),
            "rows": self.records(),
            **({"stability": list(self.stability)}
               if self.position_columns or self.unstable_speeds() else {}),
            "cc_y_m_s2": {"window_start_s": self.window_start_s.tolist(),
                          "values": {law: self.cc_y_m_s2[i].tolist()
                                     for i, law in enumerate(self.laws)}},
        }
        return json.dumps(doc, indent=1, default=json_default, allow_nan=True)

    def save(self, path) -> None:
        """Write ``.csv`` or ``.json`` atomically (temporary file, then rename)."""
        from .._io import write_table

        write_table(path, csv_text=self.to_csv_text, json_text=self.to_json_text)

    def winners(self, metric: str, *, baseline: str | None = "passive") -> list[dict]:
        """Per speed: the law with the lowest ``metric``, the runner-up and the margins.

        Returns one dict per speed with ``speed_kmh, best, value, runner_up,
        runner_up_value, margin_pct`` (how much lower the best is than the runner-up, in %
        of the runner-up) and, if ``baseline`` is in the result, ``baseline_value`` and
        ``vs_baseline_pct`` (reduction from the baseline, in % of it).
        """
        m = self.metric(metric)
        base = None
        if baseline is not None and baseline in self.laws:
            base = self.index(baseline)
        out = []
        for j, v in enumerate(self.speed_kmh):
            order = np.argsort(m[:, j], kind="stable")
            best = int(order[0])
            row = {"speed_kmh": float(v), "metric": metric, "best": self.laws[best],
                   "value": float(m[best, j])}
            if order.size > 1:
                second = int(order[1])
                row.update(runner_up=self.laws[second], runner_up_value=float(m[second, j]),
                           margin_pct=float(100.0 * (1.0 - m[best, j] / m[second, j])))
            if base is not None:
                row.update(baseline=baseline, baseline_value=float(m[base, j]),
                           vs_baseline_pct=float(100.0 * (1.0 - m[best, j] / m[base, j])))
            out.append(row)
        return out

    def format_table(self, *, columns: Sequence[str] = RIDE_COLUMNS[2:]) -> str:
        """Markdown table, one row per (law, speed), like the CSV."""
        head = ["law", "speed_kmh", *columns]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for i, law in enumerate(self.laws):
            for j, v in enumerate(self.speed_kmh):
                vals = [f"{self.metrics[c][i, j]:.4g}" for c in columns]
                lines.append(f"| {law} | {v:g} | " + " | ".join(vals) + " |")
        return "\n".join(lines)
