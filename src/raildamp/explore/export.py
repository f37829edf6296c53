"""What "Export" gives: the TOML parameter file and the ``raildamp sweep`` command that
reproduces the page's numbers from it.

The parameter file is :func:`~raildamp.parameters.save_parameters` of the state's set (every
value, the selector frequencies, the damper model and the sensor chain, floats exactly);
the commands name that file and the options that are not parameters (laws, band or track,
simulation settings), so ``raildamp sweep`` and ``raildamp ride`` run the same batches as
the page.
"""

from __future__ import annotations

import os
import shlex
import tempfile

from .state import ExploreState
from .table import REFERENCE_LAW

__all__ = ["PARAMS_FILE", "OUT_FILE", "RIDE_OUT_FILE", "TUNE_OBJECTIVES", "parameter_toml",
           "sweep_argv", "sweep_command", "ride_argv", "ride_command", "tune_argv"]

#: The names the exported command uses for the parameter file and its output.
PARAMS_FILE = "raildamp-explore.toml"
OUT_FILE = "raildamp-explore.json"
RIDE_OUT_FILE = "raildamp-explore-ride.json"


def parameter_toml(state: ExploreState) -> str:
    """The state's parameter set as TOML text (``raildamp ... --params FILE``).

    Parameters
    ----------
    state : ExploreState
        The setting.

    Returns
    -------
    str
        The file's text, SI units, each key's unit in a comment.
    """
    from ..parameters import save_parameters

    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, PARAMS_FILE)
        save_parameters(state.parameters(), path)
        with open(path, encoding="utf-8") as f:
            return f.read()


def _model_options(state: ExploreState, model_file: str | None) -> list[str]:
    if state.model == "quarter-lateral":
        return []
    return (["--model-file", model_file] if model_file else []) + ["--model", state.model]


def sweep_argv(state: ExploreState, *, params_path: str = PARAMS_FILE,
               out_path: str = OUT_FILE, model_file: str | None = None) -> list[str]:
    """The ``raildamp sweep`` arguments that reproduce the page's sweep.

    Parameters
    ----------
    state : ExploreState
        The setting.
    params_path : str
        Where the TOML of :func:`parameter_toml` is saved.
    out_path : str
        The command's output (``.json``: every number in full).
    model_file : str, optional
        The ``--model-file`` the server was started with (for a model of that file).

    Returns
    -------
    list of str
        ``["raildamp", "sweep", ...]``.
    """
    argv = _head("sweep", state, params_path)
    argv += ["--fmin", repr(float(state.fmin_hz)), "--fmax", repr(float(state.fmax_hz)),
             "--count", str(state.count)]
    if state.log:
        argv.append("--log")
    argv += ["--amplitude", repr(float(state.amplitude_m)),
             "--duration", repr(float(state.duration_s))]
    if state.speed_dependent:  # the page sweeps a sinusoidal alignment at its speed
        argv += ["--speed-kmh", repr(float(state.speed_kmh))]
    return argv + _tail(state, model_file, out_path)


def _head(command: str, state: ExploreState, params_path: str) -> list[str]:
    """``raildamp <command> --params … --law …`` (passive, then the page's laws)."""
    argv = ["raildamp", command, "--params", params_path]
    for law in (REFERENCE_LAW, *state.laws):
        argv += ["--law", law]
    return argv


def _tail(state: ExploreState, model_file: str | None, out_path: str) -> list[str]:
    """The step, the evaluation, the model and the output, as both commands take them."""
    argv = ["--dt", repr(float(state.dt_s)), "--evaluation", state.evaluation]
    if state.controller_period_s is not None:
        argv += ["--controller-period", repr(float(state.controller_period_s))]
    return argv + _model_options(state, model_file) + ["--out", out_path]


def sweep_command(state: ExploreState, *, params_path: str = PARAMS_FILE,
                  out_path: str = OUT_FILE, model_file: str | None = None) -> str:
    """:func:`sweep_argv` as one shell line.

    Parameters
    ----------
    state : ExploreState
        The setting.
    params_path : str
        Where the TOML is saved.
    out_path : str
        The command's output.
    model_file : str, optional
        The ``--model-file`` the server was started with.

    Returns
    -------
    str
        The command, quoted for a POSIX shell.
    """
    return shlex.join(sweep_argv(state, params_path=params_path, out_path=out_path,
                                 model_file=model_file))


