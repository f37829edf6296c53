"""The H1 transmissibility of each law on a random track at one speed
(:func:`random_input_transmissibility`, :class:`RandomInputResult`): the engine is driven
by the track's alignment, and the carbody displacement over the input displacement is
estimated from their histories.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from ..control import ControlLaw, get_law
from ..errors import ParameterError
from ..excitation.track import TrackIrregularity
from ..parameters import ParameterSet
from .ride_track import _check_speeds, _sampled_input, _track_description, prepare_track
from .selector import resolve_selector_frequencies, selector_records_dict

__all__ = ["RandomInputResult", "random_input_transmissibility"]


@dataclass(frozen=True, eq=False)
class RandomInputResult:
    """H1 transmissibility Y1/Yw of each law driven by a track at one speed.

    Attributes
    ----------
    laws : tuple of str
    speed_kmh : float
    transmissibility : tuple of Transmissibility
        One per law (:class:`raildamp.metrics.random_input.Transmissibility`): |H1| of the
        carbody lateral displacement over the input displacement, equal to the
        acceleration transmissibility |Ÿ1/Ÿw|.
    track : TrackIrregularity
    settings : dict
    """

    laws: tuple[str, ...]
    speed_kmh: float
    transmissibility: tuple
    track: TrackIrregularity = field(repr=False)
    settings: dict = field(repr=False)

    def of(self, law: str):
        """The Transmissibility of ``law``."""
        if law not in self.laws:
            from ..errors import did_you_mean

            raise did_you_mean(law, self.laws, what="law in this result")
        return self.transmissibility[self.laws.index(law)]


def random_input_transmissibility(laws: Sequence[str | ControlLaw] = ("passive",), *,
                                  speed_kmh: float = 200.0, track="german-low",
                                  params: ParameterSet | None = None, duration: float = 200.0,
                                  dt: float = 1e-3, settle: float = 10.0,
                                  seed: int | None = None, method: str = "cosines",
                                  wavelength_min_m: float = 1.0,
                                  wavelength_max_m: float = 120.0,
                                  nperseg: int | None = None,
                                  band_hz: tuple[float, float] | None = None
                                  ) -> RandomInputResult:
    """H1 = S_{yw,y1}/S_{yw,yw} from the engine driven by a track at ``speed_kmh``.

    The histories y1(t), yw(t) after ``settle`` (every step) go to
    :func:`raildamp.metrics.random_input.h1_transmissibility`. For the passive (linear) law
    H1 estimates the closed form :meth:`QuarterLateralModel.frequency_response`; for a
    semi-active law it is the best linear fit at this input level (input-dependent).
    ``nperseg`` default: 2^14 samples (resolution 1/(2^14·dt), 0.061 Hz at 1 ms), or the
    record if shorter.
    """
    from ..metrics.random_input import h1_transmissibility
    from ..simulate import Controller, simulate

    law_objs = [get_law(l) for l in laws]
    if not law_objs:
        raise ParameterError("no law given")
    speeds = _check_speeds(speed_kmh)
    if speeds.size != 1:
        raise ParameterError("random_input_transmissibility takes one speed")
    for name, val in (("duration", duration), ("dt", dt)):
        if not (math.isfinite(float(val)) and float(val) > 0):
            raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
    if not (0.0 <= float(settle) < float(duration)):
        raise ParameterError(f"settle must lie in [0, duration), got {settle!r} s")
    params = ParameterSet() if params is None else params
    trk = prepare_track(track, length_m=float(speeds[0]) / 3.6 * duration, seed=seed,
                        method=method, wavelength_min_m=wavelength_min_m,
                        wavelength_max_m=wavelength_max_m)
    exc = _sampled_input(trk, speeds, duration=duration, dt=dt)
    resolved, selectors = resolve_selector_frequencies(law_objs, params)
    res = simulate([Controller(l, resolved) for l in law_objs], exc, duration=duration, dt=dt,
                   settle=settle, history_every=1)
    k0 = int(round(settle / dt))
    y_in, y_out = res.history_signal("yw_m")[:, 0, k0:], res.history_signal("y1_m")[:, 0, k0:]
    seg = int(nperseg) if nperseg is not None else min(y_in.shape[1], 1 << 14)
    out = tuple(h1_transmissibility(y_in[i], y_out[i], 1.0 / dt, nperseg=seg, band_hz=band_hz)
                for i in range(len(law_objs)))
    settings = {"duration_s": duration, "dt_s": dt, "settle_s": settle, "nperseg": seg,
                "signals": "input yw_m, output y1_m", "track": _track_description(trk),
                "parameters": resolved.to_dict(),
                "selector_frequencies": selector_records_dict(selectors)}
    return RandomInputResult(laws=tuple(l.name for l in law_objs), speed_kmh=float(speeds[0]),
                             transmissibility=out, track=trk, settings=settings)
