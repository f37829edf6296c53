"""``raildamp tune``: optimise a law's free parameters (CMA-ES or differential evolution)."""

from __future__ import annotations

import argparse
import sys

from ..errors import ConfigError, ParameterError
from ._common import (add_damper_options, add_sensor_options, add_dask_options, add_force_option, add_frequency_options,
                      add_model_options, add_parameter_options, add_simulation_options,
                      check_output, frequencies, number, number_list, plural, positive_int,
                      positive_number, progress_bar, resolve_parameters, simulation_kwargs)

HELP = "optimise a law's parameters (α, β, thresholds, fc/fcn, csky) on an objective"
DESCRIPTION = """\
Optimise the free parameters of one law within bounds: csky, the new SH gains α and the
new DV gains β (monotone in carbody speed and >= 1 by construction), their region
thresholds (--tune-thresholds), the selector frequency fc/fcn of a mixed law, and the
others a law reads (cgnd, hybrid_weight, fsa). Each generation is one compiled batch
(or one chunk per worker with --dask). The paper default is evaluated first; a mixed
law's unset fc/fcn there is the crossover of its component laws on the paper's protocol,
as in every command (docs/conventions.md; on full-lateral at the comfort objective's
--speed-kmh), and stderr and summary.json say which.

Writes to --out DIR (created if missing; its parent folder must exist): history.csv (every
evaluation), summary.json (objective_default, objective_best, best parameters), best.toml
(for sweep --params), convergence.png, and checkpoint.npz (data only) after every
generation: running the same command again continues from it, even after kill -9; a
larger --budget extends a finished run. A run locks DIR (tune.lock): a second run on it
stops with the first one's PID. On Dask, a generation that returns nothing within
--dask-timeout is submitted once more, then the run stops (finished generations are kept).

objectives: mean-transmissibility, max-transmissibility (over the frequency grid),
rms-acceleration (carbody, over the grid; --weights per frequency), comfort (W_d-weighted
RMS carbody acceleration on seeded German low-interference track at --speed-kmh).

example: raildamp tune --law new-sh-dv --objective mean-transmissibility --budget 600 \\
             --fmin 0.5 --fmax 20 --count 40 --out tuned-new-sh-dv
"""


