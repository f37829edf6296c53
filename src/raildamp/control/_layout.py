"""Packed parameter vector shared by every built-in law kernel, and shared helpers.

A built-in law kernel has the signature ``c = law(d, vr, v_body, a_body, p)`` with
``d = y1 − y2`` [m], ``vr = ẏ1 − ẏ2`` [m/s], ``v_body = ẏ1`` [m/s], ``a_body = ÿ1`` [m/s²]
(held from the end of the previous step) and ``p`` a float64 vector: the four inputs of
:data:`INPUT_SLOTS`, then the slots each law's module gives its parameters with
:func:`declare`, in the order of declaration. User laws receive the same first two entries
(cmin, cmax) followed by their own values.
"""

from __future__ import annotations

import numpy as np

from .._jit import jit, rebind
from ..declarations import Parameter, TuneBounds

#: Largest number of velocity regions a scheduled law (new SH, new DV) may have (the region
#: search below is written out for it).
MAX_REGIONS = 8

# The inputs every law may read that other sections of the parameter set own (the damper's
# limits, the vehicle's secondary suspension): the first four slots.
P_CMIN = 0  #: N·s/m
P_CMAX = 1  #: N·s/m
P_KS = 2  #: N/m, the vehicle's secondary stiffness (DV cancels this spring)
P_CS = 3  #: N·s/m, passive damping
#: ``field: (section of the parameter set, slot)`` of each input.
INPUT_SLOTS = {"cmin": ("damper", P_CMIN), "cmax": ("damper", P_CMAX),
               "secondary_stiffness": ("vehicle", P_KS), "secondary_damping": ("vehicle", P_CS)}

_DECLARED: dict[str, Parameter] = {}
_SLOT: dict[str, int] = {}
_SHARED: dict[str, int] = {}
_NAMED: list[tuple[str, int]] = [("CMIN", P_CMIN), ("CMAX", P_CMAX), ("KS", P_KS), ("CS", P_CS)]
_NEXT = len(_NAMED)  # the next free slot
_SEALED = False
#: Length of the packed vector: set by :func:`seal` once every built-in law is declared.
N_PACKED: int


def declare(parameter: Parameter) -> int:
    """Declare a law's parameter and give it its slots of the packed vector.

    Slots follow the order of declaration (the laws' modules are imported in law-id order):
    a scalar takes one, a schedule's gains their count and then :data:`MAX_REGIONS` values,
    its thresholds ``MAX_REGIONS − 1``; parameters naming one ``shared_slot`` (the mixed
    laws' selector frequencies) share one slot, which each law fills with its own.

    Parameters
    ----------
    parameter : Parameter
        The declaration.

    Returns
    -------
    int
        The slot the kernels read (a schedule's first value; its count is one before).

    Raises
    ------
    ValueError
        The name is declared already, or the layout is sealed.
    """
    global _NEXT
    name = parameter.name
    if _SEALED:
        raise ValueError(f"parameter {name!r} declared after the packed layout was sealed "
                         "(a built-in law declares its parameters in its own module)")
    if name in _DECLARED or name in INPUT_SLOTS:
        raise ValueError(f"parameter {name!r} declared twice")
    if parameter.kind != "scalar" and parameter.max_size != MAX_REGIONS:
        raise ValueError(f"{name}: a schedule has max_size {MAX_REGIONS} (the region search)")
    if parameter.shared_slot:
        if parameter.shared_slot not in _SHARED:
            _SHARED[parameter.shared_slot] = _NEXT
            _NAMED.append((parameter.shared_slot.upper(), _NEXT))
            _NEXT += 1
        slot = _SHARED[parameter.shared_slot]
    elif parameter.kind == "gains":
        _NAMED.append(("N_" + name.upper(), _NEXT))
        slot = _NEXT + 1
        _NEXT += parameter.size
    else:
        slot = _NEXT
        _NEXT += parameter.size
    if not parameter.shared_slot:
        _NAMED.append((name.upper(), slot))
    _DECLARED[name] = parameter
    _SLOT[name] = slot
    return slot


