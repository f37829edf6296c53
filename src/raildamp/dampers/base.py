"""The damper interface: how a commanded coefficient becomes a force.

A damper model is a description with compiled pieces the engine inlines into its kernel
(``numba.njit``, plain arrays, never raise)::

    force(c_cmd, d, vr, z, iz, p) -> (F, c_eff)  # force [N], effective coefficient [N·s/m]
    derivatives(c_cmd, d, vr, z, iz, p, dz)       # writes ż of the damper's own states

``c_cmd`` is the law's clipped coefficient [N·s/m], ``d``/``vr`` the relative displacement
[m] and velocity [m/s] across the damper, ``z[iz:iz + n_states]`` the damper's own states
(part of the RK4 state, integrated with the body states; ``derivatives`` writes
``dz[iz:iz + n_states]``) and ``p`` its packed parameters. ``F`` is positive when it
resists a positive ``vr``.

A damper whose states are too stiff for the body's step advances them itself
(``advances_states = True``, e.g. ``bouc-wen``): its states are then not RK4 states
(``derivatives`` writes nothing) and it provides::

    advance(c_a, c_b, d0, vr0, d1, vr1, h, z, iz, p)  # z[iz:iz + n_states] over h, in place

which moves its states over a time ``h`` along the relative motion from ``(d0, vr0)`` to
``(d1, vr1)`` (the law's coefficient going from ``c_a`` to ``c_b``). At each RK4 stage
the engine advances a copy of the step's starting states to the stage's time and state,
so the body sees the force of the states at that stage; at the end of the step it advances
the states themselves along the accepted motion (``docs/dampers.md``).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import UnknownNameError, did_you_mean
from ..signals import Signal

__all__ = ["DamperModel", "register_damper", "get_damper", "list_dampers", "DEFAULT_DAMPER"]

#: The damper every command uses unless told otherwise.
DEFAULT_DAMPER = "ideal"


class DamperModel:
    """Base class of damper models (see the module docstring)."""

    name: str = ""
    description: str = ""
    #: The damper's own states (per damper), integrated by RK4 with the body states.
    state_signals: tuple[Signal, ...] = ()
    force: Callable | None = None
    derivatives: Callable | None = None
    #: Whether the damper advances its own states (``advance``) instead of the body's RK4.
    advances_states: bool = False
    advance: Callable | None = None
    builtin: bool = False

    @property
    def n_states(self) -> int:
        """Number of the damper's own states (``len(state_signals)``)."""
        return len(self.state_signals)

    def pack(self, params) -> np.ndarray:
        """The damper's parameter vector (float64, SI); at least one entry."""
        return np.zeros(1)

    def initial_state(self, params) -> np.ndarray:
        """The damper's states at ``t = 0`` (length :attr:`n_states`)."""
        return np.zeros(self.n_states)

    def fastest_rate(self, params) -> float:
        """The largest rate [1/s] of the damper's own dynamics (0 if it has none): the
        RK4 step check adds it to the vehicle's modes."""
        return 0.0

    def motion_rate(self, params, velocity_m_s: float) -> float:
        """The largest rate [1/s] of the damper's own dynamics at relative velocities up to
        ``velocity_m_s`` (prescribed-motion loops); by default :meth:`fastest_rate`."""
        return self.fastest_rate(params)

    def step_check_coefficients(self, params) -> tuple[float, ...]:
        """Incremental damping coefficients [N·s/m] the damper can apply beyond the laws'
        ``[cmin, cmax]`` (e.g. a regularised yield force's slope at ``vr = 0``): the RK4
        step check linearises the vehicle at these too."""
        return ()

    def check_limits(self, params) -> None:
        """Raise :class:`~raildamp.errors.ParameterError` if the laws' coefficient range of
        ``params`` cannot be applied by this damper (voltage-driven dampers)."""

    def check_final_states(self, z_final: np.ndarray, dt: float) -> None:
        """Raise :class:`~raildamp.errors.SimulationError` if a run's final damper states
        (``(..., n_states)``) show the result cannot be trusted (the kernel never raises)."""

    def options(self) -> dict:
        """The options that rebuild this damper: ``get_damper(self.name, **options)``."""
        return {}

    def key(self) -> str:
        """What distinguishes compiled kernels of this damper (its name)."""
        return self.name

    def describe(self) -> dict:
        """The name and description, JSON-able, for a result's settings."""
        return {"name": self.name, "description": self.description}

    def __repr__(self) -> str:
        return f"<damper {self.name!r}>"


_DAMPERS: dict[str, type] = {}


def register_damper(cls: type) -> type:
    """Class decorator: make ``cls`` (a :class:`DamperModel`) selectable by name.

    Parameters
    ----------
    cls : type
        A :class:`DamperModel` subclass with a unique ``name``.

    Returns
    -------
    type
        ``cls`` itself (a decorator).
    """
    _DAMPERS[cls.name] = cls
    return cls


def get_damper(name: "str | DamperModel | None" = None, **options) -> DamperModel:
    """A damper model by name (default :data:`DEFAULT_DAMPER`), built with ``options``.

    Parameters
    ----------
    name : str or DamperModel, optional
        ``ideal`` (default), ``lag``, ``bingham``, ``bouc-wen`` or a registered damper; a
        damper model is returned as it is.
    **options
        The model's keyword options (e.g. ``tau_s`` [s], ``inverse``).

    Returns
    -------
    DamperModel
        The damper model built with ``options``.

    Raises
    ------
    UnknownNameError
        No damper model of that name.
    ParameterError
        Options given with an instance, or rejected by the model.
    """
    if isinstance(name, DamperModel):
        if options:
            from ..errors import ParameterError

            raise ParameterError("damper options go with a damper name, not an instance")
        return name
    if isinstance(name, dict):  # a spec: {"model": NAME, **options}
        spec = dict(name)
        name = spec.pop("model", None)
        options = {**spec, **options}
    key = DEFAULT_DAMPER if name is None else str(name).strip().lower()
    if key not in _DAMPERS:
        raise did_you_mean(str(name), list(_DAMPERS), what="damper model")
    cls = _DAMPERS[key]
    import inspect

    params = inspect.signature(cls.__init__).parameters
    if not any(p.kind is p.VAR_KEYWORD for p in params.values()):
        known = [n for n in params if n != "self"]
        for option in options:
            if option not in known:
                raise did_you_mean(option, known, what=f"{key} damper option") if known else \
                    UnknownNameError(f"the {key} damper takes no options, got {option!r}")
    return cls(**options)


def list_dampers() -> list[type[DamperModel]]:
    """The registered damper model classes, in registration order.

    Returns
    -------
    list of type
        The :class:`DamperModel` subclasses, selectable by their ``name``.
    """
    return list(_DAMPERS.values())
