"""Every variant of every crate's error enum, as Python sees it: its class, ``kind`` and
exactly its fields as attributes (none dropped, none invented).

``axel._axel._error_samples()`` raises one error of each variant through the module's one
conversion (the values given in ``crates/axel-py/src/errors/samples.rs``); the expectations
below are written from those values and from each variant's fields in the crates' sources,
and a second test reads the enums in those sources, so that a variant left out of the
samples fails here too.
"""

import math
import pathlib
import pickle
import re

import pytest

import axel
import axel.errors as errors
from axel._axel import _error_samples

DEM = "/data/dem.tif"
INF = float("inf")
NAN = float("nan")

# (class in axel.errors, kind, attributes besides kind), in the order of the samples.
TERRAIN = [
    ("DemError", "InvalidDims", dict(width=3, height=0, reason="no rows")),
    ("DemError", "TooLarge", dict(width=70_000, height=80_000, max=1_000_000)),
    ("DemError", "LengthMismatch", dict(width=4, height=5, expected=20, got=19)),
    ("DemError", "InvalidCellSize", dict(cell_x_m=-0.25, cell_y_m=INF)),
    ("DemError", "NonFiniteHeight", dict(col=7, row=11, value=NAN)),
    ("DemError", "WindowOutOfRange",
     dict(col0=1, col1=12, row0=2, row1=13, width=10, height=9)),
    ("DemError", "WindowOffDem",
     dict(x_min=5000.0, y_min=0.0, x_max=6000.0, y_max=100.0, dem_x_min=-0.5,
          dem_y_min=-1599.5, dem_x_max=299.5, dem_y_max=0.5, units="metres")),
    ("DemError", "CellGivenTwice", dict(path=DEM, cell_x_m=2.0, cell_y_m=2.5)),
    ("DemError", "InvalidParameter", dict(name="band_rows", value=0.5, reason="must be whole")),
    ("DemError", "NoSlopeSample", dict(width=6, height=1)),
    ("DemFileNotFoundError", "Io", dict(path=DEM)),
    ("DemError", "UnknownFormat", dict(path=DEM)),
    ("DemError", "NotFormat", dict(path=DEM, format="GeoTIFF", found="PK")),
    ("DemError", "Truncated", dict(path=DEM, format="npy", needed=4096, available=100)),
    ("DemError", "Malformed", dict(path=DEM, format="PDS3", reason="no LINES")),
    ("DemError", "UnsupportedSample", dict(path=DEM, format="GeoTIFF", sample="complex int16")),
    ("DemError", "UnsupportedCompression",
     dict(path=DEM, format="TIFF", compression="JPEG", code=7)),
    ("DemError", "Unsupported", dict(path=DEM, format="ASCII grid", feature="Fortran order")),
    ("DemError", "DataMismatch",
     dict(path=DEM, format="npy", width=3, height=2, expected=6, got=5)),
    # The validation error inside: its fields and kind, then the file.
    ("DemError", "BadDem",
     dict(cell_x_m=0.0, cell_y_m=1.0, cause_kind="InvalidCellSize", path=DEM)),
    ("DemError", "CannotWrite", dict(path=DEM, format="ASCII grid", reason="cells not square")),
    ("DemError", "NoBodyRadius", dict(body="Vesta")),
    ("DemError", "NoBodyRadius", dict(body=None)),
    ("DemError", "ModelMismatch", dict(dem_rows=30, model_rows=29)),
    ("DemError", "Cancelled", dict(what="detection")),
]
DYN = [
    ("DynError", "InvalidParameter", dict(name="mass_kg", value=NAN, reason="must be finite")),
    ("DynError", "Parse", dict(format="TOML", reason="line 3")),
    ("DynFileNotFoundError", "Io", dict(path="/rovers/axel.toml")),
    ("DynError", "UnknownPreset", dict(name="axel9")),
    ("DynOSError", "Write", dict()),
    ("DynError", "NoStaticEquilibrium", dict(what="ledge climb", reason="arm too short")),
    ("DynError", "TetherOverload", dict(time_s=1.25, tension_n=812.5, rating_n=800.0)),
    ("DynError", "Solver", dict(what="contact forces", reason="PrimalInfeasible")),
    ("DynError", "Cancelled", dict(time_s=3.5)),
]
PLAN = [
    ("PlanError", "InvalidParameter", dict(name="mu", value=-0.5, reason="must be >= 0")),
    ("PlanError", "InvalidPolygon", dict(what="obstacle 4", reason="self-intersecting")),
    ("PlanError", "InvalidGeometry", dict(what="touching rings")),
    ("PlanError", "PointOutsideRegion", dict(what="goal", x=12.5, y=-3.25)),
    ("PlanError", "TetherLeavesRegion", dict(segment=6)),
    ("PlanError", "TetherWindsAround", dict(triangle=77)),
    ("PlanError", "ObstacleSplitsRegion", dict(hole=2)),
    ("PlanError", "HoleTouches", dict(hole=1, by="obstacle 12")),
    ("PlanError", "RoverOffTether", dict(x=4.0, y=9.5, distance_m=2.75, tolerance_m=0.5)),
    ("PlanError", "ObstacleOnLaidTether", dict(obstacle_id=31)),
    ("PlanError", "Serialise", dict(what="plan", reason="key must be a string")),
    ("PlanError", "GeoJson", dict(what="no features")),
    ("PlanError", "PointOffDem", dict(what="anchor", x=-1.0, y=2.0, extent_m=[0.0, 10.0, 0.5, 20.5])),
    ("PlanError", "PointBlocked",
     dict(what="goal", x=3.0, y=4.0, reason="obstacle 9", obstacle_id=9)),
    ("PlanError", "PointBlocked",
     dict(what="anchor", x=3.0, y=4.0, reason="no data", obstacle_id=None)),
    ("PlanError", "RegionSeparated", dict(obstacles=[3, 8, 21], nodata=True)),
    # axel-plan's Dyn and Terrain pass the other crate's error on: raised as that crate's.
    ("DynError", "UnknownPreset", dict(name="axel7")),
    ("DemError", "Cancelled", dict(what="outlines")),
    ("PlanOSError", "Io", dict(path="/out/plan.png")),
]
HW = [
    ("HardwareError", "BadAddress", dict(address="tcp:can0", reason="unknown scheme")),
    ("HardwareError", "Io", dict(what="opening can0")),
    ("HardwareError", "InvalidFrame", dict(reason="9 data bytes")),
    ("HardwareError", "BusOff", dict(bus="can1")),
    ("HardwareError", "Slcan", dict(line="t12", reason="too short")),
    ("HardwareError", "SdoAbort", dict(node=3, index=0x6040, subindex=2, code=0x0503_0000)),
    ("HardwareError", "Timeout", dict(what="SDO upload", timeout_ms=250)),
    ("HardwareError", "Protocol", dict(node=7, reason="toggle bit")),
    ("HardwareValueError", "InvalidParameter", dict(name="node_id", value="200", reason="1..=127")),
    ("HardwareValueError", "Parse", dict(what="fault spec", reason="unknown leg")),
    ("HardwareError", "SupervisorStop", dict(what="the start-up", reason="operator stop at 0.050 s")),
    # The plant's error inside: its fields and kind.
    ("HardwareError", "Plant", dict(time_s=2.5, cause_kind="Cancelled")),
    ("HardwareError", "Mcap", dict(path="/logs/run.mcap", reason="bad magic")),
    ("HardwareError", "Unsupported", dict(what="socketcan")),
]
EXPECTED = TERRAIN + DYN + PLAN + HW


