"""Dem.from_rasterio and Dem.to_xarray against the packages themselves."""

import numpy as np
import pytest

import axel
from conftest import peer


def test_from_rasterio_reads_what_rasterio_wrote_like_axel_does(tmp_path):
    rasterio = peer("rasterio")
    from rasterio.transform import from_origin

    rng = np.random.default_rng(3)
    heights = rng.normal(0.0, 4.0, size=(20, 30)).astype(np.float32)
    heights[4, 7] = -9999.0
    path = tmp_path / "dem.tif"
    transform = from_origin(1000.0, 5000.0, 2.0, 3.0)  # west, north, cell x, cell y
    with rasterio.open(path, "w", driver="GTiff", height=20, width=30, count=1, dtype="float32",
                       transform=transform, nodata=-9999.0, crs="EPSG:32633") as ds:
        ds.write(heights, 1)
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds)
        centre = ds.xy(0, 0)  # rasterio's centre of pixel (0, 0), (E, N)
    assert dem.shape == (20, 30) and (dem.cell_x_m, dem.cell_y_m) == (2.0, 3.0)
    assert dem.origin_m == (centre[0], -centre[1])
    assert dem.nodata_count == 1 and np.isnan(dem.heights[4, 7])
    assert dem.shares_heights  # the array rasterio read, lent without a copy
    # axel's own GeoTIFF reader agrees on every height and on the no-data cell.
    own = axel.Dem.read(path)
    np.testing.assert_array_equal(own.heights, dem.heights)
    assert own.nodata_count == 1


def test_the_crs_survives_from_rasterio_read_pickle_and_write(tmp_path):
    # A dataset's CRS as rasterio knows it (EPSG:32720, south UTM) on every way a Dem is made
    # and handed on: from_rasterio, Dem.read, a pickle (a Dask worker's copy), a window; and
    # in the GeoTIFF each writes, read back by rasterio. A pickled or rasterio-made Dem wrote
    # a file with no CRS at all ("LOCAL_CS unnamed").
    import pickle

    rasterio = peer("rasterio")
    from rasterio.transform import from_origin

    path = tmp_path / "wall.tif"
    heights = np.linspace(0.0, -40.0, 24 * 16, dtype=np.float32).reshape(24, 16)
    with rasterio.open(path, "w", driver="GTiff", height=24, width=16, count=1, dtype="float32",
                       transform=from_origin(350000.0, 6200000.0, 1.5, 1.5),
                       crs="EPSG:32720") as ds:
        ds.write(heights, 1)
        want_name = ds.crs.to_dict(projjson=True)["name"]
    with rasterio.open(path) as ds:
        from_rio = axel.Dem.from_rasterio(ds)
    read = axel.Dem.read(path)
    made = {
        "from_rasterio": from_rio,
        "read": read,
        "pickled read": pickle.loads(pickle.dumps(read)),
        "pickled from_rasterio": pickle.loads(pickle.dumps(from_rio)),
        "window": pickle.loads(pickle.dumps(read)).window(2, 3, 8, 10),
    }
    for how, dem in made.items():
        assert dem.crs_epsg == 32720, how
        assert "EPSG:32720" in repr(dem), how
        out = tmp_path / f"{how.replace(' ', '_')}.tif"
        dem.write(out)
        with rasterio.open(out) as back:
            assert back.crs is not None and back.crs.to_epsg() == 32720, (how, back.crs)
    assert from_rio.crs_name == want_name == "WGS 84 / UTM zone 20S"
    # A Dem made from an array has no CRS unless given one.
    plain = axel.Dem(heights)
    assert plain.crs_epsg is None and plain.crs_name is None and "EPSG" not in repr(plain)
    given = axel.Dem(heights, crs_epsg=32720, crs_name="WGS 84 / UTM zone 20S")
    assert (given.crs_epsg, given.crs_name) == (32720, "WGS 84 / UTM zone 20S")


