"""The page's controls and the :class:`~raildamp.explore.state.ExploreState` of
``raildamp explore``: the state the controls describe (:func:`state_from_controls`) and the
controls' values that show a state (:func:`controls_from_state`), the band a speed allows
(:func:`band_for`), why a control is disabled (:func:`disabled_reasons`) and which controls a
refusal names (:func:`error_targets`). No Dash here: values in, values out.
"""

from __future__ import annotations

from typing import Any

from .sliders import parameter_controls
from .state import MAX_LAWS, ExploreState, speed_band_hz
from .table import REFERENCE_LAW

__all__ = ["state_from_controls", "controls_from_state", "band_for", "disabled_reasons",
           "error_targets"]

#: Defaults shown by controls whose state field is None (the damper's and chain's own).
_TAU_DEFAULT_S = 0.02
_NOISE_DEFAULT = 1.0
_SEED_DEFAULT = 0
_INVERSE_DEFAULT = "continuous"
_ESTIMATOR_DEFAULT = "integrate"
#: State fields whose control shows them in other units (the page's key for each).
_CONTROL_OF_FIELD = {"amplitude_m": "amplitude_mm", "dt_s": "dt_ms",
                     "controller_period_s": "controller_period_ms", "laws": "law-0"}


def state_from_controls(*, laws, values: dict[str, Any], model: str = "quarter-lateral",
                        damper: str = "ideal", damper_tau_s=None, inverse=None,
                        sensors: str = "perfect", estimator=None, noise_scale=None,
                        sensor_seed=None, fmin_hz=0.1, fmax_hz=20.0, count=40, log=False,
                        amplitude_mm=5.0, duration_s=100.0, dt_ms=1.0, evaluation="stage",
                        controller_period_ms=None, history_frequency_hz=1.5,
                        track="german-low", speed_kmh=200.0, track_seed=1,
                        ride_duration_s=60.0, settle_s=10.0) -> ExploreState:
    """The state the page's controls describe; options that do not apply to the current
    choice (a time constant for the ideal damper ...) are left out.

    Parameters
    ----------
    laws : sequence of str or None
        The law selectors' values (empty or None: unused).
    values : dict of str to float
        The sliders' values by key; those equal to the default are not kept.
    model, damper, sensors, evaluation : str
        The dropdowns.
    damper_tau_s : float, optional
        The time-constant slider [s] (``lag``, ``bingham``).
    inverse, estimator : str, optional
        The inverse model (``bingham``, ``bouc-wen``) and estimator (``typical``).
    noise_scale : float, optional
        ``typical``'s noise factor.
    sensor_seed : int, optional
        ``typical``'s noise seed.
    fmin_hz, fmax_hz : float
        The band [Hz].
    count : int
        Frequencies in it.
    log : bool
        Log grid.
    amplitude_mm : float
        Sine amplitude [mm].
    duration_s : float
        Run length [s].
    dt_ms : float
        Step [ms].
    controller_period_ms : float, optional
        Controller period under ``sampled`` [ms].
    history_frequency_hz : float
        Frequency of the time views [Hz].
    track : str
        The ride's alignment spectrum.
    speed_kmh : float
        The ride's speed [km/h].
    track_seed : int
        The track's seed.
    ride_duration_s, settle_s : float
        The ride's length and the time left out of its metrics [s].

    Returns
    -------
    ExploreState
        The validated state.

    Raises
    ------
    RaildampError
        A value the state refuses (the message names it and says why).
    """
    from ..errors import ParameterError

    chosen = tuple(l for l in (laws or ()) if l)
    defaults = {c.key: c.default for c in parameter_controls()}
    kept = {}
    for key, value in values.items():
        if value is None:
            raise ParameterError(f"{key}: enter a number")
        if key in defaults and float(value) != defaults[key]:
            kept[key] = value
    numbers = {"fmin_hz": fmin_hz, "fmax_hz": fmax_hz, "count": count,
               "amplitude_mm": amplitude_mm, "duration_s": duration_s, "dt_ms": dt_ms,
               "history_frequency_hz": history_frequency_hz, "speed_kmh": speed_kmh,
               "track_seed": track_seed, "ride_duration_s": ride_duration_s,
               "settle_s": settle_s}
    for name, value in numbers.items():
        if value is None:
            raise ParameterError(f"{name}: enter a number")
    typical = sensors == "typical"
    return ExploreState(
        laws=chosen, values=kept, model=model, damper=damper,
        damper_tau_s=float(damper_tau_s) if damper in ("lag", "bingham") and
        damper_tau_s is not None else None,
        inverse=inverse if damper in ("bingham", "bouc-wen") else None,
        sensors=sensors, estimator=estimator if typical else None,
        noise_scale=float(noise_scale) if typical and noise_scale is not None else None,
        sensor_seed=int(sensor_seed) if typical and sensor_seed is not None else None,
        fmin_hz=float(fmin_hz), fmax_hz=float(fmax_hz), count=_whole("count", count),
        log=bool(log), amplitude_m=float(amplitude_mm) / 1000.0, duration_s=float(duration_s),
        dt_s=float(dt_ms) / 1000.0, evaluation=evaluation,
        controller_period_s=float(controller_period_ms) / 1000.0
        if evaluation == "sampled" and controller_period_ms is not None else None,
        history_frequency_hz=float(history_frequency_hz), track=track,
        speed_kmh=float(speed_kmh), track_seed=_whole("track_seed", track_seed),
        ride_duration_s=float(ride_duration_s), settle_s=float(settle_s))


def _whole(name: str, value) -> int:
    from ..errors import ParameterError

    number = float(value)
    if number != int(number):
        raise ParameterError(f"{name} must be a whole number, got {value!r}")
    return int(number)


