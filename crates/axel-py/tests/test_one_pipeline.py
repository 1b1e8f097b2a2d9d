"""Issue 23, "one pipeline, one answer" and the obstacle table: ``found.obstacles`` is a table
(``len`` the obstacles, rows by index and iteration, numpy columns); ``Planner.sleeves`` and
``Planner.region`` give what ``axel sleeves --json`` gives on the same wall (the same region
with the tether holes, the same corridors and anchors), while ``Region.from_obstacles`` is
the region of the detection's positive obstacles alone, as its docstring says."""

import json
import os
import pathlib
import pickle
import subprocess

import numpy as np
import pytest

import axel
from axel._axel import Planner, Region, detect_obstacles
from axel._table import ObstacleTable

WALL = {"width_m": 300.0, "length_m": 1600.0, "seed": 1}
ANCHOR, GOAL = (150.0, 1100.0), (140.0, 1500.0)


@pytest.fixture(scope="module")
def wall():
    return axel.synthetic_wall(**WALL)


@pytest.fixture(scope="module")
def found(wall):
    return detect_obstacles(wall)


def axel_cli() -> str | None:
    """``$AXEL_BIN``, else the newer of target/debug/axel and target/release/axel."""
    given = os.environ.get("AXEL_BIN")
    if given and pathlib.Path(given).is_file():
        return given
    root = pathlib.Path(__file__).resolve().parents[3]
    built = [p for p in (root / "target/debug/axel", root / "target/release/axel") if p.is_file()]
    return str(max(built, key=lambda p: p.stat().st_mtime)) if built else None


def cli_json(*args: str) -> dict:
    cli = axel_cli()
    if cli is None:
        if os.environ.get("CI") == "true":
            pytest.fail("no axel program in CI (scripts/test's cargo test builds target/debug/axel)")
        pytest.skip("no target/debug/axel (run `cargo build`)")
    wall = ["--width-m", "300", "--length-m", "1600", "--seed", "1"]
    out = subprocess.run([cli, *args, *wall, "--json", "--quiet"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_the_obstacle_table_is_a_table(found):
    t = found.obstacles
    assert isinstance(t, ObstacleTable)
    n = len(found)
    assert n > 20
    assert len(t) == n, "len() counts the obstacles, not the columns"
    assert t.columns[0] == "id" and "centroid_x_m" in t
    ids = t["id"]
    assert isinstance(ids, np.ndarray) and ids.shape == (n,)
    assert int(t["positive"].sum()) == found.positive
    rows = list(t)
    assert len(rows) == n and rows[0] == t[0] and rows[-1] == t[-1] == t[n - 1]
    assert rows[3]["id"] == int(ids[3]) and set(rows[3]) == set(t.columns)
    positive = t[t["positive"]]
    assert isinstance(positive, ObstacleTable) and len(positive) == found.positive
    assert len(t[2:5]) == 3 and t[[0, 2]][1] == t[2]
    with pytest.raises(IndexError):
        t[n]
    with pytest.raises(KeyError, match="centroid_x_m"):
        t["no such column"]
    records = t.to_numpy()
    assert records.shape == (n,) and records["cells"].tolist() == t["cells"].tolist()
    assert dict(t.items()).keys() == set(t.columns)
    assert pickle.loads(pickle.dumps(t)) == t
    assert f"{n} obstacles" in repr(t)


def test_planner_sleeves_and_region_are_the_cli_s(wall):
    cli = cli_json("sleeves", "--anchor", "150,1100", "--goal", "140,1500", "-k", "3")
    planner = Planner(wall)
    py = planner.sleeves(ANCHOR, GOAL, k=3)
    assert py["region"] == cli["region"]
    assert py["tether_holes"] == cli["tether_holes"]
    assert (py["btm_vertices"], py["btm_triangles"]) == (cli["btm_vertices"], cli["btm_triangles"])
    assert len(py["sleeves"]) == len(cli["sleeves"]) >= 1
    for a, b in zip(py["sleeves"], cli["sleeves"]):
        # Same code, same inputs: the same numbers, bit for bit (JSON round-trips floats).
        assert a["shp_length_m"] == b["shp_length_m"]
        assert a["anchors"] == b["anchors"]
    region = planner.region(ANCHOR, GOAL)
    assert len(region.holes) == cli["region"]["holes_kept"]
    # On this wall the anchor and the goal are on the one 30° plane below the crest: the
    # plan's 3-D taut tether is the planar SHP of its sleeve, the same intermediate anchors.
    plan = planner.plan(ANCHOR, GOAL)
    best = py["sleeves"][plan.sleeve_rank]["anchors"]
    assert plan.intermediate_anchors.tolist() == [a["point"] for a in best]


def test_region_from_obstacles_is_the_positive_obstacles_region(wall, found):
    # Documented: the detection's positive obstacles only; the planner's region also cuts
    # crater rims (and drops positives lower than the snag height), so it differs.
    ours = Region.from_obstacles(found, ANCHOR, GOAL)
    theirs = Planner(wall).region(ANCHOR, GOAL)
    report = ours.report
    assert report["holes_kept"] == len(ours.holes)
    t = found.obstacles
    rows = (t["row_max"] >= 1099) & (t["row_min"] <= 1501)
    # Every hole is one positive obstacle of the band (some merged or clipped at its
    # border): never more holes than those obstacles.
    assert 0 < len(ours.holes) <= int((t["positive"] & rows).sum())
    assert len(ours.holes) != len(theirs.holes)
    assert "tether holes" in Region.from_obstacles.__doc__
    assert "Planner" in Region.from_obstacles.__doc__
