"""``raildamp robustness``: the chains, the numbers, the CSV, the report, the command."""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest

from raildamp.cli import main
from raildamp.studies.robustness import (DAMPERS, REDUCTION_CLAIM_IDS, RESULT_COLUMNS,
                                         ROBUSTNESS_LAWS, SENSORS, Chain, DamperChoice,
                                         RobustnessSettings, advantage_pct, band_mean,
                                         quick_settings, run_robustness, standard_chains)

FREQS = (1.5, 6.6, 14.6)
#: Short runs: the numbers are not the paper's, the plumbing is the same.
SHORT = dict(frequency_hz=FREQS, duration=4.0, ride_duration=12.0, ride_settle=2.0)
CHAINS = {c.name: c for c in standard_chains()}


def _settings(*names, **kw) -> RobustnessSettings:
    chains = tuple(CHAINS[n] if isinstance(n, str) else n for n in names)
    return RobustnessSettings(chains=chains, **{"mode": "custom", **SHORT, **kw})


def _lag(tau_s: float) -> Chain:
    return Chain(DamperChoice(f"lag-{tau_s * 1e3:g}ms", f"lag {tau_s * 1e3:g} ms", "lag",
                              (("tau_s", tau_s),), tau_s=tau_s), SENSORS[0])


@pytest.fixture(scope="module")
def study():
    """The ideal chain, two lags (one too fast for dt = 1 ms: pending), perfect sensors."""
    return run_robustness(_settings("ideal/perfect", "lag-5ms/perfect", "lag-20ms/perfect",
                                    _lag(1e-4)))


# -- the chain grid --------------------------------------------------------------------------
def test_the_standard_grid_is_every_damper_with_every_sensor_chain_plus_the_noise_axis():
    chains = standard_chains()
    assert [d.name for d in DAMPERS] == ["ideal", "lag-5ms", "lag-10ms", "lag-20ms",
                                         "lag-30ms", "bouc-wen-clipped", "bouc-wen-continuous"]
    assert [s.name for s in SENSORS] == ["perfect", "typical-integrate", "typical-kalman"]
    assert len(chains) == 7 * 3 + 2 * 3  # + noise 0, 3, 10 × typical for each estimator
    names = [c.name for c in chains]
    assert len(set(names)) == len(names)
    assert "ideal/typical-kalman-x10" in names and "ideal/typical-integrate-x0" in names
    assert [d.tau_s for d in DAMPERS[:5]] == [0.0, 0.005, 0.01, 0.02, 0.03]
    assert ROBUSTNESS_LAWS == ("passive", "sh", "dv", "sh-dv", "new-sh", "new-dv",
                               "new-sh-dv", "sh-gh")


def test_a_subset_of_the_grid_and_an_unknown_name():
    from raildamp.errors import UnknownNameError

    sub = standard_chains(["ideal", "lag-10ms"], ["perfect"])
    assert [c.name for c in sub] == ["ideal/perfect", "lag-10ms/perfect"]
    with pytest.raises(UnknownNameError, match="lag-7ms"):
        standard_chains(["lag-7ms"])
    with pytest.raises(UnknownNameError, match="good"):
        standard_chains(None, ["good"])


def test_settings_refuse_a_grid_without_the_claims_frequency():
    from raildamp.errors import ParameterError

    with pytest.raises(ParameterError, match="14.6 Hz"):
        _settings("ideal/perfect", frequency_hz=(1.5, 6.6))
    with pytest.raises(ParameterError, match="passive"):
        _settings("ideal/perfect", laws=("sh", "dv", "sh-dv", "new-sh", "new-dv", "new-sh-dv"))


def test_band_mean_and_advantage_closed_forms():
    f = np.array([1.0, 1.5, 3.0, 7.0])  # not uniform
    assert band_mean(f, 2.0 * f + 1.0) == pytest.approx(2.0 * 4.0 + 1.0, rel=1e-15)
    assert band_mean(f, np.ones(4)) == pytest.approx(1.0, rel=1e-15)
    assert advantage_pct(0.75, 1.0) == pytest.approx(25.0)
    assert advantage_pct(1.2, 1.0) == pytest.approx(-20.0)


# -- the numbers -----------------------------------------------------------------------------
def test_the_ideal_chain_reproduces_the_sweep_exactly(study):
    from raildamp.studies.sweep import run_sweep

    ideal = study.chain("ideal/perfect")
    ref = run_sweep(ROBUSTNESS_LAWS, FREQS, duration=4.0).result
    got = ideal.sweep.result
    for metric in ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
                   "transmissibility"):
        assert np.array_equal(getattr(got, metric), getattr(ref, metric)), metric
    assert ideal.sweep.params.control.fc_hz == study.params.control.fc_hz


