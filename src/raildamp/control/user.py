"""User-written control laws, run at compiled speed without touching the engine.

A user law is a numba-compilable function with the built-in signature::

    @numba.njit
    def my_law(d, vr, v_body, a_body, p):
        ...
        return c

with ``d = y1 − y2`` [m], ``vr = ẏ1 − ẏ2`` [m/s], ``v_body = ẏ1`` [m/s], ``a_body = ÿ1``
[m/s²] (held from the previous step) and ``p`` a float64 vector whose first two entries are
``cmin`` and ``cmax`` [N·s/m], followed by the user's own ``parameters``. The engine clips
the returned coefficient to [cmin, cmax] (NaN → cmin), so a user law can never inject
energy. The engine is specialised once per user law (compiled in-process, not cached).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..errors import ParameterError

if TYPE_CHECKING:  # the parameter set is built from this layer's declarations (one above)
    from ..parameters import ParameterSet

__all__ = ["UserLaw"]


@dataclass(frozen=True)
class UserLaw:
    """A user-written law.

    Parameters
    ----------
    name : str
        Name used in results and tables.
    kernel : callable
        ``numba.njit`` function ``c = kernel(d, vr, v_body, a_body, p)``.
    parameters : sequence of float
        The user's parameter values, appended after ``cmin, cmax`` in ``p``.
    label : str, optional
        Legend label (default: ``name``).
    references : tuple of str, optional
        Where the law comes from (shown by ``raildamp laws`` and in reports).
    """

    name: str
    kernel: Callable = field(repr=False)
    parameters: tuple[float, ...] = ()
    label: str = ""
    references: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not _is_compiled(self.kernel):
            what = (f"the plain Python function {self.kernel.__name__!r}"
                    if callable(self.kernel) else f"{type(self.kernel).__name__} {self.kernel!r}")
            raise ParameterError(
                f"{type(self).__name__} {self.name!r}: the law must be a @numba.njit "
                f"function {self._signature}, got {what}; decorate it with "
                f"@numba.njit (see examples/user_law.py)")
        values = tuple(float(v) for v in self.parameters)
        if not all(np.isfinite(values)):
            raise ParameterError(f"{type(self).__name__} {self.name!r}: parameters must be "
                                 "finite")
        object.__setattr__(self, "parameters", values)
        if not self.label:
            object.__setattr__(self, "label", self.name)

    _signature = "c = law(d, vr, v_body, a_body, p)"
    semi_active = True
    uses_acceleration = True  #: a user law may read ``a_body``: never reuse its end value
    components = None
    selector = None
    law_id = -1

    def pack(self, params: ParameterSet) -> np.ndarray:
        """``[cmin, cmax, *parameters]`` as float64."""
        return np.array([params.damper.cmin, params.damper.cmax, *self.parameters])


def _is_compiled(kernel) -> bool:
    """True for a numba-compiled function (see :func:`raildamp._jit.is_compiled`)."""
    from .._jit import is_compiled

    return is_compiled(kernel)
