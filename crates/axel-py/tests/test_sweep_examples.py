"""Sweeps (locally and on a Dask LocalCluster), the two examples, and the plots."""

import gc
import math
import os
import pathlib
import subprocess
import sys
import time

import numpy as np
import pytest

import axel
from conftest import peer

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def wall():
    return axel.synthetic_wall(width_m=300.0, length_m=900.0)


PAIRS = [((150.0, 120.0), (140.0, 850.0)), ((150.0, 120.0), (60.0, 700.0))]


def test_a_local_sweep_is_the_plans_one_by_one(wall):
    mus = [0.05, 0.15, 0.3]
    table = axel.sweep.plans(wall, PAIRS, mus, waypoint_spacing_m=5.0)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else table
    assert [(r["mu"], r["goal_x_m"]) for r in rows] == [(mu, gx) for mu in mus for gx in (140.0, 60.0)]
    # Which rows are feasible, from physics: this 300 m x 900 m strip lies on the rim's gentle
    # rise to the crest (y < 977 m), both goals up the slope from the anchor, so the rover
    # climbs every row between them with its taut tether pointing down the slope (in-plane
    # angle > 90 deg from up-slope). Eq. 4.41 holds that on a row of slope alpha only when
    # mu cot(alpha) >= 1 (theta_max = asin(mu cot alpha) reaches 90 deg): a pair is feasible
    # iff mu >= tan(alpha) on every row it crosses (a way round the rocks and tether enough
    # given), alpha from the DEM's own planes (the rim's 4.4 deg, up to ~10 deg on rows that
    # cross craters).
    slopes = np.abs(axel.TerrainModel(wall).slopes_rad)
    need = [float(np.tan(slopes[int(a[1]):int(g[1]) + 1].max())) for a, g in PAIRS]
    assert all(abs(mu - n) > 0.01 for mu in mus for n in need), need  # no row at the threshold
    want = [mu >= n for mu in mus for n in need]
    assert 0 < sum(want) < len(want), need  # some feasible, some not
    assert [bool(r["feasible"]) for r in rows] == want, (need, [r["reason"] for r in rows])
    for r in rows:
        planner = axel.Planner(wall, mu=r["mu"])
        anchor, goal = (r["anchor_x_m"], r["anchor_y_m"]), (r["goal_x_m"], r["goal_y_m"])
        try:
            direct = planner.plan(anchor, goal)
        except axel.InfeasiblePlan as e:
            assert not r["feasible"] and r["reason"] == str(e) and r["plan"] is None
        else:
            assert r["feasible"] and r["descent_length_m"] == direct.descent_length_m
            np.testing.assert_array_equal(r["plan"].descent, direct.descent)
    with pytest.raises(TypeError):
        axel.sweep.plans(wall, PAIRS, [0.3], mu=0.3)
    assert axel.sweep.worker_env(3) == {"RAYON_NUM_THREADS": "3"}
    with pytest.raises(ValueError, match="threads_per_worker"):
        axel.sweep.worker_env(0)


def test_a_planner_with_another_mu_plans_as_one_built_for_it(wall):
    base = axel.Planner(wall, mu=0.3, waypoint_spacing_m=10.0)
    for mu in (0.15, 0.6):
        derived = base.with_mu(mu)
        fresh = axel.Planner(wall, mu=mu, waypoint_spacing_m=10.0)
        assert derived.params_json() == fresh.params_json()
        for anchor, goal in PAIRS:
            try:
                want = fresh.plan(anchor, goal)
            except axel.InfeasiblePlan as e:
                with pytest.raises(axel.InfeasiblePlan) as got:
                    derived.plan(anchor, goal)
                assert str(got.value) == str(e)
            else:
                got = derived.plan(anchor, goal)
                np.testing.assert_array_equal(got.descent, want.descent)
                np.testing.assert_array_equal(got.ascent_tension_n, want.ascent_tension_n)
    # The test's kind is kept; a bad μ is the constructor's error.
    qs = axel.Planner(wall, controllability="quasi-static").with_mu(0.5)
    assert '"kind":"quasi_static","mu":0.5' in qs.params_json()
    with pytest.raises(axel.PlanError, match="mu"):
        base.with_mu(float("nan"))


