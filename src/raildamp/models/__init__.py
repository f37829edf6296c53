"""Vehicle models: what moves (the numbers live in :mod:`raildamp.parameters`)."""

from .quarter_lateral import Mode as Mode, QuarterLateralModel as QuarterLateralModel
