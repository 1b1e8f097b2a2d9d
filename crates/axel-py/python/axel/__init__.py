"""axel: planning and control for tethered rappelling rovers (Axel).

Submodules mirror the Rust crates over the one compiled extension ``axel._axel``:

- ``axel.terrain``: DEMs, terrain planes, obstacle detection (axel-terrain);
- ``axel.dyn``: rovers, tension, simulation (axel-dyn);
- ``axel.plan``: regions, sleeves, the planner and its plans (axel-plan); ``axel.plan(...)``
  called directly plans one round trip;
- ``axel.hw``: the simulated rover on its CAN bus (axel-hw);
- ``axel.errors``: ``AxelError`` and its subclasses ``DemError``, ``PlanError``, ``DynError``,
  ``HardwareError``;
- ``axel.sweep``: parameter sweeps, locally or on a Dask cluster;
- ``axel.plot``: matplotlib pictures of plans and obstacle maps (needs matplotlib).

Units are SI and suffixed (``tension_n``, ``length_m``); degrees only in ``_deg`` names.
The most used names are also here at the top level.
"""

from axel import dyn, errors, hw, plan, sweep, terrain
from axel._axel import (
    Btm,
    Campaign,
    Dem,
    Mission,
    ObstacleMap,
    Plan,
    Planner,
    Region,
    Replan,
    Rover,
    Shp,
    Sleeve,
    SleeveIter,
    StreamedObstacles,
    TerrainModel,
    __version__,
    campaign,
    coulomb_max_tether_angle_deg,
    detect_obstacles,
    detect_obstacles_streaming,
    held_pose_tension,
    largest_surmountable_obstacle_m,
    ledge_climb,
    mission,
    replan,
    simulate,
    static_tension,
    steepest_climbable_slope_deg,
    synthetic_wall,
)
from axel.errors import (
    AxelError,
    DemError,
    DynamicsError,
    DynError,
    HardwareError,
    InfeasiblePlan,
    PlanError,
    TerrainError,
)

__all__ = [
    "dyn",
    "errors",
    "hw",
    "plan",
    "sweep",
    "terrain",
    "AxelError",
    "Btm",
    "Campaign",
    "Dem",
    "DemError",
    "DynError",
    "DynamicsError",
    "HardwareError",
    "InfeasiblePlan",
    "Mission",
    "ObstacleMap",
    "Plan",
    "PlanError",
    "Planner",
    "Region",
    "Replan",
    "Rover",
    "Shp",
    "Sleeve",
    "SleeveIter",
    "StreamedObstacles",
    "TerrainError",
    "TerrainModel",
    "__version__",
    "campaign",
    "coulomb_max_tether_angle_deg",
    "detect_obstacles",
    "detect_obstacles_streaming",
    "held_pose_tension",
    "largest_surmountable_obstacle_m",
    "ledge_climb",
    "mission",
    "replan",
    "simulate",
    "static_tension",
    "steepest_climbable_slope_deg",
    "synthetic_wall",
]


def __getattr__(name: str) -> object:
    # ``axel.plot`` imports matplotlib, so it is loaded on first use only.
    if name == "plot":
        import importlib

        return importlib.import_module("axel.plot")
    raise AttributeError(f"module 'axel' has no attribute {name!r}")
