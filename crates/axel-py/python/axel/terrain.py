"""axel.terrain: DEMs, terrain planes and obstacle detection (the axel-terrain crate).

- ``Dem``: heights on a regular grid (metres; DEM frame: x across the columns, y down the
  rows, z up), from any 2-D float array with ``cell_x_m``/``cell_y_m`` and ``origin_m``
  (centre of cell (0, 0)), from a file (``Dem.read``), or from a rasterio dataset
  (``Dem.from_rasterio``); ``Dem.to_xarray()`` gives an ``xarray.DataArray``. A writable
  float32 array that owns its memory in C order is lent without a copy (and made
  read-only; ``copy=True`` keeps it writable); anything else is copied to float32.
  ``Dem.map_frame`` is its georeference (``map_frame=`` to set one), ``dem_to_map`` /
  ``map_to_dem`` convert points; a pickled ``Dem`` keeps all of it.
- ``synthetic_wall``: the seeded crater wall standing in for Shackleton's north wall (§4.7).
  It and ``detect_obstacles`` report ``progress=`` band by band (``done / total`` is the
  fraction done) and stop within a band on Ctrl-C.
- ``TerrainModel``: one plane per DEM row, tether-free or tether-demand (§4.3).
- ``detect_obstacles`` → ``ObstacleMap``: obstacles by sloped-terrain compatibility
  (Definition 4.4), with labels, the obstacle table, outlines and exports.

Errors are ``axel.DemError`` (a ``ValueError``; ``DemFileNotFoundError`` for a missing file).
"""

from __future__ import annotations

from typing import Any

from axel._axel import Dem, ObstacleMap, TerrainModel, detect_obstacles, synthetic_wall
from axel.errors import DemError, DemFileNotFoundError

__all__ = [
    "Dem",
    "DemError",
    "DemFileNotFoundError",
    "ObstacleMap",
    "TerrainModel",
    "detect_obstacles",
    "synthetic_wall",
]


def _dem_from_rasterio(dataset: Any, band: int = 1) -> Dem:
    """A ``Dem`` from an open rasterio dataset (north-up, unrotated; band ``band``).

    The DEM frame's x is the easting and y the negative northing (rows grow southward), so
    ``origin_m`` is (easting, −northing) of the centre of pixel (0, 0); no-data pixels (the
    dataset's mask) become the DEM's no-data mask.
    """
    import numpy as np

    t = dataset.transform
    if t.b != 0 or t.d != 0:
        raise ValueError(f"rotated or sheared raster transform {tuple(t)[:6]}: resample it north-up first")
    if t.a <= 0 or t.e >= 0:
        raise ValueError(f"raster transform {tuple(t)[:6]} is not north-up (needs a > 0, e < 0)")
    heights = dataset.read(band, masked=True)
    mask = np.ma.getmaskarray(heights)
    # float32 (the DEM's storage, the same rounding) in a fresh array: lent without a copy.
    data = np.ma.filled(heights.astype(np.float32), np.nan)
    return Dem(
        data,
        cell_x_m=float(t.a),
        cell_y_m=float(-t.e),
        origin_m=(float(t.c + t.a / 2), float(-(t.f + t.e / 2))),
        nodata=mask if mask.any() else None,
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
