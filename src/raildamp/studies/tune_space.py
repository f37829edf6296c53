"""The search space of a tuning run: the unit box ``[0, 1]^n`` and the law it stands for.

The optimiser works in the unit box; :class:`SearchSpace` maps a point of the box to a valid
:class:`~raildamp.parameters.ParameterSet`, so every point is a law the paper allows:

* scalar gains and frequencies (``csky``, ``cgnd``, ``fc_hz``, ``fcn_hz``, ``fsa_hz``) are
  log-scaled between their bounds, ``hybrid_weight`` linear;
* region gains (new SH ``alpha``, new DV ``beta``) are monotone in carbody speed and >= 1 by
  construction: ``g1 = lo + u1·(hi − lo)`` and ``g_k = g_{k−1} + u_k·(hi − g_{k−1})``
  (each next gain takes a share ``u_k`` of the headroom left), with ``lo >= 1``;
* region thresholds (``--tune-thresholds``) are log-scaled, then sorted (strictly
  increasing, positive).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..control import declared_parameters, get_law
from ..errors import ParameterError, did_you_mean
from ..parameters import ParameterSet

__all__ = ["Variable", "SearchSpace", "build_search_space", "DEFAULT_BOUNDS"]

#: Tunable LawParameters fields: (kind, lower, upper) in SI units, in search-space order:
#: the ``tune`` bounds of the laws' parameter declarations, in the order of declaration.
DEFAULT_BOUNDS: dict[str, tuple[str, float, float]] = {
    name: (p.tune.scale, p.tune.low, p.tune.high)
    for name, p in declared_parameters().items() if p.tune is not None
}
#: A schedule's gains and their thresholds (tuned with ``tune_thresholds``).
_THRESHOLDS = {name: p.schedule for name, p in declared_parameters().items()
               if p.kind == "gains"}


@dataclass(frozen=True)
class Variable:
    """One tuned field of :class:`~raildamp.parameters.LawParameters`.

    ``kind`` is ``"log"``, ``"linear"`` (one value), ``"gains"`` (``size`` monotone gains
    in ``[lower, upper]``) or ``"thresholds"`` (``size`` sorted positive values).
    """

    name: str
    kind: str
    lower: float
    upper: float
    size: int = 1

    def __post_init__(self) -> None:
        lo, hi = float(self.lower), float(self.upper)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ParameterError(f"bounds of {self.name} must be finite with lower < upper, "
                                 f"got {lo!r}:{hi!r}")
        if self.kind in ("log", "thresholds") and lo <= 0:
            raise ParameterError(f"the lower bound of {self.name} must be positive, got {lo!r}")
        if self.kind == "gains" and lo < 1.0:
            raise ParameterError(f"the gains {self.name} must stay >= 1 (the paper's "
                                 f"condition); lower bound {lo!r} < 1")
        declared = declared_parameters().get(self.name)
        if declared is not None and not (declared.low <= lo and hi <= declared.high):
            raise ParameterError(f"{self.name} bounds must lie in {declared.range_text} "
                                 f"({declared.reason})")

    @property
    def scalar(self) -> bool:
        """Whether the variable is one number (``log`` or ``linear``)."""
        return self.kind in ("log", "linear")

    def columns(self) -> list[str]:
        """Its column names in ``history.csv``."""
        if self.scalar:
            return [self.name]
        return [f"{self.name}_{i + 1}" for i in range(self.size)]

    def decode(self, u: np.ndarray):
        """The value at unit coordinates ``u`` (clipped to [0, 1])."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        lo, hi = self.lower, self.upper
        if self.kind == "log":
            return float(lo * (hi / lo) ** u[0])
        if self.kind == "linear":
            return float(lo + u[0] * (hi - lo))
        if self.kind == "gains":
            gains = [lo + u[0] * (hi - lo)]
            for uk in u[1:]:
                gains.append(gains[-1] + uk * (hi - gains[-1]))
            return tuple(float(g) for g in gains)
        t = np.sort(lo * (hi / lo) ** u)
        for i in range(1, t.size):  # strictly increasing, as LawParameters requires
            t[i] = max(t[i], t[i - 1] * (1.0 + 1e-9))
        return tuple(float(x) for x in t)

    def encode(self, value) -> np.ndarray:
        """The box coordinates of ``value`` (clipped into the box)."""
        lo, hi = self.lower, self.upper
        v = np.atleast_1d(np.asarray(value, dtype=float))
        if self.kind in ("log", "thresholds"):
            u = np.log(np.maximum(v, 1e-300) / lo) / math.log(hi / lo)
        elif self.kind == "linear":
            u = (v - lo) / (hi - lo)
        else:
            u = np.empty(v.size)
            u[0] = (v[0] - lo) / (hi - lo)
            for k in range(1, v.size):
                prev = min(max(v[k - 1], lo), hi)
                room = hi - prev
                u[k] = (v[k] - prev) / room if room > 0 else 0.0
        return np.clip(u, 0.0, 1.0)

    def flat(self, value) -> list[float]:
        """``value`` as a flat list of floats."""
        return [float(value)] if self.scalar else [float(x) for x in value]

    def describe(self) -> dict:
        """A JSON-able description (name, kind, bounds, size)."""
        return {"name": self.name, "kind": self.kind, "lower": self.lower,
                "upper": self.upper, "size": self.size}


