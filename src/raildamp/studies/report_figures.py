"""The reproduction report's figures: the paper's Figs. 2–9, the damping coefficient at
14.6 Hz and the sensitivity figure drawn from a
:class:`~raildamp.studies.reproduce.Reproduction` (:data:`FIGURES`), each figure's data
gathered as the long-format rows of ``results.csv`` (:data:`RESULT_COLUMNS`), and the
helpers that read the reproduction's variants and damper histories.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .reproduce import Reproduction, StudyRun

__all__ = ["GROUPS", "RESULT_COLUMNS", "FIGURES"]

GROUPS = {"sh": ("passive", "sh", "new-sh"), "dv": ("passive", "dv", "new-dv"),
          "mixed": ("passive", "sh-dv", "new-sh-dv")}


@dataclass
class _FigureData:
    """Rows of ``results.csv`` for one figure."""

    rows: list[tuple] = field(default_factory=list)

    def series(self, figure: str, panel: str, series: str, law: str, x_name: str, x_unit: str,
               x, y_name: str, y_unit: str, y) -> None:
        for xv, yv in zip(np.asarray(x, float), np.asarray(y, float)):
            self.rows.append((figure, panel, series, law, x_name, x_unit, xv, y_name, y_unit, yv))


RESULT_COLUMNS = ("figure", "panel", "series", "law", "x_name", "x_unit", "x", "y_name",
                  "y_unit", "y")


def _csv_text(rows: list[tuple]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(RESULT_COLUMNS)
    for r in rows:
        w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])
    return buf.getvalue()


#: (id, file stem, short title) of every figure, in report order.
FIGURES = (
    ("fig2", "fig2_regions_new_sh", "Fig. 2: speed regions and α of new SH"),
    ("fig3", "fig3_transmissibility_sh", "Fig. 3: transmissibility, passive / SH / new SH"),
    ("fig4", "fig4_rms_sh", "Fig. 4: RMS response, passive / SH / new SH"),
    ("fig5", "fig5_regions_new_dv", "Fig. 5: speed regions and β of new DV"),
    ("fig6", "fig6_transmissibility_dv", "Fig. 6: transmissibility, passive / DV / new DV"),
    ("fig7", "fig7_rms_dv", "Fig. 7: RMS response, passive / DV / new DV"),
    ("fig8", "fig8_transmissibility_mixed",
     "Fig. 8: transmissibility, passive / mixed SH–DV / new mixed SH–DV"),
    ("fig9", "fig9_rms_mixed", "Fig. 9: RMS response, passive / mixed SH–DV / new mixed SH–DV"),
    ("damping", "damping_coefficient_14_6hz",
     "Damping coefficient at 14.6 Hz, SH vs new SH"),
    ("sensitivity", "sensitivity", "Sensitivity: evaluation mode and the literal Eq. 2"),
)


def _make_figures(repro: Reproduction, *, log_frequency: bool, data: _FigureData):
    """Yield ``(fig_id, stem, fig)`` and record each figure's data."""
    from ..plotting import paper_figures as pf

    main = repro.main
    c = main.curves
    f = c.frequency_hz
    p = main.params
    marks = {"sh": (14.6,), "dv": (1.5, 6.6, 14.6), "mixed": (14.6,)}

    def regions(fig_id, symbol, law, thresholds, gains, tsym):
        v = c.rms_velocity_m_s["passive"]
        data.series(fig_id, "a", "passive", "passive", "frequency_hz", "Hz", f,
                    "rms_velocity_m_s", "m/s", v)
        edges = [0.0, *thresholds]
        data.series(fig_id, "b", f"{symbol} from this speed up", law, "carbody_speed_m_s",
                    "m/s", edges, symbol, "-", gains)
        return pf.regions_figure(f, v, thresholds, gains, symbol=symbol, law=law,
                                 threshold_symbol=tsym, log_frequency=log_frequency)[0]

    def trans(fig_id, group, title):
        laws = GROUPS[group]
        for law in laws:
            data.series(fig_id, "a", law, law, "frequency_hz", "Hz", f, "transmissibility",
                        c.transmissibility_unit, c.transmissibility[law])
        return pf.transmissibility_figure(f, {l: c.transmissibility[l] for l in laws},
                                          title=title, log_frequency=log_frequency,
                                          marks=marks[group])[0]

    def rms(fig_id, group, title):
        laws = GROUPS[group]
        for panel, name, unit, table in (("a", "rms_displacement_m", "m", c.rms_displacement_m),
                                         ("b", "rms_velocity_m_s", "m/s", c.rms_velocity_m_s),
                                         ("c", "rms_acceleration_m_s2", "m/s²",
                                          c.rms_acceleration_m_s2)):
            for law in laws:
                data.series(fig_id, panel, law, law, "frequency_hz", "Hz", f, name, unit,
                            table[law])
        return pf.rms_figure(f, {l: c.rms_displacement_m[l] for l in laws},
                             {l: c.rms_velocity_m_s[l] for l in laws},
                             {l: c.rms_acceleration_m_s2[l] for l in laws}, title=title,
                             log_frequency=log_frequency, marks=marks[group])[0]

    ctl = p.control
    yield "fig2", regions("fig2", "α", "new-sh", ctl.alpha_thresholds_m_s, ctl.alpha, "T")
    yield "fig3", trans("fig3", "sh", "Transmissibility, SH group (cf. paper Fig. 3)")
    yield "fig4", rms("fig4", "sh", "RMS carbody response, SH group (cf. paper Fig. 4)")
    yield "fig5", regions("fig5", "β", "new-dv", ctl.beta_thresholds_m_s, ctl.beta, "L")
    yield "fig6", trans("fig6", "dv", "Transmissibility, DV group (cf. paper Fig. 6)")
    yield "fig7", rms("fig7", "dv", "RMS carbody response, DV group (cf. paper Fig. 7)")
    yield "fig8", trans("fig8", "mixed", "Transmissibility, mixed SH–DV group (cf. paper Fig. 8)")
    yield "fig9", rms("fig9", "mixed", "RMS carbody response, mixed SH–DV group (cf. paper Fig. 9)")

    hist = repro.history
    for law, h in hist.items():
        for panel, name, unit in (("a", "c_n_s_m", "N·s/m"), ("b", "vr_m_s", "m/s"),
                                  ("c", "stroke_m", "m"), ("d", "a1_m_s2", "m/s²")):
            data.series("damping", panel, law, law, "time_s", "s", h["time_s"], name, unit,
                        h[name])
    notes = {law: _history_note(repro, law) for law in hist}
    yield "damping", pf.damping_history_figure(
        hist, frequency_hz=repro.settings.history_frequency_hz, cmin=p.damper.cmin,
        cmax=p.damper.cmax, notes=notes)[0]

    sampled = _variant(repro, "sampled")
    literal = _variant(repro, "eq2-literal")
    panels = []
    series_a, series_b = [], []
    for run, style in ((main, "-"), (sampled, "--")):
        if run is None:
            continue
        for law in ("sh-dv", "new-sh-dv"):
            label = f"{pf.law_label(law)}, {run.label}"
            series_a.append((label, law, style, run.curves.transmissibility[law]))
            series_b.append((label, law, style, run.curves.rms_displacement_m[law]))
            data.series("sensitivity", "a", label, law, "frequency_hz", "Hz",
                        run.curves.frequency_hz, "transmissibility", "-",
                        run.curves.transmissibility[law])
            data.series("sensitivity", "b", label, law, "frequency_hz", "Hz",
                        run.curves.frequency_hz, "rms_displacement_m", "m",
                        run.curves.rms_displacement_m[law])
    panels.append({"ylabel": "transmissibility $H$ [-]", "series": series_a,
                   "title": "mixed laws: stage vs sampled evaluation"})
    panels.append({"ylabel": "RMS $y_1$ [mm]", "scale": 1e3, "series": series_b,
                   "title": "the same, RMS carbody displacement", "legend": False})
    if literal is not None:
        series_c = []
        for law in GROUPS["mixed"]:
            y = literal.curves.transmissibility[law]
            series_c.append((pf.law_label(law), law, "-", y))
            data.series("sensitivity", "c", pf.law_label(law), law, "frequency_hz", "Hz", f,
                        "transmissibility_displacement_per_s2", "s⁻²", y)
        panels.append({"ylabel": "$H$, literal Eq. 2 [s⁻²]", "series": series_c,
                       "title": "literal Eq. 2: √(∫ÿ1²/∫yw²), default reading otherwise",
                       "legend_loc": "lower center"})  # clear of the 14.6 Hz mark
    yield "sensitivity", pf.sensitivity_figure(
        f, panels, title="Sensitivity of the mixed laws to the reading",
        log_frequency=log_frequency)[0]


