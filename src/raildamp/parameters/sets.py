"""Validated, immutable parameter sets in SI units.

The default set is the paper's (Shiao & Huynh 2024, Table 1, with the readings of the
project's spec for the values the paper leaves open). The laws' fields
(:class:`LawParameters`) are made from the declarations in the laws' modules
(:mod:`raildamp.control`). Every field is stored in SI units:
kg, N/m, N·s/m, m/s, Hz. Use :func:`dataclasses.replace` (or :meth:`ParameterSet.replace`)
to derive variants; construction validates.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from ..control._layout import MAX_REGIONS, declared_parameters
from ..declarations import check_schedule, number
from ..errors import ParameterError
from .full_vehicle import FullVehicleParameters, builtin_full_vehicle
from .parts import build_part
from .track import TrackSpec

__all__ = [
    "PARAMETER_UNITS",
    "PARAMETER_RANGES",
    "VehicleParameters",
    "DamperLimits",
    "DamperModelSpec",
    "SensorSpec",
    "LawParameters",
    "ParameterSet",
    "shiao_huynh_2024",
    "MAX_REGIONS",
]

#: SI unit of every parameter field, for labels and tables ("-": dimensionless); the laws'
#: come from their declarations.
PARAMETER_UNITS = {
    "carbody_mass": "kg", "bogie_mass": "kg", "secondary_stiffness": "N/m",
    "secondary_damping": "N·s/m", "primary_stiffness": "N/m", "cmin": "N·s/m",
    "cmax": "N·s/m", **{name: p.unit for name, p in declared_parameters().items()},
}

#: The range ``[low, high]`` of each vehicle and damper-limit value (units as
#: :data:`PARAMETER_UNITS`). Far wider than any railway vehicle's (a quarter carbody is
#: 5-15 t); outside it the numbers stop being a vehicle, and intermediate products (``k/m``)
#: overflow or lose every digit.
PARAMETER_RANGES = {
    "carbody_mass": (1.0, 1e7), "bogie_mass": (1.0, 1e7),
    "secondary_stiffness": (1.0, 1e15), "secondary_damping": (0.0, 1e12),
    "primary_stiffness": (1.0, 1e15), "cmin": (0.0, 1e12), "cmax": (1.0, 1e12),
}


def _positive(name: str, value: float) -> float:
    value = number(name, value)
    if not value > 0.0:
        raise ParameterError(f"{name} must be positive, got {value!r}")
    return value


def _non_negative(name: str, value: float) -> float:
    value = number(name, value)
    if value < 0.0:
        raise ParameterError(f"{name} must be non-negative, got {value!r}")
    return value


def _in_range(name: str, value: float) -> float:
    """``value`` checked against :data:`PARAMETER_RANGES` (after its sign check)."""
    low, high = PARAMETER_RANGES[name]
    if not low <= value <= high:
        raise ParameterError(f"{name} must lie in [{low:g}, {high:g}] {PARAMETER_UNITS[name]}, "
                             f"got {value!r}")
    return value


def _plain_list(v: tuple) -> list:
    """A tuple (of numbers or tuples) as lists."""
    return [_plain_list(x) if isinstance(x, tuple) else x for x in v]


@dataclass(frozen=True)
class VehicleParameters:
    """Quarter-vehicle lateral parameters (paper Table 1), SI units.

    Parameters
    ----------
    carbody_mass : float
        Quarter mass of the carbody ``mc`` [kg].
    bogie_mass : float
        Half mass of the bogie ``mb`` [kg].
    secondary_stiffness : float
        Secondary lateral stiffness ``ks`` [N/m].
    secondary_damping : float
        Secondary lateral damping of the passive suspension ``cs`` [N·s/m].
    primary_stiffness : float
        Primary lateral stiffness ``kp`` [N/m].
    """

    carbody_mass: float = 9308.0
    bogie_mass: float = 1981.0
    secondary_stiffness: float = 9.0e5
    secondary_damping: float = 2.0e4
    primary_stiffness: float = 15.69e6

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            check = _non_negative if f.name == "secondary_damping" else _positive
            object.__setattr__(self, f.name,
                               _in_range(f.name, check(f.name, getattr(self, f.name))))


@dataclass(frozen=True)
class DamperLimits:
    """Range of the semi-active (MR) damping coefficient, SI units.

    Parameters
    ----------
    cmin : float
        Coefficient with no field applied [N·s/m] (paper: 3333).
    cmax : float
        Coefficient at full field [N·s/m] (paper: 50000).
    """

    cmin: float = 3333.0
    cmax: float = 50000.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "cmin", _in_range("cmin", _non_negative("cmin", self.cmin)))
        object.__setattr__(self, "cmax", _in_range("cmax", _positive("cmax", self.cmax)))
        if self.cmin > self.cmax:
            raise ParameterError(
                f"cmin must not exceed cmax, got cmin={self.cmin!r} > cmax={self.cmax!r} N·s/m"
            )


class _PartSpec:
    """What :class:`DamperModelSpec` and :class:`SensorSpec` share: a registered part's
    name and options, sorted into a hashable tuple and validated by building the part."""

    model: str
    options: Any
    _what: ClassVar[str] = "part"
    _default: ClassVar[str] = ""

    def __post_init__(self) -> None:
        options = self.options
        if isinstance(options, dict):
            options = tuple(options.items())
        try:
            options = tuple(sorted((str(k), v) for k, v in options))
        except (TypeError, ValueError):
            raise ParameterError(f"{self._what} options must be name = value pairs, got "
                                 f"{self.options!r}") from None
        object.__setattr__(self, "options", options)
        if self.model == self._default and not options:
            return  # the paper's part, as it is: nothing to check (models build this early)
        part = self.build()  # validates the name and every option
        object.__setattr__(self, "model", part.name)

    def build(self) -> Any:
        """The part this spec describes (each spec class builds its own kind)."""
        raise NotImplementedError

    @property
    def is_default(self) -> bool:
        """True for the paper's part (ideal damper, perfect sensors) without options."""
        return self.model == self._default and not self.options

    def to_dict(self) -> dict[str, Any]:
        """``{"model": ..., **options}``, as the part's table of a TOML file."""
        return {"model": self.model, **dict(self.options)}


