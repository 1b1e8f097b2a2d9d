"""axel.plot: matplotlib pictures of plans and obstacle maps (needs matplotlib; ``axel``
itself does not import it).

- ``plan(p, dem=None, obstacles=None, ax=None)``: the main job's picture (like Fig. 4.20):
  the DEM's heights shaded underneath when given, the obstacles' outlines, the taut tether
  (SHP), the descent and ascent, the anchor, the intermediate anchors and the goal.
- ``obstacles(obstacle_map, ax=None)``: the obstacles (like Fig. 4.16), positive filled red,
  negative filled blue.

Axes are metres in the DEM frame (x across, y down the rows, so y grows downward on the
page as in the DEM's raster); each function returns the ``Axes`` it drew on.
"""

from __future__ import annotations

from typing import Any

from axel._axel import Dem, ObstacleMap, Plan

__all__ = ["obstacles", "plan"]


def _axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(7, 8), layout="constrained")
    return ax


def _frame(ax: Any, title: str) -> None:
    ax.set_xlabel("x across the slope [m]")
    ax.set_ylabel("y down the slope [m]")
    ax.set_aspect("equal")
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", borderaxespad=0.0)


def _outlines(ax: Any, obstacle_map: ObstacleMap) -> None:
    from matplotlib.patches import Polygon

    labelled = set()
    for _, cls, ring in obstacle_map.outlines():
        colour = "tab:red" if cls == "positive" else "tab:blue"
        label = f"{cls} obstacle" if cls not in labelled else None
        labelled.add(cls)
        ax.add_patch(Polygon(ring, closed=True, facecolor=colour, edgecolor=colour, alpha=0.5, label=label))


def obstacles(obstacle_map: ObstacleMap, ax: Any = None) -> Any:
    """Draws the obstacles' outlines; returns the Axes."""
    ax = _axes(ax)
    _outlines(ax, obstacle_map)
    ax.autoscale_view()
    _frame(
        ax,
        f"{obstacle_map.positive} positive, {obstacle_map.negative} negative obstacles",
    )
    return ax


def plan(p: Plan, dem: Dem | None = None, obstacles: ObstacleMap | None = None, ax: Any = None) -> Any:
    """Draws a plan (with the DEM's heights and the obstacles when given); returns the Axes."""
    import numpy as np

    from axel._axel import Dem as _Dem
    from axel._axel import ObstacleMap as _ObstacleMap
    from axel._axel import Plan as _Plan

    if not isinstance(p, _Plan):
        raise TypeError(f"plot.plan takes an axel Plan (axel.plan(...)), got {type(p).__name__}")
    if dem is not None and not isinstance(dem, _Dem):
        raise TypeError(f"dem must be an axel Dem or None, got {type(dem).__name__}")
    if obstacles is not None and not isinstance(obstacles, _ObstacleMap):
        raise TypeError(f"obstacles must be an axel ObstacleMap or None, got {type(obstacles).__name__}")
    ax = _axes(ax)
    if dem is not None:
        x0, y0 = dem.origin_m
        extent = (
            x0 - dem.cell_x_m / 2,
            x0 + dem.cell_x_m * (dem.width - 0.5),
            y0 + dem.cell_y_m * (dem.height - 0.5),
            y0 - dem.cell_y_m / 2,
        )
        image = ax.imshow(dem.heights, cmap="gray", extent=extent, origin="upper")
        ax.figure.colorbar(image, ax=ax, label="height [m]", orientation="horizontal", fraction=0.04, pad=0.08)
    if obstacles is not None:
        _outlines(ax, obstacles)
    shp = p.shp
    ax.plot(shp[:, 0], shp[:, 1], "--", color="tab:purple", lw=1.2, label="taut tether (SHP)")
    ax.plot(p.descent[:, 0], p.descent[:, 1], color="tab:green", lw=4, alpha=0.6, label="descent")
    ax.plot(p.ascent[:, 0], p.ascent[:, 1], color="tab:orange", lw=1.5, label="ascent")
    a, g = np.asarray(p.anchor), np.asarray(p.goal)
    ax.plot(*a, "k^", ms=9, label="anchor")
    ax.plot(*g, "r*", ms=12, label="goal")
    mids = p.intermediate_anchors
    if len(mids):
        ax.plot(mids[:, 0], mids[:, 1], "ko", mfc="none", ms=7, label="intermediate anchors")
    # The picture is the plan's neighbourhood, not the whole DEM.
    pts = np.vstack([p.descent, p.ascent, shp])
    (x_lo, y_lo), (x_hi, y_hi) = pts.min(axis=0), pts.max(axis=0)
    margin = max(0.15 * max(x_hi - x_lo, y_hi - y_lo), 20.0)
    ax.set_xlim(x_lo - margin, x_hi + margin)
    ax.set_ylim(y_hi + margin, y_lo - margin)
    _frame(
        ax,
        f"plan: descent {p.descent_length_m:.0f} m, ascent {p.ascent_length_m:.0f} m, "
        f"max tension {p.max_tension_n:.0f} N",
    )
    return ax