@dataclass(frozen=True)
class SearchSpace:
    """The tuned variables of one law around a base parameter set."""

    law: str
    variables: tuple[Variable, ...]
    base: ParameterSet

    @property
    def dimension(self) -> int:
        """Number of unit coordinates of the space."""
        return sum(v.size for v in self.variables)

    def _slices(self):
        i = 0
        for v in self.variables:
            yield v, slice(i, i + v.size)
            i += v.size

    def decode(self, u) -> ParameterSet:
        """The parameter set at unit coordinates ``u``."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.dimension,):
            raise ParameterError(f"expected {self.dimension} coordinates, got shape {u.shape}")
        return self.base.replace(**{v.name: v.decode(u[s]) for v, s in self._slices()})

    def encode(self, params: ParameterSet) -> np.ndarray:
        """The unit coordinates of ``params``."""
        return np.concatenate([v.encode(getattr(params.control, v.name))
                               for v in self.variables])

    def contains(self, params: ParameterSet) -> bool:
        """Whether ``params`` lies inside the bounds (its coordinates are not clipped)."""
        inside = self.flat(self.decode(self.encode(params)))
        given = self.flat(params)
        return bool(np.allclose(inside, given, rtol=1e-9, atol=0.0))

    def columns(self) -> list[str]:
        """The column names of the tuned values in ``history.csv``."""
        return [c for v in self.variables for c in v.columns()]

    def values(self, params: ParameterSet) -> dict[str, Any]:
        """The tuned fields of ``params`` (tuples as lists)."""
        out = {}
        for v in self.variables:
            value = getattr(params.control, v.name)
            out[v.name] = float(value) if v.scalar else [float(x) for x in value]
        return out

    def flat(self, params: ParameterSet) -> list[float]:
        """The tuned values of ``params`` as a flat list of floats."""
        return [x for v in self.variables for x in v.flat(getattr(params.control, v.name))]

    def describe(self) -> list[dict]:
        """A JSON-able description of each variable."""
        return [v.describe() for v in self.variables]


def build_search_space(law: str, base: ParameterSet | None = None, *,
                       vary: Sequence[str] | None = None, tune_thresholds: bool = False,
                       bounds: dict[str, tuple[float, float]] | None = None) -> SearchSpace:
    """The search space of ``law``: the tunable fields it reads, with bounds.

    Parameters
    ----------
    law : str
        Law name.
    base : ParameterSet, optional
        Values of everything not tuned, and the number of regions of ``alpha``/``beta``.
    vary : sequence of str, optional
        Tune only these fields (default: every tunable field the law reads, thresholds
        only with ``tune_thresholds``).
    tune_thresholds : bool
        Also tune the region thresholds of the gains that are tuned.
    bounds : dict of str to (float, float), optional
        Replace the bounds of :data:`DEFAULT_BOUNDS` for some fields (SI units).

    Raises
    ------
    ParameterError
        A field the law does not read, bounds of a field not tuned, or no field at all.
    """
    base = ParameterSet() if base is None else base
    spec = get_law(law)
    readable = [f for f in DEFAULT_BOUNDS if f in spec.parameters]
    if vary is None:
        chosen = [f for f in readable if f not in _THRESHOLDS.values()]
    else:
        chosen = []
        for name in vary:
            if name not in DEFAULT_BOUNDS:
                raise ParameterError(str(did_you_mean(name, list(DEFAULT_BOUNDS),
                                                      what="tunable parameter")))
            if name not in readable:
                raise ParameterError(f"law {spec.name!r} does not read {name!r}; it reads "
                                     f"{', '.join(readable) or 'no tunable parameter'}")
            if name not in chosen:
                chosen.append(name)
    if tune_thresholds:
        added = [_THRESHOLDS[g] for g in _THRESHOLDS if g in chosen]
        if not added:
            raise ParameterError(f"--tune-thresholds: law {spec.name!r} has no tuned region "
                                 f"gains (alpha or beta)")
        chosen += [t for t in added if t not in chosen]
    bounds = dict(bounds or {})
    for name in bounds:
        if name not in chosen:
            raise ParameterError(f"bounds given for {name!r}, which is not tuned (tuned: "
                                 f"{', '.join(chosen) or 'nothing'})")
    variables = []
    for name in DEFAULT_BOUNDS:
        if name not in chosen:
            continue
        kind, lo, hi = DEFAULT_BOUNDS[name]
        lo, hi = bounds.get(name, (lo, hi))
        size = 1
        if kind == "gains":
            size = len(getattr(base.control, name))
        elif kind == "thresholds":
            size = len(getattr(base.control, name))
            if size == 0:
                continue
        variables.append(Variable(name, kind, float(lo), float(hi), size))
    if not variables:
        raise ParameterError(f"law {spec.name!r} has no free parameter to tune (it reads "
                             f"{', '.join(spec.parameters) or 'nothing'}; tunable: "
                             f"{', '.join(DEFAULT_BOUNDS)})")
    return SearchSpace(spec.name, tuple(variables), base)
