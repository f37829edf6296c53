"""Sensor chains: the ``typical`` chain's ADC, delay, filters and estimators against closed
forms, the Kalman gain against the Riccati equation, seeds, and bad input."""

import cmath
import math

import numpy as np
import pytest
import scipy.linalg
import scipy.special

import raildamp as rd
from raildamp.cli import main
from raildamp.errors import ConfigError, ParameterError, UnknownNameError
from raildamp.models import QUARTER_LATERAL
from raildamp.parameters import ParameterSet
from raildamp.parameters.sets import SensorSpec
from raildamp.parameters.toml_io import load_parameters, save_parameters
from raildamp.sensors import TypicalSensors, get_sensors
from raildamp._jit import jit
from raildamp.sensors.kalman import discretise, riccati_iteration
from raildamp.sensors.noise import (N_LAYERS, ZIGGURAT_F, ZIGGURAT_R, ZIGGURAT_X, normal,
                                    normal_of, sample_key, ziggurat)
from raildamp.sensors.typical import TYPICAL_VALUES
from raildamp.sensors.typical_kernels import M_RING, P_MATRICES, _held_base

PARAMS = ParameterSet()
DT = 1e-3
#: No noise, bias, quantisation, clipping, delay or filter: what is left is the estimator.
CLEAN = dict(noise_scale=0.0, accel_bias_m_s2=0.0, accel_bits=0, lvdt_bits=0,
             accel_range_m_s2=math.inf, lvdt_range_m=math.inf, delay_samples=0,
             antialias_hz=0.0)


def clean(**changes):
    return {**CLEAN, **changes}


def bound(dt=DT, **options):
    return get_sensors("typical", **options).bind(QUARTER_LATERAL, dt=dt, evaluation="stage",
                                                   controller_steps=1)


class Driver:
    """Calls a bound chain's compiled ``sample`` and ``measure`` step by step on given
    true signals (the quarter model: one damper, ``m = (d, vr, v_body, a_body, R·q̈)``)."""

    def __init__(self, chain):
        self.chain = chain
        nm = 4
        self.p = chain.pack(PARAMS, nm)
        self.z = chain.initial_state(PARAMS, nm)
        self.mem = np.zeros(chain.n_memory(nm))
        self.out = np.zeros(nm)
        self.step = 0

    def __call__(self, d=0.0, a_body=0.0, a_rel=0.0, c=None):
        """One sample; ``c``: the law's coefficient over the period now ending (default
        the filter model's cs: no force deviation)."""
        m = np.array([d, 0.0, 0.0, a_body, a_rel])
        cmd = np.array([PARAMS.vehicle.secondary_damping if c is None else c])
        self.chain.sample(m, self.z, 0, self.mem, self.p, self.step, cmd)
        self.chain.measure(m, self.z, 0, self.mem, self.p, self.out)
        self.step += 1
        return self.out.copy()


def steady_gain(outputs, omega, period):
    """Complex gain of the tail of a sampled response to ``sin(ω k T)`` (least squares)."""
    k = np.arange(outputs.size)
    keep = k >= outputs.size // 2
    basis = np.column_stack([np.sin(omega * k * period), np.cos(omega * k * period)])[keep]
    (a, b), *_ = np.linalg.lstsq(basis, outputs[keep], rcond=None)
    return complex(a, b)  # a·sin + b·cos = Im[(a + j b) e^{jωt}]


# -- the ADC, the delay, the sample rate ----------------------------------------------------------

def test_accelerometer_noise_rms_is_density_times_root_half_sample_rate():
    density = 5e-3
    chain = bound(**clean(noise_scale=1.0, accel_noise_density_m_s2_rthz=density,
                         accel_bias_m_s2=0.02, seed=3))
    drive = Driver(chain)
    n = 40000
    a = np.array([drive(a_body=0.3)[3] for _ in range(n)])
    sigma = density * math.sqrt(1000.0 / 2.0)
    assert chain.accel_sigma_m_s2() == pytest.approx(sigma, rel=1e-15)
    # the sample standard deviation has a relative spread 1/√(2n) = 0.35 %: 4 of them
    assert np.std(a) == pytest.approx(sigma, rel=4 / math.sqrt(2 * n))
    assert np.mean(a) == pytest.approx(0.32, abs=4 * sigma / math.sqrt(n))
    # white: the lag-1 correlation is within 4/√n of 0
    assert abs(np.corrcoef(a[:-1], a[1:])[0, 1]) < 4 / math.sqrt(n)


