"""A law's parameters as the C library's flat vector, and as named FMU parameters.

The C library (``c/include/raildamp.h``, ``rd_controller_init``) reads raildamp's packed
layout (``raildamp.control._layout``) with one change: slot 5 holds the selector frequency
in Hz, where the Python kernels read ``2π·f`` [rad/s]. The C init computes ``2.0·π·f`` as
:func:`~raildamp.control.pack_parameters` does, so the products are the same doubles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control import _layout as L
from ..control import get_law, list_laws, pack_parameters
from ..control.base import ControlLaw, selector_frequency_hz
from ..errors import ParameterError
from ..parameters import ParameterSet

__all__ = ["controller_vector", "fmu_parameters", "FmuParameter", "c_library_law"]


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
    """``pack_parameters(law, params)`` with the selector frequency [Hz] in slot 5.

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
    f_hz = selector_frequency_hz(law, params)
    vector[L.P_OMEGA_SEL] = 0.0 if f_hz is None else f_hz
    return vector


@dataclass(frozen=True)
class FmuParameter:
    """One FMI parameter: its name, the slot of the vector it sets, unit and description."""

    name: str
    slot: int
    unit: str
    description: str


_SCALARS = {
    "cmin": (L.P_CMIN, "N.s/m", "damping coefficient with no field applied"),
    "cmax": (L.P_CMAX, "N.s/m", "damping coefficient at full field"),
    "csky": (L.P_CSKY, "N.s/m", "skyhook constant"),
    "secondary_stiffness": (L.P_KS, "N/m", "secondary lateral stiffness ks"),
    "secondary_damping": (L.P_CS, "N.s/m", "passive secondary damping cs"),
    "cgnd": (L.P_CGND, "N.s/m", "groundhook constant"),
    "hybrid_weight": (L.P_HYBRID_WEIGHT, "1", "skyhook share of the hybrid SH-GH law"),
    "fc_hz": (L.P_OMEGA_SEL, "Hz", "selector frequency of mixed SH-DV"),
    "fcn_hz": (L.P_OMEGA_SEL, "Hz", "selector frequency of new mixed SH-DV"),
    "fsa_hz": (L.P_OMEGA_SEL, "Hz", "selector frequency of mixed SH-ADD"),
}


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
    out: list[FmuParameter] = []
    for name in names:
        if name in _SCALARS:
            slot, unit, text = _SCALARS[name]
            out.append(FmuParameter(name, slot, unit, text))
        elif name in ("alpha", "beta"):
            n_slot, g_slot = (L.P_N_ALPHA, L.P_ALPHA) if name == "alpha" else (L.P_N_BETA, L.P_BETA)
            for i in range(int(vector[n_slot])):
                out.append(FmuParameter(f"{name}_{i + 1}", g_slot + i, "1",
                                        f"{name} gain of velocity region {i + 1}"))
        elif name in ("alpha_thresholds_m_s", "beta_thresholds_m_s"):
            schedule = name.split("_")[0]
            n_slot, t_slot = (L.P_N_ALPHA, L.P_T) if schedule == "alpha" else (L.P_N_BETA, L.P_L)
            for i in range(int(vector[n_slot]) - 1):
                out.append(FmuParameter(f"{schedule}_threshold_{i + 1}", t_slot + i, "m/s",
                                        f"carbody speed between {schedule} regions {i + 1} "
                                        f"and {i + 2}"))
        else:  # pragma: no cover - a new law parameter needs a line above
            raise AssertionError(f"no FMU mapping for parameter {name!r}")
    return out
