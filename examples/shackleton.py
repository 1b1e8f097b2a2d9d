"""The §4.7 case end to end from Python: the synthetic Shackleton north wall, its obstacles,
a round trip from the rim anchor to the goal 3.6 km down the wall, the picture.

    python examples/shackleton.py [OUT_DIR]
"""

import sys
from pathlib import Path

import axel

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)

dem = axel.terrain.synthetic_wall()  # seeded stand-in for LOLA's Shackleton wall, 1 m cells
obstacles = axel.terrain.detect_obstacles(dem)  # Definition 4.4, the thesis's H_min, H_max, θ_max
print(dem, obstacles)

planner = axel.plan.Planner(dem, mu=0.3)  # Eq. 4.41 with μ = 0.3, Axel 2 under lunar gravity
plan = planner.plan((550.0, 1100.0), (500.0, 4700.0), progress=True)
print(plan)
print(f"intermediate anchors (m): {plan.intermediate_anchors.round(1).tolist()}")
print(f"peak tether tension {plan.max_tension_n:.1f} N, tether out {plan.max_tether_length_m:.0f} m")

(out / "shackleton_plan.json").write_text(plan.to_json())
try:
    import matplotlib

    matplotlib.use("Agg")
    ax = axel.plot.plan(plan, dem=dem, obstacles=obstacles)
    ax.figure.savefig(out / "shackleton_plan.png", dpi=120, bbox_inches="tight")
    print(f"wrote {out / 'shackleton_plan.png'}")
except ImportError:
    print("matplotlib is not installed: no picture")
