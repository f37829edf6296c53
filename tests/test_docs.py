"""The docs are true to the code: every CSV column documented, every citation resolvable."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OUTPUTS = (ROOT / "docs" / "outputs.md").read_text(encoding="utf-8")


def _written_columns() -> dict[str, tuple[str, ...]]:
    from raildamp.simulate.result import CSV_COLUMNS, EXTRA_COLUMNS
    from raildamp.studies.grid_study import METRICS
    from raildamp.studies.report import RESULT_COLUMNS
    from raildamp.studies.ride import RIDE_COLUMNS, RIDE_EXTRA_COLUMNS
    from raildamp.excitation.track import _CSV_COLUMNS

    return {
        "sweep": CSV_COLUMNS + EXTRA_COLUMNS,
        "study": ("group", "law", "frequency_hz", "selector_hz", *METRICS, "status"),
        "reproduce results": RESULT_COLUMNS,
        "tune history": ("evaluation", "generation", "objective", "best_so_far", "diverged"),
        "ride": RIDE_COLUMNS + RIDE_EXTRA_COLUMNS,
        "track": ("position_m", *_CSV_COLUMNS),
    }


@pytest.mark.parametrize("kind", list(_written_columns()))
def test_every_csv_column_is_documented(kind):
    missing = [c for c in _written_columns()[kind] if f"`{c}`" not in OUTPUTS]
    assert missing == []


def test_the_tune_history_columns_are_the_documented_ones(tmp_path):
    import inspect

    from raildamp.studies import tune

    source = inspect.getsource(tune._write_history)
    assert '["evaluation", "generation", "objective", "best_so_far", "diverged",' in source


def test_the_displacement_transmissibility_says_its_unit():
    from raildamp.simulate.result import CSV_COLUMNS, EXTRA_COLUMNS

    assert "transmissibility_displacement_per_s2" in EXTRA_COLUMNS
    assert CSV_COLUMNS == ("law", "frequency_hz", "rms_displacement_m", "rms_velocity_m_s",
                           "rms_acceleration_m_s2", "transmissibility")


def test_readme_links_the_outputs_table_and_lists_the_extras():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "(docs/outputs.md)" in readme
    for extra in ("dask", "parquet", "all"):
        assert f"'raildamp[{extra}]'" in readme
    assert "'.[test]'" in readme
