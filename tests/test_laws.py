"""Control laws: hand-worked values, region borders, and properties on random states."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from raildamp.control import PAPER_LAWS, get_law, list_laws, pack_parameters
from raildamp.errors import ParameterError, UnknownNameError
from raildamp.parameters import ParameterSet

P = ParameterSet().replace(fc_hz=1.74, fcn_hz=1.74)
CMIN, CMAX, CSKY, KS = 3333.0, 50000.0, 50000.0, 9e5


def c_of(name, d, vr, v_body, a_body=0.0, params=P):
    law = get_law(name)
    return float(law.kernel(float(d), float(vr), float(v_body), float(a_body),
                            pack_parameters(law, params)))


def test_registry_names_ids_and_did_you_mean():
    assert [l.name for l in list_laws()] == [
        "passive", "sh", "dv", "sh-dv", "new-sh", "new-dv", "new-sh-dv",
        "gh", "sh-gh", "add", "sh-add"]
    assert [l.law_id for l in list_laws()] == list(range(11))
    assert PAPER_LAWS == tuple(l.name for l in list_laws()[:7])
    with pytest.raises(UnknownNameError, match="did you mean 'new-sh'"):
        get_law("new_sh")
    for law in list_laws():  # every law documents its equation and a source
        assert law.kernel.__doc__ and law.equation and law.references


def test_mixed_law_without_selector_refuses_to_pack():
    with pytest.raises(ParameterError, match="fc_hz"):
        pack_parameters(get_law("sh-dv"), ParameterSet())


def test_passive_is_cs():
    assert c_of("passive", 0.01, -0.3, 2.0) == 2e4


# -- skyhook, Eq. 4: c = clip(csky·ẏ1/vr) if ẏ1·vr ≥ 0 else cmin -------------------------
@pytest.mark.parametrize("v_body, vr, expected", [
    (0.1, 0.2, 25000.0),          # 5e4 · 0.1/0.2
    (0.1, 1.0, 5000.0),           # 5e4 · 0.1
    (0.01, 1.0, CMIN),            # 500 clipped up to cmin
    (0.3, 0.2, CMAX),             # 75000 clipped down to cmax
    (-0.1, -0.4, 12500.0),        # same signs
    (0.1, -0.2, CMIN),            # opposite signs
    (0.0, 0.5, CMIN),             # ẏ1·vr = 0 ≥ 0: clip(0) = cmin
    (0.2, 0.0, CMIN),             # vr = 0: no division, cmin
    (0.0, 0.0, CMIN),
])
def test_skyhook_hand_values(v_body, vr, expected):
    assert c_of("sh", 0.0, vr, v_body) == pytest.approx(expected, rel=1e-15)


# -- DV, Eq. 5: c = clip(−ks·d/vr) if d·vr < 0 else cmin -----------------------------------
@pytest.mark.parametrize("d, vr, expected", [
    (0.01, -0.5, 18000.0),        # 9e5 · 0.01 / 0.5
    (-0.002, 0.1, 18000.0),
    (0.01, -0.1, CMAX),           # 90000 → cmax
    (0.001, -1.0, CMIN),          # 900 → cmin
    (0.01, 0.5, CMIN),            # same signs
    (0.01, 0.0, CMIN),            # vr = 0
    (0.0, -0.3, CMIN),            # d = 0
])
def test_dv_hand_values(d, vr, expected):
    assert c_of("dv", d, vr, 0.0) == pytest.approx(expected, rel=1e-15)


# -- new SH, Eq. 7–8: α by |ẏ1| in regions split at (0.0075, 0.025, 0.1) -------------------
@pytest.mark.parametrize("v_body, alpha", [
    (0.005, 1.0), (0.0075, 1.0),          # on T1: lower region
    (0.0076, 3.0), (0.025, 3.0),          # on T2
    (0.03, 6.0), (0.1, 6.0),              # on T3
    (0.1000001, 8.0), (0.5, 8.0),
    (-0.025, 3.0), (-0.2, 8.0),           # speed is |ẏ1|
])
def test_new_skyhook_regions_and_borders(v_body, alpha):
    vr = 40.0 * v_body  # keeps α·csky·ẏ1/vr = α·1250 within (cmin, cmax) for α ≥ 3
    expected = min(max(alpha * CSKY * v_body / vr, CMIN), CMAX)
    assert c_of("new-sh", 0.0, vr, v_body) == pytest.approx(expected, rel=1e-15)


def test_new_dv_regions_and_borders():
    # β = (1, 1.25, 1.5, 1.75, 2) split at (0.0075, 0.025, 0.05, 0.1); d·vr < 0
    d, vr = 0.002, -0.1  # ks·|d|/|vr| = 18000
    for v_body, beta in [(0.0075, 1.0), (0.02, 1.25), (0.025, 1.25), (0.05, 1.5),
                         (0.07, 1.75), (0.1, 1.75), (0.11, 2.0)]:
        assert c_of("new-dv", d, vr, v_body) == pytest.approx(beta * 18000.0, rel=1e-15)


def test_new_laws_with_unit_gains_equal_the_conventional_laws():
    ones = P.replace(alpha=(1, 1, 1, 1), beta=(1, 1, 1, 1, 1))
    rng = np.random.default_rng(0)
    for d, vr, v in rng.normal(0, [0.01, 0.1, 0.1], size=(200, 3)):
        assert c_of("new-sh", d, vr, v, params=ones) == c_of("sh", d, vr, v, params=ones)
        assert c_of("new-dv", d, vr, v, params=ones) == c_of("dv", d, vr, v, params=ones)


def test_custom_number_of_regions():
    p = P.replace(alpha=(1, 8), alpha_thresholds_m_s=(0.05,))
    assert c_of("new-sh", 0, 10 * 0.05, 0.05, params=p) == pytest.approx(5000.0)
    assert c_of("new-sh", 0, 10 * 0.06, 0.06, params=p) == pytest.approx(40000.0)


# -- mixed laws, Eq. 6 / 11: FS = ÿ1² − ωc²·ẏ1² < 0 → SH-type, else DV-type ---------------
def test_mixed_selector_and_border():
    w = 2 * math.pi * 1.74
    d, vr, v = 0.002, -0.1, -0.05  # SH: ẏ1·vr > 0 → clip(5e4·0.5)=25000; DV: 18000
    assert c_of("sh-dv", d, vr, v, a_body=0.9 * w * abs(v)) == pytest.approx(25000.0)
    assert c_of("sh-dv", d, vr, v, a_body=1.1 * w * abs(v)) == pytest.approx(18000.0)
    # FS exactly 0 (v = 0, a = 0) belongs to DV
    assert c_of("sh-dv", d, vr, 0.0, a_body=0.0) == c_of("dv", d, vr, 0.0)
    # new mixed picks new SH / new DV the same way (|ẏ1| = 0.05 → α3 = 6, β3 = 1.5)
    assert c_of("new-sh-dv", d, vr, v, a_body=0.9 * w * abs(v)) == CMAX
    assert c_of("new-sh-dv", d, vr, v, a_body=1.1 * w * abs(v)) == pytest.approx(1.5 * 18000.0)


def test_classical_family_hand_values():
    # groundhook: ẏ2 = ẏ1 − vr; c = clip(−cgnd·ẏ2/vr) if −ẏ2·vr ≥ 0
    assert c_of("gh", 0, 0.5, 0.3) == pytest.approx(20000.0)   # ẏ2 = −0.2
    assert c_of("gh", 0, 0.5, 0.7) == CMIN                      # ẏ2 = +0.2
    # hybrid SH–GH with w = 0.5: F = csky·(0.5·ẏ1 + 0.5·(−ẏ2)) = 5e4·0.5·vr → c = 25000
    assert c_of("sh-gh", 0, 0.5, 0.3) == pytest.approx(25000.0)
    # ADD on–off: cmax if ÿ1·vr > 0
    assert c_of("add", 0, 0.1, 0, a_body=1.0) == CMAX
    assert c_of("add", 0, 0.1, 0, a_body=-1.0) == CMIN
    assert c_of("add", 0, 0.0, 0, a_body=1.0) == CMIN
    # SH–ADD (fsa = 2 Hz): low |ÿ1|/|ẏ1| → SH on–off, high → ADD on–off
    w = 2 * math.pi * 2.0
    assert c_of("sh-add", 0, 0.1, 0.1, a_body=0.5 * w * 0.1) == CMAX
    assert c_of("sh-add", 0, 0.1, 0.1, a_body=-2 * w * 0.1) == CMIN
    assert c_of("sh-add", 0, 0.1, -0.1, a_body=2 * w * 0.1) == CMAX


finite = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
states = st.tuples(st.floats(-0.1, 0.1), finite, finite, st.floats(-200.0, 200.0))
SEMI_ACTIVE = [l.name for l in list_laws() if l.semi_active]


@pytest.mark.parametrize("name", SEMI_ACTIVE)
@settings(max_examples=300, deadline=None)
@given(state=states, cmin=st.floats(0.0, 2e4), span=st.floats(1.0, 1e5),
       csky=st.floats(0.0, 2e5), fc=st.floats(0.2, 10.0),
       vr_zero=st.booleans())
def test_every_law_stays_in_range_and_never_injects_power(name, state, cmin, span, csky, fc,
                                                          vr_zero):
    d, vr, v_body, a_body = state
    if vr_zero:
        vr = 0.0
    params = ParameterSet().replace(cmin=cmin, cmax=cmin + span, csky=csky, cgnd=csky,
                                    fc_hz=fc, fcn_hz=fc, fsa_hz=fc)
    c = c_of(name, d, vr, v_body, a_body, params=params)
    assert cmin <= c <= cmin + span
    force = c * vr
    assert force * vr >= 0.0  # F·vr ≥ 0: the damper only dissipates
    if vr == 0.0:
        assert c == cmin
