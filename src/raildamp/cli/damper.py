"""``raildamp damper``: a damper model under prescribed motion (its force loops)."""

from __future__ import annotations

import argparse
import sys

from ..errors import ConfigError, ParameterError
from ._common import number, positive_int, positive_number

HELP = "characterise a damper model under prescribed sinusoidal motion (force loops)"
DESCRIPTION = """\
Drive one damper with x = X·sin(2πft) from rest (every internal state and the command
filter at 0) by RK4 of its own states (bouc-wen: by its own sub-steps, as in a
simulation), and write its force: CSV time_s, displacement_m,
velocity_m_s, force_n to --out (or stdout). Prints the last cycle's peak force, dissipated
energy and equivalent coefficient. bingham and bouc-wen take a voltage (--voltage-v, applied
directly) or a coefficient (--coefficient-n-s-m, turned into a voltage by --inverse);
ideal and lag take a coefficient. --plot draws the force–displacement and force–velocity
loops for several commands. The damper's parameters come from [damper] of --params.

example: raildamp damper --model bouc-wen --amplitude-m 0.01 --frequency-hz 2.5 \\
             --voltage-v 1.0 --cycles 4 --out loop.csv --plot
"""

#: The most cycles and CSV rows one run writes (a loop settles within a few cycles).
MAX_CYCLES = 200

#: The commands of ``--plot``: fractions of ``v_max`` (voltage-driven) or of ``[cmin, cmax]``.
_PLOT_FRACTIONS = (0.0, 0.25, 0.5, 1.0)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("damper", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", default=None, metavar="NAME",
                   help="ideal, lag, bingham or bouc-wen (default: [damper] model of --params, "
                        "else bouc-wen)")
    p.add_argument("--params", metavar="FILE.toml",
                   help="parameter set; its [damper] table gives the damper's parameters")
    motion = p.add_argument_group("motion")
    motion.add_argument("--amplitude-m", type=positive_number, default=0.01,
                        help="displacement amplitude X [m] (default 0.01)")
    motion.add_argument("--frequency-hz", type=positive_number, default=2.5,
                        help="frequency f [Hz] (default 2.5)")
    motion.add_argument("--cycles", type=positive_int, default=4,
                        help="whole cycles from rest (default 4)")
    motion.add_argument("--steps-per-cycle", type=positive_int, default=None,
                        help="steps per cycle (default: >= 2000, more if the damper's states "
                             "are RK4 states and its rate needs them)")
    cmd = p.add_argument_group("command (one of)")
    cmd.add_argument("--voltage-v", type=number, default=None,
                     help="command voltage [V] of bingham or bouc-wen, in [0, v_max]")
    cmd.add_argument("--coefficient-n-s-m", type=number, default=None,
                     help="the law's coefficient [N·s/m] (default cmin for ideal and lag)")
    cmd.add_argument("--inverse", default=None, metavar="NAME",
                     help="bingham, bouc-wen with --coefficient-n-s-m: continuous (default) "
                          "or clipped")
    cmd.add_argument("--damper-tau-s", type=number, default=None, metavar="S",
                     help="time constant of lag's coefficient or bingham's command [s]")
    p.add_argument("--out", metavar="FILE.csv", help="write the loop here instead of stdout")
    p.add_argument("--plot", nargs="?", const="", default=None, metavar="FILE",
                   help="loops for several commands (.png, .pdf or .svg; default: --out "
                        "with .png)")
    p.set_defaults(run=run)


def _damper(args, params):
    """The damper (built from --params' [damper] and the options) and the command."""
    from ..dampers.commanded import CommandedDamper
    from ..parameters.sets import DamperModelSpec
    from ._common import apply_damper_options

    spec = params.damper_model
    if args.model is not None or spec.is_default:
        name = args.model or "bouc-wen"
        from ..dampers import get_damper

        name = get_damper(name).name
        options = dict(spec.options) if name == spec.model else {}
        params = params.replace(damper_model=DamperModelSpec(name, options))
    ns = argparse.Namespace(damper=None, damper_tau_s=args.damper_tau_s, inverse=args.inverse)
    params = apply_damper_options(params, ns)
    damper = params.damper_model.build()
    voltage, coefficient = args.voltage_v, args.coefficient_n_s_m
    if voltage is not None and coefficient is not None:
        raise ConfigError("give --voltage-v or --coefficient-n-s-m, not both")
    if isinstance(damper, CommandedDamper):
        if voltage is None and coefficient is None:
            raise ConfigError(f"the {damper.name} damper needs --voltage-v or "
                              f"--coefficient-n-s-m")
        if voltage is not None:
            if args.inverse is not None:
                raise ConfigError("--inverse applies to --coefficient-n-s-m, not to a voltage")
            if not 0.0 <= voltage <= damper.v_max:
                raise ParameterError(f"--voltage-v must lie in [0, {damper.v_max:g}] V "
                                     f"(v_max), got {voltage:g}")
            damper = type(damper)(**{**damper.options(), "inverse": "none"})
            return damper, voltage, "V", params
    elif voltage is not None:
        raise ConfigError(f"the {damper.name} damper takes a coefficient "
                          f"(--coefficient-n-s-m), not a voltage")
    if coefficient is None:
        coefficient = params.damper.cmin
    if coefficient < 0:
        raise ParameterError(f"--coefficient-n-s-m must be >= 0, got {coefficient:g}")
    return damper, coefficient, "N·s/m", params


