"""Ride study on a random track: ``raildamp track``, ``raildamp ride``, random-input H1.

Reference values and conventions: docs/ride-comfort.md.
"""

from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from raildamp.cli import main
from raildamp.control import PAPER_LAWS
from raildamp.errors import ParameterError, StepSizeError, UnknownNameError
from raildamp.excitation import read_irregularity_csv, synthesize_irregularity
from raildamp.excitation.spectra import get_spectrum
from raildamp.metrics.comfort import en12299_lateral, sperling_wz, weighted_rms
from raildamp.models import QuarterLateralModel
from raildamp.studies import ride as ride_mod
from raildamp.studies.ride import RIDE_COLUMNS, random_input_transmissibility, run_ride
from raildamp.studies.selector import PAPER_SELECTOR_FREQUENCIES_HZ

FIRST_COLUMNS = ["law", "speed_kmh", "rms_acceleration_m_s2", "wd_rms_m_s2", "sperling_wz",
                 "en12299_lateral"]


def _cli(argv, capsys):
    """Run ``raildamp argv`` in-process: (exit code, stdout, stderr)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _rows(text: str) -> list[dict]:
    return list(csv.DictReader(io.StringIO(text)))


# ----------------------------------------------------------------------- raildamp track


def test_track_cli_writes_profile_and_plot(tmp_path, capsys):
    out = tmp_path / "irr.csv"
    code, stdout, err = _cli(["track", "--spectrum", "german-low", "--speed-kmh", 200,
                              "--length", 2000, "--seed", 3, "--out", out, "--plot"], capsys)
    assert code == 0, err
    assert stdout == ""
    lines = out.read_text().splitlines()
    assert lines[0] == "position_m,alignment_m"
    assert len(lines) == 1 + 8001  # 0 ... 2000 m every 0.25 m
    prof = read_irregularity_csv(out)
    assert prof.position_m[-1] == 2000.0
    # the seeded profile is the library's
    ref = synthesize_irregularity("german-low", length_m=2000, dx_m=0.25, seed=3)
    np.testing.assert_array_equal(prof.irregularity_m, ref.irregularity_m)
    png = tmp_path / "irr.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "seed 3" in err and "0.463 to 55.56 Hz" in err and "rms" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["irr.csv", "irr.png"]


def test_track_cli_stdout_equals_file_and_is_seeded(tmp_path, capsys):
    args = ["track", "--spectrum", "fra-4", "--length", 300, "--seed", 11]
    code, stdout, _ = _cli(args, capsys)
    assert code == 0
    code, again, _ = _cli(args, capsys)
    assert again == stdout
    code, other, _ = _cli(args[:-1] + [12], capsys)
    assert other != stdout
    path = tmp_path / "p.csv"
    assert _cli(args + ["--out", path], capsys)[0] == 0
    assert path.read_text() == stdout
    assert stdout.splitlines()[0] == "position_m,alignment_m"


def test_track_cli_other_component_and_list(capsys):
    code, out, _ = _cli(["track", "--spectrum", "china-hsr", "--component", "vertical",
                         "--length", 150, "--seed", 1, "--method", "ifft"], capsys)
    assert code == 0 and out.splitlines()[0] == "position_m,vertical_m"
    code, out, _ = _cli(["track", "--list"], capsys)
    assert code == 0
    for name in ("german-low", "german-high", "china-hsr", *(f"fra-{i}" for i in range(1, 7))):
        assert name in out


# ------------------------------------------------------------------------ raildamp ride

RIDE_SMALL = ["ride", "--law", "passive,new-sh", "--speed-kmh", "160,250", "--duration", 20,
              "--settle", 5, "--seed", 1]


def test_ride_cli_csv_columns_and_plot(tmp_path, capsys):
    out = tmp_path / "ride.csv"
    code, stdout, err = _cli(RIDE_SMALL + ["--out", out, "--plot"], capsys)
    assert code == 0, err
    assert stdout == ""
    text = out.read_text()
    header = text.splitlines()[0].split(",")
    assert header[:6] == FIRST_COLUMNS
    assert list(RIDE_COLUMNS) == FIRST_COLUMNS
    rows = _rows(text)
    assert [(r["law"], float(r["speed_kmh"])) for r in rows] == [
        ("passive", 160.0), ("passive", 250.0), ("new-sh", 160.0), ("new-sh", 250.0)]
    for r in rows:
        assert float(r["en12299_lateral"]) == pytest.approx(6 * float(r["a_yp95_m_s2"]),
                                                            rel=1e-9)
        assert 0 < float(r["wd_rms_m_s2"]) < float(r["rms_acceleration_m_s2"])
        assert 1.0 < float(r["sperling_wz"]) < 5.0
    assert (tmp_path / "ride.png").read_bytes()[:4] == b"\x89PNG"
    assert "best new-sh" in err and "below passive" in err


def test_ride_cli_reproducible_and_stdout(capsys):
    code, first, _ = _cli(RIDE_SMALL, capsys)
    assert code == 0
    code, second, _ = _cli(RIDE_SMALL, capsys)
    assert second == first
    code, other, _ = _cli(RIDE_SMALL[:-1] + ["2"], capsys)
    assert other.splitlines()[0] == first.splitlines()[0] and other != first


def test_ride_cli_json_records_provenance(tmp_path, capsys):
    out = tmp_path / "ride.json"
    code, _, err = _cli(["ride", "--law", "all", "--speed-kmh", 200, "--duration", 10,
                         "--settle", 2, "--seed", 5, "--method", "ifft", "--out", out], capsys)
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert [r["law"] for r in doc["rows"]] == list(PAPER_LAWS)
    trk = doc["settings"]["track"]
    assert (trk["track_spectrum"], trk["track_seed"], trk["track_method"]) == \
        ("german-low", 5, "ifft")
    assert trk["track_band_wavelength_m"] == [1.0, 120.0]
    assert "PARTIAL" in doc["columns"]["en12299_lateral"]
    assert doc["selector_frequencies"]["fc_hz"]["source"] == "cached"
    assert doc["parameters"]["control"]["fcn_hz"] == PAPER_SELECTOR_FREQUENCIES_HZ["fcn_hz"]
    assert len(doc["cc_y_m_s2"]["window_start_s"]) == 1  # (10 - 2) s holds one 5 s window
    assert "raildamp" in doc["provenance"]


def test_ride_cli_measured_csv_track(tmp_path, capsys):
    prof = tmp_path / "measured.csv"
    assert _cli(["track", "--spectrum", "german-high", "--length", 800, "--dx", 0.1,
                 "--seed", 9, "--out", prof], capsys)[0] == 0
    code, out, err = _cli(["ride", "--law", "passive", "--track", prof, "--speed-kmh", 100,
                           "--duration", 20, "--settle", 5], capsys)
    assert code == 0, err
    assert len(_rows(out)) == 1
    assert "measured" in err
    assert "seed" not in err  # a measured profile has none
    assert "1 law × 1 speed × 20 s" in err


def test_ride_stderr_names_passive_once_and_seeds_are_32_bit(tmp_path, capsys):
    code, _, err = _cli(["ride", "--law", "passive,new-sh-dv", "--speed-kmh", "160,200",
                         "--duration", 12, "--settle", 2, "--out", tmp_path / "r.csv"], capsys)
    assert code == 0, err
    winners = [line for line in err.splitlines() if ": best " in line]
    assert len(winners) == 8  # 4 indices × 2 speeds
    for line in winners:
        assert line.count("below passive") <= 1, line
    seed = int(err.split("seed ")[1].split(",")[0])  # drawn from fresh entropy
    assert 0 <= seed < 2**32
    assert "2 laws × 2 speeds × 12 s" in err


# Each bad input: one line on stderr, exit 2, nothing written.
BAD = [
    (["track", "--spectrum", "german-lo", "--length", 100], "did you mean 'german-low'"),
    (["track", "--spectrum", "german-low", "--speed-kmh", 0], "must lie in (0, 1000] km/h"),
    (["track", "--spectrum", "german-low", "--speed-kmh", -50], "must lie in (0, 1000] km/h"),
    (["track", "--spectrum", "german-low", "--wavelength-min", 50, "--wavelength-max", 3],
     "inverted wavelength window"),
    (["track", "--spectrum", "german-low", "--method", "fft"], "did you mean 'ifft'"),
    (["track", "--spectrum", "german-low", "--plot"], "needs --out"),
    (["track", "--spectrum", "german-low", "--out", "x.txt"], "must end in .csv"),
    (["track"], "--spectrum NAME is required"),
    (["track", "--spectrum", "german-low", "--length", 10],
     "--length 10 m is shorter than the longest wavelength (--wavelength-max 120 m)"),
    (["ride", "--track", "german-lo"], "did you mean 'german-low'"),
    (["ride", "--speed-kmh", "160,0"], "must lie in (0, 1000] km/h, got 0"),
    (["ride", "--speed-kmh", "-160"], "must lie in (0, 1000] km/h, got -160"),
    (["ride", "--wavelength-min", 120, "--wavelength-max", 1], "inverted wavelength window"),
    (["ride", "--law", "new-shh"], "did you mean 'new-sh'"),
    (["ride", "--track", "missing.csv"], "cannot read"),
    (["ride", "--out", "ride.txt"], "must end in .csv or .json"),
    (["ride", "--plot", "ride.jpg", "--out", "r.csv"], "must end in .png"),
    (["ride", "--speed-kmh", 400], "fewer than 10 steps per period"),
    (["ride", "--dt", 0.01], "W_d filter needs"),
    (["ride", "--duration", 12, "--settle", 10], "at least one 5 s EN 12299 window"),
]


@pytest.mark.parametrize(("argv", "message"), BAD, ids=[" ".join(map(str, a)) for a, _ in BAD])
def test_bad_input_refused_cleanly(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = _cli(argv + (["--out", "o.csv"] if "--out" not in argv and
                                  "--plot" not in argv and argv != ["track"] else []),
                          capsys)
    assert code == 2
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert out == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow  # a subprocess
def test_bad_input_in_a_real_process_has_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "raildamp", "ride", "--track", "germanlow"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.startswith("raildamp ride: error: unknown track spectrum")
    assert proc.stderr.count("\n") == 1 and proc.stdout == ""


def test_csv_track_with_seed_refused(tmp_path, capsys):
    prof = tmp_path / "p.csv"
    synthesize_irregularity("german-low", length_m=600, dx_m=0.25, seed=1).to_csv(prof)
    code, _, err = _cli(["ride", "--track", prof, "--seed", 1, "--speed-kmh", 100,
                         "--duration", 10, "--settle", 2], capsys)
    assert code == 2 and "--seed applies to a synthesized track" in err


# ---------------------------------------------------------------------- the study (API)


@pytest.fixture(scope="module")
def small_ride():
    return run_ride(["passive", "sh", "new-sh-dv"], [120.0, 200.0], duration=30.0,
                    settle=5.0, seed=7)


def test_ride_metrics_match_independent_computation(small_ride):
    """Re-derive every index of one scenario from the engine's history."""
    from raildamp.excitation import SampledInput
    from raildamp.simulate import simulate

    r = small_ride
    trk = r.track
    exc = SampledInput([trk.signal_at_speed(speed_m_s=200.0 / 3.6)], max_frequency_hz=56.0)
    sim = simulate(["sh"], exc, duration=30.0, settle=5.0, history_every=1)
    a = sim.history_of("sh")["a1_m_s2"]
    fs, k0 = 1000.0, 5000
    j, i = 1, r.index("sh")
    assert r.metric("rms_acceleration_m_s2")[i, j] == pytest.approx(
        float(np.sqrt(np.mean(a[k0:] ** 2))), rel=1e-9)
    assert r.metric("rms_acceleration_m_s2")[i, j] == pytest.approx(
        sim.rms_acceleration_m_s2[0, 0], rel=1e-12)
    en = en12299_lateral(a, fs, discard_s=5.0)
    assert r.metric("en12299_lateral")[i, j] == pytest.approx(en.n_mv_lateral, rel=1e-12)
    assert r.metric("sperling_wz")[i, j] == pytest.approx(
        sperling_wz(a[k0:], fs, direction="lateral"), rel=1e-12)
    # W_d r.m.s. after settle lies close to the whole-record one (same filter)
    assert r.metric("wd_rms_m_s2")[i, j] == pytest.approx(weighted_rms(a, fs), rel=0.05)
    assert r.cc_y_m_s2.shape == (3, 2, 5)  # (30 - 5) s / 5 s
    np.testing.assert_allclose(r.window_start_s, [5, 10, 15, 20, 25])