def test_the_ideal_chain_rows_are_the_sweep_commands_csv(study, tmp_path):
    out = tmp_path / "sweep.csv"
    assert main(["sweep", "--law", ",".join(ROBUSTNESS_LAWS), "--freqs", "1.5,6.6,14.6",
                 "--duration", "4", "--out", str(out)]) == 0
    sweep = {(r["law"], float(r["frequency_hz"])): r
             for r in csv.DictReader(io.StringIO(out.read_text()))}
    rows = list(csv.DictReader(io.StringIO(study.to_csv_text())))
    ideal = [r for r in rows if r["chain"] == "ideal/perfect" and r["case"] == "sine"]
    assert len(ideal) == len(sweep) == len(ROBUSTNESS_LAWS) * len(FREQS)
    for r in ideal:
        ref = sweep[(r["law"], float(r["frequency_hz"]))]
        for col in ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
                    "transmissibility"):
            assert r[col] == ref[col], (r["law"], r["frequency_hz"], col)


@pytest.mark.slow
def test_a_small_lag_approaches_the_ideal_damper():
    """c(t) follows the command with an error of order τ·ċ: the gap to the ideal damper
    shrinks with τ (0.5 ms is the fastest lag dt = 1 ms integrates). Near the bogie mode the
    switching laws (DV, the mixed laws) are the most sensitive: 6.5 % at 0.5 ms, 26 % at
    5 ms for the worst law; at 1.5 Hz every law is within 1 % at 0.5 ms."""
    settings = _settings("ideal/perfect", _lag(5e-4), _lag(5e-3), frequency_hz=(1.5, 14.6),
                         duration=10.0)
    s = run_robustness(settings)
    ideal = s.chain("ideal/perfect").sweep.result.rms_acceleration_m_s2
    gaps = []
    for name in ("lag-0.5ms/perfect", "lag-5ms/perfect"):
        lag = s.chain(name).sweep.result.rms_acceleration_m_s2
        gaps.append(np.abs(lag / ideal - 1.0))
    assert np.max(gaps[0][:, 0]) < 0.01, gaps[0]  # 1.5 Hz
    assert np.max(gaps[0]) < 0.1, gaps[0]
    assert np.max(gaps[0]) < np.max(gaps[1]) / 3.0
    assert np.mean(gaps[0]) < np.mean(gaps[1]) / 3.0


def test_passive_is_the_same_through_a_lag(study):
    """The passive law commands a constant cs: once the lag has settled (a few τ) it is the
    ideal damper, so the 14.6 Hz response barely moves."""
    a = study.chain("ideal/perfect").sweep.result
    b = study.chain("lag-5ms/perfect").sweep.result
    i = a.index("passive")
    assert np.allclose(b.rms_acceleration_m_s2[i], a.rms_acceleration_m_s2[i], rtol=5e-3)
    assert study.chain("lag-5ms/perfect").advantage("wd_rms_m_s2")["passive"] == 0.0


def test_claims_are_the_seven_reductions_read_from_each_chains_curves(study):
    from raildamp.studies.claims import Curves

    for name in ("ideal/perfect", "lag-20ms/perfect"):
        cr = study.chain(name)
        assert tuple(c.id for c in cr.claims) == REDUCTION_CLAIM_IDS
        curves = Curves.from_result(cr.sweep.result, cr.sweep.params)
        v = curves.at("rms_velocity_m_s", "new-sh", 14.6) / curves.at("rms_velocity_m_s", "sh",
                                                                      14.6)
        assert cr.claim("3a").ours == pytest.approx(100.0 * (v - 1.0), rel=1e-12)
        assert cr.claim("3a").holds == (v < 1.0)


def test_a_chain_this_build_cannot_run_is_pending_with_the_reason(study):
    cr = study.chain("lag-0.1ms/perfect")
    assert cr.status == "pending" and cr.sweep is None and cr.claims == ()
    assert "cannot run at dt = 0.001 s" in cr.reason
    rows = [r for r in study.rows() if r["chain"] == cr.name]
    assert len(rows) == len(ROBUSTNESS_LAWS) * (len(FREQS) + 2)
    assert all(r["status"] == "pending" and r["transmissibility"] is None for r in rows)