def selector_frequency(name: str, description: str, *, default: float | None, tune_low: float,
                       source: str) -> Parameter:
    """The declaration of a mixed law's selector frequency [Hz]: positive, at most the
    Nyquist frequency of the 1 kHz control rate, packed as ``2π·f`` [rad/s] into the slot
    the mixed laws share; ``default=None`` means the component laws' crossover.

    Parameters
    ----------
    name, description : str
        The parameter's name (``fc_hz``) and one-line description.
    default : float or None
        The default [Hz], or None (the crossover, computed when the law runs).
    tune_low : float
        ``tune``'s lower bound [Hz] (the upper is 10 Hz).
    source : str
        Where the default comes from.

    Returns
    -------
    Parameter
        The declaration, for :func:`declare`.
    """
    return Parameter(name, "Hz", default, description, low=0.0, low_open=True, high=500.0,
                     reason="a frequency of body motion: positive, and at most the Nyquist "
                     "frequency of the 1 kHz control rate",
                     none_means="crossover" if default is None else "",
                     shared_slot="omega_sel", pack_scale=2.0 * np.pi,
                     tune=TuneBounds("log", tune_low, 10.0), source=source)


def velocity_schedule(name: str, factor_on: str, *, gains: tuple[float, ...],
                      thresholds: tuple[float, ...], tune_high: float,
                      source: str) -> tuple[Parameter, Parameter]:
    """The declarations of a velocity-region schedule: its gains (a positive factor on
    ``factor_on`` per region, at most :data:`MAX_REGIONS`) and the carbody speeds between
    the regions (``<name>_thresholds_m_s``, positive, strictly increasing).

    Parameters
    ----------
    name : str
        The gains' name (``alpha``).
    factor_on : str
        What the gains multiply (``csky``).
    gains, thresholds : tuple of float
        The defaults.
    tune_high : float
        ``tune``'s upper bound of a gain (the lower is 1, the paper's condition).
    source : str
        Where the defaults come from.

    Returns
    -------
    (Parameter, Parameter)
        The gains' and the thresholds' declarations, for :func:`declare`.
    """
    thresholds_name = f"{name}_thresholds_m_s"
    return (
        Parameter(name, "-", gains,
                  f"contribution coefficient, the factor on {factor_on} in each velocity region",
                  low=0.0, low_open=True, high=1e6, reason=f"a factor on {factor_on}: positive",
                  kind="gains", schedule=thresholds_name, max_size=MAX_REGIONS,
                  tune=TuneBounds("gains", 1.0, tune_high), source=source),
        Parameter(thresholds_name, "m/s", thresholds,
                  f"carbody speeds |ẏ1| between the {name} regions",
                  low=0.0, low_open=True, high=100.0,
                  reason="a lateral carbody speed: positive, and far below 100 m/s",
                  kind="thresholds", schedule=name, max_size=MAX_REGIONS,
                  tune=TuneBounds("thresholds", 1.0e-4, 0.5), source=source),
    )


def seal() -> int:
    """Fix the layout once the built-in laws are declared (``raildamp.control`` calls it).

    Returns
    -------
    int
        :data:`N_PACKED`.
    """
    global N_PACKED, _SEALED
    _SEALED = True
    N_PACKED = _NEXT
    return N_PACKED


def declared_parameters() -> dict[str, Parameter]:
    """Every declared law parameter by name, in the order of declaration.

    Returns
    -------
    dict of str to Parameter
        The declarations.
    """
    return dict(_DECLARED)


def slot_of(name: str) -> int:
    """The slot of a declared parameter or an input (:data:`INPUT_SLOTS`).

    Parameters
    ----------
    name : str
        The field.

    Returns
    -------
    int
        Its slot (a schedule's first value).
    """
    if name in INPUT_SLOTS:
        return INPUT_SLOTS[name][1]
    return _SLOT[name]


def count_slot(name: str) -> int:
    """The slot holding the region count of the schedule ``name`` belongs to.

    Parameters
    ----------
    name : str
        A schedule's gains or thresholds.

    Returns
    -------
    int
        The count's slot (just before the gains).
    """
    parameter = _DECLARED[name]
    gains = name if parameter.kind == "gains" else parameter.schedule
    return _SLOT[gains] - 1


def region_count_slots() -> tuple[int, ...]:
    """The slots holding the region count of each schedule (``N_ALPHA``, ``N_BETA``).

    Returns
    -------
    tuple of int
        One slot per declared schedule.
    """
    return tuple(_SLOT[name] - 1 for name, p in _DECLARED.items() if p.kind == "gains")


def named_slots() -> list[tuple[str, int]]:
    """``(NAME, slot)`` of every named slot, in slot order: the inputs, each parameter
    (``N_ALPHA`` and ``ALPHA`` for a schedule's gains), each shared slot (``SELECTOR``).

    Returns
    -------
    list of (str, int)
        What the C header's ``RD_P_*`` constants are made of.
    """
    return sorted(_NAMED, key=lambda item: (item[1], item[0]))


@jit(forceinline=True)
def clip(x, cmin, cmax):
    """``max(cmin, min(cmax, x))``; NaN maps to ``cmin``. Written as two selects so that a
    loop over scenarios stays vectorisable."""
    y = x if x > cmin else cmin
    return y if y < cmax else cmax


