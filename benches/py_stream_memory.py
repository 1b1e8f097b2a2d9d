"""Bench: memory of the streaming detection from Python against the in-memory one, on the
same .npy DEMs (written by numpy: a 0.5 slope, 2 cm noise, 1 m bumps on 0.2 % of the cells).

Each run is its own process; its peak RSS (VmHWM) above the peak after `import axel` is taken. Two
heights of the grid give the cost per point (the difference over the added points), which
leaves out what does not grow with the grid (threads, code, one band of reading).
Median of `--runs` per figure.

    python benches/py_stream_memory.py [--runs 3] [--cols 2000] [--band-rows 192]
"""

import argparse
import statistics
import subprocess
import sys
import tempfile

import numpy as np

# Peak RSS from VmHWM (per address space: ru_maxrss would carry the parent's peak over exec).
RUN = """
import sys, axel
def hwm_kib():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
how, path, band_rows = sys.argv[1], sys.argv[2], int(sys.argv[3])
base = hwm_kib()
if how == "memory":
    found = axel.detect_obstacles(axel.Dem.read(path))
else:
    found = axel.detect_obstacles_streaming(path, band_rows=band_rows)
print(len(found), hwm_kib() - base)
"""


def write_dem(path: str, rows: int, cols: int) -> None:
    rng = np.random.default_rng(1)
    z = -0.5 * np.arange(rows, dtype=np.float64)[:, None] + 0.02 * rng.random((rows, cols))
    z[rng.random((rows, cols)) < 0.002] += 1.0
    np.save(path, z.astype(np.float32))


def peak_mib(how: str, path: str, band_rows: int, runs: int) -> tuple[int, float]:
    out = []
    for _ in range(runs):
        r = subprocess.run([sys.executable, "-c", RUN, how, path, str(band_rows)],
                           capture_output=True, text=True, check=True)
        n, kib = r.stdout.split()
        out.append(int(kib) / 1024)
    return int(n), statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cols", type=int, default=2000)
    ap.add_argument("--band-rows", type=int, default=192)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        heights = (3000, 9000)
        got = {}
        for rows in heights:
            path = f"{d}/dem{rows}.npy"
            write_dem(path, rows, a.cols)
            for how in ("memory", "stream"):
                n, mib = peak_mib(how, path, a.band_rows, a.runs)
                got[how, rows] = mib
                print(f"{how:6} {rows} x {a.cols}: {n} obstacles, peak {mib:.1f} MiB above the imports")
        added = (heights[1] - heights[0]) * a.cols
        per = {how: (got[how, heights[1]] - got[how, heights[0]]) * 2**20 / added for how in ("memory", "stream")}
        print(f"bytes per point: in memory {per['memory']:.2f}, streaming {per['stream']:.2f} "
              f"(ratio {per['memory'] / per['stream']:.1f})")


if __name__ == "__main__":
    main()
