"""axel.hw: the rover's hardware layer (the axel-hw crate) — the simulated rover on its CAN
bus: the same master, CiA 402 drives, load cell and supervisor as ``axel hw sim``; and the
plan executor, which follows a leg of an ``axel.Plan`` in that rover set up as the plan has
it (``follow_plan``, as ``axel hw sim --plan plan.json``), returning a ``PlanRun``.

Errors are ``axel.HardwareError`` (an ``OSError``); a bad argument (an unknown leg or fault,
a speed out of range, a start past the leg's end, a plan without tensions) raises its
subclass ``HardwareValueError``, also a ``ValueError``.
"""

from axel._axel import PlanRun, SimRover, follow_plan
from axel.errors import HardwareError, HardwareValueError

__all__ = ["HardwareError", "HardwareValueError", "PlanRun", "SimRover", "follow_plan"]
