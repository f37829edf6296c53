"""Ride comfort metrics (raildamp.metrics.comfort). Reference values: the standards of
docs/ride-comfort.md (Sources)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from raildamp.errors import ParameterError, UnknownNameError
from raildamp.metrics.comfort import (
    WB_VARIANTS,
    WEIGHTINGS,
    en12299_lateral,
    sperling_b,
    sperling_total,
    sperling_wz,
    sperling_wz_tone,
    weighted_rms,
    weighting_parameters,
    weighting_response,
    weighting_sos,
)

FREQS = [0.5, 1, 2, 4, 5, 6.3, 8, 16, 20]
# ISO 2631-1 / ISO 8041 analog magnitudes (3 decimals; docs/ride-comfort.md)
TABLE = {
    ("wd", "iso8041"): [0.853, 1.011, 0.890, 0.512, 0.409, 0.323, 0.253, 0.125, 0.100],
    ("wk", "iso8041"): [0.418, 0.482, 0.531, 0.967, 1.039, 1.054, 1.036, 0.769, 0.636],
    ("wb", "iso8041"): [0.334, 0.385, 0.417, 0.889, 1.025, 1.055, 1.025, 0.810, 0.708],
    ("wb", "en12299_impl"): [0.335, 0.391, 0.437, 0.822, 0.957, 1.031, 1.056, 0.918, 0.798],
}


def _tone(freq_hz, amp, fs, duration_s):
    t = np.arange(0.0, duration_s, 1.0 / fs)
    return np.sin(2 * np.pi * freq_hz * t) * amp


# ------------------------------------------------------------------------ weightings


@pytest.mark.parametrize(("key", "values"), TABLE.items(), ids=lambda k: str(k))
def test_analog_weighting_table(key, values):
    name, variant = key
    got = np.abs(weighting_response(name, FREQS, wb_variant=variant))
    np.testing.assert_allclose(got, values, rtol=0, atol=1e-3)


def test_analog_reference_points_section6():
    def mag(name, f, variant="iso8041"):
        return abs(weighting_response(name, f, wb_variant=variant))

    assert [round(mag("wd", f), 3) for f in (1, 4, 20)] == [1.011, 0.512, 0.100]
    assert [round(mag("wk", f), 3) for f in (6.3, 0.5)] == [1.054, 0.418]
    assert [round(mag("wb", f), 3) for f in (5, 16)] == [1.025, 0.810]
    assert [round(mag("wb", f, "en12299_impl"), 3) for f in (5, 16)] == [0.957, 0.918]
    assert isinstance(weighting_response("wd", 1.0), complex)


def test_other_weightings_shapes():
    # W_f peaks near 0.16 Hz, W_j flat at high frequency, W_p has no high-pass (DC gain 1)
    f = np.geomspace(0.02, 50.0, 400)
    wf = np.abs(weighting_response("wf", f))
    assert 0.1 < f[np.argmax(wf)] < 0.3
    assert abs(weighting_response("wj", 50.0)) == pytest.approx(1.0, abs=0.1)
    assert abs(weighting_response("wp", 0.0)) == pytest.approx(1.0, rel=1e-12)
    assert abs(weighting_response("wd", 0.0)) == 0.0
    # W_b: K = 1.024 at HF is K = 0.4 normalised at DC (0.4·(4/2.5)² = 1.024)
    p = weighting_parameters("wb")
    assert p.gain * (p.f5_hz / p.f6_hz) ** 2 == pytest.approx(0.4)


@pytest.mark.parametrize(("key", "values"), TABLE.items(), ids=lambda k: str(k))
def test_digital_gains_at_1khz(key, values):
    name, variant = key
    sos = weighting_sos(name, 1000.0, wb_variant=variant)
    _, h = signal.sosfreqz(sos, worN=FREQS, fs=1000.0)
    np.testing.assert_allclose(np.abs(h), values, rtol=0.02)


@pytest.mark.parametrize("fs", [1000.0, 250.0])
@pytest.mark.parametrize("name", WEIGHTINGS)
def test_digital_matches_analog_up_to_03_fs(name, fs):
    p = weighting_parameters(name)
    f = np.geomspace(max(p.f1_hz, 0.02) / 2, 0.3 * fs, 300)
    _, h = signal.sosfreqz(weighting_sos(name, fs), worN=f, fs=fs)
    err = np.abs(h) / np.abs(weighting_response(name, f)) - 1.0
    assert np.max(np.abs(err)) < 0.01


def test_bilinear_design_is_worse_at_high_frequency():
    fs = 1000.0
    f = np.array([20.0, 300.0])
    _, hb = signal.sosfreqz(weighting_sos("wd", fs, design="bilinear"), worN=f, fs=fs)
    ratio = np.abs(hb) / np.abs(weighting_response("wd", f))
    assert ratio[0] == pytest.approx(1.0, abs=0.01)
    assert ratio[1] < 0.8  # compressed tail: why "matched" is the default


def test_low_rate_motion_sickness_filter():
    fs = 10.0
    f = np.geomspace(0.02, 3.0, 200)
    _, h = signal.sosfreqz(weighting_sos("wf", fs), worN=f, fs=fs)
    np.testing.assert_allclose(np.abs(h), np.abs(weighting_response("wf", f)), rtol=0.01)


def test_weighting_name_and_variant_refused():
    with pytest.raises(UnknownNameError, match="did you mean 'wd'"):
        weighting_response("wdd", 1.0)
    with pytest.raises(UnknownNameError, match="did you mean 'iso8041'"):
        weighting_response("wb", 1.0, wb_variant="iso8014")
    with pytest.raises(UnknownNameError):
        weighting_sos("wb", 1000.0, wb_variant="en12299")
    with pytest.raises(UnknownNameError):
        weighting_sos("wd", 1000.0, design="impulse")
    assert set(WB_VARIANTS) == {"iso8041", "en12299_impl"}
    assert weighting_parameters("W_d").name == "wd"


@pytest.mark.parametrize("fs", [200.0, 100.0, 0.0, float("nan")])
def test_fs_too_low_refused(fs):
    with pytest.raises(ParameterError, match="fs_hz"):
        weighting_sos("wd", fs)


def test_negative_frequency_refused():
    with pytest.raises(ParameterError):
        weighting_response("wd", [-1.0, 2.0])


# ------------------------------------------------------------------ r.m.s., EN 12299


@pytest.mark.parametrize("freq", [0.8, 1.0, 4.0, 20.0])
def test_weighted_rms_of_tone(freq):
    fs, amp = 1000.0, 0.3
    got = weighted_rms(_tone(freq, amp, fs, 60.0), fs, weighting="wd")
    expected = abs(weighting_response("wd", freq)) * amp / math.sqrt(2)
    assert got == pytest.approx(expected, rel=0.01)


def test_weighted_rms_wb_variants_differ():
    fs = 1000.0
    a = _tone(16.0, 1.0, fs, 20.0)
    iso = weighted_rms(a, fs, weighting="wb")
    impl = weighted_rms(a, fs, weighting="wb", wb_variant="en12299_impl")
    assert impl / iso == pytest.approx(0.918 / 0.810, rel=0.01)


@pytest.mark.parametrize("freq", [0.5, 1.0, 4.0, 20.0])
def test_en12299_pure_tone(freq):
    fs, amp = 1000.0, 0.5
    res = en12299_lateral(_tone(freq, amp, fs, 60.0), fs)
    expected = abs(weighting_response("wd", freq)) * amp / math.sqrt(2)
    assert res.cc_y_m_s2.shape == (12,)
    np.testing.assert_allclose(res.window_start_s, np.arange(12) * 5.0)
    # the first window holds the filter start-up transient
    np.testing.assert_allclose(res.cc_y_m_s2[1:], expected, rtol=0.01)
    settled = en12299_lateral(_tone(freq, amp, fs, 60.0), fs, discard_s=5.0)
    assert settled.cc_y_m_s2.shape == (11,)
    assert settled.window_start_s[0] == 5.0
    np.testing.assert_allclose(settled.cc_y_m_s2, expected, rtol=0.01)
    assert settled.a_yp95_m_s2 == pytest.approx(expected, rel=0.01)
    assert settled.n_mv_lateral == pytest.approx(6.0 * settled.a_yp95_m_s2, rel=1e-12)
    assert settled.is_partial and "partial" in settled.note


def test_en12299_percentile_and_overlap():
    fs = 1000.0
    # amplitude grows in steps every 5 s: Cc values are known
    amps = np.linspace(0.1, 2.0, 20)
    t = np.arange(0.0, 5.0, 1.0 / fs)
    a = np.concatenate([k * np.sin(2 * np.pi * 4.0 * t) for k in amps])
    res = en12299_lateral(a, fs)
    expected = amps * abs(weighting_response("wd", 4.0)) / math.sqrt(2)
    np.testing.assert_allclose(res.cc_y_m_s2[1:], expected[1:], rtol=0.01)
    assert res.a_yp95_m_s2 == pytest.approx(np.percentile(res.cc_y_m_s2, 95), rel=1e-12)
    half = en12299_lateral(a, fs, overlap=0.5)
    assert half.cc_y_m_s2.size == 39
    np.testing.assert_allclose(half.window_start_s[:3], [0.0, 2.5, 5.0])
    assert res.overlap == 0.0 and half.overlap == 0.5 and res.window_s == 5.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [(dict(overlap=1.0), "overlap"), (dict(overlap=-0.1), "overlap"),
     (dict(window_s=0.0), "window_s"), (dict(discard_s=-1.0), "discard_s"),
     (dict(discard_s=8.0), "after discard_s")],
)
def test_en12299_bad_options(kwargs, match):
    a = _tone(1.0, 1.0, 1000.0, 10.0)
    with pytest.raises(ParameterError, match=match):
        en12299_lateral(a, 1000.0, **kwargs)


def test_en12299_refuses_short_nonfinite_low_rate():
    fs = 1000.0
    with pytest.raises(ParameterError, match="at least one 5 s window"):
        en12299_lateral(np.zeros(4999), fs)
    bad = np.zeros(6000)
    bad[10] = np.nan
    with pytest.raises(ParameterError, match="NaN"):
        en12299_lateral(bad, fs)
    with pytest.raises(ParameterError, match="fs_hz"):
        en12299_lateral(np.zeros(2000), 100.0)
    with pytest.raises(ParameterError, match="1-D"):
        en12299_lateral(np.zeros((2, 6000)), fs)
    with pytest.raises(ParameterError, match="at least"):
        weighted_rms(np.zeros(1000), fs)  # 1 s < 1/f1 = 2.5 s


# ------------------------------------------------------------------------- Sperling

# Sperling: 100 cm/s² vertical tones, spectral vs discrete (docs/ride-comfort.md)
SPERLING = {1.0: (3.212, 3.188), 2.0: (3.433, 3.417), 5.0: (3.741, 3.744),
            10.0: (3.220, 3.255)}


@pytest.mark.parametrize("freq", SPERLING)
def test_sperling_discrete_tone_values(freq):
    assert sperling_wz_tone(100.0, freq, direction="vertical") == pytest.approx(
        SPERLING[freq][1], abs=1e-3)


@pytest.mark.parametrize("freq", SPERLING)
def test_sperling_spectral_tone_values(freq):
    fs = 200.0
    a = _tone(freq, 1.0, fs, 60.0)  # 1 m/s² = 100 cm/s² peak
    wz = sperling_wz(a, fs, direction="vertical")
    assert wz == pytest.approx(SPERLING[freq][0], rel=0.005)
    assert wz == pytest.approx(SPERLING[freq][1], rel=0.015)


def test_sperling_5hz_spectral_vs_discrete_within_1pct():
    fs = 200.0
    wz = sperling_wz(_tone(5.0, 1.0, fs, 60.0), fs, direction="vertical")
    assert wz == pytest.approx(sperling_wz_tone(100.0, 5.0, direction="vertical"), rel=0.01)


def test_sperling_lateral_is_125_times_b():
    fs = 200.0
    a = _tone(2.0, 0.8, fs, 30.0)
    ratio = sperling_wz(a, fs, direction="lateral") / sperling_wz(a, fs, direction="vertical")
    assert ratio == pytest.approx(1.25 ** (2 / 6.67), rel=1e-9)
    assert sperling_b(3.0, direction="lateral") == pytest.approx(
        1.25 * sperling_b(3.0, direction="vertical"))
    # discrete lateral uses F = 0.8 f² below 5.4 Hz
    assert sperling_wz_tone(100.0, 2.0, direction="lateral") == pytest.approx(
        0.896 * (1e6 * 0.8 * 4.0 / 2.0) ** 0.1, rel=1e-12)


def test_sperling_scaling_law():
    # W_z ∝ A^0.3 (spectral: exponent 2/6.67; discrete: 3/10)
    fs = 200.0
    w1 = sperling_wz(_tone(3.0, 0.5, fs, 30.0), fs, direction="vertical")
    w2 = sperling_wz(_tone(3.0, 1.0, fs, 30.0), fs, direction="vertical")
    assert w2 / w1 == pytest.approx(2 ** (2 / 6.67), rel=1e-9)
    t1, t2 = sperling_wz_tone([50.0, 100.0], 3.0, direction="vertical")
    assert t2 / t1 == pytest.approx(2**0.3, rel=1e-12)


def test_sperling_total():
    assert sperling_total([2.0]) == pytest.approx(2.0)
    assert sperling_total([2.0, 2.0]) == pytest.approx(2.0 * 2**0.1)
    with pytest.raises(ParameterError):
        sperling_total([])


def test_sperling_refusals():
    a = _tone(2.0, 1.0, 200.0, 10.0)
    with pytest.raises(ParameterError, match="too low"):
        sperling_wz(a[::4], 50.0)
    with pytest.raises(ParameterError, match=">= 4 s"):
        sperling_wz(a[:600], 200.0)
    with pytest.raises(UnknownNameError, match="did you mean 'lateral'"):
        sperling_wz(a, 200.0, direction="latral")
    with pytest.raises(ParameterError, match="NaN"):
        sperling_wz(np.r_[a, np.inf], 200.0)
    with pytest.raises(ParameterError, match="0.5 Hz"):
        sperling_wz_tone(100.0, 0.2, direction="vertical")
    with pytest.raises(UnknownNameError):
        sperling_wz_tone(100.0, 2.0, direction="up")
