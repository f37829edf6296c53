"""The C99 library (``c/``) against the Python laws: the shared vectors, the closed loop with
the C controller in the Python plant, and the FMI 2.0 FMU that ``raildamp export-fmu``
writes, checked with FMPy.

* ``make -C c test``: every vector row of every law, float64 to 1e-12 and float32 to 1e-5
  relative (the selector state of the mixed laws too), init's status codes, a step of an
  instance never initialised, and the FMU's FMI 2.0 state machine (``c/tests/fmu_states.c``);
* ``make -C c sanitize``: the same under AddressSanitizer and UndefinedBehaviorSanitizer;
* regenerating the vectors from the Python laws changes nothing;
* closed loop: the quarter model run by ``scalar_reference`` (the plain-Python RK4 loop of
  tests/test_engine_equivalence.py) under ``sampled`` evaluation, the C controller giving
  the held coefficient; its RMS metrics equal the engine's ``sampled`` results to 1e-12;
* the FMU validates with FMPy, and simulating it on measured signals recorded from a
  raildamp run reproduces the engine's coefficient sequence to 1e-12.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import raildamp as rd
from raildamp.cli import main
from raildamp.control import get_law, list_laws, pack_parameters
from raildamp.errors import ParameterError
from raildamp.export import CController, build_library, controller_vector, export_fmu
from raildamp.export.fmu import INPUTS, OUTPUT

from test_engine_equivalence import scalar_reference

ROOT = Path(__file__).resolve().parents[1]
PARAMS = rd.ParameterSet().replace(fc_hz=1.7659, fcn_hz=1.7339)
LAWS = [law.name for law in list_laws()]
METRICS = ("rms_displacement_m", "rms_velocity_m_s", "rms_acceleration_m_s2",
           "transmissibility", "energy_j", "share_cmin", "share_cmax")


def _rel(a: float, b: float) -> float:
    scale = max(abs(a), abs(b))
    return 0.0 if scale == 0.0 else abs(a - b) / scale


@pytest.fixture(scope="module")
def library(tmp_path_factory) -> Path:
    return build_library(tmp_path_factory.mktemp("c-build"))


# -- vectors -----------------------------------------------------------------------------------

@pytest.mark.slow  # a subprocess
def test_make_test_passes_every_vector_in_both_precisions(tmp_path):
    done = subprocess.run(["make", "-C", str(ROOT / "c"), "test", f"BUILD={tmp_path}"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    lines = re.findall(r"^(\S+)\s+(f64|f32) rows\s+(\d+)\s+skipped\s+(\d+)\s+max rel error (\S+)"
                       r"\s+ok$", done.stdout, re.M)
    assert sorted({(name, prec) for name, prec, *_ in lines}) == sorted(
        (name, prec) for name in LAWS for prec in ("f64", "f32"))
    for _name, prec, rows, skipped, worst in lines:
        assert int(rows) > 2000 and float(worst) <= (1e-12 if prec == "f64" else 1e-5)
        assert int(skipped) < 0.05 * int(rows)  # float32 skips only float64 borders
    assert "status checks f64: ok" in done.stdout and "status checks f32: ok" in done.stdout
    assert re.search(r"^fmu state machine: \d+ messages, ok$", done.stdout, re.M)


@pytest.mark.slow  # a subprocess
def test_c_library_and_fmu_state_machine_are_clean_under_asan_and_ubsan(tmp_path):
    done = subprocess.run(["make", "-C", str(ROOT / "c"), "sanitize", f"BUILD={tmp_path}"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "runtime error" not in done.stderr and "Sanitizer" not in done.stderr
    assert done.stdout.count("status checks") == 2
    messages = re.search(r"^fmu state machine: (\d+) messages, ok$", done.stdout, re.M)
    assert messages and int(messages.group(1)) > 100  # every refused call logged once


def test_the_header_s_ids_and_slots_are_generated_from_the_python_declarations(tmp_path,
                                                                            monkeypatch):
    from raildamp.control import _layout
    from raildamp.export import c_header, fmu

    header = ROOT / "c" / "include" / "raildamp.h"
    assert c_header.header_block(header.read_text()) == c_header.generated_block(), \
        "c/include/raildamp.h is stale: run `make c-header`"
    config = ROOT / "c" / "tests" / "fmu" / "fmu_config.h"
    assert config.read_text() == fmu.state_test_config(), \
        "c/tests/fmu/fmu_config.h is stale: run `make c-header`"
    # a new slot in _layout reaches the header through the generator alone (a declaration
    # does the same end to end: tests/test_law_declarations.py)
    copy = tmp_path / "raildamp.h"
    copy.write_text(header.read_text())
    monkeypatch.setattr(_layout, "_NAMED", [*_layout._NAMED, ("NEW_GAIN", _layout.N_PACKED)])
    monkeypatch.setattr(_layout, "N_PACKED", _layout.N_PACKED + 1)
    assert c_header.write_header(copy) is True
    text = copy.read_text()
    assert "RD_P_NEW_GAIN = 40, RD_N_PACKED = 41" in text
    assert text.replace(c_header.header_block(text), "") == \
        header.read_text().replace(c_header.header_block(header.read_text()), "")
    assert c_header.write_header(copy) is False  # nothing left to change


def test_c_header_law_ids_are_the_registry_ids():
    header = (ROOT / "c" / "include" / "raildamp.h").read_text()
    ids = {name.lower().replace("_", "-"): int(v)
           for name, v in re.findall(r"RD_LAW_(\w+) = (\d+)", header)}
    assert ids == {law.name: law.law_id for law in list_laws()}
    assert f"RD_N_LAWS = {len(LAWS)}" in header


def test_the_status_table_of_the_docs_is_the_header_s():
    header = (ROOT / "c" / "include" / "raildamp.h").read_text()
    codes = {name: int(v) for name, v in re.findall(r"(RD_(?:OK|ERR_\w+)) = (\d+)", header)}
    page = (ROOT / "docs" / "controller.md").read_text()
    table = {name: int(v) for v, name in re.findall(r"^\| (\d+) \| `(RD_\w+)` \|", page, re.M)}
    assert table == codes and len(codes) == 11


@pytest.mark.parametrize("law", ["modal-sh"])
def test_a_law_without_c_implementation_is_refused(law):
    with pytest.raises(ParameterError, match="no C implementation"):
        controller_vector(law, PARAMS)


def _rows(name: str):
    text = (ROOT / "c" / "vectors" / f"{name}.csv").read_text()
    return [line.split(",") for line in text.splitlines() if line.startswith("row,")]


@pytest.mark.parametrize("name", LAWS)
def test_vectors_cover_the_branches(name):
    law = get_law(name)
    rows = _rows(name)
    cases = {r[1] for r in rows}
    assert {"grid", "random", "vr_zero", "nonfinite", "saturation", "closed_loop"} <= cases
    p = pack_parameters(law, PARAMS)
    c = np.array([float(r[7]) for r in rows])
    vr = np.array([float(r[4]) for r in rows])
    if law.semi_active:  # outputs at both limits and (ratio laws) strictly between them
        assert np.any(c == p[0]) and np.any(vr == 0.0)
        assert np.any(c == p[1]) or name in ("add", "sh-add")
        if name not in ("add", "sh-add"):
            assert np.any((c > p[0]) & (c < p[1]))
        assert np.all(c[vr == 0.0] <= p[1])
    if law.region_schedules:
        assert "border" in cases
    if law.selector:
        selected = {int(r[8]) for r in rows if r[1] == "sequence"}
        assert selected == {0, 1}  # the random sequences pass through both components
        switches = sum(a[8] != b[8] for a, b in zip(rows, rows[1:]) if a[1] == b[1] == "sequence")
        assert switches > 100


def test_bench_c_library_reports_every_law_in_both_precisions(capfd):
    # the timing itself is not asserted (a shared machine); `make -C c bench` prints the same
    assert main(["bench", "--c-library"]) == 0
    out = capfd.readouterr().out
    rows = re.findall(r"^(\S+)\s+(f64|f32)\s+\d+\s+([\d.]+)\s+([\d.]+)$", out, re.M)
    assert sorted((name, prec) for name, prec, *_ in rows) == sorted(
        (name, prec) for name in LAWS for prec in ("f64", "f32"))
    assert all(float(median) <= float(worst) for *_, median, worst in rows)
    assert re.search(r"worst case f64: median [\d.]+ ns \(\S+; target < 50 ns\), max", out)


@pytest.mark.slow
def test_regenerating_the_vectors_changes_nothing():
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "gen_vectors.py"), "--check"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


# -- the binding and the closed loop ------------------------------------------------------------

def test_binding_equals_the_jitted_kernel_and_keeps_the_selector_state(library):
    rng = np.random.default_rng(3)
    x = rng.standard_normal((500, 4)) * [3e-3, 3e-2, 2e-2, 0.3]
    for name in LAWS:
        law = get_law(name)
        p = pack_parameters(law, PARAMS)
        ctrl = CController(name, PARAMS, library=library)
        for d, vr, v, a in x:
            assert ctrl.step(d, vr, v, a) == law.kernel(d, vr, v, a, p), name
            if name in ("sh-dv", "new-sh-dv"):
                assert ctrl.selected == int(law.split[1](v, a, p))
        assert (ctrl.selected == -1) == (law.selector is None)


def test_init_rejects_invalid_parameters_with_a_status(library):
    import ctypes

    lib = ctypes.CDLL(str(library))
    lib.rd_controller_init.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_double)]
    inst = ctypes.create_string_buffer(lib.rd_controller_size())
    base = controller_vector("new-sh-dv", PARAMS)

    from raildamp.control import _layout as L

    def status(law_id, slots=None):
        v = base.copy()
        for slot, value in (slots or {}).items():
            v[slot] = value
        return lib.rd_controller_init(inst, law_id, v.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))

    n_alpha, t_alpha = L.count_slot("alpha"), L.slot_of("alpha_thresholds_m_s")
    assert status(6) == 0
    assert status(6, {L.P_CMIN: 6e4}) == 5  # cmin > cmax
    assert status(6, {L.P_CMIN: math.nan}) == 2
    assert status(6, {L.slot_of("fcn_hz"): 0.0}) == 4  # selector frequency
    assert status(6, {n_alpha: 0.0}) == 6 and status(6, {n_alpha: 9.0}) == 6  # region count
    assert status(6, {t_alpha + 1: 0.001}) == 7  # alpha thresholds not increasing
    assert status(8, {L.slot_of("hybrid_weight"): 1.5}) == 8  # hybrid weight
    assert status(42) == 9
    # a failed init leaves an instance whose step refuses (RD_ERR_NOT_INITIALISED)
    lib.rd_controller_step.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    m = (ctypes.c_double * 4)(0.001, 0.01, 0.02, 0.1)
    c = ctypes.c_double(-7.0)
    assert lib.rd_controller_step(inst, m, ctypes.byref(c)) == 10 and c.value == -7.0
    assert status(6) == 0 and lib.rd_controller_step(inst, m, ctypes.byref(c)) == 0
    assert c.value != -7.0


def test_binding_raises_our_error_on_a_rejected_vector(library, monkeypatch):
    import raildamp.export.binding as binding

    def bad_vector(law, params):  # a vector no ParameterSet packs: cmin > cmax
        v = controller_vector(law, params)
        v[0] = 2 * v[1]
        return v

    monkeypatch.setattr(binding, "controller_vector", bad_vector)
    with pytest.raises(ParameterError, match=r"rd_controller_init returned 5 \(cmin exceeds cmax\)"):
        CController("sh", PARAMS, library=library)


@pytest.mark.slow
def test_closed_loop_with_the_c_controller_equals_the_engine(library):
    frequencies = (1.5, 6.6, 14.6)
    duration = 10.0
    engine = rd.simulate(LAWS, rd.SteppedSine(list(frequencies)), params=PARAMS,
                         duration=duration, dt=1e-3, evaluation="sampled")
    worst = 0.0
    for i, name in enumerate(LAWS):
        law = get_law(name)
        ctrl = CController(law, PARAMS, library=library)
        c_law = lambda d, vr, v1, a1h, p: ctrl.step(d, vr, v1, a1h)  # noqa: E731, B023
        for j, f in enumerate(frequencies):
            ref = scalar_reference(c_law, pack_parameters(law, PARAMS), f, duration_s=duration,
                                   evaluation="sampled", vehicle=PARAMS.vehicle)
            for key in METRICS:
                rel = _rel(ref[key], float(getattr(engine, key)[i, j]))
                assert rel <= 1e-12, (name, f, key, ref[key], getattr(engine, key)[i, j])
                worst = max(worst, rel)
    print(f"closed loop: worst relative difference {worst:.3g} over {len(LAWS)} laws x 3 "
          f"frequencies x {duration:g} s")


# -- the FMU ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def fmu_file(tmp_path_factory) -> Path:
    return export_fmu("new-sh-dv", PARAMS, tmp_path_factory.mktemp("fmu") / "new-sh-dv.fmu")


@pytest.mark.slow  # a subprocess
def test_fmu_layout_and_fmpy_validate(fmu_file):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_file)) == []
    done = subprocess.run([str(Path(sys.executable).parent / "fmpy"), "validate", str(fmu_file)],
                          capture_output=True, text=True)
    assert done.returncode == 0 and "No problems found" in done.stdout
    names = zipfile.ZipFile(fmu_file).namelist()
    assert "binaries/linux64/raildamp_new_sh_dv.so" in names
    assert {"sources/raildamp.c", "sources/raildamp.h", "sources/raildamp_fmu.c",
            "sources/fmi2Functions.h", "sources/LICENSE_FMI2_HEADERS.txt"} <= set(names)
    md = read_model_description(str(fmu_file))
    variables = {v.name: v for v in md.modelVariables}
    assert [v.name for v in md.modelVariables if v.causality == "input"] == [n for n, *_ in INPUTS]
    assert variables[OUTPUT[0]].causality == "output" and variables[OUTPUT[0]].unit == "N.s/m"
    # the law's own parameters with units and values: 4 alpha, 5 beta regions
    assert variables["csky"].unit == "N.s/m" and float(variables["csky"].start) == 50000.0
    assert variables["fcn_hz"].unit == "Hz" and float(variables["fcn_hz"].start) == 1.7339
    assert variables["alpha_threshold_3"].unit == "m/s" and "alpha_4" in variables
    assert "beta_5" in variables and "beta_6" not in variables and "cgnd" not in variables
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", md.generationDateAndTime)


def _recorded_run(name: str, frequency_hz: float, duration_s: float):
    """Measured signals at each step's start (the engine's history of the previous step's
    end) and the coefficient the engine held over each step."""
    r = rd.simulate(name, rd.SteppedSine([frequency_hz]), params=PARAMS, duration=duration_s,
                    dt=1e-3, evaluation="sampled", history_every=1)
    h = r.history_of(name, 0)
    n = len(h["time_s"])
    signals = np.zeros((n, 4))  # row k: the start of step k (row 0: the initial rest)
    signals[1:, 0] = (h["y1_m"] - h["y2_m"])[:-1]
    signals[1:, 1] = (h["v1_m_s"] - h["v2_m_s"])[:-1]
    signals[1:, 2] = h["v1_m_s"][:-1]
    signals[1:, 3] = h["a1_m_s2"][:-1]
    return signals, h["c_n_s_m"]


def _simulate_on_recorded_signals(fmu: Path, name: str, frequency_hz: float, folder: Path):
    """The FMU's coefficients on an input CSV of a raildamp run's measured signals, and the
    engine's own coefficient sequence."""
    from fmpy import simulate_fmu
    from fmpy.util import read_csv

    dt, duration = 1e-3, 2.0
    signals, c_engine = _recorded_run(name, frequency_hz, duration)
    n = len(c_engine)
    csv = folder / "measured.csv"
    lines = ["time," + ",".join(field for field, *_ in INPUTS)]
    lines += [f"{k * dt!r}," + ",".join(repr(float(x)) for x in signals[k]) for k in range(n)]
    csv.write_text("\n".join(lines) + "\n")
    result = simulate_fmu(str(fmu), start_time=0.0, stop_time=n * dt, step_size=dt,
                          output_interval=dt, input=read_csv(str(csv)), output=[OUTPUT[0]])
    c_fmu = result[OUTPUT[0]]
    assert len(c_fmu) == n + 1
    # the output read after doStep(t_k) is the coefficient held over [t_k, t_k + dt)
    return c_fmu[1:], c_engine