def test_the_sweep_tasks_go_heaviest_first_in_shrinking_sizes():
    from axel.sweep import _estimated_cost, _guided_groups

    anchor = (0.0, 0.0)
    jobs = [(mu, anchor, (0.0, float(d))) for mu in (0.2, 0.3) for d in (300, 900, 100, 700, 500)] * 4
    for threads in (1, 2, 3, 8):
        groups = _guided_groups(jobs, threads)
        flat = [i for g in groups for i in g]
        assert sorted(flat) == list(range(len(jobs)))  # every plan once
        costs = [_estimated_cost(jobs[i]) for i in flat]
        assert costs == sorted(costs, reverse=True)  # heaviest first
        sizes = [len(g) for g in groups]
        assert sizes == sorted(sizes, reverse=True) and sizes[-1] == 1
        # The first task holds its share of the plans over the threads, not all of them.
        assert sizes[0] == math.ceil(axel.sweep._GUIDED_SHARE * len(jobs) / threads) < len(jobs)


def test_a_sweep_on_a_local_dask_cluster_matches_the_local_one(wall):
    distributed = peer("distributed")
    peer("pandas")
    # 10 plans on 2 workers in tasks of 2, 1, 1, ... plans, the farther goal first: the rows
    # must still come back in the list's order (μ-major).
    mus = [0.15, 0.2, 0.3, 0.4, 0.5]
    local = axel.sweep.plans(wall, PAIRS, mus)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env=axel.sweep.worker_env(1)) as cluster:
        with distributed.Client(cluster) as client:
            # Each worker's planner threads are limited to its one thread.
            assert set(client.run(lambda: os.environ.get("RAYON_NUM_THREADS")).values()) == {"1"}
            remote = axel.sweep.plans(wall, PAIRS, mus, client=client)
            # A Planner built here scatters to the workers and plans there.
            planner = axel.Planner(wall, mu=0.3)
            [scattered] = client.scatter([planner], broadcast=True)
            fut = client.submit(lambda p, a, g: p.plan(a, g), scattered, *PAIRS[0])
            there = fut.result()
            # A function of the user's that builds and plans on the worker (cloudpickle takes
            # `axel` and the `axel.plan` module it names along with it).
            built = client.submit(lambda d, a, g: axel.Planner(d, mu=0.3).plan(a, g), wall, *PAIRS[0]).result()
            # A worker's error reaches the client whole: its class and fields.
            with pytest.raises(axel.PlanError) as info:
                client.submit(lambda p: p.plan((150.0, 120.0), (1400.0, 850.0)), scattered).result()
            assert info.value.kind == "PointOffDem" and info.value.x == 1400.0, vars(info.value)
    cols = ["mu", "goal_x_m", "feasible", "descent_length_m", "max_tension_n", "reason"]
    assert remote[cols].equals(local[cols])
    np.testing.assert_array_equal(there.descent, planner.plan(*PAIRS[0]).descent)
    np.testing.assert_array_equal(built.descent, there.descent)


def test_sweeps_on_the_same_dem_send_it_once_and_reuse_the_workers_planners():
    distributed = peer("distributed")
    peer("pandas")
    dem = axel.synthetic_wall(width_m=300.0, length_m=900.0)
    mus = [0.3, 0.4]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env=axel.sweep.worker_env(1)) as cluster:
        with distributed.Client(cluster) as client:
            # Both workers up before the first sweep: a broadcast reaches the workers there are
            # (on a loaded machine the second may still be starting).
            client.wait_for_workers(2, timeout=60)

            def held():  # the workers holding the DEM's data, and the planners each has built
                holders = {w for w, ks in client.has_what().items() if key in ks}
                return holders, client.run(lambda: sorted(map(repr, axel.sweep._PLANNERS)))

            first = axel.sweep.plans(dem, PAIRS, mus, client=client)
            key = axel.sweep._SCATTERED[dem][id(client)].key
            holders, planners = held()
            assert len(holders) == 2 and all(planners.values()), (holders, planners)
            second = axel.sweep.plans(dem, PAIRS, mus, client=client)
            # Nothing sent again (the same key), nothing built again.
            assert axel.sweep._SCATTERED[dem][id(client)].key == key
            assert held() == (holders, planners)
            cols = ["mu", "goal_x_m", "feasible", "descent_length_m", "max_tension_n"]
            assert second[cols].equals(first[cols])
            # Another Dem (even of the same heights) is sent as its own.
            other = axel.synthetic_wall(width_m=300.0, length_m=900.0)
            axel.sweep.plans(other, PAIRS[:1], mus[:1], client=client)
            assert axel.sweep._SCATTERED[other][id(client)].key != key
            # The data goes when the Dem does.
            del dem, first, second
            gc.collect()
            deadline = time.monotonic() + 10.0
            while held()[0] and time.monotonic() < deadline:
                time.sleep(0.05)
            assert not held()[0]


