"""``raildamp sweep``: transmissibility and RMS response over frequency."""

from __future__ import annotations

import argparse
import sys
import time

from ..errors import ParameterError
from ._common import (add_damper_options, add_frequency_options, add_law_option,
                      add_model_options, add_parameter_options, add_simulation_options,
                      frequencies, plural, positive_number, progress_bar, resolve_parameters,
                      simulation_kwargs)

HELP = "frequency sweep (stepped sine) of one or more laws"
DESCRIPTION = """\
Stepped-sine sweep: one run per frequency with yw = A·sin(2πft) from rest, metrics over the
run (the protocol of Shiao & Huynh 2024, Sec. 3; see docs/readings.md). Without --law, the
seven paper laws. Prints CSV (law, frequency_hz, rms_displacement_m, rms_velocity_m_s,
rms_acceleration_m_s2, transmissibility, then extras) to stdout, or writes --out FILE
(.csv or .json); every column is in docs/outputs.md. Mixed laws without --fc/--fcn get
them from the crossover of their component laws' transmissibility on the paper's protocol
(0.1-20 Hz, 200 frequencies, 100 s, dt 1 ms, stage) on the --model, whatever this sweep's
grid and settings (cached for the paper's parameters on quarter-lateral), as in every
command (docs/conventions.md). stderr and the .json say which fc and fcn were used and
where they came from.

example: raildamp sweep --law all --fmin 0.1 --fmax 20 --count 200 --out paper.csv
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("sweep", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    add_law_option(p, help_suffix=" (default: all, the seven paper laws)")
    add_frequency_options(p)
    p.add_argument("--amplitude", type=positive_number, default=0.005,
                   help="input amplitude [m] (default 0.005)")
    add_simulation_options(p)
    add_model_options(p)
    add_damper_options(p)
    add_parameter_options(p)
    p.add_argument("--out", metavar="FILE", help="write .csv or .json instead of stdout")
    p.set_defaults(run=run)


def expand_laws(names) -> list[str]:
    from ..control import PAPER_LAWS, get_law

    out: list[str] = []
    for name in names or ["all"]:
        for part in name.split(","):
            part = part.strip().lower()
            items = PAPER_LAWS if part == "all" else (get_law(part).name,)
            out.extend(i for i in items if i not in out)
    return out


def run(args: argparse.Namespace) -> int:
    from ..studies import run_sweep
    from ..studies.selector import describe_selectors

    laws = expand_laws(args.law)
    freqs = frequencies(args)
    if args.out and not args.out.lower().endswith((".csv", ".json")):
        raise ParameterError(f"--out must end in .csv or .json, got {args.out!r}")
    params = resolve_parameters(args)
    sim = simulation_kwargs(args)
    t0 = time.perf_counter()
    with progress_bar("sweep") as bar:
        sweep = run_sweep(laws, freqs, params=params, amplitude=args.amplitude,
                          progress=bar.callback, **sim)
    for line in describe_selectors(sweep.selectors):
        print(line, file=sys.stderr)
    kernel_s = sweep.result.provenance.get("kernel_time_s", 0.0)
    print(f"{plural(len(laws), 'law')} × {plural(freqs.size, 'frequency', 'frequencies')} × "
          f"{args.duration:g} s on {sim.get('model', 'quarter-lateral')}: "
          f"{time.perf_counter() - t0:.2f} s (engine {kernel_s:.2f} s)", file=sys.stderr)
    if args.out:
        sweep.save(args.out)
    else:
        sys.stdout.write(sweep.result.to_csv_text())
    return 0
