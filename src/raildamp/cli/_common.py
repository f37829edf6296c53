"""Shared pieces of the subcommands: number parsing, parameter options, progress, output."""

from __future__ import annotations

import argparse

from ..errors import ConfigError, ParameterError
from ..parameters import ParameterSet, load_parameters
from ._progress import progress_bar

__all__ = ["plural", "number", "positive_number", "number_list", "positive_int",
           "add_parameter_options", "add_frequency_options", "frequencies", "add_law_option",
           "add_dask_options", "resolve_parameters", "progress_bar", "add_simulation_options",
           "simulation_kwargs", "add_model_options", "resolve_model", "check_output",
           "add_force_option", "add_damper_options", "apply_damper_options",
           "add_sensor_options", "apply_sensor_options", "stage_printer"]


def plural(count: int, word: str, many: str | None = None) -> str:
    """``"1 speed"``, ``"3 speeds"`` (``many`` for irregular plurals, e.g. ``"frequencies"``)."""
    return f"{count} {word if count == 1 else (many or word + 's')}"


def number(text: str) -> float:
    """argparse type: a finite float, with a clear message for text."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_number(text: str) -> float:
    value = number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    return value


def number_list(text: str) -> tuple[float, ...]:
    """argparse type: comma-separated numbers, e.g. ``1,3,6,8``."""
    parts = [p.strip() for p in text.split(",")]
    if not parts or any(p == "" for p in parts):
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
    return tuple(number(p) for p in parts)


_LAW_OPTIONS = (
    # (flag, field, type, help)
    ("--alpha", "alpha", number_list, "new SH contribution coefficients, one per region (default 1,3,6,8)"),
    ("--alpha-thresholds", "alpha_thresholds_m_s", number_list,
     "new SH carbody-speed thresholds [m/s] (default 0.0075,0.025,0.1)"),
    ("--beta", "beta", number_list, "new DV coefficients, one per region (default 1,1.25,1.5,1.75,2)"),
    ("--beta-thresholds", "beta_thresholds_m_s", number_list,
     "new DV carbody-speed thresholds [m/s] (default 0.0075,0.025,0.05,0.1)"),
    ("--fc", "fc_hz", positive_number,
     "SH–DV selector frequency [Hz] (default: the SH/DV crossover on the paper's protocol, "
     "the same in every command; on full-lateral at each speed of the run; "
     "docs/conventions.md)"),
    ("--fcn", "fcn_hz", positive_number,
     "new SH–DV selector frequency [Hz] (default: the new SH/new DV crossover, likewise)"),
    ("--fsa", "fsa_hz", positive_number, "SH–ADD selector frequency [Hz] (default 2)"),
    ("--csky", "csky", number, "skyhook constant [N·s/m] (default 50000)"),
    ("--cgnd", "cgnd", number, "groundhook constant [N·s/m] (default 50000)"),
    ("--cmin", "cmin", number, "MR damper coefficient with no field [N·s/m] (default 3333)"),
    ("--cmax", "cmax", number, "MR damper coefficient at full field [N·s/m] (default 50000)"),
)


def add_parameter_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("parameters (SI units; override --params)")
    group.add_argument("--params", metavar="FILE.toml",
                       help="parameter set (vehicle, damper, control); default: the paper's")
    for flag, field, kind, text in _LAW_OPTIONS:
        group.add_argument(flag, dest=field, type=kind, default=None, help=text)


def resolve_parameters(args: argparse.Namespace) -> ParameterSet:
    """The parameter set of ``--params`` with the law options and (if the command has
    them) the damper and sensor options of :func:`add_damper_options` and
    :func:`add_sensor_options` applied. A ``--model-file`` is loaded first: its models'
    own parameters may sit in the file's ``[vehicle]``."""
    if getattr(args, "model_file", None):
        from ..models import load_model_file

        load_model_file(args.model_file)
    params = load_parameters(args.params) if getattr(args, "params", None) else ParameterSet()
    changes = {field: getattr(args, field) for _, field, _, _ in _LAW_OPTIONS
               if getattr(args, field, None) is not None}
    params = params.replace(**changes) if changes else params
    return apply_sensor_options(apply_damper_options(params, args), args)


