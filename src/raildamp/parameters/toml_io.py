"""Read and write :class:`ParameterSet` as TOML (``--params FILE.toml``).

Sections ``[vehicle]``, ``[damper]``, ``[control]`` hold the fields of
:class:`VehicleParameters`, :class:`DamperLimits` and :class:`LawParameters` in SI units;
missing keys keep the paper's defaults; unknown keys are errors with a "did you mean".
``[vehicle]`` also holds the parameters a registered vehicle model declares itself
(:attr:`~raildamp.models.VehicleModel.parameters`; a ``--model-file``'s model once it is
loaded), checked against that declaration (:attr:`ParameterSet.model_parameters`).

``[damper]`` also selects the damper model (:class:`DamperModelSpec`): ``model = "NAME"``
(``ideal``, ``lag``, ``bingham``, ``bouc-wen``), ``inverse`` (``continuous`` or
``clipped``), ``tau_s`` (``lag``; ``bingham``'s command lag), and the model's parameters
in the sub-table ``[damper.bingham]`` or ``[damper.bouc_wen]``, e.g.::

    [damper]
    model = "bouc-wen"
    inverse = "clipped"

    [damper.bouc_wen]
    tolerance = 1e-4   # local error of its sub-steps, relative to z_max
    eta = 150.0        # 1/s

``[sensors]`` selects the sensor chain (:class:`SensorSpec`): ``model`` (``perfect`` or
``typical``), ``estimator``, ``seed``, ``noise_scale`` and the chain's values in SI units
(docs/sensors.md), e.g.::

    [sensors]
    model = "typical"
    estimator = "kalman"
    accel_noise_density_m_s2_rthz = 5e-4
``[full_vehicle]`` holds the full vehicle of the ``full-lateral`` and ``wheelset`` models
(:mod:`raildamp.parameters.full_vehicle`): every value, or ``base = "mpe2019"`` (a
built-in set) and the values that differ from it; a value missing from a table without
``base`` is an error naming it.
"""

from __future__ import annotations

import dataclasses
import os
import re
import tomllib
from pathlib import Path
from typing import Any

from .._io import atomic_write_text
from ..errors import ConfigError, ParameterError, UnknownNameError, did_you_mean
from .full_vehicle import FULL_VEHICLE_UNITS, full_vehicle_from_dict
from .parts import model_parameter_declarations, part_names
from .track import TRACK_UNITS, TrackSpec
from .sets import (DAMPER_TOP_KEYS, PARAMETER_UNITS, DamperLimits, DamperModelSpec,
                   LawParameters, ParameterSet, SensorSpec, VehicleParameters, damper_table_name)

__all__ = ["load_parameters", "save_parameters", "parameters_from_dict", "read_toml",
           "atomic_write_text"]

_SECTIONS = {"vehicle": VehicleParameters, "damper": DamperLimits, "control": LawParameters}

#: Units for the comments of a saved file, in ASCII (``N*s/m``).
_UNITS = {**{k: v.replace("·", "*").replace("²", "^2")
             for k, v in {**FULL_VEHICLE_UNITS, **PARAMETER_UNITS}.items()}, "tau_s": "s",
          **{k: v for k, v in TRACK_UNITS.items() if v != "-"}}


def _damper_model(section: dict[str, Any], base: DamperModelSpec) -> DamperModelSpec:
    """The damper model of a ``[damper]`` table (its ``model``, top-level options and the
    model's sub-table), starting from ``base``'s."""
    tables = {damper_table_name(name): name for name in part_names("damper")}
    given = [k for k, v in section.items() if isinstance(v, dict) and k in tables]
    # one model's table and no `model` key: the table says which model it is
    default = tables[given[0]] if "model" not in section and len(given) == 1 else base.model
    model = str(section.get("model", default)).strip().lower()
    options = dict(base.options) if model == base.model else {}
    options.update({k: section[k] for k in DAMPER_TOP_KEYS if k in section})
    for key, value in section.items():
        if isinstance(value, dict):
            if key not in tables:
                raise ConfigError("[damper] " + str(did_you_mean(key, list(tables),
                                                                 what="damper model table")))
            if tables[key] != model:
                raise ConfigError(f"[damper.{key}] given, but the damper model is {model!r}")
            options.update(value)
    try:
        return DamperModelSpec(model, options)
    except ParameterError as exc:
        raise ParameterError(f"[damper] {exc}") from None


