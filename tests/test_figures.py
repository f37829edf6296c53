"""Every figure raildamp draws renders without overlapping text (where matplotlib can tell:
the window extents of every text artist, legends included, after a draw)."""

from __future__ import annotations

import numpy as np
import pytest

from figure_checks import text_problems
from raildamp.parameters import ParameterSet

FREQS = (0.1, 0.5, 1.0, 1.5, 2.0, 4.0, 6.2, 6.6, 7.0, 10.0, 14.6, 20.0)


@pytest.fixture(scope="module")
def tiny_reproduction():
    from raildamp.studies.reproduce import StudySettings, run_reproduction

    settings = StudySettings(mode="custom", frequency_hz=FREQS, duration=4.0)
    return run_reproduction(ParameterSet(), settings)


@pytest.fixture(scope="module")
def report_figures(tiny_reproduction):
    from raildamp.studies.report_figures import _FigureData, _make_figures

    return dict(_make_figures(tiny_reproduction, log_frequency=False, data=_FigureData()))


def test_the_report_draws_every_listed_figure(report_figures):
    from raildamp.studies.report import FIGURES

    assert set(report_figures) == {fid for fid, _, _ in FIGURES}


@pytest.mark.parametrize("fig_id", ["fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8",
                                    "fig9", "damping", "sensitivity"])
def test_report_figure_text_does_not_overlap(report_figures, fig_id):
    assert text_problems(report_figures[fig_id]) == []


def test_the_damping_figure_shows_the_stroke(report_figures):
    axes = report_figures["damping"].axes
    assert len(axes) == 4
    assert "stroke" in axes[2].get_title(loc="left") and "[mm]" in axes[2].get_ylabel()


def test_report_figures_on_log_axes_do_not_overlap(tiny_reproduction):
    from raildamp.studies.report_figures import _FigureData, _make_figures

    for fig_id, fig in _make_figures(tiny_reproduction, log_frequency=True, data=_FigureData()):
        assert text_problems(fig) == [], fig_id


@pytest.fixture(scope="module")
def small_ride():
    from raildamp.studies.ride import run_ride

    return run_ride(["passive", "sh", "new-sh-dv"], [120.0, 200.0], duration=12.0, settle=2.0,
                    seed=3)


def test_ride_comfort_figure_has_no_raw_underscores_and_no_overlap(small_ride):
    from raildamp.plotting.ride import plot_comfort_vs_speed

    fig, _ = plot_comfort_vs_speed(small_ride)
    assert text_problems(fig) == []
    fig.canvas.draw()
    for t in fig.findobj(lambda a: hasattr(a, "get_text") and hasattr(a, "get_usetex")):
        text = t.get_text()
        if "$" not in text:
            assert "_" not in text, text  # a raw underscore would show as itself


def test_track_psd_figure_does_not_overlap():
    from raildamp.excitation import synthesize_irregularity
    from raildamp.plotting.ride import plot_track_psd

    track = synthesize_irregularity("german-low", length_m=2000.0, seed=1)
    fig, _ = plot_track_psd(track, "german-low", speed_kmh=200.0)
    assert text_problems(fig) == []


def test_convergence_figure_does_not_overlap():
    from raildamp.plotting.tuning import plot_convergence

    rng = np.random.default_rng(0)
    values = 0.3 - 0.05 * np.sort(rng.random(60))[::-1] + 0.01 * rng.random(60)
    fig, _ = plot_convergence(values, generation=np.repeat(np.arange(10), 6),
                              objective="mean transmissibility [-]", title="tune new-sh-dv")
    assert text_problems(fig) == []


def test_study_figures_have_units_log_frequency_and_no_overlap():
    from raildamp.studies.grid_study import run_study, study_from_dict, study_plots

    cfg = study_from_dict({
        "study": {"name": "f", "laws": ["passive", "sh"]},
        "frequencies": {"freqs": [1.0, 3.0, 14.6]}, "simulation": {"duration": 1.0},
        "vary": {"carbody_mass": {"relative": [0.7, 1.0, 1.3]}, "cmax": [3e4, 5e4]}})
    plots = study_plots(run_study(cfg))
    assert set(plots) == {"carbody_mass", "cmax", "frequency"}
    for name, (fig, ax) in plots.items():
        assert text_problems(fig) == [], name
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel(), name
    assert plots["cmax"][1].get_xlabel() == "cmax [N·s/m]"
    assert plots["cmax"][1].get_ylabel() == "transmissibility [-], mean over 1–14.6 Hz"
    assert plots["frequency"][1].get_yscale() == "log"
    assert "cmax = 50000 N·s/m" in plots["carbody_mass"][1].get_title()
