"""Control-law descriptions, the registry of built-in laws, and parameter packing.

A law is described by a :class:`ControlLaw`: its CLI name, the paper's label, the id the
batched kernel dispatches on, its scalar kernel, the parameters it reads, its equation and
its references. Laws register themselves at import (one module per law).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ParameterError, did_you_mean
from ..parameters import MAX_REGIONS, ParameterSet
from . import _layout as L

__all__ = ["ControlLaw", "register", "get_law", "list_laws", "pack_parameters", "PAPER_LAWS"]

_REGISTRY: dict[str, "ControlLaw"] = {}

#: The seven laws of the paper, in its order (CLI ``--law all``).
PAPER_LAWS = ("passive", "sh", "dv", "sh-dv", "new-sh", "new-dv", "new-sh-dv")


@dataclass(frozen=True)
class ControlLaw:
    """A semi-active (or passive) damping law.

    Attributes
    ----------
    name : str
        CLI name, e.g. ``"new-sh-dv"``.
    label : str
        The paper's name, for legends (e.g. ``"new mixed SH–DV"``).
    law_id : int
        Index the compiled dispatcher switches on.
    kernel : callable
        Scalar numba kernel ``c = kernel(d, vr, v_body, a_body, p)``.
    parameters : tuple of str
        Fields of :class:`~raildamp.parameters.LawParameters` the law reads (``cmin``,
        ``cmax`` are always read).
    equation : str
        One-line statement of the law.
    references : tuple of str
        Sources.
    components : tuple of str, optional
        For a mixed law: (law used when the selector is negative, law used otherwise).
    selector : str, optional
        For a mixed law: the :class:`LawParameters` field holding its selector frequency.
    """

    name: str
    label: str
    law_id: int
    kernel: Callable = field(repr=False)
    parameters: tuple[str, ...]
    equation: str
    references: tuple[str, ...]
    components: tuple[str, str] | None = None
    selector: str | None = None

    @property
    def semi_active(self) -> bool:
        """False only for the passive damper, whose coefficient is not limited to [cmin, cmax]."""
        return self.name != "passive"

    @property
    def in_paper(self) -> bool:
        return self.name in PAPER_LAWS


def register(law: ControlLaw) -> ControlLaw:
    """Add ``law`` to the registry (name and id must be new)."""
    if law.name in _REGISTRY or any(l.law_id == law.law_id for l in _REGISTRY.values()):
        raise ValueError(f"law {law.name!r} (id {law.law_id}) registered twice")
    _REGISTRY[law.name] = law
    return law


def get_law(name: str | ControlLaw) -> ControlLaw:
    """The registered law called ``name``; unknown names raise with a "did you mean"."""
    if isinstance(name, ControlLaw):
        return name
    key = str(name).strip().lower()
    if key not in _REGISTRY:
        raise did_you_mean(name, list(_REGISTRY), what="law")
    return _REGISTRY[key]


def list_laws() -> list[ControlLaw]:
    """All registered laws, ordered by id (the paper's seven first)."""
    return sorted(_REGISTRY.values(), key=lambda l: l.law_id)


def selector_frequency_hz(law: ControlLaw, params: ParameterSet) -> float | None:
    """The selector frequency a mixed law uses under ``params`` (None if not set)."""
    if law.selector is None:
        return None
    return getattr(params.control, law.selector)


def pack_parameters(law: ControlLaw, params: ParameterSet) -> np.ndarray:
    """Pack ``params`` into the float64 vector the kernels read (layout: ``_layout``).

    Raises
    ------
    ParameterError
        If a mixed law's selector frequency is not set (compute the crossover first, or
        give ``fc_hz``/``fcn_hz``).
    """
    c, d, v = params.control, params.damper, params.vehicle
    p = L.empty_packed()
    p[L.P_CMIN], p[L.P_CMAX] = d.cmin, d.cmax
    p[L.P_CSKY], p[L.P_KS], p[L.P_CS] = c.csky, v.secondary_stiffness, v.secondary_damping
    p[L.P_CGND], p[L.P_HYBRID_WEIGHT] = c.cgnd, c.hybrid_weight
    if law.selector is not None:
        f = getattr(c, law.selector)
        if f is None:
            raise ParameterError(
                f"law {law.name!r} needs {law.selector} (its selector frequency); give it or "
                f"let the sweep compute it from the crossover of {law.components[0]!r} and "
                f"{law.components[1]!r}"
            )
        p[L.P_OMEGA_SEL] = 2.0 * math.pi * f
    assert len(c.alpha) <= MAX_REGIONS and len(c.beta) <= MAX_REGIONS
    _pack_schedule(p, L.P_N_ALPHA, L.P_ALPHA, L.P_T, c.alpha, c.alpha_thresholds_m_s)
    _pack_schedule(p, L.P_N_BETA, L.P_BETA, L.P_L, c.beta, c.beta_thresholds_m_s)
    return p


def _pack_schedule(p, n_index, gains_index, thresholds_index, gains, thresholds) -> None:
    # unused regions repeat the last gain behind +inf thresholds (see _layout.region_gain)
    p[n_index] = len(gains)
    p[gains_index:gains_index + MAX_REGIONS] = gains[-1]
    p[gains_index:gains_index + len(gains)] = gains
    p[thresholds_index:thresholds_index + MAX_REGIONS - 1] = np.inf
    p[thresholds_index:thresholds_index + len(thresholds)] = thresholds
