"""The one selector-frequency policy (fc, fcn): cache, given values, the same value from every
command, the source reported; and histories read by signal name.

The policy is in ``raildamp.studies.selector`` and ``docs/conventions.md``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from raildamp.cli import main
from raildamp.errors import ParameterError, SimulationError, UnknownNameError
from raildamp.excitation import SteppedSine
from raildamp.parameters import ParameterSet
from raildamp.simulate import simulate
from raildamp.simulate._kernel import HISTORY_SIGNALS
from raildamp.studies import objectives as O
from raildamp.studies import selector as S
from raildamp.studies.grid_study import run_study, study_from_dict
from raildamp.studies.reproduce import DEFAULT_VARIANTS, StudySettings, run_reproduction
from raildamp.studies.ride import run_ride
from raildamp.studies.sweep import run_sweep
from raildamp.studies.tune import TuneConfig, build_search_space, resolve_default, run_tune

#: another vehicle than the paper's: its crossovers are computed, not cached
HEAVY = ParameterSet().replace(carbody_mass=12000.0)
#: the cached values agree with a fresh computation to the last bit or two
CACHE_RTOL = 1e-9


def _resolved(laws, params):
    return S.resolve_selector_frequencies(laws, params)


@pytest.mark.slow
def test_cached_paper_values_equal_the_computed_ones():
    computed = S.compute_selector_crossovers(ParameterSet(), ["sh-dv", "new-sh-dv"])
    for key in ("fc_hz", "fcn_hz"):
        assert computed[key] == pytest.approx(S.PAPER_SELECTOR_FREQUENCIES_HZ[key],
                                              rel=CACHE_RTOL)
    # the figures the README and docs/reproduction.md quote (the paper's 200-point grid)
    assert round(computed["fc_hz"], 4) == 1.7659 and round(computed["fcn_hz"], 4) == 1.7339
    # the crossing lies between the 1.7 and 1.8 Hz grid points, above the carbody mode
    assert 1.7 < computed["fcn_hz"] < computed["fc_hz"] < 1.8
    assert S.carbody_resonance_hz(ParameterSet()) == pytest.approx(1.5215, abs=1e-4)


def test_the_protocol_is_the_papers():
    p = S.SELECTOR_PROTOCOL
    f = p.frequency_hz()
    assert f.size == 200 and f[0] == 0.1 and f[-1] == 20.0
    np.testing.assert_allclose(np.diff(f), 0.1, rtol=1e-12)
    assert (p.duration, p.dt, p.amplitude, p.evaluation) == (100.0, 1e-3, 0.005, "stage")


def test_paper_set_is_cached_and_other_fields_do_not_break_it():
    params, rec = _resolved(["sh-dv", "passive", "new-sh-dv"], ParameterSet())
    assert params.control.fc_hz == S.PAPER_SELECTOR_FREQUENCIES_HZ["fc_hz"]
    assert params.control.fcn_hz == S.PAPER_SELECTOR_FREQUENCIES_HZ["fcn_hz"]
    assert list(rec) == ["fc_hz", "fcn_hz"]
    fc = rec["fc_hz"]
    assert (fc.source, fc.laws, fc.components) == ("cached", ("sh-dv",), ("sh", "dv"))
    assert fc.protocol == S.SELECTOR_PROTOCOL.to_dict()
    assert fc.above_hz == pytest.approx(S.carbody_resonance_hz(ParameterSet()), rel=1e-15)
    # a law without a selector leaves nothing to record or set
    params, rec = _resolved(["passive", "sh"], ParameterSet())
    assert rec == {} and params.control.fc_hz is None
    # the source string is not a parameter; another csky is
    assert S.is_paper_parameter_set(ParameterSet().replace(source="my file", fc_hz=2.0))
    assert not S.is_paper_parameter_set(ParameterSet().replace(csky=4e4))


def test_given_values_pass_through():
    given = ParameterSet().replace(fc_hz=2.0, fcn_hz=1.25)
    params, rec = _resolved(["sh-dv", "new-sh-dv"], given)
    assert params == given
    for key, value in (("fc_hz", 2.0), ("fcn_hz", 1.25)):
        assert (rec[key].value_hz, rec[key].source) == (value, "given")
        assert rec[key].above_hz is None and rec[key].protocol is None
    assert rec["fc_hz"].describe() == "fc = 2.0000 Hz (given)"
    # one given, one cached; the sweep runs with exactly these
    sweep = run_sweep(["sh-dv", "new-sh-dv"], [2.0], duration=1.0,
                      params=ParameterSet().replace(fc_hz=2.0))
    assert [p["control"]["fc_hz"] for p in sweep.result.parameters] == [2.0, 2.0]
    assert sweep.result.parameters[1]["control"]["fcn_hz"] == \
        S.PAPER_SELECTOR_FREQUENCIES_HZ["fcn_hz"]
    assert {k: r.source for k, r in sweep.selectors.items()} == \
        {"fc_hz": "given", "fcn_hz": "cached"}
    # fsa (mixed SH-ADD) always has a value: reported as given
    _, rec = _resolved(["sh-add"], ParameterSet())
    assert (rec["fsa_hz"].value_hz, rec["fsa_hz"].source) == (2.0, "given")


def test_record_round_trips_through_json():
    _, rec = _resolved(["new-sh-dv"], ParameterSet())
    d = json.loads(json.dumps(S.selector_records_dict(rec)))
    assert S.SelectorFrequency.from_dict(d["fcn_hz"]) == rec["fcn_hz"]
    assert S.SelectorFrequency.from_dict({**d["fcn_hz"], "group": 3}) == rec["fcn_hz"]
    line = rec["fcn_hz"].describe()
    assert line.startswith("fcn = 1.7339 Hz (cached: first crossing of new-sh and new-dv")
    assert "200 frequencies 0.1-20 Hz, 100 s" in line


@pytest.mark.slow
def test_same_law_gets_the_same_fc_from_every_command(tmp_path):
    """sweep, ride, tune (two objectives), study and reproduce, with their own grids and
    settings, all run sh-dv and new-sh-dv with the crossovers of the one protocol."""
    S._computed.clear()
    expected = S.compute_selector_crossovers(HEAVY, ["sh-dv", "new-sh-dv"])
    assert 1.3 < expected["fcn_hz"] < expected["fc_hz"] < 1.7  # a heavier carbody: lower
    got = {}

    sweep = run_sweep(["sh-dv", "new-sh-dv"], [0.5, 3.0, 9.0], params=HEAVY, duration=3.0,
                      dt=5e-4, evaluation="sampled")
    got["sweep"] = sweep.params.control
    assert {r.source for r in sweep.selectors.values()} == {"crossover"}
    assert sweep.selectors["fc_hz"].protocol == S.SELECTOR_PROTOCOL.to_dict()  # dt 1 ms
    assert sweep.selectors["fc_hz"].model == "quarter-lateral"

    ride = run_ride(["sh-dv", "new-sh-dv"], [120.0], params=HEAVY, duration=8.0, settle=2.0,
                    seed=1)
    got["ride"] = ride.params.control
    assert ride.selector_frequencies["fcn_hz"].source == "crossover"

    for name, objective in (
            ("tune frequency", O.make_objective("mean-transmissibility",
                                                frequency_hz=np.linspace(0.5, 20, 40))),
            ("tune comfort", O.make_objective("comfort", tracks=1))):
        for law in ("sh-dv", "new-sh-dv"):
            cfg = TuneConfig(build_search_space(law, HEAVY), objective, budget=4, popsize=4,
                             simulation=O.simulation_settings(duration=3.0))
            default, records = resolve_default(cfg)
            got.setdefault(name, {})[law] = default.control
            sel = "fc_hz" if law == "sh-dv" else "fcn_hz"
            assert records[sel]["source"] == "crossover"

    study = run_study(study_from_dict({
        "study": {"laws": ["sh-dv", "new-sh-dv"]}, "frequencies": {"freqs": [2.0, 6.0]},
        "simulation": {"duration": 2.0},
        "parameters": {"vehicle": {"carbody_mass": 12000.0}}}))
    got["study"] = {row["law"]: row["selector_hz"] for row in study.rows}

    repro = run_reproduction(HEAVY, StudySettings(
        mode="custom", frequency_hz=(0.3, 1.5, 2.0, 6.2, 6.6, 7.0, 14.6), duration=3.0,
        variants=(DEFAULT_VARIANTS[0], DEFAULT_VARIANTS[2]), history_window_s=0.2))
    for run in (repro.main, *repro.variants):
        got[f"reproduce {run.name}"] = run.params.control

    fc, fcn = expected["fc_hz"], expected["fcn_hz"]
    for path, value in got.items():
        if path == "study":
            assert (value["sh-dv"], value["new-sh-dv"]) == (fc, fcn), path
        elif path.startswith("tune"):
            assert (value["sh-dv"].fc_hz, value["new-sh-dv"].fcn_hz) == (fc, fcn), path
        else:
            assert (value.fc_hz, value.fcn_hz) == (fc, fcn), path
    # what the old per-command grids gave instead (tune's 40-point grid: about 12 % higher)
    coarse = run_sweep(["sh", "dv"], np.linspace(0.5, 20, 40), params=HEAVY, duration=100.0)
    from raildamp.metrics import crossover_frequency

    h = coarse.result.transmissibility
    old = crossover_frequency(np.linspace(0.5, 20, 40), h[0], h[1],
                              above_hz=S.carbody_resonance_hz(HEAVY))
    assert abs(old - fc) > 0.05


@pytest.mark.slow
def test_a_computed_crossover_is_kept_for_the_process():
    S._computed.clear()
    light = ParameterSet().replace(carbody_mass=8000.0)
    _, first = _resolved(["sh-dv"], light)
    assert first["fc_hz"].source == "crossover" and len(S._computed) == 1
    # the same parameters (fc of another law given, another source text): no new sweep
    _, again = _resolved(["sh-dv"], light.replace(fcn_hz=3.0, source="elsewhere"))
    assert again["fc_hz"] == first["fc_hz"] and len(S._computed) == 1
    # the value does not depend on the command's settings, and recomputing gives it again
    assert S.compute_selector_crossovers(light, ["sh-dv"])["fc_hz"] == first["fc_hz"].value_hz


def test_the_step_is_halved_for_a_stiff_model_and_a_hopeless_one_asks_for_the_value():
    assert S.protocol_dt(ParameterSet()) == 1e-3 == S.protocol_dt(HEAVY)
    # bogie mode sqrt(2e10/1981) = 3177 rad/s: RK4 needs dt <= 0.79 ms
    assert S.protocol_dt(ParameterSet().replace(primary_stiffness=2e10)) == 5e-4
    stiff = ParameterSet().replace(primary_stiffness=1e14)  # |λ|·dt > 2.5 even at 1 ms/64
    assert S.protocol_dt(stiff) == pytest.approx(1e-3 / 64, rel=1e-15)
    with pytest.raises(ParameterError, match=r"cannot compute fc_hz .*give it explicitly"):
        S.resolve_selector_frequencies(["sh-dv"], stiff)
    # given, it is not needed
    params, rec = S.resolve_selector_frequencies(["sh-dv"], stiff.replace(fc_hz=1.8))
    assert rec["fc_hz"].source == "given"


def test_tune_with_an_untuned_unset_selector_runs_with_the_default_one(tmp_path):
    # fcn is neither given nor tuned: every evaluation uses the policy's fcn
    space = build_search_space("new-sh-dv", ParameterSet(), vary=["csky", "alpha"])
    cfg = TuneConfig(space, O.make_objective("mean-transmissibility", frequency_hz=[1.6, 6.6]),
                     budget=4, popsize=4, simulation=O.simulation_settings(duration=1.0))
    r = run_tune(cfg, tmp_path, plot=False)
    fcn = S.PAPER_SELECTOR_FREQUENCIES_HZ["fcn_hz"]
    assert r.best_params.control.fcn_hz == fcn and r.default_params.control.fcn_hz == fcn
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["selector_frequencies"]["fcn_hz"]["source"] == "cached"
    assert summary["selector_frequencies"]["fcn_hz"]["value_hz"] == fcn


def test_every_command_reports_fc_and_fcn_on_stderr(tmp_path, capsys):
    fc_line = "fc = 1.7659 Hz (cached: first crossing of sh and dv transmissibility"
    assert main(["sweep", "--law", "sh-dv", "--freqs", "2", "--duration", "1"]) == 0
    assert fc_line in capsys.readouterr().err
    out = tmp_path / "ride.json"
    assert main(["ride", "--law", "sh-dv,new-sh-dv", "--duration", "6", "--settle", "1",
                 "--seed", "1", "--fcn", "1.9", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert fc_line in err and "fcn = 1.9000 Hz (given)" in err
    sel = json.loads(out.read_text())["selector_frequencies"]
    assert (sel["fc_hz"]["source"], sel["fcn_hz"]["source"]) == ("cached", "given")
    assert main(["tune", "--law", "sh-dv", "--objective", "max-transmissibility", "--freqs",
                 "1.6,6.6", "--duration", "1", "--budget", "5", "--optimizer", "de",
                 "--popsize", "5", "--out", str(tmp_path / "tune"), "--no-plot"]) == 0
    assert "default " + fc_line in capsys.readouterr().err
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "t"\nlaws = ["new-sh-dv"]\n[frequencies]\n'
                     'freqs = [1.0, 5.0]\n[simulation]\nduration = 1.0\n'
                     '[vary]\ncmax = [40000.0, 50000.0]\n', "utf-8")
    assert main(["study", str(study), "--out", str(tmp_path / "study"), "--no-plot"]) == 0
    err = capsys.readouterr().err
    assert "group 0: fcn = " in err and "(crossover)" in err
    assert "group 1: fcn = 1.7339 Hz (cached)" in err
    doc = json.loads((tmp_path / "study" / "study.json").read_text())
    assert [s["source"] for s in doc["selector_frequencies"]] == ["crossover", "cached"]


# -- histories by signal name ------------------------------------------------------------
def test_history_signal_by_name():
    r = simulate(["passive", "sh"], SteppedSine([1.5, 6.6]), duration=0.5, history_every=5)
    for j, name in enumerate(HISTORY_SIGNALS):
        sig = r.history_signal(name)
        assert sig.shape == r.history.shape[:3]
        np.testing.assert_array_equal(sig, r.history[..., j])
        np.testing.assert_array_equal(sig[1, 0], r.history_of("sh", 0)[name])
    t = r.history_signal("time_s")[0, 0]
    np.testing.assert_allclose(t, 5e-3 * np.arange(1, t.size + 1), rtol=1e-12)
    assert r.history_signal("yw_m")[0, 0, -1] == pytest.approx(
        0.005 * np.sin(2 * np.pi * 1.5 * t[-1]), rel=1e-9)
    with pytest.raises(ValueError):  # a read-only view
        r.history_signal("y1_m")[0, 0, 0] = 1.0
    with pytest.raises(UnknownNameError, match="a1_m_s2"):
        r.history_signal("a1")
    with pytest.raises(SimulationError, match="history_every"):
        simulate("passive", SteppedSine([1.5]), duration=0.1).history_signal("y1_m")