def run_example(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, env=env, timeout=900)


def test_the_dask_example_runs_the_mu_sweep_on_a_local_cluster():
    distributed = peer("distributed")
    peer("pandas")
    want = "feasible goals per mu: {0.15: 0, 0.2: 4, 0.3: 4, 0.4: 4, 0.6: 4}"
    out = run_example("sweep_dask.py")  # its own LocalCluster(n_workers=2)
    assert out.returncode == 0, out.stdout + out.stderr
    # Fig. 4.21: more friction, more goals reachable; μ = 0.15 reaches none of them here.
    assert want in out.stdout, out.stdout
    # The same script given a running scheduler's address (as for a real cluster).
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        out = run_example("sweep_dask.py", cluster.scheduler_address)
    assert out.returncode == 0, out.stdout + out.stderr
    assert want in out.stdout, out.stdout


def test_the_shackleton_example_plans_the_section_4_7_case(tmp_path):
    peer("matplotlib")
    out = run_example("shackleton.py", str(tmp_path))
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Plan(" in out.stdout
    plan = axel.Plan.from_json((tmp_path / "shackleton_plan.json").read_text())
    assert np.allclose(plan.anchor, (550.0, 1100.0)) and np.allclose(plan.goal, (500.0, 4700.0))
    assert (tmp_path / "shackleton_plan.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plots_draw_plans_and_obstacles_in_metres(wall, tmp_path):
    matplotlib = peer("matplotlib")
    matplotlib.use("Agg")
    found = axel.detect_obstacles(wall)
    p = axel.Planner(wall).plan(*PAIRS[0])
    ax = axel.plot.plan(p, dem=wall, obstacles=found, mu=0.3, source="the test wall")
    assert "μ = 0.30" in ax.get_title(loc="left") and "the test wall" in ax.get_title(loc="left")
    # The hillshade covers the shown area only (a cell's margin), not the whole DEM, and its
    # greys span the palette's ramp there.
    (image,) = ax.get_images()
    x0, x1, y1, y0 = image.get_extent()
    (ax0, ax1), (ay1, ay0) = ax.get_xlim(), ax.get_ylim()
    cell = max(wall.cell_x_m, wall.cell_y_m)
    assert x0 >= min(ax0, ax1) - 1.5 * cell and x1 <= max(ax0, ax1) + 1.5 * cell
    assert y0 >= min(ay0, ay1) - 1.5 * cell and y1 <= max(ay0, ay1) + 1.5 * cell
    grey = np.asarray(image.get_array())
    g0, g1 = axel.plot.PALETTE["hillshade_grey"]
    assert abs(grey.min() - g0 / 255) < 0.01 and abs(grey.max() - g1 / 255) < 0.01
    # The obstacles and the ascent in the palette's colours (the CLI's pictures' colours).
    from matplotlib.colors import to_hex

    faces = {to_hex(patch.get_facecolor(), keep_alpha=False) for patch in ax.patches}
    layers = axel.plot.PALETTE["layers"]
    assert faces <= {layers["positive"]["color"], layers["negative"]["color"]}, faces
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"descent", "ascent", "anchor", "goal", "taut tether (SHP)"} <= set(labels)
    assert "[m]" in ax.get_xlabel() and "[m]" in ax.get_ylabel()
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "descent")
    np.testing.assert_array_equal(np.column_stack(line.get_data()), p.descent)
    ascent = next(ln for ln in ax.get_lines() if ln.get_label() == "ascent")
    assert to_hex(ascent.get_color()) == layers["ascent"]["color"]
    ax.figure.savefig(tmp_path / "plan.png")
    ax = axel.plot.obstacles(found)
    assert len(ax.patches) == len(found.outlines())
    ax.figure.savefig(tmp_path / "obstacles.png")
    for name in ("plan.png", "obstacles.png"):
        assert (tmp_path / name).stat().st_size > 10_000
