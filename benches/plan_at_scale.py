#!/usr/bin/env python3
"""Bench: planning at scale (issue 26) — a 5 km x 20 km synthetic wall at 1 m (100M points)
planned end to end by the release `axel plan`, beside the embedded 12M-point wall in the same
run.

Each plan is its own process: its wall time, its peak resident set (the child's own
`ru_maxrss`, from `os.wait4`) and the `stage_seconds` it reports (load, set-up stages, plan
stages, each output file). The big wall is written once by `axel terrain synth` as a `.npy`
in a temporary folder; the plan reads it like any DEM a person gives. The descent is 12.9 km
(anchor (2500, 1100), goal (2480, 14000), a 20 km tether: the default 4.5 km tether does not
reach). Targets: <= 10 s and <= 4 GB. Medians of `--runs`; the load average is printed before
and after (the machine is shared: compare within one run).

Not a test and not run by CI.

    python3 benches/plan_at_scale.py [--runs 3]

It builds the release binary first (`cargo build --release`), unless $AXEL_BENCH_BIN names
another binary to time.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from guard import flatten  # benches/guard.py: nested stage seconds as "a.b.c" figures

ROOT = Path(__file__).resolve().parent.parent
AXEL = Path(os.environ.get("AXEL_BENCH_BIN", ROOT / "target" / "release" / "axel"))
BIG = {"width_m": 5000, "length_m": 20000}
BIG_CASE = ["--anchor", "2500,1100", "--goal", "2480,14000", "--tether-length-m", "20000"]


def run(args, cwd):
    """One child whose output is not measured (the wall's synthesis)."""
    p = subprocess.run([str(AXEL), *args], cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"plan_at_scale: axel {' '.join(args)} exited {p.returncode}: {p.stderr.strip()}")


def run_measured(args, cwd):
    """One child with its own peak RSS: (wall s, peak MiB, parsed JSON)."""
    t = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        try:
            os.chdir(cwd)
            fd = os.open("stdout.json", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(fd, 1)
            err = os.open("stderr.txt", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(err, 2)
            os.execv(str(AXEL), [str(AXEL), *args])
        finally:
            os._exit(127)
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - t
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        msg = Path(cwd, "stderr.txt").read_text().strip()
        sys.exit(f"plan_at_scale: axel {' '.join(args)} exited {code}: {msg}")
    return wall, usage.ru_maxrss / 1024, json.loads(Path(cwd, "stdout.json").read_text())


def case(name, args, cwd, runs):
    walls, peaks, stages = [], [], {}
    plan = None
    for _ in range(runs):
        wall, peak, plan = run_measured(args, cwd)
        walls.append(wall)
        peaks.append(peak)
        flat = {}
        flatten("", plan.get("stage_seconds", {}), flat)
        for k, v in flat.items():
            stages.setdefault(k, []).append(v)
    print(f"\n{name}: feasible {plan['feasible']}, descent {plan['descent_length_m']:.0f} m, "
          f"{plan['sleeves_considered']} sleeve(s) examined")
    print(f"  wall {statistics.median(walls):.2f} s (min {min(walls):.2f}, max {max(walls):.2f}), "
          f"peak {statistics.median(peaks):.0f} MiB (max {max(peaks):.0f})")
    for k in sorted(stages):
        print(f"  {k:40} {statistics.median(stages[k]):8.3f} s")
    return statistics.median(walls), statistics.median(peaks)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="runs per case (median taken)")
    a = ap.parse_args()
    if a.runs < 1:
        sys.exit("plan_at_scale: --runs must be at least 1")
    if "AXEL_BENCH_BIN" not in os.environ:
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    print(f"load average before: {os.getloadavg()}")
    with tempfile.TemporaryDirectory(prefix="axel-scale-") as tmp:
        t = time.perf_counter()
        run(["terrain", "synth", "--width-m", str(BIG["width_m"]), "--length-m",
             str(BIG["length_m"]), "--out", "big.npy", "-q"], tmp)
        print(f"wrote the {BIG['width_m']} m x {BIG['length_m']} m wall (100M points) in "
              f"{time.perf_counter() - t:.1f} s")
        common = ["--json", "-q", "--out", "out"]
        w12, p12 = case("embedded wall, 12M points (axel plan)", ["plan", *common], tmp, a.runs)
        w100, p100 = case("5 km x 20 km wall, 100M points (axel plan --dem big.npy)",
                          ["plan", "--dem", "big.npy", *BIG_CASE, *common], tmp, a.runs)
    print(f"\n100M / 12M: wall {w100 / w12:.2f}x, peak {p100 / p12:.2f}x (points 8.3x)")
    print(f"targets: wall {w100:.2f} s <= 10 s: {'yes' if w100 <= 10 else 'NO'}; "
          f"peak {p100 / 1024:.2f} GiB <= 4 GB: {'yes' if p100 * 2**20 <= 4e9 else 'NO'}")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
