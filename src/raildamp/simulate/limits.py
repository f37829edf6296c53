"""Size estimates of a run, and the limits above which the command line refuses it up front.

A run that cannot fit should fail in a second with the estimate, not after minutes in NumPy.
The estimates are deliberately simple upper-bound-ish sums of the arrays a run allocates
(bytes) and of the RK4 steps it takes (scenario-steps: scenarios × steps each); they are
meant to tell 1 GB from 100 GB and a minute from a week, not to be exact.

Limits: memory half of this machine's RAM; :data:`MAX_SCENARIO_STEPS` scenario-steps (several
minutes of the compiled engine on two cores). ``--force`` (``force=True``) runs anyway.
"""

from __future__ import annotations

import os

from ..errors import SizeError

__all__ = ["MAX_SCENARIO_STEPS", "memory_limit_bytes", "check_size", "format_bytes",
           "sweep_bytes", "history_bytes", "controller_history_bytes", "track_bytes",
           "BYTES_PER_OUTPUT_ROW"]

#: Scenario-steps above which a run is refused without ``--force`` (the engine does about
#: 2.5e8 scenario-steps per second on two cores, see README "Speed": about seven minutes).
MAX_SCENARIO_STEPS = 1.0e11

#: Memory of one result row on its way to a file (the row's numbers and its CSV text).
BYTES_PER_OUTPUT_ROW = 600

#: Per scenario, the engine's packed arrays (state, sums, parameters, input index).
_BYTES_PER_SCENARIO = 8 * (8 + 17 + 4 + 8 + 1)


def memory_limit_bytes() -> int:
    """Half of the physical memory (8 GiB if the machine does not say)."""
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        total = 16 << 30
    return int(total // 2)


def format_bytes(n: float) -> str:
    """``n`` bytes as text with a binary unit (``1.5 GiB``)."""
    for unit, size in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def sweep_bytes(n_scenarios: int) -> float:
    """Memory of a batch of ``n_scenarios`` analytic-input scenarios and their output rows."""
    return float(n_scenarios) * (_BYTES_PER_SCENARIO + BYTES_PER_OUTPUT_ROW)


def history_bytes(n_scenarios: int, n_samples: int, n_signals: int = 8) -> float:
    """Memory of recorded histories (or sampled inputs) of ``n_samples`` values each."""
    return 8.0 * n_scenarios * n_samples * n_signals


def controller_history_bytes(n_cases: int, n_samples: int) -> float:
    """Memory of the histories one controller's row of a run records: ``n_cases`` cases of
    ``n_samples`` samples each, as the engine lays them out (its cases padded to whole
    blocks of lanes, every history signal of the quarter path's layout). For the studies
    that split their rows into batches of bounded memory."""
    from ._kernel import LANES, N_HIST  # the engine's own layout stays in the engine

    return 8.0 * (-(-int(n_cases) // LANES) * LANES) * int(n_samples) * N_HIST


def track_bytes(n_points: int, n_components: int) -> float:
    """Memory of a cosine-sum track synthesis: the profile, the cosine parameters and the
    block matrices of the fast uniform-grid evaluation (256 × components, twice)."""
    return 8.0 * (3 * n_points + 3 * n_components + 2 * 256 * n_components + 4 * 2 ** 21)


def check_size(what: str, *, memory_bytes: float = 0.0, scenario_steps: float = 0.0,
               hint: str, force: bool = False) -> None:
    """Refuse a run whose estimate exceeds the limits, unless ``force``.

    Parameters
    ----------
    what : str
        What is estimated, e.g. ``"7 laws × 200 frequencies"``.
    memory_bytes, scenario_steps : float
        The estimates.
    hint : str
        How to make it smaller, e.g. ``"use a smaller --count"``.
    force : bool
        Run anyway (``--force``).

    Raises
    ------
    SizeError
        With the estimate, the limit and the way to proceed.
    """
    if force:
        return
    limit = memory_limit_bytes()
    if memory_bytes > limit:
        raise SizeError(f"{what} needs about {format_bytes(memory_bytes)} of memory, above "
                        f"the limit of {format_bytes(limit)} (half of this machine's RAM); "
                        f"{hint}, or add --force")
    if scenario_steps > MAX_SCENARIO_STEPS:
        raise SizeError(f"{what} is {scenario_steps:.3g} scenario-steps, above the limit of "
                        f"{MAX_SCENARIO_STEPS:.0e} (minutes of computing); {hint}, or add --force")
