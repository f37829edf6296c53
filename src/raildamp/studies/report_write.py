"""Writing a reproduction report into its folder (:func:`write_report`): the figures as
PNG and SVG, ``results.csv``, the sweeps' CSV, ``claims.json``, ``sensitivity.json``,
``provenance.json``, ``report.md`` and ``report.html``, every file through a temporary file
and a rename, in an :class:`~raildamp._io.OutputFolder` (:func:`report_folder`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .._io import OutputFolder, atomic_write_bytes, atomic_write_text
from ._document import to_html, to_markdown
from .report_document import _build_document
from .report_figures import FIGURES, _csv_text, _FigureData, _make_figures
from .reproduce import Reproduction

__all__ = ["report_folder", "write_report"]


def _write_bytes(path: Path, data: bytes) -> None:
    """Temporary file in the same folder, then a rename (:mod:`raildamp._io`)."""
    atomic_write_bytes(path, data)


def _write_text(path: Path, text: str) -> None:
    atomic_write_text(path, text)


def _json(obj: Any) -> str:
    def default(o):
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, np.generic):
            return o.item()
        if dataclasses.is_dataclass(o):
            return dataclasses.asdict(o)
        return str(o)

    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {str(k): clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o

    return json.dumps(clean(json.loads(json.dumps(obj, default=default))), indent=1,
                      ensure_ascii=False) + "\n"


def report_folder(out_dir: str | os.PathLike, formats: Sequence[str], *,
                  command: str) -> OutputFolder:
    """The :class:`~raildamp._io.OutputFolder` a report is written into, after refusing
    figure formats other than png and svg and a file where the folder goes."""
    from ..errors import ConfigError

    bad = [f for f in formats if f not in ("png", "svg")]
    if bad:
        raise ConfigError(f"figure formats must be png or svg, got {bad}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {str(out)!r} exists and is not a folder")
    return OutputFolder(out, command=command)


def write_report(repro: Reproduction, out_dir: str | os.PathLike, *,
                 formats: Sequence[str] = ("png", "svg"), log_frequency: bool = False,
                 on_stage: Callable[[str, float], None] | None = None) -> list[Path]:
    """Write every output of ``repro`` into ``out_dir`` (created if needed).

    Parameters
    ----------
    formats : sequence of {"png", "svg"}
        Figure files to write (PNG is always rendered, for the HTML).
    log_frequency : bool
        Log frequency axes (default linear, as the paper).
    on_stage : callable, optional
        ``on_stage(stage, seconds)`` after each stage.

    Returns
    -------
    list of Path
        The files written, in writing order (``report.html`` last; then ``manifest.json``,
        see :class:`raildamp._io.OutputFolder`: a folder whose manifest says
        ``"incomplete"`` holds a run that did not finish).
    """
    with report_folder(out_dir, formats, command="reproduce") as folder:
        return _write_report(repro, folder, formats=formats, log_frequency=log_frequency,
                             on_stage=on_stage)


def _write_report(repro, folder, *, formats, log_frequency, on_stage) -> list[Path]:
    out = folder.root
    timings = {k: v for k, v in repro.timings.items()}
    written: list[Path] = []

    def put(rel: str, data: bytes | str) -> None:
        written.append(folder.write(rel, data))

    # figures
    t0 = time.perf_counter()
    from ..plotting import paper_figures as pf

    data = _FigureData()
    pngs: dict[str, bytes] = {}
    fig_paths: dict[str, str] = {}
    stems = {fid: stem for fid, stem, _ in FIGURES}
    for fig_id, fig in _make_figures(repro, log_frequency=log_frequency, data=data):
        stem = stems[fig_id]
        pngs[fig_id] = pf.figure_bytes(fig, "png")
        fig_paths[fig_id] = f"figures/{stem}.png"
        if "png" in formats:
            put(f"figures/{stem}.png", pngs[fig_id])
        if "svg" in formats:
            put(f"figures/{stem}.svg", pf.figure_bytes(fig, "svg"))
    timings["figures"] = time.perf_counter() - t0
    if on_stage:
        on_stage("figures", timings["figures"])

    # data files
    t0 = time.perf_counter()
    put("results.csv", _csv_text(data.rows))
    for run in (repro.main, *repro.variants):
        if not run.settings["reuses_main_runs"]:
            put(f"sweeps/{run.name}.csv", run.sweep.result.to_csv_text())
    put("claims.json", _json(repro.claims_records()))
    put("sensitivity.json", _json([
        {"run": r.name, "label": r.label, "description": r.description, "settings": r.settings,
         "fc_hz": r.params.control.fc_hz, "fcn_hz": r.params.control.fcn_hz,
         "claims": [c.to_dict() for c in r.claims]} for r in (repro.main, *repro.variants)]))
    timings["data files"] = time.perf_counter() - t0

    names = [str(p.relative_to(out)) for p in written]
    names += ["provenance.json", "report.md", "report.html"]
    total = repro.timings.get("study total", 0.0) + timings["figures"] + timings["data files"]
    timings["total (study + report)"] = total
    prov = dict(repro.provenance)
    prov["report"] = {"formats": list(formats), "log_frequency": log_frequency,
                      "files": names, "timings_s": timings}
    put("provenance.json", _json(prov))
    doc = _build_document(repro, pngs, fig_paths, names, timings)
    doc.p(f"Closing note: this report took {total:.1f} s to produce (study "
          f"{repro.timings.get('study total', 0.0):.1f} s, figures {timings['figures']:.1f} s) "
          f"in {repro.settings.mode} mode.", "note")
    put("report.md", to_markdown(doc))
    put("report.html", to_html(doc, "raildamp: reproduction of Shiao & Huynh (2024)"))
    return written  # manifest.json (status complete) follows, written by OutputFolder