@dataclass(frozen=True)
class DamperModelSpec(_PartSpec):
    """Which damper model turns the laws' coefficient into a force, with its options.

    A plain, hashable description (it travels with the parameter set to Dask workers and
    into results); :meth:`build` makes the :class:`~raildamp.dampers.DamperModel`. In a
    parameter TOML: ``[damper] model = "NAME"``, ``inverse``, ``tau_s`` and the model's
    parameters in ``[damper.bingham]`` or ``[damper.bouc_wen]`` (SI units).

    Parameters
    ----------
    model : str
        ``ideal`` (default), ``lag``, ``bingham``, ``bouc-wen`` or a registered damper.
    options : dict or tuple of (name, value) pairs
        The model's options (e.g. ``tau_s``, ``inverse``, ``c0a``), validated by building
        the damper.
    """

    model: str = "ideal"
    options: tuple | dict = ()  # stored as sorted (name, value) pairs
    _what: ClassVar[str] = "damper"
    _default: ClassVar[str] = "ideal"

    def build(self):
        """The damper model this spec describes."""
        return build_part("damper", self.model, **dict(self.options))


@dataclass(frozen=True)
class SensorSpec(_PartSpec):
    """Which sensor chain stands between the vehicle and the law, with its options.

    A plain, hashable description, like :class:`DamperModelSpec`; :meth:`build` makes the
    :class:`~raildamp.sensors.SensorChain`. In a parameter TOML: ``[sensors] model =
    "typical"``, ``estimator``, ``seed``, ``noise_scale`` and the chain's values in SI
    units (docs/sensors.md).

    Parameters
    ----------
    model : str
        ``perfect`` (default) or ``typical``.
    options : dict or tuple of (name, value) pairs
        The chain's options, validated by building it.
    """

    model: str = "perfect"
    options: tuple | dict = ()  # stored as sorted (name, value) pairs
    _what: ClassVar[str] = "sensor"
    _default: ClassVar[str] = "perfect"

    def build(self):
        """The sensor chain this spec describes."""
        return build_part("sensors", self.model, **dict(self.options))


def _law_parameters_post_init(self) -> None:
    """Validate each declared field (range, reason) and each schedule (sizes, order)."""
    declared = declared_parameters()
    for name, parameter in declared.items():
        object.__setattr__(self, name, parameter.validate(getattr(self, name)))
    for name, parameter in declared.items():
        if parameter.kind == "gains":
            check_schedule(parameter, getattr(self, name), declared[parameter.schedule],
                           getattr(self, parameter.schedule))


def _law_parameters_doc() -> str:
    """The class docstring, one entry per declared field (numpydoc)."""
    lines = ["Parameters of the control-law family, SI units.", "",
             "Made from the declarations in the laws' modules (``raildamp laws`` lists them",
             "with their laws, ranges and sources).", "", "Parameters", "----------"]
    for name, p in declared_parameters().items():
        kind = "float" if p.kind == "scalar" else "tuple of float"
        lines.append(f"{name} : {kind}{' or None' if p.none_means else ''}")
        text = f"{p.description[0].upper()}{p.description[1:]} [{p.unit}], in {p.range_text}"
        text = text.replace("|", "\\|")  # |ẏ1| is not a reST substitution
        default = "None" if p.default is None else repr(p.default)
        lines.append(f"    {text}; default {default}"
                     + (f" (None: the {p.none_means})." if p.none_means else "."))
    return "\n".join(lines) + "\n"


