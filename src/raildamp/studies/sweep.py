"""Frequency sweeps of any set of laws, with the mixed laws' selector frequencies
computed from the crossover of their component laws when not given (the paper's fc, fcn)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..control import ControlLaw, get_law
from ..errors import ParameterError
from ..excitation import SteppedSine
from ..metrics import crossover_frequency
from ..models import QuarterLateralModel
from ..parameters import ParameterSet
from ..simulate import SimulationResult, simulate
from ..simulate.result import concat_rows, select_rows

__all__ = ["Crossover", "SweepResult", "run_sweep", "carbody_resonance_hz",
           "CROSSOVER_FALLBACK_GRID_HZ"]

#: Grid used to find a crossover when the sweep's own grid cannot (too few or too narrow).
CROSSOVER_FALLBACK_GRID_HZ = np.linspace(1.0, 4.0, 61)


@dataclass(frozen=True)
class Crossover:
    """A selector frequency found as the crossover of two transmissibility curves."""

    parameter: str  #: LawParameters field, e.g. "fc_hz"
    frequency_hz: float
    laws: tuple[str, str]
    above_hz: float  #: crossings at or below this (the carbody resonance) are ignored
    grid: str  #: "sweep" or "fallback"


@dataclass(frozen=True)
class SweepResult:
    """A sweep: metrics per law and frequency, and the crossovers it computed."""

    result: SimulationResult
    params: ParameterSet  #: resolved parameters (selector frequencies filled in)
    crossovers: tuple[Crossover, ...] = field(default=())

    def save(self, path) -> None:
        """Write ``.csv`` (the sweep columns) or ``.json`` (with settings and crossovers)."""
        import json
        import os

        from ..parameters.toml_io import atomic_write_text

        if str(path).lower().endswith(".json"):
            doc = json.loads(self.result.to_json_text())
            doc["crossovers"] = [dataclasses.asdict(c) for c in self.crossovers]
            atomic_write_text(path, json.dumps(doc, indent=1))
        else:
            self.result.save(path)


def carbody_resonance_hz(params: ParameterSet, *, model=None) -> float:
    """The model's lowest undamped mode [Hz] (the quarter model's carbody mode: 1.521 Hz
    for Table 1), from its linearisation with the dampers at 0."""
    from ..models import get_model

    m = get_model(model)
    if m.name == "quarter-lateral":
        return QuarterLateralModel(params.vehicle).undamped_modes()[0].frequency_hz
    import scipy.linalg

    lin = m.linearise(params, 0.0)
    w2 = scipy.linalg.eigh(lin.stiffness, lin.mass, eigvals_only=True)
    return float(np.sqrt(w2[w2 > 0].min()) / (2 * np.pi))


def _crossover_grid_ok(frequency_hz: np.ndarray, resonance_hz: float) -> bool:
    above = frequency_hz[frequency_hz > resonance_hz]
    return frequency_hz.size >= 20 and above.size >= 5 and above.max() >= 2.5 * resonance_hz


def run_sweep(laws: Sequence[str | ControlLaw], frequency_hz, *, params: ParameterSet | None = None,
              duration: float = 100.0, dt: float = 1e-3, amplitude: float = 0.005,
              evaluation: str = "stage", controller_period: float | None = None,
              settle: float = 0.0, history_every: int | None = None, model=None,
              progress: Callable[[int, int], None] | None = None) -> SweepResult:
    """Run a stepped-sine sweep of ``laws`` over ``frequency_hz``.

    Mixed laws whose selector frequency is unset (``fc_hz``/``fcn_hz`` = None) get it from
    the first crossover, above the carbody resonance, of their component laws'
    transmissibility curves, computed first on the sweep's own grid (or, if that grid is
    too coarse or narrow, on ``CROSSOVER_FALLBACK_GRID_HZ``) with the same settings.
    ``model`` is the vehicle model (a name or a :class:`~raildamp.models.VehicleModel`;
    default ``quarter-lateral``).

    Returns
    -------
    SweepResult
        Rows in the order of ``laws``.
    """
    params = ParameterSet() if params is None else params
    laws = [get_law(l) for l in laws]
    if not laws:
        raise ParameterError("no law given")
    freqs = np.asarray(SteppedSine(frequency_hz, amplitude=amplitude).frequency_hz)
    sim = dict(duration=duration, dt=dt, evaluation=evaluation,
               controller_period=controller_period, settle=settle, model=model)

    unresolved = [l for l in laws if l.selector and getattr(params.control, l.selector) is None]
    resonance = carbody_resonance_hz(params, model=model)
    use_sweep_grid = _crossover_grid_ok(freqs, resonance)
    cross_grid = freqs if use_sweep_grid else CROSSOVER_FALLBACK_GRID_HZ

    plain = [l for l in laws if l not in unresolved]
    needed = []
    for l in unresolved:
        for name in l.components:
            comp = get_law(name)
            if comp not in needed and not (use_sweep_grid and comp in plain):
                needed.append(comp)
    # steps of work, for the progress callback
    total = (len(plain) + len(unresolved)) * freqs.size + len(needed) * cross_grid.size
    done = [0]

    def phase(n_rows: int, n_cases: int):
        if progress is None:
            return None
        base = done[0]

        def report(d: int, t: int) -> None:
            progress(base + d, total)
        done[0] += n_rows * n_cases
        return report

    pieces: dict[str, SimulationResult] = {}
    if plain and (plain or not unresolved):
        res = simulate(plain, SteppedSine(freqs, amplitude=amplitude), params=params,
                       history_every=history_every, progress=phase(len(plain), freqs.size), **sim)
        for i, l in enumerate(plain):
            pieces[l.name] = select_rows(res, [i])

    crossovers = []
    resolved = params
    if unresolved:
        curves: dict[str, np.ndarray] = {}
        if needed:
            res = simulate(needed, SteppedSine(cross_grid, amplitude=amplitude), params=params,
                           progress=phase(len(needed), cross_grid.size), **sim)
            for i, l in enumerate(needed):
                curves[l.name] = res.transmissibility[i]
        for name, piece in pieces.items():
            if use_sweep_grid:
                curves.setdefault(name, piece.transmissibility[0])
        for l in unresolved:
            if getattr(resolved.control, l.selector) is not None:
                continue  # resolved by an earlier law sharing the selector
            a, b = l.components
            try:
                f_cross = crossover_frequency(cross_grid, curves[a], curves[b], above_hz=resonance)
            except ParameterError as exc:
                raise ParameterError(
                    f"cannot compute {l.selector} for {l.name!r} from {a!r} and {b!r}: {exc}; "
                    f"give it explicitly") from None
            crossovers.append(Crossover(l.selector, f_cross, (a, b), resonance,
                                        "sweep" if use_sweep_grid else "fallback"))
            resolved = resolved.replace(**{l.selector: f_cross})
        res = simulate(unresolved, SteppedSine(freqs, amplitude=amplitude), params=resolved,
                       history_every=history_every,
                       progress=phase(len(unresolved), freqs.size), **sim)
        for i, l in enumerate(unresolved):
            pieces[l.name] = select_rows(res, [i])
    result = concat_rows([pieces[l.name] for l in laws])
    return SweepResult(result=result, params=resolved, crossovers=tuple(crossovers))