def test_fmu_reproduces_the_engine_coefficients_from_an_input_csv(fmu_file, tmp_path):
    c_fmu, c_engine = _simulate_on_recorded_signals(fmu_file, "new-sh-dv", 1.5, tmp_path)
    assert max(_rel(a, b) for a, b in zip(c_fmu, c_engine)) <= 1e-12
    # the run exercises the law: both limits and values between them
    assert {3333.0, 50000.0} <= set(c_engine) and len(set(c_engine)) > 3


@pytest.mark.slow
@pytest.mark.parametrize("name", LAWS)
def test_every_law_as_fmu_reproduces_the_engine(name, tmp_path):
    fmu = export_fmu(name, PARAMS, tmp_path / f"{name}.fmu")
    c_fmu, c_engine = _simulate_on_recorded_signals(fmu, name, 6.6, tmp_path)
    assert max(_rel(a, b) for a, b in zip(c_fmu, c_engine)) <= 1e-12
    assert len(set(c_engine)) >= (1 if name == "passive" else 2)


def test_fmu_sample_period_holds_the_coefficient(tmp_path):
    from fmpy import simulate_fmu

    fmu = export_fmu("sh", PARAMS, tmp_path / "sh.fmu", period_s=4e-3)
    t = np.arange(40) * 1e-3
    signal = np.zeros(40, dtype=[("time", float), ("relative_displacement", float),
                                 ("relative_velocity", float), ("body_velocity", float),
                                 ("body_acceleration", float)])
    signal["time"] = t
    signal["relative_velocity"] = 0.01 + 0.001 * np.arange(40)
    signal["body_velocity"] = 0.005
    result = simulate_fmu(str(fmu), stop_time=0.03, step_size=1e-3, output_interval=1e-3,
                          input=signal, output=["damping_coefficient"])
    c = result["damping_coefficient"][1:]
    p = pack_parameters(get_law("sh"), PARAMS)
    vr = signal["relative_velocity"]
    expected = [get_law("sh").kernel(0.0, vr[4 * (k // 4)], 0.005, 0.0, p) for k in range(30)]
    assert list(c) == expected and len(set(expected)) > 3


# -- export-fmu on the command line ---------------------------------------------------------

def test_export_fmu_cli_writes_a_valid_fmu(tmp_path, capsys):
    from fmpy.validation import validate_fmu

    out = tmp_path / "sh-add.fmu"
    assert main(["export-fmu", "--law", "sh-add", "--fsa", "2.5", "--period-s", "0.002",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert "fsa = 2.5000 Hz (given)" in printed.err and "wrote" in printed.out
    assert validate_fmu(str(out)) == []


def test_export_fmu_reads_params_toml(tmp_path):
    from fmpy import read_model_description

    toml = tmp_path / "p.toml"
    toml.write_text("[damper]\ncmax = 40000.0\n[control]\nfc_hz = 2.25\n")
    out = tmp_path / "sh-dv.fmu"
    assert main(["export-fmu", "--law", "sh-dv", "--params", str(toml), "--out", str(out)]) == 0
    start = {v.name: float(v.start) for v in read_model_description(str(out)).modelVariables
             if v.causality == "parameter"}
    assert start == {"sample_period": 1e-3, "cmin": 3333.0, "cmax": 40000.0, "csky": 50000.0,
                     "secondary_stiffness": 9.0e5, "fc_hz": 2.25}


@pytest.mark.slow  # a subprocess
@pytest.mark.parametrize("argv,env,message", [
    (["--law", "nope"], {}, "unknown law 'nope'"),
    (["--law", "sh", "--cmin", "60000"], {}, "cmin must not exceed cmax"),
    (["--law", "sh", "--params", "/nonexistent/p.toml"], {}, "p.toml"),
    (["--law", "sh", "--period-s", "0"], {}, "--period-s"),
    (["--law", "new-sh", "--alpha", "1,2", "--alpha-thresholds", "0.1,0.2"], {},
     "alpha_thresholds_m_s must have one value fewer"),
    (["--law", "sh"], {"CC": "/nonexistent/raildamp-cc"},
     "no C compiler: looked for '/nonexistent/raildamp-cc'"),
    (["--law", "sh"], {"PATH": "/nonexistent", "CC": ""}, "no C compiler: looked for 'cc'"),
    (["--law", "modal-sh"], {}, "law 'modal-sh' has no C implementation"),
])
def test_export_fmu_refuses_with_one_line_and_no_file(tmp_path, argv, env, message):
    out = tmp_path / "law.fmu"
    full_env = {**os.environ, **env}
    done = subprocess.run([sys.executable, "-m", "raildamp", "export-fmu", *argv, "--out", str(out)],
                          capture_output=True, text=True, env=full_env)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("raildamp export-fmu: error: ")
    assert message in done.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("out,message", [
    ("", "empty path"),
    ("missing/law.fmu", "folder"),
    ("law.zip", "--out must end in .fmu"),
])
def test_export_fmu_refuses_an_output_it_cannot_write(tmp_path, monkeypatch, capsys, out,
                                                      message):
    monkeypatch.chdir(tmp_path)
    assert main(["export-fmu", "--law", "sh", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert list(tmp_path.iterdir()) == []  # no folder made, nothing written
