"""A damper under prescribed motion: the force loops every MR damper paper shows.

The damper's own states are integrated by RK4 with ``x(t) = X·sin(2πft)`` given (from
rest: ``x(0) = 0``, every internal state and the command filter at 0), together with the
dissipated energy ``E = ∫F·ẋ dt``. The damper's compiled ``force`` and ``derivatives`` are
those the simulation kernel inlines, so a loop here is the damper the vehicle sees.

A damper that advances its own states (``bouc-wen``) is stepped as the simulation kernel
steps it: per step its ``advance`` to the middle of the step (for the force there) and to
its end, and ``E`` by the RK4 quadrature of ``F·ẋ`` at the step's start, middle and end.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numba
import numpy as np

from .._jit import jit, rebind
from ..errors import ParameterError, SimulationError, SizeError, StepSizeError
from .base import DamperModel, get_damper

__all__ = ["DamperLoop", "characterise", "LOOP_RATE_LIMIT", "MIN_STEPS_PER_CYCLE"]

#: ``|λ|·dt`` of the damper's fastest rate at the motion's peak velocity that a loop's step
#: keeps to (RK4 is stable to about 2.8; 0.5 keeps it accurate through a yield transition:
#: halving such a step changes the energy per cycle by < 0.1 %, ``tests/test_dampers.py``).
LOOP_RATE_LIMIT = 0.5
#: Fewest RK4 steps per cycle of the motion.
MIN_STEPS_PER_CYCLE = 2000
#: Most rows of a loop (steps per cycle × cycles + 1): 2e7 rows are 0.8 GB of results. A
#: stiffer damper (a lag of 1e-7 s needs 1e7 steps per cycle) is refused before it runs.
MAX_LOOP_ROWS = 20_000_000


def _placeholder(*args):  # pragma: no cover - rebound per damper
    return 0.0, 0.0


DFORCE = _placeholder
DDERIV = _placeholder


@jit(forceinline=True)
def _motion(amp, omega, t):
    """``(x, ẋ)`` of ``x = amp·sin(ω t)``."""
    return amp * math.sin(omega * t), amp * omega * math.cos(omega * t)


@jit(forceinline=True)
def _record(out, k, t, x, v, f, e):
    """Row ``k`` of a loop: ``(t, x, ẋ, F, E)``."""
    out[k, 0] = t
    out[k, 1] = x
    out[k, 2] = v
    out[k, 3] = f
    out[k, 4] = e


def _loop_template(c_cmd, amp, omega, dt, n_steps, p, z0, out):
    """RK4 of the damper's states (and the energy) under ``x = amp·sin(ω t)``; ``out`` rows
    ``(t, x, ẋ, F, E)`` at every step (row 0 at ``t = 0``)."""
    nz = z0.shape[0]
    n = nz + 1  # the damper's states, then E
    s = np.zeros(n)
    for i in range(nz):
        s[i] = z0[i]
    k1 = np.zeros(n)
    k2 = np.zeros(n)
    k3 = np.zeros(n)
    k4 = np.zeros(n)
    st = np.zeros(n)
    half = 0.5 * dt
    for k in range(n_steps + 1):
        t = k * dt
        x, v = _motion(amp, omega, t)
        f, ce = DFORCE(c_cmd, x, v, s, 0, p)
        _record(out, k, t, x, v, f, s[nz])
        if k == n_steps:
            break
        for stage in range(4):
            if stage == 0:
                ts = t
                for i in range(n):
                    st[i] = s[i]
            elif stage == 1:
                ts = t + half
                for i in range(n):
                    st[i] = s[i] + half * k1[i]
            elif stage == 2:
                ts = t + half
                for i in range(n):
                    st[i] = s[i] + half * k2[i]
            else:
                ts = t + dt
                for i in range(n):
                    st[i] = s[i] + dt * k3[i]
            xs, vs = _motion(amp, omega, ts)
            kk = k1 if stage == 0 else (k2 if stage == 1 else (k3 if stage == 2 else k4))
            for i in range(n):
                kk[i] = 0.0
            fs, ce = DFORCE(c_cmd, xs, vs, st, 0, p)
            DDERIV(c_cmd, xs, vs, st, 0, p, kk)
            kk[nz] = fs * vs
        for i in range(n):
            s[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    return 0


def _advance_loop_template(c_cmd, amp, omega, dt, n_steps, p, z0, out):
    """:func:`_loop_template` for a damper that advances its own states (``DADVANCE``);
    ``z0`` is advanced in place (its final states)."""
    nz = z0.shape[0]
    s = z0
    mid = np.zeros(nz)
    half = 0.5 * dt
    energy = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        x, v = _motion(amp, omega, t)
        f, ce = DFORCE(c_cmd, x, v, s, 0, p)
        _record(out, k, t, x, v, f, energy)
        if k == n_steps:
            break
        xm, vm = _motion(amp, omega, t + half)
        x1, v1 = _motion(amp, omega, t + dt)
        for i in range(nz):
            mid[i] = s[i]
        DADVANCE(c_cmd, c_cmd, x, v, xm, vm, half, mid, 0, p)
        fm, ce = DFORCE(c_cmd, xm, vm, mid, 0, p)
        DADVANCE(c_cmd, c_cmd, x, v, x1, v1, dt, s, 0, p)
        f1, ce = DFORCE(c_cmd, x1, v1, s, 0, p)
        energy += dt / 6.0 * (f * v + 4.0 * fm * vm + f1 * v1)
    return 0


DADVANCE = _placeholder
_LOOPS: dict = {}
_LOCK = threading.Lock()


def _loop_kernel(damper: DamperModel):
    key = (type(damper), damper.key())
    with _LOCK:
        if key not in _LOOPS:
            name = "loop_" + "".join(ch if ch.isalnum() else "_" for ch in damper.key())
            if damper.advances_states:
                py = rebind(_advance_loop_template, name, DFORCE=damper.force,
                            DADVANCE=damper.advance)
            else:
                py = rebind(_loop_template, name, DFORCE=damper.force,
                            DDERIV=damper.derivatives)
            _LOOPS[key] = py if numba.config.DISABLE_JIT else jit(
                py, cache=bool(getattr(damper, "builtin", False)))
        return _LOOPS[key]


@dataclass(frozen=True)
class DamperLoop:
    """A damper's response to ``x = X·sin(2πft)``: every RK4 step of every cycle.

    Attributes
    ----------
    time_s, displacement_m, velocity_m_s, force_n : ndarray
        Time [s], imposed displacement [m] and velocity [m/s], damper force [N] at every step.
    energy_j : ndarray
        Energy dissipated from ``t = 0`` (``∫F·ẋ dt``) [J].
    steps_per_cycle : int
        RK4 steps per cycle of the motion.
    command : float
        The constant command (coefficient [N·s/m] or voltage [V]).
    """

    time_s: np.ndarray
    displacement_m: np.ndarray
    velocity_m_s: np.ndarray
    force_n: np.ndarray
    energy_j: np.ndarray  #: dissipated energy ``∫F·ẋ dt`` from t = 0 [J]
    steps_per_cycle: int
    command: float

    @property
    def dt_s(self) -> float:
        """The RK4 step [s]."""
        return float(self.time_s[1] - self.time_s[0])

    def _last(self) -> slice:
        return slice(len(self.time_s) - 1 - self.steps_per_cycle, len(self.time_s))

    @property
    def last_cycle_energy_j(self) -> float:
        """Energy dissipated over the last cycle [J]."""
        e = self.energy_j[self._last()]
        return float(e[-1] - e[0])

    @property
    def last_cycle_peak_force_n(self) -> float:
        """Largest ``|F|`` over the last cycle [N]."""
        return float(np.max(np.abs(self.force_n[self._last()])))

    def equivalent_coefficient(self) -> float:
        """Equivalent viscous coefficient of the last cycle [N·s/m], from the force at its
        peak velocities: ``(F(ẋ = +v̂) − F(ẋ = −v̂)) / (2·v̂)`` (the chord of the
        force–velocity loop; a constant offset such as a gas preload cancels)."""
        sl = self._last()
        v, f = self.velocity_m_s[sl], self.force_n[sl]
        i, j = int(np.argmax(v)), int(np.argmin(v))
        return float((f[i] - f[j]) / (v[i] - v[j]))


def characterise(damper="bouc-wen", *, amplitude_m: float = 0.01, frequency_hz: float = 2.5,
                 command: float = 0.0, cycles: int = 4, params=None,
                 steps_per_cycle: int | None = None) -> DamperLoop:
    """Drive ``damper`` with ``x = X·sin(2πft)`` from rest and record its force.

    Parameters
    ----------
    damper : str or DamperModel
        The damper (a name is built with its defaults). A voltage-driven damper is driven
        by ``command`` [V] through its inverse model: give it ``inverse="none"`` to apply
        the voltage directly (a name is built so).
    amplitude_m, frequency_hz : float
        ``X`` [m] and ``f`` [Hz] of the motion.
    command : float
        The law's output held constant: a coefficient [N·s/m] for ``ideal`` and ``lag``, a
        voltage [V] for a voltage-driven damper with ``inverse="none"``.
    cycles : int
        Whole cycles of the motion.
    params : ParameterSet, optional
        The parameters the damper packs (default the paper's).
    steps_per_cycle : int, optional
        RK4 steps per cycle (default: at least :data:`MIN_STEPS_PER_CYCLE`, and, for a
        damper whose states are RK4 states, enough that the damper's fastest rate at the
        motion's peak velocity times ``dt`` is at most :data:`LOOP_RATE_LIMIT`; a damper
        that advances its own states sub-steps them as in a simulation).

    Returns
    -------
    DamperLoop
        Every step of every cycle, with the last cycle's energy, peak force and equivalent
        coefficient.

    Raises
    ------
    ParameterError
        A non-positive amplitude, frequency or number of cycles, or a bad command.
    StepSizeError
        ``steps_per_cycle`` too few for the damper's rate (RK4 states), or a step that
        needs more sub-steps than the damper allows (states it advances itself).
    SizeError
        More than :data:`MAX_LOOP_ROWS` rows (a very stiff damper's automatic step).
    SimulationError
        The force became NaN or infinite (parameters outside the model's range).
    """
    from ..parameters import ParameterSet

    if isinstance(damper, str):
        from .commanded import CommandedDamper

        probe = get_damper(damper)
        damper = get_damper(damper, inverse="none") if isinstance(probe, CommandedDamper) \
            else probe
    params = ParameterSet() if params is None else params
    for name, value in (("amplitude_m", amplitude_m), ("frequency_hz", frequency_hz)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} must be positive, got {value!r}")
    if int(cycles) != cycles or cycles < 1:
        raise ParameterError(f"cycles must be a positive whole number, got {cycles!r}")
    command = float(command)
    if not math.isfinite(command) or command < 0:
        raise ParameterError(f"the command must be a non-negative number, got {command!r}")
    omega = 2.0 * math.pi * frequency_hz
    period = 1.0 / frequency_hz
    # states the damper advances itself are sub-stepped there: no rate limit on dt
    rate = 0.0 if damper.advances_states else damper.motion_rate(params, amplitude_m * omega)
    needed = max(MIN_STEPS_PER_CYCLE, int(math.ceil(rate * period / LOOP_RATE_LIMIT)))
    if steps_per_cycle is None:
        steps_per_cycle = needed
    elif int(steps_per_cycle) != steps_per_cycle or steps_per_cycle < 1:
        raise ParameterError(f"steps_per_cycle must be a positive whole number, got "
                             f"{steps_per_cycle!r}")
    elif rate * period / steps_per_cycle > 2.5:
        raise StepSizeError(
            f"{steps_per_cycle} steps per cycle (dt = {period / steps_per_cycle:.3g} s) are "
            f"too few for the {damper.name} damper's rate {rate:.4g} 1/s at this motion: "
            f"use at least {int(math.ceil(rate * period / 2.5))}")
    steps_per_cycle = int(steps_per_cycle)
    n_steps = steps_per_cycle * int(cycles)
    if n_steps + 1 > MAX_LOOP_ROWS:
        raise SizeError(
            f"the {damper.name} damper's loop needs {steps_per_cycle:.3g} steps per cycle × "
            f"{int(cycles)} cycles = {n_steps + 1:.3g} rows (its fastest rate {rate:.3g} 1/s), "
            f"more than {MAX_LOOP_ROWS:.0e}: use fewer cycles, a lower frequency or a less "
            "stiff damper")
    out = np.zeros((n_steps + 1, 5))
    p = np.ascontiguousarray(damper.pack(params), dtype=float)
    z0 = np.zeros(damper.n_states)
    _loop_kernel(damper)(command, float(amplitude_m), omega, period / steps_per_cycle, n_steps,
                         p, z0, out)
    if damper.advances_states:
        damper.check_final_states(z0[None, :], period / steps_per_cycle)
    bad = np.flatnonzero(~np.all(np.isfinite(out[:, 3:5]), axis=1))
    if bad.size:
        what = "force" if not np.isfinite(out[bad[0], 3]) else "dissipated energy"
        raise SimulationError(
            f"the {damper.name} damper's {what} became "
            f"{float(out[bad[0], 3 if what == 'force' else 4])!r}"
            f" at t = {out[bad[0], 0]:.6g} s: its parameters or the motion (amplitude "
            f"{amplitude_m:g} m) are outside the range the model can integrate")
    return DamperLoop(time_s=out[:, 0], displacement_m=out[:, 1], velocity_m_s=out[:, 2],
                      force_n=out[:, 3], energy_j=out[:, 4], steps_per_cycle=steps_per_cycle,
                      command=command)
