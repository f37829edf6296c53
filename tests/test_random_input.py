"""H1 transmissibility from random input (raildamp.metrics.random_input)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from raildamp.errors import ParameterError
from raildamp.metrics.random_input import h1_transmissibility

# 2-DOF passive vertical quarter vehicle (carbody c on secondary ks, cs; bogie b on primary kp)
MC, MB, KS, CS, KP = 9308.0, 1981.0, 9e5, 2e4, 15.69e6


def _quarter_vehicle():
    """State space x = [z_c, z_b, ż_c, ż_b], input y_w (wheel/rail displacement), output z_c."""
    a = np.array([
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-KS / MC, KS / MC, -CS / MC, CS / MC],
        [KS / MB, -(KS + KP) / MB, CS / MB, -CS / MB],
    ])
    b = np.array([[0.0], [0.0], [0.0], [KP / MB]])
    c = np.array([[1.0, 0.0, 0.0, 0.0]])
    return a, b, c, np.zeros((1, 1))


def _closed_form(f_hz):
    """z_c/y_w = kp (cs s + ks) / [(mc s² + cs s + ks)(mb s² + cs s + ks + kp) − (cs s + ks)²].

    Equal to carbody over wheel acceleration (the s² cancels).
    """
    s = 2j * np.pi * np.asarray(f_hz)
    num = KP * (CS * s + KS)
    den = (MC * s**2 + CS * s + KS) * (MB * s**2 + CS * s + KS + KP) - (CS * s + KS) ** 2
    return num / den


@pytest.fixture(scope="module")
def quarter_vehicle_record():
    fs = 1000.0
    t = np.arange(0.0, 200.0, 1.0 / fs)
    yw = np.random.default_rng(2024).standard_normal(t.size) * 1e-3  # white-ish, 1 mm rms
    _, zc, _ = signal.lsim(_quarter_vehicle(), yw, t)
    return fs, yw, zc


def test_h1_quarter_vehicle_matches_closed_form(quarter_vehicle_record):
    """Displacement over displacement (z_c/y_w), 0.5-20 Hz, within 5 %."""
    fs, yw, zc = quarter_vehicle_record
    res = h1_transmissibility(yw, zc, fs, nperseg=32768, band_hz=(0.5, 20.0))
    assert res.frequency_hz[0] >= 0.5 and res.frequency_hz[-1] <= 20.0
    exact = np.abs(_closed_form(res.frequency_hz))
    np.testing.assert_allclose(res.magnitude, exact, rtol=0.05)
    assert np.min(res.coherence) > 0.95
    # body resonance near sqrt(ks/mc)/2π ≈ 1.56 Hz
    assert res.frequency_hz[np.argmax(res.magnitude)] == pytest.approx(1.5, abs=0.1)
    # phase: lag grows through the resonance
    near = (res.frequency_hz > 0.5) & (res.frequency_hz < 5.0)
    ph_err = np.angle(res.response[near] / _closed_form(res.frequency_hz[near]))
    assert np.max(np.abs(ph_err)) < 0.1


def test_h1_gain_and_delay():
    fs, n, k = 500.0, 2**15, 3
    x = np.random.default_rng(1).standard_normal(n)
    y = np.empty_like(x)
    y[k:] = 2.5 * x[:-k]
    y[:k] = 0.0
    res = h1_transmissibility(x, y, fs, nperseg=1024, band_hz=(1.0, 50.0))
    np.testing.assert_allclose(res.magnitude, 2.5, rtol=0.02)
    np.testing.assert_allclose(res.phase_rad, -2 * np.pi * res.frequency_hz * k / fs, atol=0.02)
    np.testing.assert_allclose(res.coherence, 1.0, atol=0.02)
    assert res.nperseg == 1024 and res.fs_hz == fs


def test_h1_noisy_output_is_unbiased_with_lower_coherence():
    rng = np.random.default_rng(5)
    fs, n = 200.0, 2**16
    x = rng.standard_normal(n)
    y = 0.5 * x + 0.5 * rng.standard_normal(n)
    res = h1_transmissibility(x, y, fs)
    assert np.median(res.magnitude) == pytest.approx(0.5, rel=0.03)
    assert np.median(res.coherence) == pytest.approx(0.5, abs=0.05)


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [((np.ones(100), np.ones(99), 100.0), {}, "equal length"),
     ((np.r_[np.nan, np.arange(99.0)], np.arange(100.0), 100.0), {}, "NaN"),
     ((np.arange(100.0), np.arange(100.0), 0.0), {}, "fs_hz"),
     ((np.arange(100.0), np.arange(100.0), -5.0), {}, "fs_hz"),
     ((np.arange(100.0), np.arange(100.0), 100.0), {"band_hz": (20.0, 10.0)}, "band_hz"),
     ((np.arange(100.0), np.arange(100.0), 100.0), {"band_hz": (1.0, 80.0)}, "band_hz"),
     ((np.arange(100.0), np.arange(100.0), 100.0), {"nperseg": 101}, "nperseg"),
     ((np.ones(100), np.arange(100.0), 100.0), {}, "constant"),
     ((np.arange(10.0), np.arange(10.0), 100.0), {}, "16 samples")],
)
def test_h1_bad_input_refused(args, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        h1_transmissibility(*args, **kwargs)
