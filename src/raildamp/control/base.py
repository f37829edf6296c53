"""Control-law descriptions, the registry of built-in laws, and parameter packing.

A law is described by a :class:`ControlLaw`: its CLI name, the paper's label, the id the
batched kernel dispatches on, its scalar kernel, the parameters it reads, its equation and
its references. Laws register themselves at import (one module per law).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Protocol, runtime_checkable

import numpy as np

from ..errors import ParameterError, did_you_mean
from . import _layout as L

if TYPE_CHECKING:  # the parameter set is built from this layer's declarations (one above)
    from ..parameters import ParameterSet

__all__ = ["Law", "ControlLaw", "register", "register_vector_law", "list_vector_laws", "get_law",
           "law_by_id", "list_laws", "pack_parameters", "PAPER_LAWS"]

_REGISTRY: dict[str, "ControlLaw"] = {}
_BY_ID: dict[int, "ControlLaw"] = {}
_VARIANTS: dict[str, tuple] = {}
_VECTOR_REGISTRY: dict[str, object] = {}


@runtime_checkable
class Law(Protocol):
    """What the engine needs of a law, built-in (:class:`ControlLaw`) or user-written
    (:class:`~raildamp.control.UserLaw`): a scalar numba kernel
    ``c = kernel(d, vr, v_body, a_body, p)`` run on each damper from that damper's own
    measured signals, and the vector ``p`` it reads."""

    name: str
    label: str
    law_id: int
    kernel: Callable
    uses_acceleration: bool
    components: tuple[str, str] | None
    selector: str | None

    @property
    def semi_active(self) -> bool:
        """Whether the coefficient is limited to ``[cmin, cmax]`` (all but passive)."""
        ...

    def pack(self, params: ParameterSet) -> np.ndarray:
        """The float64 vector the law's kernel reads as ``p``."""
        ...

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
        The parameters the law reads: declared ones (:func:`~raildamp.control._layout.declare`,
        in the module of the law that introduces them) and inputs of other sections
        (``secondary_stiffness``, ``secondary_damping``); ``cmin`` and ``cmax`` are always
        read.
    equation : str
        One-line statement of the law.
    references : tuple of str
        Sources.
    components : tuple of str, optional
        For a mixed law: (law used when the selector is negative, law used otherwise).
    selector : str, optional
        For a mixed law: the :class:`LawParameters` field holding its selector frequency.
    uses_acceleration : bool
        Whether the coefficient depends on ``a_body`` (the engine otherwise reuses the
        law's end-of-step value at the next step's start).
    region_schedules : bool
        Whether the law reads the velocity-region schedules (α, β): the engine then runs
        :attr:`few_regions` for schedules of at most ``FEW_REGIONS`` regions.
    split : (callable, callable), optional
        For a selector law, ``(parts, select)``: ``parts(d, vr, v_body, p)`` gives the two
        coefficients, ``select(v_body, a_body, p)`` is True for the first; the law equals
        ``parts[0] if select else parts[1]``, and the engine evaluates the parts once per
        state and selects with the acceleration before and after a step.
    few_regions : callable, optional
        ``few_regions() -> (kernel, split)``: the law's own code with the 5-slot region
        search (``_layout.scaled_region_gain5``) in place of the 8-slot one.
    cost_ns : float
        Rough cost of a scenario-step on one core [ns], to hand out expensive blocks first.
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
    uses_acceleration: bool = False
    region_schedules: bool = False
    split: tuple[Callable, Callable] | None = field(default=None, repr=False)
    few_regions: Callable[[], tuple] | None = field(default=None, repr=False)
    cost_ns: float = 10.0

    def pack(self, params: ParameterSet) -> np.ndarray:
        """The packed parameter vector the kernels read (see :func:`pack_parameters`)."""
        return pack_parameters(self, params)

    def variant(self, regions: int) -> tuple[Callable, tuple | None]:
        """``(kernel, split)`` for schedules of ``regions`` regions: the 5-slot variant
        (made once) when the law has one and the schedules fit, else the law itself."""
        if self.few_regions is not None and regions <= L.FEW_REGIONS:
            if self.name not in _VARIANTS:
                _VARIANTS[self.name] = self.few_regions()
            return _VARIANTS[self.name]
        return self.kernel, self.split

    @property
    def semi_active(self) -> bool:
        """False only for the passive damper, whose coefficient is not limited to [cmin, cmax]."""
        return self.name != "passive"

    @property
    def in_paper(self) -> bool:
        """Whether the law is one of the paper's seven (:data:`PAPER_LAWS`)."""
        return self.name in PAPER_LAWS


