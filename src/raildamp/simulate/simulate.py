"""The simulation entry point: the one place that joins model, parameters, law and input."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numba
import numpy as np

from ..control import ControlLaw, UserLaw, VectorLaw, get_law
from ..dampers import get_damper
from ..errors import DivergenceError, ParameterError, RaildampError, SimulationError, StepSizeError
from ..excitation.base import EXC_SAMPLED, EXC_SINE
from ..models import QUARTER_LATERAL, get_model
from ..models.checks import check_model_numbers, exception_summary
from ..parameters import ParameterSet
from ..sensors import get_sensors
from . import _kernel as K
from .._jit_cache import planned
from .batch import KernelBatch
from .columns import OUT_FAIL_STEP, OUT_STATUS, OUT_SUM_A1_SQ, OUT_SUM_V1_SQ, OUT_SUM_Y1_SQ, \
    N_OUT, STATUS_NONFINITE, STATUS_OK, OutputLayout, history_signal_names

if TYPE_CHECKING:
    from .result import SimulationResult

__all__ = ["Controller", "simulate", "EVALUATION_MODES", "ENGINES", "check_step_size"]

EVALUATION_MODES = ("stage", "sampled")

#: ``auto``: the hand-scheduled quarter-vehicle kernel where it applies, else the generic
#: one; ``generic``: always the generic kernel (to check one against the other).
ENGINES = ("auto", "generic")

#: RK4's stability boundary is |λ·dt| ≈ 2.6–2.8 along the real and imaginary axes; stay
#: clearly inside it.
RK4_STABILITY_LIMIT = 2.5


@dataclass(frozen=True)
class Controller:
    """A law with the parameter set it runs under (one row of a result).

    Parameters
    ----------
    law : ControlLaw, UserLaw, VectorLaw or str
        The law (a name is looked up with :func:`~raildamp.control.get_law`).
    params : ParameterSet, optional
        Its parameters (default the paper's).
    """

    law: ControlLaw | UserLaw | VectorLaw
    params: ParameterSet

    def __init__(self, law, params: ParameterSet | None = None):
        law = law if isinstance(law, (ControlLaw, UserLaw, VectorLaw)) else get_law(law)
        params = ParameterSet() if params is None else params
        if not isinstance(params, ParameterSet):
            raise ParameterError("params must be a ParameterSet")
        object.__setattr__(self, "law", law)
        object.__setattr__(self, "params", params)

    def packed(self) -> np.ndarray:
        """The law's packed parameter vector under these parameters."""
        return self.law.pack(self.params)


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


def _as_controllers(laws, params) -> list[Controller]:
    if isinstance(laws, (str, ControlLaw, UserLaw, VectorLaw, Controller)):
        laws = [laws]
    out = []
    for item in laws:
        if isinstance(item, Controller):
            out.append(item)
        elif isinstance(item, tuple) and len(item) == 2:
            out.append(Controller(item[0], item[1]))
        else:
            out.append(Controller(item, params))
    if not out:
        raise ParameterError("no control law given")
    return out


def _positive(name: str, value: Any) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be positive, got {value!r}")
    return value


def simulate(laws, excitation, *, params: ParameterSet | None = None, model=None, damper=None,
             sensors=None, speed_kmh: float | None = None, duration: float = 100.0,
             dt: float = 1e-3, evaluation: str = "stage", controller_period: float | None = None,
             settle: float = 0.0, history_every: int | None = None, continue_from=None,
             on_divergence: str = "raise", progress: Callable[[int, int], None] | None = None,
             chunks: int | None = None, engine: str = "auto") -> "SimulationResult":
    """Simulate every controller against every excitation case, in one compiled batch.

    Parameters
    ----------
    laws : str, ControlLaw, UserLaw, Controller, or a sequence of them
        The rows of the result. Names and laws are paired with ``params``; a
        :class:`Controller` (or a ``(law, ParameterSet)`` pair) carries its own parameters,
        so one batch can hold parameter variants (vehicle, damper or law).
    excitation : SteppedSine, Chirp or SampledInput
        The columns of the result (e.g. one per frequency).
    params : ParameterSet, optional
        Parameters for laws given by name (default: the paper's).
    model : str or VehicleModel, optional
        The vehicle model (default ``"quarter-lateral"``, the paper's).
    damper : str, dict or DamperModel, optional
        How the law's coefficient becomes a force on every damper of the model: a name
        (built with its defaults), a spec ``{"model": NAME, **options}`` or a damper.
        Default: the parameter sets' ``damper_model`` (``[damper] model`` in TOML; all
        controllers of a batch must name the same one), ``"ideal"`` unless set: at once
        and exactly.
    sensors : str or SensorChain, optional
        What the laws see of the vehicle: a name or a chain (``get_sensors("typical",
        estimator="kalman", seed=1)``). Default: the parameter sets' ``sensors``
        (``[sensors]`` in TOML), ``"perfect"`` unless set: the true signals.
    speed_kmh : float, optional
        Vehicle speed [km/h], for the delays of a model's track inputs behind its first.
    duration : float
        Simulated time per scenario [s] (default 100, the paper's).
    dt : float
        Fixed RK4 step [s] (default 1e-3, the paper's).
    evaluation : {"stage", "sampled"}
        ``stage``: the law is evaluated at every RK4 stage (continuous-time controller).
        ``sampled``: once per ``controller_period`` from the state at its start, held
        (zero-order hold, a digital controller).
    controller_period : float, optional
        Controller period [s] for ``sampled`` evaluation, a whole multiple of ``dt``
        (default ``dt``).
    settle : float
        Time [s] left out of every metric (default 0: the paper's whole window).
    history_every : int, optional
        Record the time histories every this many steps.
    continue_from : SimulationResult, optional
        Start from the final state of an earlier run of the same batch (chunked runs).
    on_divergence : {"raise", "keep"}
        ``raise`` a :class:`DivergenceError` naming the first diverged scenario, or
        ``keep`` its status in the result (metrics of diverged scenarios are NaN).
    progress : callable, optional
        ``progress(done, total)`` called after each chunk of scenarios.
    chunks : int, optional
        Split the batch in this many chunks (default: 1, or 20 with ``progress``).
    engine : {"auto", "generic"}
        ``auto`` runs the hand-scheduled quarter-vehicle kernel where it applies (the
        quarter model, ideal damper, perfect sensors) and the generic kernel otherwise;
        ``generic`` always runs the generic one (the two agree to rounding).

    Returns
    -------
    SimulationResult
        Metrics of shape ``(n_controllers, n_cases)`` with labels and provenance.

    Raises
    ------
    ParameterError, StepSizeError, DivergenceError
    """
    from .result import SimulationResult, provenance

    t_start = time.perf_counter()
    controllers = _as_controllers(laws, params)
    duration = _positive("duration", duration)
    dt = _positive("dt", dt)
    settle = float(settle)
    if not (math.isfinite(settle) and 0.0 <= settle < duration):
        raise ParameterError(f"settle must lie in [0, duration), got {settle!r} s")
    if evaluation not in EVALUATION_MODES:
        from ..errors import did_you_mean

        raise ParameterError(str(did_you_mean(evaluation, EVALUATION_MODES, what="evaluation mode")))
    if on_divergence not in ("raise", "keep"):
        raise ParameterError(f"on_divergence must be 'raise' or 'keep', got {on_divergence!r}")
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * duration:
        raise ParameterError(f"duration ({duration} s) must be a whole number of steps of {dt} s")
    ctrl_steps = 1
    if controller_period is not None:
        period = _positive("controller_period", controller_period)
        ctrl_steps = int(round(period / dt))
        if ctrl_steps < 1 or abs(ctrl_steps * dt - period) > 1e-9 * period:
            raise ParameterError(
                f"controller_period ({period} s) must be a whole multiple of dt ({dt} s)")
        if evaluation != "sampled" and ctrl_steps != 1:
            raise ParameterError("controller_period applies to evaluation='sampled' only")
    k0 = int(round(settle / dt))
    if history_every is not None and (int(history_every) != history_every or history_every < 1):
        raise ParameterError(f"history_every must be a positive integer, got {history_every!r}")

    if engine not in ENGINES:
        from ..errors import did_you_mean

        raise ParameterError(str(did_you_mean(engine, ENGINES, what="engine")))
    model, sensors = _batch_model(get_model(model), controllers), _batch_sensors(sensors, controllers)
    for c in controllers:  # a law tied to a damper layout (e.g. modal-sh) refuses others
        check_model = getattr(c.law, "check_model", None)
        if check_model is not None:
            check_model(model, c.params)
    damper = _batch_damper(damper, controllers)
    speed_m_s = None
    if speed_kmh is not None:
        speed_m_s = _positive("speed_kmh", speed_kmh) / 3.6
    case_speeds = _case_speeds(excitation, speed_m_s)
    if model.speed_dependent and case_speeds is None:
        model.require_speed(None)  # refused: the equations need the speed
    sensors = sensors.bind(model, dt=dt, evaluation=evaluation, controller_steps=ctrl_steps)
    check_step_size([c.params for c in controllers], dt, excitation.max_frequency_hz(),
                    model=model, damper=damper, sensors=sensors,
                    speed_kmh=None if case_speeds is None else case_speeds * 3.6)

    by_limits: dict = {}  # one parameter set per damper range (a batch may hold thousands)
    for c in controllers:
        by_limits.setdefault(c.params.damper, c.params)
    for p in by_limits.values():
        damper.check_limits(p)
    n_ctrl, n_case = len(controllers), excitation.n_cases
    k_offset = 0
    if continue_from is not None:
        if continue_from.raw.shape[:2] != (n_ctrl, n_case):
            raise ParameterError("continue_from must be a result of the same batch shape")
        if evaluation == "sampled" and continue_from.end_step % ctrl_steps:
            raise ParameterError("a continued sampled run must start on a controller period")
        k_offset = continue_from.end_step
    packed_exc = excitation.pack(dt=dt, n_steps=n_steps, k_offset=k_offset)
    if len(set(packed_exc.kind.tolist())) != 1:
        raise ParameterError("all cases of one excitation must be of one kind")
    run = dict(dt=dt, k_offset=k_offset, n_steps=n_steps, k0=k0, ctrl_steps=ctrl_steps,
               sampled=evaluation == "sampled", hist_every=int(history_every or 0),
               continue_from=continue_from, progress=progress, chunks=chunks)
    fast = engine == "auto" and uses_quarter_kernel(model, damper, sensors, controllers)
    if continue_from is not None:
        prev = continue_from.settings
        same = (prev.get("engine", "quarter-kernel") == ("quarter-kernel" if fast else "generic")
                and prev.get("model", "quarter-lateral") == model.name
                and prev.get("damper", {}).get("name", "ideal") == damper.name
                and prev.get("sensors", {}).get("name", "perfect") == sensors.name)
        if not same:
            raise ParameterError("continue_from must be a run of the same model, damper, "
                                 "sensor chain and engine")
    t_kernel = time.perf_counter()
    if fast:
        out = _run_quarter(controllers, packed_exc, n_case, **run)
    else:
        out = _run_generic(controllers, packed_exc, n_case, model=model, damper=damper,
                           sensors=sensors, speeds_m_s=case_speeds, **run)
    raw, final_state, history, signals, hist_names, unsummed = out
    if not fast and damper.n_states:
        nq, nd, nzd = len(model.coordinates), len(model.dampers), damper.n_states
        z = final_state[..., 2 * nq:2 * nq + nd * nzd]
        damper.check_final_states(z.reshape(z.shape[:-1] + (nd, nzd)), dt)
    t_end = time.perf_counter()

    n = n_ctrl * n_case
    settings = {"dt_s": dt, "duration_s": duration, "evaluation": evaluation,
                "controller_period_s": ctrl_steps * dt, "settle_s": settle,
                "start_time_s": k_offset * dt, "excitation": excitation.describe(),
                "model": model.name, "damper": damper.describe(),
                "sensors": sensors.describe(), "speed_kmh": speed_kmh,
                "engine": "quarter-kernel" if fast else "generic"}
    if unsummed:  # columns this kernel does not sum (NaN in raw; the result refuses them)
        settings["unsummed_columns"] = list(unsummed)
    supplied = [{name: {"value": value, "source": source} for name, (value, source)
                 in model.law_parameter_overrides(c.params).items()} for c in controllers]
    if any(supplied):  # what the laws read from the model instead of the set, per row
        settings["law_parameters_from_model"] = supplied
    result = SimulationResult(
        laws=tuple(c.law.name for c in controllers),
        labels=tuple(c.law.label for c in controllers),
        case_labels=excitation.case_labels(),
        raw=raw, final_state=final_state, history=history,
        settings=settings,
        parameters=_parameter_dicts(controllers),
        provenance=provenance(wall_time_s=t_end - t_start, kernel_time_s=t_end - t_kernel,
                              scenario_steps=n * n_steps),
        end_step=k_offset + n_steps,
        signals=signals, history_signals=hist_names,
        dampers=tuple(d.name for d in model.dampers),
        reference_outputs=tuple(model.reference_outputs),
    )
    _mark_nonfinite(result, unsummed)
    bad = np.argwhere(result.status != STATUS_OK)
    if bad.size and on_divergence == "raise":
        i, j = bad[0]
        labels = ", ".join(f"{k}={v[j]:g}" for k, v in result.case_labels.items()
                           if np.issubdtype(np.asarray(v).dtype, np.number))
        where = f"scenario {controllers[i].law.name!r} ({labels or f'case {j}'})"
        if result.status[i, j] == STATUS_NONFINITE:
            raise DivergenceError(
                f"{where} gave a non-finite metric (a sum overflowed; is the input amplitude "
                f"physical?); {len(bad)} of {n} scenarios failed")
        t_fail = result.raw[i, j, OUT_FAIL_STEP] * dt
        raise DivergenceError(
            f"{where} diverged "
            f"(NaN/Inf, or |state| above max({K.DIVERGENCE_BOUND:g}, "
            f"{K.DIVERGENCE_PER_INPUT:g}·input amplitude)) at t = {t_fail:.6g} s; "
            f"{len(bad)} of {n} scenarios failed")
    if bad.size:
        for i, j in bad:
            result.raw[i, j, [OUT_SUM_Y1_SQ, OUT_SUM_V1_SQ, OUT_SUM_A1_SQ]] = np.nan
            result.raw[i, j, N_OUT:] = np.nan
    return result


def _parameter_dicts(controllers) -> tuple:
    """Each row's parameters as a dict, made once per parameter set (the laws of a study
    group share one, and so share the dict: read-only, as a result's provenance)."""
    made: dict[int, dict] = {}
    for c in controllers:
        if id(c.params) not in made:
            made[id(c.params)] = c.params.to_dict()
    return tuple(made[id(c.params)] for c in controllers)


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


def uses_quarter_kernel(model, damper, sensors, controllers) -> bool:
    """Whether a batch runs on the hand-scheduled quarter-vehicle kernel (``_kernel``):
    the built-in quarter-lateral model, the ideal damper, perfect sensors and single-damper
    laws (built-in, or one user law). Everything else runs on the generic kernel, which
    computes the same values (``tests/test_generic_engine.py``)."""
    from ..dampers import IdealDamper
    from ..models.quarter_lateral import QuarterLateral

    if not (type(model) is QuarterLateral and type(damper) is IdealDamper
            and sensors.is_perfect):
        return False
    if any(isinstance(c.law, VectorLaw) for c in controllers):
        return False
    user = {id(c.law.kernel) for c in controllers if isinstance(c.law, UserLaw)}
    return not user or (len(user) == 1 and all(isinstance(c.law, UserLaw) for c in controllers))


def _law_row(law, params) -> np.ndarray:
    """A law's packed parameters as the kernels read them: a built-in law's with its id
    after them (one kernel runs every built-in law, :mod:`raildamp.control.dispatch`)."""
    from ..control.dispatch import pack_row

    return pack_row(law, params) if isinstance(law, ControlLaw) else law.pack(params)


def _case_speeds(excitation, speed_m_s):
    """The speed of each case [m/s]: ``speed_kmh`` if given, else the excitation's
    ``speed_kmh`` case labels (a track at several speeds), else None."""
    if speed_m_s is not None:
        return np.full(excitation.n_cases, speed_m_s)
    labels = excitation.case_labels().get("speed_kmh")
    if labels is None:
        return None
    return np.asarray(labels, dtype=float) / 3.6


def _chunk_bounds(n_units: int, chunks, progress) -> np.ndarray:
    n_chunks = int(chunks or (20 if progress else 1))
    n_chunks = max(1, min(n_chunks, n_units))
    return np.linspace(0, n_units, n_chunks + 1).astype(int)


def _run_quarter(controllers, packed_exc, n_case, *, dt, k_offset, n_steps, k0, ctrl_steps,
                 sampled, hist_every, continue_from, progress, chunks):
    """Pack and run a batch on the quarter-vehicle block kernels."""
    user_kernels = {id(c.law.kernel) for c in controllers if isinstance(c.law, UserLaw)}
    n_ctrl = len(controllers)
    # scenario (controller i, case j); each controller's cases are padded to whole blocks
    # of LANES (padding repeats the last case and is dropped afterwards)
    W = K.LANES
    per_ctrl = -(-n_case // W) * W
    n_blocks_ctrl = per_ctrl // W
    n_blocks = n_ctrl * n_blocks_ctrl
    case_of_row = np.minimum(np.arange(per_ctrl), n_case - 1)
    rows = [_law_row(c.law, c.params) for c in controllers]
    width = max(r.size for r in rows)
    law_params = np.zeros((n_blocks, width))
    law_ids = np.zeros(n_blocks, dtype=np.int64)
    model_params = np.zeros((n_blocks, 4))
    for i, (c, r) in enumerate(zip(controllers, rows)):
        sl = slice(i * n_blocks_ctrl, (i + 1) * n_blocks_ctrl)
        law_params[sl, :r.size] = r
        law_ids[sl] = c.law.law_id
        model_params[sl] = QUARTER_LATERAL.pack(c.params)
    n_rows = n_ctrl * per_ctrl
    states = np.zeros((n_rows, K.N_STATE))
    if continue_from is not None:
        prev = continue_from.final_state
        for i in range(n_ctrl):
            states[i * per_ctrl:(i + 1) * per_ctrl] = prev[i, case_of_row]
    n_hist = n_steps // hist_every if hist_every else 0
    batch = KernelBatch(
        law_ids=law_ids, law_params=law_params, model_params=model_params,
        exc_kind=np.full(n_blocks, packed_exc.kind[0], dtype=np.int64),
        exc_params=np.ascontiguousarray(np.tile(packed_exc.params[case_of_row], (n_ctrl, 1))),
        input_index=np.ascontiguousarray(np.tile(packed_exc.input_index[case_of_row], n_ctrl)),
        inputs=np.ascontiguousarray(packed_exc.inputs), dt=dt, k_offset=k_offset,
        n_steps=n_steps, k0=k0, ctrl_steps=ctrl_steps, sampled=sampled, states=states,
        hist_every=hist_every, hist=np.zeros((n_rows, n_hist, K.N_HIST)),
        out=np.zeros((n_rows, K.N_OUT + K.N_EXTRA)), lanes=W)
    kernel = _user_kernel(controllers[0].law.kernel) if user_kernels else K.run_batch
    threads = numba.get_num_threads()
    bounds = _chunk_bounds(n_blocks, chunks, progress)
    # what the progress line counts ("1 of 3") over the chunks: a kernel per law and
    # regions, and the 1-lane one where a block holds a lone case (per law, not per block:
    # a study's batch has tens of thousands of blocks)
    generic = sampled or int(packed_exc.kind[0]) != EXC_SINE
    widths = {W} | ({1} if n_case % W == 1 else set())
    needed = [] if user_kernels else list({
        id(k): k for c, r in zip(controllers, rows) for w in widths
        for k in [K.block_kernel(c.law.law_id, w, K.regions_of(r), generic)]}.values())
    with planned(needed):
        for a, b in zip(bounds[:-1], bounds[1:]):
            if b <= a:
                continue
            kernel(batch.blocks(a, b), max(1, min(b - a, 4 * threads)))
            if progress is not None:
                progress(int(b) * W, n_blocks * W)
    keep = (np.arange(n_ctrl)[:, None] * per_ctrl + np.arange(n_case)[None, :]).ravel()
    hist = batch.hist[keep].reshape(n_ctrl, n_case, n_hist, K.N_HIST) if hist_every else None
    layout = OutputLayout(tuple(s.name for s in QUARTER_LATERAL.output_signals),
                          tuple(d.name for d in QUARTER_LATERAL.dampers))
    # the stage-evaluated sine's blocks (the sweeps) leave the other outputs' sums out
    extras = sampled or int(packed_exc.kind[0]) != EXC_SINE
    raw, missing = K.block_columns(batch.out[keep], layout, extras=extras)
    return (raw.reshape(n_ctrl, n_case, layout.width),
            states[keep].reshape(n_ctrl, n_case, K.N_STATE), hist, layout.signals,
            K.HISTORY_SIGNALS, missing)


def _run_generic(controllers, packed_exc, n_case, *, model, damper, sensors, speeds_m_s, dt,
                 k_offset, n_steps, k0, ctrl_steps, sampled, hist_every, continue_from,
                 progress, chunks):
    """Pack and run a batch on the generic kernels (one per law of the batch)."""
    from . import _generic as G

    sizes = G.layout(model, damper, sensors)
    n_ctrl = len(controllers)
    n_rows = n_ctrl * n_case
    speeds = [None] * n_case if speeds_m_s is None else list(speeds_m_s)
    delays = np.array([[i.delay_s(v) for i in model.inputs] for v in speeds])
    if continue_from is not None and packed_exc.kind[0] == EXC_SAMPLED and delays.any():
        raise ParameterError("a continued run of a sampled input cannot delay its inputs "
                             "(the samples before the chunk are not kept)")

    def per_row(make):
        rows = [np.atleast_1d(np.asarray(make(c), dtype=float)) for c in controllers]
        shape = max((r.shape for r in rows), key=lambda s: s[-1])
        arr = np.zeros((n_ctrl,) + shape)
        for i, r in enumerate(rows):
            arr[i][..., :r.shape[-1]] = r
        return np.ascontiguousarray(np.repeat(arr, n_case, axis=0))

    def per_case(make):  # one row per controller and case, each at the case's speed
        rows = [np.atleast_1d(np.asarray(make(c, v), dtype=float))
                for c in controllers for v in speeds]
        arr = np.zeros((n_rows, max(r.size for r in rows)))
        for i, r in enumerate(rows):
            arr[i, :r.size] = r
        return arr

    # on a speed-dependent model the speed is in the model's parameters, and an estimator
    # designed on its linearisation is one per speed: one row per case
    if model.speed_dependent:
        pm = per_case(lambda c, v: model.pack_at_speed(c.params, v))
    else:
        pm = per_row(lambda c: model.pack(c.params))
    geometry = [model.damper_geometry(c.params) for c in controllers]
    gr = np.ascontiguousarray(np.repeat(np.array([g[0] for g in geometry], dtype=float),
                                        n_case, axis=0))
    gb = np.ascontiguousarray(np.repeat(np.array([g[1] for g in geometry], dtype=float),
                                        n_case, axis=0))
    # the laws read the model's own values where it supplies them (e.g. the spring a DV
    # law cancels on the full vehicle: VehicleModel.law_parameter_overrides)
    pl = per_row(lambda c: _law_row(c.law, model.law_parameters(c.params, c.law)))
    pd = per_row(lambda c: damper.pack(c.params))
    if model.speed_dependent:
        ps = per_case(lambda c, v: sensors.pack(c.params, sizes["nm"], speed_m_s=v))
    else:
        ps = per_row(lambda c: sensors.pack(c.params, sizes["nm"]))
    states = np.zeros((n_rows, sizes["n_state"]))
    if continue_from is not None:
        states[:] = continue_from.final_state.reshape(n_rows, -1)
    else:
        o = 2 * sizes["nq"]
        for i, c in enumerate(controllers):
            rows = slice(i * n_case, (i + 1) * n_case)
            z0 = damper.initial_state(c.params)
            for j in range(sizes["nd"]):
                states[rows, o + j * sizes["nzd"]:o + (j + 1) * sizes["nzd"]] = z0
            oz = o + sizes["nd"] * sizes["nzd"]
            states[rows, oz:oz + sizes["nzs"]] = sensors.initial_state(c.params, sizes["nm"])
    n_hist = n_steps // hist_every if hist_every else 0
    hist = np.zeros((n_rows, n_hist, sizes["n_hist"]))
    out = np.zeros((n_rows, sizes["n_out"]))
    exc = np.ascontiguousarray(np.tile(packed_exc.params, (n_ctrl, 1)))
    rows_in = np.ascontiguousarray(np.tile(packed_exc.input_index, n_ctrl))
    inputs = np.ascontiguousarray(packed_exc.inputs)
    kernels = [G.build(model, c.law, damper, sensors) for c in controllers]
    kind = int(packed_exc.kind[0])
    threads = numba.get_num_threads()
    # tasks of up to one block of lanes each, of consecutive rows that share a kernel
    # (every built-in law shares one), small enough that both threads stay busy
    step = max(1, min(G.LANES, -(-n_rows // (2 * threads))))
    tasks = []
    first = 0
    for i in range(1, n_ctrl + 1):
        if i == n_ctrl or kernels[i] is not kernels[first]:
            tasks += [(first, lo, min(lo + step, i * n_case))
                      for lo in range(first * n_case, i * n_case, step)]
            first = i

    delays_rows = np.ascontiguousarray(np.tile(delays, (n_ctrl, 1)))

    buffer_size = G.buffer_size(sizes, pm.shape[1])

    def one(task):
        i, lo, hi = task
        try:
            kernels[i](lo, hi, pm, gr, gb, pl, pd, ps, delays_rows, kind, exc, inputs, rows_in,
                       dt, k_offset, n_steps, k0, ctrl_steps, sampled, states, hist_every, hist,
                       out, np.zeros(buffer_size), np.zeros((sizes["nmem"], G.LANES)))
        except RaildampError:
            raise
        except Exception as err:  # a user's compiled function failed to compile or raised
            laws = ", ".join(dict.fromkeys(repr(controllers[r // n_case].law.name)
                                           for r in range(lo, hi)))
            raise SimulationError(
                f"model {model.name!r}, law {laws}, {damper.name} damper, "
                f"{sensors.name} sensors: the compiled kernel raised {type(err).__name__}: "
                f"{exception_summary(err)} (a compiled function must not raise: return NaN, "
                "and the row is marked diverged)") from None

    bounds = _chunk_bounds(len(tasks), chunks, progress)
    with planned(kernels):
        for a, b in zip(bounds[:-1], bounds[1:]):
            if b <= a:
                continue
            K.run_tasks(one, tasks[a:b], threads,
                        work=sum(hi - lo for _, lo, hi in tasks[a:b]) * n_steps)
            if progress is not None:
                progress(tasks[b - 1][2], n_rows)
    names = tuple(s.name for s in model.output_signals)
    hist_names = history_signal_names(names, (d.name for d in model.dampers))
    return (out.reshape(n_ctrl, n_case, -1), states.reshape(n_ctrl, n_case, -1),
            hist.reshape(n_ctrl, n_case, n_hist, -1) if hist_every else None, names,
            hist_names, ())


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


_USER_KERNELS: dict[int, Callable] = {}


def _user_kernel(kernel):
    key = id(kernel)
    if key not in _USER_KERNELS:
        _USER_KERNELS[key] = K.build_user_batch_kernel(kernel)
    return _USER_KERNELS[key]
