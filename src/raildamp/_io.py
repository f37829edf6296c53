"""Atomic output: every file raildamp writes goes through a temporary file and a rename,
so an interrupted or failed run never leaves a half-written output behind."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text", "json_default",
           "write_table"]


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    For writers that want a file name (``savefig``, Parquet). On an exception the temporary
    file is removed and ``path`` is untouched. The file gets the usual permissions
    (``0666 & ~umask``), not ``mkstemp``'s owner-only ones.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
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
