"""``raildamp export-fmu``: one law as an FMI 2.0 co-simulation FMU."""

from __future__ import annotations

import argparse

from ._common import add_parameter_options, check_output, positive_number, resolve_parameters

HELP = "export a control law as an FMI 2.0 co-simulation FMU (C99, built with $CC)"
DESCRIPTION = HELP + """.

The FMU's inputs are the measured signals (relative_displacement [m], relative_velocity
[m/s], body_velocity [m/s], body_acceleration [m/s2]), its output the damping coefficient
[N.s/m], its parameters the law's own (with units) and sample_period [s]. It holds the
binary for this host (linux64) and the C sources (sources/) to build it elsewhere. A mixed
law without --fc/--fcn gets its selector frequency by raildamp's one policy (the crossover
of its component laws, cached for the paper's parameters), stated on stderr. The compiler
is $CC (default cc). The C library has the built-in single-damper laws (`raildamp laws`); a
vector law such as modal-sh is refused. The folder of --out must exist."""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("export-fmu", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--law", required=True, metavar="NAME", help="law name (see `raildamp laws`)")
    p.add_argument("--period-s", type=positive_number, default=1e-3,
                   help="controller sample period [s] (default 0.001)")
    p.add_argument("--out", required=True, metavar="FILE.fmu", help="FMU to write")
    add_parameter_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import sys

    from ..export import c_library_law, export_fmu
    from ..studies.selector import describe_selectors, resolve_selector_frequencies

    law = c_library_law(args.law)  # before any work: a law the C library lacks is refused
    check_output(args.out, suffixes=(".fmu",))
    params, records = resolve_selector_frequencies([law], resolve_parameters(args))
    out = export_fmu(law, params, args.out, period_s=args.period_s)
    for line in describe_selectors(records):
        print(line, file=sys.stderr)
    print(f"wrote {out} (law {law.name}, sample period {args.period_s:g} s)")
    return 0
