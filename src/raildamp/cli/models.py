"""``raildamp models``: the vehicle models, with their states, dampers and outputs."""

from __future__ import annotations

import argparse

HELP = "list the vehicle models with their states, inputs, dampers and outputs"


def add_parser(subparsers) -> None:
    from ._common import add_model_options

    p = subparsers.add_parser("models", help=HELP, description=HELP)
    add_model_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..models import get_model, list_models, load_model_file

    if args.model_file:
        load_model_file(args.model_file)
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
        print("  reference (sweep columns): " + ", ".join(model.reference_outputs))
    return 0