def controls_from_state(state: ExploreState) -> dict[str, Any]:
    """The controls' values that show ``state`` (the inverse of :func:`state_from_controls`).

    Parameters
    ----------
    state : ExploreState
        The state.

    Returns
    -------
    dict
        Keyword arguments of :func:`state_from_controls`, ``laws`` padded to
        :data:`MAX_LAWS` with None.
    """
    return dict(
        laws=list(state.laws) + [None] * (MAX_LAWS - len(state.laws)),
        values={c.key: state.value(c.key) for c in parameter_controls()},
        model=state.model, damper=state.damper,
        damper_tau_s=_TAU_DEFAULT_S if state.damper_tau_s is None else state.damper_tau_s,
        inverse=state.inverse or _INVERSE_DEFAULT, sensors=state.sensors,
        estimator=state.estimator or _ESTIMATOR_DEFAULT,
        noise_scale=_NOISE_DEFAULT if state.noise_scale is None else state.noise_scale,
        sensor_seed=_SEED_DEFAULT if state.sensor_seed is None else state.sensor_seed,
        fmin_hz=state.fmin_hz, fmax_hz=state.fmax_hz, count=state.count, log=state.log,
        amplitude_mm=state.amplitude_m * 1000.0, duration_s=state.duration_s,
        dt_ms=state.dt_s * 1000.0, evaluation=state.evaluation,
        controller_period_ms=None if state.controller_period_s is None
        else state.controller_period_s * 1000.0,
        history_frequency_hz=state.history_frequency_hz, track=state.track,
        speed_kmh=state.speed_kmh, track_seed=state.track_seed,
        ride_duration_s=state.ride_duration_s, settle_s=state.settle_s)


def band_for(model: str, speed_kmh, fmin_hz, fmax_hz, history_frequency_hz, *, keep=None):
    """The sweep's band and the history frequency, moved inside the frequencies a
    sinusoidal alignment at ``speed_kmh`` can reach when ``model`` depends on the speed
    (:func:`~raildamp.explore.state.speed_band_hz`, rounded inwards to 1 mHz).

    Parameters
    ----------
    model : str
        The chosen model.
    speed_kmh : float
        The chosen speed [km/h].
    fmin_hz, fmax_hz, history_frequency_hz : float
        The current values [Hz].
    keep : object
        Returned for a value that stays as it is.

    Returns
    -------
    tuple
        ``(fmin_hz, fmax_hz, history_frequency_hz)``, each a new value or ``keep``.
    """
    import math

    from ..models import get_model

    if not get_model(model).speed_dependent:
        return keep, keep, keep
    low, high = speed_band_hz(float(speed_kmh))
    low, high = math.ceil(low * 1000.0) / 1000.0, math.floor(high * 1000.0) / 1000.0

    def inside(value):
        value = float(value)
        return keep if low <= value <= high else min(max(value, low), high)

    return inside(fmin_hz), inside(fmax_hz), inside(history_frequency_hz)


def disabled_reasons(*, laws, damper: str, sensors: str, evaluation: str) -> dict[str, str]:
    """Why each control that makes no sense for the current choice is disabled.

    Parameters
    ----------
    laws : sequence of str or None
        The chosen laws.
    damper, sensors, evaluation : str
        The damper model, sensor chain and evaluation mode.

    Returns
    -------
    dict of str to str
        Control key (a slider's key, or ``damper_tau_s``, ``inverse``, ``estimator``,
        ``noise_scale``, ``sensor_seed``, ``controller_period_ms``) to the reason; a control
        not named is enabled.
    """
    chosen = {REFERENCE_LAW, *(l for l in (laws or ()) if l)}
    out = {}
    for c in parameter_controls():
        if not chosen & set(c.laws):
            out[c.key] = f"read by {', '.join(c.laws)}: none of them is chosen"
    if damper not in ("lag", "bingham"):
        out["damper_tau_s"] = f"the {damper} damper has no time constant (lag, bingham)"
    if damper not in ("bingham", "bouc-wen"):
        out["inverse"] = f"the {damper} damper takes the coefficient as it is (no inverse model)"
    if sensors != "typical":
        for key in ("estimator", "noise_scale", "sensor_seed"):
            out[key] = "perfect sensors measure the true signals (choose typical)"
    if evaluation != "sampled":
        out["controller_period_ms"] = "stage evaluation runs the law at every RK4 stage"
    return out


def error_targets(message: str, keys) -> list[str]:
    """The controls a refusal names, so that its reason shows next to each of them.

    Parameters
    ----------
    message : str
        The error's text (it names the field: ``csky [N·s/m] must lie in ...``,
        ``alpha_thresholds_m_s must be strictly increasing``, ``fmin_hz (5) must be below
        fmax_hz (2)``).
    keys : iterable of str
        The page's control keys.

    Returns
    -------
    list of str
        The keys named, in the message's order (a tuple field's element when its index is
        given, ``alpha[2]``, else its first element).
    """
    import re

    keys = list(keys)
    fields = {c.field: c for c in parameter_controls()}
    found: list[tuple[int, str]] = []
    for name in set(fields) | {k for k in keys if k not in
                               {c.key for c in parameter_controls()}} | set(_CONTROL_OF_FIELD):
        for m in re.finditer(rf"(?<![\w\[]){re.escape(name)}(?:\[(\d+)\])?(?![\w])", message):
            if name in fields:
                c = fields[name]
                key = c.key if c.index is None else f"{name}_{m.group(1) or 0}"
            else:
                key = _CONTROL_OF_FIELD.get(name, name)
            if key in keys and key not in (k for _, k in found):
                found.append((m.start(), key))
    return [k for _, k in sorted(found)]
