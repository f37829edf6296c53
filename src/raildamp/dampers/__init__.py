"""Damper models: how the law's coefficient becomes a force (``ideal``, ``lag``)."""

from .base import DEFAULT_DAMPER as DEFAULT_DAMPER, DamperModel as DamperModel
from .base import get_damper as get_damper, list_dampers as list_dampers
from .base import register_damper as register_damper
from .ideal import IdealDamper as IdealDamper
from .lag import LagDamper as LagDamper
