"""raildamp study: parsing a study file, the product of scenarios, the tidy table, plots."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from raildamp.cli import main
from raildamp.errors import ConfigError, ParameterError, UnknownNameError
from raildamp.parameters import ParameterSet
from raildamp.simulate import simulate
from raildamp.excitation import SteppedSine
from raildamp.studies.grid_study import METRICS, load_study, run_study, study_from_dict

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "study_load.toml"

SMALL = {
    "study": {"name": "small", "laws": ["passive", "sh"]},
    "frequencies": {"freqs": [1.0, 3.0, 14.6]},
    "simulation": {"duration": 1.0},
    "vary": {"carbody_mass": {"relative": [0.7, 1.0, 1.3]}, "cmax": [3e4, 5e4]},
}


def test_the_example_study_parses():
    cfg = load_study(EXAMPLE)
    assert cfg.laws == ("passive", "sh-dv", "new-sh-dv")
    assert len(cfg.groups()) == 9 and len(cfg.frequency_hz) == 40
    masses = cfg.variables[0].values
    assert masses == pytest.approx((0.7 * 9308, 9308, 1.3 * 9308))


def test_product_order_and_parameters():
    cfg = study_from_dict(SMALL)
    groups = cfg.groups()
    assert [g["values"] for g in groups] == [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)]
    assert groups[3]["params"].vehicle.carbody_mass == 9308
    assert groups[3]["params"].damper.cmax == 5e4
    assert groups[4]["params"].vehicle.carbody_mass == pytest.approx(1.3 * 9308)


@pytest.mark.parametrize("change, error, message", [
    ({"vary": {"carbody_mas": [1e4]}}, ConfigError, "did you mean 'carbody_mass'"),
    ({"stduy": {}}, ConfigError, "did you mean 'study'"),
    ({"study": {"name": "x", "laws": ["passive"], "metrc": "x"}}, ConfigError, "metric"),
    ({"study": {"laws": ["skyhok"]}}, UnknownNameError, "did you mean 'skyhook'|known"),
    ({"vary": {"law": ["sh"]}}, ConfigError, "not both"),
    ({"vary": {"cmax": []}}, ConfigError, "non-empty"),
    ({"vary": {"cmax": [3e4, 3e4]}}, ConfigError, "repeats"),
    ({"vary": {"amplitude": {"relative": [1.0]}}}, ConfigError, "metres"),
    ({"frequencies": {"freqs": [1.0], "fmin": 1.0}}, ConfigError, "not both"),
])
def test_bad_study_files_are_refused(change, error, message):
    data = {**SMALL, **change}
    with pytest.raises(error, match=message):
        study_from_dict(data)


def test_an_invalid_combination_is_named_before_running():
    cfg = study_from_dict({**SMALL, "vary": {"cmax": [1000.0, 5e4]}})  # below cmin = 3333
    with pytest.raises(ParameterError, match=r"scenario \(cmax=1000\)"):
        cfg.groups()


def test_run_study_tidy_table_matches_direct_simulation(tmp_path):
    cfg = study_from_dict(SMALL)
    r = run_study(cfg, tmp_path)
    assert len(r.rows) == 6 * 2 * 3
    assert r.columns[:6] == ("group", "carbody_mass", "carbody_mass_relative", "cmax", "law",
                             "frequency_hz")
    # one row checked against a direct simulation of that scenario
    row = next(x for x in r.rows if x["group"] == 5 and x["law"] == "sh"
               and x["frequency_hz"] == 14.6)
    p = ParameterSet().replace(carbody_mass=1.3 * 9308, cmax=5e4)
    direct = simulate("sh", SteppedSine([14.6]), params=p, duration=1.0)
    assert row["transmissibility"] == direct.transmissibility[0, 0]
    assert row["carbody_mass_relative"] == 1.3 and math.isnan(row["selector_hz"])
    # CSV and Parquet hold the same table
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "results.parquet").to_pydict()
    with open(tmp_path / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(r.rows) == len(table["law"])
    assert table["transmissibility"] == [x["transmissibility"] for x in r.rows]
    np.testing.assert_allclose([float(x["transmissibility"]) for x in rows],
                               table["transmissibility"], rtol=1e-9)
    assert set(METRICS) <= set(table)
    plots = {p.name for p in (tmp_path / "plots").iterdir()}
    assert plots == {"carbody_mass.png", "cmax.png", "frequency.png"}


def test_mixed_law_selector_is_computed_per_scenario_group():
    cfg = study_from_dict({
        "study": {"laws": ["sh-dv"]}, "frequencies": {"freqs": [2.0, 6.0]},
        "simulation": {"duration": 2.0},
        "vary": {"carbody_mass": {"relative": [0.7, 1.3]}, "amplitude": [0.005]}})
    r = run_study(cfg)
    fc = {row["group"]: row["selector_hz"] for row in r.rows}
    assert len(r.selector_frequencies) == 2 and fc[0] != fc[1]  # lighter crosses higher
    assert fc[0] > fc[1] > 0
    assert [(s["group"], s["source"], s["value_hz"]) for s in r.selector_frequencies] == \
        [(0, "crossover", fc[0]), (1, "crossover", fc[1])]


def test_cli_study(tmp_path, capsys):
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "t"\n[frequencies]\nfreqs = [1.0, 5.0]\n'
                     '[simulation]\nduration = 1.0\n[vary]\nlaw = ["passive", "sh"]\n'
                     'cmax = [40000.0, 50000.0]\n')
    out = tmp_path / "out"
    assert main(["study", str(study), "--out", str(out)]) == 0
    capsys.readouterr()
    assert {p.name for p in (out / "plots").iterdir()} == {"cmax.png", "law.png",
                                                           "frequency.png"}
    assert (out / "study.json").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text('[study]\nlaws = ["sh"]\n[vary]\ncmx = [1.0]\n')
    assert main(["study", str(bad), "--out", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "did you mean 'cmax'" in err
    assert not (tmp_path / "nothing").exists()


def test_without_pyarrow_the_study_writes_csv_and_parquet_on_request_fails_first(
        tmp_path, capsys, monkeypatch):
    import builtins

    from raildamp.studies import study_run

    real_import = builtins.__import__

    def no_pyarrow(name, *args, **kwargs):
        if name.split(".")[0] == "pyarrow":
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pyarrow)
    monkeypatch.setattr(study_run, "_have_pyarrow", lambda: False)  # where run_study reads it
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "t"\nlaws = ["passive"]\n[frequencies]\nfreqs = [1.0]\n'
                     '[simulation]\nduration = 1.0\n[vary]\ncmax = [40000.0, 50000.0]\n')
    out = tmp_path / "out"
    assert main(["study", str(study), "--out", str(out), "--no-plot"]) == 0
    assert "out/results.csv\n" in capsys.readouterr().err
    assert (out / "results.csv").is_file() and not (out / "results.parquet").exists()
    assert main(["study", str(study), "--out", str(tmp_path / "pq"), "--parquet"]) == 2
    assert capsys.readouterr().err == (
        "raildamp study: error: --parquet needs pyarrow: pip install 'raildamp[parquet]' "
        "(results.csv is written without it)\n")
    assert not (tmp_path / "pq").exists()