def add_damper_options(parser: argparse.ArgumentParser) -> None:
    """``--damper NAME``, ``--damper-tau-s`` and ``--inverse NAME`` (the damper model; they
    override ``[damper] model``, ``tau_s`` and ``inverse`` of ``--params``)."""
    group = parser.add_argument_group("damper")
    group.add_argument("--damper", default=None, metavar="NAME",
                       help="damper model: ideal (default: the law's coefficient at once), lag, "
                            "bingham, bouc-wen; or [damper] model in --params")
    group.add_argument("--damper-tau-s", type=number, default=None, metavar="S",
                       help="time constant of lag's coefficient or bingham's command [s] "
                            "(default 0.02)")
    group.add_argument("--inverse", default=None, metavar="NAME",
                       help="how bingham and bouc-wen turn the law's coefficient into a "
                            "voltage: continuous (default) or clipped (Dyke et al. 1996)")


def apply_damper_options(params: ParameterSet, args: argparse.Namespace) -> ParameterSet:
    """``params`` with the damper model of ``--damper``, ``--damper-tau-s``, ``--inverse``.

    The damper travels in the parameter set (``ParameterSet.damper_model``, a plain spec),
    so it reaches every simulation of a study, a tuning run and the Dask workers."""
    from ..dampers import get_damper
    from ..parameters.sets import DamperModelSpec

    name = getattr(args, "damper", None)
    tau = getattr(args, "damper_tau_s", None)
    inverse = getattr(args, "inverse", None)
    if name is None and tau is None and inverse is None:
        return params
    current = params.damper_model
    model = current.model if name is None else get_damper(name).name
    options = dict(current.options) if model == current.model else {}
    if tau is not None:
        if model not in ("lag", "bingham"):
            raise ConfigError(f"--damper-tau-s applies to the lag and bingham dampers, not to "
                              f"{model!r}")
        options["tau_s"] = tau
    if inverse is not None:
        if model not in ("bingham", "bouc-wen"):
            raise ConfigError(f"--inverse applies to the bingham and bouc-wen dampers, not to "
                              f"{model!r}")
        options["inverse"] = inverse
    return params.replace(damper_model=DamperModelSpec(model, options))


def add_sensor_options(parser: argparse.ArgumentParser, *, seed_option: bool = False) -> None:
    """``--sensors NAME``, ``--estimator NAME``, ``--noise-scale X`` and ``--sensor-seed N``
    (they override ``[sensors]`` of ``--params``). ``seed_option``: the command's own
    ``--seed`` also seeds the sensor noise when ``--sensor-seed`` is not given."""
    group = parser.add_argument_group("sensors (docs/sensors.md)")
    group.add_argument("--sensors", default=None, metavar="NAME",
                       help="sensor chain: perfect (default: the true signals) or typical "
                            "(accelerometers, LVDT, 1 kHz, 1 ms delay); or [sensors] model "
                            "in --params")
    group.add_argument("--estimator", default=None, metavar="NAME",
                       help="how typical estimates the law's signals: integrate (default) "
                            "or kalman")
    group.add_argument("--noise-scale", type=number, default=None, metavar="X",
                       help="factor on typical's noise levels (default 1)")
    seeded = " (default: --seed)" if seed_option else " (default 0)"
    group.add_argument("--sensor-seed", type=int, default=None, metavar="N",
                       help="seed of typical's noise" + seeded)


