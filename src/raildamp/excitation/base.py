"""What every excitation provides to the simulation entry point."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PackedExcitation"]


@dataclass(frozen=True)
class PackedExcitation:
    """Plain arrays the kernel reads, one row per excitation case.

    Attributes
    ----------
    kind : ndarray of int64, shape (n_cases,)
        ``EXC_SINE``, ``EXC_CHIRP`` or ``EXC_SAMPLED`` (see ``simulate._kernel``).
    params : ndarray, shape (n_cases, 4)
        (amplitude [m], f0 [Hz], f1 [Hz], chirp duration [s]).
    input_index : ndarray of int64, shape (n_cases,)
        Row of ``inputs`` a sampled case reads.
    inputs : ndarray, shape (n_rows, 2·n_steps + 1)
        Sampled ``yw`` [m] at ``t_k`` and ``t_k + dt/2`` (a (1, 1) dummy if none).
    """

    kind: np.ndarray
    params: np.ndarray
    input_index: np.ndarray
    inputs: np.ndarray
