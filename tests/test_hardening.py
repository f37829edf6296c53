"""Hostile input on every command: one line on stderr, exit code 2, nothing half-written.

The table below is what a new user can do wrong (issue 13): paths that cannot be written,
sizes that cannot fit, files that are not what they claim. Each case must be refused
before any output exists. The rest of the module covers the classes behind the table:
OS errors while writing, interrupts, checkpoints, folder locks, folder manifests, the
CSV writer and long rides.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import pickle
import signal
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from raildamp.cli import main

STUDY = '[study]\nlaws = ["passive"]\n[frequencies]\nfreqs = [1.0, 6.6]\n' \
        '[simulation]\nduration = 1.0\n[vary]\ncmax = [3e4, 5e4]\n'
FAST = ["--freqs", "1", "--duration", "1"]


class _Pwned:
    """A pickle that creates a file when loaded (an old checkpoint.pkl must never be)."""

    def __reduce__(self):
        return (Path.touch, (Path("pwned"),))


@pytest.fixture
def hostile(tmp_path, monkeypatch):
    """A working folder with the props of the table; returns a snapshot function."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.csv").mkdir()  # a folder named like a file
    (tmp_path / "afile").write_text("not a folder\n")
    (tmp_path / "bin.toml").write_bytes(b"\x00\xff\xfe\x80binary")
    (tmp_path / "bool.toml").write_text("[vehicle]\ncarbody_mass = true\n")
    (tmp_path / "esc.toml").write_text('[study]\nname = "../../escape"\nlaws = ["sh"]\n')
    (tmp_path / "ok.toml").write_text(STUDY)
    old = tmp_path / "old"
    old.mkdir()
    (old / "checkpoint.pkl").write_bytes(pickle.dumps(_Pwned()))

    def snapshot():
        return sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))

    return snapshot


HOSTILE = [
    # outputs that cannot be written, checked before computing (item 1)
    (["sweep", "--law", "sh", *FAST, "--out", "x.csv"], "cannot write x.csv: is a folder"),
    (["sweep", "--law", "sh", *FAST, "--out", "afile/x.csv"], "'afile' is not a folder"),
    (["sweep", "--law", "sh", *FAST, "--out", "nodir/x.csv"], "folder 'nodir' does not exist"),
    (["sweep", "--law", "sh", *FAST, "--out", ""], "cannot write '': empty path"),
    (["track", "--spectrum", "german-low", "--out", "x.csv"], "cannot write x.csv: is a folder"),
    (["track", "--spectrum", "german-low", "--out", "t.csv", "--plot", "afile/p.png"],
     "cannot write afile/p.png"),
    (["track", "--spectrum", "german-low", "--out", ""], "empty path"),
    (["ride", "--duration", "20", "--out", "nodir/r.csv"], "folder 'nodir' does not exist"),
    (["ride", "--duration", "20", "--out", "r.csv", "--plot", "afile/r.png"],
     "cannot write afile/r.png"),
    (["reproduce", "--quick", "--out", "afile"], "cannot write afile: exists and is not a folder"),
    (["reproduce", "--quick", "--out", ""], "empty path"),
    (["reproduce", "--quick", "--out", "nodir/deeper"], "folder 'nodir' does not exist"),
    (["robustness", "--quick", "--out", "afile"], "cannot write afile: exists and is not a folder"),
    (["robustness", "--quick", "--out", ""], "empty path"),
    (["robustness", "--quick", "--out", "nodir/deeper"], "folder 'nodir' does not exist"),
    (["robustness", "--quick", "--dampers", "lag-7ms"], "unknown damper chain 'lag-7ms'"),
    (["robustness", "--quick", "--sensors", "typical"], "unknown sensor chain 'typical'"),
    (["robustness", "--quick", "--dampers", "ideal,"], "expected comma-separated names"),
    (["robustness", "--quick", "--seed", "-1"], "--seed: expected a whole number from 0"),
    (["study", "ok.toml", "--out", "afile"], "exists and is not a folder"),
    (["study", "ok.toml", "--out", "nodir/s"], "does not exist"),
    (["tune", "--law", "new-sh", "--out", "afile"], "exists and is not a folder"),
    (["tune", "--law", "new-sh", "--out", "nodir/t"], "does not exist"),
    (["bench", "--json", "nodir/b.json"], "does not exist"),
    # other unhandled exceptions (item 2)
    (["sweep", "--params", "bin.toml"], "not UTF-8 text"),
    (["study", "bin.toml"], "not UTF-8 text"),
    (["tune", "--law", "new-sh", "--dask", "bogus://x", "--out", "tb"],
     "cannot connect to the Dask scheduler"),
    (["tune", "--law", "new-sh", "--seed", "99999999999999999999", "--out", "ts"],
     "--seed must be a whole number from 0 to 2**32 - 1"),
    # sizes that cannot fit (item 3)
    (["tune", "--law", "new-sh", "--popsize", "100000000", "--budget", "100000000"],
     "of memory, above the limit"),
    (["track", "--spectrum", "german-low", "--components", "100000000"], "or add --force"),
    (["track", "--spectrum", "german-low", "--length", "1e15"], "of memory, above the limit"),
    (["sweep", "--dt", "1e-12", "--duration", "2"], "scenario-steps, above the limit"),
    (["sweep", "--count", "50000000"], "of memory, above the limit"),
    (["ride", "--duration", "1e9"], "of memory, above the limit"),
    (["ride", "--duration", "20000", "--dt", "1e-6", "--speed-kmh", "100,200,300"],
     "scenario-steps, above the limit"),
    # old pickle checkpoints are refused, not loaded (item 9)
    (["tune", "--law", "new-sh", "--count", "5", "--duration", "1", "--budget", "8",
      "--out", "old"], "a pickle: it is not loaded"),
    # a study name escaping the output folder (item 10)
    (["study", "esc.toml"], "[study] name must be a plain file name"),
    # smaller ones
    (["sweep", "--params", "bool.toml", "--law", "sh", *FAST], "got true (a boolean)"),
]