@pytest.mark.parametrize("angle_deg", [30.0, -115.0, 180.0])
def test_from_rasterio_places_a_rotated_grid_where_rasterio_does(tmp_path, angle_deg):
    rasterio = peer("rasterio")
    from rasterio.transform import Affine

    rows, cols = 12, 20
    heights = np.random.default_rng(7).normal(0.0, 3.0, size=(rows, cols)).astype(np.float32)
    # A rotation and unequal cell sizes (2 m across, 3 m down the rows).
    t = Affine.translation(512_000.0, 4_100_000.0) @ Affine.rotation(angle_deg) @ Affine.scale(2.0, -3.0)
    path = tmp_path / "rotated.tif"
    with rasterio.open(path, "w", driver="GTiff", height=rows, width=cols, count=1, dtype="float32",
                       crs="EPSG:32611", transform=t) as out:
        out.write(heights, 1)
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds)
        cells = [(0, 0), (3, 7), (11, 19), (11, 0), (0, 19), (5, 11)]
        want = {(r, c): ds.xy(r, c) for r, c in cells}  # rasterio's cell centres, (E, N)
    assert dem.shape == (rows, cols)
    np.testing.assert_allclose((dem.cell_x_m, dem.cell_y_m), (2.0, 3.0), rtol=1e-12)
    assert dem.map_frame["kind"] == "affine"
    for (r, c), en in want.items():
        p_in_dem = (dem.origin_m[0] + c * dem.cell_x_m, dem.origin_m[1] + r * dem.cell_y_m)
        # float64 map coordinates of ~4e6 m: 1e-6 m is far below a cell and above rounding.
        np.testing.assert_allclose(dem.dem_to_map(p_in_dem), en, rtol=0, atol=1e-6)
        np.testing.assert_allclose(dem.map_to_dem(en), p_in_dem, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(dem.heights, heights)
    # axel's own GeoTIFF reader places the file the same way (GDAL writes the half turn as
    # negative pixel scales, the others as a ModelTransformation).
    own = axel.Dem.read(path)
    np.testing.assert_allclose(own.origin_m, dem.origin_m, rtol=0, atol=1e-6)
    for key in ("x_axis_map", "y_axis_map", "origin_map"):
        np.testing.assert_allclose(own.map_frame[key], dem.map_frame[key], rtol=0, atol=1e-12)


def test_from_rasterio_keeps_a_north_up_grid_plain():
    peer("rasterio")
    from affine import Affine

    class NorthUp:
        transform = Affine(2.0, 0.0, 1000.0, 0.0, -3.0, 5000.0)
        crs = None

        def read(self, band, masked=False):
            return np.ma.masked_array(np.zeros((4, 5), np.float32), mask=False)

    dem = axel.Dem.from_rasterio(NorthUp())
    assert dem.map_frame == {"kind": "affine", "origin_map": (0.0, 0.0), "x_axis_map": (1.0, 0.0),
                             "y_axis_map": (0.0, -1.0)}
    assert dem.origin_m == (1001.0, -4998.5)


def test_from_rasterio_refuses_sheared_and_mirrored_grids():
    peer("rasterio")
    from affine import Affine

    class Grid:
        crs = None

        def __init__(self, transform):
            self.transform = transform

        def read(self, band, masked=False):
            return np.ma.masked_array(np.zeros((4, 5), np.float32), mask=False)

    for transform, word in [
        (Affine.shear(10.0, 0.0) @ Affine.scale(1.0, -1.0), "sheared"),
        (Affine.scale(1.0, 1.0), "mirrored"),  # a south-up raster
        (Affine.rotation(20.0) @ Affine.scale(-1.0, -1.0), "mirrored"),
        (Affine.scale(0.0, -1.0), "length"),
    ]:
        with pytest.raises(axel.DemError, match=word) as info:
            axel.Dem.from_rasterio(Grid(transform))
        assert info.value.name == "transform"


def test_to_xarray_has_the_coordinates_in_metres():
    xr = peer("xarray")
    mask = np.zeros((4, 5), bool)
    mask[2, 3] = True
    dem = axel.Dem(np.arange(20.0).reshape(4, 5), cell_x_m=2.0, cell_y_m=0.5, origin_m=(10.0, 100.0), nodata=mask)
    da = dem.to_xarray()
    assert isinstance(da, xr.DataArray) and da.dims == ("y", "x") and da.attrs["units"] == "m"
    np.testing.assert_array_equal(da["x"].values, 10.0 + 2.0 * np.arange(5))
    np.testing.assert_array_equal(da["y"].values, 100.0 + 0.5 * np.arange(4))
    assert np.isnan(da.sel(x=16.0, y=101.0).item())
    assert da.sel(x=12.0, y=100.5).item() == 6.0


MOON = "+proj=longlat +R=1737400 +no_defs"
GEO_ROWS, GEO_COLS = 40, 50
GEO_LON0, GEO_LAT0, GEO_STEP = 10.0, -20.0, 0.001  # north-west corner; 0.001 deg ~ 30 m


def _geo_field():
    """A field linear in (column, row): bilinear resampling reproduces it exactly."""
    ii, jj = np.mgrid[0:GEO_ROWS, 0:GEO_COLS]
    return (100.0 + 3.0 * jj - 2.0 * ii).astype(np.float32)


def _write_geo(rasterio, path, heights, crs=MOON, nodata=None, transform=None):
    from rasterio.transform import from_origin

    if transform is None:
        transform = from_origin(GEO_LON0, GEO_LAT0, GEO_STEP, GEO_STEP)
    with rasterio.open(path, "w", driver="GTiff", height=heights.shape[0],
                       width=heights.shape[1], count=1, dtype="float32", transform=transform,
                       crs=crs, nodata=nodata) as ds:
        ds.write(heights, 1)


def _assert_same_dem(a, b):
    """Every height (NaN-aware), cell size, origin, no-data cell and the georeference."""
    assert a.shape == b.shape
    np.testing.assert_array_equal(a.heights, b.heights)  # NaN == NaN here
    assert (a.cell_x_m, a.cell_y_m) == (b.cell_x_m, b.cell_y_m)
    assert a.origin_m == b.origin_m
    if b.nodata is None:
        assert a.nodata is None
    else:
        np.testing.assert_array_equal(a.nodata, b.nodata)
    assert a.map_frame == b.map_frame


def _window_centre_deg(window):
    """Where axel centres its projection (the module doc of geographic.rs): the normalised mean
    of the unit vectors at the midpoints of 16 x 16 sub-boxes of the window, degrees."""
    lon_a, lat_a, lon_b, lat_b = window
    t = (np.arange(16) + 0.5) / 16
    lat = np.radians(lat_a + (lat_b - lat_a) * t)[:, None]
    lon = np.radians(lon_a + (lon_b - lon_a) * t)[None, :]
    v = [np.sum(np.cos(lat) * np.cos(lon)), np.sum(np.cos(lat) * np.sin(lon)), np.sum(np.sin(lat) + 0 * lon)]
    return float(np.degrees(np.arctan2(v[1], v[0]))), float(np.degrees(np.arcsin(v[2] / np.linalg.norm(v))))


def _cell_lonlat(dem, window=None):
    """lon/lat (degrees) of every resampled cell centre, by PROJ (pyproj), not by axel: the
    spherical azimuthal equidistant projection centred at the window's centre on the body's
    sphere, the DEM frame being (easting, -northing)."""
    pyproj = peer("pyproj")
    frame = dem.map_frame
    if window is None:  # the whole source grid
        window = (GEO_LON0, GEO_LAT0 - GEO_ROWS * GEO_STEP, GEO_LON0 + GEO_COLS * GEO_STEP, GEO_LAT0)
    lon0, lat0 = _window_centre_deg(window)
    # axel's centre is the documented one (to rounding), and the test projects from it.
    assert np.degrees(frame["lon0_rad"]) == pytest.approx(lon0, abs=1e-12)
    assert np.degrees(frame["lat0_rad"]) == pytest.approx(lat0, abs=1e-12)
    radius = float(frame["radius_m"])
    aeqd = pyproj.CRS.from_proj4(f"+proj=aeqd +lat_0={lat0!r} +lon_0={lon0!r} +R={radius!r} +units=m +no_defs")
    sphere = pyproj.CRS.from_proj4(f"+proj=longlat +R={radius!r} +no_defs")
    to_lonlat = pyproj.Transformer.from_crs(aeqd, sphere, always_xy=True)
    rows, cols = np.mgrid[0:dem.height, 0:dem.width]
    east = dem.origin_m[0] + cols * dem.cell_x_m
    north = -(dem.origin_m[1] + rows * dem.cell_y_m)
    return to_lonlat.transform(east, north)


def _assert_reproduces_the_linear_field(dem, window=None):
    """The independent check: every resampled cell holds the linear field at the source
    (column, row) of its centre's lon/lat (from PROJ), to float32 rounding; a cell has no data
    exactly where its four bilinear neighbours are not all inside the source grid."""
    lon, lat = _cell_lonlat(dem, window)
    col = (lon - GEO_LON0) / GEO_STEP - 0.5
    row = (GEO_LAT0 - lat) / GEO_STEP - 0.5
    inside = (col >= 0) & (col <= GEO_COLS - 1) & (row >= 0) & (row <= GEO_ROWS - 1)
    # Cells within a hair of the source's last centres may fall either side of it.
    edge = (np.minimum.reduce([abs(col), abs(col - (GEO_COLS - 1)), abs(row), abs(row - (GEO_ROWS - 1))]) < 1e-6)
    nodata = np.zeros(dem.shape, bool) if dem.nodata is None else dem.nodata
    np.testing.assert_array_equal(nodata[~edge], ~inside[~edge])
    assert inside.sum() > 0.5 * inside.size
    want = 100.0 + 3.0 * col - 2.0 * row
    np.testing.assert_allclose(dem.heights[inside & ~edge], want[inside & ~edge], rtol=0, atol=1e-3)


def test_from_rasterio_resamples_a_geographic_dataset_as_read_does(tmp_path):
    rasterio = peer("rasterio")
    path = tmp_path / "geo.tif"
    _write_geo(rasterio, path, _geo_field())
    with rasterio.open(path) as ds:
        assert ds.crs.is_geographic
        dem = axel.Dem.from_rasterio(ds, body_radius_m=1_737_400.0, resample_cell_m=20.0)
    assert dem.map_frame["kind"] == "geographic"
    assert dem.map_frame["radius_m"] == 1_737_400.0
    assert (dem.cell_x_m, dem.cell_y_m) == (20.0, 20.0)
    _assert_same_dem(dem, axel.Dem.read(path, body_radius_m=1_737_400.0, resample_cell_m=20.0))
    _assert_reproduces_the_linear_field(dem)


def test_from_rasterio_resamples_a_window_and_the_default_cell_as_read_does(tmp_path):
    rasterio = peer("rasterio")
    path = tmp_path / "geo.tif"
    _write_geo(rasterio, path, _geo_field())
    window = (10.012, -20.031, 10.037, -20.009)  # lon_min, lat_min, lon_max, lat_max
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds, window=window)
        whole = axel.Dem.from_rasterio(ds)
    _assert_same_dem(dem, axel.Dem.read(path, window=window))
    _assert_same_dem(whole, axel.Dem.read(path))
    # Default cell: the source's north-south cell on the sphere, R * dlat.
    assert dem.cell_y_m == pytest.approx(1_737_400.0 * np.radians(GEO_STEP), rel=1e-12)
    assert dem.shape[0] < whole.shape[0] and dem.shape[1] < whole.shape[1]
    _assert_reproduces_the_linear_field(dem, window)
    _assert_reproduces_the_linear_field(whole)


