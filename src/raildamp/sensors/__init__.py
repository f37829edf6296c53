"""Sensor chains: what the controller sees of the vehicle (``perfect``, ``typical``)."""

from .base import DEFAULT_SENSORS as DEFAULT_SENSORS, SensorChain as SensorChain
from .base import get_sensors as get_sensors, list_sensors as list_sensors
from .base import register_sensors as register_sensors
from .perfect import PerfectSensors as PerfectSensors
from .typical import ESTIMATORS as ESTIMATORS, TypicalSensors as TypicalSensors
from ..parameters.parts import provide as _provide

# a parameter set checks the sensors it names through this lookup (parameters sit below)
_provide("sensors", build=get_sensors, names=lambda: [cls.name for cls in list_sensors()])

# the public API (tests/test_docstrings.py: each name documented, each re-export listed)
__all__ = [
    "DEFAULT_SENSORS", "SensorChain", "get_sensors", "list_sensors", "register_sensors",
    "PerfectSensors", "ESTIMATORS", "TypicalSensors"
]