def same(a, b):
    """Equal, NaN equal to NaN, a float never equal to a bool or an int to a str."""
    if isinstance(b, float) and math.isnan(b):
        return isinstance(a, float) and math.isnan(a)
    return type(a) is type(b) and a == b


@pytest.fixture(scope="module")
def samples():
    return _error_samples()


def test_every_sample_has_its_class_kind_and_exactly_its_fields(samples):
    assert len(samples) == len(EXPECTED)
    for e, (cls, kind, attrs) in zip(samples, EXPECTED):
        where = f"{cls} {kind} {attrs}: {e!r}"
        assert type(e) is getattr(errors, cls), where
        assert e.kind == kind, where
        got = dict(vars(e))
        assert got.pop("kind") == kind
        assert set(got) == set(attrs), where
        for name, want in attrs.items():
            assert same(got[name], want), f"{where}: {name} = {got[name]!r}, want {want!r}"
        assert str(e), where


def test_io_samples_are_os_errors_with_the_message_and_file(samples):
    for e, (cls, kind, attrs) in zip(samples, EXPECTED):
        if kind not in ("Io", "Write"):
            continue
        assert isinstance(e, OSError), cls
        assert e.strerror == e.args[0]
        assert e.filename == attrs.get("path")
        # No OS error number: the samples' I/O errors are made, not returned by the OS.
        assert e.errno is None
    not_found = [e for e, (cls, _, _) in zip(samples, EXPECTED) if "FileNotFound" in cls]
    assert not_found and all(isinstance(e, FileNotFoundError) for e in not_found)
    assert all(isinstance(e, ValueError) for e, (cls, _, _) in zip(samples, EXPECTED)
               if cls == "HardwareValueError")