def test_from_rasterio_takes_the_radius_from_the_crs(tmp_path):
    rasterio = peer("rasterio")
    path = tmp_path / "moon.tif"
    _write_geo(rasterio, path, _geo_field())
    with rasterio.open(path) as ds:
        from_crs = axel.Dem.from_rasterio(ds, resample_cell_m=20.0)
        given = axel.Dem.from_rasterio(ds, body_radius_m=1_737_400.0, resample_cell_m=20.0)
    _assert_same_dem(from_crs, given)
    assert from_crs.map_frame["radius_m"] == 1_737_400.0

    # A dataset only in memory (no file Dem.read could open), its CRS a sphere whose radius
    # the WKT gives in kilometres (GDAL's dataset holds it in metres; the CRS object itself
    # keeps the unit, seen through _Reframed).
    wkt = ('GEOGCS["Moon km",DATUM["Moon",SPHEROID["Moon",1737.4,0,LENGTHUNIT["kilometre",'
           '1000]]],PRIMEM["Reference",0],UNIT["degree",0.0174532925199433]]')
    from rasterio.crs import CRS
    from rasterio.transform import from_origin

    km_crs = CRS.from_wkt(wkt)
    assert km_crs.to_dict(projjson=True)["datum"]["ellipsoid"]["radius"]["value"] == 1737.4
    with rasterio.open("/vsimem/moon_km.tif", "w+", driver="MEM", height=GEO_ROWS,
                       width=GEO_COLS, count=1, dtype="float32", crs=wkt,
                       transform=from_origin(GEO_LON0, GEO_LAT0, GEO_STEP, GEO_STEP)) as ds:
        ds.write(_geo_field(), 1)
        in_memory = axel.Dem.from_rasterio(ds, resample_cell_m=20.0)
        km = axel.Dem.from_rasterio(_Reframed(ds, km_crs), resample_cell_m=20.0)
    assert km.map_frame["radius_m"] == pytest.approx(1_737_400.0, rel=1e-12)
    assert in_memory.map_frame["radius_m"] == pytest.approx(1_737_400.0, rel=1e-12)
    _assert_reproduces_the_linear_field(in_memory)
    _assert_reproduces_the_linear_field(km)