def test_ride_semi_active_beats_passive_and_winners(small_ride):
    r = small_ride
    wd = r.metric("wd_rms_m_s2")
    assert np.all(wd[r.index("new-sh-dv")] < wd[r.index("passive")])
    assert np.all(np.diff(wd[r.index("passive")]) > 0)  # faster is rougher
    win = r.winners("wd_rms_m_s2")
    assert [w["speed_kmh"] for w in win] == [120.0, 200.0]
    for j, w in enumerate(win):
        assert w["value"] == pytest.approx(wd[:, j].min())
        assert w["best"] == r.laws[int(np.argmin(wd[:, j]))]
        assert w["margin_pct"] > 0 and w["vs_baseline_pct"] > 0
    table = r.format_table()
    assert table.splitlines()[0].startswith("| law | speed_kmh | rms_acceleration_m_s2")
    assert len(table.splitlines()) == 2 + 6
    # the track seen: same at every speed, near the German-low band r.m.s.
    np.testing.assert_allclose(r.metric("track_rms_m")[0], r.metric("track_rms_m")[2])
    assert r.track.target_rms_m * 1e3 == pytest.approx(1.86, rel=0.03)


def test_ride_seeded_reproducibility():
    kw = dict(duration=10.0, settle=2.0)
    a = run_ride(["sh"], [160.0], seed=3, **kw)
    b = run_ride(["sh"], [160.0], seed=3, **kw)
    c = run_ride(["sh"], [160.0], rng=np.random.default_rng(3), **kw)
    assert a.to_csv_text() == b.to_csv_text()
    assert c.to_csv_text() == a.to_csv_text()  # same stream, seed just not recorded
    assert a.settings["track"]["track_seed"] == 3 and c.settings["track"]["track_seed"] is None
    d = run_ride(["sh"], [160.0], seed=4, **kw)
    assert d.to_csv_text() != a.to_csv_text()


