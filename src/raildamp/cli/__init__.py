"""The ``raildamp`` command line: ``main(argv=None) -> int``.

Each subcommand lives in its own module with ``add_parser(subparsers)`` and ``run(args)``.
Errors raised on purpose (``RaildampError``) and bad options print one line on stderr and
exit with code 2, without a traceback.
"""

from __future__ import annotations

import argparse
import sys

from .._version import __version__
from ..errors import RaildampError

__all__ = ["main"]


def _subcommand_modules() -> list[str]:
    """Every public module of this package is a subcommand (``add_parser``/``run``)."""
    import pkgutil

    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    import importlib

    parser = _Parser(prog="raildamp", description="Semi-active suspension control of railway "
                     "vehicles: control laws, a fast batched simulator, metrics.")
    parser.add_argument("--version", action="version", version=f"raildamp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in _subcommand_modules():
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a one-line usage error (code 2)
        return int(exc.code or 0)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    try:
        return int(args.run(args) or 0)
    except RaildampError as exc:
        print(f"raildamp {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("raildamp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