def test_from_rasterio_on_the_wgs84_ellipsoid_uses_its_gaussian_radius_as_read_does(tmp_path):
    rasterio = peer("rasterio")
    from rasterio.transform import from_origin

    path = tmp_path / "earth.tif"
    heights = _geo_field()
    _write_geo(rasterio, path, heights, crs="EPSG:4326",
               transform=from_origin(7.0, 1.0, GEO_STEP, GEO_STEP))
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds, resample_cell_m=50.0)
    _assert_same_dem(dem, axel.Dem.read(path, resample_cell_m=50.0))
    # The sphere of the ellipsoid's Gaussian mean radius sqrt(M N) at the window's centre
    # latitude (WGS 84: a = 6378137 m, 1/f = 298.257223563), as for a GeoTIFF; near the
    # equator that is about the semi-minor axis b, 21 km short of the semi-major axis a.
    a, inv_f = 6_378_137.0, 298.257_223_563
    e2 = 1.0 - (1.0 - 1.0 / inv_f) ** 2
    lat = dem.map_frame["lat0_rad"]
    assert np.degrees(lat) == pytest.approx(1.0 - GEO_ROWS * GEO_STEP / 2, abs=1e-3)
    w2 = 1.0 - e2 * np.sin(lat) ** 2
    gaussian = np.sqrt(a * (1.0 - e2) / w2**1.5 * a / np.sqrt(w2))
    assert dem.map_frame["radius_m"] == pytest.approx(gaussian, rel=1e-12)
    assert a - dem.map_frame["radius_m"] > 20_000.0


