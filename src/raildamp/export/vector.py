"""A law's parameters as the C library's flat vector, and as named FMU parameters.

The C library (``c/include/raildamp.h``, ``rd_controller_init``) reads raildamp's packed
layout (``raildamp.control._layout``) with one change: a parameter packed scaled (the
selector frequency, ``pack_scale = 2π``) is given as declared, in Hz, where the Python
kernels read ``2π·f`` [rad/s]. The C init computes ``2.0·π·f`` as
:func:`~raildamp.control.pack_parameters` does, so the products are the same doubles. The
FMU's parameters, their units and descriptions come from the laws' declarations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control import _layout as L
from ..control import get_law, list_laws, pack_parameters
from ..control.base import ControlLaw
from ..errors import ParameterError
from ..parameters import ParameterSet

__all__ = ["controller_vector", "fmu_parameters", "fmu_unit", "FmuParameter", "c_library_law"]


def c_library_law(law: ControlLaw | str) -> ControlLaw:
    """``law`` if the C library has it: the built-in single-damper laws (``raildamp laws``,
    ids ``RD_LAW_*`` of ``raildamp.h``). A vector law (``modal-sh``) or a user's law has no C
    implementation and is refused.

    Parameters
    ----------
    law : ControlLaw or str
        The law, or its name.

    Returns
    -------
    ControlLaw
        The registered built-in law.

    Raises
    ------
    ParameterError
        If the C library lacks the law.
    """
    law = get_law(law)
    builtin = {l.name: l for l in list_laws()}
    if builtin.get(law.name) is not law:
        raise ParameterError(f"law {law.name!r} has no C implementation; the C library and "
                             f"its FMU have {', '.join(builtin)}")
    return law


def controller_vector(law: ControlLaw | str, params: ParameterSet) -> np.ndarray:
    """``pack_parameters(law, params)`` with each scaled parameter as declared (the selector
    frequency in Hz, not rad/s).

    Parameters
    ----------
    law : ControlLaw or str
        The law.
    params : ParameterSet
        Its parameters.

    Returns
    -------
    ndarray of float64
        The vector ``rd_<law>_init`` of the C library reads.

    Raises
    ------
    ParameterError
        If the C library lacks the law (:func:`c_library_law`), or as
        :func:`~raildamp.control.pack_parameters` (a mixed law without its selector
        frequency).
    """
    law = c_library_law(law)
    vector = pack_parameters(law, params)
    for name, declared in L.declared_parameters().items():
        if declared.pack_scale != 1.0 and name in law.parameters:
            value = getattr(params.control, name)
            vector[L.slot_of(name)] = 0.0 if value is None else value
    return vector


@dataclass(frozen=True)
class FmuParameter:
    """One FMI parameter: its name, the slot of the vector it sets, unit and description."""

    name: str
    slot: int
    unit: str
    description: str


#: The inputs' FMU units and descriptions (the laws' own come from their declarations).
_INPUTS = {
    "cmin": ("N.s/m", "damping coefficient with no field applied"),
    "cmax": ("N.s/m", "damping coefficient at full field"),
    "secondary_stiffness": ("N/m", "secondary lateral stiffness ks"),
    "secondary_damping": ("N.s/m", "passive secondary damping cs"),
}


def fmu_unit(unit: str) -> str:
    """A declared SI unit as an FMU writes it: ASCII (``N.s/m``), ``1`` for dimensionless.

    Parameters
    ----------
    unit : str
        The declared unit (``N·s/m``, ``-``).

    Returns
    -------
    str
        The FMU's unit.
    """
    return "1" if unit == "-" else unit.replace("·", ".")


def _ascii(text: str) -> str:
    """A description as the FMU's (ASCII) modelDescription writes it."""
    return text.replace("–", "-").replace("·", ".").replace("|ẏ1|", "|v_body|")


def fmu_parameters(law: ControlLaw | str, vector: np.ndarray) -> list[FmuParameter]:
    """The law's own parameters (``ControlLaw.parameters`` plus cmin, cmax for a
    semi-active law) as FMI parameters. A schedule becomes ``alpha_1..alpha_n`` and
    ``alpha_threshold_1..`` [m/s]; its region count ``n`` is fixed by ``vector``.

    Parameters
    ----------
    law : ControlLaw or str
        The law.
    vector : ndarray
        Its :func:`controller_vector` (the start values).

    Returns
    -------
    list of FmuParameter
        Name, start value, unit and slot of each parameter.
    """
    law = get_law(law)
    names = (["cmin", "cmax"] if law.semi_active else []) + list(law.parameters)
    declared = L.declared_parameters()
    out: list[FmuParameter] = []
    for name in names:
        if name in _INPUTS:
            unit, text = _INPUTS[name]
            out.append(FmuParameter(name, L.slot_of(name), unit, text))
            continue
        p = declared[name]
        slot = L.slot_of(name)
        if p.kind == "scalar":
            out.append(FmuParameter(name, slot, fmu_unit(p.unit), _ascii(p.description)))
            continue
        schedule = name if p.kind == "gains" else p.schedule
        regions = int(vector[L.count_slot(name)])
        if p.kind == "gains":
            for i in range(regions):
                out.append(FmuParameter(f"{name}_{i + 1}", slot + i, fmu_unit(p.unit),
                                        f"{name} gain of velocity region {i + 1}"))
        else:
            for i in range(regions - 1):
                out.append(FmuParameter(f"{schedule}_threshold_{i + 1}", slot + i,
                                        fmu_unit(p.unit),
                                        f"carbody speed between {schedule} regions {i + 1} "
                                        f"and {i + 2}"))
    return out
