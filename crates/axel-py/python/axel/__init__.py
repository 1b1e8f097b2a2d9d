"""axel: planning and control for tethered rappelling rovers (Axel).

The compiled core is ``axel._axel``; this package re-exports its public surface.
"""

from axel._axel import (
    AxelError,
    Dem,
    DynamicsError,
    PlanError,
    TerrainError,
    TerrainModel,
    __version__,
    synthetic_wall,
)

__all__ = [
    "AxelError",
    "Dem",
    "DynamicsError",
    "PlanError",
    "TerrainError",
    "TerrainModel",
    "__version__",
    "synthetic_wall",
]