def test_ride_measured_profile_matches_exact_profile(tmp_path):
    """A profile written to CSV, read back and band-limited gives the same comfort."""
    tr = synthesize_irregularity("german-low", length_m=800.0, dx_m=0.1, seed=4)
    tr.to_csv(tmp_path / "m.csv")
    measured = read_irregularity_csv(tmp_path / "m.csv")
    kw = dict(duration=15.0, settle=3.0)
    a = run_ride(["passive"], [160.0], track=tr, **kw)
    b = run_ride(["passive"], [160.0], track=measured, **kw)
    assert b.track.method == "measured" and b.track.band_wavelength_m == (1.0, 120.0)
    for name in ("rms_acceleration_m_s2", "wd_rms_m_s2", "sperling_wz", "en12299_lateral"):
        assert b.metric(name)[0, 0] == pytest.approx(a.metric(name)[0, 0], rel=0.01), name


def test_band_limit_removes_out_of_band_content():
    """Brick-wall band of a non-periodic record: in-band wave kept, others removed."""
    from raildamp.excitation import TrackIrregularity

    x = np.arange(0.0, 2000.0, 0.1)
    inside = 1e-4 * np.sin(2 * np.pi * x / 10.3)
    y = inside + 1e-3 * np.sin(2 * np.pi * x / 417.0 + 0.3) \
        + 1e-5 * np.sin(2 * np.pi * x / 0.53) + 2e-4 + 1e-7 * x
    out = ride_mod.band_limit_profile(TrackIrregularity(position_m=x, irregularity_m=y))
    assert out.band_wavelength_m == (1.0, 120.0) and out.method == "measured"
    np.testing.assert_array_equal(out.position_m, x)
    err = out.irregularity_m - inside
    # leakage of the 1 mm, 417 m wave: ~2e-5 m, largest at the ends
    assert np.sqrt(np.mean(err**2)) < 0.25 * np.sqrt(np.mean(inside**2))
    assert np.max(np.abs(err[1200:-1200])) < 3e-5
    basis = np.column_stack([np.sin(2 * np.pi * x / 0.53), np.cos(2 * np.pi * x / 0.53)])
    short = np.linalg.lstsq(basis, out.irregularity_m, rcond=None)[0]
    assert np.hypot(*short) < 1e-7  # the 0.53 m wave (1e-5 m) is gone
    with pytest.raises(ParameterError, match="two sample steps"):
        ride_mod.band_limit_profile(TrackIrregularity(position_m=x, irregularity_m=y),
                                    wavelength_min_m=0.15)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [({"speed_kmh": [160.0, 0.0]}, ParameterError, r"speed_kmh must lie in \(0, 1000\] km/h"),
     ({"speed_kmh": -10.0}, ParameterError, "must lie in"),
     ({"speed_kmh": []}, ParameterError, "1-D list"),
     ({"track": "german-lo"}, UnknownNameError, "did you mean 'german-low'"),
     ({"wavelength_min_m": 50.0, "wavelength_max_m": 20.0}, ParameterError, "inverted"),
     ({"wavelength_min_m": 0.0}, ParameterError, "finite and > 0"),
     ({"dt": 0.01}, ParameterError, "200 Hz"),
     ({"settle": 9.0}, ParameterError, "5 s EN 12299 window"),
     ({"speed_kmh": 500.0}, StepSizeError, "steps per period"),
     ({"laws": ["skyhook"]}, UnknownNameError, "unknown law"),
     ({"track": get_spectrum("german-low", "vertical")}, ParameterError, "alignment")],
)
def test_ride_bad_input_refused(kwargs, error, match):
    args = {"laws": ["passive"], "speed_kmh": 160.0, **kwargs}
    with pytest.raises(error, match=match):
        run_ride(args.pop("laws"), args.pop("speed_kmh"), duration=12.0,
                 **{"settle": 2.0, **args})


