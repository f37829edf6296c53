"""Every built-in scalar law in one compiled function, selected by its id at run time.

``c = builtin_law(law_id, d, vr, v_body, a_body, p)`` runs the registered law whose
:attr:`~raildamp.control.ControlLaw.law_id` is ``law_id``, so one engine kernel serves
all of them: running the 11 laws on one model, damper and sensor chain compiles one
kernel, not 11. It is a chain made from the registry (one link per law, each rebound
from :func:`_link_template`); no list of laws is written here. The law id of a scenario
is constant over its run, so the branch is always predicted.

A kernel reads the id from the law's row: :func:`pack_row` puts it in slot
:data:`LAW_ID_SLOT`, after the law's packed parameters, and :func:`law_of_row` is the law
of the five arguments every kernel calls. The chain holds the laws registered when it is
first used (at import, all built-in ones). An unknown id gives NaN (which the engine
clips to ``cmin``); the packing never makes one.
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np

from .._jit import jit, rebind
from ._layout import N_PACKED
from .base import list_laws

__all__ = ["builtin_law", "law_of_row", "pack_row", "LAW_ID_SLOT"]

#: Where the engine puts the law id in a built-in law's row of packed parameters: the
#: slot after the law's own layout (:data:`~raildamp.control._layout.N_PACKED`).
LAW_ID_SLOT = N_PACKED


def _none(law_id, d, vr, v_body, a_body, p):
    """The end of the chain: no law has this id."""
    return math.nan


def _link_template(law_id, d, vr, v_body, a_body, p):
    """One link: this law if the id is its own, else the next link."""
    if law_id == LAW_ID:
        return KERNEL(d, vr, v_body, a_body, p)
    return NEXT(law_id, d, vr, v_body, a_body, p)


LAW_ID = -1
KERNEL = _none
NEXT = _none
BUILTIN = _none


def _row_template(d, vr, v_body, a_body, p):
    """The built-in law whose id is in the row's slot ``LAW_ID_SLOT``."""
    return BUILTIN(int(p[LAW_ID_SLOT]), d, vr, v_body, a_body, p)


_CHAIN: list = []
_ROW: list = []
_LOCK = threading.RLock()  # law_of_row makes the chain under it


def builtin_law():
    """The compiled chain of every registered built-in law (made once per process).

    Returns
    -------
    callable
        ``c = f(law_id, d, vr, v_body, a_body, p)``: a ``forceinline`` numba function
        (a Python function under ``NUMBA_DISABLE_JIT=1``).
    """
    with _LOCK:
        if not _CHAIN:
            jitted = not numba.config.DISABLE_JIT
            link = jit(_none, forceinline=True) if jitted else _none
            for law in reversed(list_laws()):
                py = rebind(_link_template, f"builtin_law_{law.law_id}", LAW_ID=law.law_id,
                            KERNEL=law.kernel, NEXT=link)
                link = jit(py, forceinline=True) if jitted else py
            _CHAIN.append(link)
        return _CHAIN[0]


def law_of_row():
    """``c = f(d, vr, v_body, a_body, p)``: the built-in law whose id the row ``p`` holds in
    slot :data:`LAW_ID_SLOT` (a law's packed parameters with its id after them), for a
    kernel that runs every built-in law (made once per process; ``forceinline``)."""
    with _LOCK:
        if not _ROW:
            py = rebind(_row_template, "builtin_law_of_row", BUILTIN=builtin_law(),
                        LAW_ID_SLOT=LAW_ID_SLOT)
            _ROW.append(py if numba.config.DISABLE_JIT else jit(py, forceinline=True))
        return _ROW[0]


def pack_row(law, params) -> "np.ndarray":
    """A built-in law's packed parameters as a kernel running every built-in law reads
    them: :func:`~raildamp.control.pack_parameters` with the law id in slot
    :data:`LAW_ID_SLOT`."""
    p = law.pack(params)
    row = np.zeros(LAW_ID_SLOT + 1)
    row[:p.size] = p
    row[LAW_ID_SLOT] = law.law_id
    return row