def _variant(repro: Reproduction, name: str) -> StudyRun | None:
    for v in repro.variants:
        if v.name == name:
            return v
    return None


def _region_shares(speed: np.ndarray, thresholds: Sequence[float]) -> np.ndarray:
    idx = np.searchsorted(np.asarray(thresholds), np.abs(speed), side="left")
    return np.bincount(idx, minlength=len(thresholds) + 1) / max(speed.size, 1)


def _history_stats(repro: Reproduction, law: str) -> dict[str, float]:
    h = repro.history[law]
    cmin = repro.params.damper.cmin
    def rms(x):
        return float(np.sqrt(np.mean(np.asarray(x) ** 2)))

    return {"mean_c": float(np.mean(h["c_n_s_m"])),
            "at_cmin": float(np.mean(np.isclose(h["c_n_s_m"], cmin, rtol=1e-9, atol=1e-6))),
            "rms_a1": rms(h["a1_m_s2"]), "rms_force": rms(h["force_n"]),
            "rms_vr": rms(h["vr_m_s"]), "rms_stroke": rms(h["stroke_m"]),
            "rms_spring": rms(h["spring_force_n"])}


def _history_note(repro: Reproduction, law: str) -> str:
    s = _history_stats(repro, law)
    return (f"mean c {s['mean_c'] / 1e3:.1f} kN·s/m, at cmin {100 * s['at_cmin']:.0f} % of the "
            f"time, RMS ÿ1 {s['rms_a1']:.2f} m/s² over the window")
