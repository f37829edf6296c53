"""Damper models: how the law's coefficient becomes a force (``ideal``, ``lag``, ``bingham``,
``bouc-wen``), the inverse models of the voltage-driven ones, and their loops under
prescribed motion (:func:`characterise`)."""

from .base import DEFAULT_DAMPER as DEFAULT_DAMPER, DamperModel as DamperModel
from .base import get_damper as get_damper, list_dampers as list_dampers
from .base import register_damper as register_damper
from .ideal import IdealDamper as IdealDamper
from .lag import LagDamper as LagDamper
from .bingham import BinghamDamper as BinghamDamper
from .bouc_wen import BoucWenDamper as BoucWenDamper
from .characterise import DamperLoop as DamperLoop, characterise as characterise
from .inverse import INVERSE_MODELS as INVERSE_MODELS
from ..parameters.parts import provide as _provide

# a parameter set checks the damper it names through this lookup (parameters sit below)
_provide("damper", build=get_damper, names=lambda: [cls.name for cls in list_dampers()])

# the public API (tests/test_docstrings.py: each name documented, each re-export listed)
__all__ = [
    "DEFAULT_DAMPER", "DamperModel", "get_damper", "list_dampers", "register_damper",
    "IdealDamper", "LagDamper", "BinghamDamper", "BoucWenDamper", "DamperLoop", "characterise",
    "INVERSE_MODELS"
]
