"""What ``raildamp explore`` shows, as one validated value, and its URL form.

An :class:`ExploreState` is everything the page's controls set: the laws (up to
:data:`MAX_LAWS`, always against passive), the parameter values that differ from the
paper's set, the damper model, the sensor chain, the stepped-sine band and the simulation
settings. :meth:`ExploreState.to_query` and :func:`state_from_query` turn it into the
query string of the page's URL and back, exactly (floats as ``repr``), so a link
reproduces the view; :meth:`ExploreState.parameters` is the
:class:`~raildamp.parameters.ParameterSet` the engine runs.

The sliders and their ranges are :mod:`.sliders`' (:func:`parameter_controls`, re-exported
here).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import parse_qsl, urlencode

from ..dampers import list_dampers
from ..sensors import ESTIMATORS, list_sensors
from ..errors import ConfigError, ParameterError, did_you_mean
from .sliders import ParameterControl as ParameterControl
from .sliders import _controls_by_key, _default_values, _field_value
from .sliders import parameter_controls as parameter_controls

__all__ = ["MAX_LAWS", "DEFAULT_LAWS", "ParameterControl", "ExploreState", "parameter_controls",
           "selectable_laws", "state_from_query", "DAMPERS", "SENSOR_CHAINS", "ESTIMATORS",
           "EVALUATIONS", "MODELS", "explorable_models", "speed_band_hz"]

#: At most this many laws are compared at once (each against passive).
MAX_LAWS = 4
#: The laws the page opens with (the paper's SH family and its mixed laws).
DEFAULT_LAWS = ("sh", "new-sh", "sh-dv", "new-sh-dv")
#: The fastest ride the page offers [km/h].
MAX_SPEED_KMH = 600.0
#: The built-in vehicle models explore runs (see docs/explore.md); the models of a
#: ``--model-file`` join them (:func:`explorable_models`).
MODELS = ("quarter-lateral", "full-lateral")
#: Damper models (the registry's built-in ones), sensor chains, estimators and evaluation
#: modes the page offers.
DAMPERS = tuple(damper.name for damper in list_dampers())
SENSOR_CHAINS = tuple(chain.name for chain in list_sensors())
EVALUATIONS = ("stage", "sampled")


def explorable_models() -> tuple[str, ...]:
    """The models the page offers: :data:`MODELS` and every registered model of a user's
    file (``raildamp explore --model-file``).

    Returns
    -------
    tuple of str
        Model names.
    """
    from ..models import list_models

    extra = tuple(m.name for m in list_models() if not m.builtin and m.name not in MODELS)
    return MODELS + extra


def selectable_laws() -> tuple[str, ...]:
    """The built-in laws the page offers (every one but passive, the reference).

    Returns
    -------
    tuple of str
        Law names in registry order.
    """
    from ..control import list_laws

    return tuple(law.name for law in list_laws() if law.name != "passive")



@dataclass(frozen=True)
class ExploreState:
    """Everything the page's controls set (SI units; validated on construction).

    Attributes
    ----------
    laws : tuple of str
        1 to :data:`MAX_LAWS` distinct built-in laws (passive is always the reference).
    values : dict of str to float
        Slider values that differ from the default, by :attr:`ParameterControl.key`.
    model : str
        The vehicle model (:data:`MODELS`).
    damper : str
        Damper model (:data:`DAMPERS`).
    damper_tau_s : float or None
        Time constant of ``lag``/``bingham`` [s] (None: the damper's default).
    inverse : str or None
        Inverse model of ``bingham``/``bouc-wen``: ``continuous`` or ``clipped``.
    sensors : str
        Sensor chain (:data:`SENSOR_CHAINS`).
    estimator : str or None
        ``typical``'s estimator (:data:`ESTIMATORS`).
    noise_scale : float or None
        Factor on ``typical``'s noise levels.
    sensor_seed : int or None
        Seed of ``typical``'s noise.
    fmin_hz, fmax_hz : float
        The stepped-sine band [Hz].
    count : int
        Frequencies in the band.
    log : bool
        Log-spaced grid.
    amplitude_m : float
        Sine amplitude [m].
    duration_s : float
        Simulated time per frequency [s].
    dt_s : float
        RK4 step [s].
    evaluation : str
        ``stage`` or ``sampled``.
    controller_period_s : float or None
        Controller period under ``sampled`` [s] (None: ``dt``).
    history_frequency_hz : float
        The frequency of the time-history and force–velocity views [Hz].
    track : str
        Alignment spectrum of the ride-comfort view (``raildamp track`` names).
    speed_kmh : float
        Speed of the ride [km/h]; on a model that depends on the speed, also that of the
        sweep (a sinusoidal alignment), the histories and the modes.
    track_seed : int
        Seed of the track's synthesis.
    ride_duration_s : float
        Simulated time of the ride [s].
    settle_s : float
        Initial time of the ride left out of its metrics [s].
    """

    laws: tuple[str, ...] = DEFAULT_LAWS
    values: dict[str, float] = field(default_factory=dict)
    model: str = "quarter-lateral"
    damper: str = "ideal"
    damper_tau_s: float | None = None
    inverse: str | None = None
    sensors: str = "perfect"
    estimator: str | None = None
    noise_scale: float | None = None
    sensor_seed: int | None = None
    fmin_hz: float = 0.1
    fmax_hz: float = 20.0
    count: int = 40
    log: bool = False
    amplitude_m: float = 0.005
    duration_s: float = 100.0
    dt_s: float = 1e-3
    evaluation: str = "stage"
    controller_period_s: float | None = None
    history_frequency_hz: float = 1.5
    track: str = "german-low"
    speed_kmh: float = 200.0
    track_seed: int = 1
    ride_duration_s: float = 60.0
    settle_s: float = 10.0

    def __post_init__(self) -> None:
        known = selectable_laws()
        laws = tuple(str(l).strip().lower() for l in self.laws)
        if not 1 <= len(laws) <= MAX_LAWS:
            raise ParameterError(f"choose 1 to {MAX_LAWS} laws, got {len(laws)}")
        for name in laws:
            if name not in known:
                raise did_you_mean(name, known, what="law")
        if len(set(laws)) != len(laws):
            raise ParameterError(f"a law is chosen twice: {', '.join(laws)}")
        object.__setattr__(self, "laws", laws)
        controls = _controls_by_key()
        values = {}
        for key, value in dict(self.values).items():
            if key not in controls:
                raise did_you_mean(key, controls, what="parameter")
            values[key] = controls[key].check(value)
        object.__setattr__(self, "values", values)
        _choice("model", self.model, explorable_models())
        _choice("damper", self.damper, DAMPERS)
        _choice("sensors", self.sensors, SENSOR_CHAINS)
        _choice("evaluation", self.evaluation, EVALUATIONS)
        if self.damper_tau_s is not None:
            if self.damper not in ("lag", "bingham"):
                raise ParameterError(f"damper_tau_s applies to the lag and bingham dampers, "
                                     f"not to {self.damper!r}")
            _positive("damper_tau_s", self.damper_tau_s, high=1.0)
        if self.inverse is not None:
            if self.damper not in ("bingham", "bouc-wen"):
                raise ParameterError(f"inverse applies to the bingham and bouc-wen dampers, "
                                     f"not to {self.damper!r}")
            _choice("inverse", self.inverse, ("continuous", "clipped"))
        typical = {"estimator": self.estimator, "noise_scale": self.noise_scale,
                   "sensor_seed": self.sensor_seed}
        if self.sensors == "perfect" and any(v is not None for v in typical.values()):
            given = ", ".join(k for k, v in typical.items() if v is not None)
            raise ParameterError(f"{given} applies to the typical sensor chain, not to "
                                 "'perfect'")
        if self.estimator is not None:
            _choice("estimator", self.estimator, ESTIMATORS)
        if self.noise_scale is not None:
            _number("noise_scale", self.noise_scale, low=0.0, high=100.0)
        if self.sensor_seed is not None and (isinstance(self.sensor_seed, bool) or
                                             not isinstance(self.sensor_seed, int)):
            raise ParameterError(f"sensor_seed must be a whole number, got {self.sensor_seed!r}")
        _positive("fmin_hz", self.fmin_hz, high=1000.0)
        _positive("fmax_hz", self.fmax_hz, high=1000.0)
        if not self.fmin_hz < self.fmax_hz:
            raise ParameterError(f"fmin_hz ({self.fmin_hz:g}) must be below fmax_hz "
                                 f"({self.fmax_hz:g})")
        if isinstance(self.count, bool) or not isinstance(self.count, int) or \
                not 2 <= self.count <= 400:
            raise ParameterError(f"count must be a whole number in [2, 400], got {self.count!r}")
        _positive("amplitude_m", self.amplitude_m, high=0.1)
        _positive("duration_s", self.duration_s, high=1000.0)
        _positive("dt_s", self.dt_s, high=0.01)
        if self.dt_s > self.duration_s:
            raise ParameterError("dt_s must not exceed duration_s")
        if self.controller_period_s is not None:
            if self.evaluation != "sampled":
                raise ParameterError("controller_period_s needs evaluation 'sampled'")
            _positive("controller_period_s", self.controller_period_s, high=0.1)
            ratio = self.controller_period_s / self.dt_s
            if abs(ratio - round(ratio)) > 1e-9 * ratio:
                raise ParameterError(f"controller_period_s ({self.controller_period_s:g} s) must "
                                     f"be a whole multiple of dt_s ({self.dt_s:g} s)")
        _positive("history_frequency_hz", self.history_frequency_hz, high=1000.0)
        from ..excitation.spectra import list_spectra

        _choice("track", self.track, list_spectra(component="alignment"))
        _positive("speed_kmh", self.speed_kmh, high=MAX_SPEED_KMH)
        if isinstance(self.track_seed, bool) or not isinstance(self.track_seed, int) or \
                self.track_seed < 0:
            raise ParameterError(f"track_seed must be a whole number >= 0, got "
                                 f"{self.track_seed!r}")
        _positive("ride_duration_s", self.ride_duration_s, high=1000.0)
        _number("settle_s", self.settle_s, low=0.0, high=self.ride_duration_s)
        if not self.settle_s < self.ride_duration_s:
            raise ParameterError(f"settle_s ({self.settle_s:g} s) must be below "
                                 f"ride_duration_s ({self.ride_duration_s:g} s)")
        if self.speed_dependent:  # the alignment's wavelengths lie in the track data's
            low, high = speed_band_hz(self.speed_kmh)
            for name in ("fmin_hz", "fmax_hz", "history_frequency_hz"):
                f = getattr(self, name)
                if not low * (1 - 1e-12) <= f <= high * (1 + 1e-12):
                    raise ParameterError(
                        f"{name} ({f:g} Hz): on {self.model}, a sinusoidal alignment at "
                        f"{self.speed_kmh:g} km/h, the track data's wavelengths give "
                        f"{low:.4g}-{high:.4g} Hz")
        self.parameters()  # the set itself must be valid (cmin < cmax, increasing thresholds)

    @property
    def speed_dependent(self) -> bool:
        """Whether the model's equations depend on the speed (the sweep is then a sinusoidal
        alignment run over at :attr:`speed_kmh`, and the modes are those at that speed)."""
        from ..models import get_model

        return bool(get_model(self.model).speed_dependent)

    def value(self, key: str) -> float:
        """The value of the slider ``key`` (its default unless set).

        Parameters
        ----------
        key : str
            A :attr:`ParameterControl.key`.

        Returns
        -------
        float
            The value.
        """
        if key in self.values:
            return self.values[key]
        controls = _controls_by_key()
        if key not in controls:
            raise did_you_mean(key, controls, what="parameter")
        return controls[key].default

    def parameters(self):
        """The parameter set the engine runs: the paper's, with the cached selector
        frequencies, the slider values, the damper model and the sensor chain.

        Returns
        -------
        ParameterSet
            The set (validated).

        Raises
        ------
        ParameterError
            The values do not make a valid set (the set's own message: ``cmin`` above
            ``cmax``, thresholds not increasing ...).
        """
        from ..parameters.sets import DamperModelSpec, SensorSpec

        params = _default_values()
        changes: dict[str, Any] = {}
        for control in parameter_controls():
            if control.key not in self.values:
                continue
            value = self.values[control.key]
            if control.index is None:
                changes[control.field] = value
            else:
                current = list(changes.get(control.field, _field_value(params, control.field)))
                current[control.index] = value
                changes[control.field] = tuple(current)
        if changes:
            params = params.replace(**changes)
        if self.damper != "ideal":
            options: dict[str, Any] = {}
            if self.damper_tau_s is not None:
                options["tau_s"] = float(self.damper_tau_s)
            if self.inverse is not None:
                options["inverse"] = self.inverse
            params = params.replace(damper_model=DamperModelSpec(self.damper, options))
        if self.sensors != "perfect":
            options = {k: v for k, v in (("estimator", self.estimator),
                                         ("noise_scale", self.noise_scale),
                                         ("seed", self.sensor_seed)) if v is not None}
            params = params.replace(sensors=SensorSpec(self.sensors, options))
        return params

    def replace(self, **changes: Any) -> "ExploreState":
        """A copy with fields changed (validated).

        Parameters
        ----------
        **changes
            Fields of :class:`ExploreState`.

        Returns
        -------
        ExploreState
            The new state.
        """
        return dataclasses.replace(self, **changes)

    def to_query(self) -> str:
        """The URL query string of this state (without ``?``): only what differs from the
        default state, floats as ``repr`` (exact).

        Returns
        -------
        str
            E.g. ``law=sh%2Cnew-sh&csky=40000.0``.
        """
        default = ExploreState()
        pairs: list[tuple[str, str]] = []
        if self.laws != default.laws:
            pairs.append(("law", ",".join(self.laws)))
        pairs.extend((k, repr(float(v))) for k, v in sorted(self.values.items()))
        for f in dataclasses.fields(self):
            if f.name in ("laws", "values"):
                continue
            value = getattr(self, f.name)
            if value != getattr(default, f.name):
                pairs.append((f.name, _text(value)))
        return urlencode(pairs)


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def speed_band_hz(speed_kmh: float) -> tuple[float, float]:
    """The frequencies [Hz] at which a sinusoidal alignment run over at ``speed_kmh`` has a
    wavelength inside the track data's window
    (:data:`~raildamp.excitation.alignment.TRACK_WAVELENGTH_WINDOW_M`).

    Parameters
    ----------
    speed_kmh : float
        The speed [km/h].

    Returns
    -------
    (float, float)
        ``V/L_max``, ``V/L_min`` [Hz].
    """
    from ..excitation.alignment import TRACK_WAVELENGTH_WINDOW_M

    v = float(speed_kmh) / 3.6
    return v / TRACK_WAVELENGTH_WINDOW_M[1], v / TRACK_WAVELENGTH_WINDOW_M[0]


def _choice(name: str, value: Any, choices) -> None:
    if value not in choices:
        raise did_you_mean(str(value), choices, what=name)


def _number(name: str, value: Any, *, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise ParameterError(f"{name} must be a finite number, got {value!r}")
    if not low <= value <= high:
        raise ParameterError(f"{name} must lie in [{low:g}, {high:g}], got {value:g}")
    return float(value)


def _positive(name: str, value: Any, *, high: float) -> float:
    number = _number(name, value, low=-math.inf, high=high)
    if not number > 0:
        raise ParameterError(f"{name} must be positive, got {number:g}")
    return number


_FIELD_TYPES = {f.name: f.type for f in dataclasses.fields(ExploreState)}


def state_from_query(query: str) -> ExploreState:
    """The state a URL query string describes (the inverse of :meth:`ExploreState.to_query`).

    Parameters
    ----------
    query : str
        The query string, with or without the leading ``?``; missing keys keep their
        defaults.

    Returns
    -------
    ExploreState
        The validated state.

    Raises
    ------
    ConfigError
        An unknown key, a key given twice or a value that is not a number where one is
        expected.
    ParameterError, UnknownNameError
        A value the state refuses (out of range, unknown law ...).
    """
    if not isinstance(query, str):
        raise ConfigError(f"the query must be text, got {type(query).__name__}")
    pairs = parse_qsl(query.lstrip("?"), keep_blank_values=True, strict_parsing=False)
    seen: set[str] = set()
    changes: dict[str, Any] = {}
    values: dict[str, float] = {}
    controls = _controls_by_key()
    for key, text in pairs:
        if key in seen:
            raise ConfigError(f"{key!r} is given twice in the URL")
        seen.add(key)
        if key == "law":
            changes["laws"] = tuple(p for p in text.split(",") if p)
        elif key in controls:
            values[key] = _parse_float(key, text)
        elif key in _FIELD_TYPES and key != "values":
            changes[key] = _parse(key, text, str(_FIELD_TYPES[key]))
        else:
            raise did_you_mean(key, ["law", *controls, *(k for k in _FIELD_TYPES
                                                          if k not in ("laws", "values"))],
                               what="URL key")
    return ExploreState(values=values, **changes)


def _parse_float(key: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ConfigError(f"{key} must be a number, got {text!r}") from None


def _parse(key: str, text: str, kind: str) -> Any:
    if kind.startswith("bool"):
        if text not in ("0", "1"):
            raise ConfigError(f"{key} must be 0 or 1, got {text!r}")
        return text == "1"
    if kind.startswith("int"):
        try:
            return int(text)
        except ValueError:
            raise ConfigError(f"{key} must be a whole number, got {text!r}") from None
    if kind.startswith("float"):
        return _parse_float(key, text)
    return text
