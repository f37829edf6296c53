"""The parts a parameter set names but does not define: damper models and sensor chains.

A :class:`~raildamp.parameters.sets.DamperModelSpec` or
:class:`~raildamp.parameters.sets.SensorSpec` is checked by building the part it names, and
a TOML file's ``[damper.<model>]`` tables are matched against the damper models there are.
The packages that define the parts (:mod:`raildamp.dampers`, :mod:`raildamp.sensors`) sit
above the parameters, so they hand their lookups down: each package's ``__init__`` calls
:func:`provide` when it is imported (``import raildamp`` imports them all), and the
parameter layer imports nothing above itself.
"""

from __future__ import annotations

from typing import Any, Callable

from ..errors import ConfigError

__all__ = ["PART_KINDS", "provide", "build_part", "part_names", "provide_model_parameters",
           "model_parameter_declarations"]

#: The kinds of part, and the package that provides each.
PART_KINDS = {"damper": "raildamp.dampers", "sensors": "raildamp.sensors"}

_LOOKUPS: dict[str, tuple[Callable[..., Any], Callable[[], list[str]]]] = {}


def provide(kind: str, *, build: Callable[..., Any], names: Callable[[], list[str]]) -> None:
    """Register how parts of ``kind`` are built and which names there are.

    Parameters
    ----------
    kind : {"damper", "sensors"}
        The kind of part (:data:`PART_KINDS`).
    build : callable
        ``build(name, **options)`` returns the part, or raises the package's clear error
        for an unknown name or a bad option.
    names : callable
        ``names()`` lists the registered parts' names, in registration order.
    """
    if kind not in PART_KINDS:
        raise ConfigError(f"unknown part kind {kind!r} (known: {', '.join(PART_KINDS)})")
    _LOOKUPS[kind] = (build, names)


def _lookup(kind: str):
    try:
        return _LOOKUPS[kind]
    except KeyError:  # only without `import raildamp` (the package imports every part)
        raise ConfigError(f"no {kind} parts are registered: import {PART_KINDS[kind]} "
                          "first") from None


def build_part(kind: str, name: str, **options) -> Any:
    """The part of ``kind`` called ``name``, built with ``options``.

    Parameters
    ----------
    kind : {"damper", "sensors"}
        The kind of part.
    name : str
        Its registered name.
    **options
        Its options.

    Returns
    -------
    object
        The damper model or the sensor chain.
    """
    return _lookup(kind)[0](name, **options)


def part_names(kind: str) -> list[str]:
    """The registered names of parts of ``kind``.

    Parameters
    ----------
    kind : {"damper", "sensors"}
        The kind of part.

    Returns
    -------
    list of str
        Their names, in registration order.
    """
    return list(_lookup(kind)[1]())


_MODEL_PARAMETERS: list[Callable[[], dict[str, Any]]] = []


def provide_model_parameters(declarations: Callable[[], dict[str, Any]]) -> None:
    """Register how the vehicle models' own parameter declarations are found
    (:mod:`raildamp.models` calls it when imported; its registry changes as model files are
    loaded, so the lookup is called each time).

    Parameters
    ----------
    declarations : callable
        ``declarations()`` returns ``{name: Parameter}`` over every registered model.
    """
    _MODEL_PARAMETERS[:] = [declarations]


def model_parameter_declarations() -> dict[str, Any]:
    """Every registered vehicle model's own declared parameters, by name.

    Returns
    -------
    dict of str to Parameter
        Empty until :mod:`raildamp.models` is imported.
    """
    return _MODEL_PARAMETERS[0]() if _MODEL_PARAMETERS else {}