def ride_argv(state: ExploreState, *, params_path: str = PARAMS_FILE,
              out_path: str = RIDE_OUT_FILE, model_file: str | None = None) -> list[str]:
    """The ``raildamp ride`` arguments that reproduce the page's ride-comfort view.

    Parameters
    ----------
    state : ExploreState
        The setting.
    params_path : str
        Where the TOML of :func:`parameter_toml` is saved.
    out_path : str
        The command's output (``.json``).
    model_file : str, optional
        The ``--model-file`` the server was started with.

    Returns
    -------
    list of str
        ``["raildamp", "ride", ...]``.
    """
    argv = _head("ride", state, params_path)
    argv += ["--track", state.track, "--speed-kmh", repr(float(state.speed_kmh)),
             "--seed", str(state.track_seed), "--duration", repr(float(state.ride_duration_s)),
             "--settle", repr(float(state.settle_s))]
    return argv + _tail(state, model_file, out_path)


def ride_command(state: ExploreState, *, params_path: str = PARAMS_FILE,
                 out_path: str = RIDE_OUT_FILE, model_file: str | None = None) -> str:
    """:func:`ride_argv` as one shell line.

    Parameters
    ----------
    state : ExploreState
        The setting.
    params_path : str
        Where the TOML is saved.
    out_path : str
        The command's output.
    model_file : str, optional
        The ``--model-file`` the server was started with.

    Returns
    -------
    str
        The command, quoted for a POSIX shell.
    """
    return shlex.join(ride_argv(state, params_path=params_path, out_path=out_path,
                                model_file=model_file))


#: The objectives "Tune from here" offers (those of the page's stepped-sine band).
TUNE_OBJECTIVES = ("mean-transmissibility", "max-transmissibility", "rms-acceleration")


def tune_argv(state: ExploreState, *, law: str, objective: str = "mean-transmissibility",
              budget: int = 60, params_path: str = PARAMS_FILE, out_dir: str = "tuned",
              model_file: str | None = None) -> list[str]:
    """The ``raildamp tune`` arguments that start a tuning of ``law`` from the page's
    setting (its parameter file, band and simulation settings).

    Parameters
    ----------
    state : ExploreState
        The setting.
    law : str
        One of the state's laws.
    objective : str
        One of :data:`TUNE_OBJECTIVES`.
    budget : int
        Evaluations after the default one (1 to 100000).
    params_path : str
        Where the TOML of :func:`parameter_toml` is saved.
    out_dir : str
        The tuning's output folder.
    model_file : str, optional
        The ``--model-file`` the server was started with.

    Returns
    -------
    list of str
        ``["raildamp", "tune", ...]``.

    Raises
    ------
    ParameterError
        A law the state does not compare, an unknown objective or a budget out of range.
    """
    from ..errors import ParameterError

    if law not in state.laws:
        raise ParameterError(f"tune one of the chosen laws ({', '.join(state.laws)}), "
                             f"not {law!r}")
    if objective not in TUNE_OBJECTIVES:
        raise ParameterError(f"objective must be one of {', '.join(TUNE_OBJECTIVES)}, got "
                             f"{objective!r}")
    if isinstance(budget, bool) or not isinstance(budget, int) or not 1 <= budget <= 100000:
        raise ParameterError(f"budget must be a whole number in [1, 100000], got {budget!r}")
    from ..studies.tune import build_search_space

    argv = ["raildamp", "tune", "--law", law, "--objective", objective, "--budget", str(budget)]
    if build_search_space(law, state.parameters()).dimension < 2:
        argv += ["--optimizer", "de"]  # CMA-ES needs two variables at least (SH: csky only)
    argv += ["--params", params_path, "--fmin", repr(float(state.fmin_hz)),
            "--fmax", repr(float(state.fmax_hz)), "--count", str(state.count)]
    if state.log:
        argv.append("--log")
    argv += ["--amplitude", repr(float(state.amplitude_m)),
             "--duration", repr(float(state.duration_s)), "--dt", repr(float(state.dt_s)),
             "--evaluation", state.evaluation]
    if state.controller_period_s is not None:
        argv += ["--controller-period", repr(float(state.controller_period_s))]
    argv += _model_options(state, model_file)
    argv += ["--out", out_dir, "--no-plot"]
    return argv
