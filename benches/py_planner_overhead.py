"""Bench: the planner called from Python against the CLI on the default job (§4.7: the
synthetic wall, anchor (550, 1100), goal (500, 4700), μ = 0.3).

The CLI (`axel --json run`, the main job) reports its own planner time (Planner::new, then the
plan call: `stage_seconds.setup_s + stage_seconds.plan.total_s`); the Python side times
`axel.Planner(dem)` + `planner.plan(anchor, goal)` around the calls, so binding overhead
(argument conversion, the job thread, result conversion) is inside its figure. Runs
alternate, `--runs` each; medians, the ratio of medians and of the best runs are printed
(target: Python ≤ 1.05 × CLI; on a loaded machine the best runs are the steadier figure).

    python benches/py_planner_overhead.py [--runs 5] [--axel target/release/axel]
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import axel

ANCHOR, GOAL = (550.0, 1100.0), (500.0, 4700.0)


def cli_once(exe: str) -> float:
    with tempfile.TemporaryDirectory() as out:
        run = subprocess.run([exe, "--json", "run", "--out", out], capture_output=True, text=True, check=True)
    report = json.loads(run.stdout)
    stages = report["plan"]["stage_seconds"]
    return stages["setup_s"] + stages["plan"]["total_s"]


def python_once(dem: axel.Dem) -> float:
    t0 = time.perf_counter()
    planner = axel.Planner(dem, mu=0.3)
    planner.plan(ANCHOR, GOAL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--axel", default="target/release/axel")
    args = ap.parse_args()
    dem = axel.synthetic_wall()
    cli, py = [], []
    for _ in range(args.runs):
        cli.append(cli_once(args.axel))
        py.append(python_once(dem))
    c, p = statistics.median(cli), statistics.median(py)
    print(f"CLI planner (setup + plan), median of {args.runs}: {c:.3f} s  {['%.3f' % x for x in cli]}")
    print(f"Python Planner + plan,      median of {args.runs}: {p:.3f} s  {['%.3f' % x for x in py]}")
    print(f"ratio Python / CLI: median {p / c:.3f}, best {min(py) / min(cli):.3f}  (target <= 1.05)")
    print(f"load average: {os.getloadavg()}")


if __name__ == "__main__":
    main()
