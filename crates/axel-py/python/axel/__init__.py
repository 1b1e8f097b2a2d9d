"""axel: planning and control for tethered rappelling rovers (Axel).

The compiled core is ``axel._axel``; this package re-exports its public surface.
"""

from axel import hw
from axel._axel import (
    AxelError,
    Btm,
    Dem,
    DynamicsError,
    HardwareError,
    ObstacleMap,
    PlanError,
    Region,
    Rover,
    Shp,
    Sleeve,
    SleeveIter,
    TerrainError,
    TerrainModel,
    __version__,
    coulomb_max_tether_angle_deg,
    detect_obstacles,
    largest_surmountable_obstacle_m,
    ledge_climb,
    simulate,
    static_tension,
    steepest_climbable_slope_deg,
    synthetic_wall,
)

__all__ = [
    "hw",
    "AxelError",
    "Btm",
    "Dem",
    "DynamicsError",
    "HardwareError",
    "ObstacleMap",
    "PlanError",
    "Region",
    "Rover",
    "Shp",
    "Sleeve",
    "SleeveIter",
    "TerrainError",
    "TerrainModel",
    "__version__",
    "coulomb_max_tether_angle_deg",
    "detect_obstacles",
    "largest_surmountable_obstacle_m",
    "ledge_climb",
    "simulate",
    "static_tension",
    "steepest_climbable_slope_deg",
    "synthetic_wall",
]