def test_from_rasterio_keeps_source_nodata_out_of_the_resampled_grid(tmp_path):
    rasterio = peer("rasterio")
    path = tmp_path / "holed.tif"
    heights = _geo_field()
    hole_row, hole_col = 12, 31
    heights[hole_row, hole_col] = -9999.0
    _write_geo(rasterio, path, heights, nodata=-9999.0)
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds, body_radius_m=1_737_400.0, resample_cell_m=10.0)
        lon_h, lat_h = ds.xy(hole_row, hole_col)
    clean = tmp_path / "clean.tif"
    _write_geo(rasterio, clean, _geo_field())
    with rasterio.open(clean) as ds:
        filled = axel.Dem.from_rasterio(ds, body_radius_m=1_737_400.0, resample_cell_m=10.0)
    _assert_same_dem(dem, axel.Dem.read(path, body_radius_m=1_737_400.0, resample_cell_m=10.0))
    lon, lat = _cell_lonlat(dem)
    # The cell nearest the hole's centre (within half a source cell, ~15 m, of it) needs it as
    # a bilinear neighbour: no-data, where the clean grid has data; no height is invented.
    r, c = np.unravel_index(np.argmin(np.hypot((lon - lon_h) * np.cos(np.radians(lat_h)), lat - lat_h)), lon.shape)
    assert dem.nodata[r, c] and not filled.nodata[r, c]
    # Exactly the cells whose four bilinear neighbours (source pixels floor(col), +1 and
    # floor(row), +1 of the cell centre's lon/lat, from PROJ) include the hole lose their data.
    col = np.floor((lon - GEO_LON0) / GEO_STEP - 0.5)
    row = np.floor((GEO_LAT0 - lat) / GEO_STEP - 0.5)
    expected = np.isin(col, (hole_col - 1, hole_col)) & np.isin(row, (hole_row - 1, hole_row))
    new_holes = dem.nodata & ~filled.nodata
    assert expected.sum() >= 4  # a 10 m grid under a ~30 m source pixel
    np.testing.assert_array_equal(new_holes, expected)
    keep = ~dem.nodata
    np.testing.assert_array_equal(dem.heights[keep], filled.heights[keep])


