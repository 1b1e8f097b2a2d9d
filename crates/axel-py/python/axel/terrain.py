"""axel.terrain: DEMs, terrain planes and obstacle detection (the axel-terrain crate).

- ``Dem``: heights on a regular grid (metres; DEM frame: x across the columns, y down the
  rows, z up), from any 2-D float array with ``cell_x_m``/``cell_y_m`` and ``origin_m``
  (centre of cell (0, 0)), from a file (``Dem.read``), or from a rasterio dataset
  (``Dem.from_rasterio``: north-up or rotated, the rotation kept in ``map_frame``, or a
  geographic dataset resampled as ``Dem.read`` resamples a geographic file);
  ``Dem.to_xarray()`` gives an ``xarray.DataArray``. The heights are copied to float32, so
  the array stays yours; ``lend=True`` lends a float32 array that owns its memory in C order
  without a copy instead (made read-only), on your promise never to make it writable again
  nor write to it while the DEM or anything built on it lives (the planner reads it from its
  threads: breaking the promise is a data race). The arrays a ``Dem`` or ``ObstacleMap``
  hands back (``heights``, ``labels``) are read-only for good. ``Dem.map_frame`` is its georeference
  (``map_frame=`` to set one), ``dem_to_map`` / ``map_to_dem`` convert points; a pickled
  ``Dem`` keeps all of it.
- ``synthetic_wall``: the seeded crater wall standing in for Shackleton's north wall (§4.7).
- ``TerrainModel``: one plane per DEM row, tether-free or tether-demand (§4.3).
- ``detect_obstacles`` → ``ObstacleMap``: obstacles by sloped-terrain compatibility
  (Definition 4.4), with labels, the obstacle table, outlines and exports.
- ``ObstacleTable``: ``found.obstacles``, one row per obstacle over numpy columns
  (``len()`` the obstacles, ``table[i]`` a row as a dict, iteration by rows,
  ``table["centroid_x_m"]`` a column, ``to_numpy()``, ``to_pandas()``).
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
    _dem_from_geographic,
    _grid_of_transform,
    detect_obstacles,
    detect_obstacles_streaming,
    synthetic_wall,
)
from axel._table import ObstacleTable
from axel.errors import DemError, DemFileNotFoundError

__all__ = [
    "Dem",
    "DemError",
    "DemFileNotFoundError",
    "ObstacleMap",
    "ObstacleTable",
    "StreamedObstacles",
    "TerrainModel",
    "detect_obstacles",
    "detect_obstacles_streaming",
    "synthetic_wall",
]


def _dem_from_rasterio(
    dataset: Any,
    band: int = 1,
    *,
    body_radius_m: float | None = None,
    resample_cell_m: float | None = None,
    window: tuple[float, float, float, float] | None = None,
) -> Dem:
    """A ``Dem`` from an open rasterio dataset (band ``band``): metric, north-up or
    rotated, or geographic (resampled).

    Metric CRS, north-up: the DEM frame's x is the easting and y the negative northing (rows
    grow southward), so ``origin_m`` is (easting, −northing) of the centre of pixel (0, 0). A
    rotated transform (a rotation and positive cell sizes, as axel's own GeoTIFF reader
    takes a rotated ``ModelTransformation``) keeps the DEM frame along the pixel axes:
    ``map_frame`` holds the rotation, ``dem_to_map`` gives what ``dataset.xy`` gives.
    Sheared or mirrored transforms raise ``DemError``.

    Geographic CRS (cells in degrees, north-up only): resampled as ``Dem.read`` resamples a
    geographic GeoTIFF, by the same Rust code, to a local metric grid (azimuthal equidistant
    about the window's centre; ``map_frame`` of kind "geographic", ``dem_to_map`` gives
    longitude/latitude degrees), cells of ``resample_cell_m`` (default: the dataset's
    north-south cell, R · Δlat), on a sphere of ``body_radius_m`` (default: the CRS's sphere
    radius, or for an ellipsoid its Gaussian mean radius at the window's centre, as
    ``Dem.read`` takes a GeoTIFF's). ``window``: (lon_min, lat_min, lon_max, lat_max)
    degrees, only that part resampled. Rotated or sheared geographic transforms, non-degree
    angular units, a band of only no-data, bad radii or cell sizes raise ``DemError``.
    ``body_radius_m``, ``resample_cell_m`` and ``window`` apply to geographic datasets only
    (``DemError`` on a metric one).

    No-data pixels (the dataset's mask) become the DEM's no-data mask (resampled cells next
    to one are no-data). A metric dataset's CRS (its EPSG code and name) becomes the DEM's
    ``crs_epsg`` and ``crs_name``, which ``Dem.write`` puts back in a GeoTIFF.
    """
    name = str(getattr(dataset, "name", "the rasterio dataset"))
    transform = tuple(dataset.transform)[:6]
    crs = getattr(dataset, "crs", None)
    if crs is not None and crs.is_geographic:
        axes = _axes_of_geographic_crs(crs, name)
        if axes[0] is None and body_radius_m is None:
            raise DemError(
                f"{name}: its geographic CRS ({crs}) gives no body radius (no ellipsoid "
                "axes); pass body_radius_m=... (metres)"
            )
        data, nodata = _band_of(dataset, band)
        # Placed, checked and resampled in Rust (GeoGrid::to_local_metric, as Dem.read).
        return _dem_from_geographic(
            name, band, data, nodata, transform, axes, (window, resample_cell_m, body_radius_m)
        )
    given = {
        "body_radius_m": body_radius_m,
        "resample_cell_m": resample_cell_m,
        "window": window,
    }
    extra = [k for k, v in given.items() if v is not None]
    if extra:
        raise DemError(
            f"{name}: {', '.join(extra)} apply only to a geographic dataset (resampled); this "
            f"one is metric ({crs}) and taken as it is"
        )
    cell_x_m, cell_y_m, origin_m, frame = _grid_of_transform(transform)
    data, nodata = _band_of(dataset, band)
    crs_epsg, crs_name = _crs_of(crs)
    return Dem(
        data,
        cell_x_m=cell_x_m,
        cell_y_m=cell_y_m,
        origin_m=origin_m,
        nodata=nodata,
        map_frame=frame,
        crs_epsg=crs_epsg,
        crs_name=crs_name,
        lend=True,
    )


def _crs_of(crs: Any) -> tuple[int | None, str | None]:
    """(EPSG code, name) of a rasterio CRS, each None where it has none (or no CRS at all):
    what ``Dem.write`` puts in a GeoTIFF, so that the file written keeps the dataset's CRS."""
    if crs is None:
        return None, None
    try:
        epsg = crs.to_epsg()
    except (TypeError, ValueError):  # rasterio raises CRSError (a ValueError) when unsure
        epsg = None
    if epsg is not None and not 0 < epsg < 65536:
        epsg = None  # an authority code GeoTIFF's short keys cannot hold
    try:
        name = crs.to_dict(projjson=True).get("name")
    except (TypeError, ValueError):  # no PROJJSON: rasterio < 1.3, or PROJ cannot express it
        name = None
    return epsg, name if isinstance(name, str) else None


def _band_of(dataset: Any, band: int) -> tuple[Any, Any]:
    """Band ``band`` of a rasterio dataset as (float32 heights, NaN under the mask; the
    boolean mask, or None when nothing is masked)."""
    import numpy as np

    heights = dataset.read(band, masked=True)
    mask = np.ma.getmaskarray(heights)
    # float32 (the DEM's storage, the same rounding) in a fresh array that owns its memory
    # (``filled`` gives a view when nothing is masked; ``require`` copies that one), held by
    # nothing else: lent to the DEM without a copy, which axel's own promise makes safe.
    data = np.require(np.ma.filled(heights.astype(np.float32), np.nan), np.float32, ["C", "A", "O"])
    return data, (mask if mask.any() else None)


def _axes_of_geographic_crs(
    crs: Any, name: str
) -> tuple[float | None, float | None, float | None]:
    """(semi-major axis m, semi-minor axis m, inverse flattening) of a rasterio geographic
    CRS's ellipsoid, from its PROJJSON (a sphere's ``radius``, or ``semi_major_axis`` with
    ``semi_minor_axis`` or ``inverse_flattening``), lengths in their unit converted to
    metres, each None where the CRS gives none (the semi-minor axis is worked out in Rust,
    ``Body::of_ellipsoid``). ``DemError`` for axes in another unit than degrees."""
    try:
        pj = crs.to_dict(projjson=True)
    except (TypeError, ValueError):  # no PROJJSON: rasterio < 1.3, or PROJ cannot express it
        return None, None, None
    for axis in pj.get("coordinate_system", {}).get("axis", []):
        unit = axis.get("unit", "degree")
        unit_name = unit.get("name") if isinstance(unit, dict) else unit
        if unit_name != "degree":
            raise DemError(
                f"{name}: its geographic CRS gives the {axis.get('name', 'unnamed')} axis in "
                f"{unit_name!r}; only degrees are read"
            )
    datum = pj.get("datum") or pj.get("datum_ensemble") or {}
    ellipsoid = datum.get("ellipsoid") or {}

    def metres(v: Any) -> float | None:
        if isinstance(v, dict):  # {"value": 1737.4, "unit": {"conversion_factor": 1000}}
            unit = v.get("unit", "metre")
            factor = unit.get("conversion_factor", 1.0) if isinstance(unit, dict) else 1.0
            return float(v["value"]) * float(factor)
        return None if v is None else float(v)

    if "radius" in ellipsoid:
        r = metres(ellipsoid["radius"])
        return r, r, None
    a = metres(ellipsoid.get("semi_major_axis"))
    if a is None:
        return None, None, None
    b = metres(ellipsoid.get("semi_minor_axis"))
    inv_f = ellipsoid.get("inverse_flattening")
    return a, b, None if inv_f is None else float(inv_f)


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