def test_quantisation_step_and_range_clipping_are_exact():
    chain = bound(**clean(accel_bits=8, accel_range_m_s2=2.0, lvdt_bits=10, lvdt_range_m=0.05))
    qa, qd = chain.quantisation_step()
    assert (qa, qd) == (2 * 2.0 / 2 ** 8, 2 * 0.05 / 2 ** 10)
    drive = Driver(chain)
    for x in (0.0, 0.01, -0.0234, 0.7, 1.99, 2.5, -3.0):
        out = drive(a_body=x, d=x / 40)
        assert out[3] == min(max(math.floor(x / qa + 0.5) * qa, -2.0), 2.0)
        assert out[0] == min(max(math.floor(x / 40 / qd + 0.5) * qd, -0.05), 0.05)
    assert drive(a_body=9.0)[3] == 2.0 and drive(a_body=-9.0)[3] == -2.0


def test_a_delay_of_k_samples_shifts_the_signal_exactly():
    signal = np.sin(0.37 * np.arange(40)) * 0.01
    for k in (0, 1, 3):
        drive = Driver(bound(**clean(delay_samples=k)))
        seen = np.array([drive(d=x)[0] for x in signal])
        assert np.array_equal(seen[k:], signal[:signal.size - k])
        assert not seen[:k].any()