def test_given_profile_too_short_or_with_seed_refused():
    tr = synthesize_irregularity("german-low", length_m=200.0, dx_m=0.25, seed=1)
    with pytest.raises(ParameterError, match="ride needs"):
        run_ride(["passive"], 160.0, track=tr, duration=10.0, settle=2.0)
    with pytest.raises(ParameterError, match="seed/rng apply"):
        run_ride(["passive"], 10.0, track=tr, duration=10.0, settle=2.0, seed=1)


# ------------------------------------------------------------------ random-input H1


@pytest.fixture(scope="module")
def passive_h1():
    """Passive law on German-low track at 200 km/h: 200 s, seed 2, 0.5-20 Hz."""
    return random_input_transmissibility(["passive"], speed_kmh=200.0, duration=200.0,
                                         settle=10.0, seed=2, band_hz=(0.5, 20.0))


def test_engine_h1_of_passive_matches_closed_form(passive_h1):
    """H1 of y1 over yw from the engine against Y1/Yw of the linear model.

    Closed form (QuarterLateralModel.frequency_response), the ODE:
        mc ÿ1 + cs (ẏ1 − ẏ2) + ks (y1 − y2) = 0
        mb ÿ2 − cs (ẏ1 − ẏ2) − ks (y1 − y2) + kp (y2 − yw) = 0
    Tolerance: 2 % where γ² >= 0.99 (97 % of the band); 8 % everywhere (at the carbody
    resonance the Hann leakage lowers γ² to ~0.95 and the random error of 24 averages is
    ~4 %); median error below 0.5 %; phase within 0.1 rad.
    """
    h = passive_h1.of("passive")
    exact = QuarterLateralModel().frequency_response(h.frequency_hz)
    err = np.abs(h.magnitude / np.abs(exact) - 1.0)
    good = h.coherence >= 0.99
    assert good.mean() > 0.9
    assert np.max(err[good]) < 0.02
    assert np.max(err) < 0.08
    assert np.median(err) < 0.005
    assert np.max(np.abs(np.angle(h.response / exact))) < 0.1
    assert h.coherence.min() > 0.9


