"""axel.plan: tethered motion planning (the axel-plan crate, Fig. 4.8).

- ``plan(dem, anchor, goal, mu=0.3, ...)`` → ``Plan``: a round trip from the anchor to the
  goal (points (x, y) in metres, DEM frame), or ``InfeasiblePlan`` with every sleeve's
  failure in ``details``. ``axel.plan(...)`` (this module called) is the same function.
- ``Planner(dem, mu=..., ...)``: planes, obstacles and controllable angles built once, then
  ``planner.plan(anchor, goal)`` for many goals; it pickles (its DEM and options), so one
  built once can be scattered to Dask workers (see ``axel.sweep``).
  ``planner.sleeves(anchor, goal, k)`` is ``axel sleeves --json`` (the same keys and numbers)
  and ``planner.region(anchor, goal)`` the region it searches (the tether holes cut out);
  ``Region.from_obstacles(found, ...)`` is another region, the detection's positive
  obstacles only.
- ``Plan``: descent and ascent waypoints as (N, 2) arrays, predicted tensions (newtons),
  lengths (metres), ``to_json``/``from_json``/``to_geojson``/``write_png``; it pickles.
- ``replan(planner, plan, at, obstacles=[...], geojson=...)`` → ``Replan``: the rover at
  ``at`` on its descent has seen new obstacles; continue in the laid tether's class or retreat
  along it (``mode``, ``retreat_to``, ``plan``).
- ``campaign(dem, anchors, goals, ...)`` / ``planner.campaign(anchors, goals, ...)`` →
  ``Campaign``: the targets grouped into rappels from candidate anchors, each a ``Mission``;
- ``mission(dem, anchor, goals, ...)`` / ``planner.mission(anchor, goals, ...)`` →
  ``Mission``: one rappel visiting several targets and back, the tether's state in the search
  (``order``, ``legs()`` numpy columns per leg, ``unvisited`` with reasons, ``check()``,
  ``to_geojson``/``write_png``).
- The geometry of §4.5: ``Region`` (the tether-demand polygon with obstacle holes), ``Btm``
  (its triangulation), ``Sleeve``/``SleeveIter`` (best-first homotopy classes), ``Shp`` (the
  taut tether).

Long calls take ``progress=`` (a callable ``(stage, done, total)`` or ``True`` for a text
bar), release the GIL and honour Ctrl-C. One ``Planner`` may plan from many Python threads at
once, each result the one a lone call gives; Ctrl-C raises ``KeyboardInterrupt`` in the main
thread within about 50 ms, its interrupted plan finishing unused on the planner's threads
(the building of a planner stops). Errors are ``axel.PlanError`` (a ``ValueError``).
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

from axel._axel import (
    Btm,
    Campaign,
    Mission,
    Plan,
    Planner,
    Region,
    Replan,
    Shp,
    Sleeve,
    SleeveIter,
    campaign,
    mission,
    plan,
    replan,
)
from axel.errors import InfeasiblePlan, PlanError

__all__ = [
    "Btm",
    "Campaign",
    "InfeasiblePlan",
    "Mission",
    "Plan",
    "PlanError",
    "Planner",
    "Region",
    "Replan",
    "Shp",
    "Sleeve",
    "SleeveIter",
    "campaign",
    "mission",
    "plan",
    "replan",
]


class _CallableModule(types.ModuleType):
    """``axel.plan`` is both this module and, called, ``axel.plan.plan`` (the name users had
    before the package had submodules)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Plan:
        return plan(*args, **kwargs)

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        # Pickled as what it is, the module imported by name: cloudpickle takes the modules a
        # function uses along with it (a function calling `axel.Planner(...).plan(...)` takes
        # `axel.plan`), and a module subclass does not pickle by itself.
        return (importlib.import_module, (self.__name__,))


sys.modules[__name__].__class__ = _CallableModule
