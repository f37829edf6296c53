"""The sensor-chain interface: what stands between the vehicle and the law.

The engine hands a sensor chain the *true* measurement vector ``m``: for each damper
``j`` its four local signals ``(d_j, vr_j, v_body_j, a_body_j)`` (relative displacement
[m] and velocity [m/s], absolute velocity [m/s] and held acceleration [m/s²] of the body
above it), then the model's extra measurements. The chain returns what the controller
sees, of the same layout. Its compiled pieces (``numba.njit``, plain arrays)::

    measure(m, z, iz, mem, p, out)        # writes the measured vector
    derivatives(m, z, iz, mem, p, dz)     # writes ż of the chain's continuous states
    sample(m, z, iz, mem, p, step, cmd)   # at each controller sample: updates ``mem``

``z[iz:iz + n_states]`` are continuous states (``derivatives`` writes the same entries of
``dz``) (filters, estimators), integrated by RK4 with the body
states; ``mem`` is a sampled controller's memory (delay lines, held samples, a noise
generator's state), the only state the engine keeps outside the integrator. ``sample``
runs at the start of every controller period (every step under ``stage`` evaluation).
``cmd`` holds, for a chain that sets ``needs_commands``, the coefficient each damper's law
commanded over the period now ending [N·s/m] (what an estimator that knows the controller's
force reads); otherwise its contents are unspecified. A chain's ``sample`` may also take
the six arguments without ``cmd`` (the engine adapts it).

A chain that sets ``needs_relative_acceleration`` receives a longer true vector: after the
model's extra measurements, each damper's held relative acceleration ``R_j·q̈`` [m/s²]
(with ``a_body_j`` it gives the lower body's acceleration ``a_body_j − R_j·q̈``, for a
bogie accelerometer); what it writes to ``out`` keeps the law's layout. A chain whose
layout depends on the model or the time step returns a copy made for them from
:meth:`SensorChain.bind`.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import ParameterError, did_you_mean

__all__ = ["SensorChain", "register_sensors", "get_sensors", "list_sensors", "DEFAULT_SENSORS"]

#: The sensor chain every command uses unless told otherwise.
DEFAULT_SENSORS = "perfect"


class SensorChain:
    """Base class of sensor chains (see the module docstring)."""

    name: str = ""
    description: str = ""
    measure: Callable | None = None
    derivatives: Callable | None = None
    sample: Callable | None = None
    builtin: bool = False
    needs_relative_acceleration: bool = False
    needs_commands: bool = False  #: ``sample`` reads the laws' coefficients (``cmd``)
    takes_options: bool = True  #: False: get_sensors refuses any option

    def bind(self, model, *, dt: float, evaluation: str, controller_steps: int) -> "SensorChain":
        """The chain made for one run: ``model`` (its dampers and measurements), the RK4
        step ``dt`` [s] and how the law is evaluated. Validates; default: the chain itself."""
        return self

    def n_states(self, n_signals: int) -> int:
        """Continuous states for a measurement vector of ``n_signals`` entries."""
        return 0

    def n_memory(self, n_signals: int) -> int:
        """Sampled memory entries for ``n_signals`` measured signals."""
        return 0

    def pack(self, params, n_signals: int, *, speed_m_s: float | None = None) -> np.ndarray:
        """The chain's parameter vector (float64, SI); at least one entry. ``speed_m_s`` is
        the case's speed on a speed-dependent model (the engine packs one row per case
        there): an estimator designed on the model's linearisation needs it."""
        return np.zeros(1)

    def initial_state(self, params, n_signals: int) -> np.ndarray:
        """The continuous states at ``t = 0`` for ``n_signals`` measured signals (zeros)."""
        return np.zeros(self.n_states(n_signals))

    def fastest_rate(self, params) -> float:
        """The largest rate [1/s] of the chain's continuous dynamics (0 if none)."""
        return 0.0

    @property
    def is_perfect(self) -> bool:
        """True when the controller sees the true signals (no states, no memory)."""
        return False

    def key(self) -> str:
        """What distinguishes compiled kernels of this chain (its name)."""
        return self.name

    def describe(self) -> dict:
        """The name and description, JSON-able, for a result's settings."""
        return {"name": self.name, "description": self.description}

    def __repr__(self) -> str:
        return f"<sensors {self.name!r}>"


_SENSORS: dict[str, type] = {}


def register_sensors(cls: type) -> type:
    """Class decorator: make ``cls`` (a :class:`SensorChain`) selectable by name.

    Parameters
    ----------
    cls : type
        A :class:`SensorChain` subclass with a unique ``name``.

    Returns
    -------
    type
        ``cls`` itself (a decorator).
    """
    _SENSORS[cls.name] = cls
    return cls


def get_sensors(name: "str | SensorChain | None" = None, **options) -> SensorChain:
    """A sensor chain by name (default :data:`DEFAULT_SENSORS`), built with ``options``.

    Parameters
    ----------
    name : str or SensorChain, optional
        ``perfect`` (default) or a registered chain; a chain is returned as it is.
    **options
        The chain's keyword options.

    Returns
    -------
    SensorChain
        The sensor chain built with ``options``.
    """
    if isinstance(name, SensorChain):
        return name
    key = DEFAULT_SENSORS if name is None else str(name).strip().lower()
    if key not in _SENSORS:
        raise did_you_mean(str(name), list(_SENSORS), what="sensor chain")
    options = {k: v for k, v in options.items() if v is not None}  # None: not given
    cls = _SENSORS[key]
    if options and not cls.takes_options:
        raise ParameterError(f"the {key!r} sensor chain takes no options (got "
                             f"{', '.join(sorted(options))})")
    return cls(**options)


def list_sensors() -> list[type[SensorChain]]:
    """The registered sensor chain classes, in registration order.

    Returns
    -------
    list of type
        The :class:`SensorChain` subclasses, selectable by their ``name``.
    """
    return list(_SENSORS.values())
