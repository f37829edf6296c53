"""Progress of long commands on stderr: a tqdm bar on a terminal, plain lines in a log.

On a terminal the bar is redrawn at every update. When stderr is not a terminal (a log file,
CI, a pipe) a line is printed at least every ``interval_s`` seconds while the command runs
(from a background thread, so a long compiled batch, which releases the GIL, still gets its
heartbeat), and nothing at all for a command that ends sooner.
"""

from __future__ import annotations

import sys
import threading
import time

__all__ = ["Progress", "progress_bar", "HEARTBEAT_S"]

HEARTBEAT_S = 10.0


def progress_bar(description: str, *, unit: str = "scen", enabled: bool | None = None,
                 interval_s: float = HEARTBEAT_S, stream=None) -> "Progress":
    """A :class:`Progress` on stderr; a bar if it is a terminal (or ``enabled``), else lines."""
    stream = sys.stderr if stream is None else stream
    if enabled is None:
        enabled = bool(getattr(stream, "isatty", lambda: False)())
    return Progress(description, unit=unit, terminal=enabled, interval_s=interval_s,
                    stream=stream)


class Progress:
    """``progress(done, total, **postfix)``; use as a context manager.

    Parameters
    ----------
    description : str
        Shown before the counts (``"tune"``, ``"study"``).
    unit : str
        Name of what ``done`` and ``total`` count.
    terminal : bool
        Draw a tqdm bar (True) or print heartbeat lines every ``interval_s`` seconds.
    interval_s : float
        Longest silence off a terminal [s].
    """

    def __init__(self, description: str, *, unit: str = "scen", terminal: bool = False,
                 interval_s: float = HEARTBEAT_S, stream=None):
        self.description = description
        self.unit = unit
        self.terminal = terminal
        self.interval_s = float(interval_s)
        self._stream = sys.stderr if stream is None else stream
        self._bar = None
        self._done: int | None = None
        self._total: int | None = None
        self._postfix: dict = {}
        self._note = ""
        self._t0 = time.perf_counter()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # -- feeding it -------------------------------------------------------------------------
    @property
    def callback(self):
        """``self`` on a terminal, else None, for callbacks that make the engine split a batch
        into chunks (reporting progress costs a little at every chunk end): off a terminal
        the batch runs whole and the heartbeat lines say it is still running."""
        return self if self.terminal else None

    def __call__(self, done: int, total: int, **postfix) -> None:
        with self._lock:
            self._done, self._total = int(done), int(total)
            self._postfix = postfix
        if self.terminal:
            self._draw()
        else:
            self._start()

    def set_stage(self, description: str, note: str = "") -> None:
        """Show another description (a new stage); the counts restart. ``note`` is added to
        the heartbeat lines from now on (e.g. the last finished stage)."""
        with self._lock:
            self.description = description
            self._done = self._total = None
            self._postfix = {}
            if note:
                self._note = note
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    # -- output -----------------------------------------------------------------------------
    def line(self) -> str:
        """The heartbeat line for the current state."""
        with self._lock:
            elapsed = time.perf_counter() - self._t0
            parts = [f"{self.description.strip()}:"]
            if self._done is not None and self._total:
                parts.append(f"{self._done}/{self._total} {self.unit} "
                             f"({100.0 * self._done / self._total:.0f} %),")
            else:
                parts.append("running,")
            parts.append(f"{elapsed:.0f} s elapsed")
            text = " ".join(parts)
            if self._postfix:
                text += ", " + ", ".join(f"{k} {_fmt(v)}" for k, v in self._postfix.items())
            if self._note:
                text += f" ({self._note})"
        return text

    def _draw(self) -> None:
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=self._total, desc=self.description, unit=self.unit,
                             leave=False, file=self._stream)
        self._bar.total = max(self._total or 0, self._done or 0)
        self._bar.n = self._done or 0
        if self._postfix:
            self._bar.set_postfix({k: _fmt(v) for k, v in self._postfix.items()},
                                  refresh=False)
        self._bar.refresh()

    def _start(self) -> None:
        if self.terminal or self._thread is not None:
            return
        self._thread = threading.Thread(target=self._beat, name="raildamp-progress",
                                        daemon=True)
        self._thread.start()

    def _beat(self) -> None:
        while not self._stop.wait(self.interval_s):
            print(self.line(), file=self._stream, flush=True)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        self._t0 = time.perf_counter()
        self._start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _fmt(value) -> str:
    return f"{value:.5g}" if isinstance(value, float) else str(value)