@jit(forceinline=True)
def ratio_or_cmin(numerator, vr, on, cmin, cmax):
    """``clip(numerator/vr)`` if ``on`` else ``cmin``: the common tail of the ratio laws
    (SH, DV and their variants). A mixed law selects its component's ``numerator`` and
    ``on`` first and divides once. The division runs even when ``on`` is false (its
    inf/NaN at ``vr = 0`` is then discarded by the select)."""
    c = clip(numerator / vr, cmin, cmax)
    return c if on else cmin


@jit(forceinline=True)
def _pick(flag, a, b):
    """``a if flag else b`` on values already loaded (a select, not a branch)."""
    return a if flag else b


@jit(forceinline=True)
def region_gain(speed, p, gains_index, thresholds_index):
    """Gain of the velocity region holding ``speed`` (borders belong to the lower region).

    Regions: ``speed ≤ T1 → g1``, ``T1 < speed ≤ T2 → g2``, …, ``speed > T_{n−1} → g_n``.
    Unused threshold slots are packed as +inf (and their gains repeat the last one), so
    the region is ``g[i]`` with ``i`` the number of thresholds below ``speed``. The
    thresholds increase (``ParameterSet`` checks it), so the 7 comparisons (independent
    of each other) pick ``g[i]`` through a 3-level tree of selects: a short dependency
    chain, and all on values loaded first (a load under a branch would stop the engine's
    lane loop from vectorising). A NaN speed gives ``g[0]``.
    """
    return scaled_region_gain(speed, p, gains_index, thresholds_index, 1.0)


@jit(forceinline=True)
def scaled_region_gain(speed, p, gains_index, thresholds_index, scale):
    """``region_gain(...)·scale``, picked among the products ``g[i]·scale`` (the same
    values; in the engine the products do not depend on the scenario, so they are
    computed once per block and the multiplication leaves the dependency chain)."""
    m0 = speed > p[thresholds_index]
    m1 = speed > p[thresholds_index + 1]
    m2 = speed > p[thresholds_index + 2]
    m3 = speed > p[thresholds_index + 3]
    m4 = speed > p[thresholds_index + 4]
    m5 = speed > p[thresholds_index + 5]
    m6 = speed > p[thresholds_index + 6]
    g_hi = _pick(m5, _pick(m6, p[gains_index + 7] * scale, p[gains_index + 6] * scale),
                 _pick(m4, p[gains_index + 5] * scale, p[gains_index + 4] * scale))
    g_lo = _pick(m1, _pick(m2, p[gains_index + 3] * scale, p[gains_index + 2] * scale),
                 _pick(m0, p[gains_index + 1] * scale, p[gains_index] * scale))
    return _pick(m3, g_hi, g_lo)


@jit(forceinline=True)
def scaled_region_gain5(speed, p, gains_index, thresholds_index, scale):
    """:func:`scaled_region_gain` for schedules of at most 5 regions (the paper's 4 and 5):
    4 comparisons and a select tree over the first 5 slots (the others are copies of the
    last gain behind +inf thresholds, so they cannot be reached). The engine picks this
    variant for a controller whose schedules fit."""
    m0 = speed > p[thresholds_index]
    m1 = speed > p[thresholds_index + 1]
    m2 = speed > p[thresholds_index + 2]
    m3 = speed > p[thresholds_index + 3]
    g_hi = _pick(m2, _pick(m3, p[gains_index + 4] * scale, p[gains_index + 3] * scale),
                 p[gains_index + 2] * scale)
    g_lo = _pick(m0, p[gains_index + 1] * scale, p[gains_index] * scale)
    return _pick(m1, g_hi, g_lo)


#: Region count up to which :func:`scaled_region_gain5` may replace the general one.
FEW_REGIONS = 5


def few_regions_variant(func, **replacements):
    """``func`` (a law kernel, or a helper of one) with :func:`scaled_region_gain5` in place
    of :func:`scaled_region_gain`, and any other ``replacements`` of its globals: the law's
    own code, compiled (and cached) under the name ``<name>_r5``."""
    import numba

    name = getattr(func, "py_func", func).__name__
    py = rebind(func, f"{name}_r{FEW_REGIONS}", scaled_region_gain=scaled_region_gain5,
                **replacements)
    return py if numba.config.DISABLE_JIT else jit(py, forceinline=True)

def empty_packed() -> np.ndarray:
    """A zeroed packed vector (:data:`N_PACKED` slots)."""
    return np.zeros(N_PACKED)
