"""Assembling a :class:`~raildamp.simulate.result.SimulationResult` from a batch's output:
each row's parameters, and the status of a scenario whose sums are not finite.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .columns import OUT_STATUS, STATUS_NONFINITE, STATUS_OK

if TYPE_CHECKING:
    from .result import SimulationResult


def _parameter_dicts(controllers) -> tuple:
    """Each row's parameters as a dict, made once per parameter set (the laws of a study
    group share one, and so share the dict: read-only, as a result's provenance)."""
    made: dict[int, dict] = {}
    for c in controllers:
        if id(c.params) not in made:
            made[id(c.params)] = c.params.to_dict()
    return tuple(made[id(c.params)] for c in controllers)


def _mark_nonfinite(result: SimulationResult, unsummed) -> None:
    """A scenario whose state stayed bounded (status ok) but one of whose summed columns is
    NaN or Inf gets :data:`~raildamp.simulate.columns.STATUS_NONFINITE`: a non-finite
    number is never reported as a result."""
    names = result.layout.names()
    skip = set(unsummed or ()) | {"status", "fail_step"}
    summed = [k for k, name in enumerate(names) if name not in skip]
    with np.errstate(invalid="ignore"):
        finite = np.all(np.isfinite(result.raw[..., summed]), axis=-1)
    status = result.raw[..., OUT_STATUS]
    status[(status == STATUS_OK) & ~finite] = STATUS_NONFINITE
