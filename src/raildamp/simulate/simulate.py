"""The simulation entry point: the one place that joins model, parameters, law and input."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numba
import numpy as np

from ..control import ControlLaw, UserLaw, get_law, pack_parameters
from ..errors import DivergenceError, ParameterError, StepSizeError
from ..models import QuarterLateralModel
from ..parameters import ParameterSet
from . import _kernel as K

__all__ = ["Controller", "simulate", "EVALUATION_MODES", "check_step_size"]

EVALUATION_MODES = ("stage", "sampled")

#: RK4's stability boundary is |λ·dt| ≈ 2.6–2.8 along the real and imaginary axes; stay
#: clearly inside it.
RK4_STABILITY_LIMIT = 2.5


@dataclass(frozen=True)
class Controller:
    """A law with the parameter set it runs under (one row of a result)."""

    law: ControlLaw | UserLaw
    params: ParameterSet

    def __init__(self, law, params: ParameterSet | None = None):
        law = law if isinstance(law, (ControlLaw, UserLaw)) else get_law(law)
        params = ParameterSet() if params is None else params
        if not isinstance(params, ParameterSet):
            raise ParameterError("params must be a ParameterSet")
        object.__setattr__(self, "law", law)
        object.__setattr__(self, "params", params)

    def packed(self) -> np.ndarray:
        if isinstance(self.law, UserLaw):
            return self.law.pack(self.params)
        return pack_parameters(self.law, self.params)


def check_step_size(params_list: Sequence[ParameterSet], dt: float, max_frequency_hz: float) -> None:
    """Refuse a step too large for the fastest mode (RK4 stability) or for the input.

    Raises
    ------
    StepSizeError
        If ``max |λ(A(c))|·dt > 2.5`` for any damper coefficient the laws can set
        (``cmin``, ``cmax``, ``cs``), or the input has fewer than 10 steps per period.
    """
    seen = set()
    for p in params_list:
        key = (p.vehicle, p.damper)
        if key in seen:
            continue
        seen.add(key)
        model = QuarterLateralModel(p.vehicle)
        lam = model.fastest_eigenvalue_magnitude(
            (p.damper.cmin, p.damper.cmax, p.vehicle.secondary_damping))
        if lam * dt > RK4_STABILITY_LIMIT:
            raise StepSizeError(
                f"dt = {dt:g} s is too large for the fastest mode (|λ| = {lam:.4g} rad/s): "
                f"RK4 needs |λ|·dt <= {RK4_STABILITY_LIMIT}, i.e. dt <= "
                f"{RK4_STABILITY_LIMIT / lam:.3g} s")
    if max_frequency_hz > 0 and max_frequency_hz * dt > 0.1:
        raise StepSizeError(
            f"dt = {dt:g} s gives fewer than 10 steps per period of the {max_frequency_hz:g} Hz "
            f"input; use dt <= {0.1 / max_frequency_hz:.3g} s")


def _as_controllers(laws, params) -> list[Controller]:
    if isinstance(laws, (str, ControlLaw, UserLaw, Controller)):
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


def simulate(laws, excitation, *, params: ParameterSet | None = None, duration: float = 100.0,
             dt: float = 1e-3, evaluation: str = "stage", controller_period: float | None = None,
             settle: float = 0.0, history_every: int | None = None, continue_from=None,
             on_divergence: str = "raise", progress: Callable[[int, int], None] | None = None,
             chunks: int | None = None) -> "SimulationResult":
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

    check_step_size([c.params for c in controllers], dt, excitation.max_frequency_hz())

    n_ctrl, n_case = len(controllers), excitation.n_cases
    k_offset = 0
    if continue_from is not None:
        if continue_from.raw.shape[:2] != (n_ctrl, n_case):
            raise ParameterError("continue_from must be a result of the same batch shape")
        if evaluation == "sampled" and continue_from.end_step % ctrl_steps:
            raise ParameterError("a continued sampled run must start on a controller period")
        k_offset = continue_from.end_step
    packed_exc = excitation.pack(dt=dt, n_steps=n_steps, k_offset=k_offset)

    # -- pack the batch, scenario = (controller i, case j), row-major
    user_kernels = {id(c.law.kernel) for c in controllers if isinstance(c.law, UserLaw)}
    if user_kernels and (len(user_kernels) > 1 or
                         any(not isinstance(c.law, UserLaw) for c in controllers)):
        raise ParameterError("a batch holds either built-in laws or one user law kernel")
    # scenario (controller i, case j); each controller's cases are padded to whole blocks
    # of LANES (padding repeats the last case and is dropped afterwards)
    W = K.LANES
    per_ctrl = -(-n_case // W) * W
    n_blocks_ctrl = per_ctrl // W
    n_blocks = n_ctrl * n_blocks_ctrl
    case_of_row = np.minimum(np.arange(per_ctrl), n_case - 1)
    rows = [c.packed() for c in controllers]
    width = max(r.size for r in rows)
    law_params = np.zeros((n_blocks, width))
    law_ids = np.zeros(n_blocks, dtype=np.int64)
    model_params = np.zeros((n_blocks, 4))
    for i, (c, r) in enumerate(zip(controllers, rows)):
        sl = slice(i * n_blocks_ctrl, (i + 1) * n_blocks_ctrl)
        law_params[sl, :r.size] = r
        law_ids[sl] = c.law.law_id
        v = c.params.vehicle
        model_params[sl] = (v.carbody_mass, v.bogie_mass, v.secondary_stiffness,
                            v.primary_stiffness)
    if len(set(packed_exc.kind.tolist())) != 1:
        raise ParameterError("all cases of one excitation must be of one kind")
    exc_kind = np.full(n_blocks, packed_exc.kind[0], dtype=np.int64)
    exc_params = np.ascontiguousarray(np.tile(packed_exc.params[case_of_row], (n_ctrl, 1)))
    input_index = np.ascontiguousarray(np.tile(packed_exc.input_index[case_of_row], n_ctrl))
    inputs = np.ascontiguousarray(packed_exc.inputs)
    n_rows = n_ctrl * per_ctrl
    states = np.zeros((n_rows, K.N_STATE))
    if continue_from is not None:
        prev = continue_from.final_state
        for i in range(n_ctrl):
            states[i * per_ctrl:(i + 1) * per_ctrl] = prev[i, case_of_row]
    hist_every = int(history_every or 0)
    n_hist = n_steps // hist_every if hist_every else 0
    hist = np.zeros((n_rows, n_hist, K.N_HIST))
    out = np.zeros((n_rows, K.N_OUT))

    kernel = K.run_batch
    if user_kernels:
        kernel = _user_kernel(controllers[0].law.kernel)

    # -- run, in chunks of blocks when progress is reported
    n_chunks = int(chunks or (20 if progress else 1))
    n_chunks = max(1, min(n_chunks, n_blocks))
    bounds = np.linspace(0, n_blocks, n_chunks + 1).astype(int)
    threads = numba.get_num_threads()
    t_kernel = time.perf_counter()
    for a, b in zip(bounds[:-1], bounds[1:]):
        if b <= a:
            continue
        ra, rb = a * W, b * W
        kernel(law_ids[a:b], law_params[a:b], model_params[a:b], exc_kind[a:b],
               exc_params[ra:rb], input_index[ra:rb], inputs, dt, k_offset, n_steps, k0,
               ctrl_steps, evaluation == "sampled", states[ra:rb], hist_every, hist[ra:rb],
               out[ra:rb], max(1, min(b - a, 4 * threads)))
        if progress is not None:
            progress(int(b) * W, n_blocks * W)
    t_end = time.perf_counter()

    keep = (np.arange(n_ctrl)[:, None] * per_ctrl + np.arange(n_case)[None, :]).ravel()
    n = n_ctrl * n_case
    result = SimulationResult(
        laws=tuple(c.law.name for c in controllers),
        labels=tuple(c.law.label for c in controllers),
        case_labels=excitation.case_labels(),
        raw=out[keep].reshape(n_ctrl, n_case, K.N_OUT),
        final_state=states[keep].reshape(n_ctrl, n_case, K.N_STATE),
        history=hist[keep].reshape(n_ctrl, n_case, n_hist, K.N_HIST) if hist_every else None,
        settings={"dt_s": dt, "duration_s": duration, "evaluation": evaluation,
                  "controller_period_s": ctrl_steps * dt, "settle_s": settle,
                  "start_time_s": k_offset * dt, "excitation": excitation.describe()},
        parameters=tuple(c.params.to_dict() for c in controllers),
        provenance=provenance(wall_time_s=t_end - t_start, kernel_time_s=t_end - t_kernel,
                              scenario_steps=n * n_steps),
        end_step=k_offset + n_steps,
    )
    bad = np.argwhere(result.status != K.STATUS_OK)
    if bad.size and on_divergence == "raise":
        i, j = bad[0]
        labels = ", ".join(f"{k}={v[j]:g}" for k, v in result.case_labels.items()
                           if np.issubdtype(np.asarray(v).dtype, np.number))
        t_fail = result.raw[i, j, K.OUT_FAIL_STEP] * dt
        raise DivergenceError(
            f"scenario {controllers[i].law.name!r} ({labels or f'case {j}'}) diverged "
            f"(NaN/Inf or |state| > {K.DIVERGENCE_BOUND:g}) at t = {t_fail:.6g} s; "
            f"{len(bad)} of {n} scenarios diverged")
    if bad.size:
        for i, j in bad:
            result.raw[i, j, [K.OUT_SUM_Y1_SQ, K.OUT_SUM_V1_SQ, K.OUT_SUM_A1_SQ]] = np.nan
    return result


_USER_KERNELS: dict[int, Callable] = {}


def _user_kernel(kernel):
    key = id(kernel)
    if key not in _USER_KERNELS:
        _USER_KERNELS[key] = K.build_user_batch_kernel(kernel)
    return _USER_KERNELS[key]
