"""Studies built on the engine: sweeps (with crossovers), reproduction, tuning, grids."""

from .sweep import (
    Crossover as Crossover,
    SweepResult as SweepResult,
    carbody_resonance_hz as carbody_resonance_hz,
    run_sweep as run_sweep,
)