def apply_sensor_options(params: ParameterSet, args: argparse.Namespace) -> ParameterSet:
    """``params`` with the sensor chain of ``--sensors``, ``--estimator``, ``--noise-scale``
    and ``--sensor-seed`` (or the command's ``--seed``); it travels in the parameter set
    (``ParameterSet.sensors``) like the damper model."""
    from ..parameters.sets import SensorSpec
    from ..sensors import get_sensors

    name = getattr(args, "sensors", None)
    given = {"estimator": getattr(args, "estimator", None),
             "noise_scale": getattr(args, "noise_scale", None),
             "seed": getattr(args, "sensor_seed", None)}
    flags = {"estimator": "--estimator", "noise_scale": "--noise-scale", "seed": "--sensor-seed"}
    given = {k: v for k, v in given.items() if v is not None}
    if name is None and not given:
        return params
    current = params.sensors
    model = current.model if name is None else get_sensors(name).name
    if model == "perfect" and given:
        raise ConfigError(f"{', '.join(flags[k] for k in given)} applies to the typical sensor "
                          f"chain, not to 'perfect' (give --sensors typical)")
    options = dict(current.options) if model == current.model else {}
    options.update(given)
    if model != "perfect" and "seed" not in options and getattr(args, "seed", None) is not None:
        options["seed"] = args.seed
    try:
        return params.replace(sensors=SensorSpec(model, options))
    except ParameterError as exc:
        raise ConfigError(str(exc)) from None


def add_frequency_options(parser: argparse.ArgumentParser, *, title: str = "frequencies",
                          fmin: float = 0.1, count: int = 200):
    """``--freqs`` or ``--fmin/--fmax/--count [--log]``; returns the group for more options."""
    grid = parser.add_argument_group(title)
    grid.add_argument("--freqs", type=number_list, default=None, metavar="F1,F2,...",
                      help="explicit frequencies [Hz]")
    grid.add_argument("--fmin", type=positive_number, default=fmin, help=f"[Hz] (default {fmin:g})")
    grid.add_argument("--fmax", type=positive_number, default=20.0, help="[Hz] (default 20)")
    grid.add_argument("--count", type=positive_int, default=count, help=f"(default {count})")
    grid.add_argument("--log", action="store_true", help="log-spaced grid (default linear)")
    return grid


def frequencies(args: argparse.Namespace):
    """The frequency grid [Hz] the options of :func:`add_frequency_options` describe."""
    import numpy as np

    from ..excitation import frequency_grid

    if args.freqs is None:
        return frequency_grid(args.fmin, args.fmax, args.count, log=args.log)
    freqs = np.array(args.freqs)
    if np.any(freqs <= 0):
        raise ParameterError(f"frequencies must be positive, got {list(args.freqs)}")
    return freqs


def add_law_option(parser, *, help_suffix: str = "") -> None:
    """``--law`` (repeatable or comma-separated; ``all`` = the paper's seven)."""
    parser.add_argument("--law", action="append", default=None, metavar="LAW",
                        help="law to run (repeatable or comma-separated), or 'all' for the "
                             "paper's seven (passive sh dv sh-dv new-sh new-dv new-sh-dv)"
                             f"{help_suffix}; see 'raildamp laws'")


def add_dask_options(group, *, workers: int = 2) -> None:
    """``--dask local|tcp://host:port`` and ``--workers`` (for ``--dask local``)."""
    group.add_argument("--dask", metavar="ADDRESS", default=None,
                       help="'local' (LocalCluster of --workers processes) or a scheduler "
                            "address tcp://host:port")
    group.add_argument("--workers", type=positive_int, default=workers,
                       help=f"workers of --dask local (default {workers})")


def add_model_options(parser: argparse.ArgumentParser, *, model_file: bool = True,
                      default: str = "quarter-lateral") -> None:
    """``--model NAME`` and ``--model-file FILE.py`` (the vehicle model to simulate);
    ``default`` is what the command runs without either (its help says so)."""
    group = parser.add_argument_group("model")
    group.add_argument("--model", default=None, metavar="NAME",
                       help=f"vehicle model (default {default}; see 'raildamp models')")
    if model_file:
        group.add_argument("--model-file", default=None, metavar="FILE.py",
                           help="a Python file defining VehicleModel instances (MODEL = ...): "
                                "registers them; with one model and no --model, it is used")


