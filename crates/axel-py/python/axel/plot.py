"""axel.plot: matplotlib pictures of plans and obstacle maps (needs matplotlib; ``axel``
itself does not import it), in the same visual language as the CLI's PNG/SVG pictures and
``plan.html``: the colours are read from ``palette.json`` beside this file, which axel-plan's
``io::palette`` writes (a Rust test keeps the two equal).

- ``plan(p, dem=None, obstacles=None, ax=None, mu=None, source=None)``: the main job's
  picture (like Fig. 4.20): the terrain's relief as a hillshade stretched to the shown area
  when the DEM is given, the obstacles' outlines, the taut tether (SHP), the descent coloured
  by the rover's tension with the ascent dashed over it (a colour bar beside the axes), the
  anchor, the intermediate anchors and the goal; the title names the DEM (``source``), the
  anchor, the goal and μ when given.
- ``obstacles(obstacle_map, ax=None)``: the obstacles (like Fig. 4.16) in the palette's
  positive and negative colours.
- ``PALETTE``: the palette itself (layers by key: label, color, alpha, width_px, dash_px;
  the value ramp; corridor colours).

Axes are metres in the DEM frame (x across, y down the rows, so y grows downward on the
page as in the DEM's raster); each function returns the ``Axes`` it drew on.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from axel._axel import Dem, ObstacleMap, Plan

__all__ = ["PALETTE", "obstacles", "plan"]

PALETTE: dict[str, Any] = json.loads((Path(__file__).with_name("palette.json")).read_text())


def _colour(key: str) -> str:
    return str(PALETTE["layers"][key]["color"])


def _ramp() -> Any:
    from matplotlib.colors import LinearSegmentedColormap

    return LinearSegmentedColormap.from_list("axel_ramp", PALETTE["ramp"])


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
    ax.set_title(title, fontsize="medium", loc="left")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", borderaxespad=0.0)


def _outlines(ax: Any, obstacle_map: ObstacleMap) -> None:
    from matplotlib.patches import Polygon

    labelled = set()
    for _, cls, ring in obstacle_map.outlines():
        key = "positive" if cls == "positive" else "negative"
        colour = _colour(key)
        label = PALETTE["layers"][key]["label"] if cls not in labelled else None
        labelled.add(cls)
        ax.add_patch(
            Polygon(ring, closed=True, facecolor=colour, edgecolor=colour, alpha=PALETTE["layers"][key]["alpha"], label=label)
        )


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


def _hillshade(dem: Dem, x_lim: tuple[float, float], y_lim: tuple[float, float]) -> tuple[Any, tuple[float, ...]]:
    """The relief above each row's plane (the wall's mean slope removed) over the shown
    window of the DEM, Lambert-shaded from the upper left and stretched to its own 1st-99th
    percentiles (the shown area's relief uses the whole grey ramp); returns the image and its
    extent."""
    import numpy as np

    x0, y0 = dem.origin_m
    cx, cy = dem.cell_x_m, dem.cell_y_m
    c0 = max(int(np.floor((min(x_lim) - x0) / cx)), 0)
    c1 = min(int(np.ceil((max(x_lim) - x0) / cx)) + 1, dem.width)
    r0 = max(int(np.floor((min(y_lim) - y0) / cy)), 0)
    r1 = min(int(np.ceil((max(y_lim) - y0) / cy)) + 1, dem.height)
    z = np.asarray(dem.heights, dtype=float)[r0:r1, c0:c1]
    gy, gx = np.gradient(z, cy, cx)
    gy = gy - np.nanmean(gy, axis=1, keepdims=True)
    shade = (0.5 * gx + 0.5 * gy + np.sqrt(0.5)) / np.sqrt(gx * gx + gy * gy + 1.0)
    lo, hi = np.nanpercentile(shade, [1, 99])
    g0, g1 = PALETTE["hillshade_grey"]
    grey = (g0 + (g1 - g0) * np.clip((shade - lo) / max(hi - lo, 1e-9), 0, 1)) / 255.0
    extent = (x0 + cx * (c0 - 0.5), x0 + cx * (c1 - 0.5), y0 + cy * (r1 - 0.5), y0 + cy * (r0 - 0.5))
    return grey, extent


def plan(
    p: Plan,
    dem: Dem | None = None,
    obstacles: ObstacleMap | None = None,
    ax: Any = None,
    mu: float | None = None,
    source: str | None = None,
) -> Any:
    """Draws a plan (with the terrain's hillshade and the obstacles when given); returns the
    Axes. ``mu`` and ``source`` (the DEM's name) go into the title when given."""
    import numpy as np
    from matplotlib.collections import LineCollection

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
    shp = p.shp
    # The picture is the plan's neighbourhood, not the whole DEM.
    pts = np.vstack([p.descent, p.ascent, shp])
    (x_lo, y_lo), (x_hi, y_hi) = pts.min(axis=0), pts.max(axis=0)
    margin = max(0.15 * max(x_hi - x_lo, y_hi - y_lo), 20.0)
    x_lim = (x_lo - margin, x_hi + margin)
    y_lim = (y_hi + margin, y_lo - margin)
    if dem is not None:
        grey, extent = _hillshade(dem, x_lim, y_lim)
        ax.imshow(grey, cmap="gray", vmin=0, vmax=1, extent=extent, origin="upper", interpolation="nearest")
    if obstacles is not None:
        _outlines(ax, obstacles)
    layers = PALETTE["layers"]
    ax.plot(
        shp[:, 0], shp[:, 1], "--", color=_colour("shp"), lw=1.2, dashes=layers["shp"]["dash_px"], label="taut tether (SHP)"
    )
    d = p.descent
    t = np.asarray(p.descent_tension_n, dtype=float)
    # The descent: a dark casing, its segments coloured by the rover's tension over it.
    ax.plot(d[:, 0], d[:, 1], color=PALETTE["ink"], lw=5.5, solid_capstyle="round", label="descent")
    segs = np.stack([d[:-1], d[1:]], axis=1)
    lc = LineCollection(segs, cmap=_ramp(), linewidths=4.0, capstyle="round")
    lc.set_array(np.nan_to_num(t[:-1], nan=float(np.nanmin(t)) if np.isfinite(t).any() else 0.0))
    ax.add_collection(lc)
    # The colour bar right of the axes, below the legend (which is at their upper right).
    cax = ax.inset_axes((1.04, 0.0, 0.04, 0.45))
    ax.figure.colorbar(lc, cax=cax, label="rover tension, descent [N]")
    ax.plot(
        p.ascent[:, 0],
        p.ascent[:, 1],
        color=_colour("ascent"),
        lw=1.8,
        dashes=(5, 3),
        label="ascent",
    )
    a, g = np.asarray(p.anchor), np.asarray(p.goal)
    ax.plot(*a, "D", color=_colour("anchor"), mec=PALETTE["ink"], ms=9, label="anchor")
    ax.plot(*g, "D", color=_colour("goal"), mec=PALETTE["ink"], ms=9, label="goal")
    mids = p.intermediate_anchors
    if len(mids):
        ax.plot(mids[:, 0], mids[:, 1], "o", color=_colour("intermediate"), mec=PALETTE["ink"], ms=7, label="intermediate anchors")
    ax.set_xlim(*x_lim)
    ax.set_ylim(*y_lim)
    where = f" on {source}" if source else ""
    mu_text = f", μ = {mu:.2f}" if mu is not None else ""
    _frame(
        ax,
        f"plan{where}\nanchor ({a[0]:.0f}, {a[1]:.0f}) m → goal ({g[0]:.0f}, {g[1]:.0f}) m{mu_text}\n"
        f"descent {p.descent_length_m:.0f} m, ascent {p.ascent_length_m:.0f} m, "
        f"max tension {p.max_tension_n:.0f} N",
    )
    return ax
