"""Dask: a real LocalCluster of 2 worker processes gives exactly the local numbers."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("distributed")

from raildamp.parameters import ParameterSet  # noqa: E402
from raildamp.studies import objectives as O  # noqa: E402
from raildamp.studies.distributed import (DaskExecutor, LocalExecutor,  # noqa: E402
                                          evaluate_generation, open_executor, split_evenly)
from raildamp.studies.grid_study import run_study, study_from_dict  # noqa: E402
from raildamp.studies.tune import TuneConfig, build_search_space, run_tune  # noqa: E402
from raildamp.errors import ConfigError  # noqa: E402

pytestmark = pytest.mark.dask

FREQS = (0.8, 1.6, 3.0, 6.6, 14.6)
SIM = O.simulation_settings(duration=2.0)


def _config(seed: int = 5) -> TuneConfig:
    space = build_search_space("new-sh-dv", ParameterSet().replace(fcn_hz=1.9))
    objective = O.make_objective("mean-transmissibility", frequency_hz=FREQS)
    return TuneConfig(space, objective, budget=15, seed=seed, popsize=5, simulation=SIM)


@pytest.fixture(scope="module")
def dask_executor():
    # the local runs first compile (or load) the engine, so the workers load it from the cache
    with open_executor("local", workers=2) as executor:
        assert isinstance(executor, DaskExecutor) and executor.n_workers == 2
        yield executor


def test_split_evenly_covers_in_order():
    assert split_evenly(5, 2) == [(0, 2), (2, 5)]
    assert split_evenly(2, 8) == [(0, 1), (1, 2)]
    assert split_evenly(7, 1) == [(0, 7)]


def test_a_generation_on_dask_equals_one_local_batch(dask_executor):
    rng = np.random.default_rng(0)
    space = _config().space
    params = [space.decode(rng.random(space.dimension)) for _ in range(7)]
    objective = O.make_objective("max-transmissibility", frequency_hz=FREQS)
    local = evaluate_generation("new-sh-dv", params, objective, SIM, LocalExecutor())
    remote = evaluate_generation("new-sh-dv", params, objective, SIM, dask_executor)
    np.testing.assert_array_equal(local[0], remote[0])
    np.testing.assert_array_equal(local[1], remote[1])


def test_same_seed_same_tuning_result_locally_and_on_dask(tmp_path, dask_executor):
    local = run_tune(_config(), tmp_path / "local", plot=False)
    remote = run_tune(_config(), tmp_path / "dask", executor=dask_executor, plot=False)
    assert (tmp_path / "local" / "history.csv").read_text() == \
        (tmp_path / "dask" / "history.csv").read_text()
    assert remote.objective_best == local.objective_best
    assert remote.best_params == local.best_params
    assert (tmp_path / "local" / "best.toml").read_text() == \
        (tmp_path / "dask" / "best.toml").read_text()
    summary = json.loads((tmp_path / "dask" / "summary.json").read_text())
    assert summary["executor"]["kind"] == "dask" and summary["executor"]["workers"] == 2


def test_same_study_locally_and_on_dask(dask_executor):
    cfg = study_from_dict({
        "study": {"laws": ["passive", "new-sh-dv"]},
        "frequencies": {"freqs": [1.0, 6.6, 14.6]}, "simulation": {"duration": 1.0},
        "parameters": {"control": {"fcn_hz": 1.9}},
        "vary": {"cmax": [3e4, 5e4], "carbody_mass": {"relative": [0.8, 1.2]}}})
    local = run_study(cfg)
    remote = run_study(cfg, executor=dask_executor)
    assert remote.columns == local.columns and len(remote.rows) == len(local.rows) == 24
    for column in local.columns:  # exact, with NaN (no selector) equal to NaN
        a, b = np.array(local.column(column)), np.array(remote.column(column))
        np.testing.assert_array_equal(a, b, err_msg=column)


def test_bad_dask_address_is_a_config_error():
    with pytest.raises(ConfigError, match="scheduler address"):
        with open_executor("localhost:8786"):
            pass


def _sleep_then_return(seconds):
    import time

    time.sleep(seconds)
    return seconds


def test_a_generation_that_never_returns_stops_the_run_with_one_line(dask_executor):
    """A worker that hangs (or died with the work) must not hang the run: the items are
    submitted twice, then the error says the finished evaluations are kept. (Last in this
    module: the abandoned tasks keep the workers busy for a few seconds.)"""
    import time

    from raildamp.errors import SimulationError

    stuck = DaskExecutor(dask_executor.client, timeout_s=0.5)
    t0 = time.perf_counter()
    with pytest.raises(SimulationError, match=r"no result within 0.5 s, twice .* rerun the "
                                              r"same command to resume"):
        stuck.map(_sleep_then_return, [4.0, 4.0])
    assert time.perf_counter() - t0 < 3.5
    assert DaskExecutor(dask_executor.client, timeout_s=30).map(_sleep_then_return,
                                                               [0.01]) == [0.01]
