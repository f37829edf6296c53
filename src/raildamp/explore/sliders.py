"""The sliders of ``raildamp explore``: one per parameter field a law reads (one per element
of a schedule), and their ranges, derived in one place (:func:`parameter_controls`).

The laws say which fields they read (:attr:`ControlLaw.parameters`) and declare each of their
own with its unit and valid range (:func:`raildamp.control.declared_parameters`); the vehicle
and damper limits have a unit (:data:`~raildamp.parameters.sets.PARAMETER_UNITS`) and a
validity range far wider than a vehicle's (:data:`~raildamp.parameters.sets.PARAMETER_RANGES`).
A slider spans ``default/4 ... 4·default`` (from 0 for a field whose range starts at 0),
clipped to the valid range.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError

__all__ = ["ParameterControl", "parameter_controls"]

#: Vehicle and damper-limit fields whose validator accepts 0 (a slider then starts at 0;
#: the laws' own fields say so in their declared range).
_MAY_BE_ZERO = frozenset({"cmin", "secondary_damping"})
#: Slider resolution: this many steps over a range.
_SLIDER_STEPS = 400
#: The damper limits: read by every semi-active law (ControlLaw: "cmin, cmax are always read").
_LIMITS = ("cmin", "cmax")


@dataclass(frozen=True)
class ParameterControl:
    """One slider of the page: a parameter field, or one element of a schedule.

    Attributes
    ----------
    key : str
        The control's name in the URL and the page: the field, with ``_<i>`` for element
        ``i`` of a tuple field (``alpha_2``).
    field : str
        The :class:`~raildamp.parameters.ParameterSet` field.
    index : int or None
        The element of a tuple field, else None.
    unit : str
        SI unit (``"-"``: dimensionless).
    low, high : float
        The slider's range.
    step : float
        The slider's step.
    default : float
        The paper's value (for ``fc_hz``/``fcn_hz``: the cached crossover).
    laws : tuple of str
        The laws that read it.
    """

    key: str
    field: str
    index: int | None
    unit: str
    low: float
    high: float
    step: float
    default: float
    laws: tuple[str, ...]

    @property
    def label(self) -> str:
        """``csky [N·s/m]``, ``alpha[2] [-]``."""
        name = self.field if self.index is None else f"{self.field}[{self.index}]"
        return f"{name} [{self.unit}]"

    def check(self, value: Any) -> float:
        """``value`` as a float inside the slider's range.

        Parameters
        ----------
        value : float
            The value to check.

        Returns
        -------
        float
            The value.

        Raises
        ------
        ParameterError
            Not a finite number, or outside ``[low, high]`` (the message gives the range).
        """
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{self.label}: expected a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ParameterError(f"{self.label}: expected a finite number, got {value!r}")
        if not self.low <= number <= self.high:
            raise ParameterError(f"{self.label} must lie in [{self.low:g}, {self.high:g}], "
                                 f"got {number:g}")
        return number


def _derived_range(name: str, values: tuple[float, ...]) -> tuple[float, float]:
    """The one rule for a slider's range (module docstring)."""
    from ..control import declared_parameters
    from ..parameters.sets import PARAMETER_RANGES

    declared = declared_parameters().get(name)
    if declared is not None:
        may_be_zero = declared.low == 0.0 and not declared.low_open
        valid = (declared.low, declared.high)
    else:
        may_be_zero = name in _MAY_BE_ZERO
        valid = PARAMETER_RANGES[name]
    low = 0.0 if may_be_zero else min(values) / 4.0
    high = max(values) * 4.0
    return float(max(low, valid[0])), float(min(high, valid[1]))


def _default_values():
    """The paper's set with the cached selector crossovers filled in."""
    from ..parameters import ParameterSet
    from ..studies.selector import PAPER_SELECTOR_FREQUENCIES_HZ

    return ParameterSet().replace(**PAPER_SELECTOR_FREQUENCIES_HZ)


def parameter_controls() -> tuple[ParameterControl, ...]:
    """Every slider of the page, from the laws' declarations (module docstring).

    Returns
    -------
    tuple of ParameterControl
        One per scalar field and per element of a tuple field that any built-in law
        reads, then ``cmin`` and ``cmax``.
    """
    from ..control import list_laws
    from ..parameters.sets import PARAMETER_UNITS

    defaults = _default_values()
    readers: dict[str, list[str]] = {}
    for law in list_laws():
        for name in law.parameters:
            readers.setdefault(name, []).append(law.name)
    semi = [law.name for law in list_laws() if law.semi_active]
    for name in _LIMITS:
        readers[name] = semi
    controls = []
    for name, laws in readers.items():
        value = _field_value(defaults, name)
        values = value if isinstance(value, tuple) else (value,)
        low, high = _derived_range(name, values)
        step = (high - low) / _SLIDER_STEPS
        for i, v in enumerate(values):
            index = i if isinstance(value, tuple) else None
            key = name if index is None else f"{name}_{i}"
            controls.append(ParameterControl(key=key, field=name, index=index,
                                             unit=PARAMETER_UNITS[name], low=low, high=high,
                                             step=step, default=float(v), laws=tuple(laws)))
    return tuple(controls)


def _field_value(params, name: str):
    for section in (params.vehicle, params.damper, params.control):
        if name in {f.name for f in dataclasses.fields(section)}:
            return getattr(section, name)
    raise ParameterError(f"no parameter field {name!r}")  # pragma: no cover


def _controls_by_key() -> dict[str, ParameterControl]:
    return {c.key: c for c in parameter_controls()}
