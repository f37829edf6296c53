"""Driving the optimisers of a tuning run, one generation per evaluator call, resumably.

CMA-ES (``cma``) is not stored but rebuilt: a fresh optimiser of the same seed is asked and
told the saved generations again (each asked point checked against the saved one), which
gives it exactly the state it had. Differential evolution
(``scipy.optimize.differential_evolution``) has no resumable state: on resume it is run
again from its seed and served the saved values of the generations already evaluated (each
checked to be the same population), then continues. Both work in the unit box of the
search space and leave the bookkeeping (records, checkpoint, progress) to the callbacks
the run hands them.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError


def _run_cma(config, space, state, default, evaluate, finish_generation, save,
             report) -> None:
    import warnings

    import cma

    # CMA-ES draws from its own seeded generator, not numpy's global one
    randn = np.random.RandomState(config.seed).randn
    opts = {"bounds": [0.0, 1.0], "popsize": config.popsize, "seed": float("nan"),
            "randn": randn, "verbose": -9, "verb_log": 0, "verb_disp": 0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # cma's notes, e.g. on bounds
        es = cma.CMAEvolutionStrategy(space.encode(default), config.sigma0, opts)
    # resume: ask and tell the saved generations again; the same seeded draws and the same
    # values give the optimiser exactly the state it had (checked point by point)
    for g in range(1, state["generations"] + 1):
        rows = [r for r in state["records"] if r["generation"] == g]
        asked = es.ask()
        x = np.clip(np.array(asked, dtype=float), 0.0, 1.0)
        if len(rows) != len(x) or not all(np.array_equal(r["x"], xi) for r, xi in zip(rows, x)):
            raise SimulationError(
                f"replaying the checkpoint, CMA-ES asked generation {g} for other points than "
                f"it holds (another cma version?); rerun with --restart")
        es.tell(asked, [r["objective"] for r in rows])
        es.stop()  # as in the run: the stop test is part of the state
    while state["converged"] is None:
        done = len(state["records"]) - 1
        if done + config.popsize > config.budget:
            break
        asked = es.ask()
        x = np.clip(np.array(asked, dtype=float), 0.0, 1.0)
        param_sets = [space.decode(xi) for xi in x]
        values, bad = evaluate(param_sets)
        es.tell(asked, [float(v) for v in values])
        stop = {k: v for k, v in es.stop().items() if k not in ("maxfevals", "maxiter")}
        finish_generation(x, param_sets, values, bad)
        if stop:
            state["converged"] = "cma: " + ", ".join(sorted(stop))
        save()
        report()


def _run_de(config, space, state, default, evaluate, finish_generation, save,
            report) -> None:
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    n, pop = space.dimension, config.popsize
    init = qmc.LatinHypercube(d=n, rng=np.random.default_rng(config.seed)).random(pop)
    init[0] = space.encode(default)
    saved = {}
    for r in state["records"][1:]:
        saved.setdefault(r["generation"], []).append(r)
    calls = [0]

    def func(x_t):
        x = np.ascontiguousarray(np.asarray(x_t, dtype=float).T)
        g = calls[0] + 1
        calls[0] = g
        if g in saved:
            rows = saved[g]
            if len(rows) != len(x) or not all(np.array_equal(r["x"], xi)
                                              for r, xi in zip(rows, x)):
                raise SimulationError(
                    f"the resumed differential evolution asked generation {g} for other "
                    f"points than the checkpoint holds; rerun with --restart")
            return np.array([r["objective"] for r in rows])
        param_sets = [space.decode(xi) for xi in x]
        values, bad = evaluate(param_sets)
        finish_generation(x, param_sets, values, bad)
        save()
        report()
        return values

    generations = config.budget // pop
    res = differential_evolution(func, [(0.0, 1.0)] * n, maxiter=max(0, generations - 1),
                                 init=init, rng=np.random.default_rng(config.seed),
                                 polish=False, vectorized=True, updating="deferred")
    if calls[0] < generations:
        state["converged"] = f"de: {res.message}"
