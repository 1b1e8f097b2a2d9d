#!/usr/bin/env python3
"""Generates the DEM format fixtures of axel-terrain with third-party tools.

Good files (tests/assets/good/): one 7 x 5 truth grid written by tifffile + numpy
(GeoTIFF strips/tiles, f32/f64/i16/u16/i32, Deflate, GDAL tags), by GDAL's
gdal_translate (LZW + predictor, tiled Deflate with scale/offset, PixelIsPoint, ESRI
ASCII grid), by numpy (.npy v1/v2/v3, both byte orders) and as PDS3 images written
byte by byte from the PDS3 standard (attached and detached labels). The expected
heights and, for every file, the cell size and origin, go to good/expected.txt; the
origin of every file GDAL can open is GDAL's own (gdalinfo -json geoTransform), so the
georeference convention is checked against an independent reader.

Bad files (tests/assets/bad/): one small file per failure, with the expected
TerrainError kind in bad/expected.txt.

Run from anywhere: python3 crates/axel-terrain/tests/assets/make_fixtures.py
Needs: pip install numpy tifffile; apt-get install gdal-bin.
"""

import json
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import tifffile

HERE = Path(__file__).resolve().parent
GOOD = HERE / "good"
BAD = HERE / "bad"
W, H = 7, 5
HOLE = (2, 3)  # (row, col) of the no-data cell


def truth():
    """Heights in metres, multiples of 1/8 (exact in f32 and in i16 with scale 1/8)."""
    r, c = np.mgrid[0:H, 0:W]
    h = 100.0 + 1.25 * c - 2.5 * r + 0.125 * ((r * c) % 3)
    return h


# ---------------------------------------------------------------- GeoTIFF tags
def geokeys(pixel_is_point=False, geographic=False):
    keys = [1, 1, 0, 3,
            1024, 0, 1, 2 if geographic else 1,
            1025, 0, 1, 2 if pixel_is_point else 1,
            3072, 0, 1, 32633]
    return keys


def geotags(scale=(2.0, 3.0), tie=(1000.0, 5000.0), nodata=None, metadata=None,
            pixel_is_point=False, geographic=False):
    tags = [
        (33550, 12, 3, (scale[0], scale[1], 0.0), True),
        (33922, 12, 6, (0.0, 0.0, 0.0, tie[0], tie[1], 0.0), True),
        (34735, 3, 16, tuple(geokeys(pixel_is_point, geographic)), True),
    ]
    if nodata is not None:
        tags.append((42113, 2, 0, str(nodata), True))
    if metadata is not None:
        tags.append((42112, 2, 0, metadata, True))
    return tags


def gdal_metadata(scale, offset):
    return ("<GDALMetadata>"
            f'<Item name="OFFSET" sample="0" role="offset">{offset}</Item>'
            f'<Item name="SCALE" sample="0" role="scale">{scale}</Item>'
            "</GDALMetadata>")


def tif(path, data, **kw):
    tags = kw.pop("tags")
    tifffile.imwrite(path, data, photometric="minisblack", metadata=None,
                     extratags=tags, **kw)


def gdal(*args):
    subprocess.run(["gdal_translate", "-q", *map(str, args)], check=True)


def gdal_origin(path):
    """Our origin (centre of cell (0,0), y = -northing) and cell size from gdalinfo."""
    info = json.loads(subprocess.run(["gdalinfo", "-json", str(path)], check=True,
                                     capture_output=True, text=True).stdout)
    gt = info["geoTransform"]
    assert gt[2] == 0 and gt[4] == 0
    cell = (gt[1], -gt[5])
    origin = (gt[0] + 0.5 * gt[1], -(gt[3] + 0.5 * gt[5]))
    return cell, origin


