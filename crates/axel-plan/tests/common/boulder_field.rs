//! The corridor scenario of the issue "Corridors and the tether on real terrain": a boulder field
//! where the shortest corridors cannot be driven and the feasible one wraps a far block.
//! Shared by `tests/corridors.rs` and the `corridors` bench.
//!
//! 400 m across, 600 m down, 1 m cells. Level for 20 m, then 15° (friction alone holds the
//! rover there: tan 15° = 0.27 < μ = 0.3, any tether angle), then 45° from y = 300 m. The
//! anchor is at the top left, the goal far to the right on the 45° face, where Eq. 4.41 with
//! μ = 0.3 allows only ~17.5° off the fall line: every straight-ish tether (≈ 21° there) fails.
//! A 30 × 20 m block 3 m tall stands on the 15° part above the goal; a tether wrapped round
//! its right side comes down to the goal within a few degrees of the fall line. 300 boulders
//! (2 × 2 m, 1 m tall) are scattered by a fixed LCG, each one a tether hole, everywhere but in
//! the cone above the goal from which a tether could reach it controllably — so the block is the
//! one obstacle a feasible tether can wrap last.

#![allow(dead_code)]

use axel_terrain::Dem;

/// Anchor a₀ (DEM frame, metres).
pub const ANCHOR: [f64; 2] = [50.0, 10.0];
/// Goal (DEM frame, metres).
pub const GOAL: [f64; 2] = [347.0, 560.0];
/// The far block `[x0, x1, y0, y1]`, metres.
pub const BLOCK: [f64; 4] = [330.0, 360.0, 270.0, 290.0];
/// Boulders scattered.
pub const BOULDERS: usize = 300;
/// |dx| / dy of the steepest tether that reaches the goal controllably: tan 17.5° / cos 45°.
pub const CONE_SLOPE: f64 = 0.446;

/// Height of the slope profile at `y`, metres.
fn profile(y: f64) -> f64 {
    let (t1, t2) = (15f64.to_radians().tan(), 45f64.to_radians().tan());
    if y <= 20.0 {
        0.0
    } else if y <= 300.0 {
        -(y - 20.0) * t1
    } else {
        -280.0 * t1 - (y - 300.0) * t2
    }
}

/// Boulder boxes `[x0, x1, y0, y1]`, away from the anchor, the goal and the block.
pub fn boulders() -> Vec<[f64; 4]> {
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = Vec::new();
    while out.len() < BOULDERS {
        let (x, y) = (10.0 + 375.0 * next(), 30.0 + 555.0 * next());
        let near = |p: [f64; 2], r: f64| (x - p[0]).hypot(y - p[1]) < r;
        // The cone above the goal from which a tether reaches it within Eq. 4.41's limit on the
        // 45° face (|dx| cos 45° / dy ≤ tan 17.5°), widened by 5 m: only the block stands in it.
        let in_cone = (x - GOAL[0]).abs() <= CONE_SLOPE * (GOAL[1] - y).max(0.0) + 5.0;
        if near(ANCHOR, 25.0) || near(GOAL, 15.0) || in_cone {
            continue;
        }
        out.push([x, x + 2.0, y, y + 2.0]);
    }
    out
}

/// The DEM.
pub fn dem() -> Dem {
    let rocks = boulders();
    let inside = |x: f64, y: f64, b: &[f64; 4]| x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3];
    Dem::from_fn(400, 600, 1.0, 1.0, |x, y| {
        let bump = if inside(x, y, &BLOCK) {
            3.0
        } else if rocks.iter().any(|b| inside(x, y, b)) {
            1.0
        } else {
            0.0
        };
        profile(y) + bump
    })
    .unwrap()
}