def test_engine_h1_of_passive_matches_stepped_sine(passive_h1):
    """Random-input H1 against the stepped-sine curve of run_sweep (steady state)."""
    from raildamp.studies import run_sweep

    h = passive_h1.of("passive")
    freqs = np.array([0.8, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 18.0])
    sweep = run_sweep(["passive"], freqs, duration=30.0, settle=20.0)
    stepped = sweep.result.transmissibility[0]
    np.testing.assert_allclose(stepped, np.abs(QuarterLateralModel().frequency_response(freqs)),
                               rtol=1e-4)
    h1 = np.interp(freqs, h.frequency_hz, h.magnitude)
    np.testing.assert_allclose(h1, stepped, rtol=0.03)


def test_h1_of_semi_active_law_is_below_passive_at_resonance():
    r = random_input_transmissibility(["passive", "sh"], speed_kmh=160.0, duration=60.0,
                                      seed=1, band_hz=(0.5, 5.0), nperseg=8192)
    p, s = r.of("passive"), r.of("sh")
    near = (p.frequency_hz > 1.2) & (p.frequency_hz < 1.8)
    assert np.max(s.magnitude[near]) < 0.8 * np.max(p.magnitude[near])


# ------------------------------------------------------------------------ plotting


def test_plots_return_figure_and_axes(small_ride):
    from raildamp.plotting.ride import plot_comfort_vs_speed, plot_track_psd

    fig, axes = plot_comfort_vs_speed(small_ride)
    assert len(axes) == 3 and len(axes[0].lines) == 3
    np.testing.assert_array_equal(axes[1].lines[0].get_xdata(), [120.0, 200.0])
    np.testing.assert_array_equal(axes[1].lines[2].get_ydata(),
                                  small_ride.metric("sperling_wz")[2])
    with pytest.raises(UnknownNameError, match="did you mean 'wd_rms_m_s2'"):
        plot_comfort_vs_speed(small_ride, metrics=["wd_rms"])
    tr = synthesize_irregularity("german-low", length_m=500.0, dx_m=0.25, seed=1)
    fig, ax = plot_track_psd(tr)
    fig.canvas.draw()
    assert "rms" in ax.get_title() and len(ax.lines) >= 3
    fig, ax = plot_track_psd(tr, "german-high", speed_kmh=250.0)
    fig.canvas.draw()
    with pytest.raises(ParameterError, match="speed_kmh"):
        plot_track_psd(tr, speed_kmh=0.0)


def test_track_covers_the_ride():
    """km/h in, m/s inside: the driven positions reach V·duration."""
    r = run_ride(["passive"], [90.0], duration=10.0, settle=2.0, seed=1)
    assert r.track.length_m >= 90.0 / 3.6 * 10.0
    assert math.isclose(r.settings["dt_s"], 1e-3)


def test_ride_warns_when_the_ride_is_shorter_than_the_longest_wavelength(capsys):
    code, _, err = _cli(["ride", "--law", "passive", "--speed-kmh", "40", "--duration", 8,
                         "--settle", 2, "--seed", 1], capsys)
    assert code == 0, err
    assert ("warning: at 40 km/h the 8 s ride covers 88.89 m, less than the longest "
            "wavelength 120 m") in err
    code, _, err = _cli(["ride", "--law", "passive", "--speed-kmh", "200", "--duration", 8,
                         "--settle", 2, "--seed", 1], capsys)
    assert code == 0 and "warning" not in err
