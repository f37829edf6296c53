"""``raildamp stability``: the linearised vehicle's modes against speed (hunting)."""

from __future__ import annotations

import argparse

from ._common import (add_model_options, add_parameter_options, check_output, resolve_model,
                      resolve_parameters)

HELP = "modes and linear critical speed of a speed-dependent model over a speed range"
DESCRIPTION = """\
Linear stability of the vehicle speed by speed: at each speed the model (full-lateral or
wheelset: wheel-rail creep goes as 1/V) is linearised with every semi-active damper at one
coefficient (--damping cmin, passive = the passive law's cs, or cmax), and the eigenvalues
give one row per speed and mode: speed_kmh, mode (the dominant coordinate, by
mass-weighted amplitude), frequency_hz (0 for a real eigenvalue), damping_ratio. Prints
the linear critical speed, where the least damped mode's damping ratio crosses zero
(interpolated), or says there is none in the range; and which damper linearisation was
used. --out writes the rows (.csv or .json), --plot a root-locus style figure (damping
ratio and frequency against speed). See docs/full-lateral.md.

example: raildamp stability --model full-lateral --speed-kmh 50:600:10 --out s.csv --plot s.png
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("stability", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--speed-kmh", required=True, metavar="START:STOP:STEP",
                   help="speeds [km/h]: START:STOP:STEP (STOP included) or V1,V2,...")
    p.add_argument("--damping", default=None, metavar="SETTING",
                   help="the dampers' coefficient in the linear vehicle: cmin, passive "
                        "(default) or cmax")
    p.add_argument("--law", default=None, metavar="LAW",
                   help="the law whose dampers are linearised: passive (at its cs) or a "
                        "semi-active law (at --damping, default cmin: its off state)")
    add_model_options(p, default="full-lateral")
    add_parameter_options(p)
    p.add_argument("--out", metavar="FILE", help="write the rows to .csv or .json")
    p.add_argument("--plot", metavar="FILE.png", help="write the root-locus style figure "
                   "(.png, .svg or .pdf)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import json

    from .._csv import csv_text
    from .._io import atomic_path, json_default, write_table
    from ..control import get_law
    from ..errors import ConfigError
    from ..models import get_model
    from ..studies.stability import (DAMPING_SETTINGS, STABILITY_COLUMNS, parse_speed_range,
                                     stability_sweep, summary_line)

    out = check_output(args.out, suffixes=(".csv", ".json"))
    plot = check_output(args.plot, suffixes=(".png", ".svg", ".pdf"), option="--plot")
    speeds = parse_speed_range(args.speed_kmh)
    damping = args.damping
    if damping is not None and damping not in DAMPING_SETTINGS:
        from ..errors import did_you_mean

        raise did_you_mean(damping, DAMPING_SETTINGS, what="--damping setting")
    law_note = ""
    if args.law is not None:
        law = get_law(args.law)
        if law.name == "passive":
            if damping not in (None, "passive"):
                raise ConfigError(f"--law passive is linearised at its cs; --damping "
                                  f"{damping} contradicts it")
            damping = "passive"
        else:
            damping = damping or "cmin"
            law_note = (f" (law {law.name} is semi-active: its dampers enter the linear "
                        f"vehicle at a fixed coefficient, {damping})")
    damping = damping or "passive"
    params = resolve_parameters(args)
    model = get_model(resolve_model(args) if (args.model or args.model_file) else "full-lateral")
    result = stability_sweep(model, params, speeds, damping=damping)
    header = list(STABILITY_COLUMNS)
    columns = [result.speed_kmh, list(result.mode), result.frequency_hz, result.damping_ratio]
    if out:
        def json_text():
            return json.dumps({
                "model": model.name, "damping": damping,
                "coefficient_n_s_m": result.coefficient_n_s_m,
                "critical_speed_kmh": result.critical_speed_kmh,
                "critical_mode": result.critical_mode or None,
                "critical_frequency_hz": (None if result.critical_speed_kmh is None
                                          else result.critical_frequency_hz),
                "parameters": params.to_dict(),
                "rows": [dict(zip(header, r)) for r in zip(*columns)]},
                indent=1, default=json_default)

        write_table(out, csv_text=lambda: csv_text(header, columns), json_text=json_text)
    if plot:
        from ..plotting.stability import plot_stability

        fig, _ = plot_stability(result, title=f"{model.name}: modes against speed "
                                f"(dampers at {damping})")
        with atomic_path(plot) as tmp:
            fig.savefig(tmp, format=plot.rsplit(".", 1)[1].lower())
    print(summary_line(result, model.name) + law_note)
    if not out:
        print(f"{len(result.speed_kmh)} rows over {len(speeds)} speeds; --out FILE.csv "
              "writes them")
    return 0