def _bound(text: str) -> tuple[str, float, float]:
    try:
        name, rest = text.split("=", 1)
        lo, hi = rest.split(":", 1)
        return name.strip(), number(lo), number(hi)
    except (ValueError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(f"expected NAME=LOW:HIGH, e.g. alpha=1:10, "
                                         f"got {text!r}") from None


def _names(text: str) -> tuple[str, ...]:
    parts = tuple(p.strip() for p in text.split(",") if p.strip())
    if not parts:
        raise argparse.ArgumentTypeError("expected comma-separated parameter names")
    return parts


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("tune", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--law", required=True, metavar="LAW", help="law to tune (see 'raildamp laws')")
    p.add_argument("--objective", default="mean-transmissibility", metavar="OBJ",
                   help="mean-transmissibility (default), max-transmissibility, "
                        "rms-acceleration or comfort")
    p.add_argument("--budget", type=positive_int, default=200,
                   help="evaluations after the default one, whole generations (default 200)")
    p.add_argument("--seed", type=int, default=0, help="optimiser seed (default 0)")
    p.add_argument("--optimizer", default="cma", help="cma (CMA-ES, default) or de "
                   "(scipy differential evolution)")
    p.add_argument("--popsize", type=positive_int, default=None,
                   help="evaluations per generation (default: CMA-ES 4+3·ln n, DE max(10, 2n))")
    p.add_argument("--sigma0", type=positive_number, default=0.25,
                   help="CMA-ES initial step, in the unit box (default 0.25)")
    space = p.add_argument_group("search space")
    space.add_argument("--vary", type=_names, default=None, metavar="NAMES",
                       help="tune only these fields, e.g. alpha,beta,fcn_hz (default: every "
                            "tunable field the law reads)")
    space.add_argument("--tune-thresholds", action="store_true",
                       help="also tune the velocity-region thresholds of α and β")
    space.add_argument("--bound", type=_bound, action="append", default=None,
                       metavar="NAME=LOW:HIGH",
                       help="bounds of a field in SI units (repeatable); defaults: csky "
                            "5e3:2e5, alpha 1:16, beta 1:4, thresholds 1e-4:0.5 m/s, "
                            "fc_hz/fcn_hz 0.5:10")
    grid = add_frequency_options(
        p, title="frequencies (transmissibility and acceleration objectives)", fmin=0.5, count=40)
    grid.add_argument("--amplitude", type=positive_number, default=0.005,
                      help="input amplitude [m] (default 0.005)")
    grid.add_argument("--weights", type=number_list, default=None, metavar="W1,W2,...",
                      help="rms-acceleration: one weight per frequency")
    track = p.add_argument_group("comfort objective (refused with another objective)")
    track.add_argument("--speed-kmh", type=positive_number, default=None,
                       help=f"vehicle speed [km/h] (default {COMFORT_DEFAULTS['speed_kmh']:g})")
    track.add_argument("--spectrum", default=None,
                       help=f"track spectrum (default {COMFORT_DEFAULTS['spectrum']})")
    track.add_argument("--track-seed", type=int, default=None,
                       help=f"seed of the track synthesis (default "
                            f"{COMFORT_DEFAULTS['track_seed']})")
    track.add_argument("--tracks", type=positive_int, default=None,
                       help=f"independent track sections averaged (default "
                            f"{COMFORT_DEFAULTS['tracks']})")
    add_simulation_options(p)
    add_model_options(p)
    add_damper_options(p)
    add_sensor_options(p, seed_option=True)
    add_parameter_options(p)
    opts = p.add_argument_group("run")
    opts.add_argument("--out", metavar="DIR", default=None,
                     help="output folder (default tune-LAW-OBJECTIVE)")
    opts.add_argument("--restart", action="store_true",
                     help="discard a checkpoint in --out instead of resuming it")
    add_dask_options(opts)
    opts.add_argument("--dask-timeout", type=positive_number, default=None, metavar="S",
                      help="longest wait for one generation on Dask [s] (default 600)")
    opts.add_argument("--no-plot", action="store_true", help="skip convergence.png")
    add_force_option(opts)
    p.set_defaults(run=run)


#: The comfort objective's options when not given (they belong to it alone).
COMFORT_DEFAULTS = {"speed_kmh": 200.0, "spectrum": "german-low", "track_seed": 0, "tracks": 8}


def _comfort_options(args: argparse.Namespace) -> None:
    """Fill the comfort objective's options, or refuse them with another objective (an
    option is never silently ignored)."""
    given = [k for k in COMFORT_DEFAULTS if getattr(args, k) is not None]
    if given and args.objective != "comfort":
        flags = ", ".join("--" + k.replace("_", "-") for k in given)
        raise ConfigError(f"{flags} appl{'ies' if len(given) == 1 else 'y'} to --objective "
                          f"comfort, not {args.objective}")
    for key, value in COMFORT_DEFAULTS.items():
        if getattr(args, key) is None:
            setattr(args, key, value)


def build_config(args: argparse.Namespace):
    """The :class:`~raildamp.studies.tune.TuneConfig` of parsed arguments (validated)."""
    from ..control import get_law
    from ..studies.objectives import make_objective, simulation_settings
    from ..studies.tune import TuneConfig, build_search_space

    law = get_law(args.law).name
    freqs = frequencies(args)
    for flag, seed in (("--seed", args.seed), ("--track-seed", args.track_seed)):
        if not 0 <= seed < 2 ** 32:
            raise ParameterError(f"{flag} must be a whole number from 0 to 2**32 - 1, "
                                 f"got {seed}")
    objective = make_objective(args.objective, frequency_hz=freqs, amplitude=args.amplitude,
                               weights=args.weights, speed_kmh=args.speed_kmh,
                               spectrum=args.spectrum, track_seed=args.track_seed,
                               tracks=args.tracks)
    bounds = {}
    for name, lo, hi in args.bound or ():
        if name in bounds:
            raise ConfigError(f"--bound {name} given twice")
        bounds[name] = (lo, hi)
    space = build_search_space(law, resolve_parameters(args), vary=args.vary,
                               tune_thresholds=args.tune_thresholds, bounds=bounds)
    sim = simulation_settings(**simulation_kwargs(args))
    return TuneConfig(space, objective, optimizer=args.optimizer, budget=args.budget,
                      seed=args.seed, popsize=args.popsize, sigma0=args.sigma0, simulation=sim)


def run(args: argparse.Namespace) -> int:
    from ..studies.distributed import DEFAULT_TIMEOUT_S, open_executor
    from ..studies.selector import describe_selectors
    from ..studies.tune import check_resumable, run_tune

    if args.dask and args.model_file:
        raise ConfigError("--model-file cannot be used with --dask (the workers would not "
                          "have the model); register the model in a package the workers import")
    _comfort_options(args)
    _check_size(args)
    config = build_config(args)
    config.check_step_size()
    out = args.out if args.out is not None else f"tune-{config.law}-{config.objective.name}"
    check_output(out, folder=True)
    if args.dask_timeout is not None and args.dask is None:
        raise ConfigError("--dask-timeout applies with --dask only")
    if not args.restart:
        check_resumable(config, out)  # a different configuration: one-line error, now
    # the executor first: a bad --dask address is one line, before anything else is said
    with open_executor(args.dask, workers=args.workers,
                       timeout_s=args.dask_timeout or DEFAULT_TIMEOUT_S) as executor, \
            progress_bar("tune", unit="eval") as bar:
        def banner() -> None:  # once the folder is locked: a busy folder is one line
            print(f"tune {config.law} on {config.objective.name}: "
                  f"{plural(config.space.dimension, 'variable')} "
                  f"({', '.join(v.name for v in config.space.variables)}), "
                  f"{config.optimizer} popsize {config.popsize}, budget {config.budget}, "
                  f"seed {config.seed} -> {out}", file=sys.stderr)

        result = run_tune(config, out, executor=executor, restart=args.restart,
                          progress=lambda done, total, best: bar(done, total, best=best),
                          plot=not args.no_plot, on_start=banner)
    if result.resumed:
        print(f"resumed from {out}/checkpoint.npz", file=sys.stderr)
    for line in describe_selectors(result.selector_frequencies):
        print(f"default {line}", file=sys.stderr)
    print(f"{plural(result.evaluations, 'evaluation')} in "
          f"{plural(result.generations, 'generation')} "
          f"({result.stopped}), {result.wall_time_s:.1f} s in {out}", file=sys.stderr)
    unit = config.objective.unit
    if not result.default_in_bounds:
        print("the default lies outside the bounds: it is the reference, not a candidate",
              file=sys.stderr)
    print(f"objective_default = {result.objective_default:.6g} {unit}\n"
          f"objective_best    = {result.objective_best:.6g} {unit} "
          f"({result.improvement_percent:+.2f} % better)")
    for name, value in config.space.values(result.best_params).items():
        text = (", ".join(f"{v:.5g}" for v in value) if isinstance(value, list)
                else f"{value:.6g}")
        print(f"  {name} = {text}")
    return 0


def _check_size(args) -> None:
    """Refuse a budget or population that cannot fit (history in memory, steps to run)."""
    from ..simulate.limits import check_size, sweep_bytes

    n_freqs = len(args.freqs) if args.freqs is not None else args.count
    per_eval = args.tracks if args.objective == "comfort" else n_freqs
    pop = args.popsize or 1
    steps = round(args.duration / args.dt)
    check_size(f"--budget {args.budget} evaluations ({pop if args.popsize else 'default'} per "
               f"generation) × {per_eval} scenarios × {args.duration:g} s",
               memory_bytes=args.budget * 1000.0 + sweep_bytes(pop * per_eval),
               scenario_steps=float(args.budget) * per_eval * steps,
               hint="use a smaller --budget or --popsize", force=args.force)
