"""One output layout whatever kernel ran (``raildamp.simulate.columns``)."""

from __future__ import annotations

import numpy as np
import pytest

from raildamp.errors import SimulationError
from raildamp.excitation import Chirp, SteppedSine
from raildamp.simulate import simulate
from raildamp.simulate.columns import BASE_COLUMNS, OutputLayout
from raildamp.simulate.result import concat_rows

LAWS = ["passive", "sh", "new-sh"]


def test_both_kernels_write_the_same_columns_and_the_same_values():
    """Sampled evaluation: the quarter backend sums every output; its columns equal the
    generic kernel's, name by name."""
    exc = SteppedSine([1.0, 6.6, 14.6])
    kw = dict(duration=1.0, evaluation="sampled")
    quarter = simulate(LAWS, exc, **kw)
    generic = simulate(LAWS, exc, engine="generic", **kw)
    assert quarter.settings["engine"] == "quarter-kernel"
    assert quarter.layout == generic.layout and quarter.raw.shape == generic.raw.shape
    assert quarter.signals == ("y1_m", "v1_m_s", "a1_m_s2", "y2_m", "v2_m_s", "yw_m")
    np.testing.assert_allclose(quarter.raw, generic.raw, rtol=1e-10, atol=1e-14)
    for name in quarter.signals:
        np.testing.assert_allclose(quarter.signal_rms(name), generic.signal_rms(name),
                                   rtol=1e-10)
        np.testing.assert_allclose(quarter.signal_peak(name), generic.signal_peak(name),
                                   rtol=1e-10)
    np.testing.assert_allclose(quarter.damper_metric(0, "peak_stroke_m"),
                               generic.damper_metric("secondary", "peak_stroke_m"), rtol=1e-10)
    # the reference outputs' columns are the base ones
    np.testing.assert_array_equal(quarter.signal_rms("y1_m"), quarter.rms_displacement_m)


def test_the_sweeps_kernel_refuses_the_outputs_it_does_not_sum():
    r = simulate(LAWS, SteppedSine([1.0, 6.6]), duration=0.5)
    assert set(r.settings["unsummed_columns"]) == {"y2_m.sum_sq", "y2_m.max", "v2_m_s.sum_sq",
                                                   "v2_m_s.max", "yw_m.max"}
    with pytest.raises(SimulationError, match="did not sum 'y2_m'.*engine='generic'"):
        r.signal_rms("y2_m")
    with pytest.raises(SimulationError, match="'yw_m'"):
        r.signal_peak("yw_m")
    assert np.isfinite(r.signal_rms("yw_m")).all() and np.isfinite(r.signal_peak("a1_m_s2")).all()
    # any other input sums them
    chirp = simulate(LAWS, Chirp(0.5, 5.0, 1.0), duration=1.0)
    assert "unsummed_columns" not in chirp.settings
    assert np.isfinite(chirp.signal_rms("y2_m")).all()


def test_the_layout_names_every_column_and_merges_chunks_as_one_run():
    layout = OutputLayout(("a", "b"), ("front", "rear"))
    names = layout.names()
    assert len(names) == layout.width == len(BASE_COLUMNS) + 2 * 2 + 2 * 6
    assert names[layout.signal("b", "max")] == "b.max"
    assert names[layout.damper(1, "max_d")] == "rear.max_d"
    assert names[layout.base("fail_step")] == "fail_step"
    rng = np.random.default_rng(1)
    parts = [rng.random((2, 3, layout.width)) for _ in range(3)]
    for p in parts:
        p[..., layout.base("status")] = 0.0
        p[..., layout.base("fail_step")] = 0.0
    parts[1][0, 0, layout.base("status")] = 1.0
    parts[1][0, 0, layout.base("fail_step")] = 7.0
    parts[2][0, 0, layout.base("fail_step")] = 9.0
    whole = layout.merge(parts)
    peaks = layout.peaks()
    assert layout.signal("a", "max") in peaks and layout.base("max_y1") in peaks
    assert layout.base("sum_y1_sq") not in peaks
    np.testing.assert_allclose(whole[..., peaks], np.max([p[..., peaks] for p in parts], 0))
    sums = [i for i in range(layout.width) if i not in peaks
            and i not in (layout.base("status"), layout.base("fail_step"))]
    np.testing.assert_allclose(whole[..., sums], np.sum([p[..., sums] for p in parts], 0))
    assert whole[0, 0, layout.base("status")] == 1.0
    assert whole[0, 0, layout.base("fail_step")] == 7.0  # the first failure


def test_stacked_results_keep_their_outputs():
    exc = SteppedSine([1.0, 2.0])
    a = simulate(["sh"], exc, duration=0.2, damper="lag")
    b = simulate(["passive"], exc, duration=0.2, damper="lag")
    both = concat_rows([a, b])
    assert both.signals == a.signals and both.layout == a.layout
    np.testing.assert_array_equal(both.signal_rms("y2_m")[1], b.signal_rms("y2_m")[0])


def test_a_study_sizes_its_history_batches_without_the_engine_s_private_constants():
    """``studies/objectives.py`` asks the engine (``controller_history_bytes``) what a row's
    histories cost, instead of importing the kernel's lane and history constants."""
    from pathlib import Path

    from raildamp.simulate import _kernel as K
    from raildamp.simulate.limits import controller_history_bytes

    assert controller_history_bytes(1, 10) == 8.0 * K.LANES * 10 * K.N_HIST  # one padded block
    assert controller_history_bytes(K.LANES + 1, 10) == 2 * controller_history_bytes(1, 10)
    source = (Path(__file__).resolve().parents[1] / "src" / "raildamp" / "studies"
              / "objectives.py").read_text()
    assert "_kernel" not in source
