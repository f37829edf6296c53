"""Ride comfort on a random track: laws × speeds on one seeded irregularity profile.

One lateral alignment profile η(x) is synthesized (or read and band-limited), and every
speed drives the quarter model with ``yw(t) = η(V·t)`` from x = 0, so all laws and all speeds
see the same track. The carbody lateral acceleration ÿ1 (``a1`` history, every step) is then
rated after the first ``settle`` seconds:

* ``rms_acceleration_m_s2``: unweighted r.m.s. of ÿ1 [m/s²];
* ``wd_rms_m_s2``: r.m.s. of the ISO 2631-1 W_d-weighted ÿ1, a_wy [m/s²] (the filter runs
  over the whole record from rest; only its output after ``settle`` is averaged);
* ``en12299_lateral``: the **lateral-only term of N_MV**, 6·a_YP95^Wd [-], with a_YP95 the
  95th percentile of the 5 s r.m.s. values Cc_y of the W_d-weighted ÿ1 (EN 12299). It is
  partial: the full N_MV = 6·sqrt(a_XP95² + a_YP95² + a_ZP95²) needs the longitudinal and
  vertical floor accelerations, which a lateral model does not have;
* ``sperling_wz``: Sperling's W_z, lateral, spectral method (B_h = 1.25·B_v, 0.5–30 Hz).

A model that declares EN 12299 floor positions (outputs ``a_floor_<pos>_m_s2``, e.g.
``front``, ``centre``, ``rear`` on ``full-lateral``; :mod:`raildamp.studies.positions`) gets,
per position, ``wd_rms_<pos>_m_s2``, ``a_yp95_<pos>_m_s2`` and ``en12299_lateral_<pos>``
(the partial N_MV there) rated as above, and with a carbody yaw output ``rms_yaw_rad``.
Each speed is checked on the model's linearisation (dampers at cmin, cs and cmax): a speed
where a mode has negative damping is run anyway (its diverged scenarios are NaN) and
reported in :attr:`RideResult.stability` with the mode.

Units: SI; speeds in km/h where named ``speed_kmh``. Conventions and the Wb/N_MV/Sperling
choices are in ``docs/ride-comfort.md`` and :mod:`raildamp.metrics.comfort`.
"""

from __future__ import annotations

from .ride_random_input import (
    RandomInputResult as RandomInputResult,
    random_input_transmissibility as random_input_transmissibility,
)
from .ride_result import (
    COLUMN_DESCRIPTIONS as COLUMN_DESCRIPTIONS,
    POSITION_COLUMN_DESCRIPTIONS as POSITION_COLUMN_DESCRIPTIONS,
    RIDE_COLUMNS as RIDE_COLUMNS,
    RIDE_EXTRA_COLUMNS as RIDE_EXTRA_COLUMNS,
    RideResult as RideResult,
    position_columns as position_columns,
)
from .ride_run import (
    RIDE_CHUNK_STEPS as RIDE_CHUNK_STEPS,
    run_ride as run_ride,
)
from .ride_track import (
    band_limit_profile as band_limit_profile,
    prepare_track as prepare_track,
)
from .stability import speed_stability as speed_stability

# the modules by job: ride_track (the track and the engine input), ride_result (the columns
# and RideResult), ride_run (run_ride), ride_random_input (the H1 transmissibility)
__all__ = [
    "RIDE_COLUMNS",
    "RIDE_EXTRA_COLUMNS",
    "COLUMN_DESCRIPTIONS",
    "POSITION_COLUMN_DESCRIPTIONS",
    "RIDE_CHUNK_STEPS",
    "RideResult",
    "RandomInputResult",
    "run_ride",
    "random_input_transmissibility",
    "prepare_track",
    "band_limit_profile",
    "position_columns",
    "speed_stability",
]
