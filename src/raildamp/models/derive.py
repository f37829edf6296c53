"""A model's linear form derived from its compiled equations of motion.

A model states its equations once, as the compiled ``accelerations(q, qd, u, ud, force, p,
qdd)`` (:mod:`raildamp.models.base`). What ``raildamp info``, the stability analysis and the
closed-form responses need, the linear form ``q̈ = J_q·q + J_q̇·q̇ + J_u·u + J_u̇·u̇ + J_F·F``
about a state, is its Jacobian, taken here by central differences: for a model linear in
its state (every built-in one) the difference quotient is exact up to rounding, whatever
the step; for a nonlinear one its error is of order ``h²``. The steps are small against a
vehicle's motion (1 µm, 1 µm/s) and 1 N for the damper forces; at rest, where the
accelerations vanish, no large value is subtracted from another, so the quotients keep
their digits (a test finds the built-in models' hand-written forms to 1e-9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DerivedLinearForm", "derive_linear_form", "STATE_STEP", "FORCE_STEP_N"]

#: Central-difference step of the coordinates, their rates and the inputs (m, rad, m/s, ...).
STATE_STEP = 1.0e-6
#: Central-difference step of the damper forces [N].
FORCE_STEP_N = 1.0


@dataclass(frozen=True)
class DerivedLinearForm:
    """The Jacobians of a model's accelerations about a state.

    Attributes
    ----------
    d_q, d_qd : ndarray, shape (n_q, n_q)
        ``∂q̈/∂q`` [1/s²], ``∂q̈/∂q̇`` [1/s].
    d_u, d_ud : ndarray, shape (n_q, n_inputs)
        ``∂q̈/∂u``, ``∂q̈/∂u̇``.
    d_force : ndarray, shape (n_q, n_dampers)
        ``∂q̈/∂F`` (for a damper row ``R``: ``−M⁻¹·Rᵀ``).
    """

    d_q: np.ndarray
    d_qd: np.ndarray
    d_u: np.ndarray
    d_ud: np.ndarray
    d_force: np.ndarray


def derive_linear_form(accelerations, p: np.ndarray, *, n_coordinates: int, n_inputs: int,
                       n_dampers: int, q0: np.ndarray | None = None,
                       qd0: np.ndarray | None = None) -> DerivedLinearForm:
    """The Jacobians of ``accelerations`` at ``(q0, q̇0)`` with no input and no damper force.

    Parameters
    ----------
    accelerations : callable
        The model's compiled ``accelerations(q, qd, u, ud, force, p, qdd)``.
    p : ndarray
        Its packed parameter vector (at the speed of interest).
    n_coordinates, n_inputs, n_dampers : int
        The model's sizes.
    q0, qd0 : ndarray, optional
        The state to linearise about (default rest: zeros).

    Returns
    -------
    DerivedLinearForm
        The five Jacobians.
    """
    nq, nin, nd = n_coordinates, n_inputs, n_dampers
    base = [np.zeros(nq) if q0 is None else np.asarray(q0, dtype=float).copy(),
            np.zeros(nq) if qd0 is None else np.asarray(qd0, dtype=float).copy(),
            np.zeros(nin), np.zeros(nin), np.zeros(nd)]
    steps = (STATE_STEP, STATE_STEP, STATE_STEP, STATE_STEP, FORCE_STEP_N)
    p = np.ascontiguousarray(p, dtype=float)
    out = np.zeros(nq)

    def evaluate(args) -> np.ndarray:
        out[:] = 0.0
        accelerations(args[0], args[1], args[2], args[3], args[4], p, out)
        return out.copy()

    jacobians = []
    for which, step in enumerate(steps):
        size = base[which].shape[0]
        jac = np.zeros((nq, size))
        for j in range(size):
            plus = [a.copy() for a in base]
            minus = [a.copy() for a in base]
            plus[which][j] += step
            minus[which][j] -= step
            jac[:, j] = (evaluate(plus) - evaluate(minus)) / (2.0 * step)
        jacobians.append(jac)
    return DerivedLinearForm(*jacobians)
