"""axel.terrain: DEMs, terrain planes and obstacle detection (the axel-terrain crate).

- ``Dem``: heights on a regular grid (metres; DEM frame: x across the columns, y down the
  rows, z up), from any 2-D float array with ``cell_x_m``/``cell_y_m`` and ``origin_m``
  (centre of cell (0, 0)), from a file (``Dem.read``), or from a rasterio dataset
  (``Dem.from_rasterio``: north-up or rotated, the rotation kept in ``map_frame``);
  ``Dem.to_xarray()`` gives an ``xarray.DataArray``. A writable float32 array that owns its
  memory in C order is lent without a copy (and made read-only; ``copy=True`` keeps it
  writable); anything else is copied to float32. ``Dem.map_frame`` is its georeference
  (``map_frame=`` to set one), ``dem_to_map`` / ``map_to_dem`` convert points; a pickled
  ``Dem`` keeps all of it.
- ``synthetic_wall``: the seeded crater wall standing in for Shackleton's north wall (§4.7).
- ``TerrainModel``: one plane per DEM row, tether-free or tether-demand (§4.3).
- ``detect_obstacles`` → ``ObstacleMap``: obstacles by sloped-terrain compatibility
  (Definition 4.4), with labels, the obstacle table, outlines and exports.
- ``detect_obstacles_streaming(path, ...)`` → ``StreamedObstacles``: the same detection on
  a DEM file larger than memory, read band by band (``band_rows=`` or
  ``memory_budget_mb=``), about 1 byte per point instead of about 10: the same obstacle
  table and counts; the label grid goes to ``labels_out=`` (a GeoTIFF) instead of memory.

The long calls (``synthetic_wall``, ``detect_obstacles``, ``detect_obstacles_streaming``)
release the GIL, report ``progress=`` band by band (a callable ``(stage, done, total)``,
``done / total`` the fraction done, or ``True`` for a text bar) and stop within a band on
Ctrl-C.

Errors are ``axel.DemError`` (a ``ValueError``; ``DemFileNotFoundError`` for a missing file).
"""

from __future__ import annotations

from typing import Any

from axel._axel import (
    Dem,
    ObstacleMap,
    StreamedObstacles,
    TerrainModel,
    _grid_of_transform,
    detect_obstacles,
    detect_obstacles_streaming,
    synthetic_wall,
)
from axel.errors import DemError, DemFileNotFoundError

__all__ = [
    "Dem",
    "DemError",
    "DemFileNotFoundError",
    "ObstacleMap",
    "StreamedObstacles",
    "TerrainModel",
    "detect_obstacles",
    "detect_obstacles_streaming",
    "synthetic_wall",
]


def _dem_from_rasterio(dataset: Any, band: int = 1) -> Dem:
    """A ``Dem`` from an open rasterio dataset (band ``band``), north-up or rotated.

    North-up, the DEM frame's x is the easting and y the negative northing (rows grow
    southward), so ``origin_m`` is (easting, −northing) of the centre of pixel (0, 0). A
    rotated transform (a rotation and positive cell sizes, as axel's own GeoTIFF reader
    takes a rotated ``ModelTransformation``) keeps the DEM frame along the pixel axes:
    ``map_frame`` holds the rotation, ``dem_to_map`` gives what ``dataset.xy`` gives.
    Sheared or mirrored transforms, and geographic CRSs (cells in degrees: read those with
    ``Dem.read``, which resamples them), raise ``DemError``. No-data pixels (the dataset's
    mask) become the DEM's no-data mask.
    """
    import numpy as np

    transform = tuple(dataset.transform)[:6]
    crs = getattr(dataset, "crs", None)
    if crs is not None and crs.is_geographic:
        # Degrees are no metres: the grid must be resampled onto a metric one first.
        raise DemError(
            f"{getattr(dataset, 'name', 'the dataset')}: a geographic CRS ({crs}), cells in "
            "degrees; Dem.from_rasterio takes metric grids. Read the file with "
            "axel.Dem.read(path, body_radius_m=..., resample_cell_m=...), which resamples it "
            "to a local metric grid (map_frame gives lon/lat back)"
        )
    cell_x_m, cell_y_m, origin_m, frame = _grid_of_transform(transform)
    heights = dataset.read(band, masked=True)
    mask = np.ma.getmaskarray(heights)
    # float32 (the DEM's storage, the same rounding) in a fresh array: lent without a copy.
    data = np.ma.filled(heights.astype(np.float32), np.nan)
    return Dem(
        data,
        cell_x_m=cell_x_m,
        cell_y_m=cell_y_m,
        origin_m=origin_m,
        nodata=mask if mask.any() else None,
        map_frame=frame,
    )


def _dem_to_xarray(dem: Dem) -> Any:
    """The DEM as an ``xarray.DataArray`` ``height_m`` with dims ("y", "x") and coordinates in
    metres (DEM frame), no-data cells NaN."""
    import numpy as np
    import xarray as xr

    x0, y0 = dem.origin_m
    x = x0 + dem.cell_x_m * np.arange(dem.width)
    y = y0 + dem.cell_y_m * np.arange(dem.height)
    return xr.DataArray(
        dem.heights,
        dims=("y", "x"),
        coords={"y": ("y", y, {"units": "m"}), "x": ("x", x, {"units": "m"})},
        name="height_m",
        attrs={
            "units": "m",
            "cell_x_m": dem.cell_x_m,
            "cell_y_m": dem.cell_y_m,
            "frame": "DEM: x across the columns, y down the rows, z up",
        },
    )