def test_the_chain_samples_at_its_own_rate():
    drive = Driver(bound(dt=1e-4, **CLEAN))  # 10 steps per 1 kHz sample
    seen = np.array([drive(d=0.001 * i)[0] for i in range(35)])
    expected = 0.001 * (np.arange(35) // 10 * 10)
    assert np.array_equal(seen, expected)


# -- the noise --------------------------------------------------------------------------------

@jit
def _noise_table(seed, n_samples, n_channels, out, reference):
    for s in range(n_samples):
        key = sample_key(seed, s)
        for ch in range(n_channels):
            out[s, ch] = normal_of(key, ch)
            reference[s, ch] = ziggurat(key, ch)


def noise(seed, n_samples, n_channels=3):
    out = np.empty((n_samples, n_channels))
    reference = np.empty((n_samples, n_channels))
    _noise_table(seed, n_samples, n_channels, out, reference)
    assert np.array_equal(out, reference)  # the inline fast path is the full ziggurat's
    return out


def test_noise_is_standard_normal_white_and_independent_across_channels():
    n = 60000
    x = noise(11, n, 4)
    se = 1 / math.sqrt(n)
    for ch in range(4):
        v = x[:, ch]
        assert abs(np.mean(v)) < 4 * se
        assert np.var(v) == pytest.approx(1.0, abs=4 * math.sqrt(2 / n))
        # the 4th moment of a standard normal is 3 (its sample value has the spread √(96/n))
        assert np.mean(v ** 4) == pytest.approx(3.0, abs=4 * math.sqrt(96 / n))
        assert abs(np.corrcoef(v[:-1], v[1:])[0, 1]) < 4 * se  # white in time
        # Kolmogorov–Smirnov against Φ: D < 1.95/√n at the 0.1 % level
        cdf = 0.5 * (1 + scipy.special.erf(np.sort(v) / math.sqrt(2)))
        k = np.arange(1, n + 1)
        assert max(np.max(k / n - cdf), np.max(cdf - (k - 1) / n)) < 1.95 * se
    c = np.corrcoef(x.T)  # across channels uncorrelated
    assert np.all(np.abs(c[np.triu_indices(4, 1)]) < 4 * se)
    # another seed is another realisation
    assert abs(np.corrcoef(x[:, 0], noise(12, n, 1)[:, 0])[0, 1]) < 4 * se


def test_the_ziggurat_s_wedges_and_tail_have_the_normal_s_probabilities():
    """The draws beyond the ziggurat's base strip ``r`` (its tail method) and beyond 2 (the
    wedges) come as often as the normal distribution says, within 4 binomial spreads."""
    v = noise(2, 100000, 4).ravel()
    for edge in (2.0, ZIGGURAT_R):
        prob = math.erfc(edge / math.sqrt(2))
        spread = math.sqrt(prob * (1 - prob) / v.size)
        assert abs(np.mean(np.abs(v) > edge) - prob) < 4 * spread
    assert ZIGGURAT_R == pytest.approx(3.6541528853610088, rel=1e-14)  # Marsaglia & Tsang's


def test_the_ziggurat_s_layers_have_equal_areas_under_the_density():
    x, f = ZIGGURAT_X, ZIGGURAT_F
    tail = math.sqrt(math.pi / 2) * math.erfc(ZIGGURAT_R / math.sqrt(2))
    v = ZIGGURAT_R * f[1] + tail  # the base strip: a rectangle and the tail
    assert x[0] * f[1] == pytest.approx(v, rel=1e-14)
    areas = x[1:N_LAYERS] * (f[2:] - f[1:N_LAYERS])  # layer i: [0, x_i] × [f(x_i), f(x_i+1)]
    assert np.allclose(areas, v, rtol=1e-9) and x[N_LAYERS] == 0.0 and f[N_LAYERS] == 1.0


def test_a_noise_sample_is_a_pure_function_of_seed_index_and_channel():
    x = noise(3, 50, 5)
    assert np.array_equal(x, noise(3, 50, 5))
    for s in (0, 7, 49):
        for ch in range(5):
            assert normal(3, s, ch) == x[s, ch]
    big = 2 ** 40 + 7
    assert normal(3, big, 1) == normal_of(sample_key(3, big), 1)
    assert normal(3, big, 1) != normal(3, 7, 1)  # the index's high word counts


def test_the_law_reads_at_every_stage_what_the_sample_computed():
    """``measure`` returns the estimator's outputs held from the last sample, whatever the
    true signals at the stage."""
    for dt, nper in ((1e-3, 1), (2.5e-4, 4)):
        chain = bound(dt=dt, antialias_hz=0.0)
        p = chain.pack(PARAMS, 4)
        z = chain.initial_state(PARAMS, 4)
        mem = np.zeros(chain.n_memory(4))
        h = _held_base(p)
        out = np.zeros(4)
        rng = np.random.default_rng(1)
        for step in range(40):
            m = rng.normal(size=5)
            before = mem.copy()
            chain.sample(m, z, 0, mem, p, step, np.zeros(1))
            assert (step % nper == 0) == (not np.array_equal(mem, before))
            held = mem[h:h + 4].copy()
            for _ in range(4):  # the RK4 stages and the step's end
                chain.measure(rng.normal(size=5), z, 0, mem, p, out)
                assert np.array_equal(out, held)
            assert np.array_equal(mem[h:h + 4], held)


# -- filters against their closed forms -------------------------------------------------------

@pytest.mark.parametrize("f", [0.05, 0.5, 5.0, 50.0])
def test_leaky_integrator_response_is_tustins_form_of_one_over_s_plus_wc(f):
    corner = 0.2
    chain = bound(**clean(integrator_corner_hz=corner))
    drive = Driver(chain)
    period, w, wc = 1e-3, 2 * math.pi * f, 2 * math.pi * corner
    n = int(max(40 / f, 20 / corner) / period)  # past the 1/ωc transient
    v = np.array([drive(a_body=math.sin(w * k * period))[2] for k in range(n)])
    zi = cmath.exp(-1j * w * period)
    tustin = (period / 2) * (1 + zi) / ((1 + wc * period / 2) - (1 - wc * period / 2) * zi)
    assert abs(steady_gain(v, w, period) - tustin) < 1e-6 * abs(tustin)
    # and the analog 1/(jω + ωc) at the prewarped frequency (Tustin's exact property)
    warped = (2 / period) * math.tan(w * period / 2)
    assert tustin == pytest.approx(1 / (1j * warped + wc), rel=1e-12)


@pytest.mark.parametrize("f", [0.5, 5.0, 50.0])
def test_filtered_differentiator_response_is_backward_euler_of_s_over_tau_s_plus_1(f):
    chain = bound(**clean(differentiator_hz=30.0))
    drive = Driver(chain)
    period, w, tau = 1e-3, 2 * math.pi * f, 1 / (2 * math.pi * 30.0)
    n = int(40 / f / period)
    vr = np.array([drive(d=math.sin(w * k * period))[1] for k in range(n)])
    zi = cmath.exp(-1j * w * period)
    closed = (1 - zi) / (tau + period - tau * zi)
    assert abs(steady_gain(vr, w, period) - closed) < 1e-6 * abs(closed)
    if f <= 5.0:  # and close to the analog jω/(jωτ + 1) well below the sample rate
        analog = 1j * w / (1j * w * tau + 1)
        assert abs(closed - analog) < 0.02 * abs(analog)


@pytest.mark.parametrize("f", [20.0, 100.0, 300.0])
def test_antialias_filter_is_a_second_order_butterworth(f):
    fc = 100.0
    chain = bound(dt=1e-3, **clean(antialias_hz=fc))
    p = chain.pack(PARAMS, 4)
    nz = chain.n_states(4)
    z = np.zeros(nz)
    w = 2 * math.pi * f
    h = 1e-5
    n = int(0.2 / h)

    def rate(t, z):
        dz = np.zeros(nz)
        m = np.array([0.0, 0.0, 0.0, math.sin(w * t), 0.0])
        chain.derivatives(m, z, 0, np.zeros(1), p, dz)
        return dz

    ts = np.arange(n) * h
    y = np.empty(n)
    for k in range(n):  # RK4 on the chain's own derivatives
        t = ts[k]
        k1 = rate(t, z)
        k2 = rate(t + h / 2, z + h / 2 * k1)
        k3 = rate(t + h / 2, z + h / 2 * k2)
        k4 = rate(t + h, z + h * k3)
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        y[k] = z[0]
    keep = ts >= 0.1
    basis = np.column_stack([np.sin(w * (ts + h)), np.cos(w * (ts + h))])[keep]
    (a, b), *_ = np.linalg.lstsq(basis, y[keep], rcond=None)
    s = 1j * f / fc
    butterworth = 1 / (s * s + math.sqrt(2) * s + 1)
    assert abs(complex(a, b) - butterworth) < 1e-5
    assert abs(butterworth) == pytest.approx(1 / math.sqrt(1 + (f / fc) ** 4), rel=1e-12)


# -- the Kalman filter -------------------------------------------------------------------------

def test_kalman_gain_solves_the_discrete_riccati_equation():
    chain = bound(estimator="kalman")
    kf = chain.kalman_design(PARAMS)
    p = scipy.linalg.solve_discrete_are(kf.ad.T, kf.c.T, kf.qd, kf.r)
    gain = p @ kf.c.T @ np.linalg.inv(kf.c @ p @ kf.c.T + kf.r)
    assert np.allclose(kf.gain, gain, rtol=1e-10, atol=1e-12)
    # independent: the Riccati recursion iterated to convergence (by doubling)
    iterated = riccati_iteration(kf.ad, kf.c, kf.qd, kf.r)
    scale = np.max(np.abs(iterated))

    def residual(p):
        s = kf.c @ p @ kf.c.T + kf.r
        new = kf.ad @ (p - p @ kf.c.T @ np.linalg.solve(s, kf.c @ p)) @ kf.ad.T + kf.qd
        return np.max(np.abs(new - p))

    assert residual(kf.p_prior) < 1e-8 * scale and residual(iterated) < 1e-8 * scale
    # the filter's slowest mode (the vehicle riding the input's low frequencies, |λ| =
    # 1 − 5·10⁻⁵) amplifies a residual by ~1/(1 − |λ|²) = 10⁴: two solutions with
    # residuals of 10⁻⁹ relative agree to ~10⁻⁵
    slow = np.max(np.abs(np.linalg.eigvals(kf.ad - kf.ad @ kf.gain @ kf.c)))
    assert slow < 1.0
    assert np.max(np.abs(iterated - kf.p_prior)) < 2e-5 * scale
    # and the measurement noise is the ADC's: density²·fs/2 + step²/12
    qa, qd = chain.quantisation_step()
    assert kf.r[0, 0] == pytest.approx(chain.accel_sigma_m_s2() ** 2 + qa ** 2 / 12, rel=1e-12)
    assert kf.r[2, 2] == pytest.approx(chain.lvdt_sigma_m() ** 2 + qd ** 2 / 12, rel=1e-12)


def test_van_loan_discretisation_matches_the_integral():
    a = np.array([[0.0, 1.0], [-40.0, -3.0]])
    qc = np.diag([0.0, 2.5])
    ad, qd = discretise(a, qc, 0.01)
    taus = np.linspace(0.0, 0.01, 2001)
    vals = np.array([scipy.linalg.expm(a * t) @ qc @ scipy.linalg.expm(a * t).T for t in taus])
    integral = np.trapezoid(vals, taus, axis=0)
    assert np.allclose(ad, scipy.linalg.expm(a * 0.01), rtol=1e-12)
    assert np.allclose(qd, integral, rtol=1e-6, atol=1e-14)


def test_the_kalman_estimator_runs_the_filter_s_recursion_on_the_samples():
    """No delay, no filter: the held outputs after each sample are ``outputs·x̂`` of
    ``x⁻ = A_d x̂``, ``x̂ = x⁻ + K (y − C x⁻)`` from ``x̂ = 0``, ``y`` the ADC's samples of
    the three transducers (carbody, bogie acceleration, LVDT: the delay line's slot)."""
    chain = bound(**clean(estimator="kalman", noise_scale=1.0))
    kf = chain.kalman_design(PARAMS)
    drive = Driver(chain)
    x = np.zeros(kf.ad.shape[0])
    rng = np.random.default_rng(4)
    for _ in range(5):
        d, a_body, a_rel = rng.normal(size=3) * (1e-3, 0.5, 0.2)
        out = drive(d=d, a_body=a_body, a_rel=a_rel)
        y = drive.mem[M_RING:M_RING + 3]
        assert np.allclose(y, [a_body, a_body - a_rel, d], atol=0.05)  # true + noise
        prior = kf.ad @ x
        x = prior + kf.gain @ (y - kf.c @ prior)
        assert np.allclose(out, kf.outputs @ x, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("model_name, speed_kmh", [("quarter-lateral", None),
                                                    ("full-lateral", 160.0)])
def test_the_known_force_enters_as_the_model_s_own_response_to_a_damper_force(model_name,
                                                                           speed_kmh):
    """``B_f`` is the model's compiled ``accelerations`` answering a unit force of each
    damper (not the linearisation: an independent path), ``Γ`` the integral of
    ``e^{Aτ} B_f`` over the period, ``D`` the accelerometers' share of ``q̈``, and the
    outputs' response to the inputs over a delay of 2 samples is ``[0, O A_d Γ, O Γ + D_out]``."""
    from raildamp.models import get_model
    from raildamp.sensors.kalman import augmented_model

    model = get_model(model_name)
    speed = None if speed_kmh is None else speed_kmh / 3.6
    chain = get_sensors("typical", estimator="kalman", delay_samples=2).bind(
        model, dt=DT, evaluation="stage", controller_steps=1)
    kf = chain.kalman_design(PARAMS, speed_m_s=speed)
    a, _, _, nq, nin, bf = augmented_model(model, PARAMS, input_rms_m_s=0.02, input_hz=0.5,
                                           speed_m_s=speed)
    nd = len(model.dampers)
    pm = model.pack_at_speed(PARAMS, speed) if model.speed_dependent else model.pack(PARAMS)
    gr, gb = (np.atleast_2d(g) for g in model.damper_geometry(PARAMS))
    for j in range(nd):
        force = np.zeros(nd)
        force[j] = 1.0
        qdd, ref = np.zeros(nq), np.zeros(nq)
        zero_q, zero_u = np.zeros(nq), np.zeros(nin)
        model.accelerations(zero_q, zero_q, zero_u, zero_u, force, pm, qdd)
        model.accelerations(zero_q, zero_q, zero_u, zero_u, np.zeros(nd), pm, ref)
        assert np.allclose(bf[nq:2 * nq, j], qdd - ref, rtol=1e-9, atol=1e-15)
        assert np.all(bf[:nq, j] == 0.0) and np.all(bf[2 * nq:, j] == 0.0)
        feed = kf.force_feedthrough[3 * j:3 * j + 3]
        assert np.allclose(feed[0], gb[j] @ bf[nq:2 * nq], rtol=1e-12, atol=1e-18)
        assert np.allclose(feed[1], (gb[j] - gr[j]) @ bf[nq:2 * nq], rtol=1e-12, atol=1e-18)
        assert np.all(feed[2] == 0.0)  # an LVDT does not feel a force
    taus = np.linspace(0.0, chain.period_s, 801)
    integral = np.trapezoid([scipy.linalg.expm(a * t) @ bf for t in taus], taus, axis=0)
    assert np.allclose(kf.force_input, integral, rtol=1e-6, atol=1e-6 * np.abs(integral).max())
    out = kf.outputs @ np.linalg.inv(np.linalg.matrix_power(kf.ad, 2))  # undo the prediction
    d_out = np.zeros((4 * nd, nd))
    for j in range(nd):
        d_out[4 * j + 3] = kf.force_feedthrough[3 * j]  # â_body: the carbody accelerometer's
    expected = [np.zeros((4 * nd, nd)), out @ kf.ad @ kf.force_input,
                out @ kf.force_input + d_out]
    scale = np.abs(kf.output_force).max()
    for i in range(3):
        assert np.allclose(kf.output_force[i], expected[i], rtol=1e-7, atol=1e-9 * scale)


@pytest.mark.parametrize("delay", [0, 2])
def test_the_kalman_estimator_with_the_known_force_runs_its_recursion(delay):
    """The law's coefficient changes every sample: the held outputs equal the numpy
    recursion ``x⁻ = A_d x̂ + Γ u₀``, ``x̂ = x⁻ + K (y − C x⁻ − D u₀)``,
    ``out = O x̂ + Σ_i F_i u_i`` with ``u = (c − cs)·v̂r`` from the outputs the law read
    (zero before the first sample), on the delayed ADC samples."""
    chain = bound(**clean(estimator="kalman", noise_scale=1.0, delay_samples=delay))
    kf = chain.kalman_design(PARAMS)
    assert chain.needs_commands and kf.known_force
    drive = Driver(chain)
    cs = PARAMS.vehicle.secondary_damping
    x = np.zeros(kf.ad.shape[0])
    inputs = [0.0] * (delay + 1)  # u_{s−delay−1} … u_{s−1}
    held = np.zeros(4)
    samples = []
    rng = np.random.default_rng(8)
    for s in range(12):
        d, a_body, a_rel = rng.normal(size=3) * (1e-3, 0.5, 0.2)
        c = rng.uniform(0.2, 3.0) * cs
        out = drive(d=d, a_body=a_body, a_rel=a_rel, c=c)
        samples.append(drive.mem[M_RING + 3 * (s % (delay + 1)):][:3].copy())
        inputs = inputs[1:] + [(c - cs) * held[1] if s > 0 else 0.0]
        y = samples[s - delay] if s >= delay else np.zeros(3)
        u0 = inputs[0]
        prior = kf.ad @ x + kf.force_input[:, 0] * u0
        x = prior + kf.gain @ (y - kf.c @ prior - kf.force_feedthrough[:, 0] * u0)
        held = kf.outputs @ x + sum(kf.output_force[i][:, 0] * inputs[i]
                                    for i in range(delay + 1))
        assert np.allclose(out, held, rtol=1e-10, atol=1e-12), s


@pytest.mark.slow
def test_the_known_force_brings_skyhook_through_the_kalman_filter_to_its_perfect_sensor_result():
    """Skyhook switches between cmin and cmax; a filter that holds the damper at cs reads
    that as model error (4 Hz: +21 % carbody acceleration against perfect sensors), one that
    knows the commanded force recovers the perfect result to within 1.5 % (the noise, the
    delay and the anti-alias filter remain)."""
    exc = rd.SteppedSine([1.0, 4.0])
    kw = dict(params=PARAMS, duration=5.0)
    perfect = rd.simulate(["sh"], exc, **kw).rms_acceleration_m_s2[0]
    known = rd.simulate(["sh"], exc, sensors=get_sensors("typical", estimator="kalman"),
                        **kw).rms_acceleration_m_s2[0]
    unknown = rd.simulate(["sh"], exc, sensors=get_sensors("typical", estimator="kalman",
                                                           kalman_known_force=0),
                          **kw).rms_acceleration_m_s2[0]
    assert np.all(np.abs(known / perfect - 1.0) < 0.015), known / perfect
    assert unknown[1] / perfect[1] > 1.15, unknown / perfect


@pytest.mark.slow
@pytest.mark.parametrize("evaluation", ["stage", "sampled"])
def test_the_known_force_filter_chunked_equals_whole_and_a_batch_equals_a_loop(evaluation):
    """The filter's input ring is part of the chain's memory: a run continued from a
    chunk ends exactly where the whole run does (the commanded coefficients come from the
    held outputs under ``stage``, the held coefficients under ``sampled``), and a batch of
    laws equals a run per law, bit for bit."""
    exc = rd.SteppedSine([1.0, 6.6])
    kw = dict(params=PARAMS, evaluation=evaluation,
              sensors=get_sensors("typical", estimator="kalman", delay_samples=2, seed=2))
    if evaluation == "sampled":
        kw["controller_period"] = 1e-3
    whole = rd.simulate(["sh", "new-sh"], exc, duration=1.0, **kw)
    first = rd.simulate(["sh", "new-sh"], exc, duration=0.377, **kw)
    second = rd.simulate(["sh", "new-sh"], exc, duration=0.623, continue_from=first, **kw)
    np.testing.assert_array_equal(second.final_state, whole.final_state)
    one = rd.simulate(["new-sh"], exc, duration=1.0, **kw)
    np.testing.assert_array_equal(one.raw[0], whole.raw[1])


@pytest.mark.slow
def test_kalman_error_variance_matches_its_steady_state_covariance():
    """On the filter's own model (the linear plant driven by its process noise, measured
    through the chain's seeded ADC noise), an error that starts with the steady-state
    a-posteriori covariance ``(I − K C) P`` keeps it. The filter has a slow mode (|λ| ≈
    1 − 2·10⁻⁴: the absolute velocity is known only through integrated accelerations), so
    a time average of one run would hold few independent samples; the variance is taken
    over an ensemble of independent runs instead (one seed each)."""
    chain = bound(**clean(estimator="kalman", noise_scale=1.0,
                          accel_noise_density_m_s2_rthz=2e-3, lvdt_noise_m=2e-4))
    kf = chain.kalman_design(PARAMS)
    n_x = kf.ad.shape[0]

    def root(cov):
        vals, vecs = np.linalg.eigh(cov)
        return vecs * np.sqrt(np.clip(vals, 0.0, None))

    q_root, p_root = root(kf.qd), root(kf.p_post)
    rng = np.random.default_rng(5)
    runs, steps = 3000, 60
    errors = np.empty((runs, 4))
    for run in range(runs):
        drive = Driver(chain)
        drive.p[0] = run  # the noise seed (P_SEED)
        x = p_root @ rng.standard_normal(n_x)  # the estimate starts at 0: error ~ N(0, P⁺)
        for _ in range(steps):
            x = kf.ad @ x + q_root @ rng.standard_normal(n_x)
            y = kf.c @ x  # (carbody, bogie acceleration, d): what the transducers read
            out = drive(d=y[2], a_body=y[0], a_rel=y[0] - y[1])
        errors[run] = out - kf.outputs @ x
    predicted = np.diag(kf.outputs @ kf.p_post @ kf.outputs.T)
    measured = np.mean(errors ** 2, axis=0)
    # the variance of `runs` independent normal errors has a relative spread √(2/runs)
    # = 2.6 %: allow four of them
    assert np.allclose(measured, predicted, rtol=4 * math.sqrt(2 / runs)), (measured, predicted)


# -- closed loop ----------------------------------------------------------------------------------

@pytest.mark.slow
def test_clean_fast_sensors_tend_to_the_perfect_sensor_result():
    exc = rd.SteppedSine([1.0, 5.0])
    errors = []
    for dt in (1e-3, 2.5e-4):
        kw = dict(params=PARAMS, duration=3.0, dt=dt, engine="generic")
        perfect = rd.simulate(["sh"], exc, **kw)
        chain = get_sensors("typical", **clean(sample_rate_hz=1 / dt, integrator_corner_hz=0.0,
                                                     differentiator_hz=1e9))
        res = rd.simulate(["sh"], exc, sensors=chain, **kw)
        errors.append(np.max(np.abs(res.rms_acceleration_m_s2 / perfect.rms_acceleration_m_s2
                                    - 1)))
    assert errors[1] < errors[0] / 2 and errors[1] < 0.01, errors


@pytest.mark.slow
def test_same_seed_same_result_and_a_batch_equals_a_loop():
    exc = rd.SteppedSine([1.0, 4.0])
    kw = dict(params=PARAMS, duration=2.0)
    a = rd.simulate(["sh", "passive"], exc, sensors=get_sensors("typical", seed=4), **kw)
    b = rd.simulate(["sh", "passive"], exc, sensors=get_sensors("typical", seed=4), **kw)
    c = rd.simulate(["sh", "passive"], exc, sensors=get_sensors("typical", seed=5), **kw)
    assert np.array_equal(a.raw, b.raw)
    assert not np.array_equal(a.raw[0], c.raw[0])
    assert np.array_equal(a.raw[1], c.raw[1])  # passive reads no sensor
    one = rd.simulate(["sh"], rd.SteppedSine([4.0]), sensors=get_sensors("typical", seed=4),
                      **kw)
    assert np.array_equal(one.raw[0, 0], a.raw[0, 1])
    assert a.settings["sensors"]["seed"] == 4
    assert a.settings["sensors"]["estimator"] == "integrate"
    # the chain also comes from the parameter set ([sensors] in TOML)
    d = rd.simulate(["sh"], rd.SteppedSine([4.0]), sensors=None, duration=2.0,
                    params=PARAMS.replace(sensors=SensorSpec("typical", {"seed": 4})))
    assert np.array_equal(d.raw[0, 0], a.raw[0, 1])


@pytest.mark.slow
def test_kalman_runs_in_the_kernel_and_its_states_are_kept():
    res = rd.simulate(["sh"], rd.SteppedSine([1.0]), params=PARAMS, duration=1.0,
                      sensors=get_sensors("typical", estimator="kalman"))
    chain = bound(estimator="kalman")
    n_x = chain.kalman_design(PARAMS).ad.shape[0]
    p = chain.pack(PARAMS, 4)
    state = res.final_state[0, 0]
    mem = state[-chain.n_memory(4):]
    assert mem[0] == 1000  # samples taken
    held = mem[_held_base(p):]
    assert np.all(np.isfinite(held)) and np.any(held != 0)
    assert n_x == 2 * 2 + 2  # (q, q̇) of the quarter model and the input's two states
    assert res.settings["sensors"]["estimator"] == "kalman"


@pytest.mark.slow
def test_kalman_on_a_speed_dependent_model_is_designed_at_each_speed():
    """On a model whose linearisation depends on the speed (wheel–rail creep: the
    ``wheelset`` here, ``full-lateral`` alike), each case's filter is the one designed on
    the model linearised at that case's speed, and a batch of speeds equals a run per
    speed, bit for bit."""
    from raildamp.models import get_model

    model = get_model("wheelset")
    chain = get_sensors("typical", estimator="kalman").bind(model, dt=1e-3, evaluation="stage",
                                                            controller_steps=1)
    nm = 4 * len(model.dampers) + len(model.measurement_signals)
    slow, fast = (chain.kalman_design(PARAMS, speed_m_s=v / 3.6) for v in (80.0, 200.0))
    for v, kf in ((80.0, slow), (200.0, fast)):
        lin = model.linearise(PARAMS, PARAMS.vehicle.secondary_damping, speed_m_s=v / 3.6)
        assert np.allclose(kf.ad[:2 * lin.n_coordinates, :2 * lin.n_coordinates],
                           scipy.linalg.expm(lin.state_space()[0] * chain.period_s),
                           rtol=1e-6, atol=1e-9)
        p = scipy.linalg.solve_discrete_are(kf.ad.T, kf.c.T, kf.qd, kf.r)
        gain = p @ kf.c.T @ np.linalg.inv(kf.c @ p @ kf.c.T + kf.r)
        assert np.allclose(kf.gain, gain, rtol=1e-10, atol=1e-12)
    assert not np.allclose(slow.ad, fast.ad)  # the creep damping goes as 1/V
    packed = chain.pack(PARAMS, nm, speed_m_s=200.0 / 3.6)
    n, ny = fast.ad.shape[0], fast.c.shape[0]
    o_out = P_MATRICES + n * n + 2 * n * ny
    assert np.array_equal(packed[o_out:o_out + fast.outputs.size], fast.outputs.ravel())
    assert np.array_equal(packed[o_out + fast.outputs.size:][:fast.force_input.size],
                          fast.force_input.ravel())
    kw = dict(model="wheelset", params=PARAMS, duration=1.0,
              sensors=get_sensors("typical", estimator="kalman", seed=3))

    def alignment(t):  # 2 mm at 2 Hz, the same at both speeds
        return 0.002 * np.sin(2.0 * math.pi * 2.0 * t)

    both = rd.simulate(["sh"], rd.SampledInput([alignment, alignment],
                                               labels={"speed_kmh": [80.0, 200.0]}), **kw)
    for i, v in enumerate((80.0, 200.0)):
        one = rd.simulate(["sh"], rd.SampledInput([alignment], labels={"speed_kmh": [v]}), **kw)
        assert np.array_equal(both.raw[0, i], one.raw[0, 0])
    assert np.all(both.raw[..., 0] >= 0) and np.all(np.isfinite(both.rms_acceleration_m_s2))


# -- validation -----------------------------------------------------------------------------------

def test_bad_options_are_refused_with_the_key():
    with pytest.raises(ParameterError, match="accel_noise_density_m_s2_rthz must be a number"):
        get_sensors("typical", accel_noise_density_m_s2_rthz="abc")
    with pytest.raises(UnknownNameError, match="did you mean 'kalman'"):
        get_sensors("typical", estimator="kalmn")
    with pytest.raises(ParameterError, match="takes no options"):
        get_sensors("perfect", estimator="kalman")
    with pytest.raises(ParameterError, match="delay_samples must be a whole number"):
        get_sensors("typical", delay_samples=1.5)
    with pytest.raises(ParameterError, match="below the Nyquist"):
        get_sensors("typical", antialias_hz=600.0)
    with pytest.raises(ParameterError, match="seed must be an integer"):
        get_sensors("typical", seed=-1)
    with pytest.raises(ParameterError, match="whole number of steps"):
        bound(dt=3e-4)
    with pytest.raises(ParameterError, match="controller period"):
        get_sensors("typical").bind(QUARTER_LATERAL, dt=1e-4, evaluation="sampled",
                                    controller_steps=1)
    assert set(TypicalSensors().describe()) >= set(TYPICAL_VALUES)


def test_sensors_round_trip_through_toml(tmp_path):
    params = PARAMS.replace(sensors=SensorSpec("typical", {"estimator": "kalman", "seed": 7,
                                                           "accel_bits": 16}))
    path = tmp_path / "p.toml"
    save_parameters(params, path)
    assert "[sensors]" in path.read_text()
    assert load_parameters(path) == params
    path.write_text('[sensors]\nmodel = "typical"\nlvdt_noise_m = -1.0\n')
    with pytest.raises(ConfigError, match=r"\[sensors\] lvdt_noise_m must be finite and >= 0"):
        load_parameters(path)


@pytest.mark.parametrize("args, message", [
    (["--sensors", "typo"], "did you mean 'typical'"),
    (["--sensors", "typical", "--estimator", "kalmn"], "did you mean 'kalman'"),
    (["--estimator", "kalman"], "applies to the typical sensor chain"),
    (["--sensors", "typical", "--noise-scale", "-1"], "noise_scale must lie in [0, 10000]"),
    (["--params", "{toml}"], "accel_noise_density_m_s2_rthz must be a number"),
])
def test_cli_bad_sensor_input_is_one_line_exit_2_and_no_file(tmp_path, capsys, args, message):
    toml = tmp_path / "bad.toml"
    toml.write_text('[sensors]\nmodel = "typical"\naccel_noise_density_m_s2_rthz = "abc"\n')
    out = tmp_path / "s.csv"
    args = [a.replace("{toml}", str(toml)) for a in args]
    code = main(["sweep", "--law", "sh", "--freqs", "1", "--duration", "1", *args,
                 "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith("raildamp sweep: error: ")
    assert message in err
    assert not out.exists()
