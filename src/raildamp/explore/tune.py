""""Tune from here": ``raildamp tune`` started from the page's setting, its progress
streamed into the page.

A :class:`TuneJob` writes the state's parameter file into a folder of its own (a temporary
folder the server made: no path comes from the page), starts ``python -m raildamp tune``
with :func:`~raildamp.explore.export.tune_argv` as a child process (an argument list, no
shell), keeps every line it prints, and can be stopped. When it has finished,
:meth:`TuneJob.tuned_values` reads its ``best.toml`` as the page's slider values.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import threading
from collections import deque

from .export import PARAMS_FILE, parameter_toml, tune_argv
from .state import ExploreState, parameter_controls

__all__ = ["TuneJob", "TUNE_LINES"]

#: The page shows this many of the last lines.
TUNE_LINES = 14


class TuneJob:
    """One ``raildamp tune`` run from a state.

    Parameters
    ----------
    state : ExploreState
        The setting to start from.
    law : str
        The law to tune (one of the state's).
    objective : str
        The objective (:data:`~raildamp.explore.export.TUNE_OBJECTIVES`).
    budget : int
        Evaluations after the default one.
    model_file : str, optional
        The server's ``--model-file``.
    """

    def __init__(self, state: ExploreState, *, law: str, objective: str = "mean-transmissibility",
                 budget: int = 60, model_file: str | None = None):
        self.state = state
        self.law = law
        self._folder = tempfile.TemporaryDirectory(prefix="raildamp-explore-tune-")
        self.folder = self._folder.name
        self.out_dir = os.path.join(self.folder, "tuned")
        argv = tune_argv(state, law=law, objective=objective, budget=budget,
                         params_path=os.path.join(self.folder, PARAMS_FILE),
                         out_dir=self.out_dir, model_file=model_file)
        self.command = argv
        with open(os.path.join(self.folder, PARAMS_FILE), "w", encoding="utf-8") as f:
            f.write(parameter_toml(state))
        self.lines: deque[str] = deque(maxlen=400)
        self.returncode: int | None = None
        self.stopped = False
        self._process = subprocess.Popen(
            [sys.executable, "-m", "raildamp", *argv[1:]], cwd=self.folder,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            text=True, bufsize=1, env=dict(os.environ, MPLBACKEND="Agg"))
        self._reader = threading.Thread(target=self._read, name="raildamp-explore-tune",
                                        daemon=True)
        self._reader.start()

    def _read(self) -> None:
        stream = self._process.stdout
        assert stream is not None
        for line in stream:
            self.lines.append(line.rstrip("\n"))
        stream.close()
        self.returncode = self._process.wait()

    @property
    def running(self) -> bool:
        """Whether the tuning still runs."""
        return self.returncode is None

    def wait(self, timeout_s: float | None = None) -> int | None:
        """Wait for the end of the run (and of its output).

        Parameters
        ----------
        timeout_s : float, optional
            Longest wait [s].

        Returns
        -------
        int or None
            The exit code (None if still running).
        """
        self._reader.join(timeout_s)
        return self.returncode

    def stop(self) -> None:
        """End the run (SIGINT: ``raildamp tune`` stops at once and keeps its checkpoint)."""
        if self.running:
            self.stopped = True
            self._process.send_signal(2)

    def tail(self, count: int = TUNE_LINES) -> list[str]:
        """The last ``count`` lines printed.

        Parameters
        ----------
        count : int
            How many.

        Returns
        -------
        list of str
            The lines, oldest first.
        """
        return list(self.lines)[-count:]

    def tuned_values(self) -> dict[str, float]:
        """The tuned parameter set as the page's slider values.

        Returns
        -------
        dict of str to float
            Slider key to value, for every slider (those outside their range clipped to it
            would change the numbers: they are refused instead).

        Raises
        ------
        ParameterError
            The run has not finished well, or a tuned value lies outside its slider's range
            (the message names it).
        """
        from ..errors import ParameterError
        from ..parameters import load_parameters
        from .sliders import _field_value

        if self.returncode != 0:
            raise ParameterError("the tuning has not finished successfully")
        params = load_parameters(os.path.join(self.out_dir, "best.toml"))
        values = {}
        for control in parameter_controls():
            value = _field_value(params, control.field)
            value = value if control.index is None else value[control.index]
            values[control.key] = control.check(value)
        return values

    def close(self) -> None:
        """Stop the run if needed and remove its folder."""
        self.stop()
        self.wait(30)
        self._folder.cleanup()
