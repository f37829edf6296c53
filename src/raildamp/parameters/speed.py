"""The vehicle's speed: the one check every speed passes where it enters.

A speed is positive, finite and at most :data:`MAX_SPEED_KMH`. The fastest wheel–rail run
is 574.8 km/h (TGV, 2007); far above it the track's wavelengths map to frequencies no
model or step resolves, and a result there would be a number without a meaning.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["MAX_SPEED_KMH", "check_speeds_kmh"]

#: The highest speed any command runs at [km/h].
MAX_SPEED_KMH = 1000.0


def check_speeds_kmh(speed_kmh, *, what: str = "speed_kmh") -> np.ndarray:
    """``speed_kmh`` (one speed or a 1-D list) as a float array [km/h], checked.

    Parameters
    ----------
    speed_kmh : float or sequence of float
        The speeds [km/h].
    what : str
        How the message names them (``"--speed-kmh"``, ``"speed_kmh"``).

    Returns
    -------
    ndarray of float, shape (n,)
        The speeds.

    Raises
    ------
    ParameterError
        Not numbers, empty, not 1-D, or a speed outside ``(0, MAX_SPEED_KMH]``.
    """
    try:
        v = np.atleast_1d(np.asarray(speed_kmh, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be numbers, got {speed_kmh!r}") from None
    if v.ndim != 1 or v.size == 0:
        raise ParameterError(f"{what} must be one speed or a 1-D list of speeds")
    bad = ~(np.isfinite(v) & (v > 0.0) & (v <= MAX_SPEED_KMH))
    if bad.any():
        raise ParameterError(f"{what} must lie in (0, {MAX_SPEED_KMH:g}] km/h, got "
                             f"{', '.join(f'{x:g}' for x in v[bad][:3])}")
    return v