# ---------------------------------------------------------------- PDS3
def pds_label(lines, record_bytes, pointer, image, proj, extra_top=""):
    """An ODL label; `pointer` is the ^IMAGE value text, `image`/`proj` dicts of keys."""
    out = ["PDS_VERSION_ID = PDS3", "RECORD_TYPE = FIXED_LENGTH",
           f"RECORD_BYTES = {record_bytes}"]
    out += [extra_top] if extra_top else []
    out += [f"^IMAGE = {pointer}", "/* heights of a 7 x 5 test grid */",
            'DESCRIPTION = "Test fixture for axel-terrain,', '  written by make_fixtures.py"',
            "OBJECT = IMAGE"]
    out += [f"  {k} = {v}" for k, v in image.items()]
    out += ["END_OBJECT = IMAGE", "OBJECT = IMAGE_MAP_PROJECTION",
            '  ^DATA_SET_MAP_PROJECTION = "DSMAP.CAT"',
            '  MAP_PROJECTION_TYPE = "POLAR STEREOGRAPHIC"',
            "  A_AXIS_RADIUS = 1737.4 <KM>", "  B_AXIS_RADIUS = 1737.4 <KM>",
            "  C_AXIS_RADIUS = 1737.4 <KM>", '  COORDINATE_SYSTEM_NAME = "PLANETOCENTRIC"',
            '  POSITIVE_LONGITUDE_DIRECTION = "EAST"', "  CENTER_LATITUDE = -90 <DEG>",
            "  CENTER_LONGITUDE = 0 <DEG>"]
    out += [f"  {k} = {v}" for k, v in proj.items()]
    out += ["END_OBJECT = IMAGE_MAP_PROJECTION", "END"]
    return "\r\n".join(out) + "\r\n"


def attached(label_fn, data, record_bytes):
    """Label + data with LABEL_RECORDS / ^IMAGE in records, label padded to records."""
    n = 1
    while True:
        text = label_fn(f"LABEL_RECORDS = {n}", f"{n + 1}")
        if len(text) <= n * record_bytes:
            break
        n += 1
    return text.encode().ljust(n * record_bytes, b" ") + data


