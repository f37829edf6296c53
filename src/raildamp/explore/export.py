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

from .engine import REFERENCE_LAW
from .state import ExploreState

__all__ = ["PARAMS_FILE", "OUT_FILE", "RIDE_OUT_FILE", "parameter_toml", "sweep_argv",
           "sweep_command", "ride_argv", "ride_command"]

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
    argv = ["raildamp", "sweep", "--params", params_path]
    for law in (REFERENCE_LAW, *state.laws):
        argv += ["--law", law]
    argv += ["--fmin", repr(float(state.fmin_hz)), "--fmax", repr(float(state.fmax_hz)),
             "--count", str(state.count)]
    if state.log:
        argv.append("--log")
    argv += ["--amplitude", repr(float(state.amplitude_m)),
             "--duration", repr(float(state.duration_s)), "--dt", repr(float(state.dt_s)),
             "--evaluation", state.evaluation]
    if state.controller_period_s is not None:
        argv += ["--controller-period", repr(float(state.controller_period_s))]
    argv += _model_options(state, model_file)
    argv += ["--out", out_path]
    return argv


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
    argv = ["raildamp", "ride", "--params", params_path]
    for law in (REFERENCE_LAW, *state.laws):
        argv += ["--law", law]
    argv += ["--track", state.track, "--speed-kmh", repr(float(state.speed_kmh)),
             "--seed", str(state.track_seed), "--duration", repr(float(state.ride_duration_s)),
             "--settle", repr(float(state.settle_s)), "--dt", repr(float(state.dt_s)),
             "--evaluation", state.evaluation]
    if state.controller_period_s is not None:
        argv += ["--controller-period", repr(float(state.controller_period_s))]
    argv += _model_options(state, model_file)
    argv += ["--out", out_path]
    return argv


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