def test_from_rasterio_refuses_bad_geographic_input_naming_the_dataset(tmp_path):
    rasterio = peer("rasterio")
    from rasterio.transform import Affine

    path = tmp_path / "geo.tif"
    _write_geo(rasterio, path, _geo_field())
    with rasterio.open(path) as ds:
        for radius in (-1.0, 0.0, float("nan"), float("inf")):
            with pytest.raises(axel.DemError, match="body_radius_m") as info:
                axel.Dem.from_rasterio(ds, body_radius_m=radius)
            assert ds.name in str(info.value) and "must be finite and > 0" in str(info.value)
        for cell in (0.0, -5.0, float("nan")):
            with pytest.raises(axel.DemError, match="cell_m") as info:
                axel.Dem.from_rasterio(ds, resample_cell_m=cell)
            assert ds.name in str(info.value)
        with pytest.raises(axel.DemError, match="does not overlap") as info:
            axel.Dem.from_rasterio(ds, window=(50.0, 10.0, 51.0, 11.0))
        assert ds.name in str(info.value)

    empty = tmp_path / "empty.tif"
    _write_geo(rasterio, empty, np.full((GEO_ROWS, GEO_COLS), -9999.0, np.float32),
               nodata=-9999.0)
    with rasterio.open(empty) as ds:
        with pytest.raises(axel.DemError, match="only no-data") as info:
            axel.Dem.from_rasterio(ds)
        assert ds.name in str(info.value)

    rotated = tmp_path / "rotated.tif"
    turn = Affine.translation(GEO_LON0, GEO_LAT0) @ Affine.rotation(20.0) @ Affine.scale(
        GEO_STEP, -GEO_STEP)
    _write_geo(rasterio, rotated, _geo_field(), transform=turn)
    with rasterio.open(rotated) as ds:
        assert ds.transform.b != 0.0
        with pytest.raises(axel.DemError, match="rotated or sheared geographic") as info:
            axel.Dem.from_rasterio(ds)
        assert ds.name in str(info.value)

    # Angles in grads (EPSG:4807, NTF Paris): the transform is not in degrees.
    grads = tmp_path / "grads.tif"
    _write_geo(rasterio, grads, _geo_field(), crs="EPSG:4807")
    with rasterio.open(grads) as ds:
        with pytest.raises(axel.DemError, match="'grad'; only degrees") as info:
            axel.Dem.from_rasterio(ds)
        assert ds.name in str(info.value)

    # The resampling arguments on a metric dataset would be ignored: refused instead.
    metric = tmp_path / "metric.tif"
    _write_geo(rasterio, metric, _geo_field(), crs="EPSG:32633",
               transform=Affine(2.0, 0.0, 1000.0, 0.0, -2.0, 5000.0))
    with rasterio.open(metric) as ds:
        with pytest.raises(axel.DemError, match="body_radius_m, resample_cell_m apply only to a geographic"):
            axel.Dem.from_rasterio(ds, body_radius_m=1.0, resample_cell_m=1.0)


class _NoEllipsoidCrs:
    """A geographic CRS whose PROJJSON PROJ cannot give (rasterio raises CRSError)."""

    is_geographic = True

    def to_dict(self, projjson=False):
        from rasterio.errors import CRSError

        raise CRSError("no PROJJSON for this CRS")

    def __str__(self):
        return "a CRS without ellipsoid"


class _Reframed:
    """A real rasterio dataset seen with another CRS (the band and transform its own)."""

    def __init__(self, ds, crs):
        self._ds, self.crs = ds, crs
        self.name, self.transform = ds.name, ds.transform

    def read(self, *args, **kwargs):
        return self._ds.read(*args, **kwargs)


def test_from_rasterio_needs_a_radius_when_the_crs_gives_none(tmp_path):
    rasterio = peer("rasterio")
    path = tmp_path / "geo.tif"
    _write_geo(rasterio, path, _geo_field())
    with rasterio.open(path) as ds:
        bare = _Reframed(ds, _NoEllipsoidCrs())
        with pytest.raises(axel.DemError, match="body_radius_m") as info:
            axel.Dem.from_rasterio(bare)
        assert ds.name in str(info.value) and "no body radius" in str(info.value)
        given = axel.Dem.from_rasterio(bare, body_radius_m=1_737_400.0, resample_cell_m=20.0)
        _assert_same_dem(given, axel.Dem.from_rasterio(ds, resample_cell_m=20.0))
