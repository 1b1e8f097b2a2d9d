"""Bench: a replan from Python with the planner in memory — the rover's case (issue 26:
<= 50 ms) — on the default job (§4.7: the synthetic wall, anchor (550, 1100), goal
(500, 4700), μ = 0.3) and on a 600 m x 1200 m synthetic wall (anchor (300, 100), goal
(300, 1100)), beside the whole plan from the same planner in the same run.

The rover a third of the way down its descent has seen one 10 m rock on the rest of its
path (the first such rock, from 10 waypoints below the rover every 7th, that the BTM takes
locally, as `benches/replan.rs` picks it). `axel.replan(planner, plan, at, obstacles=[rock])`
is timed around the call, binding overhead inside; its own `timings.total_s` (from
`Replan.to_json()`) is printed beside it. The planner keeps what its plan call made (the
region's BTM, the chosen sleeve's grid), as a rover's planner would. Medians of `--runs`.

    python benches/py_replan.py [--runs 20]
"""

import argparse
import json
import os
import statistics
import time

import numpy as np

import axel

ANCHOR, GOAL = (550.0, 1100.0), (500.0, 4700.0)
# The smaller wall: 600 m x 1200 m, a 1 km descent down its middle.
SMALL_ANCHOR, SMALL_GOAL = (300.0, 100.0), (300.0, 1100.0)


def square(c, side=10.0):
    h = side / 2.0
    return np.array([[c[0] - h, c[1] - h], [c[0] + h, c[1] - h], [c[0] + h, c[1] + h],
                     [c[0] - h, c[1] + h]])


def case(name, dem, anchor, goal, runs) -> None:
    planner = axel.Planner(dem, mu=0.3)
    t0 = time.perf_counter()
    plan = planner.plan(anchor, goal)
    first_plan_s = time.perf_counter() - t0
    descent = plan.descent
    n = len(descent)
    at = tuple(descent[n // 3])
    rock = None
    for k in range(n // 3 + 10, n - 10, 7):
        r = axel.replan(planner, plan, at, obstacles=[square(descent[k])])
        if r.btm_local:
            rock = square(descent[k])
            break
    if rock is None:
        raise SystemExit(f"py_replan: {name}: no rock on the path that the BTM takes locally")
    walls, own = [], []
    for _ in range(runs):
        t = time.perf_counter()
        r = axel.replan(planner, plan, at, obstacles=[rock])
        walls.append(time.perf_counter() - t)
        own.append(json.loads(r.to_json())["timings"]["total_s"])
    plans = []
    for _ in range(max(3, runs // 4)):
        t = time.perf_counter()
        planner.plan(anchor, goal)
        plans.append(time.perf_counter() - t)
    print(f"\n{name}: anchor {anchor}, goal {goal}; rover at ({at[0]:.1f}, {at[1]:.1f}); "
          f"rock at ({rock[0][0] + 5:.1f}, {rock[0][1] + 5:.1f}); mode {r.mode}")
    print(f"  axel.replan: median {statistics.median(walls) * 1e3:.1f} ms "
          f"(min {min(walls) * 1e3:.1f}, max {max(walls) * 1e3:.1f}; its own total_s "
          f"{statistics.median(own) * 1e3:.1f} ms), {runs} runs")
    print(f"  planner.plan again (the grid the last plan chose lent): median "
          f"{statistics.median(plans) * 1e3:.1f} ms (the first plan {first_plan_s * 1e3:.1f} ms); "
          f"replan / plan {statistics.median(walls) / statistics.median(plans):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    case("embedded wall (1 km x 12 km)", axel.synthetic_wall(), ANCHOR, GOAL, a.runs)
    case("600 m x 1200 m wall", axel.synthetic_wall(width_m=600, length_m=1200),
         SMALL_ANCHOR, SMALL_GOAL, a.runs)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
