"""What one simulated batch shares, resolved from the arguments and the controllers'
parameter sets: the model variant, the damper model, the sensor chain, and each case's speed.

One batch runs one variant of the model, one damper model and one sensor chain: given as
arguments (built), else the one every controller's parameter set names; parameter sets
that ask for different ones are refused.
"""

from __future__ import annotations

import numpy as np

from ..dampers import get_damper
from ..errors import ParameterError
from ..sensors import get_sensors


def _batch_model(model, controllers):
    """The model of a batch: the variant its parameter sets ask for (one for the batch)."""
    variants = {id(m): m for m in (model.for_parameters(c.params) for c in controllers)}
    if len(variants) > 1:
        raise ParameterError(f"one batch runs one variant of model {model.name!r}; its "
                             f"parameter sets ask for {len(variants)} (e.g. different numbers "
                             "of dampers)")
    return next(iter(variants.values()))


def _batch_part(given, controllers, field: str, what: str, build):
    """The damper model or sensor chain of a batch: ``given`` (built), else the one the
    controllers' parameter sets name in ``field`` (one for the whole batch)."""
    if given is not None:
        return build(given)
    specs = {getattr(c.params, field) for c in controllers}
    if len(specs) > 1:
        names = ", ".join(sorted(f"{s.model} {dict(s.options)}" for s in specs))
        raise ParameterError(f"one batch runs one {what}; its parameter sets name "
                             f"{len(specs)}: {names}")
    return specs.pop().build()


def _batch_damper(damper, controllers):
    return _batch_part(damper, controllers, "damper_model", "damper model", get_damper)


def _batch_sensors(sensors, controllers):
    return _batch_part(sensors, controllers, "sensors", "sensor chain", get_sensors)


def _case_speeds(excitation, speed_m_s):
    """The speed of each case [m/s]: ``speed_kmh`` if given, else the excitation's
    ``speed_kmh`` case labels (a track at several speeds), else None."""
    if speed_m_s is not None:
        return np.full(excitation.n_cases, speed_m_s)
    labels = excitation.case_labels().get("speed_kmh")
    if labels is None:
        return None
    return np.asarray(labels, dtype=float) / 3.6
