"""``raildamp explore``: a local web app to tune a law by hand (the ``explore`` extra)."""

from __future__ import annotations

import argparse
import sys

HELP = "tune a law by hand in the browser (local web app; needs raildamp[explore])"
DESCRIPTION = """\
Start a local web application on 127.0.0.1 and open it in the browser: choose up to four
laws, move their parameters (ranges and units from the laws' declarations) and see the
transmissibility, the r.m.s. response, the time history and the damper's force-velocity
loop of each against passive update at once. The whole state is in the page's URL; "export"
gives the TOML parameter file and the raildamp sweep command that reproduces the page's
numbers. The kernels compile once at start (progress here and in the page). Ctrl-C stops
the server. See docs/explore.md.

example: raildamp explore
         raildamp explore --port 8050 --no-browser
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("explore", help=HELP, description=DESCRIPTION,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--port", type=_port, default=8050,
                   help="port on 127.0.0.1 (default 8050; 0: any free port, printed)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument("--model-file", default=None, metavar="FILE.py",
                   help="a Python file defining VehicleModel instances (MODEL = ...): its "
                        "models join the page's model choice (a file that fails to load is "
                        "reported in the page; the server runs without it)")
    p.set_defaults(run=run)


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port in [0, 65535], got {text!r}")
    return value


def run(args: argparse.Namespace) -> int:
    from ..errors import ConfigError
    from ..explore import EXTRA_HINT, missing_extra

    if missing_extra() is not None:
        raise ConfigError(EXTRA_HINT)
    import logging

    from ..explore.app import create_app
    from ..explore.server import make_server, serve

    logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request

    def say(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    app = create_app(say=say, warm_up=True, model_file=args.model_file)
    server = make_server(app.server, port=args.port)  # before compiling: a busy port fails at once
    app._raildamp["start_warm_up"]()
    try:
        serve(server, open_browser=not args.no_browser)
    except KeyboardInterrupt:  # werkzeug ends serve_forever on it; here in case it does not
        pass
    print("raildamp explore: stopped", file=sys.stderr, flush=True)
    return 0
