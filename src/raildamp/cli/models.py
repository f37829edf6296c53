"""``raildamp models``: the vehicle models, with their states, dampers and outputs;
``--params NAME``: one model's parameters with units, defaults, ranges and sources."""

from __future__ import annotations

import argparse

HELP = "list the vehicle models with their states, inputs, dampers and outputs"


def add_parser(subparsers) -> None:
    from ._common import add_model_options

    p = subparsers.add_parser("models", help=HELP, description=HELP)
    add_model_options(p)
    p.add_argument("--params", default=None, metavar="NAME",
                   help="list model NAME's parameters instead: its own (a model file's, set "
                        "in [vehicle] of a --params TOML file) and the [vehicle] or "
                        "[full_vehicle] values it reads, with units, defaults and sources")
    p.set_defaults(run=run)


def _value(value) -> str:
    if isinstance(value, (tuple, list)):
        return ",".join(f"{x:g}" for x in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def print_parameters(model) -> None:
    """Print ``model``'s parameters as ``raildamp laws`` prints the laws' (one line each:
    name, unit, default, valid range, description and source)."""
    from ..parameters import PARAMETER_UNITS, ParameterSet
    from ..parameters.full_vehicle import FULL_VEHICLE_UNITS
    from ..parameters.sets import PARAMETER_RANGES

    defaults = ParameterSet()
    print(f"{model.name}: {model.description}")
    print(f"{'parameter':<24} {'unit':<8} {'default':<12} {'valid range':<22} source")
    for p in model.parameters:
        print(f"{p.name:<24} {p.unit:<8} {_value(p.default):<12} {p.range_text:<22} "
              f"{p.description}; {p.source}")
    for name in model.vehicle_fields:
        low, high = PARAMETER_RANGES[name]
        unit = PARAMETER_UNITS[name]
        print(f"{name:<24} {unit:<8} {_value(getattr(defaults.vehicle, name)):<12} "
              f"{f'[{low:g}, {high:g}] {unit}':<22} [vehicle]: {defaults.source}")
    if model.reads_full_vehicle:
        fv = defaults.full_vehicle
        for name, value in fv.to_dict().items():
            if isinstance(value, dict):
                continue  # the creep table, listed in docs/full-lateral.md
            unit = FULL_VEHICLE_UNITS.get(name, "")
            print(f"{name:<24} {unit:<8} {_value(value):<12} {'':<22} [full_vehicle]: "
                  f"{getattr(fv, 'source', '')}")
    if not (model.parameters or model.vehicle_fields or model.reads_full_vehicle):
        print("(it declares no parameters)")


def run(args: argparse.Namespace) -> int:
    from ..models import get_model, list_models, load_model_file

    if args.model_file:
        load_model_file(args.model_file)
    if args.params:
        print_parameters(get_model(args.params))
        return 0
    models = [get_model(args.model)] if args.model else list_models()
    for i, model in enumerate(models):
        if i:
            print()
        print(f"{model.name}: {model.description}")
        print("  states:  " + ", ".join(f"{s.name} [{s.unit}]" for s in model.states))
        print("  inputs:  " + ", ".join(f"{t.name} (at {t.position_m:g} m)" for t in model.inputs))
        print("  dampers: " + ", ".join(d.name for d in model.dampers))
        print("  outputs: " + ", ".join(f"{s.name} [{s.unit}]" for s in model.output_signals))
        if model.measurement_signals:
            print("  measurements: " + ", ".join(f"{s.name} [{s.unit}]"
                                                 for s in model.measurement_signals))
        if model.parameters:
            print("  parameters: " + ", ".join(f"{p.name} [{p.unit}]" for p in model.parameters)
                  + f" (raildamp models --params {model.name})")
        print("  reference (sweep columns): " + ", ".join(model.reference_outputs))
    return 0