def test_unavailable_sensors_are_pending_not_an_error(monkeypatch):
    from raildamp.errors import UnknownNameError
    from raildamp.studies import robustness as R

    def missing(self, seed):
        raise UnknownNameError("unknown sensor chain 'typical' (known: perfect)")

    monkeypatch.setattr(R.SensorChoice, "spec", missing)
    s = run_robustness(_settings("ideal/typical-kalman"))
    cr = s.chain("ideal/typical-kalman")
    assert cr.status == "pending" and "not available in this build" in cr.reason


def test_the_realistic_chain_falls_back_along_the_preference_list(study):
    real, skipped = study.realistic()
    assert real.name == "lag-20ms/perfect"
    assert skipped == ["bouc-wen-continuous/typical-kalman: not in this run",
                       "lag-20ms/typical-kalman: not in this run"]
    ranking = study.best_law(real)
    wd = real.ride_metric("wd_rms_m_s2")
    assert [l for l, _ in ranking] == sorted(wd, key=wd.get)


def test_thirty_seconds_keep_the_ideal_chains_reductions_within_0_6_points():
    """The full study's 30 s per frequency against the paper's 100 s (docs/robustness.md)."""
    from raildamp.studies.claims import Curves, evaluate_claims
    from raildamp.studies.robustness import full_settings
    from raildamp.studies.robustness_result import _REDUCTION_CLAIMS
    from raildamp.studies.sweep import run_sweep

    assert full_settings().duration == 30.0
    ours = []
    for duration in (30.0, 100.0):
        s = run_sweep(ROBUSTNESS_LAWS, [14.6], duration=duration)
        ours.append([c.ours for c in evaluate_claims(Curves.from_result(s.result, s.params),
                                                     _REDUCTION_CLAIMS)])
    gaps = np.abs(np.subtract(*ours))
    assert np.all(gaps < 0.6), gaps
    assert np.all(np.array(ours) < 0)


# -- results.csv -----------------------------------------------------------------------------
def test_results_csv_columns_and_row_counts(study):
    text = study.to_csv_text()
    rows = list(csv.DictReader(io.StringIO(text)))
    assert tuple(next(csv.reader(io.StringIO(text)))) == RESULT_COLUMNS
    per_chain = len(ROBUSTNESS_LAWS) * (len(FREQS) + 2)
    assert len(rows) == len(study.chains) * per_chain
    for cr in study.chains:
        mine = [r for r in rows if r["chain"] == cr.name]
        assert len(mine) == per_chain
        assert {r["case"] for r in mine} == {"sine", "grid-mean", "track"}
    ok = [r for r in rows if r["status"] == "ok"]
    for r in ok:
        if r["case"] == "sine":
            assert r["frequency_hz"] and r["speed_kmh"] == "" and r["wd_rms_m_s2"] == ""
        elif r["case"] == "track":
            assert r["speed_kmh"] == "250" and r["frequency_hz"] == "" and r["wd_rms_m_s2"]
            assert r["rms_velocity_m_s"] == "" and r["transmissibility"] == ""
        if r["law"] == "passive":
            assert float(r["advantage_pct"]) == 0.0
    lag = [r for r in ok if r["chain"] == "lag-20ms/perfect"][0]
    assert (lag["damper"], lag["tau_s"], lag["sensors"], lag["estimator"]) == \
        ("lag", "0.02", "perfect", "")
    ideal_mean = [r for r in ok if r["chain"] == "ideal/perfect" and r["case"] == "grid-mean"
                  and r["law"] == "sh"][0]
    res = study.chain("ideal/perfect").sweep.result
    h = res.transmissibility[res.index("sh")]
    expect = (0.5 * (h[0] + h[1]) * 5.1 + 0.5 * (h[1] + h[2]) * 8.0) / 13.1
    assert float(ideal_mean["transmissibility"]) == pytest.approx(expect, rel=1e-9)


# -- the report ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def report(study, tmp_path_factory):
    from raildamp.studies.robustness_report import write_robustness_report

    out = tmp_path_factory.mktemp("robustness")
    write_robustness_report(study, out, formats=("png",))
    return out


