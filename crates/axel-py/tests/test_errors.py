"""The exception hierarchy: classes, built-in bases, structured fields, and no
``PanicException`` on any bad input (the bad-file corpus and bad arguments to every public
function)."""

import math
import pathlib
import pickle
import re

import numpy as np
import pytest

import axel
from axel import errors

BAD = pathlib.Path(__file__).resolve().parents[2] / "axel-terrain" / "tests" / "assets" / "bad"


def test_exception_hierarchy():
    for cls, builtin in [
        (axel.DemError, ValueError),
        (axel.PlanError, ValueError),
        (axel.DynError, ValueError),
        (axel.HardwareError, OSError),
        (errors.DemFileNotFoundError, FileNotFoundError),
        (errors.DemPermissionError, PermissionError),
        (errors.DynFileNotFoundError, FileNotFoundError),
    ]:
        assert issubclass(cls, axel.AxelError) and issubclass(cls, builtin), cls
    assert issubclass(axel.InfeasiblePlan, axel.PlanError)
    # The first release's names still catch the same errors.
    assert axel.TerrainError is axel.DemError and axel.DynamicsError is axel.DynError


def test_version_is_the_crate_version():
    assert axel.__version__.count(".") == 2


def expected_kinds():
    table = {}
    for line in (BAD / "expected.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, kind = line.split(maxsplit=1)
            table[name] = kind.strip()
    return table


def test_every_bad_file_raises_its_kind_with_the_path():
    # The same corpus and expected kinds the Rust tests replay (axel-terrain/tests/formats.rs).
    table = expected_kinds()
    files = sorted(p for p in BAD.iterdir() if p.name != "expected.txt")
    assert len(files) >= 30
    for path in files:
        with pytest.raises(axel.DemError) as info:
            axel.Dem.read(path)
        e = info.value
        want = table[path.name]
        got = e.kind if e.cause_kind is None else f"{e.kind}/{e.cause_kind}"
        assert got == want, (path.name, str(e))
        assert isinstance(e, ValueError)
        if want != "Io":
            assert e.path == str(path), (path.name, e.path)
            assert path.name in str(e)


def test_a_missing_file_is_a_file_not_found_error_with_errno():
    with pytest.raises(FileNotFoundError) as info:
        axel.Dem.read("/nonexistent/dem.tif")
    e = info.value
    assert isinstance(e, axel.DemError) and e.kind == "Io"
    assert e.errno == 2 and e.filename == "/nonexistent/dem.tif" == e.path
    with pytest.raises(FileNotFoundError):
        axel.Rover.from_path("/nonexistent/rover.toml")


def test_errors_pickle_whole():
    # Dask sends a worker's exception to the client pickled: its class, message, fields,
    # and for an OS error errno and filename, must come through.
    wall = axel.synthetic_wall(width_m=300.0, length_m=900.0)
    raised = []
    for call in (
        lambda: axel.Dem.read("/nonexistent/dem.tif"),
        lambda: axel.Planner(wall, mu=0.05).plan((150.0, 120.0), (140.0, 850.0)),
        lambda: axel.Planner(wall).plan((150.0, 120.0), (1400.0, 850.0)),
        lambda: axel.coulomb_max_tether_angle_deg(float("nan"), 30.0),
    ):
        with pytest.raises(axel.AxelError) as info:
            call()
        raised.append(info.value)
    for e in raised:
        back = pickle.loads(pickle.dumps(e))
        assert type(back) is type(e) and str(back) == str(e), (str(back), str(e))
        for name, value in vars(e).items():
            got = getattr(back, name)
            assert got == value or (value != value and got != got), (type(e).__name__, name)
    missing, infeasible = raised[0], raised[1]
    back = pickle.loads(pickle.dumps(missing))
    assert back.errno == 2 and back.filename == "/nonexistent/dem.tif" == back.path
    assert "/nonexistent/dem.tif" in str(back) and "No such file" in str(back)
    assert pickle.loads(pickle.dumps(infeasible)).details == infeasible.details is not None


def test_fields_are_attributes():
    with pytest.raises(axel.DynError) as info:
        axel.coulomb_max_tether_angle_deg(float("nan"), 30.0)
    assert info.value.kind == "InvalidParameter" and info.value.name == "mu"
    assert math.isnan(info.value.value)
    with pytest.raises(axel.DynError) as info:
        axel.coulomb_max_tether_angle_deg(0.3, float("inf"))
    # Checked in degrees as given (the `angles` edge), not in the library's radians.
    assert (info.value.name, info.value.value) == ("slope_deg", math.inf)
    with pytest.raises(axel.DemError) as info:
        axel.Dem(np.array([[0.0, np.inf]]))
    e = info.value
    assert (e.kind, e.col, e.row) == ("NonFiniteHeight", 1, 0) and e.value == math.inf
    with pytest.raises(axel.DynError) as info:
        axel.Rover("axel9")
    assert (info.value.kind, info.value.name) == ("UnknownPreset", "axel9")


def test_a_map_point_given_for_a_dem_frame_point_gets_a_note_with_the_dem_frame_point():
    # A 20 deg plane of 2 m cells placed on a UTM-like map: the first cell's centre at
    # (500001, -4000039) in the DEM frame, so (E 500001, N 4000039) on the map. Points typed
    # as map coordinates lie off the DEM frame's extent; the error (PEP 678 note, Python
    # 3.11 on) says they lie on the DEM read as map coordinates, with the DEM-frame point.
    y, x = np.mgrid[0:60, 0:30].astype(np.float64)
    dem = axel.Dem(-2.0 * y * math.tan(math.radians(20.0)), cell_x_m=2.0,
                   origin_m=(500_001.0, -4_000_039.0))
    planner = axel.Planner(dem)
    anchor_map, goal_map = (500_031.0, 4_000_035.0), (500_031.0, 3_999_941.0)
    with pytest.raises(axel.PlanError) as info:
        planner.plan(anchor_map, goal_map)
    e = info.value
    assert e.kind == "PointOffDem"
    (note,) = e.__notes__
    assert_in_dem = dem.map_to_dem(anchor_map)
    assert f"({assert_in_dem[0]:.3f}, {assert_in_dem[1]:.3f})" in note, note
    assert "map coordinates" in note and "map_to_dem" in note, note
    # Converted, the same points plan; a point off the map too gets no note.
    planner.plan(dem.map_to_dem(anchor_map), dem.map_to_dem(goal_map))
    with pytest.raises(axel.PlanError) as info:
        planner.plan((0.0, 0.0), (1.0, 1.0))
    assert not getattr(info.value, "__notes__", [])


def test_a_goal_on_an_obstacle_names_the_obstacle_id():
    # A 20° slope with a 2 m box (the §4.6 example's B1).
    y, x = np.mgrid[0:200, 0:200].astype(np.float64)
    z = -np.tan(np.radians(20.0)) * y
    z[(x >= 104) & (x <= 130) & (y >= 100) & (y <= 110)] += 2.0
    dem = axel.Dem(z)
    obstacles = axel.detect_obstacles(dem)
    box_id = int(obstacles.labels[105, 117])
    assert box_id != 0
    with pytest.raises(axel.PlanError) as info:
        axel.plan(dem, (30.0, 10.0), (117.0, 105.0))
    e = info.value
    assert e.kind == "PointBlocked" and e.what == "goal" and (e.x, e.y) == (117.0, 105.0)
    # The planner's own detection numbers obstacles the same way.
    assert e.obstacle_id == box_id, (e.obstacle_id, box_id)


def small_dem():
    y, _ = np.mgrid[0:60, 0:40].astype(np.float64)
    return axel.Dem(-0.4 * y)


NAN, INF = float("nan"), float("inf")


def bad_calls():
    """(label, call) for bad arguments to every public function and constructor."""
    dem = small_dem()
    rover = axel.Rover("axel1")
    planner = axel.Planner(dem)
    region = axel.Region(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]))
    btm = region.triangulate()
    obstacles = axel.detect_obstacles(dem)
    calls = {
        "Dem empty": lambda: axel.Dem(np.zeros((0, 0))),
        "Dem 1-D": lambda: axel.Dem(np.zeros(5)),
        "Dem 3-D": lambda: axel.Dem(np.zeros((2, 2, 2))),
        "Dem NaN": lambda: axel.Dem(np.full((3, 3), np.nan)),
        "Dem cell NaN": lambda: axel.Dem(np.zeros((3, 3)), cell_x_m=NAN),
        "Dem cell negative": lambda: axel.Dem(np.zeros((3, 3)), cell_x_m=-1.0),
        "Dem cell zero": lambda: axel.Dem(np.zeros((3, 3)), cell_y_m=0.0),
        "Dem mask shape": lambda: axel.Dem(np.zeros((3, 3)), nodata=np.zeros((2, 3), bool)),
        "Dem all no-data": lambda: axel.TerrainModel(axel.Dem(np.zeros((3, 3)), nodata=np.ones((3, 3), bool))),
        "Dem.read a directory": lambda: axel.Dem.read(BAD),
        "Dem.window outside": lambda: dem.window(30, 50, 20, 20),
        "Dem.write unknown ext": lambda: dem.write("/tmp/axel-bad.xyz"),
        "synthetic_wall negative": lambda: axel.synthetic_wall(width_m=-5.0),
        "synthetic_wall NaN": lambda: axel.synthetic_wall(cell_m=NAN),
        "synthetic_wall zero": lambda: axel.synthetic_wall(length_m=0.0),
        "TerrainModel NaN": lambda: axel.TerrainModel(dem, max_tether_free_slope_deg=NAN),
        "detect NaN": lambda: axel.detect_obstacles(dem, h_min_m=NAN),
        "detect negative": lambda: axel.detect_obstacles(dem, h_max_m=-1.0),
        "detect wrong type": lambda: axel.detect_obstacles(np.zeros((3, 3))),
        "detect_obstacles_streaming missing": lambda: axel.detect_obstacles_streaming("/nonexistent/dem.tif"),
        "detect_obstacles_streaming a directory": lambda: axel.detect_obstacles_streaming(BAD),
        "detect_obstacles_streaming band_rows 0": lambda: axel.detect_obstacles_streaming(BAD / "absurd.npy", band_rows=0),
        "detect_obstacles_streaming NaN": lambda: axel.detect_obstacles_streaming(BAD / "absurd.npy", h_min_m=NAN),
        "outlines negative": lambda: obstacles.outlines(tolerance_m=-1.0),
        "outlines only": lambda: obstacles.outlines(only="sideways"),
        "Rover preset": lambda: axel.Rover("nope"),
        "Rover toml": lambda: axel.Rover.from_toml("not = [toml"),
        "Rover json": lambda: axel.Rover.from_json("{"),
        "Rover mu NaN": lambda: setattr(rover, "wheel_friction", NAN),
        "Rover gravity negative": lambda: setattr(rover, "gravity_m_s2", -9.8),
        "simulate dt 0": lambda: axel.simulate(rover, seconds=1.0, dt=0.0),
        "simulate NaN": lambda: axel.simulate(rover, seconds=NAN),
        "simulate negative": lambda: axel.simulate(rover, seconds=-1.0),
        "simulate slope NaN": lambda: axel.simulate(rover, slope_deg=NAN, seconds=0.01),
        "simulate scenario": lambda: axel.simulate(rover, seconds=0.01, scenario_json="{"),
        "static_tension NaN": lambda: axel.static_tension(rover, NAN, 0.0, 0.0),
        "static_tension slope": lambda: axel.static_tension(rover, 120.0, 0.0, 0.0),
        "held_pose NaN": lambda: axel.held_pose_tension(rover, 30.0, NAN, 0.0),
        "ledge NaN": lambda: axel.ledge_climb(rover, NAN),
        "ledge negative": lambda: axel.ledge_climb(rover, -1.0),
        "ledge samples 0": lambda: axel.ledge_climb(rover, 0.5, samples=0),
        "grouser NaN": lambda: axel.largest_surmountable_obstacle_m(rover, grouser_length_m=NAN),
        "grouser negative": lambda: axel.steepest_climbable_slope_deg(rover, grouser_length_m=-0.1),
        "coulomb negative": lambda: axel.coulomb_max_tether_angle_deg(-0.1, 30.0),
        "coulomb NaN slope": lambda: axel.coulomb_max_tether_angle_deg(0.3, NAN),
        "Region empty": lambda: axel.Region(np.zeros((0, 2))),
        "Region shape": lambda: axel.Region(np.zeros((4, 3))),
        "Region NaN": lambda: axel.Region(np.array([[0.0, 0.0], [NAN, 0.0], [1.0, 1.0]])),
        "Region hole shape": lambda: axel.Region(np.array([[0.0, 0.0], [9.0, 0.0], [9.0, 9.0]]), [np.zeros(3)]),
        "Region.from_obstacles NaN": lambda: axel.Region.from_obstacles(obstacles, (NAN, 1.0), (5.0, 50.0)),
        "Btm.sleeves outside": lambda: list(btm.sleeves((-5.0, 5.0), (5.0, 5.0))),
        "Btm.sleeves NaN": lambda: list(btm.sleeves((NAN, 5.0), (5.0, 5.0))),
        "tether_sleeve empty": lambda: btm.tether_sleeve(np.zeros((0, 2))),
        "tether_sleeve outside": lambda: btm.tether_sleeve(np.array([[1.0, 1.0], [50.0, 50.0]])),
        "Planner mu NaN": lambda: axel.Planner(dem, mu=NAN),
        "Planner tether negative": lambda: axel.Planner(dem, tether_length_m=-1.0),
        "Planner spacing 0": lambda: axel.Planner(dem, waypoint_spacing_m=0.0),
        "Planner max_sleeves 0": lambda: axel.Planner(dem, max_sleeves=0),
        "Planner safety NaN": lambda: axel.Planner(dem, cost="safest", safety_weight=NAN),
        "Planner rover": lambda: axel.Planner(dem, rover="nope"),
        "Planner cost": lambda: axel.Planner(dem, cost="cheapest"),
        "Planner gravity NaN": lambda: axel.Planner(dem, gravity_m_s2=NAN),
        "Planner.plan off DEM": lambda: planner.plan((-100.0, 5.0), (20.0, 50.0)),
        "Planner.plan NaN": lambda: planner.plan((NAN, 5.0), (20.0, 50.0)),
        "Planner.plan inf": lambda: planner.plan((20.0, 5.0), (20.0, INF)),
        "Planner.plan progress": lambda: planner.plan((20.0, 5.0), (20.0, 50.0), progress=3),
        "Planner.from_params_json": lambda: axel.Planner.from_params_json(dem, "{}"),
        "Plan.from_json": lambda: axel.Plan.from_json("[]"),
        "plan wrong anchor": lambda: axel.plan(dem, (1.0,), (20.0, 50.0)),
        "SimRover NaN": lambda: axel.hw.SimRover(slope_deg=NAN),
        "SimRover run NaN": lambda: axel.hw.SimRover().run(NAN),
        "SimRover fault": lambda: axel.hw.SimRover().inject_fault("gremlins"),
    }
    return calls


