"""Exception types of raildamp.

Every error raised on purpose by raildamp derives from :class:`RaildampError`, and each
subclass also derives from the matching builtin so that ``except ValueError`` still works.
The CLI turns any :class:`RaildampError` into one line on stderr and exit code 2.
"""

from __future__ import annotations

import difflib

__all__ = [
    "RaildampError",
    "ParameterError",
    "ConfigError",
    "ModelError",
    "UnknownNameError",
    "SimulationError",
    "StepSizeError",
    "DivergenceError",
    "OutputError",
    "SizeError",
    "did_you_mean",
]


class RaildampError(Exception):
    """Base class of every error raised on purpose by raildamp."""


class ParameterError(RaildampError, ValueError):
    """A physical or numerical parameter is invalid (sign, range, length, ordering)."""


class ConfigError(RaildampError, ValueError):
    """A configuration file or option is malformed (unknown key, wrong type, bad TOML)."""


class ModelError(ConfigError):
    """A model (a user's model file) declares or computes something unusable: a matrix of
    the wrong shape, a singular mass matrix, a non-finite number, a function that raises.
    The message names the model and the part."""


class UnknownNameError(RaildampError, KeyError):
    """A name (law, spectrum, objective, ...) is not known; the message suggests close matches."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class SimulationError(RaildampError, RuntimeError):
    """A simulation could not be run or did not finish."""


class StepSizeError(SimulationError, ValueError):
    """The integration step is too large for the model's fastest mode (RK4 stability)."""


class DivergenceError(SimulationError):
    """A scenario produced NaN or Inf; the message names the scenario and the time."""


class OutputError(RaildampError, OSError):
    """An output path cannot be written: ``cannot write PATH: REASON``.

    Parameters
    ----------
    path : str or path-like
        The output that cannot be written.
    reason : str
        Why (the operating system's reason, or a size limit).
    """

    def __init__(self, path, reason: str):
        self.path = str(path)
        self.reason = str(reason)
        super().__init__(f"cannot write {self.path}: {self.reason}")

    def __str__(self) -> str:  # OSError would otherwise format errno and filename
        return f"cannot write {self.path}: {self.reason}"


class SizeError(RaildampError, ValueError):
    """A run would need more memory or steps than allowed; the message gives the estimate
    and how to proceed (a smaller size, or ``--force``)."""


def did_you_mean(name: str, choices, *, what: str = "name") -> UnknownNameError:
    """Build an :class:`UnknownNameError` for ``name`` listing close matches among ``choices``.

    Parameters
    ----------
    name : str
        The unknown name.
    choices : iterable of str
        The valid names.
    what : str
        What a name is, for the message (``"law"``, ``"model"`` ...).

    Returns
    -------
    UnknownNameError
        The exception to raise (not raised here).
    """
    choices = list(choices)
    # a difference of case only (``A`` for ``a``) is the closest of all
    same = [c for c in choices if str(c).lower() == str(name).lower()]
    close = same or difflib.get_close_matches(str(name), choices, n=3, cutoff=0.5)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    return UnknownNameError(
        f"unknown {what} {name!r}{hint} (known: {', '.join(choices)})"
    )
