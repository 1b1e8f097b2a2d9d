"""axel: planning and control for tethered rappelling rovers (Axel).

The compiled core is ``axel._axel``; this package re-exports its public surface.
"""

from axel._axel import (  # noqa: F401
    AxelError,
    DynamicsError,
    PlanError,
    TerrainError,
    __version__,
)
