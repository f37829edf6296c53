"""Shared fixtures. Tests run with MPLBACKEND=Agg and warnings as errors (pyproject)."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402

from raildamp.parameters import ParameterSet  # noqa: E402


@pytest.fixture(scope="session")
def paper_params() -> ParameterSet:
    """The paper's parameters with the selector frequencies of the check simulation."""
    return ParameterSet().replace(fc_hz=1.74, fcn_hz=1.74)