def resolve_model(args: argparse.Namespace) -> str:
    """The name of the model the options select (a ``--model-file`` is imported first)."""
    from ..models import DEFAULT_MODEL, get_model, load_model_file

    name = getattr(args, "model", None)
    path = getattr(args, "model_file", None)
    if path:
        found = load_model_file(path)
        if name is None:
            if len(found) != 1:
                raise ConfigError(f"{path} defines {len(found)} models "
                                  f"({', '.join(m.name for m in found)}); pick one with --model")
            return found[0].name
    return get_model(name or DEFAULT_MODEL).name


def add_simulation_options(parser: argparse.ArgumentParser, *, duration: float = 100.0) -> None:
    group = parser.add_argument_group("simulation")
    group.add_argument("--duration", type=positive_number, default=duration,
                       help=f"simulated time per scenario [s] (default {duration:g})")
    group.add_argument("--dt", type=positive_number, default=1e-3,
                       help="fixed RK4 step [s] (default 0.001)")
    group.add_argument("--evaluation", default="stage",
                       help="stage (law at every RK4 stage, default) or sampled (held over "
                            "each controller period)")
    group.add_argument("--controller-period", type=positive_number, default=None,
                       help="controller period for --evaluation sampled [s] (default dt)")
    group.add_argument("--settle", type=number, default=0.0,
                       help="time left out of the metrics [s] (default 0: whole window)")


def simulation_kwargs(args: argparse.Namespace) -> dict:
    from ..simulate import EVALUATION_MODES
    from ..errors import did_you_mean

    if args.evaluation not in EVALUATION_MODES:
        raise ParameterError(str(did_you_mean(args.evaluation, EVALUATION_MODES,
                                              what="evaluation mode")))
    period = args.controller_period
    if period is not None and args.evaluation != "sampled":
        raise ConfigError("--controller-period needs --evaluation sampled")
    kwargs = dict(duration=args.duration, dt=args.dt, evaluation=args.evaluation,
                  controller_period=period, settle=args.settle)
    if hasattr(args, "model"):
        kwargs["model"] = resolve_model(args)
    return kwargs


def check_output(path: str | None, *, suffixes: tuple[str, ...] = (), folder: bool = False,
                 option: str = "--out") -> str | None:
    """Refuse an output that cannot be written before any work starts (one rule for every
    command: the folder holding it must exist, an output folder itself may be created).

    ``None`` (option not given) passes; an empty string is refused (it has no one meaning).
    """
    from .._io import check_output_path

    if path is None:
        return None
    if path == "":
        check_output_path(path)  # refused: an empty path, whatever the suffixes
    if suffixes and not folder and not path.lower().endswith(suffixes):
        raise ConfigError(f"{option} must end in {' or '.join(suffixes)}, got {path!r}")
    check_output_path(path, folder=folder)
    return path


def add_force_option(parser) -> None:
    parser.add_argument("--force", action="store_true",
                        help="run even when the estimated memory or number of steps is above "
                             "the limits (half the RAM, 1e11 scenario-steps)")


def stage_printer(stream, bar, command: str, *, width: int = 26):
    """``progress(stage, done, total)`` and ``on_stage(stage, seconds)`` over one bar: a
    study's stages, each finished one as a line ``  STAGE  SECONDS s`` on ``stream``."""
    current = {"stage": None}

    def progress(stage: str, done: int, total: int) -> None:
        if stage != current["stage"]:
            current["stage"] = stage
            bar.set_stage(f"  {stage}")
        bar(done, total)

    def on_stage(stage: str, seconds: float) -> None:
        current["stage"] = None
        bar.set_stage(command, note=f"last finished: {stage}")
        print(f"  {stage:<{width}} {seconds:6.1f} s", file=stream, flush=True)

    return progress, on_stage
