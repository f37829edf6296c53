"""Metrics: transmissibility, crossover frequencies, comparisons, ride comfort."""

from .crossover import all_crossings as all_crossings, crossover_frequency as crossover_frequency
from .transmissibility import (
    acceleration_transmissibility as acceleration_transmissibility,
    percentage_change as percentage_change,
)
