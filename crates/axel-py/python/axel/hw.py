"""axel.hw: the rover's hardware layer (the axel-hw crate) — the simulated rover on its CAN
bus: the same master, CiA 402 drives, load cell and supervisor as ``axel hw sim``.

Errors are ``axel.HardwareError`` (an ``OSError``).
"""

from axel._axel import SimRover
from axel.errors import HardwareError

__all__ = ["HardwareError", "SimRover"]