def make_good(h):
    if GOOD.exists():
        shutil.rmtree(GOOD)
    GOOD.mkdir()
    rows = []  # (file, tol, shift, cell, origin): heights read = truth + shift

    def add(name, tol, geo=None, shift=0.0):
        if geo is None:
            geo = gdal_origin(GOOD / name)
        rows.append((name, tol, shift, geo[0], geo[1]))

    hole = np.zeros((H, W), bool)
    hole[HOLE] = True

    # tifffile: f32 strips, GDAL_NODATA -9999.
    a = h.astype(np.float32)
    a[hole] = -9999
    tif(GOOD / "tf_f32_strips.tif", a, rowsperstrip=2, tags=geotags(nodata=-9999))
    add("tf_f32_strips.tif", 0.0)
    # tifffile: f64 tiled + Deflate, NaN no-data, big-endian.
    a = h.astype(np.float64)
    a[hole] = np.nan
    tif(GOOD / "tf_f64_tiled_deflate.tif", a, tile=(16, 16), compression="zlib",
        byteorder=">", tags=geotags(nodata="nan"))
    add("tf_f64_tiled_deflate.tif", 0.0)
    # tifffile: i16 with GDAL_METADATA scale/offset.
    raw = np.round((h - 100.0) / 0.125).astype(np.int16)
    raw[hole] = -32768
    tif(GOOD / "tf_i16_scaled.tif", raw, rowsperstrip=3,
        tags=geotags(nodata=-32768, metadata=gdal_metadata(0.125, 100)))
    add("tf_i16_scaled.tif", 0.0)
    # tifffile: u16 scaled, PixelIsPoint tie point (the tie point is cell (0,0)'s centre).
    raw = np.round((h - 50.0) / 0.125).astype(np.uint16)
    raw[hole] = 65535
    tif(GOOD / "tf_u16_point.tif", raw,
        tags=geotags(nodata=65535, metadata=gdal_metadata(0.125, 50), pixel_is_point=True))
    add("tf_u16_point.tif", 0.0)
    # tifffile: i32 tiled, uncompressed.
    raw = np.round(h / 0.125).astype(np.int32)
    raw[hole] = -2147483648
    tif(GOOD / "tf_i32_tiled.tif", raw, tile=(16, 16),
        tags=geotags(nodata=-2147483648, metadata=gdal_metadata(0.125, 0)))
    add("tf_i32_tiled.tif", 0.0)

    # GDAL: LZW + floating-point predictor, f32; tiled Deflate i16 with scale/offset;
    # PixelIsPoint written by GDAL; ESRI ASCII grid.
    src = GOOD / "tf_f32_strips.tif"
    gdal("-co", "COMPRESS=LZW", "-co", "PREDICTOR=3", src, GOOD / "gdal_f32_lzw_pred.tif")
    add("gdal_f32_lzw_pred.tif", 0.0)
    gdal("-co", "COMPRESS=LZW", "-co", "PREDICTOR=2", GOOD / "tf_i16_scaled.tif",
         GOOD / "gdal_i16_lzw_pred2.tif")
    add("gdal_i16_lzw_pred2.tif", 0.0)
    gdal("-co", "TILED=YES", "-co", "BLOCKXSIZE=16", "-co", "BLOCKYSIZE=16",
         "-co", "COMPRESS=DEFLATE", GOOD / "tf_i16_scaled.tif", GOOD / "gdal_i16_tiled_deflate.tif")
    add("gdal_i16_tiled_deflate.tif", 0.0)
    gdal("-mo", "AREA_OR_POINT=Point", src, GOOD / "gdal_f32_point.tif")
    add("gdal_f32_point.tif", 0.0)
    gdal("-of", "AAIGrid", src, GOOD / "gdal.asc")
    (GOOD / "gdal.prj").unlink(missing_ok=True)
    for aux in GOOD.glob("*.aux.xml"):
        aux.unlink()
    add("gdal.asc", 0.0)

    # numpy: v1 f4, v2 f8, v3 big-endian f4; NaN is no-data.
    a = h.astype(np.float32)
    a[hole] = np.nan
    np.save(GOOD / "np_f4_v1.npy", a)
    add("np_f4_v1.npy", 0.0, ((1.0, 1.0), (0.0, 0.0)))
    b = h.astype(np.float64)
    b[hole] = np.nan
    with open(GOOD / "np_f8_v2.npy", "wb") as f:
        np.lib.format.write_array(f, b, version=(2, 0))
    add("np_f8_v2.npy", 0.0, ((1.0, 1.0), (0.0, 0.0)))
    with open(GOOD / "np_f4_be_v3.npy", "wb") as f:
        np.lib.format.write_array(f, a.astype(">f4"), version=(3, 0))
    add("np_f4_be_v3.npy", 0.0, ((1.0, 1.0), (0.0, 0.0)))

    # PDS3, attached label, LSB_INTEGER 16, scale/offset, MAP_SCALE in km.
    raw = np.round((h - 100.0) / 0.125).astype("<i2")
    raw[hole] = -32768
    image = {"LINES": H, "LINE_SAMPLES": W, "SAMPLE_TYPE": "LSB_INTEGER", "SAMPLE_BITS": 16,
             "UNIT": "METER", "SCALING_FACTOR": 0.125, "OFFSET": "100.0 <METER>",
             "MISSING_CONSTANT": -32768}
    proj = {"MAP_SCALE": "0.002 <KM/PIXEL>", "LINE_PROJECTION_OFFSET": "2.5 <PIXEL>",
            "SAMPLE_PROJECTION_OFFSET": "3.5 <PIXEL>"}
    rb = W * 2
    (GOOD / "pds_lsb16_attached.img").write_bytes(attached(
        lambda top, ptr: pds_label(H, rb, ptr, image, proj, top), raw.tobytes(), rb))
    add("pds_lsb16_attached.img", 0.0)

    # PDS3, detached label, IEEE_REAL (big-endian f32) in km, 16#...# missing constant.
    missing = struct.unpack(">f", bytes.fromhex("FF7FFFFB"))[0]
    raw = (h / 1000.0).astype(">f4")
    raw[hole] = missing
    image = {"LINES": H, "LINE_SAMPLES": W, "SAMPLE_TYPE": "IEEE_REAL", "SAMPLE_BITS": 32,
             "UNIT": "KILOMETER", "MISSING_CONSTANT": "16#FF7FFFFB#"}
    proj = {"MAP_SCALE": "2 <METERS/PIXEL>", "LINE_PROJECTION_OFFSET": "-10.5",
            "SAMPLE_PROJECTION_OFFSET": "20"}
    (GOOD / "PDS_F32_DETACHED.IMG").write_bytes(raw.tobytes())
    (GOOD / "pds_f32_detached.lbl").write_text(
        pds_label(H, W * 4, '"PDS_F32_DETACHED.IMG"', image, proj, f"FILE_RECORDS = {H}"),
        newline="")
    add("pds_f32_detached.lbl", 1e-4)

    # PDS3, attached PC_REAL with 4 line-prefix bytes and a <BYTES> pointer.
    raw = h.astype("<f4")
    raw[hole] = -9999.0
    body = b"".join(b"PFX" + bytes([i]) + raw[i].tobytes() for i in range(H))
    image = {"LINES": H, "LINE_SAMPLES": W, "SAMPLE_TYPE": "PC_REAL", "SAMPLE_BITS": 32,
             "LINE_PREFIX_BYTES": 4, "MISSING_CONSTANT": -9999.0}
    proj = {"MAP_SCALE": "0.002 <KM/PIXEL>", "LINE_PROJECTION_OFFSET": "0",
            "SAMPLE_PROJECTION_OFFSET": "0"}
    label = pds_label(H, 4 + W * 4, "2048 <BYTES>", image, proj).encode().ljust(2047, b" ")
    (GOOD / "pds_pcreal_prefix.img").write_bytes(label + body)
    add("pds_pcreal_prefix.img", 0.0)

    # PDS3 the way the LOLA GDR polar products are labelled: detached .LBL, lower-case
    # units, DN x scale + 1737400. (radius, metres; LOLA's scale is 0.5, ours 0.125 so the
    # truth grid's eighths are exact), polar stereographic offsets in pixels.
    raw = np.round(h / 0.125).astype("<i2")
    raw[hole] = -32768
    image = {"LINES": H, "LINE_SAMPLES": W, "UNIT": "METER", "SAMPLE_TYPE": "LSB_INTEGER",
             "SAMPLE_BITS": 16, "SAMPLE_BIT_MASK": "2#1111111111111111#",
             "OFFSET": "1737400.", "SCALING_FACTOR": "0.125", "MISSING_CONSTANT": "16#8000#"}
    proj = {"MAP_SCALE": "5 <meters/pixel>", "MAP_RESOLUTION": "6064.67 <pix/deg>",
            "LINE_PROJECTION_OFFSET": "3.0 <pix>", "SAMPLE_PROJECTION_OFFSET": "-4.5 <pix>"}
    (GOOD / "LDEM_STYLE.IMG").write_bytes(raw.tobytes())
    (GOOD / "LDEM_STYLE.LBL").write_text(
        pds_label(H, W * 2, '"LDEM_STYLE.IMG"', image, proj, f"FILE_RECORDS = {H}"),
        newline="")
    add("LDEM_STYLE.LBL", 0.0, shift=1737400.0)

    with open(GOOD / "expected.txt", "w") as f:
        f.write("# Written by make_fixtures.py. Truth grid: rows (north first), 'nan' = no-data.\n")
        f.write(f"grid {W} {H}\n")
        for r in range(H):
            f.write(" ".join("nan" if hole[r, c] else repr(float(h[r, c])) for c in range(W)) + "\n")
        f.write("# file tolerance_m shift_m cell_x cell_y origin_x origin_y"
                " (heights read = truth + shift_m)\n")
        for name, tol, shift, cell, origin in rows:
            f.write(f"file {name} {tol!r} {shift!r} {cell[0]!r} {cell[1]!r} "
                    f"{origin[0]!r} {origin[1]!r}\n")


