"""Atomic output: every file raildamp writes goes through a temporary file and a rename,
so an interrupted or failed run never leaves a half-written output behind."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

from .errors import ConfigError

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text", "json_default",
           "write_table", "check_output_path", "os_reason", "OutputFolder", "MANIFEST_NAME",
           "marked_block", "write_marked_block"]


def os_reason(exc: OSError) -> str:
    """The human part of an OS error (``No space left on device``), without errno noise."""
    return exc.strerror or str(exc) or type(exc).__name__


def _probe_writable(folder: Path, shown: str) -> None:
    """Create and remove a temporary file in ``folder``: the only sure test of writing."""
    from .errors import OutputError

    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".raildamp-probe.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(shown, os_reason(exc)) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def check_output_path(path: str | os.PathLike, *, folder: bool = False) -> Path:
    """Refuse, before any work, an output that cannot be written.

    The rule (as ``cp`` has it): the folder that is to hold the output must exist; an
    output *folder* (``folder=True``) is created if missing, but not its parents.

    Raises
    ------
    OutputError
        ``cannot write PATH: REASON`` for an empty path, a missing or non-folder parent,
        a file where a folder is wanted (or the reverse), or a folder that refuses a file.
    """
    from .errors import OutputError

    shown = os.fspath(path)
    if shown == "":
        raise OutputError("''", "empty path (give a file or folder name)")
    target = Path(shown)
    if folder and target.exists():
        if not target.is_dir():
            raise OutputError(shown, "exists and is not a folder")
        _probe_writable(target, shown)
        return target
    if not folder and target.is_dir():
        raise OutputError(shown, "is a folder")
    parent = target.parent
    if not parent.exists():
        # a dangling parent may be a file further up: name the first missing or wrong part
        raise OutputError(shown, f"folder {os.fspath(parent)!r} does not exist" + (
            "" if not _file_on_the_way(parent) else " (a file is in the way)"))
    if not parent.is_dir():
        raise OutputError(shown, f"{os.fspath(parent)!r} is not a folder")
    _probe_writable(parent, shown)
    return target


def _file_on_the_way(path: Path) -> bool:
    for p in path.parents:
        if p.exists():
            return not p.is_dir()
    return False


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    For writers that want a file name (``savefig``, Parquet). On an exception the temporary
    file is removed and ``path`` is untouched; an ``OSError`` (disk full, read-only folder,
    a folder in the way) becomes :class:`~raildamp.errors.OutputError` naming ``path``. The
    file gets the usual permissions
    (``0666 & ~umask``), not ``mkstemp``'s owner-only ones.
    """
    from .errors import OutputError

    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(path, os_reason(exc)) from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            # any OS failure while writing (disk full, a folder in the way): one line
            raise OutputError(path, os_reason(exc)) from None
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())  # a checkpoint must survive more than the process


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8, newlines as given) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


def write_table(path: str | os.PathLike, *, csv_text, json_text) -> None:
    """Write a result as ``.csv`` or ``.json`` by the file's suffix, atomically.

    ``csv_text`` and ``json_text`` are callables returning the text; only the one needed
    runs. Any other suffix raises :class:`~raildamp.errors.ConfigError` before writing.
    """
    from .errors import ConfigError

    suffix = os.path.splitext(str(path))[1].lower()
    writers = {".csv": csv_text, ".json": json_text}
    if suffix not in writers:
        raise ConfigError(f"output file must end in .csv or .json, got {str(path)!r}")
    atomic_write_text(path, writers[suffix]())


def json_default(obj):
    """``json.dumps(default=...)`` for numpy arrays and scalars (anything else: ``str``)."""
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return str(obj)


MANIFEST_NAME = "manifest.json"


class OutputFolder:
    """A folder of outputs that is either one complete run or clearly marked incomplete.

    On entry ``manifest.json`` is rewritten as ``"status": "incomplete"`` (invalidated
    first) and the files the previous run's manifest lists are removed, so no stale output
    of an earlier run stays beside the new ones. Files are written atomically through
    :meth:`write`; on a clean exit the manifest is written last, ``"status": "complete"``,
    with every file and its SHA-256. A run killed half-way leaves ``"incomplete"``. Files
    the manifest does not list (the user's own) are never touched.
    """

    def __init__(self, path: str | os.PathLike, *, command: str):
        self.root = Path(path)
        self.command = command
        self.files: dict[str, str] = {}

    def _manifest(self, status: str) -> None:
        import json

        doc = {"tool": "raildamp", "command": self.command, "status": status,
               "files": dict(sorted(self.files.items()))}
        atomic_write_text(self.root / MANIFEST_NAME, json.dumps(doc, indent=1) + "\n")

    def __enter__(self) -> "OutputFolder":
        import json

        from .errors import OutputError

        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(self.root, os_reason(exc)) from None
        stale: list[str] = []
        with contextlib.suppress(OSError, ValueError, AttributeError):
            old = json.loads((self.root / MANIFEST_NAME).read_text(encoding="utf-8"))
            stale = [str(f) for f in old.get("files", {})]
        self._manifest("incomplete")
        for rel in stale:
            target = (self.root / rel).resolve()
            if self.root.resolve() in target.parents:  # never outside the folder
                with contextlib.suppress(OSError):
                    target.unlink()
        return self

    def write(self, rel: str, data: bytes | str) -> Path:
        """Write ``data`` to ``rel`` (inside the folder) atomically and record it."""
        import hashlib

        path = self.root / rel
        raw = data.encode("utf-8") if isinstance(data, str) else data
        atomic_write_bytes(path, raw)
        self.files[rel] = hashlib.sha256(raw).hexdigest()
        return path

    @contextlib.contextmanager
    def writer(self, rel: str) -> Iterator[Path]:
        """A temporary path for a writer that wants a file name (Parquet, ``savefig``);
        renamed onto ``rel`` and recorded when the block ends without an error."""
        import hashlib

        path = self.root / rel
        with atomic_path(path) as tmp:
            yield tmp
            self.files[rel] = hashlib.sha256(Path(tmp).read_bytes()).hexdigest()

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self._manifest("complete")


def marked_block(text: str, begin: str, end: str) -> str:
    """The part of ``text`` from the line ``begin`` to the line ``end``, both included: a
    generated block in a committed file (the C header's slots, a docs table).

    Parameters
    ----------
    text : str
        The file's text.
    begin, end : str
        The marker lines.

    Returns
    -------
    str
        The block.

    Raises
    ------
    ConfigError
        The markers are missing or out of order.
    """
    start, stop = text.find(begin), text.find(end)
    if start < 0 or stop < start:
        raise ConfigError("the file has no generated block (its marker lines are missing)")
    return text[start:stop + len(end)]


def write_marked_block(path: str | os.PathLike, begin: str, end: str, block: str) -> bool:
    """Replace the marked block of the file at ``path`` by ``block`` (atomically).

    Parameters
    ----------
    path : str or path-like
        The file.
    begin, end : str
        The marker lines (``block`` holds them too).
    block : str
        The new block.

    Returns
    -------
    bool
        Whether the file changed.
    """
    text = Path(path).read_text(encoding="utf-8")
    new = text.replace(marked_block(text, begin, end), block)
    if new == text:
        return False
    atomic_write_text(path, new)
    return True
