"""Peer implementation of sloped-terrain obstacle detection (thesis Definition 4.4) in numpy,
for the `detect` benchmark: same DEM, same row slopes, same definition.

    python3 detect_numpy.py HEIGHTS.npy SLOPES.txt CELL_X CELL_Y [H_MIN H_MAX THETA_DEG]

For every grid offset within H_max / sin(theta_max) (the neighbourhood the Rust code uses),
the whole-array test d = |(z1 - z2) cos a - (y1 - y2) sin a|, H_min < d < H_max,
d / |p2 - p1| > sin(theta_max), with a the slope of p1's row, both directions. It marks the
points in a compatible pair; with scipy it then fills holes and labels 8-connected groups
(scipy.ndimage), without the Rust code's joining segments and diagonal bridges. Prints one
JSON line: seconds (pairs, then labelling), compatible points, groups.
"""

import json
import math
import sys
import time

import numpy as np


def compatible_points(z, slopes, cx, cy, h_min, h_max, theta):
    h, w = z.shape
    s = math.sin(theta)
    reach = h_max / s * (1 + 1e-9)
    rc, rr = int(reach // cx), int(reach // cy)
    offsets = [
        (dc, dr)
        for dr in range(-rr, rr + 1)
        for dc in range(-rc, rc + 1)
        if (dc, dr) != (0, 0) and s * math.hypot(dc * cx, dr * cy) < h_max * (1 + 1e-9)
    ]
    cos_a = np.cos(slopes)[:, None]
    sin_a = np.sin(slopes)[:, None]
    mark = np.zeros((h, w), dtype=bool)
    for dc, dr in offsets:
        # p1 over rows/cols where p2 = p1 + (dc, dr) exists.
        r1 = slice(max(0, -dr), min(h, h - dr))
        r2 = slice(max(0, dr), min(h, h + dr))
        c1 = slice(max(0, -dc), min(w, w - dc))
        c2 = slice(max(0, dc), min(w, w + dc))
        z1, z2 = z[r1, c1], z[r2, c2]
        dz = z2 - z1
        dy = dr * cy
        d = np.abs(-dz * cos_a[r1] + dy * sin_a[r1])
        dist = np.sqrt((dc * cx) ** 2 + dy * dy + dz * dz)
        ok = (d > h_min) & (d < h_max) & (d / dist > s)
        mark[r1, c1] |= ok
        mark[r2, c2] |= ok
    return mark


def main():
    heights = np.load(sys.argv[1]).astype(np.float64)
    slopes = np.loadtxt(sys.argv[2], dtype=np.float64)
    cx, cy = float(sys.argv[3]), float(sys.argv[4])
    h_min, h_max, theta_deg = (0.1, 3.0, 40.0)
    if len(sys.argv) > 7:
        h_min, h_max, theta_deg = (float(v) for v in sys.argv[5:8])
    t0 = time.perf_counter()
    mark = compatible_points(heights, slopes, cx, cy, h_min, h_max, math.radians(theta_deg))
    t1 = time.perf_counter()
    groups = None
    try:
        from scipy import ndimage

        filled = ndimage.binary_fill_holes(mark)
        _, groups = ndimage.label(filled, structure=np.ones((3, 3), dtype=bool))
    except ImportError:
        pass
    t2 = time.perf_counter()
    print(
        json.dumps(
            {
                "seconds_pairs": t1 - t0,
                "seconds_label": t2 - t1,
                "seconds": t2 - t0,
                "compatible_points": int(mark.sum()),
                "groups": None if groups is None else int(groups),
                "points": int(heights.size),
            }
        )
    )


if __name__ == "__main__":
    main()
