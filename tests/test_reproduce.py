"""`raildamp reproduce`: the study, the claims, the report files and the CLI.

Fast by design: the quick mode (58 frequencies × 20 s) once per module, tiny custom grids
otherwise, and 100 s runs only at the claims' frequencies.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from raildamp.cli import build_parser, main
from raildamp.cli._common import resolve_parameters
from raildamp.parameters import ParameterSet, save_parameters
from raildamp.simulate import simulate
from raildamp.excitation import SteppedSine
from raildamp.studies.claims import CLAIMS, Curves, evaluate_claims
from raildamp.studies.report import FIGURES, claims_markdown, write_report
from raildamp.studies.reproduce import (DEFAULT_VARIANTS, StudySettings, paper_grid_hz,
                                        quick_grid_hz, run_reproduction)

#: 25 frequencies: enough for the crossovers (sweep grid used) and every claim's points.
TINY_GRID = (0.3, 0.6, 0.9, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2, 2.5, 3.0, 4.0,
             5.0, 6.2, 6.6, 7.0, 10.0, 14.0, 14.6, 16.0, 20.0)
CLAIM_IDS = [c.id for c in CLAIMS]


def tiny_settings(**changes) -> StudySettings:
    kw = dict(mode="custom", frequency_hz=TINY_GRID, duration=10.0,
              variants=(DEFAULT_VARIANTS[0], DEFAULT_VARIANTS[3]), history_window_s=0.2)
    kw.update(changes)
    return StudySettings(**kw)


@pytest.fixture(scope="module")
def quick_out(tmp_path_factory):
    """One `raildamp reproduce --quick` run through the CLI."""
    out = tmp_path_factory.mktemp("quick") / "reproduction"
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def quick_claims(quick_out):
    return {c["id"]: c for c in json.loads((quick_out / "claims.json").read_text("utf-8"))}


# -- grids ----------------------------------------------------------------------------------
def test_paper_grid_has_the_claims_frequencies_exactly():
    f = paper_grid_hz()
    assert f.size == 200 and f[0] == 0.1 and f[-1] == 20.0
    for point in (1.5, 6.6, 14.6):
        assert point in f  # exact grid points, not interpolated
    assert np.allclose(np.diff(f), 0.1)
    q = quick_grid_hz()
    assert 14.6 in q and 6.6 in q and 1.5 in q and q.size < 70


# -- the CLI run and its files ----------------------------------------------------------------
def test_quick_run_writes_every_output(quick_out, capsys):
    names = {str(p.relative_to(quick_out)) for p in quick_out.rglob("*") if p.is_file()}
    for name in ("report.html", "report.md", "claims.json", "sensitivity.json", "results.csv",
                 "provenance.json", "sweeps/main.csv", "sweeps/sampled.csv"):
        assert name in names
    for _, stem, _ in FIGURES:
        assert f"figures/{stem}.png" in names and f"figures/{stem}.svg" in names
    assert not [n for n in names if n.endswith(".tmp") or "/." in n or n.startswith(".")]
    assert (quick_out / "figures" / "fig8_transmissibility_mixed.png").read_bytes()[:8] == \
        b"\x89PNG\r\n\x1a\n"
    assert (quick_out / "figures" / "fig3_transmissibility_sh.svg").read_text("utf-8") \
        .lstrip().startswith("<?xml")


def test_claims_json_schema(quick_out):
    claims = json.loads((quick_out / "claims.json").read_text("utf-8"))
    assert isinstance(claims, list) and [c["id"] for c in claims] == CLAIM_IDS
    for c in claims:
        assert list(c)[:6] == ["id", "statement", "paper", "ours", "unit", "holds"]
        assert isinstance(c["statement"], str) and c["statement"]
        assert isinstance(c["paper"], (int, float, str))
        assert isinstance(c["ours"], float) and math.isfinite(c["ours"])
        assert isinstance(c["unit"], str) and isinstance(c["holds"], bool)
        if isinstance(c["paper"], (int, float)):
            assert c["difference"] == pytest.approx(c["ours"] - c["paper"])


def test_claim_1_natural_frequencies(quick_claims):
    assert quick_claims["1a"]["ours"] == pytest.approx(1.565, abs=5e-4)
    assert quick_claims["1b"]["ours"] == pytest.approx(14.16, abs=5e-3)
    assert quick_claims["1a"]["holds"] and quick_claims["1b"]["holds"]


def test_directions_on_the_coarse_grid(quick_claims):
    # claims 2, 4 and 5 (directions) and the signs of 3, 5 and 6 (docs/reproduction.md)
    for cid in ("2a", "2b", "4a", "4b", "4d", "4e", "5a", "3a", "3b", "5c", "5d", "6a",
                "6b", "6c"):
        assert quick_claims[cid]["holds"], quick_claims[cid]
    for cid in ("3a", "3b", "5c", "5d", "6b", "6c", "6d"):
        assert quick_claims[cid]["ours"] < 0  # a reduction, as the paper's
    # a finding, not a wish: DV's 6.6 Hz anomaly stays below passive in H (docs/readings.md)
    assert quick_claims["4c"]["ours"] < 1 and not quick_claims["4c"]["holds"]


def test_report_files_content(quick_out):
    text = (quick_out / "report.html").read_text("utf-8")
    assert '<table id="claims">' in text and '<table id="sensitivity">' in text
    assert text.count('src="data:image/png;base64,') == len(FIGURES)
    # offline: no external resource; the only external address is the paper's DOI, a link
    doi = '<a href="https://doi.org/10.3390/app142411680">doi:10.3390/app142411680</a>'
    assert doi in text
    assert "http://" not in text.replace("http://www.w3.org", "")
    assert "https://" not in text.replace(doi, "")
    # the listed files are links, relative to the report's folder
    assert '<a href="claims.json"><code>claims.json</code></a>' in text
    assert '<a href="figures/fig8_transmissibility_mixed.png">' in text
    # nothing cited that a reader does not have
    for absent in ("spec §", "peers §", "domain.md", "vehicle.md"):
        assert absent not in text
    # the start-up transient explained beside Figs. 3, 6 and 8, with this run's numbers
    assert text.count("The left edge is a start-up transient, not a resonance.") == 3
    for fig in ("fig3", "fig6", "fig8"):
        after = text.split(f'<figure id="{fig}">', 1)[1].split("<h3>", 1)[0]
        assert "start-up transient" in after and "over the second half of each run" in after
    # the 14.6 Hz magnitudes beside the damping figure
    after = text.split('<figure id="damping">', 1)[1].split("<h2", 1)[0]
    assert "How large these numbers are, and why." in after and "ζ = 0.0094 at cmin" in after
    assert "RMS stroke" in after
    # sign-only matches are shown distinctly
    assert 'class="holds-sign"' in text and "yes (sign only)" in text
    md = (quick_out / "report.md").read_text("utf-8")
    assert "| id | claim | paper | ours | difference | holds | numbers used |" in md
    assert "Quick look" in md
    for _, stem, _ in FIGURES:
        assert f"figures/{stem}.png" in md
    prov = json.loads((quick_out / "provenance.json").read_text("utf-8"))
    for key in ("raildamp", "platform", "parameters", "resolved_parameters", "settings",
                "runs", "report"):
        assert key in prov
    assert prov["settings"]["mode"] == "quick" and prov["settings"]["duration"] == 20.0
    assert prov["runs"]["main"]["evaluation"] == "stage"
    assert prov["runs"]["dt-half"]["dt_s"] == pytest.approx(5e-4)
    assert 1.5 < prov["resolved_parameters"]["control"]["fc_hz"] < 2.2
    assert prov["report"]["timings_s"]["figures"] > 0
    header = (quick_out / "results.csv").read_text("utf-8").splitlines()[0]
    assert header == "figure,panel,series,law,x_name,x_unit,x,y_name,y_unit,y"
    figures_in_csv = {line.split(",", 1)[0] for line in
                      (quick_out / "results.csv").read_text("utf-8").splitlines()[1:]}
    assert figures_in_csv == {fid for fid, _, _ in FIGURES}


def test_claims_table_in_the_report_matches_claims_markdown(quick_out):
    md = (quick_out / "report.md").read_text("utf-8")
    claims = json.loads((quick_out / "claims.json").read_text("utf-8"))
    table = [line for line in md.splitlines() if line.startswith("| ")]
    rows = {line.split(" | ")[0][2:]: line for line in table}
    for c in claims:
        assert c["id"] in rows
        verdict = "yes (sign only)" if c["sign_only"] else "yes" if c["holds"] else "no"
        assert f"| {verdict} |" in rows[c["id"]]
        assert c["sign_only"] == (c["holds"] and c["unit"] == "%" and c["difference"] is not None
                                  and abs(c["difference"]) > 10)
    # the quick run's sign-only claims: new SH vs SH and the paper's −7.37 %
    assert {c["id"] for c in claims if c["sign_only"]} == {"3a", "3b", "6d"}


# -- the study API ----------------------------------------------------------------------------
def test_params_change_the_results(tmp_path):
    stiffer = ParameterSet().replace(secondary_stiffness=1.2e6)
    path = tmp_path / "stiff.toml"
    save_parameters(stiffer, path)
    args = build_parser().parse_args(["reproduce", "--params", str(path), "--out",
                                      str(tmp_path / "out")])
    params = resolve_parameters(args)
    assert params.vehicle.secondary_stiffness == 1.2e6
    settings = tiny_settings(variants=())
    base = run_reproduction(settings=settings)
    other = run_reproduction(params, settings)
    a = {c.id: c for c in base.claims}
    b = {c.id: c for c in other.claims}
    assert b["1a"].ours == pytest.approx(math.sqrt(1.2e6 / 9308) / (2 * math.pi))
    assert not b["1a"].holds and a["1a"].holds
    assert not np.allclose(base.main.curves.transmissibility["passive"],
                           other.main.curves.transmissibility["passive"])
    assert other.provenance["parameters"]["vehicle"]["secondary_stiffness"] == 1.2e6


def test_variants_rerun_the_study():
    repro = run_reproduction(settings=tiny_settings())
    names = [v.name for v in repro.variants]
    assert names == ["sampled", "eq2-literal"]
    sampled, literal = repro.variants
    assert sampled.settings["evaluation"] == "sampled"
    assert not np.allclose(sampled.curves.rms_velocity_m_s["sh-dv"],
                           repro.main.curves.rms_velocity_m_s["sh-dv"])
    # the literal Eq. 2 re-reads the same runs: every percentage is unchanged
    assert literal.settings["reuses_main_runs"]
    for a, b in zip(repro.claims, literal.claims):
        if a.unit == "%" and not isinstance(a.paper, str):
            assert b.ours == pytest.approx(a.ours, rel=1e-12)
    assert literal.curves.transmissibility_unit == "s⁻²"
    # damping history: last window of the 14.6 Hz run, SH and new SH
    h = repro.history["new-sh"]
    assert h["time_s"][-1] == pytest.approx(10.0)
    assert np.all(h["c_n_s_m"] >= repro.params.damper.cmin - 1e-9)
    assert np.all(h["c_n_s_m"] <= repro.params.damper.cmax + 1e-9)


def test_percentages_at_14_6_hz_with_the_paper_protocol():
    """100 s runs at the claims' frequencies, fc/fcn as the full grid finds them: the values
    of docs/reproduction.md, "Checks behind the explanations", within a point."""
    params = ParameterSet().replace(fc_hz=1.766, fcn_hz=1.734)
    laws = ("passive", "sh", "dv", "sh-dv", "new-sh", "new-dv", "new-sh-dv")
    res = simulate(laws, SteppedSine([6.2, 6.6, 7.0, 14.6]), params=params, duration=100.0)
    curves = Curves.from_result(res, params)
    chosen = tuple(c for c in CLAIMS if c.id in ("2b", "3a", "3b", "4c", "4e", "5a", "5c",
                                                   "5d", "6b", "6c", "6d"))
    got = {c.id: c for c in evaluate_claims(curves, chosen)}
    assert got["3a"].ours == pytest.approx(-33.4, abs=1.0)  # paper −51.86: not reproduced
    assert got["3b"].ours == pytest.approx(-33.2, abs=1.0)
    assert got["5c"].ours == pytest.approx(-32.2, abs=1.0)
    assert got["5d"].ours == pytest.approx(-24.8, abs=1.0)
    assert got["6b"].ours == pytest.approx(-50.7, abs=1.0)
    assert got["6c"].ours == pytest.approx(-44.6, abs=1.0)
    assert got["6d"].ours == pytest.approx(got["6c"].ours, rel=1e-9)  # docs/readings.md
    assert got["2b"].ours == pytest.approx(0.595 / 0.220, rel=0.02)
    assert got["5a"].holds and got["4e"].holds
    assert all(got[k].differs for k in ("3a", "3b", "6d"))


# -- atomic writes and errors -----------------------------------------------------------------
def test_failed_write_leaves_no_temporary_file(tmp_path, monkeypatch):
    repro = run_reproduction(settings=tiny_settings(variants=()))
    out = tmp_path / "r"
    real_replace = os.replace

    def failing_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        write_report(repro, out, formats=("png",))
    monkeypatch.setattr(os, "replace", real_replace)
    assert [p.name for p in out.rglob("*") if p.is_file()] == []  # nothing half-written


def test_rewriting_an_output_replaces_it(tmp_path):
    from raildamp.studies.report_write import _write_bytes

    target = tmp_path / "sub" / "a.bin"
    _write_bytes(target, b"first")
    _write_bytes(target, b"second")
    assert target.read_bytes() == b"second"
    assert [p.name for p in target.parent.iterdir()] == ["a.bin"]
    assert target.stat().st_mode & 0o044  # readable by others, as usual


def test_out_must_be_a_folder(tmp_path, capsys):
    target = tmp_path / "file.txt"
    target.write_text("x")
    assert main(["reproduce", "--quick", "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a folder" in err[0]


def test_claims_markdown_is_one_row_per_claim():
    repro = run_reproduction(settings=tiny_settings(variants=()))
    md = claims_markdown(repro.claims)
    lines = md.strip().splitlines()
    assert len(lines) == 2 + len(CLAIMS)
    assert "−" in md  # the paper's minus sign for reductions


def test_claim_evidence_is_read_above_the_start_up_transient(quick_claims):
    # quick runs (20 s) lift H(0.1 Hz) to about 2.5-2.7: the transient, not a resonance
    numbers = quick_claims["2a"]["numbers"]
    assert "carbody resonance peak (searched over 0.76–4.7 Hz" in numbers
    assert "SH 2.407 at 1.4 Hz" in numbers and "at 0.1 Hz" not in numbers
    for cid in ("4b", "6a"):
        assert "below 0.76 Hz left out (the start-up transient dominates H there)" in \
            quick_claims[cid]["numbers"]


def test_resonance_floor_is_half_the_first_mode():
    from raildamp.studies.claims import resonance_floor_hz

    assert resonance_floor_hz(ParameterSet()) == pytest.approx(0.5 * 1.521, abs=5e-4)
    heavy = ParameterSet().replace(carbody_mass=4 * 9308)  # first mode about halves
    assert resonance_floor_hz(heavy) < 0.55 * resonance_floor_hz(ParameterSet())
