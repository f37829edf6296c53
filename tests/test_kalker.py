"""Kalker's linear creep coefficients (raildamp.parameters.kalker) against his table."""

import math

import pytest

from raildamp.errors import ParameterError
from raildamp.parameters.kalker import creep_coefficients, kalker_coefficients, shear_modulus


def test_circular_contact_matches_kalkers_table():
    # Kalker (1990) Table E.3, a/b = 1, nu = 0.25
    c11, c22, c23 = kalker_coefficients(1.0, 0.25)
    assert (c11, c22, c23) == pytest.approx((4.12, 3.67, 1.47), abs=1e-12)


@pytest.mark.parametrize("nu, expected", [(0.0, (3.40, 3.40, 1.33)), (0.5, (5.20, 3.98, 1.63))])
def test_the_table_columns_are_reproduced_at_their_poisson_ratios(nu, expected):
    assert kalker_coefficients(1.0, nu) == pytest.approx(expected, abs=1e-12)


def test_between_rows_the_interpolation_is_linear_in_the_ratio():
    # rows a/b = 0.5 (3.62, 3.01, 0.929) and 0.6 (3.72, 3.14, 1.03) at nu = 0.25
    c = kalker_coefficients(0.55, 0.25)
    assert c == pytest.approx((3.67, 3.075, 0.9795), abs=1e-9)


def test_slender_ellipse_tends_to_kalkers_asymptotes():
    nu = 0.25
    c11, c22, _ = kalker_coefficients(1e-4, nu)
    assert c11 == pytest.approx(math.pi ** 2 / (4 * (1 - nu)), rel=1e-12)
    assert c22 == pytest.approx(math.pi ** 2 / 4, rel=1e-12)
    # the table's last row (a/b = 0.1) is already within 2.5 % of them: table and asymptote agree
    t11, t22, _ = kalker_coefficients(0.1, nu)
    assert t11 == pytest.approx(math.pi ** 2 / (4 * (1 - nu)), rel=0.025)
    assert t22 == pytest.approx(math.pi ** 2 / 4, rel=0.025)


def test_the_two_halves_of_the_table_meet_at_a_circle():
    assert kalker_coefficients(1.0 - 1e-12, 0.3) == pytest.approx(
        kalker_coefficients(1.0 + 1e-12, 0.3), rel=1e-9)


def test_creep_coefficients_scale_with_the_contact_area():
    g = shear_modulus(210e9, 0.25)
    assert g == pytest.approx(84e9)
    a = b = 6e-3
    f11, f22, f23 = creep_coefficients(a, b, g, 0.25)
    assert f11 == pytest.approx(g * a * b * 4.12)
    assert f22 == pytest.approx(g * a * b * 3.67)
    assert f23 == pytest.approx(g * (a * b) ** 1.5 * 1.47)


@pytest.mark.parametrize("args", [(0.0, 0.25), (1.0, 0.6), (1.0, -0.1), (float("nan"), 0.25)])
def test_bad_ratio_or_poisson_ratio_is_refused(args):
    with pytest.raises(ParameterError):
        kalker_coefficients(*args)
