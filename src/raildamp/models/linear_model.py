"""A model's linearisation and its modes: ``M q̈ + C q̇ + K q = Ku·u + Cu·u̇`` with every
damper at a constant coefficient (:meth:`raildamp.models.VehicleModel.linearise`), its
state-space form, eigenvalues, modes and frequency response."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["Mode", "LinearModel"]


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
    damper_input : ndarray, shape (n_q, n_dampers), optional
        ``D``: the damper forces enter as ``−D·F`` (``M q̈ + … = … − D·F``); None means the
        damper rows' transpose ``Rᵀ`` (virtual work). A form derived from the
        accelerations (``M = I``) holds ``M⁻¹Rᵀ`` here.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input_stiffness: np.ndarray
    input_damping: np.ndarray
    coordinates: tuple[str, ...]
    delays_s: tuple[float, ...] | None = ()
    damper_input: np.ndarray | None = None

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
