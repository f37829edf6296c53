"""The simulation engine: closed forms, convergence, invariants, regression values."""

import importlib.util
import math
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

import raildamp as rd
from raildamp.errors import DivergenceError, ParameterError, StepSizeError
from raildamp.models import QuarterLateralModel
from raildamp.simulate import Controller

ALL = [l.name for l in rd.list_laws()]


@pytest.mark.parametrize("frequency_hz", [0.5, 1.5, 5.0, 14.6, 20.0])
def test_passive_steady_state_matches_closed_form(frequency_hz):
    # Linear 2-DOF: |Ÿ1/Ÿw| = |Y1/Yw| from (−ω²M + jωC + K) X = F. After 40 s the start-up
    # transient has decayed (ζ ≈ 0.1: e^(−ζω·40 s) < 1e-10); the 20 s window holds whole periods.
    r = rd.simulate("passive", rd.SteppedSine([frequency_hz]), duration=60.0, settle=40.0)
    exact = abs(QuarterLateralModel().frequency_response(frequency_hz))
    assert r.transmissibility[0, 0] == pytest.approx(exact, rel=1e-4)
    # RMS displacement of the carbody in steady state: |Y1/Yw|·A/√2
    assert r.rms_displacement_m[0, 0] == pytest.approx(exact * 0.005 / math.sqrt(2), rel=1e-3)


