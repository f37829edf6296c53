"""The numbers a model gives, checked where they enter: shapes, finiteness, a mass matrix
that can be inverted, compiled functions that run.

A built-in model is right by construction; a user's model (``--model-file``, or a
:class:`~raildamp.models.VehicleModel` subclass passed to :func:`~raildamp.simulate`) is
checked once per parameter set and speed before it is linearised or run, so that a wrong
shape or a function that raises ends in one :class:`~raildamp.errors.ModelError` naming the
model and the part, not in a traceback from numpy or numba.
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import ModelError, RaildampError

__all__ = ["check_model_numbers", "compare_linear_forms", "exception_summary",
           "LINEAR_FORM_TOLERANCE"]

#: A mass matrix whose condition number exceeds this cannot be inverted in float64 to any
#: useful accuracy (a coordinate without mass or inertia).
MAX_MASS_CONDITION = 1e12

_CHECKED: dict[tuple, bool] = {}

#: Largest difference between a hand-written linear form and the derived one, relative to
#: the largest entry of the matrix compared (``M⁻¹K``, ``M⁻¹C``, ``M⁻¹Ku``, ``M⁻¹Cu``,
#: ``M⁻¹Rᵀ``): far above the derivation's rounding (1e-12 on the built-in models), far
#: below any wrong term.
LINEAR_FORM_TOLERANCE = 1e-6


def exception_summary(exc: BaseException) -> str:
    """One line of an exception's message: its first line, or for numba's compile errors
    (pages long) the line that says what failed and where in the user's file."""
    text = str(exc)
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if not lines:
        return type(exc).__name__
    first = lines[1] if lines[0].startswith("Failed in") and len(lines) > 1 else lines[0]
    where = re.search(r'File "([^"]+)", line (\d+)', text)
    if where:
        first += f" ({where.group(1)}, line {where.group(2)})"
    return first[:300]


def _call(model, part: str, fn, *args):
    try:
        return fn(*args)
    except RaildampError:
        raise
    except Exception as exc:  # a user's code: any failure becomes one clear line
        raise ModelError(f"model {model.name!r}: {part} raised {type(exc).__name__}: "
                         f"{exception_summary(exc)}") from None


def _array(model, part: str, value, shape: tuple[int, ...] | None, meaning: str = "") -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"model {model.name!r}: {part} is not an array of numbers") from None
    if shape is not None and a.shape != shape:
        why = f" ({meaning})" if meaning else ""
        raise ModelError(f"model {model.name!r}: {part} has shape {a.shape}, expected "
                         f"{shape}{why}")
    if not np.all(np.isfinite(a)):
        raise ModelError(f"model {model.name!r}: {part} has a non-finite entry")
    return a


def check_model_numbers(model, params, *, speed_m_s: float | None = None) -> None:
    """Check what ``model`` computes for ``params`` at ``speed_m_s`` [m/s].

    The parameter vector (1-D, finite), the damper geometry ``(R, B)`` (each
    ``n_dampers × n_q``), the linear parts (``M``, ``C``, ``K``: ``n_q × n_q``; ``Ku``,
    ``Cu``: ``n_q × n_inputs``; all finite; ``M`` invertible), and one call of each
    compiled function at rest (``q = q̇ = u = u̇ = 0``, no damper force), whose results must
    be finite; a linear form the model writes itself must agree with the one derived from
    its ``accelerations`` (:data:`LINEAR_FORM_TOLERANCE`). A built-in model is not checked
    beyond its own parameters: every model refuses a value of a model parameter it does
    not declare (:meth:`~raildamp.models.VehicleModel.parameter_values`).

    Raises
    ------
    ModelError
        Naming the model and the part that is wrong.
    """
    if params.model_parameters:
        model.parameter_values(params)  # a value for a parameter the model lacks
    if getattr(model, "builtin", False):
        return
    nq, nd, nin = len(model.coordinates), len(model.dampers), len(model.inputs)
    packed = _call(model, "pack()", model.pack_at_speed, params, speed_m_s)
    p = _array(model, "pack()'s parameter vector", packed, None)
    if p.ndim != 1:
        raise ModelError(f"model {model.name!r}: pack() must return a 1-D vector, got shape "
                         f"{p.shape}")
    key = (id(model), p.tobytes(), repr(params.vehicle), params.model_parameters, speed_m_s)
    if key in _CHECKED:
        return
    geometry = _call(model, "damper_geometry()", model.damper_geometry, params)
    if not (isinstance(geometry, tuple) and len(geometry) == 2):
        raise ModelError(f"model {model.name!r}: damper_geometry() must return (R, B)")
    for name, g in zip(("R", "B"), geometry):
        _array(model, f"damper_geometry()'s {name}", g, (nd, nq),
               f"{nd} damper(s) × {nq} coordinates")
    # a derived linear form runs accelerations(): a failure there is named as such
    part = "linear_parts()" if model.writes_linear_parts else "accelerations()"
    lin = _call(model, part, model.linear_parts_at_speed, params, speed_m_s)
    square = (nq, nq)
    mass = _array(model, "linear_parts()'s mass matrix", lin.mass, square,
                  f"{nq} coordinates")
    for name in ("damping", "stiffness"):
        _array(model, f"linear_parts()'s {name} matrix", getattr(lin, name), square,
               f"{nq} coordinates")
    for name in ("input_stiffness", "input_damping"):
        _array(model, f"linear_parts()'s {name}", getattr(lin, name), (nq, nin),
               f"{nq} coordinates × {nin} input(s)")
    cond = np.linalg.cond(mass)
    if not cond < MAX_MASS_CONDITION:
        raise ModelError(f"model {model.name!r}: the mass matrix is singular (condition "
                         f"number {cond:.3g}): every coordinate needs a mass or inertia")
    _check_functions(model, p, nq, nd, nin)
    if model.writes_linear_parts:
        derived = _call(model, "accelerations() (its linear form)", model.derived_linear_parts,
                        params, speed_m_s)
        compare_linear_forms(model, lin, derived, geometry[0])
    if len(_CHECKED) > 4096:  # a bound, not a policy: studies reuse a few sets
        _CHECKED.clear()
    _CHECKED[key] = True


