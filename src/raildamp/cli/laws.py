"""``raildamp laws``: the laws, their equations, parameters and defaults.

Everything printed comes from the registry (:func:`raildamp.control.list_laws`) and the
laws' parameter declarations (:func:`raildamp.control.declared_parameters`); ``--json``
prints the same as one JSON document.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

HELP = "list the control laws with their parameters and defaults"

#: Fields every semi-active law reads, and the inputs other sections own (ks, cs).
_LIMITS = ("cmin", "cmax")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("laws", help=HELP, description=HELP)
    p.add_argument("--json", action="store_true",
                   help="print the laws and every parameter's declaration (unit, default, "
                        "valid range and its reason, tune bounds, source) as JSON")
    p.set_defaults(run=run)


def _plain(value: Any) -> Any:
    """A value as JSON has it (tuples as lists; ±inf as strings)."""
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    return value


def laws_catalog() -> dict[str, Any]:
    """The laws and their parameters, as ``raildamp laws --json`` prints them.

    Returns
    -------
    dict
        ``laws`` (name, label, id, equation, references, the parameters read),
        ``vector_laws`` and ``parameters``: each declared parameter's unit, default, valid
        range with its reason, kind, tune bounds, source and the law that declares it, and
        the inputs other sections own (``cmin``, ``cmax``, ``secondary_stiffness``,
        ``secondary_damping``) with their unit, default and range.
    """
    import dataclasses

    from ..control import declared_parameters, list_laws, list_vector_laws
    from ..control._layout import INPUT_SLOTS
    from ..parameters import PARAMETER_UNITS, ParameterSet
    from ..parameters.sets import PARAMETER_RANGES

    defaults = ParameterSet()
    laws = []
    declared_by: dict[str, str] = {}
    for law in list_laws():
        names = list(law.parameters) + (list(_LIMITS) if law.semi_active else [])
        for name in names:
            declared_by.setdefault(name, law.name)
        laws.append({"name": law.name, "label": law.label, "law_id": law.law_id,
                     "paper": law.in_paper, "semi_active": law.semi_active,
                     "equation": law.equation, "references": list(law.references),
                     "components": list(law.components) if law.components else None,
                     "selector": law.selector, "parameters": names})
    vector = [{"name": law.name, "label": law.label, "equation": law.equation,
               "references": list(law.references), "parameters": ["csky", *_LIMITS]}
              for law in list_vector_laws()]
    parameters: dict[str, Any] = {}
    for name, p in declared_parameters().items():
        parameters[name] = {
            "unit": p.unit, "default": _plain(p.default), "description": p.description,
            "low": p.low, "high": p.high, "low_open": p.low_open, "range": p.range_text,
            "reason": p.reason, "kind": p.kind, "schedule": p.schedule or None,
            "none_means": p.none_means or None,
            "tune": (None if p.tune is None else
                     {"scale": p.tune.scale, "low": p.tune.low, "high": p.tune.high}),
            "source": p.source, "declared_by": declared_by.get(name),
        }
    for name, (section, _slot) in INPUT_SLOTS.items():
        low, high = PARAMETER_RANGES[name]
        parameters[name] = {
            "unit": PARAMETER_UNITS[name], "section": section,
            "default": getattr(getattr(defaults, section), name), "low": low, "high": high,
            "kind": "scalar", "tune": None, "source": defaults.source,
        }
    fields = {f.name for f in dataclasses.fields(defaults.control)}
    assert set(declared_parameters()) == fields  # LawParameters is made from them
    return {"laws": laws, "vector_laws": vector, "parameters": parameters}


def _shown(value: Any) -> str:
    if isinstance(value, tuple):
        return ",".join(f"{x:g}" for x in value)
    if value is None:
        return "crossover"
    return f"{value:g}" if isinstance(value, float) else str(value)


def run(args: argparse.Namespace) -> int:
    import dataclasses

    from ..control import declared_parameters, list_laws, list_vector_laws
    from ..parameters import ParameterSet

    if args.json:
        print(json.dumps(laws_catalog(), indent=1, ensure_ascii=False))
        return 0
    params = ParameterSet()
    values: dict[str, Any] = {}
    for section in (params.vehicle, params.damper, params.control):
        values.update(dataclasses.asdict(section))
    for law in list_laws():
        mark = " (paper)" if law.in_paper else ""
        print(f"{law.name:<10} {law.label}{mark}")
        print(f"{'':<10} {law.equation}")
        names = list(law.parameters) + (list(_LIMITS) if law.semi_active else [])
        shown = [f"{n}={_shown(values.get(n))}" for n in names]
        print(f"{'':<10} parameters: {', '.join(shown)}")
        print(f"{'':<10} source: {'; '.join(law.references)}")
    for law in list_vector_laws():  # over every damper at once (two bogies)
        print(f"{law.name:<10} {law.label} (every damper at once: a model with two bogies)")
        print(f"{'':<10} {law.equation}")
        print(f"{'':<10} parameters: csky={params.control.csky:g} (c_y = "
              f"{law.lateral_gain:g}·csky, c_ψ = {law.yaw_gain:g}·csky), "
              f"cmin={params.damper.cmin:g}, cmax={params.damper.cmax:g}")
        print(f"{'':<10} source: {'; '.join(law.references)}")
    print()
    print(f"{'parameter':<22} {'unit':<6} {'valid range':<20} {'tune bounds':<22} description")
    for name, p in declared_parameters().items():
        tune = "-" if p.tune is None else f"{p.tune.scale} {p.tune.low:g}–{p.tune.high:g}"
        print(f"{name:<22} {p.unit:<6} {p.range_text:<20} {tune:<22} {p.description}")
    return 0
