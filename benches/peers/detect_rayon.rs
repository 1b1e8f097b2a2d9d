//! The plain rayon baseline for obstacle detection (issue 26): Definition 4.4 tested per cell
//! over its whole neighbourhood, in f64 (the definition as `sloped_compatible` states it), rows in
//! parallel, then one union–find over the compatible pairs (Definition 4.3's count).
//!
//! No screening, no envelopes, no f32: what a careful first version written from the thesis
//! would do. It finds the same compatible points and the same number of Definition 4.3
//! components as `detect_obstacles` (the bench checks this before timing), so the ratio of
//! the two times is the speed the library's scan buys.
//!
//! May touch: the DEM and the row slopes it is given (read only).

use axel_terrain::{Dem, DetectionParams};
use rayon::prelude::*;

/// What the baseline finds: the compatible points and the pair graph's components.
pub struct Baseline {
    /// Points that are an end of at least one compatible pair.
    pub compatible_points: usize,
    /// Unordered compatible pairs.
    pub compatible_pairs: usize,
    /// Connected components of the compatible-pair graph (Definition 4.3).
    pub pair_components: usize,
}

/// Root of `x`, halving the path on the way.
fn root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// Every compatible pair of `dem` against the plane of p1's row (`slopes[row]`, rad): each
/// cell p1 tests every offset with sin θ_max · h < H_max (Definition 4.4 from p1's side, its
/// row's sin α and cos α hoisted); a pair is compatible when either end finds it. Then one
/// union–find over the pairs.
pub fn detect(dem: &Dem, slopes: &[f64], p: &DetectionParams) -> Baseline {
    let (w, h) = (dem.width(), dem.height());
    let sin_t = p.theta_max_rad.sin();
    let reach_m = p.h_max_m / sin_t;
    let rc = (reach_m / dem.cell_x_m()).floor() as isize;
    let rr = (reach_m / dem.cell_y_m()).floor() as isize;
    let offsets: Vec<(isize, isize)> = (-rr..=rr)
        .flat_map(|dr| (-rc..=rc).map(move |dc| (dc, dr)))
        .filter(|&(dc, dr)| {
            (dc, dr) != (0, 0)
                && (dc as f64 * dem.cell_x_m()).hypot(dr as f64 * dem.cell_y_m()) < reach_m
        })
        .collect();
    let z = dem.heights();
    let hole = dem.nodata_mask();
    let valid = |i: usize| hole.is_none_or(|m| !m[i]);
    // Per row of p1: the directed compatible pairs it sees, as (lower index, upper index).
    let directed: Vec<Vec<[u32; 2]>> = (0..h)
        .into_par_iter()
        .map(|r| {
            let (sin_a, cos_a) = slopes[r].sin_cos();
            let y1 = dem.y_m(r);
            let mut edges = Vec::new();
            for c in 0..w {
                let i1 = r * w + c;
                if !valid(i1) {
                    continue;
                }
                let p1 = [dem.x_m(c), y1, f64::from(z[i1])];
                for &(dc, dr) in &offsets {
                    let (c2, r2) = (c as isize + dc, r as isize + dr);
                    if c2 < 0 || r2 < 0 || c2 >= w as isize || r2 >= h as isize {
                        continue;
                    }
                    let i2 = r2 as usize * w + c2 as usize;
                    if !valid(i2) {
                        continue;
                    }
                    let p2 = [dem.x_m(c2 as usize), dem.y_m(r2 as usize), f64::from(z[i2])];
                    if compatible(p1, p2, cos_a, sin_a, sin_t, p) {
                        edges.push([i1.min(i2) as u32, i1.max(i2) as u32]);
                    }
                }
            }
            edges
        })
        .collect();
    let mut edges: Vec<[u32; 2]> = directed.into_iter().flatten().collect();
    edges.par_sort_unstable();
    edges.dedup();
    let mut is_end = vec![false; w * h];
    for &[a, b] in &edges {
        is_end[a as usize] = true;
        is_end[b as usize] = true;
    }
    let compatible_points = is_end.iter().filter(|&&b| b).count();
    let mut parent: Vec<u32> = (0..(w * h) as u32).collect();
    let mut merges = 0;
    for &[a, b] in &edges {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
            merges += 1;
        }
    }
    Baseline {
        compatible_points,
        compatible_pairs: edges.len(),
        pair_components: compatible_points - merges,
    }
}

/// Definition 4.4 for p2 against the plane through p1 (as `sloped_compatible`, with the row's
/// trigonometry given): H_min < d < H_max and d / ‖p2 − p1‖ > sin θ_max.
#[inline]
fn compatible(
    p1: [f64; 3],
    p2: [f64; 3],
    cos_a: f64,
    sin_a: f64,
    sin_t: f64,
    p: &DetectionParams,
) -> bool {
    let d = ((p1[2] - p2[2]) * cos_a - (p1[1] - p2[1]) * sin_a).abs();
    let (dx, dy, dz) = (p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]);
    p.h_min_m < d && d < p.h_max_m && d > sin_t * (dx * dx + dy * dy + dz * dz).sqrt()
}
