"""axel.hw: the rover's hardware layer from Python — the simulated rover on its CAN bus
(the same master, CiA 402 drives, load cell and supervisor as ``axel hw sim``)."""

from axel._axel import HardwareError, SimRover

__all__ = ["HardwareError", "SimRover"]