@pytest.mark.parametrize("frequency_hz", [1.5, 5.0])
def test_rk4_converges_with_order_four(frequency_hz):
    # sup-norm error of y1, y2 over a common 4 ms time grid (a final-state error alone can
    # cancel by chance), against a 62.5 µs reference
    def run(dt):
        every = int(round(4e-3 / dt))
        r = rd.simulate("passive", rd.SteppedSine([frequency_hz]), duration=1.0, dt=dt,
                        history_every=every)
        return np.stack([r.history_signal("y1_m")[0, 0], r.history_signal("y2_m")[0, 0]], axis=1)

    ref = run(6.25e-5)
    dts = [4e-3, 2e-3, 1e-3, 5e-4]
    errors = [np.max(np.abs(run(dt) - ref)) / np.max(np.abs(ref)) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert 3.7 < slope < 4.3, (slope, errors)


def test_batch_equals_one_by_one(paper_params):
    freqs = [0.7, 1.5, 6.6, 14.6, 19.0]
    batch = rd.simulate(ALL, rd.SteppedSine(freqs), params=paper_params, duration=5.0)
    for i, law in enumerate(ALL):
        for j, f in enumerate(freqs):
            one = rd.simulate(law, rd.SteppedSine([f]), params=paper_params, duration=5.0)
            np.testing.assert_array_equal(one.raw[0, 0], batch.raw[i, j])
            np.testing.assert_array_equal(one.final_state[0, 0], batch.final_state[i, j])


def test_parameter_variants_in_one_batch_equal_separate_runs():
    variants = [rd.ParameterSet().replace(carbody_mass=m, cmax=cmax)
                for m in (0.7 * 9308, 9308, 1.3 * 9308) for cmax in (3e4, 5e4)]
    batch = rd.simulate([Controller("new-sh", p) for p in variants], rd.SteppedSine([1.5, 14.6]),
                        duration=5.0)
    for i, p in enumerate(variants):
        one = rd.simulate("new-sh", rd.SteppedSine([1.5, 14.6]), params=p, duration=5.0)
        np.testing.assert_array_equal(one.raw[0], batch.raw[i])


def _load_example(name):
    path = Path(__file__).parents[1] / "examples" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache locates functions by module name
    spec.loader.exec_module(module)
    return module


@numba.njit
def _copied_skyhook(d, vr, v_body, a_body, p):
    # Eq. 4 written out by a user: p = [cmin, cmax, csky]
    c = p[2] * v_body / vr
    c = c if c > p[0] else p[0]
    c = c if c < p[1] else p[1]
    return c if (v_body * vr >= 0.0 and vr != 0.0) else p[0]


def test_user_law_equals_the_builtin_law_it_copies():
    freqs = [0.5, 1.5, 6.6, 14.6]
    user = rd.UserLaw("my-sh", _copied_skyhook, parameters=(5.0e4,))
    mine = rd.simulate(user, rd.SteppedSine(freqs), duration=5.0)
    builtin = rd.simulate("sh", rd.SteppedSine(freqs), duration=5.0)
    np.testing.assert_allclose(mine.raw, builtin.raw, rtol=1e-12, atol=0)
    assert mine.laws == ("my-sh",)


def test_an_undecorated_user_law_is_refused_up_front():
    def plain(d, vr, v_body, a_body, p):
        return p[0]

    import numba

    if numba.config.DISABLE_JIT:
        pytest.skip("without the JIT every function is accepted")
    with pytest.raises(ParameterError, match=r"UserLaw 'mine': the law must be a "
                       r"@numba\.njit function .*got the plain Python function 'plain'"):
        rd.UserLaw("mine", plain)
    with pytest.raises(ParameterError, match="must be a @numba.njit function"):
        rd.UserLaw("mine", 3.0)
    assert rd.UserLaw("ok", numba.njit(plain)).name == "ok"


def test_user_law_example_runs_and_is_clipped():
    example = _load_example("user_law")
    r = rd.simulate(example.SOFT_SKYHOOK, rd.SteppedSine([1.5, 14.6]), duration=3.0,
                    history_every=1)
    c = r.history_signal("c_n_s_m")
    assert c.min() >= 3333.0 and c.max() <= 5e4
    assert np.all(r.energy_j > 0)


def test_dv_peak_near_6_6_hz_is_physical_and_survives_halved_dt():
    # docs/readings.md, Known sensitivities: DV has a subharmonic peak at 6.55–6.6 Hz (H 0.089
    # between 0.062 at 6.4 Hz and 0.056 at 6.8 Hz); it stays at dt/2, so it is not numerical.
    freqs = [6.3, 6.6, 6.9]
    h = {dt: rd.simulate("dv", rd.SteppedSine(freqs), duration=100.0, dt=dt).transmissibility[0]
         for dt in (1e-3, 5e-4)}
    for dt, curve in h.items():
        assert curve[1] > 1.3 * max(curve[0], curve[2]), (dt, curve)
    assert h[5e-4][1] == pytest.approx(h[1e-3][1], rel=0.05)
    passive = rd.simulate("passive", rd.SteppedSine(freqs), duration=100.0).transmissibility[0]
    assert passive[1] < passive[0]  # no such peak in the linear system


# regression values from an independent simulation of the same model and readings (fc = fcn
# = 1.74 Hz, α2 = 2 there, 3 here); raildamp must match them within 1 % (new SH 3 %)
REGRESSION = {  # law: (H(6.6 Hz), H(14.6 Hz), RMS ẏ1 @ 14.6 Hz [m/s], RMS ÿ1 @ 14.6 Hz)
    "passive": (0.0960, 0.220, 0.0713, 6.54),
    "sh": (0.0712, 0.595, 0.1929, 17.70),
    "dv": (0.0894, 0.268, 0.0814, 7.98),
    "new-sh": (0.0698, 0.398, 0.1286, 11.83),
    "new-dv": (0.0589, 0.202, 0.0552, 6.00),
    "sh-dv": (0.0673, 0.371, 0.1151, 11.04),
    "new-sh-dv": (0.0617, 0.206, 0.0568, 6.11),
}


def test_paper_laws_reproduce_the_independent_check_simulation(paper_params):
    r = rd.simulate(list(REGRESSION), rd.SteppedSine([6.6, 14.6]), params=paper_params,
                    duration=100.0)
    for i, (law, (h66, h146, v146, a146)) in enumerate(REGRESSION.items()):
        rel = 0.03 if law == "new-sh" else 0.01  # new SH: our α2 differs
        assert r.transmissibility[i, 1] == pytest.approx(h146, rel=rel), law
        assert r.rms_velocity_m_s[i, 1] == pytest.approx(v146, rel=rel), law
        assert r.rms_acceleration_m_s2[i, 1] == pytest.approx(a146, rel=rel), law
        assert r.transmissibility[i, 0] == pytest.approx(h66, rel=0.05 if law != "new-sh-dv" else 0.02), law


def test_chunked_run_equals_whole_run(paper_params):
    exc = rd.SteppedSine([1.5, 14.6])
    laws = ["sh", "new-sh-dv", "add"]
    whole = rd.simulate(laws, exc, params=paper_params, duration=20.0)
    first = rd.simulate(laws, exc, params=paper_params, duration=10.0)
    second = rd.simulate(laws, exc, params=paper_params, duration=10.0, continue_from=first)
    np.testing.assert_allclose(second.final_state, whole.final_state, rtol=1e-9, atol=1e-15)
    from raildamp.simulate import _kernel as K
    for col in (K.OUT_SUM_Y1_SQ, K.OUT_SUM_A1_SQ, K.OUT_ENERGY, K.OUT_N_SAMPLES):
        np.testing.assert_allclose(first.raw[..., col] + second.raw[..., col],
                                   whole.raw[..., col], rtol=1e-9)


def test_energy_is_dissipated_and_coefficients_stay_in_range(paper_params):
    r = rd.simulate(ALL, rd.SteppedSine([0.8, 1.5, 14.6]), params=paper_params, duration=4.0,
                    history_every=1)
    assert np.all(r.energy_j > 0)
    c = r.history_signal("c_n_s_m")
    semi = [i for i, l in enumerate(r.laws) if l != "passive"]
    assert c[semi].min() >= 3333.0 and c[semi].max() <= 5e4
    t = r.history_signal("time_s")[0, 0]
    np.testing.assert_allclose(t, 1e-3 * np.arange(1, t.size + 1), rtol=1e-12)
    # energy integrated by RK4 equals the trapezoidal integral of c·vr² from the histories
    vr = r.history_signal("v1_m_s") - r.history_signal("v2_m_s")
    power = c * vr**2
    approx = np.trapezoid(power, dx=1e-3, axis=-1) + 0.5e-3 * power[..., 0]
    # the trapezoid rule is only a cross-check (2 %) where c is continuous in time
    smooth = [i for i, l in enumerate(r.laws) if l not in ("add", "sh-add")]
    np.testing.assert_allclose(approx[smooth], r.energy_j[smooth], rtol=2e-2)


def test_sampled_evaluation_holds_the_coefficient(paper_params):
    r = rd.simulate("sh", rd.SteppedSine([1.5]), params=paper_params, duration=1.0,
                    evaluation="sampled", controller_period=5e-3, history_every=1)
    c = r.history_signal("c_n_s_m")[0, 0]
    # held over each 5-step period: the coefficient of sample k (after step k + 1) changes
    # only when step k + 1 starts a new period, i.e. at k = 5, 10, ...
    changes = np.flatnonzero(np.diff(c)) + 1
    assert changes.size > 10 and np.all(changes % 5 == 0)


def test_settle_and_window():
    whole = rd.simulate("passive", rd.SteppedSine([0.1]), duration=100.0)
    steady = rd.simulate("passive", rd.SteppedSine([0.1]), duration=100.0, settle=80.0)
    # docs/readings.md: the start-up transient lifts H at 0.1 Hz to ~1.5 over the whole window
    assert 1.4 < whole.transmissibility[0, 0] < 1.65
    assert steady.transmissibility[0, 0] == pytest.approx(1.004, abs=0.01)
    assert steady.raw[0, 0, 14] == 20000  # samples after 80 s


def test_chirp_input_follows_its_formula():
    r = rd.simulate("passive", rd.Chirp(0.5, 5.0, amplitude=0.002), duration=10.0,
                    history_every=10)
    h = r.history_of("passive")
    t = h["time_s"]
    phase = 2 * np.pi * (0.5 * t + 0.5 * (4.5 / 10.0) * t**2)
    np.testing.assert_allclose(h["yw_m"], 0.002 * np.sin(phase), atol=1e-12)


def test_sampled_input_matches_the_sine():
    f, a = 1.5, 0.005
    sine = rd.simulate("sh", rd.SteppedSine([f], amplitude=a), duration=5.0)
    samp = rd.simulate("sh", rd.SampledInput([lambda t: a * np.sin(2 * np.pi * f * t)],
                                             max_frequency_hz=f), duration=5.0)
    np.testing.assert_allclose(samp.final_state, sine.final_state, rtol=1e-9, atol=1e-14)
    # the input acceleration comes from a second difference: H agrees to O(dt²)
    assert samp.transmissibility[0, 0] == pytest.approx(sine.transmissibility[0, 0], rel=1e-5)


def test_step_too_large_for_the_fastest_mode_is_refused():
    with pytest.raises(StepSizeError, match="fastest mode"):
        rd.simulate("sh", rd.SteppedSine([1.0]), duration=10.0, dt=0.05)
    with pytest.raises(StepSizeError, match="steps per period"):
        rd.simulate("sh", rd.SteppedSine([20.0]), duration=1.0, dt=0.01)


class _Unstable(rd.models.VehicleModel):
    """One mass on a negative spring (λ = ±10 rad/s): its motion grows as e^{10 t}, a true
    divergence (a huge input on the linear quarter vehicle is not one: the divergence
    bounds scale with the input)."""

    name = "test-unstable"
    coordinates = (rd.models.Signal("x", "m"),)
    inputs = (rd.models.TrackInput("w"),)
    dampers = (rd.models.DamperSite("d"),)
    output_signals = (rd.models.Signal("x_m", "m"), rd.models.Signal("v_m_s", "m/s"),
                      rd.models.Signal("a_m_s2", "m/s²"))
    reference_outputs = ("x_m", "v_m_s", "a_m_s2")

    @staticmethod
    @numba.njit
    def accelerations(q, qd, u, ud, force, p, qdd):
        qdd[0] = (p[1] * q[0] + p[1] * u[0]) / p[0]  # R = 0: no damper force acts

    @staticmethod
    @numba.njit
    def outputs(q, qd, qdd, u, ud, force, p, out):
        out[0], out[1], out[2] = q[0], qd[0], qdd[0]

    def pack(self, params):
        return np.array([1000.0, 1e5])

    def damper_geometry(self, params):
        return np.array([[0.0]]), np.array([[1.0]])

    def linear_parts(self, params):
        return rd.models.LinearModel(np.array([[1000.0]]), np.zeros((1, 1)),
                                     np.array([[-1e5]]), np.array([[1e5]]), np.zeros((1, 1)),
                                     ("x",))


def test_divergence_names_the_scenario_and_time():
    exc = rd.SteppedSine([0.5, 14.6])
    with pytest.raises(DivergenceError, match=r"'passive' \(frequency_hz=0.5\).*at t = "):
        rd.simulate("passive", exc, duration=5.0, model=_Unstable())
    kept = rd.simulate("passive", exc, duration=5.0, model=_Unstable(), on_divergence="keep")
    assert kept.status.tolist() == [[1, 1]] and np.isnan(kept.rms_displacement_m).all()
    # at 1e6 m (the bound at a 5 mm input) after growing as e^{10 t} from ~1e-3 m
    from raildamp.simulate import _kernel as K

    t_fail = kept.raw[0, 0, K.OUT_FAIL_STEP] * 1e-3
    assert 1.8 < t_fail < 2.4


@pytest.mark.parametrize("kwargs, message", [
    (dict(duration=0.0), "duration must be positive"),
    (dict(duration=-5), "duration must be positive"),
    (dict(dt=0.0), "dt must be positive"),
    (dict(duration="long"), "duration must be a number"),
    (dict(evaluation="continuous"), "unknown evaluation mode"),
    (dict(evaluation="sampled", controller_period=1.5e-3), "whole multiple of dt"),
    (dict(controller_period=2e-3), "'sampled' only"),
    (dict(settle=10.0, duration=10.0), "settle"),
    (dict(duration=1.0005), "whole number of steps"),
])
def test_bad_simulation_settings_are_refused(kwargs, message):
    kw = dict(duration=1.0)
    kw.update(kwargs)
    with pytest.raises(ParameterError, match=message):
        rd.simulate("sh", rd.SteppedSine([1.0]), **kw)


def test_bad_excitation_is_refused():
    for bad in ([0.0], [-1.0], [], [float("nan")]):
        with pytest.raises(ParameterError):
            rd.SteppedSine(bad)
    with pytest.raises(ParameterError, match="amplitude"):
        rd.SteppedSine([1.0], amplitude=0)


def test_result_records_and_provenance(tmp_path, paper_params):
    r = rd.simulate(["sh", "dv"], rd.SteppedSine([1.0, 2.0]), params=paper_params, duration=1.0)
    rows = r.records()
    assert [(row["law"], row["frequency_hz"]) for row in rows] == [
        ("sh", 1.0), ("sh", 2.0), ("dv", 1.0), ("dv", 2.0)]
    assert r.provenance["raildamp"] == rd.__version__ and r.settings["dt_s"] == 1e-3
    r.save(tmp_path / "r.json")
    r.save(tmp_path / "r.csv")
    assert (tmp_path / "r.csv").read_text().splitlines()[0].startswith(
        "law,frequency_hz,rms_displacement_m,rms_velocity_m_s,rms_acceleration_m_s2,transmissibility")
