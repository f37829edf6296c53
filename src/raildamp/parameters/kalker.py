"""Kalker's linear creep coefficients for an elliptical contact.

Kalker's linear theory of rolling contact gives the creep forces of a Hertzian contact
ellipse with semi-axes ``a`` (along the rolling direction) and ``b`` (across it) as

    f11 = G·a·b·C11,   f22 = G·a·b·C22,   f23 = G·(a·b)^(3/2)·C23,   f33 = G·(a·b)²·C33

with ``G`` the shear modulus [Pa] and ``Cij`` dimensionless coefficients that depend on
``a/b`` and Poisson's ratio ``ν``. ``f11`` [N] multiplies the longitudinal creepage,
``f22`` [N] the lateral creepage, ``f23`` [N·m] couples lateral creepage and spin and
``f33`` [N·m²] multiplies spin.

:func:`kalker_coefficients` interpolates Kalker's table (``C11``, ``C22``, ``C23`` for
``ν = 0, 0.25, 0.5`` at ``g = min(a/b, b/a) = 0.1 … 1``) and uses his asymptotes outside
it; ``C33`` is not part of the tabulated set here (give ``f33`` directly).

References
----------
.. [1] Kalker, J. J. *Three-Dimensional Elastic Bodies in Rolling Contact*. Kluwer, 1990,
   Appendix E, Table E.3 (originally Kalker 1967, *On the rolling contact of two elastic
   bodies in the presence of dry friction*, thesis, Delft).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError

__all__ = ["kalker_coefficients", "creep_coefficients", "shear_modulus", "POISSON_TABLE",
           "RATIO_TABLE"]

#: Poisson's ratios of the table's columns.
POISSON_TABLE = (0.0, 0.25, 0.5)
#: ``g = min(a/b, b/a)`` of the table's rows.
RATIO_TABLE = tuple(round(0.1 * k, 1) for k in range(1, 11))

# Kalker (1990) Table E.3: [case][row g = 0.1 … 1.0][coefficient C11, C22, C23][ν = 0, .25, .5];
# case 0: a/b = g (a <= b), case 1: b/a = g (a > b).
_TABLE = np.array([
    [[[2.51, 3.31, 4.85], [2.51, 2.52, 2.53], [.334, .473, .731]],
     [[2.59, 3.37, 4.81], [2.59, 2.63, 2.66], [.483, .603, .809]],
     [[2.68, 3.44, 4.80], [2.68, 2.75, 2.81], [.607, .715, .889]],
     [[2.78, 3.53, 4.82], [2.78, 2.88, 2.98], [.720, .823, .977]],
     [[2.88, 3.62, 4.83], [2.88, 3.01, 3.14], [.827, .929, 1.07]],
     [[2.98, 3.72, 4.91], [2.98, 3.14, 3.31], [.930, 1.03, 1.18]],
     [[3.09, 3.81, 4.97], [3.09, 3.28, 3.48], [1.03, 1.14, 1.29]],
     [[3.19, 3.91, 5.05], [3.19, 3.41, 3.65], [1.13, 1.25, 1.40]],
     [[3.29, 4.01, 5.12], [3.29, 3.54, 3.82], [1.23, 1.36, 1.51]],
     [[3.40, 4.12, 5.20], [3.40, 3.67, 3.98], [1.33, 1.47, 1.63]]],
    [[[10.7, 11.7, 12.9], [10.7, 12.8, 16.0], [12.2, 14.6, 18.0]],
     [[6.96, 7.78, 8.82], [6.96, 8.14, 9.79], [5.72, 6.63, 7.89]],
     [[5.57, 6.34, 7.34], [5.57, 6.40, 7.51], [3.79, 4.32, 5.01]],
     [[4.84, 5.57, 6.57], [4.84, 5.48, 6.31], [2.88, 3.24, 3.70]],
     [[4.37, 5.10, 6.11], [4.37, 4.90, 5.56], [2.35, 2.62, 2.96]],
     [[4.06, 4.78, 5.80], [4.06, 4.50, 5.04], [2.01, 2.23, 2.50]],
     [[3.82, 4.54, 5.58], [3.82, 4.21, 4.67], [1.76, 1.95, 2.18]],
     [[3.65, 4.36, 5.42], [3.65, 3.99, 4.39], [1.58, 1.75, 1.94]],
     [[3.51, 4.22, 5.30], [3.51, 3.81, 4.16], [1.44, 1.59, 1.77]],
     [[3.40, 4.12, 5.20], [3.40, 3.67, 3.98], [1.33, 1.47, 1.63]]],
])


def _check(a_over_b: float, poisson_ratio: float) -> tuple[float, float]:
    try:
        ratio, nu = float(a_over_b), float(poisson_ratio)
    except (TypeError, ValueError):
        raise ParameterError("a/b and Poisson's ratio must be numbers") from None
    if not (math.isfinite(ratio) and ratio > 0):
        raise ParameterError(f"contact ellipse ratio a/b must be positive, got {a_over_b!r}")
    if not (math.isfinite(nu) and 0.0 <= nu <= 0.5):
        raise ParameterError(f"Poisson's ratio must lie in [0, 0.5], got {poisson_ratio!r}")
    return ratio, nu


def kalker_coefficients(a_over_b: float, poisson_ratio: float) -> tuple[float, float, float]:
    """Kalker's ``(C11, C22, C23)`` at the ellipse ratio ``a/b`` and Poisson's ratio ``ν``.

    Inside the table (``g = min(a/b, b/a) >= 0.1``) linear in ``g``; between the tabulated
    ``ν`` the reciprocal ``1/Cij`` is interpolated by the parabola through ``ν = 0, 0.25,
    0.5`` (``1/Cij`` is smoother in ``ν`` than ``Cij``). Below ``g = 0.1`` Kalker's
    asymptotes: for a slender ellipse across the rail (``a/b → 0``) ``C11 → π²/(4(1−ν))``,
    ``C22 → π²/4``, ``C23 → π·sqrt(g)/(3(1−ν))·(1 + ν(ln(16/g) − 5))``; for one along it
    (``b/a → 0``) his logarithmic forms with ``Λ = ln(16/g²)``.
    """
    ratio, nu = _check(a_over_b, poisson_ratio)
    case = 0 if ratio <= 1.0 else 1
    g = ratio if case == 0 else 1.0 / ratio
    if g < 0.1:
        if case == 0:
            return (math.pi ** 2 / (4.0 * (1.0 - nu)), math.pi ** 2 / 4.0,
                    math.pi * math.sqrt(g) / (3.0 * (1.0 - nu))
                    * (1.0 + nu * (math.log(16.0 / g) - 5.0)))
        lam = math.log(16.0 / g ** 2)
        c11 = 2.0 * math.pi / ((lam - 2.0 * nu) * g) * (1.0 + (3.0 - math.log(4.0))
                                                         / (lam - 2.0 * nu))
        den = (1.0 - nu) * lam + 2.0 * nu
        c22 = 2.0 * math.pi / g * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / den) / den
        c23 = 2.0 * math.pi / (3.0 * g ** 1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))
        return c11, c22, c23
    rows = np.asarray(RATIO_TABLE)
    at_g = np.array([[np.interp(g, rows, _TABLE[case, :, k, n]) for n in range(3)]
                     for k in range(3)])  # (coefficient, ν)
    # Lagrange weights of the parabola through ν = 0, 0.25, 0.5
    w = np.array([(nu - 0.25) * (nu - 0.5) / 0.125, -nu * (nu - 0.5) / 0.0625,
                  nu * (nu - 0.25) / 0.125])
    inv = (w / at_g).sum(axis=1)
    return float(1.0 / inv[0]), float(1.0 / inv[1]), float(1.0 / inv[2])


def shear_modulus(young_modulus_pa: float, poisson_ratio: float) -> float:
    """``G = E / (2 (1 + ν))`` [Pa]."""
    return float(young_modulus_pa) / (2.0 * (1.0 + float(poisson_ratio)))


def creep_coefficients(semi_axis_a_m: float, semi_axis_b_m: float, shear_modulus_pa: float,
                       poisson_ratio: float) -> tuple[float, float, float]:
    """``(f11 [N], f22 [N], f23 [N·m])`` of one contact from its ellipse and material.

    ``semi_axis_a_m`` is the semi-axis along the rolling direction, ``semi_axis_b_m``
    across it [m]; ``shear_modulus_pa`` the combined shear modulus ``G`` [Pa].
    """
    a, b, g = float(semi_axis_a_m), float(semi_axis_b_m), float(shear_modulus_pa)
    for name, v in (("contact semi-axis a", a), ("contact semi-axis b", b),
                    ("shear modulus", g)):
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be positive, got {v!r}")
    c11, c22, c23 = kalker_coefficients(a / b, poisson_ratio)
    ab = a * b
    return g * ab * c11, g * ab * c22, g * ab ** 1.5 * c23
