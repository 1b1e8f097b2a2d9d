"""MuJoCo peer for benches/dynamics.rs: steps per second of the tethered-slope scenario.

Builds the same scenario as ``axel_dyn::Scenario::tethered_slope`` (benches/peers/axel_mujoco.py)
for the rover given as JSON on argv[1] (an ``axel_dyn::Rover``), slope 30 deg, tether taut,
lets it settle, then times ``mj_step`` single-threaded (median of 5 runs). Prints one JSON line:
{"steps_per_s": ..., "tension_n": ...}, or {"skipped": "reason"} when mujoco is missing.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main() -> None:
    try:
        import mujoco
    except ImportError as exc:  # the bench prints the reason and goes on
        print(json.dumps({"skipped": f"mujoco not importable: {exc}"}))
        return
    import axel_mujoco

    rover = json.loads(sys.argv[1])
    slope = math.radians(float(sys.argv[2]) if len(sys.argv) > 2 else 30.0)
    xml = axel_mujoco.slope_model_xml(rover, slope, 5.0, gravity=rover["gravity"])
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    for _ in range(5000):  # settle: tether taut
        mujoco.mj_step(model, data)
    tension = axel_mujoco.tendon_limit_force(model, data)
    rates = []
    n = 20000
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(model, data)
        rates.append(n / (time.perf_counter() - t0))
    median = sorted(rates)[2]
    print(json.dumps({"steps_per_s": median, "tension_n": tension, "mujoco": mujoco.__version__}))


if __name__ == "__main__":
    main()