def register(law: ControlLaw) -> ControlLaw:
    """Add ``law`` to the registry (name and id must be new, every parameter it reads
    declared or an input)."""
    if law.name in _REGISTRY or any(l.law_id == law.law_id for l in _REGISTRY.values()):
        raise ValueError(f"law {law.name!r} (id {law.law_id}) registered twice")
    known = set(L.declared_parameters()) | set(L.INPUT_SLOTS)
    for name in law.parameters + ((law.selector,) if law.selector else ()):
        if name not in known:
            raise ValueError(f"law {law.name!r} reads {name!r}, which no module declares")
    _REGISTRY[law.name] = law
    _BY_ID[law.law_id] = law
    return law


def law_by_id(law_id: int) -> "ControlLaw":
    """The registered built-in law with id ``law_id`` (what a compiled block runs)."""
    return _BY_ID[int(law_id)]


def register_vector_law(law) -> None:
    """Add a built-in law over every damper at once to the names :func:`get_law` knows.

    Parameters
    ----------
    law : VectorLaw
        A :class:`~raildamp.control.VectorLaw` such as ``modal-sh``; it has no law id (it
        runs on the generic kernel only).
    """
    if law.name in _REGISTRY or law.name in _VECTOR_REGISTRY:
        raise ValueError(f"law {law.name!r} registered twice")
    _VECTOR_REGISTRY[law.name] = law


def get_law(name):
    """The registered law called ``name``; unknown names raise with a "did you mean".

    Parameters
    ----------
    name : str, ControlLaw or UserLaw
        A CLI name (``raildamp laws``: ``passive``, ``sh``, ``new-sh-dv``, ``modal-sh``
        ...); a law object is returned as it is.

    Returns
    -------
    ControlLaw or VectorLaw
        The registered law (a built-in vector law such as ``modal-sh`` for its name).

    Raises
    ------
    UnknownNameError
        No law of that name (the message lists close matches).
    """
    from .user import UserLaw

    if isinstance(name, (ControlLaw, UserLaw)):
        return name
    key = str(name).strip().lower()
    if key in _VECTOR_REGISTRY:
        return _VECTOR_REGISTRY[key]
    if key not in _REGISTRY:
        raise did_you_mean(name, list(_REGISTRY) + list(_VECTOR_REGISTRY), what="law")
    return _REGISTRY[key]


def list_vector_laws() -> list:
    """The built-in vector laws (over every damper at once), in registration order.

    Returns
    -------
    list of VectorLaw
        The built-in laws that set every damper from the whole measurement vector.
    """
    return list(_VECTOR_REGISTRY.values())


def list_laws() -> list[ControlLaw]:
    """All registered laws, ordered by id (the paper's seven first).

    Returns
    -------
    list of ControlLaw
        Every built-in law, in the order of their ids.
    """
    return sorted(_REGISTRY.values(), key=lambda l: l.law_id)


def pack_parameters(law: ControlLaw, params: ParameterSet) -> np.ndarray:
    """Pack ``params`` into the float64 vector the kernels read (layout: ``_layout``).

    Parameters
    ----------
    law : ControlLaw
        The law whose parameters are packed.
    params : ParameterSet
        Damper limits, vehicle and law parameters (SI units).

    Returns
    -------
    ndarray of float64
        ``[cmin, cmax, ...]`` in the slots of :mod:`raildamp.control._layout`.

    Raises
    ------
    ParameterError
        If a mixed law's selector frequency is not set (compute the crossover first, or
        give ``fc_hz``/``fcn_hz``).
    """
    p = L.empty_packed()
    for name, (section, slot) in L.INPUT_SLOTS.items():
        p[slot] = getattr(getattr(params, section), name)
    c = params.control
    for name, declared in L.declared_parameters().items():
        if declared.shared_slot and name not in law.parameters:
            continue  # a shared slot holds the packed law's own parameter
        value = getattr(c, name)
        slot = L.slot_of(name)
        if value is None:
            if name != law.selector:
                continue  # the law does not read it: its slot stays 0
            components = law.components or ("?", "?")  # a law with a selector has two
            raise ParameterError(
                f"law {law.name!r} needs {law.selector} (its selector frequency); give it or "
                f"let the sweep compute it from the crossover of {components[0]!r} and "
                f"{components[1]!r}"
            )
        if declared.kind == "scalar":
            p[slot] = value * declared.pack_scale
        elif declared.kind == "gains":
            # unused regions repeat the last gain behind +inf thresholds (_layout.region_gain)
            p[slot - 1] = len(value)
            p[slot:slot + declared.max_size] = value[-1]
            p[slot:slot + len(value)] = value
        else:
            p[slot:slot + declared.max_size - 1] = np.inf
            p[slot:slot + len(value)] = value
    return p