def _loop_csv(loop) -> str:
    import io

    import numpy as np

    buf = io.StringIO()
    buf.write("time_s,displacement_m,velocity_m_s,force_n\n")
    data = np.column_stack([loop.time_s, loop.displacement_m, loop.velocity_m_s, loop.force_n])
    np.savetxt(buf, data, delimiter=",", fmt="%.10g")
    return buf.getvalue()


def _plot(damper, unit, params, kw, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..dampers import characterise
    from .track import figure_bytes

    if unit == "V":
        commands = [f * damper.v_max for f in _PLOT_FRACTIONS]
    else:
        lo, hi = params.damper.cmin, params.damper.cmax
        commands = [lo + f * (hi - lo) for f in _PLOT_FRACTIONS]
    fig, (ax_x, ax_v) = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    for c in commands:
        loop = characterise(damper, command=c, params=params, **kw)
        last = slice(len(loop.time_s) - 1 - loop.steps_per_cycle, None)
        label = f"{c:.3g} {unit}"
        ax_x.plot(loop.displacement_m[last] * 1e3, loop.force_n[last] / 1e3, label=label)
        ax_v.plot(loop.velocity_m_s[last], loop.force_n[last] / 1e3, label=label)
    ax_x.set_xlabel("displacement [mm]")
    ax_v.set_xlabel("velocity [m/s]")
    for ax in (ax_x, ax_v):
        ax.set_ylabel("force [kN]")
        ax.grid(True, alpha=0.3)
    ax_v.legend(title="command")
    fig.suptitle(f"{damper.name} damper, x = {kw['amplitude_m'] * 1e3:g} mm · sin(2π·"
                 f"{kw['frequency_hz']:g} Hz·t), cycle {kw['cycles']}")
    data = figure_bytes(fig, path)
    plt.close(fig)
    return data


def run(args: argparse.Namespace) -> int:
    from .._io import atomic_write_bytes, atomic_write_text
    from ..dampers import characterise
    from ..dampers.characterise import MAX_LOOP_ROWS
    from ..parameters import ParameterSet, load_parameters
    from .track import plot_path, require_matplotlib

    from ._common import check_output

    check_output(args.out, suffixes=(".csv",))
    plot = plot_path(args.plot, args.out)
    check_output(plot, suffixes=(".png", ".pdf", ".svg"), option="--plot")
    steps = (args.steps_per_cycle or 0) * args.cycles
    if args.cycles > MAX_CYCLES:
        raise ConfigError(f"--cycles must be at most {MAX_CYCLES} (a loop settles within a "
                          f"few cycles), got {args.cycles}")
    if steps > MAX_LOOP_ROWS:
        raise ConfigError(f"--cycles × --steps-per-cycle = {steps} rows; at most "
                          f"{MAX_LOOP_ROWS:.0e}")
    if plot:
        require_matplotlib()
    params = load_parameters(args.params) if args.params else ParameterSet()
    damper, command, unit, params = _damper(args, params)
    kw = dict(amplitude_m=args.amplitude_m, frequency_hz=args.frequency_hz, cycles=args.cycles,
              steps_per_cycle=args.steps_per_cycle)
    loop = characterise(damper, command=command, params=params, **kw)
    figure = _plot(damper, unit, params, kw, plot) if plot else None
    text = _loop_csv(loop)
    if args.out:
        atomic_write_text(args.out, text)
    else:
        sys.stdout.write(text)
    if figure is not None:
        atomic_write_bytes(plot, figure)
    stream = sys.stdout if args.out else sys.stderr
    print(f"{damper.name} damper at {command:g} {unit}, x = {args.amplitude_m:g} m · sin(2π·"
          f"{args.frequency_hz:g} Hz·t), cycle {args.cycles} of {args.cycles}: peak force "
          f"{loop.last_cycle_peak_force_n:.6g} N, dissipated energy "
          f"{loop.last_cycle_energy_j:.6g} J, equivalent coefficient "
          f"{loop.equivalent_coefficient():.6g} N·s/m (dt = {loop.dt_s:.3g} s, "
          f"{loop.steps_per_cycle} steps per cycle)" + (f"; plot: {plot}" if plot else ""),
          file=stream)
    return 0