@pytest.mark.parametrize("argv, message", HOSTILE, ids=[" ".join(a)[:60] for a, _ in HOSTILE])
def test_hostile_input_is_one_line_exit_2_and_writes_nothing(hostile, capsys, argv, message):
    before = hostile()
    code = main(argv)
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith(f"raildamp {argv[0]}: error: ") and message in lines[0], lines[0]
    assert "Traceback" not in err and out == ""
    assert hostile() == before  # no output, no partial file, no temporary left
    assert not Path("pwned").exists()


def test_a_busy_tune_folder_is_refused_naming_the_holder(hostile, capsys):
    folder = Path("busy")
    folder.mkdir()
    fd = os.open(folder / "tune.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.write(fd, b"4242\n")
        code = main(["tune", "--law", "new-sh", "--count", "5", "--duration", "1",
                     "--budget", "8", "--out", "busy"])
    finally:
        os.close(fd)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "is in use by another raildamp tune (PID 4242)" in err[0]
    assert sorted(p.name for p in folder.iterdir()) == ["tune.lock"]


# -- OS errors while writing become one line (item 1) ---------------------------------------
def test_a_full_disk_while_writing_is_one_line_and_leaves_no_file(hostile, capsys, monkeypatch):
    import raildamp._io as io_module

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    before = hostile()
    monkeypatch.setattr(io_module.os, "fsync", full)
    code = main(["sweep", "--law", "sh", *FAST, "--out", "s.csv"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and err == ["raildamp sweep: error: cannot write s.csv: No space left on "
                                 "device"]
    assert hostile() == before


@pytest.mark.slow  # a subprocess
def test_stdout_on_a_full_disk_is_one_line_exit_2():
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "raildamp", "laws"], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr == "raildamp laws: error: cannot write <stdout>: No space left on device\n"


# -- interrupts (item 2) ---------------------------------------------------------------------
_INTERRUPT_AT_IMPORT = """
import sys
sys.argv = ["raildamp", "laws"]
class Interrupt:
    @staticmethod
    def find_spec(name, path=None, target=None):
        if name == "numba":
            raise KeyboardInterrupt
sys.meta_path.insert(0, Interrupt)
from raildamp.cli import main
sys.exit(main())
"""


@pytest.mark.slow  # a subprocess
def test_an_interrupt_during_start_up_is_one_line_exit_130():
    proc = subprocess.run([sys.executable, "-c", _INTERRUPT_AT_IMPORT], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 130 and proc.stderr == "raildamp: interrupted\n"


@pytest.mark.slow  # a subprocess
def test_an_interrupt_while_running_is_one_line_exit_130(tmp_path):
    out = tmp_path / "s.csv"
    # a test run started in the background inherits SIGINT ignored; the child must not
    proc = subprocess.Popen([sys.executable, "-m", "raildamp", "sweep", "--law", "all",
                             "--count", "400", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err == "raildamp: interrupted\n"
    assert list(tmp_path.iterdir()) == []


# SIGINT raised exactly when LLVM calls back into Python (llvmlite's object-cache hook) while
# numba compiles: the moment an interrupt used to be swallowed and the run to crash later
_INTERRUPT_IN_LLVM_CALLBACK = """
import signal, sys
def profile(frame, event, arg):
    if event == "call" and frame.f_code.co_name == "_raw_object_cache_notify":
        sys.setprofile(None)
        signal.raise_signal(signal.SIGINT)
"""


@pytest.mark.slow  # a subprocess compiling with an empty cache
def test_an_interrupt_inside_an_llvm_callback_is_raised_after_it(tmp_path):
    script = _INTERRUPT_IN_LLVM_CALLBACK + """
from raildamp.cli import install_interrupt_handling
install_interrupt_handling()
sys.setprofile(profile)
import numba
@numba.njit
def f(x):
    return 2.0 * x
try:
    f(1.0)
    import time
    time.sleep(1.0)  # an interrupt still pending after the retry delay would be lost
    print("lost")
except KeyboardInterrupt as exc:
    import traceback
    where = [fr.name for fr in traceback.extract_tb(exc.__traceback__)]
    print("raised in", "llvmlite" if any("_raw_object" in n for n in where) else "python")
"""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    # a test run started in the background inherits SIGINT ignored; the child must not
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300, env=env,
                          preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "raised in python\n"
    assert proc.stderr == ""  # no "Exception ignored on calling ctypes callback"


@pytest.mark.slow  # a subprocess compiling the engine with an empty cache
def test_the_cli_interrupted_inside_an_llvm_callback_is_one_line_exit_130(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    script = _INTERRUPT_IN_LLVM_CALLBACK + f"""
sys.argv = ["raildamp", "sweep", "--law", "passive", "--count", "2", "--out",
            {str(out / "s.csv")!r}]
sys.setprofile(profile)
from raildamp.cli import entry_point
entry_point()
"""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, env=env,
                          preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert (proc.returncode, proc.stderr) == (130, "raildamp: interrupted\n")
    assert list(out.iterdir()) == []


# -- sizes (item 3) --------------------------------------------------------------------------
def test_size_limits_give_the_estimate_and_force_passes():
    from raildamp.errors import SizeError
    from raildamp.simulate.limits import MAX_SCENARIO_STEPS, check_size, memory_limit_bytes

    with pytest.raises(SizeError, match=r"needs about 2 TiB of memory"):
        check_size("x", memory_bytes=2 * 2 ** 40, hint="smaller")
    with pytest.raises(SizeError, match=r"2e\+11 scenario-steps"):
        check_size("x", scenario_steps=2 * MAX_SCENARIO_STEPS, hint="smaller")
    check_size("x", memory_bytes=2 * 2 ** 40, scenario_steps=1e20, hint="", force=True)
    check_size("x", memory_bytes=memory_limit_bytes() / 2, scenario_steps=1e9, hint="")


# -- the CSV writer is linear and exact (item 4) ---------------------------------------------
def test_the_csv_writer_matches_printf_exactly():
    from raildamp._csv import csv_text

    rng = np.random.default_rng(4)
    values = np.concatenate([
        rng.standard_normal(20_000) * 10.0 ** rng.integers(-300, 300, 20_000),
        rng.standard_normal(20_000) * 10.0 ** rng.integers(-6, 12, 20_000),
        [0.0, -0.0, np.nan, np.inf, -np.inf, 0.5, 1e-5, 1e-4, 9.9999999995, 9999999999.5,
         12345678905.0, 5e-324, 1.7976931348623157e308, 0.1, 14.6, 123456789.0]])
    labels = np.array(["sh", "passive"])[rng.integers(0, 2, values.size)]
    text = csv_text(["law", "v", "n"], [labels, values, np.arange(values.size)])
    expected = "law,v,n\n" + "".join(f"{a},{'%.10g' % v},{i}\n"
                                     for i, (a, v) in enumerate(zip(labels, values.tolist())))
    assert text == expected  # the compiled writer (120,000 cells)
    small = csv_text(["law", "v", "n"], [labels[:100], values[:100], np.arange(100)])
    assert small == "".join(expected.splitlines(keepends=True)[:101])  # Python's


def test_writing_rows_is_linear_in_their_number():
    from raildamp.simulate import _kernel as K
    from raildamp.simulate.result import SimulationResult

    def result(n):
        raw = np.random.default_rng(0).random((1, n, K.N_OUT)) + 1.0
        return SimulationResult(laws=("sh",), labels=("SH",),
                                case_labels={"frequency_hz": np.linspace(0.1, 20, n)}, raw=raw,
                                final_state=np.zeros((1, n, K.N_STATE)), history=None,
                                settings={}, parameters=({},), provenance={})

    result(100).to_csv_text()  # compile or load the writer
    timings = []
    for n in (50_000, 400_000):
        r = result(n)
        t0 = time.perf_counter()
        text = r.to_csv_text()
        timings.append(time.perf_counter() - t0)
        assert text.count("\n") == n + 1
    # quadratic would be 64x (it was: 100k rows 5.7 s, 400k rows 64 s); linear is 8x
    assert timings[1] < 20 * timings[0] + 0.5 and timings[1] < 10.0, timings
    rows = result(3).records()
    assert [r["frequency_hz"] for r in rows] == np.linspace(0.1, 20, 3).tolist()
    assert set(rows[0]) >= {"law", "frequency_hz", "transmissibility", "energy_j"}


# -- --check-dt (smaller ones) ---------------------------------------------------------------
def test_check_dt_warns_when_halving_the_step_moves_the_result(capsys):
    assert main(["sweep", "--law", "add", "--freqs", "6.6", "--cmax", "4e6", "--duration", "5",
                 "--check-dt"]) == 0
    err = capsys.readouterr().err
    assert "warning: --check-dt: at dt/2 = 0.0005 s the results move by up to" in err
    assert "use a smaller --dt" in err
    assert main(["sweep", "--law", "passive", "--freqs", "1,6.6", "--duration", "5",
                 "--check-dt"]) == 0
    assert "check-dt: at dt/2 = 0.0005 s the results agree within" in capsys.readouterr().err


# -- folders are one complete run or marked incomplete (item 6) ------------------------------
def test_a_study_rerun_removes_its_stale_plots_and_marks_an_unfinished_run(tmp_path,
                                                                          monkeypatch):
    pytest.importorskip("pyarrow")
    from raildamp.studies import study_outputs
    from raildamp.studies.grid_study import run_study, study_from_dict

    out = tmp_path / "s"
    out.mkdir()
    (out / "mine.txt").write_text("the user's own file\n")
    data = {"study": {"laws": ["passive"]}, "frequencies": {"freqs": [1.0, 6.6]},
            "simulation": {"duration": 1.0}, "vary": {"cmax": [3e4, 5e4]}}
    run_study(study_from_dict(data), out)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "complete" and "plots/cmax.png" in manifest["files"]
    data["vary"] = {"cmin": [2e3, 3e3]}
    run_study(study_from_dict(data), out)
    assert not (out / "plots" / "cmax.png").exists()  # stale plot of the first run: gone
    assert (out / "plots" / "cmin.png").exists() and (out / "mine.txt").exists()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(study_outputs, "study_plots", interrupted)  # where the writer reads it
    with pytest.raises(KeyboardInterrupt):
        run_study(study_from_dict(data), out)
    assert json.loads((out / "manifest.json").read_text())["status"] == "incomplete"
    assert (out / "mine.txt").exists()


# -- tune checkpoints are data (item 9) ------------------------------------------------------
def test_a_checkpoint_is_data_only_and_resumes_the_same_run(tmp_path):
    from raildamp.studies import objectives as O
    from raildamp.studies.tune import TuneConfig, build_search_space, read_checkpoint, run_tune

    space = build_search_space("new-sh", vary=["alpha"])
    objective = O.make_objective("mean-transmissibility", frequency_hz=(1.0, 6.6))
    sim = O.simulation_settings(duration=1.0)

    def config(budget):
        return TuneConfig(space, objective, budget=budget, popsize=4, seed=7, simulation=sim)

    run_tune(config(8), tmp_path / "a", plot=False)
    with np.load(tmp_path / "a" / "checkpoint.npz", allow_pickle=False) as z:
        assert set(z.files) >= {"state_json", "x", "objective"}
    state = read_checkpoint(tmp_path / "a" / "checkpoint.npz")
    assert state["generations"] == 2 and len(state["records"]) == 9
    resumed = run_tune(config(16), tmp_path / "a", plot=False)
    run_tune(config(16), tmp_path / "b", plot=False)  # the same run straight through
    assert resumed.resumed
    assert (tmp_path / "a" / "history.csv").read_bytes() == \
        (tmp_path / "b" / "history.csv").read_bytes()
    assert (tmp_path / "a" / "best.toml").read_bytes() == \
        (tmp_path / "b" / "best.toml").read_bytes()


# -- long rides (item 5) ---------------------------------------------------------------------
def test_ride_memory_does_not_grow_with_the_duration():
    from raildamp.studies.ride import run_ride

    run_ride(["passive"], [200.0], duration=20.0, settle=5.0, seed=1)  # compile, load
    peaks = []
    for duration in (150.0, 600.0):
        tracemalloc.start()
        run_ride(["passive"], [200.0], duration=duration, settle=10.0, seed=1)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # before: about 0.65 MB per simulated second (290 MB here); now the stored track profile
    # and the chunks' bookkeeping only (2.8 MB here). 600 s runs 5 chunks of 131 s, 150 s
    # one and a short one: a chunk's histories (12.6 MB) kept alive while the next chunk
    # runs (a view of them left in a loop variable) would show here
    assert peaks[1] - peaks[0] < 8e6, peaks


def test_the_uniform_grid_survives_position_rounding():
    from raildamp.excitation.track import _uniform_step

    t = 0.5 * np.arange(2 * 3_600_000 + 1) * 1e-3  # one hour at 1 ms, half steps
    x = 250.0 / 3.6 * t
    assert _uniform_step(x) == pytest.approx(250.0 / 3.6 * 0.5e-3)
    x[1000] += 1e-6
    assert _uniform_step(x) is None


@pytest.mark.slow
def test_a_one_hour_ride_runs_in_the_test_budget():
    from raildamp.studies.ride import run_ride

    t0 = time.perf_counter()
    r = run_ride(["passive"], [200.0], duration=3600.0, settle=10.0, seed=1)
    elapsed = time.perf_counter() - t0
    assert elapsed < 120.0, elapsed  # about 11 s on two cores; minutes before the fix
    assert r.cc_y_m_s2.shape == (1, 1, 718)
    assert 0.05 < r.metric("wd_rms_m_s2")[0, 0] < 1.0
