"""The model interface: what a vehicle model declares so that the engine can run it.

A model is a description, not a parameter set: the numbers come from a
:class:`~raildamp.parameters.ParameterSet` when a batch is packed. A model declares

- its generalised coordinates ``q`` (names and units); the state is ``x = (q, q̇)``;
- its track inputs ``u_i(t) = w(t − τ_i)``, each with its delay ``τ_i = a_i / V``: an input
  ``a_i`` metres behind the reference point (the leading wheelset) sees the track
  ``a_i/V`` later;
- its dampers: for damper ``j`` a row ``R_j`` with the relative displacement
  ``d_j = R_j·q`` and velocity ``vr_j = R_j·q̇`` across it (its force ``F_j`` acts on the
  coordinates as the generalised force ``−R_jᵀ·F_j``, by virtual work) and a row ``B_j``
  with the absolute velocity ``B_j·q̇`` and acceleration ``B_j·q̈`` of the body above it
  (what a single-damper law reads);
- optional extra measurements (a vector of named signals a multi-signal law can read);
- its equations of motion as compiled code (:attr:`VehicleModel.accelerations`);
- its output signals (names, units, compiled :attr:`VehicleModel.outputs`), from which
  metrics and histories are built, and which of them are the reference body's
  displacement, velocity and acceleration (the columns of a sweep);
- its linearisation with the dampers at a constant coefficient (:meth:`linearise`),
  which serves ``raildamp info``, the step-size check, eigen-analysis and closed-form
  frequency responses.

Compiled functions (``numba.njit``, plain float64 arrays, no allocation, never raise)::

    accelerations(q, qd, u, ud, force, p, qdd)   # writes q̈; u, ud: input values/rates
    outputs(q, qd, qdd, u, ud, force, p, out)    # writes the output signals
    measurements(q, qd, qdd, u, ud, p, out)      # writes the extra measured signals

``p`` is the model's packed parameter vector (:meth:`VehicleModel.pack`), ``force`` the
damper forces [N] (positive when the damper resists a positive ``vr``). The damper
geometry rows are packed by the engine from :meth:`VehicleModel.damper_geometry`.

See ``docs/architecture.md`` for how a model, a damper, a sensor chain, a law and an
excitation become one compiled kernel.
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .._jit import is_compiled
from ..errors import ConfigError, ParameterError, did_you_mean
from ..signals import Signal as Signal  # the shared vocabulary, re-exported
from .checks import check_model_numbers

__all__ = ["Signal", "TrackInput", "DamperSite", "Mode", "LinearModel", "VehicleModel",
           "register_model", "get_model", "list_models", "load_model_file", "DEFAULT_MODEL"]

#: The model every command uses unless told otherwise.
DEFAULT_MODEL = "quarter-lateral"


@dataclass(frozen=True)
class TrackInput:
    """A track input of a model, applied at ``position_m`` behind the reference point.

    The input seen there is the excitation delayed by ``position_m / V`` at speed ``V``.

    Attributes
    ----------
    name : str
        Name of the input (e.g. a wheelset's).
    position_m : float
        Distance behind the reference point [m] (0: at it).
    description : str
        What it is, in words.
    """

    name: str
    position_m: float = 0.0
    description: str = ""

    def delay_s(self, speed_m_s: float | None) -> float:
        """The delay [s] of this input at ``speed_m_s`` [m/s] (0 at the reference point)."""
        if self.position_m == 0.0:
            return 0.0
        if speed_m_s is None or not speed_m_s > 0:
            raise ParameterError(f"input {self.name!r} is {self.position_m:g} m behind the "
                                 "reference point: its delay needs a positive speed")
        return self.position_m / speed_m_s


@dataclass(frozen=True)
class DamperSite:
    """A place where the model has a controllable damper.

    Attributes
    ----------
    name : str
        Name of the damper (``secondary`` in the quarter-lateral model).
    description : str
        Where it is, in words.
    """

    name: str
    description: str = ""


@dataclass(frozen=True)
class Mode:
    """One mode of a linear model: damped natural frequency, damping ratio, shape.

    Attributes
    ----------
    frequency_hz : float
        Damped natural frequency [Hz].
    undamped_frequency_hz : float
        Undamped natural frequency [Hz].
    damping_ratio : float
        Damping ratio [-].
    shape : tuple of float
        Mode shape over the model's coordinates (real parts, largest component 1).
    dominant : str
        The coordinate with the largest component.
    kind : str
        ``"oscillatory"`` (a complex pair, ``ζ ≥ 0``), ``"unstable"`` (a complex pair with a
        positive real part, ``ζ < 0``), ``"overdamped"`` (a negative real eigenvalue:
        frequency 0, ``ζ = 1``) or ``"divergent"`` (a positive real eigenvalue: frequency 0,
        ``ζ = −1``).
    """

    frequency_hz: float
    undamped_frequency_hz: float
    damping_ratio: float
    shape: tuple[float, ...]  #: coordinate amplitudes (real parts), max-normalised
    dominant: str = ""  #: the coordinate with the largest amplitude
    kind: str = "oscillatory"

    @property
    def stable(self) -> bool:
        """Whether the mode decays (its eigenvalue's real part is negative)."""
        return self.kind in ("oscillatory", "overdamped") and self.damping_ratio > 0.0

    @property
    def eigenvalue_real_1_s(self) -> float:
        """The eigenvalue's real part ``−ζ·ωn`` [1/s] (positive: the mode grows)."""
        return -self.damping_ratio * 2.0 * math.pi * self.undamped_frequency_hz


@dataclass(frozen=True)
class LinearModel:
    """``M q̈ + C q̇ + K q = Ku·u + Cu·u̇`` with every damper at a constant coefficient.

    Attributes
    ----------
    mass, damping, stiffness : ndarray, shape (n_q, n_q)
        ``M`` [kg or kg·m²], ``C`` [N·s/m …] (the dampers included), ``K`` [N/m …].
    input_stiffness, input_damping : ndarray, shape (n_q, n_inputs)
        ``Ku``, ``Cu``: how the input displacements and rates enter.
    coordinates : tuple of str
        Names of ``q``.
    delays_s : tuple of float or None
        Delay of each input [s] (the model's inputs at the speed of the linearisation);
        None when a delayed input was linearised without a speed.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input_stiffness: np.ndarray
    input_damping: np.ndarray
    coordinates: tuple[str, ...]
    delays_s: tuple[float, ...] | None = ()

    @property
    def n_coordinates(self) -> int:
        """Number of coordinates ``n_q``."""
        return self.mass.shape[0]

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``ẋ = A x + Bu u + Bd u̇`` with ``x = (q, q̇)``: ``(A, Bu, Bd)``."""
        n = self.n_coordinates
        minv = np.linalg.inv(self.mass)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -minv @ self.stiffness
        a[n:, n:] = -minv @ self.damping
        bu = np.zeros((2 * n, self.input_stiffness.shape[1]))
        bd = np.zeros_like(bu)
        bu[n:] = minv @ self.input_stiffness
        bd[n:] = minv @ self.input_damping
        return a, bu, bd

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A`` [rad/s]."""
        return np.linalg.eigvals(self.state_space()[0])

    def fastest_eigenvalue_magnitude(self) -> float:
        """``max |λ(A)|`` [rad/s] (what bounds the RK4 step)."""
        return float(np.max(np.abs(self.eigenvalues())))

    def modes(self, *, mass_weighted: bool = False) -> list[Mode]:
        """The modes, lowest undamped frequency first: each complex pair once (``ζ < 0``:
        kind ``"unstable"``), and each real eigenvalue with frequency 0, ``ζ = 1``
        (``"overdamped"``, negative) or ``ζ = −1`` (``"divergent"``, positive).

        ``mass_weighted``: the dominant coordinate is the one with the largest
        ``sqrt(M_ii)·|φ_i|`` (metres and radians compared as kinetic energy does), else
        the largest ``|φ_i|``."""
        n = self.n_coordinates
        lam, vec = np.linalg.eig(self.state_space()[0])
        weight = np.sqrt(np.diag(self.mass)) if mass_weighted else np.ones(n)
        out = []
        for i in range(lam.size):
            if lam[i].imag < 0 or (lam[i].imag == 0 and abs(lam[i]) == 0):
                continue
            wn = abs(lam[i])
            shape = vec[:n, i]
            k = int(np.argmax(np.abs(shape) * weight))
            shape = shape / shape[k]
            if lam[i].imag > 0:
                zeta = float(-lam[i].real / wn)
                kind = "unstable" if lam[i].real > 0 else "oscillatory"
            else:
                zeta = -1.0 if lam[i].real > 0 else 1.0
                kind = "divergent" if lam[i].real > 0 else "overdamped"
            out.append(Mode(float(lam[i].imag / (2 * math.pi)), float(wn / (2 * math.pi)), zeta,
                            tuple(float(s.real) for s in shape), self.coordinates[k], kind))
        return sorted(out, key=lambda m: m.undamped_frequency_hz)

    def frequency_response(self, frequency_hz) -> np.ndarray:
        """Complex ``Q(jω)/W(jω)``, shape ``(n_f, n_q)``: the steady-state coordinates per
        unit excitation ``w``, each input delayed by its ``delays_s``."""
        if self.delays_s is None:
            raise ParameterError("the inputs' delays are not known: linearise with speed_m_s")
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        delays = np.asarray(self.delays_s or (0.0,) * self.input_stiffness.shape[1])
        out = np.empty((f.size, self.n_coordinates), dtype=complex)
        for i, fi in enumerate(f):
            s = 2j * math.pi * fi
            lag = np.exp(-s * delays)
            rhs = (self.input_stiffness + s * self.input_damping) @ lag
            out[i] = np.linalg.solve(s * s * self.mass + s * self.damping + self.stiffness, rhs)
        return out


class VehicleModel:
    """Base class of the models the engine runs (see the module docstring).

    Subclasses set the class attributes and implement :meth:`pack`,
    :meth:`damper_geometry` and :meth:`linear_parts`; :meth:`linearise` adds the dampers.
    """

    #: CLI name, e.g. ``"quarter-lateral"``.
    name: str = ""
    #: One line: what the model is and where it comes from.
    description: str = ""
    #: Generalised coordinates ``q``; the state is ``(q, q̇)``.
    coordinates: tuple[Signal, ...] = ()
    #: Track inputs (each with its position along the vehicle).
    inputs: tuple[TrackInput, ...] = ()
    #: Controllable dampers.
    dampers: tuple[DamperSite, ...] = ()
    #: Output signals (metrics and histories), computed by :attr:`outputs`.
    output_signals: tuple[Signal, ...] = ()
    #: Extra measured signals for multi-signal laws, computed by :attr:`measurements`.
    measurement_signals: tuple[Signal, ...] = ()
    #: Output names of the reference body's displacement, velocity and acceleration
    #: (the ``rms_*`` columns and the transmissibility of a sweep).
    reference_outputs: tuple[str, str, str] = ("", "", "")
    #: Compiled equations of motion, outputs and measurements (see the module docstring);
    #: set them as ``staticmethod(fn)`` (a compiled function is otherwise bound as a method).
    accelerations: Callable | None = None
    outputs: Callable | None = None
    measurements: Callable | None = None
    #: Whether the compiled functions live in raildamp (cached on disk) or in user code.
    builtin: bool = False
    #: Whether the equations depend on the vehicle's speed (wheel–rail creep goes as 1/V):
    #: then :meth:`pack_at_speed` and :meth:`linear_parts_at_speed` take it, and a run or a
    #: linearisation without a speed is refused.
    speed_dependent: bool = False
    #: Distinguishes compiled kernels of variants of one model (e.g. its number of
    #: dampers), which share its name.
    variant: str = ""

    # -- what subclasses provide -----------------------------------------------------------
    def pack(self, params) -> np.ndarray:
        """The model's parameter vector ``p`` from a ParameterSet (float64, SI)."""
        raise NotImplementedError

    def damper_geometry(self, params) -> tuple[np.ndarray, np.ndarray]:
        """``(R, B)``, each of shape ``(n_dampers, n_q)`` (see the module docstring)."""
        raise NotImplementedError

    def linear_parts(self, params) -> LinearModel:
        """The linear model *without* the controllable dampers (their coefficient 0)."""
        raise NotImplementedError

    def pack_at_speed(self, params, speed_m_s: float | None) -> np.ndarray:
        """:meth:`pack` at a speed [m/s] (a speed-dependent model overrides this)."""
        return self.pack(params)

    def linear_parts_at_speed(self, params, speed_m_s: float | None) -> LinearModel:
        """:meth:`linear_parts` at a speed [m/s] (a speed-dependent model overrides this)."""
        return self.linear_parts(params)

    def for_parameters(self, params) -> "VehicleModel":
        """The model a parameter set asks for: itself, or a variant of it (e.g. the full
        vehicle with one or two lateral dampers per bogie, as its set says)."""
        return self

    def passive_damping(self, params) -> float:
        """The coefficient of the passive suspension at the dampers [N·s/m]: the passive
        law's ``cs`` (``[vehicle] secondary_damping``)."""
        return params.vehicle.secondary_damping

    def law_parameter_overrides(self, params) -> dict[str, tuple[float, str]]:
        """The values of parameter-set fields that the laws read from the model instead of
        the set, on this model's dampers.

        A law's parameter can be a property of the vehicle it runs on: the DV-type laws
        (``dv``, ``new-dv``, ``sh-dv``, ``new-sh-dv``) cancel the spring across their
        damper, ``ks`` (``[vehicle] secondary_stiffness``). That field is the quarter
        model's spring; a model with its own suspension (``full-lateral``) supplies the
        spring across each of its dampers here. The default supplies nothing: the laws read
        the set as it is (the quarter model, whose spring *is* ``[vehicle]
        secondary_stiffness``).

        Parameters
        ----------
        params : ParameterSet
            The run's parameter set.

        Returns
        -------
        dict of str to (float, str)
            ``{field: (value, where it comes from)}`` for fields of
            :meth:`ParameterSet.replace`, in SI units; every damper of the model reads the
            same value.
        """
        return {}

    def law_parameters(self, params, law=None):
        """``params`` as the laws read it on this model: with
        :meth:`law_parameter_overrides` applied.

        A value of an overridden field that the user set (it differs from the field's
        default and from the model's value) is refused rather than silently replaced, if
        ``law`` reads that field (a built-in law's ``parameters``; a user law reads none;
        any field when ``law`` is None).

        Parameters
        ----------
        params : ParameterSet
            The run's parameter set.
        law : ControlLaw or UserLaw, optional
            The law that will pack it.

        Returns
        -------
        ParameterSet
            ``params``, or a copy with the model's values.

        Raises
        ------
        ParameterError
            A user-set value of a field the model supplies, read by ``law``.
        """
        overrides = self.law_parameter_overrides(params)
        if not overrides:
            return params
        from ..control import ControlLaw
        from ..parameters import ParameterSet

        default = ParameterSet()
        # a user law's parameters are its own values: it reads no field of the set
        reads = None if law is None else law.parameters if isinstance(law, ControlLaw) else ()
        for name, (value, source) in overrides.items():
            given = _field_value(params, name)
            if (reads is None or name in reads) and given != _field_value(default, name) \
                    and given != value:
                raise ParameterError(
                    f"model {self.name!r}: {name} = {given:g} is not used here: the laws read "
                    f"the model's {value:g} ({source}); change that instead")
        return params.replace(**{name: value for name, (value, _) in overrides.items()})

    def require_speed(self, speed_m_s: float | None) -> float | None:
        """``speed_m_s``, checked: a speed-dependent model refuses none or a non-positive one."""
        if not self.speed_dependent:
            return speed_m_s
        if speed_m_s is None:
            raise ParameterError(f"model {self.name!r} depends on the speed (wheel–rail creep): "
                                 "give a speed (speed_kmh, --speed-kmh)")
        from ..parameters.speed import check_speeds_kmh

        v = float(speed_m_s)
        check_speeds_kmh(v * 3.6, what=f"model {self.name!r}: the speed")
        return v

    # -- derived -------------------------------------------------------------------------
    @property
    def states(self) -> tuple[Signal, ...]:
        """State names and units: the coordinates, then their rates."""
        rates = tuple(Signal(f"{c.name}_rate", _rate_unit(c.unit), f"rate of {c.name}")
                      for c in self.coordinates)
        return tuple(self.coordinates) + rates

    def output_index(self, name: str) -> int:
        """Column of output ``name`` in :attr:`output_signals`.

        Raises
        ------
        UnknownNameError
            The model has no such output.
        """
        names = [s.name for s in self.output_signals]
        if name not in names:
            raise did_you_mean(name, names, what=f"output of model {self.name!r}")
        return names.index(name)

    def linearise(self, params, damping, *, speed_m_s: float | None = None) -> LinearModel:
        """The linear model with every damper at ``damping`` [N·s/m] (a number, or one per
        damper), its inputs delayed as at ``speed_m_s``."""
        check_model_numbers(self, params, speed_m_s=self.require_speed(speed_m_s))
        base = self.linear_parts_at_speed(params, self.require_speed(speed_m_s))
        r, _ = self.damper_geometry(params)
        c = np.broadcast_to(np.asarray(damping, dtype=float), (r.shape[0],))
        cmat = base.damping + (r.T * c) @ r
        delays = None  # unknown without a speed (the matrices do not depend on it)
        if speed_m_s is not None or all(i.position_m == 0.0 for i in self.inputs):
            delays = tuple(i.delay_s(speed_m_s) for i in self.inputs)
        return LinearModel(base.mass, cmat, base.stiffness, base.input_stiffness,
                           base.input_damping, base.coordinates, delays)

    def validate(self) -> None:
        """Check the declaration; raise :class:`ConfigError` naming what is missing."""
        what = f"model {self.name or type(self).__name__!r}"
        if not self.name:
            raise ConfigError(f"{what}: a model needs a name")
        for attr in ("coordinates", "inputs", "dampers", "output_signals"):
            if not getattr(self, attr):
                raise ConfigError(f"{what}: {attr} is empty")
        for attr in ("accelerations", "outputs"):
            if not is_compiled(getattr(self, attr)):
                raise ConfigError(f"{what}: {attr} must be a @numba.njit function")
        if self.measurement_signals and not is_compiled(self.measurements):
            raise ConfigError(f"{what}: measurement_signals need a @numba.njit measurements")
        for name in self.reference_outputs:
            if name:
                self.output_index(name)

    def describe(self) -> dict:
        """Name, description and the declared signals (for provenance and ``models``)."""
        return {"name": self.name, "description": self.description,
                "states": [f"{s.name} [{s.unit}]" for s in self.states],
                "inputs": [f"{i.name} at {i.position_m:g} m" for i in self.inputs],
                "dampers": [d.name for d in self.dampers],
                "outputs": [f"{s.name} [{s.unit}]" for s in self.output_signals],
                "measurements": [f"{s.name} [{s.unit}]" for s in self.measurement_signals]}

    def __repr__(self) -> str:
        return f"<model {self.name!r}>"


def _field_value(params, name: str):
    """The value of field ``name`` of a ParameterSet, in whichever section holds it."""
    for section in (params.vehicle, params.damper, params.control):
        if hasattr(section, name):
            return getattr(section, name)
    raise ParameterError(f"no parameter named {name!r}")


def _rate_unit(unit: str) -> str:
    return {"m": "m/s", "rad": "rad/s"}.get(unit, f"{unit}/s")


_MODELS: dict[str, VehicleModel] = {}


def register_model(model: VehicleModel, *, replace: bool = False) -> VehicleModel:
    """Add ``model`` to the registry under its name (validated first).

    Parameters
    ----------
    model : VehicleModel
        The model; :meth:`VehicleModel.validate` runs first.
    replace : bool
        Replace a different model already registered under the same name.

    Returns
    -------
    VehicleModel
        ``model``.

    Raises
    ------
    ConfigError
        An invalid model, its name taken (without ``replace``), or the name of a built-in
        model (never replaced).
    """
    _check_registrable(model, replace=replace)
    _MODELS[model.name] = model
    return model


def _check_registrable(model: VehicleModel, *, replace: bool) -> None:
    model.validate()
    known = _MODELS.get(model.name)
    if known is None or known is model:
        return
    if getattr(known, "builtin", False):
        raise ConfigError(f"a model named {model.name!r} is built in: a new model needs "
                          "another name")
    if not replace:
        raise ConfigError(f"a model named {model.name!r} is already registered")


def get_model(name: str | VehicleModel | None = None) -> VehicleModel:
    """The registered model called ``name`` (default :data:`DEFAULT_MODEL`).

    Parameters
    ----------
    name : str or VehicleModel, optional
        A registered name (``raildamp models``); a model is returned as it is.

    Returns
    -------
    VehicleModel
        The model.

    Raises
    ------
    UnknownNameError
        No model of that name.
    """
    if isinstance(name, VehicleModel):
        return name
    key = DEFAULT_MODEL if name is None else str(name).strip().lower()
    if key not in _MODELS:
        raise did_you_mean(str(name), list(_MODELS), what="model")
    return _MODELS[key]


def list_models() -> list[VehicleModel]:
    """Every registered model (built-in first).

    Returns
    -------
    list of VehicleModel
        The models, in registration order.
    """
    return list(_MODELS.values())


def load_model_file(path) -> list[VehicleModel]:
    """Import a Python file and register every :class:`VehicleModel` instance it defines
    at module level (``MODEL = MyModel()``); returns them.

    Parameters
    ----------
    path : str or path-like
        The Python file.

    Returns
    -------
    list of VehicleModel
        The models it defines, registered.

    Raises
    ------
    ConfigError
        A missing file, one that fails to import, or one without a model.
    """
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"model file {str(path)!r} is a folder: give the Python file that "
                          "defines the model")
    if not path.is_file():
        raise ConfigError(f"model file {str(path)!r} does not exist")
    # a name fixed by the path: cached kernels that use the file's functions find it again
    digest = hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:16]
    name = f"raildamp_user_model_{digest}"
    if name in sys.modules:  # already imported in this process: the same objects
        found = [v for v in vars(sys.modules[name]).values() if isinstance(v, VehicleModel)]
        if found:
            return found
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ConfigError(f"cannot import model file {str(path)!r}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except SystemExit as exc:  # the file's own exit must not end the command silently
        del sys.modules[name]
        raise ConfigError(f"model file {str(path)!r} called sys.exit({exc.code!r}) while "
                          "it was imported") from None
    except Exception as exc:  # a user file: any failure becomes one clear line
        del sys.modules[name]
        first = (str(exc).strip().splitlines() or [""])[0]
        raise ConfigError(f"model file {str(path)!r} failed to import: "
                          f"{type(exc).__name__}: {first}") from None
    found = [v for v in vars(module).values() if isinstance(v, VehicleModel)]
    if not found:
        del sys.modules[name]
        raise ConfigError(f"model file {str(path)!r} defines no VehicleModel instance "
                          "(e.g. MODEL = MyModel())")
    try:
        for model in found:  # all of them, before any is registered
            _check_registrable(model, replace=True)
    except ConfigError as exc:
        del sys.modules[name]
        raise ConfigError(f"model file {str(path)!r}: {exc}") from None
    for model in found:
        register_model(model, replace=True)
    return found
