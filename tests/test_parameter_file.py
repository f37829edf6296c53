"""One parameter file for a whole study: its sections, [law.<name>] tables, and errors that
name the file, the line and the nearest valid name."""

from __future__ import annotations

import pytest

import raildamp as rd
from raildamp.errors import ConfigError, ParameterError
from raildamp.parameters import load_parameters, parameters_from_dict, save_parameters


def _write(tmp_path, text: str):
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, line, message", [
    ("source = 'x'\n\n[vehicle]\ncarbody_mass = 9000.0\nbogie_mas = 2000.0\n", 5,
     "[vehicle] unknown key 'bogie_mas'; did you mean 'bogie_mass'"),
    ("[vehicle]\ncarbody_mass = 9000.0\n\n[controll]\ncsky = 1\n", 4,
     "unknown section 'controll'; did you mean 'control'"),
    ("[control]\n# a share\nhybrid_weight = 2.0\n", 3,
     "[control] hybrid_weight must lie in [0, 1] (a share of the blend"),
    ("[law.sh]\ncsky = 4e4\n\n[law.new-sh]\ncsky = 4e4\nalpha = [1.0, 2.0]\nalpa = 1\n", 7,
     "[law.new-sh] unknown parameter 'alpa'; did you mean 'alpha'"),
    ("[law.skyhook]\ncsky = 4e4\n", None, "unknown law 'skyhook'"),
    ("[law.sh]\ncsky = 4e4\n\n[law.sh-gh]\ncsky = 3e4\n", 5,
     "[law.sh-gh] csky = 30000.0 differs from [law.sh]'s 40000.0"),
])
def test_an_error_names_the_file_the_line_and_the_nearest_name(tmp_path, text, line, message):
    path = _write(tmp_path, text)
    with pytest.raises((ConfigError, ParameterError, KeyError)) as caught:
        load_parameters(path)
    text = str(caught.value)
    where = f"{path}, line {line}: " if line else f"{path}"
    assert text.startswith(where), text
    assert message in text, text


def test_law_tables_set_the_laws_parameters_and_write_back_as_control(tmp_path):
    path = _write(tmp_path, "[law.new-sh-dv]\nfcn_hz = 1.9\nalpha = [1.0, 2.0, 5.0, 8.0]\n\n"
                            "[law.sh]\ncsky = 40000.0\n\n[control]\ncgnd = 1.0e4\n")
    params = load_parameters(path)
    assert params.control.fcn_hz == 1.9 and params.control.csky == 40000.0
    assert params.control.alpha == (1.0, 2.0, 5.0, 8.0) and params.control.cgnd == 1.0e4
    again = tmp_path / "again.toml"
    save_parameters(params, again)  # the resolved set, as [control]
    assert load_parameters(again).control == params.control
    # a law table may not set a [vehicle] value the law reads
    with pytest.raises(ConfigError, match=r"\[law.dv\] unknown parameter 'secondary_stiffness'"):
        parameters_from_dict({"law": {"dv": {"secondary_stiffness": 1e6}}})


def test_a_result_records_the_resolved_set_it_ran_with(tmp_path):
    path = _write(tmp_path, "[law.sh]\ncsky = 40000.0\n[vehicle]\ncarbody_mass = 9000.0\n")
    params = load_parameters(path)
    result = rd.simulate(["sh"], rd.SteppedSine([1.5]), params=params, duration=1.0)
    (recorded,) = result.parameters
    assert parameters_from_dict(recorded) == params


def test_track_table_gives_the_ride_its_defaults_and_an_option_wins(tmp_path, capsys):
    import json

    from raildamp.cli import main

    path = _write(tmp_path, "[track]\ntrack = 'german-high'\nspeed_kmh = [160.0]\nseed = 4\n"
                            "components = 500\n")
    params = load_parameters(path)
    assert params.track.track == "german-high" and params.track.speed_kmh == (160.0,)
    out = tmp_path / "ride.json"
    assert main(["ride", "--params", str(path), "--law", "passive", "--duration", "12",
                 "--settle", "2", "--speed-kmh", "120", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["parameters"]["track"] == {"track": "german-high", "speed_kmh": [120.0],
                                           "seed": 4, "components": 500}
    assert [row["speed_kmh"] for row in data["rows"]] == [120.0]
    bad = _write(tmp_path, "[track]\nseed = 4\ncomponent = 500\n")
    with pytest.raises(ConfigError, match=r"line 3: \[track\] unknown key 'component'; did you "
                                          r"mean 'components'"):
        load_parameters(bad)
    capsys.readouterr()
