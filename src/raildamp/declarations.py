"""Parameter declarations: a parameter's name, unit, default, valid range and tuning bounds,
stated once where the parameter is used.

A control law declares each parameter it introduces in its own module
(``skyhook.py`` declares ``csky``); the parameter set's fields and their validation, the
packed vector's slots, ``raildamp laws`` (and ``--json``), ``tune``'s default bounds, the
FMU's variables, the C header's slots and the tables of ``docs/`` are derived from the
declarations (docs/architecture.md, "What a change touches").

This module is vocabulary only: it imports nothing of raildamp but its errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .errors import ParameterError

__all__ = ["Parameter", "TuneBounds", "KINDS", "TUNE_SCALES", "check_schedule", "number",
           "numbers"]

#: What a declared parameter holds: one number, a schedule's gains (one per velocity
#: region) or a schedule's thresholds (one fewer, strictly increasing).
KINDS = ("scalar", "gains", "thresholds")
#: How ``tune`` maps a parameter into its search box: ``log`` or ``linear`` (one value),
#: ``gains`` (a monotone schedule), ``thresholds`` (log, then sorted).
TUNE_SCALES = ("log", "linear", "gains", "thresholds")


@dataclass(frozen=True)
class TuneBounds:
    """``tune``'s default search bounds for a parameter, in its SI unit.

    Attributes
    ----------
    scale : str
        One of :data:`TUNE_SCALES`.
    low, high : float
        The bounds (for a schedule: of each element).
    """

    scale: str
    low: float
    high: float

    def __post_init__(self) -> None:
        if self.scale not in TUNE_SCALES:
            raise ValueError(f"tune scale must be one of {TUNE_SCALES}, got {self.scale!r}")
        if not self.low < self.high:
            raise ValueError(f"tune bounds must increase, got {self.low!r}, {self.high!r}")


@dataclass(frozen=True)
class Parameter:
    """One declared parameter.

    Attributes
    ----------
    name : str
        The field name everywhere: the parameter set, TOML, the CLI's ``--bound``, the FMU
        (with a unit suffix where the name is ambiguous, ``fc_hz``).
    unit : str
        SI unit (``"-"``: dimensionless).
    default : float, tuple of float or None
        The default (``None`` when :attr:`none_means` says how it is computed).
    description : str
        One line, for tables and the FMU.
    low, high : float
        The valid range of the value (of each element of a schedule).
    reason : str
        Why the range is what it is, quoted in the error message.
    low_open : bool
        Whether ``low`` itself is refused (a frequency must be positive).
    kind : str
        One of :data:`KINDS`.
    schedule : str, optional
        For ``gains``: the name of its thresholds; for ``thresholds``: the name of its
        gains.
    max_size : int
        Most elements of a ``gains`` schedule (thresholds: one fewer).
    none_means : str
        What ``None`` stands for, when ``None`` is allowed (``"crossover"``: computed
        from the component laws' transmissibility crossover); empty: ``None`` is refused.
    shared_slot : str
        The name of a packed-vector slot that parameters of several laws share (each law
        packs its own into it); empty: the parameter has a slot of its own.
    pack_scale : float
        What the kernels read is ``value·pack_scale`` (``2π`` for a frequency read as
        rad/s).
    tune : TuneBounds, optional
        ``tune``'s default search bounds; ``None``: not tuned.
    source : str
        Where the default comes from.
    """

    name: str
    unit: str
    default: float | tuple[float, ...] | None
    description: str
    low: float
    high: float
    reason: str
    low_open: bool = False
    kind: str = "scalar"
    schedule: str = ""
    max_size: int = 1
    none_means: str = ""
    shared_slot: str = ""
    pack_scale: float = 1.0
    tune: TuneBounds | None = None
    source: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"{self.name}: kind must be one of {KINDS}, got {self.kind!r}")
        if self.kind != "scalar" and not self.schedule:
            raise ValueError(f"{self.name}: a schedule's {self.kind} name their partner")
        if self.default is None and not self.none_means:
            raise ValueError(f"{self.name}: a default of None needs none_means")
        if self.default is not None:
            self.validate(self.default)  # a declaration's default must be valid

    @property
    def size(self) -> int:
        """Slots the parameter takes in the packed vector (a schedule's gains: their count
        and :attr:`max_size` values; its thresholds: ``max_size − 1``)."""
        if self.kind == "gains":
            return 1 + self.max_size
        if self.kind == "thresholds":
            return self.max_size - 1
        return 1

    @property
    def range_text(self) -> str:
        """``[0, 1e+12] N·s/m``, ``(0, 1000] Hz``."""
        unit = "" if self.unit == "-" else f" {self.unit}"
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}]{unit}"

    def check_number(self, label: str, value: Any) -> float:
        """``value`` as a float inside the declared range.

        Parameters
        ----------
        label : str
            The name in the message (``alpha[2]`` for an element).
        value : float
            The value.

        Returns
        -------
        float
            The value.

        Raises
        ------
        ParameterError
            Not a finite number, or outside the range (the message gives range and reason).
        """
        x = number(label, value)
        below = x <= self.low if self.low_open else x < self.low
        if below or x > self.high:
            raise ParameterError(f"{label} must lie in {self.range_text} ({self.reason}), "
                                 f"got {x!r}")
        return x

    def validate(self, value: Any) -> float | tuple[float, ...] | None:
        """``value`` checked and normalised (a schedule's length and order are checked with
        its partner by :func:`check_schedule`).

        Parameters
        ----------
        value : float, sequence of float or None
            The value.

        Returns
        -------
        float, tuple of float or None
            The value as stored.

        Raises
        ------
        ParameterError
            What is wrong, naming the parameter, its range and the reason.
        """
        if value is None:
            if self.none_means:
                return None
            raise ParameterError(f"{self.name} must be set (a number in {self.range_text})")
        if self.kind == "scalar":
            return self.check_number(self.name, value)
        values = numbers(self.name, value)
        return tuple(self.check_number(f"{self.name}[{i}]", v) for i, v in enumerate(values))


def check_schedule(gains: Parameter, gain_values: tuple[float, ...], thresholds: Parameter,
                   threshold_values: tuple[float, ...]) -> None:
    """A schedule's sizes and order: 1 to ``max_size`` gains, one threshold fewer, strictly
    increasing.

    Parameters
    ----------
    gains, thresholds : Parameter
        The two declarations.
    gain_values, threshold_values : tuple of float
        Their values (each element already checked by :meth:`Parameter.validate`).

    Raises
    ------
    ParameterError
        A size or the order is wrong.
    """
    if not 1 <= len(gain_values) <= gains.max_size:
        raise ParameterError(f"{gains.name} must have between 1 and {gains.max_size} values, "
                             f"got {len(gain_values)}")
    if len(threshold_values) != len(gain_values) - 1:
        raise ParameterError(f"{thresholds.name} must have one value fewer than {gains.name} "
                             f"({len(gain_values) - 1}), got {len(threshold_values)}")
    if any(b <= a for a, b in zip(threshold_values, threshold_values[1:])):
        raise ParameterError(f"{thresholds.name} must be strictly increasing, got "
                             f"{list(threshold_values)}")


def number(name: str, value: Any) -> float:
    """``value`` as a finite float; a boolean, a string that is no number or a NaN raises.

    Parameters
    ----------
    name : str
        The name in the message.
    value : Any
        The value.

    Returns
    -------
    float
        The value.

    Raises
    ------
    ParameterError
        Not a finite number.
    """
    if isinstance(value, bool):  # true is not 1 kg
        raise ParameterError(f"{name} must be a number, got {str(value).lower()} (a boolean)")
    if not isinstance(value, (int, float)):
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} must be a number, got {value!r}") from None
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return value


def numbers(name: str, values: Any) -> tuple[float, ...]:
    """``values`` (a sequence) as a tuple of finite floats.

    Parameters
    ----------
    name : str
        The name in the message (an element is ``name[i]``).
    values : sequence
        The values.

    Returns
    -------
    tuple of float
        The values.

    Raises
    ------
    ParameterError
        Not a sequence, or an element is not a finite number.
    """
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ParameterError(f"{name} must be a list of numbers, got {values!r}")
    return tuple(number(f"{name}[{i}]", v) for i, v in enumerate(values))
