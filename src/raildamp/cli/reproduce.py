"""``raildamp reproduce``: the paper end to end, one command, an honest report."""

from __future__ import annotations

import argparse
import sys
import time

from ._common import add_parameter_options, check_output, progress_bar, resolve_parameters

HELP = "reproduce the paper end to end: sweeps, claims, sensitivity, figures, report"
DESCRIPTION = """\
Runs the paper's protocol (spec §3) for its seven laws on the paper's grid (0.1–20 Hz, 200
frequencies, 100 s each at 1 ms), computes fc (SH vs DV) and fcn (new SH vs new DV) from the
crossovers of the transmissibility curves, evaluates every claim of the paper against ours,
repeats the study under four other readings (sampled evaluation, the first half of every run
discarded, dt halved, the literal Eq. 2), and writes into DIR:

  report.html   one self-contained file (figures embedded), readable offline
  report.md     the same in markdown, with figures/ beside it
  claims.json   the claims: id, statement, paper, ours, unit, holds (+ difference, rule, ...)
  sensitivity.json, results.csv (every figure's data), sweeps/*.csv, provenance.json
  figures/      the paper's Figs. 2–9, the damping coefficient at 14.6 Hz, sensitivity (PNG, SVG)
  manifest.json written first as "status": "incomplete" (the previous run's files are
                removed then), last as "complete" with every file and its SHA-256

DIR is created if missing (its parent folder must exist).

--quick runs a coarse grid (58 frequencies) and 20 s runs for a look in seconds.

examples:
  raildamp reproduce
  raildamp reproduce --quick --out /tmp/look
  raildamp reproduce --params my_vehicle.toml --out reproduction-my-vehicle
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", metavar="DIR", default="reproduction",
                   help="output folder (default: reproduction/)")
    p.add_argument("--quick", action="store_true",
                   help="coarse grid and 20 s runs: a look in seconds, not the paper's protocol")
    p.add_argument("--log-frequency", action="store_true",
                   help="log frequency axes in the figures (default linear, as the paper)")
    add_parameter_options(p)
    p.set_defaults(run=run)


def _stage_printer(stream):
    bars: dict[str, object] = {}

    def progress(stage: str, done: int, total: int) -> None:
        bar = bars.get(stage)
        if bar is None:
            for other in bars.values():
                other.close()
            bars.clear()
            bar = bars[stage] = progress_bar(f"  {stage}")
        bar(done, total)

    def on_stage(stage: str, seconds: float) -> None:
        bar = bars.pop(stage, None)
        if bar is not None:
            bar.close()
        print(f"  {stage:<26} {seconds:6.1f} s", file=stream, flush=True)

    return progress, on_stage


def run(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    from pathlib import Path

    from ..studies.report import ours_text, paper_text, write_report
    from ..studies.reproduce import paper_settings, quick_settings, run_reproduction

    out = Path(check_output(args.out, folder=True))
    params = resolve_parameters(args)
    settings = quick_settings() if args.quick else paper_settings()
    n_runs = 1 + sum(v.needs_run for v in settings.variants)
    print(f"raildamp reproduce: {'quick look' if args.quick else 'full run'}, 7 laws × "
          f"{len(settings.frequency_hz)} frequencies × {settings.duration:g} s, "
          f"{n_runs} sweeps ({len(settings.variants)} sensitivity readings) → {out}/",
          file=sys.stderr, flush=True)
    progress, on_stage = _stage_printer(sys.stderr)
    # progress bars only on a terminal: reporting progress splits each batch into chunks
    repro = run_reproduction(params, settings, on_stage=on_stage,
                             progress=progress if sys.stderr.isatty() else None)
    write_report(repro, out, log_frequency=args.log_frequency, on_stage=on_stage)
    claims = repro.claims
    held = sum(c.holds for c in claims)
    width = max(len(c.statement) for c in claims)
    for c in claims:
        print(f"{c.id:<3} {c.statement:<{width}}  paper {paper_text(c):>16}  ours "
              f"{ours_text(c):>16}  {'holds' if c.holds else 'DOES NOT HOLD'}")
    fc, fcn = repro.params.control.fc_hz, repro.params.control.fcn_hz
    print(f"{held} of {len(claims)} claims hold (fc = {fc:.3f} Hz, fcn = {fcn:.3f} Hz); report: "
          f"{out / 'report.html'} ({time.perf_counter() - t0:.1f} s)")
    return 0