def test_samples_pickle_with_every_attribute(samples):
    for e in samples:
        back = pickle.loads(pickle.dumps(e))
        assert type(back) is type(e) and str(back) == str(e)
        assert set(vars(back)) == set(vars(e))
        for name, value in vars(e).items():
            assert same(vars(back)[name], value), (e.kind, name)


# Variants not among the samples: Infeasible needs a planner's verdicts (its `details` are
# checked on a real infeasible case in test_planner.py); Dyn and Terrain are raised as the
# other crate's error (their samples are counted there).
NOT_SAMPLED = {"PlanError": {"Infeasible", "Dyn", "Terrain"}}
ENUMS = {
    "TerrainError": ("axel-terrain", ("DemError", "DemFileNotFoundError")),
    "DynError": ("axel-dyn", ("DynError", "DynFileNotFoundError", "DynOSError")),
    "PlanError": ("axel-plan", ("PlanError", "PlanOSError")),
    "HwError": ("axel-hw", ("HardwareError", "HardwareValueError")),
}
CRATES = pathlib.Path(__file__).resolve().parents[2]


def variants(crate: str, enum: str) -> set[str]:
    """The variant names of `pub enum {enum}` in the crate's sources."""
    for path in sorted((CRATES / crate / "src").rglob("*.rs")):
        text = path.read_text()
        start = text.find(f"pub enum {enum} {{")
        if start < 0:
            continue
        body = text[start:text.index("\n}\n", start)]
        return set(re.findall(r"^    ([A-Z][A-Za-z0-9]*)\b", body, flags=re.MULTILINE))
    pytest.skip(f"the sources of {crate} are not here")


def test_the_samples_cover_every_variant_of_every_enum():
    for enum, (crate, classes) in ENUMS.items():
        names = variants(crate, enum)
        assert len(names) >= 9, (enum, names)
        sampled = {kind for cls, kind, _ in EXPECTED if cls in classes}
        missing = names - NOT_SAMPLED.get(enum, set()) - sampled
        assert not missing, f"{enum} variants without a sample: {sorted(missing)}"


def test_a_real_infeasible_case_carries_its_details():
    # The slope of test_planner.py (20° then 35°) at mu = 0.05: no sleeve holds the goal.
    import numpy as np

    a1, a2 = math.radians(20.0), math.radians(35.0)
    y, _ = np.mgrid[0:250, 0:240].astype(np.float64)
    z = np.where(y <= 20, 0.0, np.where(
        y <= 120, -(y - 20) * math.tan(a1), -100 * math.tan(a1) - (y - 120) * math.tan(a2)))
    with pytest.raises(axel.InfeasiblePlan) as info:
        axel.plan(axel.Dem(z, cell_x_m=1.0), (30.0, 10.0), (180.0, 230.0), mu=0.05)
    e = info.value
    assert type(e) is errors.InfeasiblePlan and e.kind == "Infeasible"
    assert set(vars(e)) == {"kind", "details"}
    assert e.details["anchor"] == [30.0, 10.0] and e.details["goal"] == [180.0, 230.0]
