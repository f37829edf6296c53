"""Grid studies: a declared product of scenarios, one tidy table, one plot per variable.

A study file (TOML) declares a base parameter set, a frequency grid, simulation settings,
the laws, and in ``[vary]`` the variables to sweep; the study runs every combination
(the Cartesian product, in declaration order, the last variable fastest)::

    [study]
    name = "load"
    laws = ["passive", "sh-dv", "new-sh-dv"]   # or vary law = [...]
    metric = "transmissibility"                # plotted as its mean over the grid

    [frequencies]          # fmin/fmax/count/log, or freqs = [...]
    fmin = 0.5
    fmax = 20.0
    count = 40

    [simulation]           # duration, dt, evaluation, controller_period, settle, model
    duration = 100.0

    [excitation]
    amplitude = 0.005

    [parameters]           # optional: file = "set.toml" and/or inline sections
    [parameters.damper]
    cmin = 3333.0

    [vary]
    carbody_mass = { relative = [0.7, 1.0, 1.3] }   # factors of the base value
    cmax = [30000.0, 50000.0, 70000.0]              # absolute values, SI units

A variable is any field of the parameter set (vehicle, damper or control, e.g.
``carbody_mass``, ``cmax``, ``csky``, ``alpha`` as a list of lists), ``amplitude`` [m], or
``law``. Every combination of the non-law variables is one *scenario group*: what one
:func:`~raildamp.studies.run_sweep` of all laws computes (with the mixed laws' selector
frequencies, unless set, the crossover under that group's parameters by the one selector
policy of :mod:`raildamp.studies.selector`); many groups run as one batched engine call
(:func:`run_groups`), here in up to 20 chunks or as a few chunks per Dask worker. The
table has one row per group, law and frequency (``results.csv``, and ``results.parquet``
when pyarrow is installed); ``plots/<variable>.png`` shows the metric's
band mean against each variable, the other variables held at their reference (base) value;
``plots/frequency.png`` the metric against frequency at the reference.

The work is split by job: the study's configuration and result (:mod:`.study_config`),
reading a study file (:mod:`.study_file`), running it (:mod:`.study_run`) and its outputs
(:mod:`.study_outputs`); this module re-exports their public names.
"""

from __future__ import annotations

from .study_config import (
    METRICS as METRICS,
    StudyConfig as StudyConfig,
    StudyResult as StudyResult,
    StudyVariable as StudyVariable,
)
from .study_file import (
    load_study as load_study,
    study_from_dict as study_from_dict,
)
from .study_outputs import (
    metric_unit as metric_unit,
    study_plots as study_plots,
)
from .study_run import (
    SCENARIOS_PER_CALL as SCENARIOS_PER_CALL,
    run_group as run_group,
    run_groups as run_groups,
    run_study as run_study,
)

__all__ = ["StudyVariable", "StudyConfig", "StudyResult", "load_study", "study_from_dict",
           "run_study", "run_group", "run_groups", "METRICS", "SCENARIOS_PER_CALL",
           "study_plots", "metric_unit"]
