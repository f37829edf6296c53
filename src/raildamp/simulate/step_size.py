"""The step-size check: refuse an RK4 step too large for the fastest mode or for the input.

The modes come from the model's linearisation with every damper at each coefficient the
laws can set, and from the damper model's and sensor chain's own rates; RK4 stays clearly
inside its stability boundary (:data:`RK4_STABILITY_LIMIT`), and the input gets at least
10 steps per period.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..dampers import get_damper
from ..errors import StepSizeError
from ..models import get_model
from ..models.checks import check_model_numbers
from ..parameters import ParameterSet
from ..sensors import get_sensors

__all__ = ["check_step_size", "RK4_STABILITY_LIMIT"]

#: RK4's stability boundary is |λ·dt| ≈ 2.6–2.8 along the real and imaginary axes; stay
#: clearly inside it.
RK4_STABILITY_LIMIT = 2.5


def check_step_size(params_list: Sequence[ParameterSet], dt: float, max_frequency_hz: float, *,
                    model=None, damper=None, sensors=None,
                    speed_kmh: float | Sequence[float] | None = None) -> None:
    """Refuse a step too large for the fastest mode (RK4 stability) or for the input.

    The modes come from the model's linearisation (:meth:`VehicleModel.linearise`) with
    every damper at each coefficient the laws can set (``cmin``, ``cmax``, ``cs``) and the
    damper model's stiffest incremental coefficient, and from the damper model's and
    sensor chain's own rates. ``damper=None``: each parameter set's own damper model.
    A speed-dependent model (wheel–rail creep) is linearised at every speed of
    ``speed_kmh`` (one speed or one per case): its creep modes stiffen as ``1/V``.

    Parameters
    ----------
    params_list : sequence of ParameterSet
        The parameter sets of the batch.
    dt : float
        The RK4 step [s].
    max_frequency_hz : float
        The excitation's highest frequency [Hz] (0: not checked).
    model, damper, sensors : optional
        The vehicle model (default ``quarter-lateral``), damper model and sensor chain,
        as objects or names.
    speed_kmh : float, optional
        The speed [km/h] (the delays between a model's inputs).

    Raises
    ------
    StepSizeError
        If ``max |λ|·dt > 2.5``, or the input has fewer than 10 steps per period.
    """
    model, sensors = get_model(model), get_sensors(sensors)
    given = None if damper is None else get_damper(damper)
    speeds: list[float | None]
    if speed_kmh is None or np.ndim(speed_kmh) == 0:
        speeds = [None if speed_kmh is None else float(speed_kmh) / 3.6]  # type: ignore[arg-type]
    else:
        speeds = [*sorted({float(v) / 3.6 for v in np.asarray(speed_kmh, dtype=float).ravel()})]
    if not model.speed_dependent:
        speeds = speeds[:1]
    seen = set()
    fastest: dict[tuple, float] = {}  # per linearisation and coefficient: a study has
    built: dict = {}                  # thousands of sets sharing a few of each
    for p in params_list:
        m = model.for_parameters(p)
        for speed_m_s in speeds:
            check_model_numbers(m, p, speed_m_s=speed_m_s)  # a user's model: before it runs
            packed = m.pack_at_speed(p, speed_m_s).tobytes()
            key = (packed, p.vehicle, p.damper, p.damper_model)
            if key in seen:
                continue
            seen.add(key)
            damper = given
            if damper is None:
                if p.damper_model not in built:
                    built[p.damper_model] = p.damper_model.build()
                damper = built[p.damper_model]
            coefficients = (p.damper.cmin, p.damper.cmax, p.vehicle.secondary_damping,
                            m.passive_damping(p), *damper.step_check_coefficients(p))
            lam = 0.0
            for c in coefficients:
                ck = (id(m), packed, p.vehicle, speed_m_s, float(c))
                if ck not in fastest:
                    fastest[ck] = m.linearise(p, c, speed_m_s=speed_m_s
                                              ).fastest_eigenvalue_magnitude()
                lam = max(lam, fastest[ck])
            lam = max(lam, damper.fastest_rate(p), sensors.fastest_rate(p))
            if lam * dt > RK4_STABILITY_LIMIT:
                at = "" if speed_m_s is None or not m.speed_dependent else (
                    f" at {speed_m_s * 3.6:g} km/h (wheel–rail creep stiffens as 1/V)")
                raise StepSizeError(
                    f"dt = {dt:g} s is too large for the fastest mode{at} (|λ| = {lam:.4g} "
                    f"rad/s{'' if damper.name == 'ideal' else ', with the ' + damper.name + ' damper'}"
                    f"): RK4 needs |λ|·dt <= {RK4_STABILITY_LIMIT}, i.e. dt <= "
                    f"{RK4_STABILITY_LIMIT / lam:.3g} s")
    if max_frequency_hz > 0 and max_frequency_hz * dt > 0.1:
        raise StepSizeError(
            f"dt = {dt:g} s gives fewer than 10 steps per period of the {max_frequency_hz:g} Hz "
            f"input; use dt <= {0.1 / max_frequency_hz:.3g} s")