def _check_functions(model, p: np.ndarray, nq: int, nd: int, nin: int) -> None:
    """One call of each compiled function at rest; every result finite."""
    q, qd, qdd = np.zeros(nq), np.zeros(nq), np.zeros(nq)
    u, ud, force = np.zeros(nin), np.zeros(nin), np.zeros(nd)
    _call(model, "accelerations()", model.accelerations, q, qd, u, ud, force, p, qdd)
    _array(model, "accelerations() at rest", qdd, None)
    out = np.zeros(len(model.output_signals))
    _call(model, "outputs()", model.outputs, q, qd, qdd, u, ud, force, p, out)
    _array(model, "outputs() at rest", out, None)
    if model.measurement_signals and model.measurements is not None:
        mx = np.zeros(len(model.measurement_signals))
        _call(model, "measurements()", model.measurements, q, qd, qdd, u, ud, p, mx)
        _array(model, "measurements() at rest", mx, None)


def compare_linear_forms(model, written, derived, rows) -> float:
    """Check a model's hand-written linear form against the one derived from its
    accelerations; return the largest relative difference.

    Parameters
    ----------
    model : VehicleModel
        The model (for the message).
    written, derived : LinearModel
        Its :meth:`~raildamp.models.VehicleModel.linear_parts` and
        :meth:`~raildamp.models.VehicleModel.derived_linear_parts`, dampers at 0.
    rows : ndarray, shape (n_dampers, n_q)
        The damper rows ``R`` (a form without a damper input uses ``Rᵀ``).

    Returns
    -------
    float
        The largest difference over the five matrices, each relative to its largest entry.

    Raises
    ------
    ModelError
        A difference above :data:`LINEAR_FORM_TOLERANCE`, naming the matrix and the entry.
    """
    def accelerations_form(lin):
        minv = np.linalg.inv(lin.mass)
        d = np.asarray(rows, dtype=float).T if lin.damper_input is None else lin.damper_input
        return {"∂q̈/∂q (−M⁻¹K)": -minv @ lin.stiffness, "∂q̈/∂q̇ (−M⁻¹C)": -minv @ lin.damping,
                "∂q̈/∂u (M⁻¹Ku)": minv @ lin.input_stiffness,
                "∂q̈/∂u̇ (M⁻¹Cu)": minv @ lin.input_damping,
                "∂q̈/∂F (−M⁻¹Rᵀ)": -minv @ d}

    worst = 0.0
    hand, auto = accelerations_form(written), accelerations_form(derived)
    for name, a in hand.items():
        b = auto[name]
        scale = max(float(np.max(np.abs(b), initial=0.0)), float(np.max(np.abs(a), initial=0.0)))
        if scale == 0.0:
            continue
        diff = np.abs(a - b) / scale
        worst = max(worst, float(diff.max(initial=0.0)))
        if diff.max(initial=0.0) > LINEAR_FORM_TOLERANCE:
            i, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
            raise ModelError(f"model {model.name!r}: linear_parts() disagrees with "
                             f"accelerations(): {name}[{i}, {j}] is {a[i, j]:.6g} written, "
                             f"{b[i, j]:.6g} derived (drop linear_parts() to have it derived)")
    return worst
