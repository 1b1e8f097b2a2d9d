"""Campaigns from Python (`axel.campaign`, `Planner.campaign`) and mission sweeps
(`axel.sweep.missions`, here and on a Dask LocalCluster).

Independent checks: every rappel's mission passes its own re-check (`Mission.check`), the
number of rappels equals the smallest cover found by brute force (every subset of the targets
from every anchor planned as its own mission); each sweep row equals the `Planner.mission`
call for its (μ, target set) made here, and μ matters on the cases chosen (a target 40 m
across at 60 m depth is beyond the controllable angle at μ = 0.05 on a 20° plane, within it
at 0.3), so a row given another case's μ or targets would not match."""

import itertools
import json
import math

import numpy as np
import pytest

import axel
from conftest import peer


def block_plane():
    """A 20° plane falling with y, 100 x 70 cells of 1 m, with a 2 m block over columns 20-80,
    rows 30-37 (as tests/cli_campaign.rs)."""
    y, x = np.mgrid[0:70, 0:100].astype(np.float64)
    z = -(y + 0.5) * math.tan(math.radians(20.0))
    z[30:38, 20:81] += 2.0
    return axel.Dem(z, cell_x_m=1.0)


ANCHORS = np.array([[50.0, 4.0], [30.0, 4.0]])
TARGETS = np.array([[10.0, 52.0], [14.0, 60.0], [90.0, 52.0], [86.0, 60.0]])


def smallest_cover(n, servable):
    for k in range(1, n + 1):
        for combo in itertools.combinations(servable, k):
            covered = set().union(*combo)
            if covered == set(range(n)):
                return k
    return None


def test_a_campaign_takes_the_fewest_rappels_each_re_checked():
    dem = block_plane()
    planner = axel.Planner(dem)
    c = planner.campaign(ANCHORS, TARGETS, retreat="never")
    assert c.served == 4 and c.unreachable == []
    served = []
    for r in c.rappels:
        m = r["mission"]
        assert m.check() == []
        assert r["targets"] == [r["offered"][j] for j in m.order]
        served.extend(r["targets"])
    assert sorted(served) == [0, 1, 2, 3]
    servable = []
    for k in range(1, 5):
        for subset in itertools.combinations(range(4), k):
            if any(
                planner.mission(tuple(a), TARGETS[list(subset)], retreat="never").visited == k
                for a in ANCHORS
            ):
                servable.append(set(subset))
    fewest = smallest_cover(4, servable)
    assert len(c) == fewest
    assert 1 < fewest < 4, servable
    # The boundary says why: each target left has a reason from that rappel's anchor.
    (b, *_) = c.boundaries
    assert b["after_rappel"] == 0 and b["left"]
    assert all(u["kind"] in ("not_after", "not_alone") and u["message"] for u in b["left"])
    # The module function is the planner's.
    c2 = axel.campaign(dem, ANCHORS, TARGETS, retreat="never")
    assert [r["targets"] for r in c2.rappels] == [r["targets"] for r in c.rappels]
    with pytest.raises(ValueError, match="anchors"):
        planner.campaign(np.zeros((0, 3)), TARGETS)


def test_a_campaign_names_each_rappels_targets_by_the_campaigns_names():
    # Each rappel's mission holds the names of the targets it was offered (its indices are
    # into those), so its labels follow `offered` back to the campaign's names.
    names = ["west high", "west low", "", "east low"]
    c = axel.Planner(block_plane()).campaign(ANCHORS, TARGETS, retreat="never", names=names)
    assert c.target_names == names
    for r in c.rappels:
        m = r["mission"]
        assert m.target_names == [names[j] for j in r["offered"]]
        gj = json.loads(m.to_geojson())
        for f in gj["features"]:
            p = f["properties"]
            if p["kind"] == "target":
                want = names[r["offered"][p["target"]]]
                assert p["name"] == (want or None), p
    assert json.loads(c.to_json())["target_names"] == names
    assert axel.Planner(block_plane()).campaign(ANCHORS, TARGETS).target_names is None
    with pytest.raises(ValueError, match="names holds 3 names for 4 goals"):
        axel.campaign(block_plane(), ANCHORS, TARGETS, names=names[:3])


def plane(w=140, h=80):
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    return axel.Dem(-y * math.tan(math.radians(20.0)), cell_x_m=1.0)


SETS = [
    ((70.0, 5.0), [(70.0, 40.0), (70.0, 70.0)]),
    ((70.0, 5.0), [(60.0, 50.0), (110.0, 65.0), (75.0, 30.0)]),
    ((40.0, 5.0), [(40.0, 60.0)]),
]
MUS = [0.05, 0.3]
COLS = ["mu", "set", "targets", "visited", "unvisited", "order", "length_m", "time_s", "peak_tension_n"]


def per_case(dem, opts):
    rows = []
    for mu in MUS:
        planner = axel.Planner(dem, mu=mu)
        for k, (a, t) in enumerate(SETS):
            m = planner.mission(a, np.array(t), **opts)
            rows.append(
                dict(mu=mu, set=k, targets=len(t), visited=m.visited, unvisited=len(t) - m.visited,
                     order=m.order, length_m=m.length_m, time_s=m.time_s, peak_tension_n=m.peak_tension_n)
            )
    return rows


def records(table):
    return table.to_dict("records") if hasattr(table, "to_dict") else table


def test_a_local_mission_sweep_is_the_missions_one_by_one():
    dem = plane()
    opts = {"dwell_s": 60.0}
    rows = records(axel.sweep.missions(dem, SETS, MUS, mission_options=opts))
    want = per_case(dem, opts)
    assert [{k: r[k] for k in COLS} for r in rows] == want
    # μ matters here: the target 40 m across (set 1's second) is not visited at 0.05.
    by = {(r["mu"], r["set"]): r for r in rows}
    assert by[(0.3, 1)]["visited"] == 3
    assert by[(0.05, 1)]["visited"] < 3
    assert 1 in by[(0.05, 1)]["unvisited_reasons"]
    with pytest.raises(TypeError, match="unknown mission options"):
        axel.sweep.missions(dem, SETS, MUS, mission_options={"speed": 1.0})
    with pytest.raises(ValueError, match="target_sets\\[0\\]"):
        axel.sweep.missions(dem, [((1.0,), [(1.0, 2.0)])], MUS)


def test_a_mission_sweep_on_a_local_dask_cluster_is_the_missions_one_by_one():
    distributed = peer("distributed")
    peer("pandas")
    dem = plane()
    opts = {"dwell_s": 60.0}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env=axel.sweep.worker_env(1)) as cluster:
        with distributed.Client(cluster) as client:
            remote = records(axel.sweep.missions(dem, SETS, MUS, client=client, mission_options=opts))
    want = per_case(dem, opts)
    assert [{k: r[k] for k in COLS} for r in remote] == want
    # The mission itself came back as JSON (a Mission holds its planner).
    assert [len(json.loads(r["mission_json"])["order"]) for r in remote] == [
        r["visited"] for r in want
    ]
