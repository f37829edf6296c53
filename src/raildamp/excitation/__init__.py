"""Excitations: the inputs ``yw(t)`` at the wheel/rail contact."""

from .sampled import SampledInput as SampledInput
from .sine import Chirp as Chirp, SteppedSine as SteppedSine, frequency_grid as frequency_grid
