"""A tuning run's checkpoint and its folder lock: what makes a run resumable and exclusive.

After each generation a checkpoint (every evaluation so far and the run's state, as data:
one ``.npz`` of arrays with the state as JSON text, read with ``allow_pickle=False``) is
written atomically to ``checkpoint.npz``; running the same configuration again continues
from it (a checkpoint of another configuration hash is refused, naming what differs).
Checkpoints of earlier raildamp versions were pickles (``checkpoint.pkl``); they are
refused, never loaded (a pickle can run code). A run holds an exclusive lock on
``tune.lock`` in its folder (``fcntl.flock``), so a second run on the same folder stops
with the holder's PID.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .tune_config import _FORMAT, TuneConfig

__all__ = ["read_checkpoint", "check_resumable", "CHECKPOINT_NAME", "LEGACY_CHECKPOINT_NAME",
           "LOCK_NAME"]

CHECKPOINT_NAME = "checkpoint.npz"
LEGACY_CHECKPOINT_NAME = "checkpoint.pkl"
LOCK_NAME = "tune.lock"


def _encode_state(state: dict) -> bytes:
    """The run state as an ``.npz``: the evaluations as arrays, the rest as JSON text."""
    records = state["records"]
    meta = {k: v for k, v in state.items() if k != "records"}
    arrays = {
        "state_json": np.frombuffer(json.dumps(meta, allow_nan=True).encode(), dtype=np.uint8),
        "evaluation": np.array([r["evaluation"] for r in records], dtype=np.int64),
        "generation": np.array([r["generation"] for r in records], dtype=np.int64),
        "objective": np.array([r["objective"] for r in records], dtype=float),
        "diverged": np.array([r["diverged"] for r in records], dtype=bool),
        "x": np.array([r["x"] for r in records], dtype=float),
        "values": np.array([r["values"] for r in records], dtype=float),
    }
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def read_checkpoint(path) -> dict:
    """The state a checkpoint holds (data only: never unpickles anything).

    Raises
    ------
    ConfigError
        If the file is not a raildamp checkpoint of this format.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(z["state_json"].tobytes().decode("utf-8"))
            cols = {k: z[k] for k in ("evaluation", "generation", "objective", "diverged",
                                      "x", "values")}
    except (OSError, ValueError, KeyError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path} is not a readable raildamp checkpoint ({exc}); "
                          f"use another --out or --restart") from None
    if not isinstance(meta, dict) or meta.get("format") != _FORMAT:
        raise ConfigError(f"{path} is not a raildamp tune checkpoint of this version; "
                          f"use another --out or --restart")
    meta["records"] = [
        {"evaluation": int(e), "generation": int(g), "objective": float(o),
         "diverged": bool(d), "x": np.array(x, dtype=float), "values": [float(v) for v in vals]}
        for e, g, o, d, x, vals in zip(*(cols[k].tolist() if k != "x" else cols[k]
                                         for k in ("evaluation", "generation", "objective",
                                                   "diverged", "x", "values")))]
    return meta


def _load_checkpoint(out_dir: Path, config: TuneConfig) -> dict | None:
    legacy = out_dir / LEGACY_CHECKPOINT_NAME
    if legacy.exists():
        raise ConfigError(f"{legacy} is a checkpoint of an older raildamp, a pickle: it is not "
                          f"loaded (a pickle can run code); use --restart to start over (it is "
                          f"then deleted) or another --out")
    path = out_dir / CHECKPOINT_NAME
    if not path.exists():
        return None
    state = read_checkpoint(path)
    if state["config_hash"] != config.config_hash():
        old = state["config"]
        new = json.loads(json.dumps(config.identity()))  # tuples as JSON lists, as stored
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        raise ConfigError(f"{out_dir} holds a checkpoint of a different tuning configuration "
                          f"(differs in: {', '.join(diff)}); use another --out, the same "
                          f"options, or --restart to discard it")
    return state


@contextlib.contextmanager
def _folder_lock(out_dir: Path):
    """Hold an exclusive ``flock`` on ``out_dir/tune.lock`` (which names the holder's PID)."""
    import fcntl

    from .._io import os_reason
    from ..errors import OutputError

    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(out_dir / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise OutputError(out_dir, os_reason(exc)) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
            raise ConfigError(f"{out_dir} is in use by another raildamp tune (PID {holder}); "
                              f"wait for it to finish or use another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock; the file stays (unlinking it would race)


def check_resumable(config: TuneConfig, out_dir) -> bool:
    """True if ``out_dir`` holds a checkpoint of ``config``; raise if of another one.

    Raises
    ------
    ConfigError
        If the checkpoint belongs to a different configuration (the message names the
        differing keys) or is not a raildamp checkpoint.
    """
    return _load_checkpoint(Path(out_dir), config) is not None
