"""A law's parameters are declared once, in the law's module; everything else derives.

Closed checks first (each derived copy equals its declaration), then the end-to-end one:
a parameter added to ``groundhook.py`` alone, in a copy of the package, shows up in
validation, ``raildamp laws --json``, ``tune``'s bounds, the packed vector, the FMU's
parameters, the TOML reader and the generated C header.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import raildamp as rd
from raildamp.control import _layout as L
from raildamp.control import declared_parameters, get_law, list_laws, pack_parameters
from raildamp.declarations import Parameter
from raildamp.errors import ParameterError

ROOT = Path(__file__).resolve().parents[1]


def test_law_parameters_are_the_declared_fields_with_their_defaults():
    declared = declared_parameters()
    fields = dataclasses.fields(rd.parameters.LawParameters)
    assert [f.name for f in fields] == list(declared)
    defaults = rd.ParameterSet().control
    for name, p in declared.items():
        assert getattr(defaults, name) == p.default
        assert rd.parameters.PARAMETER_UNITS[name] == p.unit
        assert f"{name} : " in rd.parameters.LawParameters.__doc__


def test_every_law_reads_only_declared_parameters_or_inputs():
    known = set(declared_parameters()) | set(L.INPUT_SLOTS)
    for law in list_laws():
        assert set(law.parameters) <= known, law.name
    with pytest.raises(ValueError, match="which no module declares"):
        rd.control.base.register(dataclasses.replace(get_law("gh"), name="gh-test", law_id=99,
                                                     parameters=("cgnd_typo",)))


def test_declaring_after_the_layout_is_sealed_or_twice_is_refused():
    with pytest.raises(ValueError, match="sealed"):
        L.declare(Parameter("late", "-", 1.0, "late", low=0.0, high=2.0, reason="test"))


def test_a_declaration_refuses_an_invalid_default():
    with pytest.raises(ParameterError, match=r"x must lie in \[0, 1\] \(a share\), got 2.0"):
        Parameter("x", "-", 2.0, "a share", low=0.0, high=1.0, reason="a share")


@pytest.mark.parametrize("name, value, message", [
    ("csky", -1.0, r"csky must lie in \[0, 1e\+12\] N·s/m \(a damping constant"),
    ("hybrid_weight", 1.5, r"hybrid_weight must lie in \[0, 1\] \(a share of the blend"),
    ("fsa_hz", 0.0, r"fsa_hz must lie in \(0, 500\] Hz"),
    ("fcn_hz", 600.0, r"fcn_hz must lie in \(0, 500\] Hz .*got 600.0"),
    ("alpha", (1.0, -3.0, 6.0, 8.0), r"alpha\[1\] must lie in \(0, 1e\+06\]"),
    ("cgnd", True, "cgnd must be a number, got true"),
])
def test_validation_messages_come_from_the_declaration(name, value, message):
    with pytest.raises(ParameterError, match=message):
        rd.ParameterSet().replace(**{name: value})


def test_unknown_parameter_names_get_a_did_you_mean():
    with pytest.raises(ParameterError, match="hybrid_weight"):
        rd.ParameterSet().replace(hybrid_wieght=0.3)


def test_packing_follows_the_declared_slots_and_scales():
    params = rd.ParameterSet().replace(fc_hz=1.5, fcn_hz=1.7, csky=12345.0, cgnd=777.0,
                                       alpha=(1.0, 2.0), alpha_thresholds_m_s=(0.01,))
    for law in list_laws():
        p = pack_parameters(law, params)
        assert p.shape == (L.N_PACKED,)
        assert p[L.P_CMIN] == params.damper.cmin and p[L.P_KS] == 9.0e5
        assert p[L.slot_of("csky")] == 12345.0 and p[L.slot_of("cgnd")] == 777.0
        if law.selector:  # each mixed law packs its own selector as 2π·f
            f = getattr(params.control, law.selector)
            assert p[L.slot_of(law.selector)] == 2.0 * math.pi * f
    p = pack_parameters(get_law("new-sh"), params)
    a, t = L.slot_of("alpha"), L.slot_of("alpha_thresholds_m_s")
    assert p[L.count_slot("alpha")] == 2
    assert list(p[a:a + L.MAX_REGIONS]) == [1.0] + [2.0] * 7  # unused regions repeat
    assert p[t] == 0.01 and all(math.isinf(x) for x in p[t + 1:t + L.MAX_REGIONS - 1])


def test_tune_bounds_fmu_units_and_explore_ranges_derive_from_the_declarations():
    from raildamp.explore.state import parameter_controls
    from raildamp.export import controller_vector, fmu_parameters
    from raildamp.studies.tune import DEFAULT_BOUNDS

    declared = declared_parameters()
    assert DEFAULT_BOUNDS == {n: (p.tune.scale, p.tune.low, p.tune.high)
                              for n, p in declared.items() if p.tune is not None}
    params = rd.ParameterSet().replace(fc_hz=1.76, fcn_hz=1.73)
    for law in list_laws():
        vector = controller_vector(law, params)
        for fp in fmu_parameters(law, vector):
            field = fp.name.rsplit("_", 1)[0] if fp.name[-1].isdigit() else fp.name
            field = {"alpha_threshold": "alpha_thresholds_m_s",
                     "beta_threshold": "beta_thresholds_m_s"}.get(field, field)
            if field in declared:
                unit = declared[field].unit
                assert fp.unit == ("1" if unit == "-" else unit.replace("·", "."))
                if declared[field].pack_scale != 1.0:  # the C vector holds it unscaled
                    assert vector[fp.slot] == getattr(params.control, field)
    for control in parameter_controls():
        if control.field in declared:
            p = declared[control.field]
            assert p.low <= control.low < control.high <= p.high
            assert control.unit == p.unit


def test_the_docs_table_is_the_generated_one():
    from raildamp.export import docs_table

    page = (ROOT / "docs" / "tuning.md").read_text(encoding="utf-8")
    assert docs_table.committed_table(page) == docs_table.generated_table(), \
        "docs/tuning.md's parameter table is stale: run `make docs-tables`"


def test_laws_json_lists_every_declaration(capsys):
    from raildamp.cli import main

    assert main(["laws", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [law["name"] for law in data["laws"]] == [law.name for law in list_laws()]
    for name, p in declared_parameters().items():
        entry = data["parameters"][name]
        assert (entry["unit"], entry["low"], entry["high"], entry["reason"]) == \
            (p.unit, p.low, p.high, p.reason)
        assert entry["tune"] == {"scale": p.tune.scale, "low": p.tune.low, "high": p.tune.high}
    assert data["parameters"]["csky"]["declared_by"] == "sh"
    assert data["parameters"]["secondary_stiffness"]["section"] == "vehicle"


# -- the end-to-end check: one declaration added in one file ------------------------------------
_DECLARATION = '''
P_CGND_SHARE = declare(Parameter(
    "cgnd_share", "-", 0.75, "share of cgnd the test law applies",
    low=0.0, high=4.0, reason="a share: 0 to 4", tune=TuneBounds("linear", 0.25, 2.0),
    source="tests/test_law_declarations.py"))
'''

_CHECK = r'''
import json, subprocess, sys
import raildamp as rd
from raildamp.errors import ParameterError
assert rd.__file__.startswith(sys.argv[1]), rd.__file__
p = rd.ParameterSet()
out = {"default": p.control.cgnd_share}
try:
    p.replace(cgnd_share=5.0)
except ParameterError as e:
    out["error"] = str(e)
try:
    p.replace(cgnd_shar=1.0)
except ParameterError as e:
    out["hint"] = str(e)
from raildamp.studies.tune import DEFAULT_BOUNDS, build_search_space
out["bounds"] = DEFAULT_BOUNDS["cgnd_share"]
out["space"] = [v.name for v in build_search_space("gh").variables]
from raildamp.control import get_law, pack_parameters
from raildamp.control import _layout as L
vector = pack_parameters(get_law("gh"), p.replace(cgnd_share=1.5))
out["packed"] = [L.N_PACKED, L.slot_of("cgnd_share"), vector[L.slot_of("cgnd_share")]]
from raildamp.export import controller_vector, fmu_parameters
out["fmu"] = [(f.name, f.slot, f.unit) for f in fmu_parameters("gh", controller_vector("gh", p))]
from raildamp.export.c_header import generated_block
out["header"] = generated_block()
from raildamp.parameters import parameters_from_dict
out["toml"] = parameters_from_dict({"control": {"cgnd_share": 2.5}}).control.cgnd_share
laws = subprocess.run([sys.executable, "-m", "raildamp", "laws", "--json"], capture_output=True,
                      text=True, check=True).stdout
out["json"] = json.loads(laws)["parameters"]["cgnd_share"]
out["gh"] = [l for l in json.loads(laws)["laws"] if l["name"] == "gh"][0]["parameters"]
print(json.dumps(out))
'''


@pytest.mark.slow  # two subprocesses importing numba
def test_a_parameter_declared_in_the_law_module_alone_reaches_every_derived_place(tmp_path):
    package = tmp_path / "raildamp"
    shutil.copytree(ROOT / "src" / "raildamp", package,
                    ignore=shutil.ignore_patterns("__pycache__"))
    law = package / "control" / "groundhook.py"
    before = {f: f.read_bytes() for f in package.rglob("*.py")}
    text = law.read_text(encoding="utf-8")
    anchor = "\n\n@jit(forceinline=True)"
    assert anchor in text and 'parameters=("cgnd",)' in text
    text = text.replace(anchor, _DECLARATION + anchor, 1)
    law.write_text(text.replace('parameters=("cgnd",)', 'parameters=("cgnd", "cgnd_share")'),
                   encoding="utf-8")
    changed = [f for f in package.rglob("*.py") if f.read_bytes() != before[f]]
    assert changed == [law]  # one file: the law's module
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "NUMBA_DISABLE_JIT": "1"}
    done = subprocess.run([sys.executable, "-c", _CHECK, str(package)], capture_output=True,
                          text=True, env=env, cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.splitlines()[-1])
    assert out["default"] == 0.75
    assert "cgnd_share must lie in [0, 4] (a share: 0 to 4), got 5.0" in out["error"]
    assert "cgnd_share" in out["hint"]
    assert out["bounds"] == ["linear", 0.25, 2.0]
    assert out["space"] == ["cgnd", "cgnd_share"]
    # a new slot after cgnd's (slots follow the order of declaration; later ones move up)
    slot = L.slot_of("cgnd") + 1
    assert out["packed"] == [L.N_PACKED + 1, slot, 1.5]
    assert ["cgnd_share", slot, "1"] in out["fmu"]
    assert f"RD_P_CGND_SHARE = {slot}" in out["header"]
    assert f"RD_P_HYBRID_WEIGHT = {L.slot_of('hybrid_weight') + 1}" in out["header"]
    assert f"RD_N_PACKED = {L.N_PACKED + 1}" in out["header"]
    assert out["toml"] == 2.5
    assert out["json"]["reason"] == "a share: 0 to 4" and out["json"]["declared_by"] == "gh"
    assert out["gh"] == ["cgnd", "cgnd_share", "cmin", "cmax"]