# What each bad call's message must name: the parameter the call got wrong (by its Python
# name, or the stem the message shares with it where the Rust layer names it in other units),
# or for a bad value that is no single parameter, the value, the
# path or the thing at fault. Written from the calls, not from the messages.
NAMES = {
    "Dem empty": r"0 x 0",
    "Dem 1-D": r"heights.*\(5,\)",
    "Dem 3-D": r"heights.*\(2, 2, 2\)",
    "Dem NaN": r"NaN.*column 0, row 0",
    "Dem cell NaN": r"cell size NaN",
    "Dem cell negative": r"cell size -1",
    "Dem cell zero": r"cell size 1 x 0",
    "Dem mask shape": r"nodata.*\(2, 3\)",
    "Dem all no-data": r"3 x 3",
    "Dem.read a directory": re.escape(str(BAD)),
    "Dem.window outside": r"window 30\.\.50 x 50\.\.70",
    "Dem.write unknown ext": r"axel-bad\.xyz",
    "synthetic_wall negative": r"\bwidth_m\b",
    "synthetic_wall NaN": r"\bcell_m\b",
    "synthetic_wall zero": r"\blength_m\b",
    "TerrainModel NaN": r"\bmax_tether_free_slope",
    "detect NaN": r"\bh_min_m\b",
    "detect negative": r"\bh_max_m\b",
    "detect wrong type": r"axel\.Dem",
    "detect_obstacles_streaming missing": r"/nonexistent/dem\.tif",
    "detect_obstacles_streaming a directory": re.escape(str(BAD)),
    "detect_obstacles_streaming band_rows 0": r"\bband_rows\b",
    "detect_obstacles_streaming NaN": r"\bh_min_m\b",
    "outlines negative": r"\btolerance_m\b",
    "outlines only": r"\bonly\b.*sideways",
    "Rover preset": r'"nope"',
    "Rover toml": r"TOML",
    "Rover json": r"JSON",
    "Rover mu NaN": r"\bwheel_friction\b",
    "Rover gravity negative": r"\bgravity",
    "simulate dt 0": r"\bdt\b",
    "simulate NaN": r"\bseconds\b",
    "simulate negative": r"\bseconds\b",
    "simulate slope NaN": r"\bslope",
    "simulate scenario": r"scenario",
    "static_tension NaN": r"\bslope",
    "static_tension slope": r"\bslope",
    "held_pose NaN": r"\bcaster",
    "ledge NaN": r"\banchor_height_m\b",
    "ledge negative": r"ledge",
    "ledge samples 0": r"\bsamples\b",
    "grouser NaN": r"\bgrouser_length_m\b",
    "grouser negative": r"\bgrouser_length_m\b",
    "coulomb negative": r"\bmu\b",
    "coulomb NaN slope": r"\bslope",
    "Region empty": r"\bouter\b",
    "Region shape": r"\bouter\b",
    "Region NaN": r"\bouter\b",
    "Region hole shape": r"\bhole",
    "Region.from_obstacles NaN": r"anchor at \(NaN, 1\)",
    "Btm.sleeves outside": r"anchor at \(-5, 5\)",
    "Btm.sleeves NaN": r"anchor at \(NaN, 5\)",
    "tether_sleeve empty": r"\bpolyline\b",
    "tether_sleeve outside": r"\bpolyline\b",
    "Planner mu NaN": r"\bmu\b",
    "Planner tether negative": r"\btether_length_m\b",
    "Planner spacing 0": r"\bwaypoint_spacing_m\b",
    "Planner max_sleeves 0": r"\bmax_sleeves\b",
    "Planner safety NaN": r"\bsafety_weight\b",
    "Planner rover": r'"nope"',
    "Planner cost": r"\bcost\b.*cheapest",
    "Planner gravity NaN": r"\bgravity",
    "Planner.plan off DEM": r"anchor at \(-100, 5\)",
    "Planner.plan NaN": r"anchor at \(NaN, 5\)",
    "Planner.plan inf": r"goal at \(20, inf\)",
    "Planner.plan progress": r"\bprogress\b",
    "Planner.from_params_json": r"JSON",
    "Plan.from_json": r"JSON",
    "SimRover NaN": r"\bslope",
    "SimRover run NaN": r"\bseconds\b",
    "SimRover fault": r"gremlins",
    # A point is read by the binding itself now (issue 23), so its error names the argument.
    "plan wrong anchor": r"\banchor\b",
}
# Known gaps, named here until the binding mends them (none left).
UNNAMED: dict[str, str] = {}


def test_bad_arguments_raise_clear_errors_never_a_panic():
    calls = bad_calls()
    assert set(calls) == set(NAMES) | set(UNNAMED), set(calls) ^ (set(NAMES) | set(UNNAMED))
    panics, unnamed = [], []
    for label, call in calls.items():
        try:
            call()
        except (axel.AxelError, ValueError, TypeError, OverflowError) as e:
            want = NAMES.get(label) or UNNAMED[label]
            if not re.search(want, str(e)):
                unnamed.append(f"{label}: {str(e)!r} does not name {want!r}")
        except BaseException as e:  # PanicException derives from BaseException
            panics.append(f"{label}: {type(e).__name__}: {e}")
        else:
            panics.append(f"{label}: no error")
    assert not panics, "\n".join(panics)
    assert not unnamed, "\n".join(unnamed)
