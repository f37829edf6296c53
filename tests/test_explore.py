"""raildamp explore without a browser: state and URL codec, slider ranges, engine calls,
superseded calls, figures, export (the command is run and compared), the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from raildamp.control import list_laws
from raildamp.errors import ConfigError, DivergenceError, ParameterError, UnknownNameError
from raildamp.explore import engine as eng
from raildamp.explore.export import parameter_toml, sweep_argv, sweep_command
from raildamp.explore.state import (MAX_LAWS, ExploreState, parameter_controls,
                                    selectable_laws, state_from_query)
from raildamp.models import get_model
from raildamp.parameters.sets import PARAMETER_UNITS
from raildamp.studies.selector import PAPER_SELECTOR_FREQUENCIES_HZ

#: A short, cheap setting (the engine's numbers do not depend on the page).
QUICK = dict(duration_s=2.0, count=6, fmin_hz=0.5, fmax_hz=15.0)


def _controls():
    return {c.key: c for c in parameter_controls()}


# -- sliders from the laws' declarations -------------------------------------------------------

def test_every_declared_law_parameter_has_a_slider_with_its_unit():
    controls = _controls()
    fields = {c.field for c in controls.values()}
    for law in list_laws():
        for name in law.parameters:
            assert name in fields, (law.name, name)
    for c in controls.values():
        assert c.unit == PARAMETER_UNITS[c.field]
        assert c.low <= c.default <= c.high, c.key
        assert c.step == pytest.approx((c.high - c.low) / 400)
    assert controls["csky"].laws == ("sh", "sh-dv", "new-sh", "new-sh-dv", "sh-gh")
    assert "cmax" in controls and "passive" not in controls["cmax"].laws


def test_slider_ranges_follow_the_one_rule():
    c = _controls()
    assert (c["csky"].low, c["csky"].high) == (0.0, 200000.0)           # may be zero
    assert (c["cmax"].low, c["cmax"].high) == (12500.0, 200000.0)       # default/4 ... 4·default
    assert (c["alpha_0"].low, c["alpha_0"].high) == (0.25, 32.0)        # over the schedule
    assert [c[f"alpha_{i}"].default for i in range(4)] == [1.0, 3.0, 6.0, 8.0]
    assert (c["hybrid_weight"].low, c["hybrid_weight"].high) == (0.0, 1.0)
    fc = PAPER_SELECTOR_FREQUENCIES_HZ["fc_hz"]
    assert c["fc_hz"].default == fc and c["fc_hz"].high == 4 * fc


def test_a_value_outside_a_sliders_range_is_refused_with_the_range():
    with pytest.raises(ParameterError, match=r"csky \[N·s/m\] must lie in \[0, 200000\], got 250000"):
        ExploreState(values={"csky": 250000.0})
    with pytest.raises(ParameterError, match="expected a finite number"):
        ExploreState(values={"csky": math.nan})


# -- the state and its URL ---------------------------------------------------------------------

def test_the_url_round_trips_every_field_exactly():
    state = ExploreState(laws=("gh", "new-sh"), values={"cgnd": 0.1 + 0.2, "alpha_2": 5.5},
                         damper="lag", damper_tau_s=0.015, sensors="typical",
                         estimator="kalman", noise_scale=2.5, sensor_seed=7, fmin_hz=0.3,
                         fmax_hz=18.0, count=33, log=True, amplitude_m=0.004, duration_s=50.0,
                         dt_s=5e-4, evaluation="sampled", controller_period_s=0.002,
                         history_frequency_hz=6.6)
    query = state.to_query()
    back = state_from_query("?" + query)
    assert back == state
    assert back.values["cgnd"] == 0.30000000000000004  # repr: no digit lost
    assert ExploreState().to_query() == ""
    assert state_from_query("") == ExploreState()


def test_the_parameter_set_carries_the_sliders_damper_and_sensors():
    state = ExploreState(values={"alpha_2": 5.0, "cmax": 40000.0}, damper="bingham",
                         inverse="clipped", damper_tau_s=0.01)
    p = state.parameters()
    assert p.control.alpha == (1.0, 3.0, 5.0, 8.0)
    assert p.damper.cmax == 40000.0
    assert p.control.fc_hz == PAPER_SELECTOR_FREQUENCIES_HZ["fc_hz"]
    assert p.damper_model.model == "bingham"
    assert dict(p.damper_model.options) == {"tau_s": 0.01, "inverse": "clipped"}


@pytest.mark.parametrize("query, error, text", [
    ("csk=1", UnknownNameError, "did you mean 'csky'"),
    ("law=sh,gh,dv,add,new-sh", ParameterError, "choose 1 to 4 laws, got 5"),
    ("law=sh,sh", ParameterError, "chosen twice"),
    ("law=skyhook", UnknownNameError, "unknown law 'skyhook'"),
    ("csky=abc", ConfigError, "csky must be a number, got 'abc'"),
    ("csky=1&csky=2", ConfigError, "given twice"),
    ("cmin=13000&cmax=12500", ParameterError, "cmin"),
    ("alpha_thresholds_m_s_1=0.005", ParameterError, "strictly increasing"),
    ("damper_tau_s=0.01", ParameterError, "applies to the lag and bingham"),
    ("noise_scale=2", ParameterError, "typical sensor chain"),
    ("controller_period_s=0.002", ParameterError, "needs evaluation 'sampled'"),
    ("evaluation=sampled&controller_period_s=0.0015", ParameterError, "whole multiple"),
    ("count=1", ParameterError, r"count must be a whole number in \[2, 400\]"),
    ("fmin_hz=5&fmax_hz=2", ParameterError, "must be below"),
    ("log=yes", ConfigError, "must be 0 or 1"),
])
def test_a_bad_link_is_refused_with_the_reason(query, error, text):
    with pytest.raises(error, match=text):
        state_from_query(query)


def test_passive_is_the_reference_not_a_choice():
    assert "passive" not in selectable_laws()
    with pytest.raises(UnknownNameError):
        ExploreState(laws=("passive",))
    assert MAX_LAWS == 4


# -- the page's controls -----------------------------------------------------------------------

def test_controls_round_trip_and_leave_out_what_does_not_apply():
    from raildamp.explore.app import controls_from_state, state_from_controls

    state = ExploreState(laws=("sh", "sh-gh"), values={"hybrid_weight": 0.25}, damper="lag",
                         damper_tau_s=0.03, evaluation="sampled", controller_period_s=0.002)
    assert state_from_controls(**controls_from_state(state)) == state
    # the ideal damper ignores a time constant the slider still shows; perfect sensors a noise
    kw = controls_from_state(ExploreState())
    assert kw["damper_tau_s"] == 0.02 and kw["noise_scale"] == 1.0
    assert state_from_controls(**kw) == ExploreState()
    kw["values"]["csky"] = None
    with pytest.raises(ParameterError, match="csky: enter a number"):
        state_from_controls(**kw)


def test_a_parameter_no_chosen_law_reads_is_disabled_and_says_why():
    from raildamp.explore.app import disabled_reasons

    why = disabled_reasons(laws=["sh", None, None, None], damper="ideal", sensors="perfect",
                           evaluation="stage")
    assert why["cgnd"] == "read by gh: none of them is chosen"
    assert "csky" not in why and "cmax" not in why and "secondary_damping" not in why
    assert "alpha_0" in why and "fc_hz" in why
    assert "no time constant" in why["damper_tau_s"] and "noise_scale" in why
    assert "controller_period_ms" in why
    why = disabled_reasons(laws=["gh"], damper="bouc-wen", sensors="typical",
                           evaluation="sampled")
    assert "cgnd" not in why and "inverse" not in why and "estimator" not in why
    assert "controller_period_ms" not in why and "damper_tau_s" in why


# -- the engine --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def answer():
    return eng.compute(ExploreState(**QUICK))


def test_compute_gives_every_view_and_the_table(answer):
    state = answer.state
    assert answer.laws == ("passive", *state.laws)
    np.testing.assert_allclose(answer.frequency_hz, np.linspace(0.5, 15.0, 6))
    h = answer.metric("sh", "transmissibility")
    assert h.shape == (6,) and np.all(np.isfinite(h)) and np.all(h > 0)
    row = {r["law"]: r for r in answer.table}["sh"]
    assert row["mean_transmissibility"] == pytest.approx(h.mean(), rel=1e-15)
    assert row["max_rms_stroke_m"] == answer.metric("sh", "rms_stroke_m").max()
    best = eng.best_laws(answer.table)
    assert best["mean_transmissibility"] == min(answer.table,
                                                key=lambda r: r["mean_transmissibility"])["law"]
    hist = answer.history["sh"]
    period = 1 / state.history_frequency_hz
    span = hist["time_s"][-1] - hist["time_s"][0]
    assert span == pytest.approx(min(eng.HISTORY_PERIODS * period, state.duration_s), rel=0.01)
    np.testing.assert_allclose(hist["force_n"], hist["c_n_s_m"] * hist["vr_m_s"])
    c = hist["c_n_s_m"]
    assert c.min() >= 3333.0 - 1e-9 and c.max() <= 50000.0 + 1e-9


def test_a_gain_moves_its_law_and_leaves_passive_alone(answer):
    moved = eng.compute(answer.state.replace(values={"csky": 20000.0}))
    assert np.array_equal(moved.metric("passive", "transmissibility"),
                          answer.metric("passive", "transmissibility"))
    diff = np.abs(moved.metric("sh", "transmissibility") - answer.metric("sh", "transmissibility"))
    assert diff.max() > 1e-3


def test_the_exported_command_reproduces_the_table(answer, tmp_path, capsys, monkeypatch):
    from raildamp.cli import main

    state = answer.state.replace(values={"csky": 42000.0, "alpha_1": 2.5})
    page = eng.compute(state)
    (tmp_path / "p.toml").write_text(parameter_toml(state), encoding="utf-8")
    argv = sweep_argv(state, params_path="p.toml", out_path="out.json")
    assert argv[:2] == ["raildamp", "sweep"]
    monkeypatch.chdir(tmp_path)
    assert main(argv[1:]) == 0
    rows = json.loads((tmp_path / "out.json").read_text())["rows"]
    columns = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    table = eng.law_table(columns, page.laws)
    for mine, theirs in zip(page.table, table):
        for key, *_ in eng.TABLE_METRICS:
            assert theirs[key] == pytest.approx(mine[key], rel=1e-9, abs=0), key
    assert "--params p.toml" in sweep_command(state, params_path="p.toml")


def test_the_crossover_button_recomputes_under_the_current_parameters():
    paper = eng.recompute_selector(ExploreState(), "fc_hz")
    assert paper == PAPER_SELECTOR_FREQUENCIES_HZ["fc_hz"]
    with pytest.raises(ParameterError, match="not a selector frequency set by a crossover"):
        eng.recompute_selector(ExploreState(), "fsa_hz")


def test_a_superseded_call_never_returns_its_result():
    calls = []

    def runner(state, *, progress):
        calls.append(state)
        engine.ticket("page")         # a newer change of the same page arrives meanwhile
        progress(1, 2)
        return "stale"

    engine = eng.Engine(runner=runner)
    first = engine.ticket("page")
    with pytest.raises(eng.Superseded):
        engine.compute("page", first, ExploreState())
    assert len(calls) == 1
    # a call whose ticket is old before it starts does not run at all
    old, new = engine.ticket("page"), engine.ticket("page")
    with pytest.raises(eng.Superseded):
        engine.compute("page", old, ExploreState())
    assert len(calls) == 1
    # another page's change does not supersede this page's call
    seen = []

    def fresh(state, *, progress):
        progress(1, 1)
        seen.append(engine.progress["a"])
        return "fresh"

    engine = eng.Engine(runner=fresh)
    mine = engine.ticket("a")
    engine.ticket("b")
    assert engine.compute("a", mine, ExploreState()) == "fresh"
    assert seen == [("sweep", 1, 1)] and engine.progress == {}  # none left once done
    del new


# -- figures -----------------------------------------------------------------------------------

def test_figures_carry_the_answers_numbers_and_the_pinned_curves(answer):
    from raildamp.explore import figures

    pinned = figures.pin(answer)
    fig = figures.transmissibility_figure(answer, pinned=pinned)
    current = [t for t in fig["data"] if t["meta"] != "pinned"]
    kept = [t for t in fig["data"] if t["meta"] == "pinned"]
    assert [t["meta"] for t in current] == list(answer.laws)
    assert len(kept) == len(answer.laws)
    np.testing.assert_array_equal(current[1]["y"], answer.metric("sh", "transmissibility"))
    np.testing.assert_array_equal(kept[1]["y"], answer.metric("sh", "transmissibility"))
    assert fig["layout"]["yaxis"]["type"] == "log"
    rms = figures.rms_figure(answer, pinned=pinned)
    assert len(rms["data"]) == 3 * 2 * len(answer.laws)
    assert {t["yaxis"] for t in rms["data"]} == {"y", "y2", "y3"}
    loop = figures.loop_figure(answer)
    np.testing.assert_array_equal(loop["data"][1]["x"], answer.history["sh"]["vr_m_s"])
    hist = figures.history_figure(answer)
    # four panels per law, the commanded force beside the delivered one, the track input
    assert len(hist["data"]) == 5 * len(answer.laws) + 1
    commanded = next(t for t in hist["data"] if t.get("meta") == "sh commanded")
    np.testing.assert_array_equal(commanded["y"], answer.history["sh"]["force_cmd_n"])
    json.dumps([fig, rms, loop, hist])  # plain JSON, as dcc.Graph sends it
    assert figures.law_colour("passive") != figures.law_colour("sh")


def test_the_table_shows_the_change_against_the_previous_setting(answer):
    from raildamp.explore.app import table_rows

    first = table_rows(answer, None)
    assert all(r["mean_transmissibility_change"] is None for r in first)
    before = [dict(r, mean_transmissibility=r["mean_transmissibility"] * 2) for r in answer.table]
    rows = table_rows(answer, before)
    assert rows[0]["mean_transmissibility_change"] == pytest.approx(-0.5)


# -- the app and the command -------------------------------------------------------------------

def test_the_app_serves_its_page_and_layout():
    from raildamp.explore.app import create_app

    app = create_app(warm_up=False)
    client = app.server.test_client()
    assert client.get("/").status_code == 200
    layout = client.get("/_dash-layout")
    assert layout.status_code == 200 and b'"law-table"' not in layout.data
    assert b'"key":"csky"' in layout.data.replace(b" ", b"")


def test_the_server_binds_the_loopback_only_and_reports_the_port():
    from raildamp.explore.server import HOST, make_server

    server = make_server(lambda environ, start: [], port=0)
    try:
        assert HOST == "127.0.0.1"
        assert server.port > 0 and server.url == f"http://127.0.0.1:{server.port}/"
        with pytest.raises(ConfigError, match="cannot listen on 127.0.0.1"):
            make_server(lambda environ, start: [], port=server.port)
    finally:
        server.close()


def test_without_the_extra_the_command_names_it_in_one_line(monkeypatch, capsys):
    import raildamp.explore as explore
    from raildamp.cli import main

    monkeypatch.setattr(explore, "missing_extra", lambda: "dash")
    assert main(["explore", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err == ("raildamp explore: error: raildamp explore needs the explore extra: "
                   "pip install 'raildamp[explore]'\n")


def test_the_command_refuses_a_bad_port(capsys):
    from raildamp.cli import main

    assert main(["explore", "--port", "70000"]) == 2
    assert "expected a port in [0, 65535]" in capsys.readouterr().err


# -- ride comfort and modes --------------------------------------------------------------------

RIDE = dict(QUICK, ride_duration_s=6.0, settle_s=1.0, speed_kmh=160.0, track_seed=3)


def test_the_exported_ride_command_reproduces_the_ride_view(tmp_path, monkeypatch):
    from raildamp.cli import main
    from raildamp.explore.export import ride_argv

    state = ExploreState(**RIDE, values={"csky": 30000.0})
    ride = eng.ride_comfort(state)
    assert ride["laws"] == ["passive", *state.laws]
    (tmp_path / "p.toml").write_text(parameter_toml(state), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    argv = ride_argv(state, params_path="p.toml", out_path="ride.json")
    assert argv[:2] == ["raildamp", "ride"] and "--seed" in argv
    assert main(argv[1:]) == 0
    rows = json.loads((tmp_path / "ride.json").read_text())["rows"]
    by_law = {r["law"]: r for r in rows}
    for key, _ in eng.RIDE_METRICS:
        for law, value in zip(ride["laws"], ride[key]):
            assert by_law[law][key] == pytest.approx(value, rel=1e-9, abs=0), (law, key)
    # the ride answers the track's settings: another seed, other numbers
    other = eng.ride_comfort(state.replace(track_seed=4))
    assert other["wd_rms_m_s2"][0] != ride["wd_rms_m_s2"][0]


def test_the_root_locus_spans_cmin_to_cmax_and_marks_passive():
    state = ExploreState(values={"cmax": 40000.0})
    modes = eng.linear_modes(state)
    c = modes["locus"]["c"]
    assert c[0] == 3333.0 and c[-1] == 40000.0 and len(modes["locus"]["real"]) == 2
    marks = {m["label"]: m for m in modes["marks"]}
    assert marks["passive"]["c"] == 20000.0
    # more damping, more damping ratio in both modes; the carbody mode near 1.5 Hz
    for i in range(2):
        assert marks["cmax"]["modes"][i]["damping_ratio"] > marks["cmin"]["modes"][i][
            "damping_ratio"]
    assert marks["passive"]["modes"][0]["frequency_hz"] == pytest.approx(1.5156, abs=1e-3)
    zeta, f = marks["passive"]["modes"][0]["damping_ratio"], marks["passive"]["modes"][0]
    assert f["real"] == pytest.approx(-zeta * f["imag"] / math.sqrt(1 - zeta ** 2), rel=1e-9)


def test_the_ride_and_modes_figures_carry_their_numbers():
    from raildamp.explore import figures

    ride = {"laws": ["passive", "sh"], "wd_rms_m_s2": [0.3, 0.2], "sperling_wz": [2.9, 2.7],
            "en12299_lateral": [2.0, 1.5]}
    fig = figures.ride_figure(ride)
    assert [t["y"] for t in fig["data"]] == [[0.3, 0.2], [2.9, 2.7], [2.0, 1.5]]
    modes = eng.linear_modes(ExploreState())
    fig = figures.modes_figure(modes)
    assert len(fig["data"]) == 2 + 3
    assert fig["data"][0]["x"] == modes["locus"]["real"][0]


# -- damper, sensors, evaluation and a model file: what the command must carry -------------------

def _run_exported(state, tmp_path, monkeypatch, *, model_file=None):
    from raildamp.cli import main

    (tmp_path / "p.toml").write_text(parameter_toml(state), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    argv = sweep_argv(state, params_path="p.toml", out_path="out.json", model_file=model_file)
    assert main(argv[1:]) == 0
    rows = json.loads((tmp_path / "out.json").read_text())["rows"]
    return argv, {k: np.array([r[k] for r in rows]) for k in rows[0]}


@pytest.mark.slow
def test_the_command_carries_the_damper_sensors_and_evaluation(tmp_path, monkeypatch):
    state = ExploreState(laws=("sh",), **QUICK, damper="lag", damper_tau_s=0.01,
                         sensors="typical", estimator="kalman", noise_scale=0.5,
                         sensor_seed=3, evaluation="sampled", controller_period_s=0.001)
    page = eng.compute(state)
    ideal = eng.compute(ExploreState(laws=("sh",), **QUICK))
    assert np.max(np.abs(page.metric("sh", "transmissibility")
                         - ideal.metric("sh", "transmissibility"))) > 1e-4
    argv, columns = _run_exported(state, tmp_path, monkeypatch)
    assert "--controller-period" in argv
    for mine, theirs in zip(page.table, eng.law_table(columns, page.laws)):
        for key, *_ in eng.TABLE_METRICS:
            assert theirs[key] == pytest.approx(mine[key], rel=1e-9, abs=0), key


@pytest.mark.slow
def test_a_model_file_joins_the_choice_and_its_command_names_the_file(tmp_path, monkeypatch):
    from pathlib import Path

    from raildamp.explore import figures
    from raildamp.explore.app import create_app
    from raildamp.explore.state import explorable_models

    path = str(Path(__file__).resolve().parents[1] / "examples" / "custom_model.py")
    app = create_app(warm_up=False, model_file=path, say=lambda text: None)
    assert app._raildamp["model_error"] is None
    assert "carbody-bogie-wheelset" in explorable_models()
    state = ExploreState(laws=("sh",), **QUICK, model="carbody-bogie-wheelset")
    page = eng.compute(state)
    hist = page.history["sh"]  # the model's reference output and its damper 0, by name
    assert page.reference_output == get_model(state.model).reference_outputs[0]
    assert {"time_s", "y_m", "c_n_s_m", "c_cmd_n_s_m", "force_n", "force_cmd_n", "stroke_m",
            "vr_m_s"} <= set(hist)
    np.testing.assert_allclose(hist["force_n"], hist["force_cmd_n"], rtol=1e-12, atol=1e-9)
    metas = [t.get("meta") for t in figures.history_figure(page)["data"]]
    assert metas.count("sh") == 4 and "sh commanded" in metas
    assert [t["meta"] for t in figures.loop_figure(page)["data"]] == ["passive", "sh"]
    assert page.stability == {} and figures.stability_figure(page.stability)["data"] == []
    argv, columns = _run_exported(state, tmp_path, monkeypatch, model_file=path)
    assert argv[argv.index("--model-file") + 1] == path
    for mine, theirs in zip(page.table, eng.law_table(columns, page.laws)):
        assert theirs["mean_transmissibility"] == pytest.approx(mine["mean_transmissibility"],
                                                                rel=1e-9, abs=0)


def test_a_model_file_that_fails_to_load_is_reported_and_the_app_runs(tmp_path):
    from raildamp.explore.app import create_app

    bad = tmp_path / "bad_model.py"
    bad.write_text("raise RuntimeError('no such vehicle')\n", encoding="utf-8")
    lines = []
    app = create_app(warm_up=False, model_file=str(bad), say=lines.append)
    error = app._raildamp["model_error"]
    assert error.startswith(f"the model file {bad} did not load") and "no such vehicle" in error
    assert lines == [f"raildamp explore: {error}"]
    client = app.server.test_client()
    layout = client.get("/_dash-layout")
    assert layout.status_code == 200 and b"no such vehicle" in layout.data


def test_a_refusal_shows_next_to_the_controls_it_names():
    from raildamp.explore.app import error_targets

    keys = [c.key for c in parameter_controls()] + ["fmin_hz", "fmax_hz", "amplitude_mm",
                                                    "controller_period_ms"]
    for query, named in [("csky=250000", ["csky"]),
                         ("cmin=13000&cmax=12500", ["cmin", "cmax"]),
                         ("alpha_thresholds_m_s_1=0.005", ["alpha_thresholds_m_s_0"]),
                         ("fmin_hz=5&fmax_hz=2", ["fmin_hz", "fmax_hz"]),
                         ("evaluation=sampled&controller_period_s=0.0015",
                          ["controller_period_ms"])]:
        with pytest.raises(ParameterError) as info:
            state_from_query(query)
        targets = error_targets(str(info.value), keys)
        assert set(named) <= set(targets), (query, str(info.value), targets)
    assert error_targets("alpha[2] [-] must lie in [0.25, 32], got 40", keys) == ["alpha_2"]
    assert error_targets("nothing named here", keys) == []


# -- tune from here ------------------------------------------------------------------------------

@pytest.mark.slow
def test_tune_from_here_streams_its_lines_and_its_best_set_is_what_it_says():
    from raildamp.explore.export import tune_argv
    from raildamp.explore.tune import TuneJob

    state = ExploreState(laws=("new-sh",), **QUICK)
    with pytest.raises(ParameterError, match="tune one of the chosen laws"):
        tune_argv(state, law="sh")
    job = TuneJob(state, law="new-sh", budget=16)
    try:
        assert job.wait(300) == 0
        lines = job.tail(50)
        assert any(l.startswith("tune new-sh on mean-transmissibility") for l in lines)
        best = [l for l in lines if l.startswith("objective_best")]
        assert len(best) == 1
        reported = float(best[0].split("=")[1].split()[0])
        values = job.tuned_values()
        assert values["alpha_1"] != 3.0
        tuned = eng.compute(state.replace(values=values))
        shown = {r["law"]: r for r in tuned.table}["new-sh"]["mean_transmissibility"]
        assert shown == pytest.approx(reported, rel=1e-5)   # printed to 6 digits
    finally:
        job.close()


@pytest.mark.slow
def test_a_tuning_can_be_stopped():
    from raildamp.explore.tune import TuneJob

    job = TuneJob(ExploreState(laws=("new-sh",), **QUICK), law="new-sh", budget=100000)
    try:
        job.stop()
        assert job.wait(120) not in (None, 0)
        assert job.stopped and not job.running
        with pytest.raises(ParameterError, match="not finished successfully"):
            job.tuned_values()
    finally:
        job.close()


@pytest.mark.slow
def test_full_lateral_sweeps_an_alignment_at_speed_and_marks_its_critical_speed(
        tmp_path, monkeypatch):
    from raildamp.explore import figures
    from raildamp.explore.app import band_for
    from raildamp.studies.stability import stability_sweep

    with pytest.raises(ParameterError, match="wavelengths give 0.463-55.56 Hz"):
        ExploreState(model="full-lateral")  # the paper's band starts at 0.1 Hz
    assert band_for("full-lateral", 200.0, 0.1, 20.0, 1.5, keep=None) == (0.463, None, None)
    assert band_for("quarter-lateral", 200.0, 0.1, 20.0, 1.5, keep=None) == (None,) * 3
    state = ExploreState(laws=("sh",), model="full-lateral", fmin_hz=0.8, fmax_hz=3.0,
                         count=3, duration_s=2.0, history_frequency_hz=1.5, speed_kmh=180.0)
    page = eng.compute(state)
    assert page.modes["speed_kmh"] == 180.0
    lin = get_model("full-lateral").linearise(state.parameters(), state.parameters().damper.cmin,
                                              speed_m_s=50.0)
    cmin = next(m for m in page.modes["marks"] if m["label"] == "cmin")["modes"]
    assert [m["frequency_hz"] for m in cmin] == [m.frequency_hz for m in lin.modes()]
    # damping ratio against speed, and the critical speed that raildamp stability reports
    passive = next(s for s in page.stability["settings"] if s["damping"] == "passive")
    ref = stability_sweep(get_model("full-lateral"), state.parameters(),
                          eng.STABILITY_SPEEDS_KMH, damping="passive")
    assert passive["critical_speed_kmh"] == ref.critical_speed_kmh
    assert 250.0 < ref.critical_speed_kmh < 400.0
    np.testing.assert_array_equal(passive["least_damping_ratio"], ref.least_damping_ratio)
    fig = figures.stability_figure(page.stability, speed_kmh=state.speed_kmh)
    mark = next(t for t in fig["data"] if t.get("meta") == "critical-passive")
    assert mark["x"] == [ref.critical_speed_kmh] and mark["y"] == [0.0]
    assert f"{ref.critical_speed_kmh:.1f} km/h" in fig["layout"]["title"]["text"]
    # the ideal damper delivers what is commanded; the exported command (an alignment at
    # --speed-kmh) reproduces the table
    hist = page.history["sh"]
    np.testing.assert_allclose(hist["force_n"], hist["force_cmd_n"], rtol=1e-12, atol=1e-9)
    argv, columns = _run_exported(state, tmp_path, monkeypatch)
    assert argv[argv.index("--speed-kmh") + 1] == "180.0"
    for mine, theirs in zip(page.table, eng.law_table(columns, page.laws)):
        for key, *_ in eng.TABLE_METRICS:
            assert theirs[key] == pytest.approx(mine[key], rel=1e-9, abs=0), key
    with pytest.raises(DivergenceError, match="linearly unstable at 450 km/h"):
        eng.compute(state.replace(speed_kmh=450.0, fmin_hz=1.25))


def test_a_lagging_damper_delivers_another_force_than_commanded():
    state = ExploreState(laws=("sh",), **QUICK, damper="lag", damper_tau_s=0.02)
    hist = eng.compute(state).history["sh"]
    np.testing.assert_allclose(hist["force_cmd_n"], hist["c_cmd_n_s_m"] * hist["vr_m_s"])
    np.testing.assert_allclose(hist["force_n"], hist["c_n_s_m"] * hist["vr_m_s"], rtol=1e-9,
                               atol=1e-6)
    # a first-order lag of τ = 0.02 s at 1.5 Hz trails by ωτ ≈ 0.19 rad, so the two forces
    # differ by about 19 % of the peak on a sine (more at the laws' switching instants)
    gap = np.max(np.abs(hist["force_n"] - hist["force_cmd_n"]))
    assert gap > 0.05 * np.max(np.abs(hist["force_n"]))
