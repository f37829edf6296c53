"""The open engine: models, dampers, sensor chains and laws as things the engine is given.

- the generic kernel equals the hand-scheduled quarter-vehicle kernel for every law, in
  both evaluation modes (the special case behind the interface is only faster);
- for every model, with passive damping, the steady-state amplitude equals the closed-form
  frequency response of the model's own linearisation (to 1e-4), delayed inputs included;
- the compiled equations of motion agree with the declared linearisation and damper
  geometry (a model's own consistency);
- a damper with a state (``lag``) tends to the ideal damper as τ → 0, at first order, and
  never injects energy; a user sensor chain with states and a vector law run compiled.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

import raildamp as rd
from raildamp.control import UserLaw, VectorLaw, list_laws
from raildamp.dampers import LagDamper
from raildamp.errors import ConfigError, ParameterError, StepSizeError, UnknownNameError
from raildamp.models import (DamperSite, LinearModel, Signal, TrackInput, VehicleModel,
                             get_model, load_model_file)
from raildamp.sensors import SensorChain
from raildamp.simulate import _kernel as K

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "custom_model.py"
PARAMS = rd.ParameterSet().replace(fc_hz=1.77, fcn_hz=1.73)
METRIC_COLUMNS = [c for c in range(K.N_ACC)] + [K.OUT_ENERGY]


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.maximum(np.abs(b), 1e-12 * np.max(np.abs(b)) + 1e-300)
    return float(np.max(np.abs(a - b) / scale))


# -- generic = quarter kernel ----------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("law", [l.name for l in list_laws()])
def test_generic_kernel_equals_the_quarter_kernel(law):
    exc = rd.SteppedSine([0.8, 6.6, 14.6])
    runs = [dict(duration=2.0, settle=0.5, history_every=7),
            dict(duration=2.0, evaluation="sampled", controller_period=2e-3, history_every=7)]
    for kw in runs:
        fast = rd.simulate([law], exc, params=PARAMS, **kw)
        gen = rd.simulate([law], exc, params=PARAMS, engine="generic", **kw)
        assert fast.settings["engine"] == "quarter-kernel" and gen.settings["engine"] == "generic"
        assert _rel(gen.raw[..., METRIC_COLUMNS], fast.raw[..., METRIC_COLUMNS]) < 1e-10, kw
        # state: (y1, y2, ẏ1, ẏ2) and energy vs the quarter kernel's (y1, ẏ1, y2, ẏ2, .., E)
        fs, gs = fast.final_state, gen.final_state
        assert _rel(gs[..., [0, 2, 1, 3, 4]], fs[..., [K.S_Y1, K.S_V1, K.S_Y2, K.S_V2, K.S_E]]) \
            < 1e-9
        assert gen.history_signals == fast.history_signals == K.HISTORY_SIGNALS
        # each history signal to 1e-9 of its own range (pointwise near its zero crossings
        # the relative difference of rounding is larger)
        scale = np.max(np.abs(fast.history), axis=(0, 1, 2))
        assert np.all(np.max(np.abs(gen.history - fast.history), axis=(0, 1, 2))
                      <= 1e-9 * scale)
        for name in ("y1_m", "v1_m_s", "a1_m_s2"):  # the per-signal sums agree too
            assert _rel(gen.signal_rms(name), fast.signal_rms(name)) < 1e-10


def test_generic_kernel_runs_chirps_sampled_inputs_and_user_laws_like_the_quarter_kernel():
    @numba.njit
    def soft(d, vr, v_body, a_body, p):
        return p[2] * abs(v_body) / (abs(vr) + p[3])

    user = UserLaw("soft", soft, parameters=(5e4, 0.01))
    track = rd.SampledInput([lambda t: 0.004 * np.sin(7.0 * t) * np.exp(-0.1 * t),
                             lambda t: 0.002 * np.sin(40.0 * t)], max_frequency_hz=7.0)
    for laws, exc in (([user], rd.SteppedSine([1.5, 14.6])), (["sh", "new-sh"], track),
                      (["dv"], rd.Chirp(0.5, 15.0, sweep_duration=3.0))):
        fast = rd.simulate(laws, exc, params=PARAMS, duration=3.0)
        gen = rd.simulate(laws, exc, params=PARAMS, duration=3.0, engine="generic")
        assert _rel(gen.raw[..., METRIC_COLUMNS], fast.raw[..., METRIC_COLUMNS]) < 1e-10


def test_generic_chunked_run_equals_the_whole_run():
    exc = rd.SteppedSine([0.9, 6.6])
    kw = dict(params=PARAMS, engine="generic", damper=LagDamper(tau_s=0.01))
    whole = rd.simulate(["sh", "new-sh-dv"], exc, duration=1.5, **kw)
    first = rd.simulate(["sh", "new-sh-dv"], exc, duration=0.777, **kw)
    second = rd.simulate(["sh", "new-sh-dv"], exc, duration=0.723, continue_from=first, **kw)
    np.testing.assert_array_equal(second.final_state, whole.final_state)


def test_the_generic_kernel_s_sine_rotations_equal_the_sine_at_the_stage_times():
    """The sine inputs, advanced by rotations from a sin/cos taken every
    ``SINE_RESYNC_STEPS`` global steps, equal :func:`excite` at each step's start, middle
    and end, each input delayed by its own τ, to rounding; a run started at any step
    continues the same rotations."""
    from raildamp._jit import rebind
    from raildamp.excitation.base import EXC_SINE
    from raildamp.simulate import _generic as G

    dt, half = 1e-3, 5e-4
    e = np.array([0.004, 7.3, 0.0, 0.0])
    delays = np.array([0.0, 0.0123, 0.3])
    omega = 2 * math.pi * e[1]
    rot_c, rot_s = math.cos(omega * half), math.sin(omega * half)
    # the engine's lane form on a one-lane buffer with these rows
    at = dict(R_U0=0, R_UD0=3, R_UM=6, R_UDM=9, R_U=12, R_UD=15, R_SIN=18, R_COS=21,
              R_OMEGA=24, R_ROT_C=25, R_ROT_S=26, R_AW=27)
    sine_inputs = rebind(G._sine_inputs_template, "sine_inputs_one_lane", NIN=3, LANES=1, **at)
    w = np.zeros(28)
    w[at["R_OMEGA"]], w[at["R_ROT_C"]], w[at["R_ROT_S"]] = omega, rot_c, rot_s
    su, cu = w[18:21], w[21:24]  # views: the rotations advance them in place
    rows = [w[o:o + 3] for o in range(0, 18, 3)]
    none = np.zeros((1, 2))
    worst = 0.0
    for kg in range(1000, 1100):  # across a resync (1024)
        if kg == 1000 or kg % K.SINE_RESYNC_STEPS == 0:
            G._sine_sync(e, delays, kg, dt, rot_c, rot_s, su, cu)
        sine_inputs(w, 1)
        aw = w[at["R_AW"]]
        t = kg * dt
        for i, tau in enumerate(delays):
            for (y, yd), ts in zip(((rows[0], rows[1]), (rows[2], rows[3]), (rows[4], rows[5])),
                                   (t, t + half, t + dt)):
                want = G.excite(EXC_SINE, e, none, 0, ts - tau, ts - tau, 1.0)
                worst = max(worst, abs(y[i] - want[0]) / e[0],
                            abs(yd[i] - want[1]) / (e[0] * omega))
        assert aw == pytest.approx(G.excite(EXC_SINE, e, none, 0, t + dt, 0.0, 1.0)[2],
                                   rel=1e-9, abs=1e-12 * e[0] * omega ** 2)
    assert worst < 1e-12
    # a run started at step 1100 (not a multiple) starts from the same numbers
    again_s, again_c = np.zeros(3), np.zeros(3)
    G._sine_sync(e, delays, 1100, dt, rot_c, rot_s, again_s, again_c)
    np.testing.assert_array_equal(again_s, su)
    np.testing.assert_array_equal(again_c, cu)


def test_vector_law_equals_the_same_law_per_damper():
    @numba.njit
    def skyhook_vector(m, p, c):
        for j in range(c.shape[0]):
            vr, v_body = m[4 * j + 1], m[4 * j + 2]
            c[j] = p[2] * v_body / vr if v_body * vr > 0.0 else p[0]

    @numba.njit
    def skyhook_scalar(d, vr, v_body, a_body, p):
        return p[2] * v_body / vr if v_body * vr > 0.0 else p[0]

    exc = rd.SteppedSine([1.5, 6.0, 14.6])
    vec = rd.simulate([VectorLaw("vsh", skyhook_vector, parameters=(5e4,))], exc, duration=2.0)
    sca = rd.simulate([UserLaw("ssh", skyhook_scalar, parameters=(5e4,))], exc, duration=2.0,
                      engine="generic")
    assert vec.settings["engine"] == "generic"
    np.testing.assert_allclose(vec.raw[..., METRIC_COLUMNS], sca.raw[..., METRIC_COLUMNS],
                               rtol=1e-12, atol=0)


# -- closed-form frequency response of each model's own linearisation -----------------------

class TwoInputs(VehicleModel):
    """Two masses, each on a spring to its own track input (the second 12 m behind the
    first), coupled by the damper: the delayed input of a multi-input model."""

    name = "test-two-inputs"
    description = "two masses on delayed inputs, coupled by the damper"
    coordinates = (Signal("x1", "m"), Signal("x2", "m"))
    inputs = (TrackInput("w1", 0.0), TrackInput("w2", 12.0))
    dampers = (DamperSite("coupling"),)
    output_signals = (Signal("x1_m", "m"), Signal("v1_m_s", "m/s"), Signal("a1_m_s2", "m/s²"),
                      Signal("x2_m", "m"))
    reference_outputs = ("x1_m", "v1_m_s", "a1_m_s2")

    @staticmethod
    @numba.njit
    def accelerations(q, qd, u, ud, force, p, qdd):
        qdd[0] = (-p[2] * (q[0] - u[0]) - force[0]) / p[0]
        qdd[1] = (-p[3] * (q[1] - u[1]) + force[0]) / p[1]

    @staticmethod
    @numba.njit
    def outputs(q, qd, qdd, u, ud, force, p, out):
        out[0] = q[0]
        out[1] = qd[0]
        out[2] = qdd[0]
        out[3] = q[1]

    def pack(self, params):
        return np.array([800.0, 1200.0, 4e5, 9e5])

    def damper_geometry(self, params):
        return np.array([[1.0, -1.0]]), np.array([[1.0, 0.0]])

    def linear_parts(self, params):
        m, k = np.diag([800.0, 1200.0]), np.diag([4e5, 9e5])
        return LinearModel(m, np.zeros((2, 2)), k, k.copy(), np.zeros((2, 2)), ("x1", "x2"))


def _models():
    return [get_model("quarter-lateral"), load_model_file(EXAMPLE)[0], TwoInputs()]


@pytest.mark.slow
@pytest.mark.parametrize("index", [0, 1, 2], ids=["quarter-lateral", "example", "delayed"])
def test_passive_steady_state_equals_the_linearisation(index):
    model = _models()[index]
    # whole numbers of steps per period and of periods in the window: the sampled RMS of a
    # sine is then exactly amplitude/√2
    freqs = np.array([1.25, 2.0, 5.0, 12.5])
    amplitude, speed = 0.005, 30.0
    lin = model.linearise(rd.ParameterSet(), rd.ParameterSet().vehicle.secondary_damping,
                          speed_m_s=speed)
    h = np.abs(lin.frequency_response(freqs))
    # the quarter kernel (the quarter model's default) sums the carbody only
    for engine, n_coords in (("auto", 1), ("generic", 2)):
        res = rd.simulate(["passive"], rd.SteppedSine(freqs, amplitude=amplitude), model=model,
                          duration=40.0, settle=20.0, speed_kmh=speed * 3.6, engine=engine)
        for k, coord in enumerate(model.coordinates[:n_coords]):
            name = [s.name for s in model.output_signals if s.name.startswith(coord.name)][0]
            got = res.signal_rms(name)[0] * math.sqrt(2.0) / amplitude
            np.testing.assert_allclose(got, h[:, k], rtol=1e-4,
                                       err_msg=f"{model.name} {name} {engine}")


@pytest.mark.parametrize("index", [0, 1, 2], ids=["quarter-lateral", "example", "delayed"])
def test_compiled_equations_agree_with_the_declared_linearisation(index):
    # M q̈ = −K q − C q̇ + Ku u + Cu u̇ − Rᵀ F at random states: the compiled EOM, the
    # damper geometry and the linearisation are one model (for a derived form, M = I and
    # the damper input M⁻¹Rᵀ: the equations are linear)
    model = _models()[index]
    params = rd.ParameterSet()
    lin = model.linearise(params, 0.0)
    r, _ = model.damper_geometry(params)
    p = model.pack(params)
    rng = np.random.default_rng(3)
    n, n_in = lin.n_coordinates, len(model.inputs)
    for _ in range(5):
        q, qd = rng.normal(size=n) * 1e-2, rng.normal(size=n) * 1e-1
        u, ud = rng.normal(size=n_in) * 1e-2, rng.normal(size=n_in) * 1e-1
        force = rng.normal(size=r.shape[0]) * 1e3
        qdd = np.empty(n)
        model.accelerations(q, qd, u, ud, force, p, qdd)
        d = r.T if lin.damper_input is None else lin.damper_input  # a derived form: M⁻¹Rᵀ
        rhs = (-lin.stiffness @ q - lin.damping @ qd + lin.input_stiffness @ u
               + lin.input_damping @ ud - d @ force)
        np.testing.assert_allclose(lin.mass @ qdd, rhs, rtol=1e-10,
                                   atol=1e-10 * np.max(np.abs(rhs)))


def test_model_modes_and_step_check_come_from_the_linearisation():
    quarter = get_model()
    lin = quarter.linearise(PARAMS, PARAMS.damper.cmin)
    old = rd.QuarterLateralModel(PARAMS.vehicle).damped_modes(PARAMS.damper.cmin)
    for new, ref in zip(lin.modes(), old):
        assert math.isclose(new.frequency_hz, ref.frequency_hz, rel_tol=1e-12)
        assert math.isclose(new.damping_ratio, ref.damping_ratio, rel_tol=1e-10)
    assert [m.dominant for m in lin.modes()] == ["y1", "y2"]
    example = load_model_file(EXAMPLE)[0]
    lam = max(example.linearise(PARAMS, c).fastest_eigenvalue_magnitude()
              for c in (PARAMS.damper.cmin, PARAMS.damper.cmax, 2e4))
    dt = 2.6 / lam
    with pytest.raises(StepSizeError, match=rf"dt <= {2.5 / lam:.3g} s"):
        rd.simulate(["sh"], rd.SteppedSine([1.0]), model=example, duration=10 * dt, dt=dt)


# -- dampers with states, sensor chains -------------------------------------------------------

@pytest.mark.slow
def test_lag_damper_tends_to_the_ideal_damper_at_first_order():
    # skyhook: the coefficient is a continuous function of the state where it is not
    # clipped, so the lag's error is O(τ). (A selector law such as new SH–DV can chatter
    # between its parts; the limit τ → 0 of the lagged system is then a sliding motion,
    # not the ideal damper's run: about 1 % apart here.)
    exc = rd.SteppedSine([1.5, 6.0])
    kw = dict(params=PARAMS, duration=2.0, dt=2e-4)
    ideal = rd.simulate(["sh"], exc, **kw)
    errors = []
    for tau in (2e-3, 1e-3, 5e-4):
        lag = rd.simulate(["sh"], exc, damper=LagDamper(tau_s=tau), **kw)
        errors.append(np.abs(lag.rms_acceleration_m_s2 / ideal.rms_acceleration_m_s2 - 1)[0])
    errors = np.array(errors)
    ratios = errors[:-1] / errors[1:]
    assert np.all((ratios > 1.7) & (ratios < 2.3)), (errors, ratios)  # first order in τ
    assert np.all(errors[-1] < 0.002)


def test_lag_damper_never_injects_energy_and_its_coefficient_stays_in_range():
    exc = rd.SteppedSine([1.5, 6.6, 14.6])
    res = rd.simulate(["sh", "dv", "sh-dv"], exc, params=PARAMS, duration=3.0,
                      damper=LagDamper(tau_s=0.02), history_every=1)
    h = res.history
    c = h[..., res.history_signals.index("c_n_s_m")]
    assert np.all(c >= PARAMS.damper.cmin * (1 - 1e-12))
    assert np.all(c <= PARAMS.damper.cmax * (1 + 1e-12))
    assert np.all(res.energy_j > 0)
    # the state starts at cmin and lags the command: not the ideal damper's history
    assert math.isclose(c[0, 0, 0], PARAMS.damper.cmin, rel_tol=0.05)


def test_lag_damper_is_validated_and_its_rate_enters_the_step_check():
    with pytest.raises(ParameterError, match="tau_s must be positive"):
        LagDamper(tau_s=0.0)
    with pytest.raises(StepSizeError, match=r"dt <= 0\.00025"):
        rd.simulate(["sh"], rd.SteppedSine([1.0]), damper=LagDamper(tau_s=1e-4), duration=0.1)
    with pytest.raises(UnknownNameError, match="did you mean 'lag'"):
        rd.simulate(["sh"], rd.SteppedSine([1.0]), damper="lagg", duration=0.1)


@numba.njit
def _lowpass_measure(m, z, iz, mem, p, out):
    for i in range(m.shape[0]):
        out[i] = z[iz + i]


@numba.njit
def _lowpass_derivatives(m, z, iz, mem, p, dz):
    for i in range(m.shape[0]):
        dz[iz + i] = (m[i] - z[iz + i]) * p[0]


@numba.njit
def _lowpass_sample(m, z, iz, mem, p, step):
    mem[0] = step  # a sampled memory: the last sample's step


class LowPass(SensorChain):
    """A first-order low-pass on every measured signal (test-only chain with states)."""

    name = "test-lowpass"
    measure = staticmethod(_lowpass_measure)
    derivatives = staticmethod(_lowpass_derivatives)
    sample = staticmethod(_lowpass_sample)

    def __init__(self, corner_hz):
        self.corner_hz = corner_hz

    def n_states(self, n_signals):
        return n_signals

    def n_memory(self, n_signals):
        return 1

    def pack(self, params, n_signals):
        return np.array([2 * math.pi * self.corner_hz])

    def fastest_rate(self, params):
        return 2 * math.pi * self.corner_hz


def test_a_sensor_chain_with_states_converges_to_perfect_sensors():
    exc = rd.SteppedSine([1.5, 6.0])
    kw = dict(params=PARAMS, duration=2.0, dt=2e-4)
    perfect = rd.simulate(["sh"], exc, **kw)
    errors = []
    for corner in (50.0, 200.0, 800.0):
        res = rd.simulate(["sh"], exc, sensors=LowPass(corner), **kw)
        errors.append(np.max(np.abs(res.rms_acceleration_m_s2 / perfect.rms_acceleration_m_s2
                                    - 1)))
        assert res.final_state[0, 0, -1] == int(round(2.0 / 2e-4)) - 1  # memory kept
    assert errors[0] > errors[1] > errors[2] and errors[2] < 0.01, errors


# -- models: validation, files, CLI -----------------------------------------------------------

def test_a_model_missing_its_equations_is_refused():
    class Broken(TwoInputs):
        name = "test-broken"
        accelerations = None

    with pytest.raises(ConfigError, match="accelerations must be a @numba.njit function"):
        Broken().validate()
    with pytest.raises(ConfigError, match="does not exist"):
        load_model_file(ROOT / "no_such_model.py")


@pytest.mark.slow  # a subprocess
def test_sweep_accepts_a_model_file_and_keeps_the_csv_columns(tmp_path):
    out = tmp_path / "x.csv"
    run = subprocess.run([sys.executable, "-m", "raildamp", "sweep", "--model-file",
                          str(EXAMPLE), "--law", "sh", "--freqs", "1.5,14.6", "--duration",
                          "2", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    header = out.read_text().splitlines()[0].split(",")
    assert header[:6] == ["law", "frequency_hz", "rms_displacement_m", "rms_velocity_m_s",
                          "rms_acceleration_m_s2", "transmissibility"]
    direct = rd.simulate(["sh"], rd.SteppedSine([1.5, 14.6]), model=load_model_file(EXAMPLE)[0],
                         duration=2.0)
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    np.testing.assert_allclose([float(r[5]) for r in rows], direct.transmissibility[0],
                               rtol=1e-9)


def test_models_and_info_come_from_the_model(capsys):
    from raildamp.cli import main

    assert main(["models"]) == 0
    out = capsys.readouterr().out
    assert "quarter-lateral" in out and "y1_rate [m/s]" in out and "dampers: secondary" in out
    assert main(["info", "--model-file", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "carbody-bogie-wheelset" in out and out.count("dominant y3") == 3
    assert main(["sweep", "--model", "quater", "--freqs", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did you mean 'quarter-lateral'" in err[0]


def test_commands_that_simulate_take_a_model(capsys, tmp_path):
    from raildamp.cli import main
    from raildamp.models import register_model

    register_model(TwoInputs(), replace=True)
    assert main(["reproduce", "--model", "test-two-inputs", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "reproduce runs the paper's quarter-lateral model" in err[0]
    assert not (tmp_path / "r").exists()
    assert main(["tune", "--law", "sh", "--dask", "local", "--model-file", str(EXAMPLE),
                 "--out", str(tmp_path / "t")]) == 2
    assert "--model-file cannot be used with --dask" in capsys.readouterr().err
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "m"\nlaws = ["sh"]\n[simulation]\n'
                     'model = "quarter-lateal"\nduration = 1.0\n[vary]\ncmax = [40000.0]\n')
    assert main(["study", str(study), "--out", str(tmp_path / "s")]) == 2
    assert "did you mean 'quarter-lateral'" in capsys.readouterr().err


def test_built_in_and_user_laws_share_one_protocol_and_metadata_lives_on_the_law():
    from raildamp.control import Law, get_law
    from raildamp.control.base import law_by_id

    @numba.njit
    def law(d, vr, v_body, a_body, p):
        return p[0]

    for item in (get_law("new-sh-dv"), UserLaw("u", law)):
        assert isinstance(item, Law)
        assert item.pack(PARAMS)[:2].tolist() == [PARAMS.damper.cmin, PARAMS.damper.cmax]
    uses = [l.name for l in list_laws() if l.uses_acceleration]
    assert uses == ["sh-dv", "new-sh-dv", "add", "sh-add"]
    assert [l.name for l in list_laws() if l.split] == ["sh-dv", "new-sh-dv"]
    assert [l.name for l in list_laws() if l.region_schedules] == ["new-sh", "new-dv",
                                                                     "new-sh-dv"]
    assert all(law_by_id(l.law_id) is l for l in list_laws())


@pytest.mark.parametrize("engine", ["auto", "generic"])
def test_divergence_bounds_scale_with_the_input(engine):
    # the passive vehicle is linear: a 1e5 m input is the 5 mm one scaled, not a divergence
    freqs = [1.5, 6.6]
    small = rd.simulate(["passive"], rd.SteppedSine(freqs), duration=1.0, engine=engine)
    big = rd.simulate(["passive"], rd.SteppedSine(freqs, amplitude=1e5), duration=1.0,
                      engine=engine)
    assert np.all(big.status == K.STATUS_OK)
    np.testing.assert_allclose(big.transmissibility, small.transmissibility, rtol=1e-9)
    np.testing.assert_allclose(big.rms_displacement_m, small.rms_displacement_m * 2e7,
                               rtol=1e-9)
    assert K.divergence_bounds(0.005) == (K.DIVERGENCE_BOUND, K.ACCELERATION_BOUND)
