"""The ride-comfort view of ``raildamp explore``: passive and the state's laws on the state's
track at its speed, as ``raildamp ride`` runs them (:func:`ride_comfort`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .state import ExploreState
from .table import REFERENCE_LAW

__all__ = ["RIDE_METRICS", "ride_comfort"]

#: The ride view's figures: (key, label) of :class:`~raildamp.studies.ride.RideResult` metrics.
RIDE_METRICS = (("wd_rms_m_s2", "W_d r.m.s. [m/s²]"), ("sperling_wz", "Sperling W_z [-]"),
                ("en12299_lateral", "EN 12299 lateral 6·a_YP95 [-]"))


def ride_comfort(state: ExploreState, *, progress: Callable[[int, int], None] | None = None
                 ) -> dict:
    """Ride comfort of passive and the state's laws on the state's track at its speed:
    :func:`~raildamp.studies.ride.run_ride`, as ``raildamp ride`` runs it.

    Parameters
    ----------
    state : ExploreState
        The setting (``track``, ``speed_kmh``, ``track_seed``, ``ride_duration_s``,
        ``settle_s`` and the simulation settings).
    progress : callable, optional
        ``progress(done, total)`` between time chunks; raising in it stops the ride.

    Returns
    -------
    dict
        ``{"laws": [...], key: [value per law] for key in RIDE_METRICS, "track_rms_m"}``.
    """
    from ..studies.ride import run_ride

    laws = [REFERENCE_LAW, *state.laws]
    result = run_ride(laws, [state.speed_kmh], track=state.track, params=state.parameters(),
                      duration=state.ride_duration_s, dt=state.dt_s, settle=state.settle_s,
                      evaluation=state.evaluation, controller_period=state.controller_period_s,
                      seed=state.track_seed, model=state.model, progress=progress)
    out: dict = {"laws": laws}
    for key, _ in RIDE_METRICS:
        out[key] = [float(v) for v in np.asarray(result.metric(key))[:, 0]]
    return out