if TYPE_CHECKING:
    class LawParameters:
        """Parameters of the control-law family (made at import from the declarations)."""

        __dataclass_fields__: ClassVar[dict[str, Any]]

        def __init__(self, **values: Any) -> None: ...

        def __getattr__(self, name: str) -> Any: ...
else:
    LawParameters = dataclasses.make_dataclass(
        "LawParameters",
        [(name, Any, field(default=p.default)) for name, p in declared_parameters().items()],
        frozen=True, namespace={"__post_init__": _law_parameters_post_init,
                                "__doc__": _law_parameters_doc(), "__module__": __name__},
    )


@dataclass(frozen=True)
class ParameterSet:
    """Vehicle, damper and law parameters together, with a citation of their source.

    Attributes
    ----------
    vehicle : VehicleParameters
        Masses [kg], stiffnesses [N/m] and the passive damping [N·s/m] (Table 1).
    damper : DamperLimits
        ``cmin``, ``cmax`` [N·s/m] of the semi-active damper.
    control : LawParameters
        The laws' gains, schedules and selector frequencies.
    damper_model : DamperModelSpec
        The damper model (default ``ideal``, the paper's).
    sensors : SensorSpec
        The sensor chain between the vehicle and the law (default ``perfect``, the
        paper's); ``[sensors]`` in TOML (docs/sensors.md).
    full_vehicle : FullVehicleParameters
        The full vehicle of the ``full-lateral`` and ``wheelset`` models (default the
        built-in set ``mpe2019``); ``[full_vehicle]`` in TOML (docs/full-lateral.md).
    track : TrackSpec
        The track of a ride (``[track]`` in TOML; ``raildamp ride``'s track options override
        it).
    model_parameters : tuple of (str, float)
        Values of parameters a vehicle model declares itself
        (:attr:`~raildamp.models.VehicleModel.parameters`, e.g. a user model's wheelset
        mass), by name, SI units; in TOML, the ``[vehicle]`` keys that are not
        :class:`VehicleParameters` fields. The model checks them against its declarations
        when it runs (a value for a parameter it does not declare is an error); missing
        ones take the model's defaults.
    source : str
        Where the numbers come from.
    """

    vehicle: VehicleParameters = field(default_factory=VehicleParameters)
    damper: DamperLimits = field(default_factory=DamperLimits)
    control: LawParameters = field(default_factory=LawParameters)
    #: The damper model (default ``ideal``, the paper's); ``[damper] model`` in TOML.
    damper_model: DamperModelSpec = field(default_factory=DamperModelSpec)
    #: The sensor chain (default ``perfect``, the paper's); ``[sensors]`` in TOML.
    sensors: SensorSpec = field(default_factory=SensorSpec)
    #: The full vehicle (``full-lateral`` and ``wheelset`` models); ``[full_vehicle]`` in
    #: TOML; default the built-in set ``mpe2019`` (:mod:`raildamp.parameters.full_vehicle`).
    full_vehicle: FullVehicleParameters = field(default_factory=builtin_full_vehicle)
    #: The track of a ride (``[track]`` in TOML).
    track: TrackSpec = field(default_factory=TrackSpec)
    #: A vehicle model's own parameters by name (``[vehicle]`` keys beyond the quarter's).
    model_parameters: tuple | dict = ()  # stored as sorted (name, value) pairs
    source: str = "Shiao & Huynh (2024), Appl. Sci. 14(24) 11680, Table 1; raildamp readings"

    def __post_init__(self) -> None:
        for name, cls in (("vehicle", VehicleParameters), ("damper", DamperLimits),
                          ("control", LawParameters)):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(f"{name} must be a {cls.__name__}")
        spec = self.damper_model
        if isinstance(spec, (str, dict)):
            spec = DamperModelSpec(spec) if isinstance(spec, str) else DamperModelSpec(
                spec.get("model", "ideal"), {k: v for k, v in spec.items() if k != "model"})
            object.__setattr__(self, "damper_model", spec)
        if not isinstance(spec, DamperModelSpec):
            raise ParameterError("damper_model must be a DamperModelSpec")
        chain = self.sensors
        if isinstance(chain, (str, dict)):
            chain = SensorSpec(chain) if isinstance(chain, str) else SensorSpec(
                chain.get("model", "perfect"), {k: v for k, v in chain.items() if k != "model"})
            object.__setattr__(self, "sensors", chain)
        if not isinstance(chain, SensorSpec):
            raise ParameterError("sensors must be a SensorSpec")
        if not isinstance(self.full_vehicle, FullVehicleParameters):
            raise ParameterError("full_vehicle must be a FullVehicleParameters")
        if isinstance(self.track, dict):
            object.__setattr__(self, "track", TrackSpec(**self.track))
        if not isinstance(self.track, TrackSpec):
            raise ParameterError("track must be a TrackSpec")
        values = self.model_parameters
        if isinstance(values, dict):
            values = tuple(values.items())
        try:
            pairs = tuple(sorted((str(k), number(f"[vehicle] {k}", v)) for k, v in values))
        except (TypeError, ValueError) as exc:
            if isinstance(exc, ParameterError):
                raise
            raise ParameterError(f"model_parameters must be name = value pairs, got "
                                 f"{self.model_parameters!r}") from None
        quarter = {f.name for f in dataclasses.fields(VehicleParameters)}
        for name, _ in pairs:
            if name in quarter:
                raise ParameterError(f"model_parameters: {name} is a field of [vehicle] "
                                     "(VehicleParameters), not a model's own parameter")
        object.__setattr__(self, "model_parameters", pairs)

    def replace(self, **changes: Any) -> "ParameterSet":
        """Return a copy with fields changed, by section or by field name.

        ``params.replace(cmax=4e4, alpha=(1, 2, 6, 8))`` finds each name in the section
        that has it; unknown names raise :class:`ParameterError` with a hint.
        """
        sections: dict[str, dict[str, Any]] = {"vehicle": {}, "damper": {}, "control": {}}
        top: dict[str, Any] = {}
        for key, value in changes.items():
            if key in ("vehicle", "damper", "control", "source", "damper_model", "sensors",
                       "full_vehicle", "model_parameters", "track"):
                top[key] = value
                continue
            for sec in sections:
                if key in {f.name for f in dataclasses.fields(getattr(self, sec))}:
                    sections[sec][key] = value
                    break
            else:
                from ..errors import did_you_mean

                raise ParameterError(str(did_you_mean(key, self.field_names(), what="parameter")))
        new = dataclasses.replace(self, **top)
        for sec, upd in sections.items():
            if upd:
                new = dataclasses.replace(new, **{sec: dataclasses.replace(getattr(new, sec), **upd)})
        return new

    def field_names(self) -> list[str]:
        """All parameter names, section by section."""
        return [f.name for sec in (self.vehicle, self.damper, self.control)
                for f in dataclasses.fields(sec)]

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (tuples as lists, ``None`` left out), as written to TOML; a
        damper model other than the default adds ``model`` and its options to ``damper``
        (the model's parameters in a sub-table named after it, as in TOML); a full vehicle
        other than the default set adds ``full_vehicle`` (every value)."""
        out: dict[str, Any] = {"source": self.source}
        for sec in ("vehicle", "damper", "control"):
            section = getattr(self, sec)  # flat: numbers, None and tuples of numbers
            d = {f.name: getattr(section, f.name) for f in dataclasses.fields(section)}
            out[sec] = {k: (_plain_list(v) if isinstance(v, tuple) else v)
                        for k, v in d.items() if v is not None}
        if not self.damper_model.is_default:
            out["damper"].update(damper_model_table(self.damper_model))
        if not self.sensors.is_default:
            out["sensors"] = self.sensors.to_dict()
        if self.full_vehicle != builtin_full_vehicle():
            out["full_vehicle"] = self.full_vehicle.to_dict()
        out["vehicle"].update(dict(self.model_parameters))
        if not self.track.is_default:
            out["track"] = self.track.to_dict()
        return out


#: Options of a damper model written at the top of ``[damper]`` (the rest go in its
#: sub-table, ``[damper.bouc_wen]`` for ``bouc-wen``).
DAMPER_TOP_KEYS = ("inverse", "tau_s")


def damper_table_name(model: str) -> str:
    """The sub-table of ``[damper]`` that holds a model's parameters."""
    return model.replace("-", "_")


def damper_model_table(spec: DamperModelSpec) -> dict[str, Any]:
    """``model``, the top-level options and the sub-table of a spec, as in TOML."""
    opts = dict(spec.options)
    table: dict[str, Any] = {"model": spec.model}
    table.update({k: opts.pop(k) for k in DAMPER_TOP_KEYS if k in opts})
    if opts:
        table[damper_table_name(spec.model)] = opts
    return table


def shiao_huynh_2024() -> ParameterSet:
    """The paper's parameter set (Table 1) with raildamp's readings of α, β and the
    thresholds (docs/readings.md).

    Returns
    -------
    ParameterSet
        Table 1 of the paper, with the defaults of ``docs/readings.md``.

    References
    ----------
    .. [1] Shiao, Y.; Huynh, T.-H. New Mixed Skyhook and Displacement–Velocity Control for
       Improving the Effectiveness of Vibration Isolation in the Lateral Suspension System of
       a Railway Vehicle. Appl. Sci. 2024, 14(24), 11680. doi:10.3390/app142411680
    """
    return ParameterSet()
