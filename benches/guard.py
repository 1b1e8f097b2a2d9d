#!/usr/bin/env python3
"""Speed guard (issue 26): today's figures beside the last committed ones.

Runs the release `axel` on the embedded wall several times and takes medians of:
the main job's wall time (`axel` with no arguments, outputs included), `axel plan --json`'s
own `seconds` and its `stage_seconds`, and `axel detect --json`'s `seconds`. Prints each
figure with the baseline's, their ratio (now / then: above 1 is slower) and the machine's
load average then and now; the machines are shared, so read ratios near 1 as noise.

Not a test and not run by CI: people run it before a change lands.

    python3 benches/guard.py            # compare with benches/baseline.json
    python3 benches/guard.py --update   # write today's figures as the new baseline
    python3 benches/guard.py --runs 9   # more runs per figure (default 5)

It builds the release binary first (`cargo build --release`), unless $AXEL_GUARD_BIN names
another binary to time.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = ROOT / "benches" / "baseline.json"
# $AXEL_GUARD_BIN: time another build (e.g. an older commit's) instead of this tree's.
AXEL = Path(os.environ.get("AXEL_GUARD_BIN", ROOT / "target" / "release" / "axel"))


def run_json(args, cwd):
    out = subprocess.run([str(AXEL), *args], cwd=cwd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"guard: axel {' '.join(args)} exited {out.returncode}: {out.stderr.strip()}")
    return json.loads(out.stdout)


def flatten(prefix, value, into):
    """Nested dicts of numbers -> {"a.b.c": number}."""
    if isinstance(value, dict):
        for k, v in value.items():
            flatten(f"{prefix}.{k}" if prefix else k, v, into)
    elif isinstance(value, (int, float)):
        into[prefix] = float(value)


def measure(runs):
    samples = {}

    def add(name, v):
        samples.setdefault(name, []).append(v)

    with tempfile.TemporaryDirectory(prefix="axel-guard-") as tmp:
        for _ in range(runs):
            t = time.perf_counter()
            done = subprocess.run([str(AXEL)], cwd=tmp, capture_output=True)
            if done.returncode != 0:
                sys.exit(f"guard: the main job exited {done.returncode}")
            add("main_job_wall_s", time.perf_counter() - t)

            plan = run_json(["plan", "--json", "-q", "--out", "plan-out"], tmp)
            add("plan.seconds", plan["seconds"])
            stages = {}
            flatten("plan.stage_seconds", plan.get("stage_seconds", {}), stages)
            for k, v in stages.items():
                add(k, v)

            det = run_json(["detect", "--json", "-q"], tmp)
            add("detect.seconds", det["seconds"])
    return {k: statistics.median(v) for k, v in samples.items()}


def machine():
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpus": os.cpu_count(), "cpu": model, "system": platform.platform()}


def commit():
    if "AXEL_GUARD_BIN" in os.environ:
        # Another build: its commit as the caller names it ($AXEL_GUARD_COMMIT).
        return os.environ.get("AXEL_GUARD_COMMIT", f"binary {AXEL}")
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
    except OSError:
        return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--update", action="store_true", help="write the figures as the new baseline")
    ap.add_argument("--runs", type=int, default=5, help="runs per figure (median taken)")
    args = ap.parse_args()
    if args.runs < 1:
        sys.exit("guard: --runs must be at least 1")

    if "AXEL_GUARD_BIN" not in os.environ:
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    load_before = os.getloadavg()[0]
    figures = measure(args.runs)
    load_after = os.getloadavg()[0]
    now = {
        "commit": commit(),
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "runs": args.runs,
        "load_average_1min": [round(load_before, 2), round(load_after, 2)],
        "machine": machine(),
        "medians_s": {k: round(v, 6) for k, v in sorted(figures.items())},
    }

    if args.update:
        BASELINE.write_text(json.dumps(now, indent=2) + "\n")
        print(f"guard: wrote {BASELINE.relative_to(ROOT)} ({len(figures)} figures)")
        return

    if not BASELINE.exists():
        sys.exit(f"guard: no {BASELINE.relative_to(ROOT)}; run with --update to make one")
    then = json.loads(BASELINE.read_text())
    print(
        f"baseline {then.get('commit', '?')} ({then.get('date', '?')}, load {then.get('load_average_1min')})"
        f"  vs  now {now['commit']} (load {now['load_average_1min']}), medians of {args.runs}"
    )
    print(f"{'figure':44} {'then s':>10} {'now s':>10} {'now/then':>9}")
    for name, v in sorted(figures.items()):
        old = then.get("medians_s", {}).get(name)
        ratio = f"{v / old:9.2f}" if old else "      new"
        old_s = f"{old:10.4f}" if old is not None else f"{'-':>10}"
        print(f"{name:44} {old_s} {v:10.4f} {ratio}")


if __name__ == "__main__":
    main()
