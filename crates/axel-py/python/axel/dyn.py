"""axel.dyn: the rover's dynamics and statics (the axel-dyn crate).

- ``Rover``: a rover description (presets ``axel1``, ``axel1_ledge``, ``axel2``, or TOML/JSON).
- ``simulate``: the multiple-model dynamics (§4.2), a dict of numpy arrays with suffixed
  units (``time_s``, ``tension_n``, ``tether_length_m``, ``forces_n``, ``normal_n``, ...).
- ``static_tension`` (Eq. 5.1), ``held_pose_tension`` (Table 5.1 in the full model),
  ``ledge_climb`` (§5.2), ``largest_surmountable_obstacle_m`` and
  ``steepest_climbable_slope_deg`` (chapter 3), ``coulomb_max_tether_angle_deg`` (Eq. 4.41).

Degrees appear only at this edge, in names ending ``_deg``. Errors are ``axel.DynError``
(a ``ValueError``).
"""

from axel._axel import (
    Rover,
    coulomb_max_tether_angle_deg,
    held_pose_tension,
    largest_surmountable_obstacle_m,
    ledge_climb,
    simulate,
    static_tension,
    steepest_climbable_slope_deg,
)
from axel.errors import DynError

__all__ = [
    "DynError",
    "Rover",
    "coulomb_max_tether_angle_deg",
    "held_pose_tension",
    "largest_surmountable_obstacle_m",
    "ledge_climb",
    "simulate",
    "static_tension",
    "steepest_climbable_slope_deg",
]
