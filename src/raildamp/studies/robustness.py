"""The robustness study: whether the paper's conclusions survive a real damper and sensors.

:func:`run_robustness` runs every law of the paper, and hybrid SH–GH, under a grid of
*chains*: what stands between the law's coefficient and the vehicle (the damper model)
and between the vehicle and the law (the sensor chain). Each chain is evaluated

* on the paper's stepped sine (``yw = 5 mm·sin(2πft)`` from rest, dt = 1 ms; 30 s per
  frequency instead of the paper's 100 s, :func:`~raildamp.studies.sweep.run_sweep`): the
  RMS carbody response at every
  grid frequency (1.5, 6.6 and 14.6 Hz among them), the band-averaged transmissibility,
  and the paper's seven 14.6 Hz reductions of the new laws against the conventional ones
  (claims 3a–3b, 5c–5d, 6b–6d of :mod:`.claims`);
* on a random track (German low-interference alignment at 250 km/h,
  :func:`~raildamp.studies.ride.run_ride`): the W_d-weighted r.m.s. carbody lateral
  acceleration and the partial (lateral-only) EN 12299 index.

The damper axis: ``ideal`` (the paper's), ``lag`` with τ = 5, 10, 20 and 30 ms, and
``bouc-wen`` with each inverse model (``clipped``, ``continuous``). The sensor axis:
``perfect`` (the paper's) and ``typical`` sensors with each estimator (``integrate``,
``kalman``). Every damper runs with every sensor chain; the ideal damper also runs with
``typical`` sensors at other noise levels (0, 3 and 10 × typical), the sensor-quality
axis. A chain whose damper or sensor model this build cannot run at the study's step is
kept as ``pending`` (its rows say why), so the study runs whatever is available.

Every chain runs the same controllers: fc and fcn are fixed once by the selector policy
(:mod:`.selector`, the ideal damper's crossovers), the track is synthesised once (seeded)
and every sensor chain gets the same seed. The result is a :class:`Robustness`;
:mod:`.robustness_report` writes it out (``raildamp robustness``).

>>> from raildamp.studies.robustness import run_robustness, quick_settings
>>> study = run_robustness(quick_settings())  # doctest: +SKIP
>>> study.chain("ideal/perfect").claims[0].ours  # doctest: +SKIP
-33.2...
"""

from __future__ import annotations

from .robustness_chains import (
    DAMPERS as DAMPERS,
    NOISE_SCALES as NOISE_SCALES,
    REALISTIC_PREFERENCE as REALISTIC_PREFERENCE,
    SENSORS as SENSORS,
    Chain as Chain,
    DamperChoice as DamperChoice,
    SensorChoice as SensorChoice,
    standard_chains as standard_chains,
)
from .robustness_result import (
    COLUMN_DESCRIPTIONS as COLUMN_DESCRIPTIONS,
    REDUCTION_CLAIM_IDS as REDUCTION_CLAIM_IDS,
    RESULT_COLUMNS as RESULT_COLUMNS,
    STATUSES as STATUSES,
    ChainResult as ChainResult,
    Robustness as Robustness,
    advantage_pct as advantage_pct,
    band_mean as band_mean,
)
from .robustness_run import (
    ProgressCallback as ProgressCallback,
    run_robustness as run_robustness,
)
from .robustness_settings import (
    QUICK_CHAINS as QUICK_CHAINS,
    ROBUSTNESS_LAWS as ROBUSTNESS_LAWS,
    RobustnessSettings as RobustnessSettings,
    full_settings as full_settings,
    quick_settings as quick_settings,
    robustness_grid_hz as robustness_grid_hz,
)

# the modules by job: robustness_chains (the damper and sensor axes), robustness_settings
# (what the study runs), robustness_result (the results and their tables), robustness_run
# (run_robustness)
__all__ = ["DamperChoice", "SensorChoice", "Chain", "RobustnessSettings", "ChainResult",
           "Robustness", "ROBUSTNESS_LAWS", "REDUCTION_CLAIM_IDS", "DAMPERS", "SENSORS",
           "NOISE_SCALES", "REALISTIC_PREFERENCE", "RESULT_COLUMNS", "COLUMN_DESCRIPTIONS",
           "standard_chains", "full_settings", "quick_settings", "run_robustness",
           "robustness_grid_hz", "band_mean", "advantage_pct", "QUICK_CHAINS", "STATUSES",
           "ProgressCallback"]
