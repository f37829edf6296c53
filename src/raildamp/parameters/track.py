"""``[track]``: the track a ride runs on, as a parameter file states it.

The keys are the words of ``raildamp ride``'s track options (``--track``, ``--speed-kmh``,
``--seed``, ``--method``, ``--components``, ``--wavelength-min``, ``--wavelength-max``):
the file gives the defaults, an option on the command line wins. The defaults here are
the command's own.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from ..declarations import number
from ..errors import ParameterError
from .speed import check_speeds_kmh

__all__ = ["TrackSpec", "TRACK_METHODS", "TRACK_UNITS"]

#: How a track is synthesised from its spectrum: a sum of cosines, or an inverse FFT.
TRACK_METHODS = ("cosines", "ifft")
#: The unit of each key ("-": none).
TRACK_UNITS = {"track": "-", "speed_kmh": "km/h", "seed": "-", "method": "-",
               "components": "-", "wavelength_min": "m", "wavelength_max": "m"}


@dataclass(frozen=True)
class TrackSpec:
    """The track of a ride (``[track]`` in TOML).

    Parameters
    ----------
    track : str
        A spectrum name (``german-low``, ``german-high``, ``china-hsr``, ``fra-1`` …
        ``fra-6``; checked when the ride runs) or a measured CSV file
        ``position_m,alignment_m``.
    speed_kmh : tuple of float
        The speeds [km/h], each in ``(0, 1000]``.
    seed : int or None
        Seed ``>= 0`` of the synthesis (None: fresh entropy, recorded in the result).
    method : str
        ``cosines`` or ``ifft``.
    components : int
        Number of cosines (``>= 1``).
    wavelength_min, wavelength_max : float
        The band of wavelengths synthesised [m], ``0 < min < max``.
    """

    track: str = "german-low"
    speed_kmh: tuple[float, ...] | float = (200.0,)
    seed: int | None = None
    method: str = "cosines"
    components: int = 4000
    wavelength_min: float = 1.0
    wavelength_max: float = 120.0

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if not isinstance(self.track, str) or not self.track.strip():
            raise ParameterError(f"track must be a spectrum name or a CSV file, got "
                                 f"{self.track!r}")
        speeds = self.speed_kmh if isinstance(self.speed_kmh, (tuple, list)) else (self.speed_kmh,)
        set_("speed_kmh", tuple(float(v) for v in check_speeds_kmh(
            [number(f"speed_kmh[{i}]", v) for i, v in enumerate(speeds)], what="speed_kmh")))
        for name in ("seed", "components"):
            value = getattr(self, name)
            if value is None and name == "seed":
                continue
            if isinstance(value, bool) or not isinstance(value, int) or value < (
                    0 if name == "seed" else 1):
                least = 0 if name == "seed" else 1
                raise ParameterError(f"{name} must be a whole number >= {least}, got {value!r}")
        if self.method not in TRACK_METHODS:
            raise ParameterError(f"method must be one of {', '.join(TRACK_METHODS)}, got "
                                 f"{self.method!r}")
        lo = number("wavelength_min", self.wavelength_min)
        hi = number("wavelength_max", self.wavelength_max)
        if not 0.0 < lo < hi:
            raise ParameterError(f"wavelengths must satisfy 0 < wavelength_min < "
                                 f"wavelength_max, got {lo!r}, {hi!r} m")
        set_("wavelength_min", lo)
        set_("wavelength_max", hi)

    @property
    def is_default(self) -> bool:
        """Whether every key has the ride's default."""
        return self == TrackSpec()

    def to_dict(self) -> dict[str, Any]:
        """The keys that differ from the default, as ``[track]`` of a TOML file."""
        default = TrackSpec()
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value != getattr(default, f.name) and value is not None:
                out[f.name] = list(value) if isinstance(value, tuple) else value
        return out
