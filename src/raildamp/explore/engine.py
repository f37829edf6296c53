"""The engine of ``raildamp explore``: the page's calls, one at a time, superseded ones dropped.

The calls are those of :mod:`.answer` (:func:`compute`: a state in, the numbers of every view
out), :mod:`.ride` (:func:`ride_comfort`), :mod:`.modes` (the linear views) and
:func:`recompute_selector` (a crossover); :func:`warm_up` compiles their kernels at start.
:class:`Engine` serialises the calls (one compiled batch at a time: numba's thread pool is
not re-entrant) and drops superseded work: each change of a page takes a ticket, and a call
whose ticket is no longer its page's latest stops at its next chunk (:class:`Superseded`) and
returns nothing, so a stale result never overwrites a newer one. The names of those modules
are re-exported here.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

from ..errors import RaildampError
from .answer import HISTORY_PERIODS as HISTORY_PERIODS, Answer as Answer, compute as compute
from .modes import STABILITY_SPEEDS_KMH as STABILITY_SPEEDS_KMH
from .modes import linear_modes as linear_modes, stability_curve as stability_curve
from .ride import RIDE_METRICS as RIDE_METRICS, ride_comfort as ride_comfort
from .state import ExploreState, selectable_laws
from .table import REFERENCE_LAW as REFERENCE_LAW, TABLE_METRICS as TABLE_METRICS
from .table import best_laws as best_laws, law_table as law_table

__all__ = ["REFERENCE_LAW", "TABLE_METRICS", "RIDE_METRICS", "Answer", "Superseded", "Engine",
           "compute", "ride_comfort", "linear_modes", "stability_curve", "STABILITY_SPEEDS_KMH",
           "law_table", "best_laws", "recompute_selector", "warm_up", "HISTORY_PERIODS"]


class Superseded(RaildampError):
    """A newer change of the same page arrived; this call's result is not wanted."""


def recompute_selector(state: ExploreState, selector: str) -> float:
    """The crossover of a mixed law's component laws under the state's parameters (the
    one policy of :mod:`raildamp.studies.selector`: the paper's protocol).

    Parameters
    ----------
    state : ExploreState
        The current setting.
    selector : {"fc_hz", "fcn_hz"}
        The selector frequency to recompute.

    Returns
    -------
    float
        The crossover [Hz].

    Raises
    ------
    ParameterError
        No crossover in the protocol's band (the selector module's message).
    """
    from ..control import get_law, list_laws
    from ..errors import ParameterError
    from ..studies.selector import PAPER_SELECTOR_FREQUENCIES_HZ, resolve_selector_frequencies

    if selector not in PAPER_SELECTOR_FREQUENCIES_HZ:
        raise ParameterError(f"{selector!r} is not a selector frequency set by a crossover "
                             f"({', '.join(PAPER_SELECTOR_FREQUENCIES_HZ)} are)")
    users = [l for l in list_laws() if l.selector == selector]
    params = state.parameters().replace(**{selector: None})
    resolved, _ = resolve_selector_frequencies([get_law(users[0].name)], params,
                                               model=state.model)
    return float(getattr(resolved.control, selector))


def warm_up(*, say: Callable[[str], None] = lambda text: None) -> float:
    """Compile (or load from numba's cache) the kernels the page runs: the sweep and the
    history kernels of every built-in law on the default setting.

    Parameters
    ----------
    say : callable
        Called with a line of progress.

    Returns
    -------
    float
        The time it took [s].
    """
    t0 = time.perf_counter()
    laws = [REFERENCE_LAW, *selectable_laws()]
    state = ExploreState()
    from ..excitation import SteppedSine, frequency_grid
    from ..simulate import simulate

    params = state.parameters()
    say(f"compiling the sweep kernels of {len(laws)} laws (once; cached on disk)")
    simulate(laws, SteppedSine(frequency_grid(1.0, 2.0, 8)), params=params, duration=0.01)
    say("compiling the time-history kernels")
    simulate(laws, SteppedSine([1.5]), params=params, duration=0.01, history_every=1)
    say("compiling the ride kernels")
    ride_comfort(state.replace(ride_duration_s=6.0, settle_s=1.0))
    say("running the default view")
    compute(state)
    return time.perf_counter() - t0


class Engine:
    """One engine shared by the page's requests: one call at a time, superseded calls
    dropped (module docstring).

    Parameters
    ----------
    runner : callable, optional
        ``runner(state, progress=...) -> Answer`` (default :func:`compute`).
    """

    def __init__(self, *, runner: Callable[..., Answer] = compute):
        self._runner = runner
        self._lock = threading.Lock()
        self._guard = threading.Lock()
        self._latest: dict[str, int] = {}
        self._count = 0
        #: Per page: (job, done, total) of the call that runs now.
        self.progress: dict[str, tuple[str, int, int]] = {}

    def ticket(self, client: str) -> int:
        """A new ticket for ``client``'s latest change (older tickets become stale).

        Parameters
        ----------
        client : str
            The page's id.

        Returns
        -------
        int
            The ticket.
        """
        with self._guard:
            self._count += 1
            self._latest[client] = self._count
            return self._count

    def is_latest(self, client: str, ticket: int) -> bool:
        """Whether ``ticket`` is still ``client``'s latest.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            A ticket of :meth:`ticket`.

        Returns
        -------
        bool
            True if no newer change of that page arrived.
        """
        return self._latest.get(client) == ticket

    def call(self, client: str, ticket: int, function: Callable, *args, **kwargs):
        """Run ``function(*args, **kwargs)`` alone, unless superseded first.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            The change's ticket.
        function : callable
            What to run (it may take ``progress=``).
        *args, **kwargs
            Its arguments.

        Returns
        -------
        object
            What it returns.

        Raises
        ------
        Superseded
            A newer change of the page arrived before or while it ran.
        """
        with self._lock:
            if not self.is_latest(client, ticket):
                raise Superseded("a newer change arrived")
            return function(*args, **kwargs)

    def run(self, client: str, ticket: int, function: Callable, *args, job: str = "sweep"):
        """``function(*args, progress=...)`` under :meth:`call`, stopped between its chunks
        when superseded; its progress is kept in :attr:`progress` under ``client``.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            The change's ticket.
        function : callable
            The work (:func:`compute`, :func:`ride_comfort`); it takes ``progress=``.
        *args
            Its arguments.
        job : str
            What it is, for :attr:`progress` (``"sweep"``, ``"ride"``).

        Returns
        -------
        object
            What it returns.

        Raises
        ------
        Superseded
            A newer change arrived; nothing is returned.
        """
        def progress(done: int, total: int) -> None:
            self.progress[client] = (job, done, total)
            if not self.is_latest(client, ticket):
                raise Superseded("a newer change arrived")

        try:
            result = self.call(client, ticket, function, *args, progress=progress)
        finally:  # done, stopped or superseded: no progress left to show
            self.progress.pop(client, None)
        if not self.is_latest(client, ticket):
            raise Superseded("a newer change arrived")
        return result

    def compute(self, client: str, ticket: int, state: ExploreState) -> Answer:
        """:meth:`run` of this engine's runner (default :func:`compute`) for ``state``.

        Parameters
        ----------
        client : str
            The page's id.
        ticket : int
            The change's ticket.
        state : ExploreState
            What to compute.

        Returns
        -------
        Answer
            The numbers.

        Raises
        ------
        Superseded
            A newer change arrived; nothing is returned.
        """
        return self.run(client, ticket, self._runner, state)
