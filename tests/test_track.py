"""Track irregularity spectra and synthesis (raildamp.excitation.spectra / .track).

Reference values: docs/ride-comfort.md (Track irregularity, Sources).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, signal

from raildamp.errors import ConfigError, ParameterError, UnknownNameError
from raildamp.excitation.spectra import (
    COMPONENTS,
    get_spectrum,
    list_spectra,
    spectrum_components,
)
from raildamp.excitation.track import (
    TrackIrregularity,
    read_irregularity_csv,
    speed_kmh_to_m_s,
    synthesize_irregularity,
)

TWO_PI = 2.0 * math.pi


@pytest.fixture(scope="module")
def long_tracks():
    """20 km of German-low alignment, 1-120 m, dx = 0.25 m, both methods."""
    spec = get_spectrum("german-low")
    return {m: synthesize_irregularity(spec, length_m=20_000.0, dx_m=0.25, method=m, seed=7)
            for m in ("cosines", "ifft")}


# ------------------------------------------------------------------ spectra: registry


def test_registry_names_and_components():
    names = list_spectra()
    assert set(names) == {"german-low", "german-high", "china-hsr",
                          *(f"fra-{i}" for i in range(1, 7))}
    for n in names:
        assert "alignment" in spectrum_components(n)
        assert set(spectrum_components(n)) <= set(COMPONENTS)
    assert list_spectra(component="gauge") == names
    s = get_spectrum("German_Low", "Cross_Level")
    assert (s.name, s.component) == ("german-low", "cross-level")


def test_unknown_spectrum_and_component_suggest_names():
    with pytest.raises(UnknownNameError, match="did you mean 'german-low'"):
        get_spectrum("german-lo")
    with pytest.raises(UnknownNameError, match="did you mean 'vertical'"):
        get_spectrum("fra-3", "verticle")
    with pytest.raises(KeyError):  # UnknownNameError is also a KeyError
        get_spectrum("fra-7")


def test_spectrum_metadata():
    for n in list_spectra():
        for c in spectrum_components(n):
            s = get_spectrum(n, c)
            assert s.source and s.name == n and s.component == c
    assert get_spectrum("china-hsr").valid_wavelength_m == (2.0, 200.0)
    assert get_spectrum("fra-6").valid_wavelength_m == pytest.approx((1.524, 304.8))
    # the German cross level is an angle PSD
    assert get_spectrum("german-low", "cross-level").unit == "rad^2/(rad/m)"
    assert get_spectrum("german-low", "cross-level").value_unit == "rad"
    assert get_spectrum("german-low", "vertical").unit == "m^2/(rad/m)"


def test_psd_refuses_negative_frequency():
    with pytest.raises(ParameterError):
        get_spectrum("german-low").psd(-1.0)
    with pytest.raises(ParameterError):
        get_spectrum("china-hsr").psd(np.nan)


# --------------------------------------------------------- spectra: values and unit traps


def test_german_low_alignment_formula_value():
    a, wc, wr = 2.119e-7, 0.8246, 0.0206
    om = 0.5
    expected = a * wc**2 / ((om**2 + wr**2) * (om**2 + wc**2))
    assert get_spectrum("german-low").psd(om) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("name", "band", "rms_mm"),
    [("german-low", (1, 120), 1.86), ("german-low", (3, 150), 2.08),
     ("german-low", (2, 200), 2.36), ("german-high", (1, 120), 3.17),
     ("german-high", (3, 150), 3.53), ("german-high", (2, 200), 4.02)],
)
def test_german_band_rms_reference_values(name, band, rms_mm):
    s = get_spectrum(name)
    got = s.rms(wavelength_min_m=band[0], wavelength_max_m=band[1]) * 1e3
    assert got == pytest.approx(rms_mm, abs=0.006)  # table values have 3 digits


def test_german_low_all_wavelength_closed_form():
    a, wc, wr = 2.119e-7, 0.8246, 0.0206
    closed = math.sqrt(a * wc * math.pi / (2 * wr * (wr + wc)))
    s = get_spectrum("german-low")
    assert math.sqrt(s.variance(0.0, math.inf)) == pytest.approx(closed, rel=1e-10)
    assert closed * 1e3 == pytest.approx(3.97, abs=0.005)


@pytest.mark.parametrize("name", list_spectra())
def test_closed_form_band_integral_equals_quadrature(name):
    lo, hi = TWO_PI / 150.0, TWO_PI / 1.5
    for comp in spectrum_components(name):
        s = get_spectrum(name, comp)
        pts = [TWO_PI * b for b in getattr(s, "breakpoints_1_m", ())]
        num = integrate.quad(s.psd, lo, hi, points=pts or None, limit=500,
                             epsabs=0.0, epsrel=1e-11)[0]
        assert s.variance(lo, hi) == pytest.approx(num, rel=1e-8), comp


def test_tbt3352_alignment_native_and_converted():
    s = get_spectrum("china-hsr", "alignment")
    native = 1.1047e-2 / 0.1**1.5354  # mm²·m, middle segment at f = 0.1 1/m
    assert native == pytest.approx(0.379, abs=5e-4)
    assert s.psd_native(0.1) == pytest.approx(native, rel=1e-12)
    # common convention: S(Ω) = 1e-6·S(f)/(2π) at Ω = 2π f, and S(n) = 2π S(Ω)
    assert s.psd(TWO_PI * 0.1) == pytest.approx(native * 1e-6 / TWO_PI, rel=1e-12)
    assert s.psd_cycles(0.1) == pytest.approx(native * 1e-6, rel=1e-12)


def test_tbt3352_segments_are_continuous():
    """Transcription check: each fitted segment meets the next within 1 %."""
    for comp in spectrum_components("china-hsr"):
        s = get_spectrum("china-hsr", comp)
        for i, f in enumerate(s.breakpoints_1_m):
            left = s.coefficients[i] / f ** s.exponents[i]
            right = s.coefficients[i + 1] / f ** s.exponents[i + 1]
            assert left == pytest.approx(right, rel=0.01), (comp, f)


def test_fra_trap_cm2_to_m2_and_k():
    """Class 4 vertical at Ω = 1 rad/m: 0.25·0.5376·Ωc²/(1·(1 + Ωc²)) cm² → m²."""
    s = get_spectrum("fra-4", "vertical")
    wc = 0.8245
    cm2 = 0.25 * 0.5376 * wc**2 / (1.0 * (1.0 + wc**2))
    assert s.psd_native(1.0) == pytest.approx(cm2, rel=1e-12)
    assert s.psd(1.0) == pytest.approx(cm2 * 1e-4, rel=1e-12)
    assert s.psd(1.0) == pytest.approx(5.439e-6, rel=1e-3)


def test_fra_trap_k_is_one_quarter():
    s = get_spectrum("fra-6", "alignment")
    om, wc = np.array([0.1, 0.7, 3.0]), 0.8245
    without_k = 0.0339 * wc**2 / (om**2 * (om**2 + wc**2)) * 1e-4
    np.testing.assert_allclose(s.psd(om) / without_k, 0.25, rtol=1e-12)


def test_fra_trap_cycles_conversion():
    """S(n) = 2π S(Ω = 2πn); feeding n into the Ω form (TTB-2D 'FRAv2') is wrong."""
    s = get_spectrum("fra-5", "vertical")
    n = np.array([0.01, 0.1, 0.5])
    np.testing.assert_allclose(s.psd_cycles(n), TWO_PI * s.psd(TWO_PI * n), rtol=1e-14)
    # The wrong form agrees in the 1/Ω² range but puts the corner at n = 0.8245 1/m instead
    # of n_c = Ω_c/2π = 0.131 1/m, so it is too high above the corner.
    wrong = s.psd_native(n) * 1e-4 / TWO_PI
    ratio = s.psd_cycles(n) / wrong
    assert ratio[0] == pytest.approx(1.0, abs=0.01)
    assert ratio[2] < 0.1
    # variance is the same whichever abscissa is integrated
    n_lo, n_hi = 1 / 120, 1.0
    by_n = integrate.quad(s.psd_cycles, n_lo, n_hi, epsrel=1e-11)[0]
    assert by_n == pytest.approx(s.variance(TWO_PI * n_lo, TWO_PI * n_hi), rel=1e-9)


def test_fra_trap_one_sided_amplitudes():
    """a_k = sqrt(2 S ΔΩ), not sqrt(4 S ΔΩ) (ROSE two-sided reading): Var ≈ ∫S, not 2∫S."""
    s = get_spectrum("fra-6", "alignment")
    tr = synthesize_irregularity(s, length_m=10.0, dx_m=0.25, seed=3)
    exact = s.variance(TWO_PI / 120.0, TWO_PI / 1.0)
    assert tr.target_rms_m**2 == pytest.approx(exact, rel=0.01)


# ------------------------------------------------------------------------ synthesis


@pytest.mark.parametrize("method", ["cosines", "ifft"])
def test_german_low_rms_long_track(long_tracks, method):
    tr = long_tracks[method]
    assert tr.rms_m * 1e3 == pytest.approx(1.86, rel=0.03)
    assert tr.target_rms_m * 1e3 == pytest.approx(1.863, rel=0.003)
    assert tr.alignment_m is tr.irregularity_m
    assert tr.position_m[-1] == pytest.approx(20_000.0)
    assert abs(np.mean(tr.irregularity_m)) < 0.05 * tr.rms_m


@pytest.mark.parametrize("method", ["cosines", "ifft"])
def test_german_high_rms(method):
    tr = synthesize_irregularity("german-high", length_m=20_000.0, dx_m=0.25, method=method,
                                 seed=11)
    assert tr.rms_m * 1e3 == pytest.approx(3.17, rel=0.03)


def test_ifft_variance_is_exact_over_record(long_tracks):
    tr = long_tracks["ifft"]
    assert tr.rms_m == pytest.approx(tr.target_rms_m, rel=1e-10)


@pytest.mark.parametrize("method", ["cosines", "ifft"])
def test_welch_psd_matches_formula(long_tracks, method):
    tr = long_tracks[method]
    est = tr.welch_psd(nperseg=4096)
    spec = get_spectrum("german-low")
    band = (est.omega_rad_m >= TWO_PI / 60.0) & (est.omega_rad_m <= TWO_PI / 2.0)
    ratio = est.psd[band] / spec.psd(est.omega_rad_m[band])
    assert np.median(ratio) == pytest.approx(1.0, abs=0.15)
    np.testing.assert_allclose(est.psd_cycles, TWO_PI * est.psd)
    # outside the band there is (almost) nothing
    out = est.omega_rad_m > TWO_PI / 0.8
    assert np.median(est.psd[out] / spec.psd(est.omega_rad_m[out])) < 0.01


def test_cosines_grid_matches_direct_sum_and_derivatives():
    tr = synthesize_irregularity("german-low", length_m=400.0, dx_m=0.1, seed=5,
                                 n_components=500)
    a, w, p = tr.amplitudes_m, tr.wavenumbers_rad_m, tr.phases_rad
    x = tr.position_m
    direct = np.cos(np.multiply.outer(x, w) + p) @ a
    np.testing.assert_allclose(tr.irregularity_m, direct, rtol=0, atol=1e-14)
    xq = np.array([0.0, 3.14159, 123.456, 399.99])
    np.testing.assert_allclose(tr.at_position(xq), np.cos(np.multiply.outer(xq, w) + p) @ a,
                               rtol=0, atol=1e-14)
    d1 = -(np.sin(np.multiply.outer(xq, w) + p) @ (a * w))
    d2 = -(np.cos(np.multiply.outer(xq, w) + p) @ (a * w**2))
    np.testing.assert_allclose(tr.at_position(xq, derivative=1), d1, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(tr.at_position(xq, derivative=2), d2, rtol=1e-12, atol=1e-16)
    assert isinstance(tr.at_position(1.0), float)


def test_jitter_spreads_wavenumbers_within_bins():
    n = 1000
    tr = synthesize_irregularity("german-low", length_m=10.0, dx_m=0.25, seed=2,
                                 n_components=n)
    lo, hi = TWO_PI / 120.0, TWO_PI / 1.0
    k = (tr.wavenumbers_rad_m - lo) / ((hi - lo) / n)
    np.testing.assert_array_equal(np.floor(k), np.arange(n))  # one per bin
    frac = k - np.floor(k)
    assert 0.1 < frac.std() and frac.min() < 0.05 and frac.max() > 0.95  # not centred


def test_ifft_and_measured_interpolate_linearly():
    tr = synthesize_irregularity("german-low", length_m=100.0, dx_m=0.1, method="ifft", seed=1)
    assert not tr.is_exact and tr.amplitudes_m is None
    mid = 0.5 * (tr.position_m[:-1] + tr.position_m[1:])
    np.testing.assert_allclose(tr.at_position(mid),
                               0.5 * (tr.irregularity_m[:-1] + tr.irregularity_m[1:]),
                               rtol=1e-12, atol=1e-18)


@pytest.mark.parametrize("method", ["cosines", "ifft"])
def test_at_position_outside_track_refused(method):
    tr = synthesize_irregularity("german-low", length_m=50.0, dx_m=0.25, method=method, seed=1)
    with pytest.raises(ParameterError, match="outside the track"):
        tr.at_position([10.0, 50.5])
    with pytest.raises(ParameterError, match="outside the track"):
        tr.at_position(-0.1)
    with pytest.raises(ParameterError):
        tr.at_position(1.0, derivative=3)


def test_seeded_reproducibility():
    kw = dict(length_m=200.0, dx_m=0.25)
    for method in ("cosines", "ifft"):
        a = synthesize_irregularity("german-low", seed=42, method=method, **kw)
        b = synthesize_irregularity("german-low", seed=42, method=method, **kw)
        c = synthesize_irregularity("german-low", seed=43, method=method, **kw)
        np.testing.assert_array_equal(a.irregularity_m, b.irregularity_m)
        assert not np.allclose(a.irregularity_m, c.irregularity_m)
        assert a.seed == 42 and a.method == method and a.spectrum_name == "german-low"
        assert a.band_wavelength_m == (1.0, 120.0)
    r1 = synthesize_irregularity("german-low", rng=np.random.default_rng(9), **kw)
    r2 = synthesize_irregularity("german-low", rng=np.random.default_rng(9), **kw)
    np.testing.assert_array_equal(r1.irregularity_m, r2.irregularity_m)
    assert r1.seed is None
    auto = synthesize_irregularity("german-low", **kw)  # seed drawn and recorded
    again = synthesize_irregularity("german-low", seed=auto.seed, **kw)
    np.testing.assert_array_equal(auto.irregularity_m, again.irregularity_m)
    with pytest.raises(ParameterError, match="not both"):
        synthesize_irregularity("german-low", seed=1, rng=np.random.default_rng(1), **kw)


def test_result_is_frozen_and_readonly():
    tr = synthesize_irregularity("german-low", length_m=10.0, dx_m=0.25, seed=1)
    with pytest.raises(AttributeError):
        tr.method = "ifft"
    with pytest.raises(ValueError):
        tr.irregularity_m[0] = 1.0
    v = synthesize_irregularity(get_spectrum("china-hsr", "vertical"), length_m=10.0,
                                dx_m=0.25, seed=1)
    with pytest.raises(AttributeError, match="not 'alignment'"):
        _ = v.alignment_m


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [(dict(wavelength_min_m=50.0, wavelength_max_m=10.0), "inverted"),
     (dict(wavelength_min_m=10.0, wavelength_max_m=10.0), "inverted"),
     (dict(length_m=0.0), "length_m"), (dict(length_m=-5.0), "length_m"),
     (dict(dx_m=0.0), "dx_m"), (dict(dx_m=float("nan")), "dx_m"),
     (dict(dx_m=0.6), "alias"), (dict(dx_m=200.0, wavelength_min_m=500.0,
                                      wavelength_max_m=600.0), "smaller than length"),
     (dict(n_components=0), "n_components"), (dict(seed=-1), "seed"),
     (dict(seed=1.5), "seed")],
)
def test_bad_synthesis_parameters_refused(kwargs, match):
    base = dict(length_m=100.0, dx_m=0.25, seed=1)
    base.update(kwargs)
    with pytest.raises(ParameterError, match=match):
        synthesize_irregularity("german-low", **base)


def test_bad_method_and_spectrum_refused():
    with pytest.raises(UnknownNameError, match="did you mean 'ifft'"):
        synthesize_irregularity("german-low", length_m=10.0, dx_m=0.25, method="iff")
    with pytest.raises(UnknownNameError, match="did you mean"):
        synthesize_irregularity("germn-high", length_m=10.0, dx_m=0.25)
    with pytest.raises(ParameterError, match="no FFT bin"):
        synthesize_irregularity("german-low", length_m=1.0, dx_m=0.25, method="ifft",
                                wavelength_min_m=1.0, wavelength_max_m=1.2, seed=1)


# ----------------------------------------------------------------------- time signals


def test_speed_conversion():
    assert speed_kmh_to_m_s(360.0) == pytest.approx(100.0)
    np.testing.assert_allclose(speed_kmh_to_m_s([36.0, 72.0]), [10.0, 20.0])
    with pytest.raises(ParameterError):
        speed_kmh_to_m_s(float("inf"))


def test_time_signal_conserves_variance_and_maps_frequency(long_tracks):
    tr = long_tracks["cosines"]
    v = speed_kmh_to_m_s(300.0)
    fs = 500.0  # V/fs = 0.167 m < λ_min/2
    t = np.arange(0.0, 19_990.0 / v, 1.0 / fs)
    y = tr.time_signal(t, speed_m_s=v)
    assert np.var(y) == pytest.approx(np.var(tr.irregularity_m), rel=0.02)
    # S_t(f) = S(n)/V at f = V n  (one-sided, per Hz)
    f, g = signal.welch(y, fs=fs, nperseg=8192)
    spec = get_spectrum("german-low")
    band = (f >= v / 60.0) & (f <= v / 2.0)
    expected = spec.psd_cycles(f[band] / v) / v
    assert np.median(g[band] / expected) == pytest.approx(1.0, abs=0.15)
    # exact: same samples as the spatial grid when V·dt = dx
    t_grid = tr.position_m[:1000] / v
    np.testing.assert_allclose(tr.time_signal(t_grid, speed_m_s=v), tr.irregularity_m[:1000],
                               rtol=0, atol=1e-15)


def test_single_cosine_maps_to_f_equals_v_n():
    n0 = 1.0 / 25.0  # 25 m wavelength
    x = np.arange(0.0, 5000.0, 0.25)
    tr = TrackIrregularity(position_m=x, irregularity_m=np.cos(TWO_PI * n0 * x),
                           method="cosines", amplitudes_m=[1.0],
                           wavenumbers_rad_m=[TWO_PI * n0], phases_rad=[0.0])
    v = 50.0
    fs = 200.0
    t = np.arange(0.0, 90.0, 1.0 / fs)
    f, g = signal.welch(tr.time_signal(t, speed_m_s=v), fs=fs, nperseg=4096)
    assert f[np.argmax(g)] == pytest.approx(v * n0, abs=fs / 4096)
    dy = tr.time_signal(t[:5], speed_m_s=v, derivative=1)
    np.testing.assert_allclose(dy, -v * TWO_PI * n0 * np.sin(TWO_PI * n0 * v * t[:5]),
                               rtol=1e-12, atol=1e-15)
    call = tr.signal_at_speed(speed_m_s=v, offset_m=10.0)
    np.testing.assert_allclose(call(t[:5]), np.cos(TWO_PI * n0 * (10.0 + v * t[:5])),
                               atol=1e-15)


@pytest.mark.parametrize("speed", [0.0, -10.0, float("nan")])
def test_time_signal_refuses_bad_speed(speed):
    tr = synthesize_irregularity("german-low", length_m=50.0, dx_m=0.25, seed=1)
    with pytest.raises(ParameterError, match="speed_m_s"):
        tr.time_signal([0.0, 0.1], speed_m_s=speed)
    with pytest.raises(ParameterError, match="speed_m_s"):
        tr.signal_at_speed(speed_m_s=speed)


def test_time_signal_beyond_track_refused():
    tr = synthesize_irregularity("german-low", length_m=50.0, dx_m=0.25, seed=1)
    with pytest.raises(ParameterError, match="outside"):
        tr.time_signal([0.0, 2.0], speed_m_s=30.0)


# ------------------------------------------------------------------------------ CSV


@pytest.mark.parametrize("method", ["cosines", "ifft"])
def test_csv_round_trip(tmp_path, method):
    tr = synthesize_irregularity("german-low", length_m=100.0, dx_m=0.25, method=method, seed=4)
    path = tr.to_csv(tmp_path / "track.csv")
    assert path.read_text().splitlines()[0] == "position_m,alignment_m"
    assert os.listdir(tmp_path) == ["track.csv"]  # no temporary file left
    back = read_irregularity_csv(path)
    np.testing.assert_array_equal(back.position_m, tr.position_m)
    np.testing.assert_array_equal(back.irregularity_m, tr.irregularity_m)
    assert (back.method, back.component, back.seed) == ("measured", "alignment", None)
    x = np.array([1.0, 2.5])
    np.testing.assert_allclose(back.at_position(x), np.interp(x, tr.position_m,
                                                              tr.irregularity_m))
    tr.to_csv(path)  # overwrite in place
    assert os.listdir(tmp_path) == ["track.csv"]


def test_csv_other_component_header(tmp_path):
    tr = synthesize_irregularity(get_spectrum("german-low", "cross-level"), length_m=10.0,
                                 dx_m=0.25, seed=1)
    path = tr.to_csv(tmp_path / "cl.csv")
    assert path.read_text().splitlines()[0] == "position_m,cross_level_rad"
    back = read_irregularity_csv(path)
    assert (back.component, back.unit) == ("cross-level", "rad")


@pytest.mark.parametrize(
    ("content", "match"),
    [("x,alignment_m\n0,1\n1,2\n", "line 1: header"),
     ("position_m,alignment_m,extra\n0,1,2\n", "line 1: header"),
     ("position_m, alignment_m\n0,1\n1,2\n", "line 1: header"),
     ("", "empty file"),
     ("position_m,alignment_m\n0,1\n0,2\n", "line 3: position"),
     ("position_m,alignment_m\n0,1\n2,2\n1,3\n", "line 4: position"),
     ("position_m,alignment_m\n0,1\n1,nan\n", "line 3: non-finite"),
     ("position_m,alignment_m\n0,1\ninf,1\n", "line 3: non-finite"),
     ("position_m,alignment_m\n0,1\n1,abc\n", "line 3: not a number"),
     ("position_m,alignment_m\n0,1\n1\n", "line 3: expected 2 fields"),
     ("position_m,alignment_m\n0,1\n\n2,3\n", "line 3: expected 2 fields"),
     ("position_m,alignment_m\n0,1\n", "at least 2 data rows")],
)
def test_bad_csv_refused(tmp_path, content, match):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ConfigError, match=match):
        read_irregularity_csv(path)


def test_missing_csv_is_config_error(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        read_irregularity_csv(tmp_path / "nope.csv")


# ------------------------------------------------------------------------ properties


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(min_value=0, max_value=2**63), n=st.integers(4000, 6000),
       name=st.sampled_from(["german-low", "german-high", "fra-6", "china-hsr"]))
def test_cosine_rms_equals_amplitude_sum_for_any_seed(seed, n, name):
    spec = get_spectrum(name)
    tr = synthesize_irregularity(spec, length_m=5.0, dx_m=0.25, seed=seed, n_components=n)
    a = tr.amplitudes_m
    d_om = (TWO_PI / 1.0 - TWO_PI / 120.0) / n
    # exact by construction: Σ a²/2 = Σ S(Ω_k) ΔΩ
    assert tr.target_rms_m == pytest.approx(math.sqrt(np.sum(a**2) / 2), rel=1e-13)
    assert tr.target_rms_m**2 == pytest.approx(np.sum(spec.psd(tr.wavenumbers_rad_m)) * d_om,
                                               rel=1e-12)
    # stratified jitter: within 0.2 % of the band integral (docs/ride-comfort.md)
    exact = spec.rms(wavelength_min_m=1.0, wavelength_max_m=120.0)
    assert tr.target_rms_m == pytest.approx(exact, rel=2e-3)


@settings(max_examples=25, deadline=None)
@given(steps=st.lists(st.floats(1e-6, 1e6), min_size=2, max_size=30),
       values=st.lists(st.floats(-1e3, 1e3), min_size=30, max_size=30),
       start=st.floats(-1e6, 1e6))
def test_csv_round_trip_any_values(tmp_path_factory, steps, values, start):
    x = start + np.cumsum(steps)
    if np.any(np.diff(x) <= 0):  # rounding may merge points
        return
    tr = TrackIrregularity(position_m=x, irregularity_m=np.array(values[: x.size]))
    path = tr.to_csv(tmp_path_factory.mktemp("csv") / "t.csv")
    back = read_irregularity_csv(path)
    np.testing.assert_array_equal(back.position_m, tr.position_m)
    np.testing.assert_array_equal(back.irregularity_m, tr.irregularity_m)


def test_track_cli_short_length_needs_force_and_then_warns(tmp_path, capsys):
    from raildamp.cli import main

    out = tmp_path / "short.csv"
    assert main(["track", "--spectrum", "german-low", "--length", "10", "--seed", "1",
                 "--out", str(out)]) == 2
    assert not out.exists()
    capsys.readouterr()
    assert main(["track", "--spectrum", "german-low", "--length", "10", "--seed", "1",
                 "--out", str(out), "--force"]) == 0
    err = capsys.readouterr().err
    assert "warning (--force): 10 m is shorter than the longest wavelength 120 m" in err
    assert out.is_file()
    # the refusal is the right call: the short profile's r.m.s. misses much of the target
    from raildamp.excitation import read_irregularity_csv, synthesize_irregularity

    short = read_irregularity_csv(out)
    full = synthesize_irregularity("german-low", length_m=5000, seed=1)
    assert short.rms_m < 0.5 * full.target_rms_m