def _sensors(section: Any, base: SensorSpec) -> SensorSpec:
    """The sensor chain of a ``[sensors]`` table, starting from ``base``'s options when it
    names the same chain."""
    if not isinstance(section, dict):
        raise ConfigError("[sensors] must be a table")
    model = str(section.get("model", base.model)).strip().lower()
    options = dict(base.options) if model == base.model else {}
    options.update({k: v for k, v in section.items() if k != "model"})
    for key, value in options.items():
        if isinstance(value, dict):
            raise ConfigError(f"[sensors] {key} must be a value, not a table")
    try:
        return SensorSpec(model, options)
    except (ParameterError, UnknownNameError) as exc:
        raise ConfigError(f"[sensors] {str(exc).removeprefix('sensors: ')}") from None


def parameters_from_dict(data: dict[str, Any], *, base: ParameterSet | None = None) -> ParameterSet:
    """Build a :class:`ParameterSet` from a nested dict, starting from ``base`` (the paper's).

    Parameters
    ----------
    data : dict
        Tables ``vehicle``, ``damper`` and ``control`` as a TOML file has them.
    base : ParameterSet, optional
        The values of the keys not in ``data`` (default the paper's).

    Returns
    -------
    ParameterSet
        The validated parameters.
    """
    base = base or ParameterSet()
    unknown = set(data) - set(_SECTIONS) - {"source", "sensors", "full_vehicle", "law", "track"}
    for key in sorted(unknown):
        raise ConfigError(str(did_you_mean(key, [*_SECTIONS, "law", "sensors", "track",
                                                 "full_vehicle", "source"], what="section")))
    if "law" in data:  # [law.<name>]: a law's own parameters, folded into [control]
        data = {**data, "control": _law_tables(data["law"], data.get("control", {}))}
    kwargs: dict[str, Any] = {}
    if "sensors" in data:
        kwargs["sensors"] = _sensors(data["sensors"], base.sensors)
    if "track" in data:
        kwargs["track"] = _track(data["track"], base.track)
    if "full_vehicle" in data:  # complete, or a built-in ``base = "NAME"`` it overrides
        kwargs["full_vehicle"] = full_vehicle_from_dict(data["full_vehicle"])
    for name, cls in _SECTIONS.items():
        section = data.get(name, {})
        if not isinstance(section, dict):
            raise ConfigError(f"[{name}] must be a table")
        fields = [f.name for f in dataclasses.fields(cls)]
        model_keys: list[str] = []
        if name == "vehicle":  # a model's own parameters sit beside the quarter's
            declared = model_parameter_declarations()
            own = {k: v for k, v in section.items() if k not in fields and k in declared}
            if own:
                try:
                    own = {k: declared[k].validate(v) for k, v in own.items()}
                except ParameterError as exc:
                    raise ParameterError(f"[vehicle] {exc}") from None
                kwargs["model_parameters"] = {**dict(base.model_parameters), **own}
            section = {k: v for k, v in section.items() if k not in own}
            model_keys = sorted(declared)
        if name == "damper":
            model_keys = ["model", *DAMPER_TOP_KEYS]
            kwargs["damper_model"] = _damper_model(section, base.damper_model)
            section = {k: v for k, v in section.items()
                       if k not in model_keys and not isinstance(v, dict)}
        for key in section:
            if key not in fields:
                raise ConfigError(f"[{name}] " + str(did_you_mean(key, fields + model_keys,
                                                                 what="key")))
        try:
            kwargs[name] = dataclasses.replace(getattr(base, name), **section)
        except ParameterError as exc:
            raise ParameterError(f"[{name}] {exc}") from None
    if "source" in data:
        kwargs["source"] = str(data["source"])
    return dataclasses.replace(base, **kwargs)


def _track(section: Any, base: TrackSpec) -> TrackSpec:
    """The ``[track]`` table over ``base``'s values."""
    if not isinstance(section, dict):
        raise ConfigError("[track] must be a table")
    fields = [f.name for f in dataclasses.fields(TrackSpec)]
    for key in section:
        if key not in fields:
            raise ConfigError("[track] " + str(did_you_mean(key, fields, what="key")))
    try:
        return dataclasses.replace(base, **section)
    except ParameterError as exc:
        raise ParameterError(f"[track] {exc}") from None


def _law_tables(tables: Any, control: Any) -> dict[str, Any]:
    """``[control]`` with the values of the ``[law.<name>]`` tables: each key one the law
    reads (its declared parameters), each value given once (two tables, or a table and
    ``[control]``, that set one parameter must agree: the laws share one parameter set)."""
    from ..control import get_law

    if not isinstance(tables, dict) or not isinstance(control, dict):
        raise ConfigError("[law] must hold tables [law.<name>] (a law's name, raildamp laws)")
    merged = dict(control)
    origin = {key: "[control]" for key in control}
    for name, table in tables.items():
        if not isinstance(table, dict):
            raise ConfigError(f"[law] {name} must be a table [law.{name}]")
        law = get_law(name)
        fields = {f.name for f in dataclasses.fields(LawParameters)}
        own = [p for p in law.parameters if p in fields]  # not ks, cs: [vehicle] values
        for key, value in table.items():
            if key not in own:
                raise ConfigError(f"[law.{name}] " + str(did_you_mean(
                    key, own or ["(none: the law has no parameters of its own)"],
                    what="parameter")))
            if key in merged and merged[key] != value:
                raise ConfigError(f"[law.{name}] {key} = {value!r} differs from {origin[key]}'s "
                                  f"{merged[key]!r}: the laws share one value of {key}")
            merged[key] = value
            origin[key] = f"[law.{name}]"
    return merged