# ---------------------------------------------------------------- bad corpus
def ifd_entries(data):
    """(offset of entry, tag, type, count) for the first IFD of a little-endian TIFF."""
    assert data[:2] == b"II"
    off = struct.unpack_from("<I", data, 4)[0]
    n = struct.unpack_from("<H", data, off)[0]
    return [(off + 2 + 12 * i, *struct.unpack_from("<HHI", data, off + 2 + 12 * i))
            for i in range(n)]


def patch(data, tag, value):
    """Overwrites an inline SHORT or LONG tag value."""
    data = bytearray(data)
    for pos, t, typ, _count in ifd_entries(data):
        if t == tag:
            struct.pack_into("<H" if typ == 3 else "<I", data, pos + 8, value)
            return bytes(data)
    raise KeyError(tag)


def make_bad(h):
    if BAD.exists():
        shutil.rmtree(BAD)
    BAD.mkdir()
    table = []

    def put(name, content, kind):
        (BAD / name).write_bytes(content if isinstance(content, bytes) else content.encode())
        table.append((name, kind))

    def tif_bytes(data, **kw):
        p = BAD / "_tmp.tif"
        tif(p, data, **kw)
        b = p.read_bytes()
        p.unlink()
        return b

    a = h.astype(np.float32)
    good = tif_bytes(a, tags=geotags())
    put("not_a_tiff.tif", "ncols 7\nnrows 5\n", "NotFormat")
    put("npy_named_tif.tif", (GOOD / "np_f4_v1.npy").read_bytes(), "NotFormat")
    put("header_only.tif", good[:8], "Malformed")
    put("truncated_data.tif", good[: len(good) - 60], "Truncated")
    put("zstd.tif", patch(good, 259, 50000), "UnsupportedCompression")
    put("jpeg.tif", patch(good, 259, 7), "UnsupportedCompression")
    put("rgb.tif", tifffile_rgb(), "UnsupportedSample")
    put("f16.tif", tif_bytes(a.astype(np.float16), tags=geotags()), "UnsupportedSample")
    put("i64.tif", tif_bytes(a.astype(np.int64), tags=geotags()), "UnsupportedSample")
    put("absurd_dims.tif", patch(patch(patch(good, 256, 100000), 257, 100000), 278, 100000),
        "BadDem/TooLarge")
    big = patch(patch(good, 256, 40000), 257, 40000)
    put("strip_count_mismatch.tif", big, "Malformed")
    put("dims_exceed_data.tif", patch(big, 278, 40000), "DataMismatch")
    # Geographic keys on a metric tie point: "latitude" 4998.5 is past the pole.
    put("geographic.tif", tif_bytes(a, tags=geotags(geographic=True)), "BadDem/InvalidParameter")
    nan = a.copy()
    nan[1, 1] = np.nan
    put("nan_without_nodata.tif", tif_bytes(nan, tags=geotags()), "BadDem/NonFiniteHeight")
    put("bad_nodata_text.tif", tif_bytes(a, tags=geotags(nodata="none")), "Malformed")
    put("bad_scale_text.tif", tif_bytes(a, tags=geotags(metadata=gdal_metadata("x", 0))),
        "Malformed")

    hdr = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n"
    put("too_few_values.asc", hdr + "1 2 3\n4 5\n", "DataMismatch")
    put("too_many_values.asc", hdr + "1 2 3\n4 5 6\n7\n", "DataMismatch")
    put("bad_number.asc", hdr + "1 2 3\n4 x 6\n", "Malformed")
    put("no_cellsize.asc", "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3\n4 5 6\n",
        "Malformed")
    put("zero_cols.asc", "ncols 0\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n",
        "BadDem/InvalidDims")
    put("absurd.asc", "ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n",
        "BadDem/TooLarge")
    put("claims_more_than_file.asc",
        "ncols 40000\nnrows 40000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
        "DataMismatch")
    put("infinite.asc", hdr + "1 2 3\n4 inf 6\n", "BadDem/NonFiniteHeight")
    put("zero_cellsize.asc", hdr.replace("cellsize 1", "cellsize 0") + "1 2 3\n4 5 6\n",
        "BadDem/InvalidCellSize")
    put("binary.asc", bytes(range(256)), "NotFormat")

    def npy(arr, **kw):
        p = BAD / "_tmp.npy"
        with open(p, "wb") as f:
            np.lib.format.write_array(f, arr, **kw)
        b = p.read_bytes()
        p.unlink()
        return b

    put("fortran.npy", npy(np.asfortranarray(a)), "Unsupported")
    put("int64.npy", npy(a.astype(np.int64)), "UnsupportedSample")
    put("complex.npy", npy(a.astype(np.complex64)), "UnsupportedSample")
    put("three_d.npy", npy(np.zeros((2, 3, 4), np.float32)), "Unsupported")
    put("one_d.npy", npy(np.zeros(5, np.float32)), "Unsupported")
    full = npy(a)
    put("truncated_data.npy", full[:-10], "Truncated")
    put("trailing_bytes.npy", full + b"\0\0\0\0", "DataMismatch")
    put("truncated_header.npy", full[:30], "Truncated")
    put("bad_version.npy", full[:6] + b"\x07" + full[7:], "Malformed")
    put("bad_shape.npy", full.replace(b"(5, 7)", b"(5, x)"), "Malformed")
    put("zero_rows.npy", npy(np.zeros((0, 7), np.float32)), "BadDem/InvalidDims")
    inf = a.copy()
    inf[0, 0] = np.inf
    put("infinite.npy", npy(inf), "BadDem/NonFiniteHeight")
    put("absurd.npy", full.replace(b"(5, 7), }", b"(99999, 99999), }")[: len(full)],
        "BadDem/TooLarge")

    raw = np.round((h - 100.0) / 0.125).astype("<i2")
    base_img = {"LINES": H, "LINE_SAMPLES": W, "SAMPLE_TYPE": "LSB_INTEGER", "SAMPLE_BITS": 16}
    proj = {"MAP_SCALE": "0.002 <KM/PIXEL>"}

    def pds(image, data=raw.tobytes(), rb=W * 2):
        return attached(lambda top, ptr: pds_label(H, rb, ptr, image, proj, top), data, rb)

    ok = pds(base_img)
    put("truncated.img", ok[:-5], "Truncated")
    put("no_end.img", ok.replace(b"\r\nEND\r\n", b"\r\n   \r\n"), "Malformed")
    put("vax_real.img", pds({**base_img, "SAMPLE_TYPE": "VAX_REAL", "SAMPLE_BITS": 32}),
        "UnsupportedSample")
    put("bits_12.img", pds({**base_img, "SAMPLE_BITS": 12}), "UnsupportedSample")
    put("no_lines.img", pds({k: v for k, v in base_img.items() if k != "LINES"}), "Malformed")
    put("three_bands.img", pds({**base_img, "BANDS": 3}), "UnsupportedSample")
    put("absurd.img", pds({**base_img, "LINES": 100000, "LINE_SAMPLES": 100000}),
        "BadDem/TooLarge")
    put("zero_lines.img", pds({**base_img, "LINES": 0}), "BadDem/InvalidDims")
    put("height_in_feet.img", pds({**base_img, "UNIT": "FEET"}), "Unsupported")
    put("unclosed_object.img", ok.replace(b"END_OBJECT = IMAGE\r\n", b""), "Malformed")
    put("orphan.img", raw.tobytes(), "NotFormat")
    put("missing_image.lbl",
        pds_label(H, W * 2, '"NOT_THERE.IMG"', base_img, proj), "Io")
    put("unknown.xyz", b"\x00\x01\x02 random bytes", "UnknownFormat")

    with open(BAD / "expected.txt", "w") as f:
        f.write("# Written by make_fixtures.py: bad file -> expected TerrainError kind\n")
        f.write("# (Outer/Inner for BadDem wrapping a Dem validation error).\n")
        for name, kind in table:
            f.write(f"{name} {kind}\n")


def tifffile_rgb():
    p = BAD / "_rgb.tif"
    tifffile.imwrite(p, np.zeros((H, W, 3), np.uint8), photometric="rgb", metadata=None)
    b = p.read_bytes()
    p.unlink()
    return b


if __name__ == "__main__":
    heights = truth()
    make_good(heights)
    make_bad(heights)
    print("fixtures written to", GOOD, "and", BAD)
