"""Laws over many dampers at once: a user law that reads the whole measurement vector.

A single-damper law (built-in or :class:`~raildamp.control.UserLaw`) runs on each damper
of a model from that damper's own signals. A *vector* law sets every damper from the
whole measurement vector at once, e.g. a modal skyhook on carbody lateral and yaw::

    @numba.njit
    def my_law(m, p, c):          # m: measured vector, p: [cmin, cmax, *parameters]
        for j in range(c.shape[0]):
            c[j] = ...

``m`` holds, for each damper ``j``, ``m[4j:4j+4] = (d_j, vr_j, v_body_j, a_body_j)``
(what the sensor chain measured), then the model's extra ``measurement_signals``. The
engine clips every ``c[j]`` to [cmin, cmax] (NaN → cmin): a vector law cannot inject
energy either.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ParameterError
from ..parameters import ParameterSet

__all__ = ["VectorLaw"]


@dataclass(frozen=True)
class VectorLaw:
    """A user law that sets every damper from the whole measurement vector.

    Parameters
    ----------
    name : str
        Name used in results and tables.
    kernel : callable
        ``numba.njit`` function ``kernel(m, p, c)`` writing one coefficient per damper.
    parameters : sequence of float
        The user's parameter values, appended after ``cmin, cmax`` in ``p``.
    label : str, optional
        Legend label (default: ``name``).
    """

    name: str
    kernel: Callable = field(repr=False)
    parameters: tuple[float, ...] = ()
    label: str = ""
    references: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not hasattr(self.kernel, "py_func"):
            raise ParameterError(f"VectorLaw {self.name!r}: the law must be a @numba.njit "
                                 "function kernel(m, p, c)")
        values = tuple(float(v) for v in self.parameters)
        if not all(np.isfinite(values)):
            raise ParameterError(f"VectorLaw {self.name!r}: parameters must be finite")
        object.__setattr__(self, "parameters", values)
        if not self.label:
            object.__setattr__(self, "label", self.name)

    semi_active = True
    uses_acceleration = True
    components = None
    selector = None
    law_id = -1

    def pack(self, params: ParameterSet) -> np.ndarray:
        """``[cmin, cmax, *parameters]`` as float64."""
        return np.array([params.damper.cmin, params.damper.cmax, *self.parameters])
