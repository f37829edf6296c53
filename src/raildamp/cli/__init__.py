"""The ``raildamp`` command line: ``main(argv=None) -> int``.

Each subcommand lives in its own module with ``add_parser(subparsers)`` and ``run(args)``.
Errors raised on purpose (``RaildampError``), bad options and any ``OSError`` while writing
print one line on stderr and exit with code 2, without a traceback; an interrupt (SIGINT)
anywhere, start-up included, prints one line and exits with code 130.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

# raildamp/__init__ has loaded these already; anything slower is imported inside main(),
# where an interrupt is one line (argparse too)
from .._version import __version__
from ..errors import RaildampError

if TYPE_CHECKING:
    import argparse

__all__ = ["main", "entry_point", "install_interrupt_handling", "install_compile_messages"]


def _subcommand_modules() -> list[str]:
    """Every public module of this package is a subcommand (``add_parser``/``run``)."""
    import pkgutil

    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def build_parser() -> "argparse.ArgumentParser":
    import argparse
    import importlib

    class _Parser(argparse.ArgumentParser):
        def __init__(self, *args, **kwargs):
            # no abbreviations: `--damper X` must not silently mean `--damper-tau-s X`
            kwargs.setdefault("allow_abbrev", False)
            super().__init__(*args, **kwargs)

        def error(self, message: str):  # one line, exit code 2
            self.exit(2, f"{self.prog}: error: {message}{self._close_options(message)}\n")

        def _close_options(self, message: str) -> str:
            """``(did you mean --x?)`` for an unrecognised option close to a real one."""
            import difflib

            if not message.startswith("unrecognized arguments:"):
                return ""
            options = [o for o in self._option_string_actions if o.startswith("--")]
            for word in message.split(":", 1)[1].split():
                if word.startswith("--"):
                    close = difflib.get_close_matches(word.split("=")[0], options, n=2,
                                                      cutoff=0.6)
                    if close:
                        return f" (did you mean {' or '.join(close)}?)"
            return ""

    parser = _Parser(prog="raildamp", description="Semi-active suspension control of railway "
                     "vehicles: control laws, a fast batched simulator, metrics.")
    parser.add_argument("--version", action="version", version=f"raildamp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in _subcommand_modules():
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    parser.set_defaults(_commands=sub.choices)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except KeyboardInterrupt:  # also while importing the subcommands or parsing
        return _interrupted()


def entry_point() -> None:
    """The ``raildamp`` program: :func:`main` on ``sys.argv``, then exit with its code.

    After an interrupt the process ends with ``os._exit(130)``: once any C code has seen the
    KeyboardInterrupt (numba's import does), the interpreter would otherwise end itself
    with SIGINT (exit status -2) although the interrupt was handled.
    """
    import os

    install_interrupt_handling()
    install_compile_messages()
    code = main()
    if code == 130:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(130)
    sys.exit(code)


def install_compile_messages(stream=None):
    """On a terminal, say on stderr when a kernel compiles and how long it took ("raildamp:
    compiling the full-lateral model, every built-in law, ideal damper, typical sensors …
    kernel…"), so that a first run never waits in silence; off a terminal nothing is
    printed (``RAILDAMP_JIT_LOG=FILE`` logs every compilation, :mod:`raildamp._jit_cache`).
    Returns the logging handler installed (None off a terminal).
    """
    import logging

    stream = sys.stderr if stream is None else stream
    if not getattr(stream, "isatty", lambda: False)():
        return None

    class _Line(logging.Handler):
        def emit(self, record):
            try:
                from tqdm import tqdm

                tqdm.write(f"raildamp: {record.getMessage()}", file=stream)
            except Exception:  # a message must never stop a run  # noqa: BLE001
                pass

    handler = _Line()
    log = logging.getLogger("raildamp.jit")
    log.setLevel(logging.INFO)
    log.addHandler(handler)
    log.propagate = False
    return handler


def install_interrupt_handling() -> None:
    """Make an interrupt (SIGINT) safe while numba compiles.

    LLVM calls back into Python (llvmlite's object-cache hooks) while numba compiles or loads
    a kernel. A KeyboardInterrupt raised inside such a callback is swallowed by ctypes, the
    callback is left half done and LLVM goes on with what it was given: the interrupt is lost
    and the process can crash later (SIGSEGV). The handler installed here therefore raises
    KeyboardInterrupt only when no llvmlite frame is on the main thread's stack; otherwise it
    asks again shortly (:func:`_thread.interrupt_main`), after the callback has returned.
    An interrupt that some other C callback swallows is raised again the same way.
    A SIGINT that is ignored (a job started in the background) stays ignored.
    """
    import signal

    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_interrupt)
    sys.unraisablehook = _unraisable_interrupt(sys.unraisablehook)


_RETRY_INTERRUPT_S = 0.02


def _on_interrupt(signum, frame) -> None:
    while frame is not None:
        if frame.f_globals.get("__name__", "").startswith("llvmlite"):
            _interrupt_again_soon()
            return
        frame = frame.f_back
    raise KeyboardInterrupt


def _interrupt_again_soon() -> None:
    import _thread
    import threading

    timer = threading.Timer(_RETRY_INTERRUPT_S, _thread.interrupt_main)
    timer.daemon = True
    timer.start()


def _unraisable_interrupt(default):
    """An interrupt that a C callback swallowed ("Exception ignored ...") is raised again in
    the main thread once the callback has returned, so it ends the run as any other.
    Calling ``interrupt_main`` from the hook itself would raise it inside the hook, where it
    is swallowed again; hence the short delay."""
    def hook(unraisable):
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            _interrupt_again_soon()
            return
        default(unraisable)

    return hook


def _interrupted() -> int:
    print("raildamp: interrupted", file=sys.stderr)
    return 130


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:  # said by the command's own parser, which knows its options
            commands = getattr(args, "_commands", {})
            commands.get(getattr(args, "command", None), parser).error(
                f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exc:  # --help, --version, or a one-line usage error (code 2)
        return int(exc.code or 0)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    command = args.command
    if sys.stdout is None:  # started with stdout closed (`>&-`): writing fails in one line
        sys.stdout = _ClosedStream()
    try:
        code = int(args.run(args) or 0)
        sys.stdout.flush()  # a full disk or closed pipe shows here, not at exit
        return code
    except RaildampError as exc:
        return _error(command, str(exc))
    except KeyboardInterrupt:
        return _interrupted()
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except OSError as exc:
        from .._io import os_reason

        where = exc.filename if exc.filename is not None else _stdout_name(exc)
        return _error(command, f"cannot write {where}: {os_reason(exc)}")
    except MemoryError:
        return _error(command, "out of memory; use a smaller size")
    except OverflowError as exc:  # a safety net: values are range-checked where they enter
        return _error(command, f"a number overflowed ({exc}): an option or parameter is far "
                               "outside its physical range")


def _error(command: str, message: str) -> int:
    _silence_stdout()  # what is left in stdout's buffer must not fail again at exit
    print(f"raildamp {command}: error: {message}", file=sys.stderr)
    return 2


class _ClosedStream:
    """What ``sys.stdout`` is when the process started with it closed: every write fails
    with EBADF, which the command reports as one line ("cannot write <stdout>: …"); a
    command that prints nothing is not affected."""

    def write(self, text: str) -> int:
        import errno

        raise OSError(errno.EBADF, "stdout is closed")

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False


def _stdout_name(exc: OSError) -> str:
    return "<stdout>" if exc.errno is not None else "output"


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail (Python's
    advice for a closed pipe; the same holds for a full disk)."""
    import os

    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a captured or replaced stdout
        return
    try:
        sys.stdout.flush()
    except OSError:
        pass
    else:
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    entry_point()