def _located(exc: Exception, path: str | os.PathLike, text: str) -> Exception:
    """``exc`` (a message about a section or key of the file) with ``FILE, line N:`` in
    front: the line of the key the message names, else of its section's header."""
    message = str(exc)
    section = re.match(r"\[([\w.-]+)\]", message)
    key = re.search(r"unknown [\w ]+ '([^']+)'", message) or re.match(
        r"(?:\[[\w.-]+\] )?([A-Za-z_][\w-]*)(?:\[\d+\])? ", message)
    line = None
    if "unknown section" in message and key:
        line = _line_of(text, None, key.group(1))
    elif section:
        line = _line_of(text, section.group(1), key.group(1) if key else None)
    where = f"{os.fspath(path)}, line {line}" if line else os.fspath(path)
    return type(exc)(f"{where}: {message}")


def _line_of(text: str, section: str | None, key: str | None) -> int | None:
    """The 1-based line of ``key`` in ``[section]`` (or of the section's header; with no
    section, of the header of a table named ``key``)."""
    current, header_line = "", None
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        header = re.match(r"\[+\s*([^\]]+?)\s*\]+", line)
        if header:
            current = header.group(1).strip()
            if section is None and key is not None and current.split(".")[0] == key:
                return n
            if section is not None and current == section and header_line is None:
                header_line = n
            continue
        if section is not None and key is not None and (
                current == section or current.startswith(section + ".")) and \
                re.match(rf"['\"]?{re.escape(key)}['\"]?\s*=", line):
            return n
    return header_line


def read_toml(path: str | os.PathLike, *, what: str) -> dict[str, Any]:
    """Parse a TOML file; unreadable files and bad TOML raise :class:`ConfigError` naming
    ``what`` kind of file it is."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read {what} file {str(path)!r}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"cannot read {what} file {str(path)!r}: not UTF-8 text (byte "
                          f"{exc.start}); a TOML file is text") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None


def load_parameters(path: str | os.PathLike) -> ParameterSet:
    """Load a parameter TOML file; missing keys keep the paper's defaults.

    Parameters
    ----------
    path : str or path-like
        The TOML file (``[vehicle]``, ``[damper]``, ``[control]``).

    Returns
    -------
    ParameterSet
        The parameters: ``source`` is the file's ``source`` key, or else names the file
        over the built-in set's source.

    Raises
    ------
    ConfigError
        Unreadable file, bad TOML, or an unknown key (with a "did you mean").
    ParameterError
        A value out of range.
    """
    data = read_toml(path, what="parameter")
    if "source" not in data:  # what the file does not set is still the built-in set's
        data = {**data, "source": f"{os.fspath(path)}, over {ParameterSet().source}"}
    try:
        return parameters_from_dict(data)
    except (ConfigError, ParameterError, UnknownNameError) as exc:
        raise _located(exc, path, Path(path).read_text(encoding="utf-8")) from None


def save_parameters(params: ParameterSet, path: str | os.PathLike) -> None:
    """Write ``params`` as TOML, with the unit of each key in a comment.

    Parameters
    ----------
    params : ParameterSet
        The parameters.
    path : str or path-like
        The TOML file (written through a temporary file and a rename).
    """
    lines = ["# raildamp parameter set (SI units)", f"source = {_toml_value(params.source)}", ""]
    for section, values in params.to_dict().items():
        if section == "source":
            continue
        if section == "full_vehicle":
            values = dict(values)
            creep = values.pop("creep")
            values["creep"] = creep  # a sub-table, written after the keys
        lines.append(f"[{section}]")
        tables = {k: v for k, v in values.items() if isinstance(v, dict)}
        for key, value in values.items():
            if key not in tables:
                lines.append(f"{key} = {_toml_value(value)}  # {_UNITS.get(key, '')}".rstrip(
                    " #"))
        lines.append("")
        for key, table in tables.items():  # a damper model's parameters (SI units)
            lines.append(f"[{section}.{key}]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in table.items())
            lines.append("")
    atomic_write_text(path, "\n".join(lines))


def _toml_value(value: Any) -> str:
    import tomli_w

    return tomli_w.dumps({"x": value}).split("=", 1)[1].strip()