def test_report_files_manifest_and_summary(study, report):
    from raildamp.studies.robustness_report import summary_markdown

    manifest = json.loads((report / "manifest.json").read_text())
    assert manifest["status"] == "complete" and manifest["command"] == "robustness"
    assert set(manifest["files"]) == {"figures/advantage_vs_tau.png", "results.csv",
                                      "claims.json", "provenance.json", "report.md",
                                      "report.html"}
    md = (report / "report.md").read_text("utf-8")
    table = summary_markdown(study)
    assert table in md
    assert len(table.strip().splitlines()) == 2 + 1 + len(study.chains)  # head, paper, chains
    ideal = study.chain("ideal/perfect")
    cell = f"{ideal.claim('3a').ours:+.1f} % ✓".replace("-", "−")
    assert f"| ideal/perfect | ok | {cell} |" in table
    assert "| lag-0.1ms/perfect | pending | pending |" in table
    assert "best law is" in md and "lag-20ms/perfect" in md
    # the best-law table's changes carry the claims' sign: 100·(law/passive − 1)
    real, _ = study.realistic()
    from raildamp.plotting.paper_figures import law_label

    for law, v in study.best_law(real, "wd_rms_m_s2"):
        change = 100 * (v / real.ride_metric("wd_rms_m_s2")["passive"] - 1)
        assert f"| {law_label(law)} | {v:.4f} | {change:+.1f} %".replace("-", "−") in md, law
    html = (report / "report.html").read_text("utf-8")
    assert '<table id="summary">' in html and "data:image/png;base64," in html
    assert "src=\"figures/" not in html  # self-contained
    claims = json.loads((report / "claims.json").read_text())
    assert [c["id"] for c in claims] == list(REDUCTION_CLAIM_IDS)
    first = claims[0]["chains"][0]
    assert first["chain"] == "ideal/perfect" and first["change_vs_ideal_pp"] == 0.0


def test_report_figures_have_no_overlapping_text(study):
    from figure_checks import text_problems

    from raildamp.studies.robustness_report import _make_figures

    figs = dict(_make_figures(study))
    assert set(figs) == {"tau"}  # no sensor chain in this study
    for fig in figs.values():
        assert text_problems(fig) == []
    ax = figs["tau"].axes[0]
    new_sh = [l for l in ax.get_lines() if l.get_label() == "new SH"][0]
    assert list(new_sh.get_xdata()) == [0.0, 5.0, 20.0]
    wd = [study.chain(n).advantage("wd_rms_m_s2")["new-sh"]
          for n in ("ideal/perfect", "lag-5ms/perfect", "lag-20ms/perfect")]
    assert np.allclose(new_sh.get_ydata(), wd)


def test_sensor_quality_figure_has_no_overlapping_text():
    from figure_checks import text_problems

    from raildamp.plotting.robustness import advantage_figure

    laws = [l for l in ROBUSTNESS_LAWS if l != "passive"]
    panels = [{"title": f"track at 250 km/h: W_d r.m.s., {e}", "ylabel": "advantage [%]",
               "series": {l: np.linspace(-10, 50, 4) for l in laws}}
              for e in ("integrate", "kalman")] * 2
    for ncols, ps in ((2, panels), (1, panels[:2])):
        fig, _ = advantage_figure(np.arange(4.0), ps, xlabel="sensor noise [× typical]",
                                  ncols=ncols, xticklabels=["0", "1", "3", "10"], title="t")
        assert text_problems(fig) == []


# -- the command -----------------------------------------------------------------------------
@pytest.mark.slow
def test_the_command_writes_the_report(tmp_path, capsys, monkeypatch):
    from raildamp.studies import robustness as R

    monkeypatch.setattr(R, "QUICK_CHAINS", ("ideal/perfect", "lag-10ms/perfect"))
    monkeypatch.setattr(R, "quick_settings", lambda chains=None: _settings(
        *(chains or R.QUICK_CHAINS), mode="quick"))
    out = tmp_path / "rob"
    assert main(["robustness", "--quick", "--out", str(out), "--seed", "7"]) == 0
    stdout = capsys.readouterr().out
    assert "2 of 2 chains ran" in stdout and "survives 2/2" in stdout
    assert "best under realistic conditions" not in stdout  # neither preferred chain ran
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["settings"]["seed"] == 7 and prov["track"]["seed"] == 7
    assert json.loads((out / "manifest.json").read_text())["status"] == "complete"


def test_quick_settings_fit_the_figures():
    s = quick_settings()
    names = [c.name for c in s.chains]
    assert len(names) == 9 and "ideal/perfect" in names
    assert sum(n.endswith("/perfect") and (n.startswith("ideal") or n.startswith("lag"))
               for n in names) >= 2
    assert sum(n.startswith("ideal/typical-kalman") for n in names) >= 2
    assert any(math.isclose(f, 14.6) for f in s.frequency_hz)
