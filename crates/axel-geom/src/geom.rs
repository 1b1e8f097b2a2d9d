//! Exact planar predicates and small polygon helpers shared by the region, BTM and funnel code.
//!
//! Entry points: [`orient`] (exact sign of the orientation determinant, Shewchuk's adaptive
//! predicate via `robust`), [`in_circle`], [`segments_intersect`] (closed segments, exact),
//! [`signed_area`], [`point_in_polygon`], [`convex_hull`], [`seg_seg_distance`].
//!
//! May touch: nothing but `robust` and std. Points are `[x, y]` in metres.

/// A point in the plane, `[x, y]` in metres.
pub type Pt = [f64; 2];

fn c(p: Pt) -> robust::Coord<f64> {
    robust::Coord { x: p[0], y: p[1] }
}

/// Exact sign of the orientation of `(a, b, p)`: +1 counter-clockwise (p left of a→b),
/// −1 clockwise, 0 collinear.
pub fn orient(a: Pt, b: Pt, p: Pt) -> i8 {
    let d = robust::orient2d(c(a), c(b), c(p));
    if d > 0.0 {
        1
    } else if d < 0.0 {
        -1
    } else {
        0
    }
}

/// Exact sign of the in-circle test: +1 when `d` lies strictly inside the circle through the
/// counter-clockwise triangle `(a, b, c)`.
pub fn in_circle(a: Pt, b: Pt, cc: Pt, d: Pt) -> i8 {
    let v = robust::incircle(c(a), c(b), c(cc), c(d));
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Lexicographic "less" on `(x, y)` — exact, used for betweenness of collinear points.
pub fn lex_lt(a: Pt, b: Pt) -> bool {
    a[0] < b[0] || (a[0] == b[0] && a[1] < b[1])
}

/// Whether `p`, known collinear with `a` and `b`, lies on the closed segment `a b` (exact).
pub fn on_segment_collinear(a: Pt, b: Pt, p: Pt) -> bool {
    let (lo, hi) = if lex_lt(b, a) { (b, a) } else { (a, b) };
    !lex_lt(p, lo) && !lex_lt(hi, p)
}

/// Whether the closed segments `a b` and `c d` share a point (exact).
pub fn segments_intersect(a: Pt, b: Pt, cc: Pt, d: Pt) -> bool {
    let o1 = orient(a, b, cc);
    let o2 = orient(a, b, d);
    let o3 = orient(cc, d, a);
    let o4 = orient(cc, d, b);
    if o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0 && (o1 != 0 || o2 != 0) {
        return true;
    }
    (o1 == 0 && on_segment_collinear(a, b, cc))
        || (o2 == 0 && on_segment_collinear(a, b, d))
        || (o3 == 0 && on_segment_collinear(cc, d, a))
        || (o4 == 0 && on_segment_collinear(cc, d, b))
}

/// Signed area of a closed polygon (shoelace), positive when counter-clockwise.
pub fn signed_area(poly: &[Pt]) -> f64 {
    let n = poly.len();
    let mut s = 0.0;
    for i in 0..n {
        let p = poly[i];
        let q = poly[(i + 1) % n];
        s += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * s
}

/// Where `p` lies with respect to a simple polygon: +1 inside, 0 on the boundary, −1 outside
/// (exact crossing-number test).
pub fn point_in_polygon(poly: &[Pt], p: Pt) -> i8 {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        if orient(a, b, p) == 0 && on_segment_collinear(a, b, p) {
            return 0;
        }
        // Half-open rule on y so that vertices are counted once.
        if (a[1] > p[1]) != (b[1] > p[1]) {
            // Crossing to the right of p when orientation of (a, b, p) agrees with upward edge.
            let o = orient(a, b, p);
            if (b[1] > a[1] && o > 0) || (b[1] < a[1] && o < 0) {
                inside = !inside;
            }
        }
    }
    if inside { 1 } else { -1 }
}

/// Convex hull (counter-clockwise, no collinear points) by Andrew's monotone chain, exact turns.
pub fn convex_hull(points: &[Pt]) -> Vec<Pt> {
    let mut pts: Vec<Pt> = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Pt> = Vec::with_capacity(pts.len() + 1);
    for (pass, floor) in [(0, 2), (1, 0)] {
        let floor = if pass == 0 { floor } else { hull.len() + 1 };
        let iter: Box<dyn Iterator<Item = &Pt>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev().skip(1))
        };
        for &p in iter {
            while hull.len() >= floor
                && hull.len() >= 2
                && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0
            {
                hull.pop();
            }
            hull.push(p);
        }
    }
    hull.pop();
    hull
}

/// Euclidean distance between two points.
pub fn dist(a: Pt, b: Pt) -> f64 {
    norm(a[0] - b[0], a[1] - b[1])
}

/// The Euclidean norm of `(a, b)` by a plain square root: the planner's arguments are metres
/// on a DEM, far from overflow or underflow, where `f64::hypot`'s care costs several times
/// as much (it was a tenth of a replan's time).
pub fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// Distance from `p` to the closed segment `a b`.
pub fn point_seg_distance(p: Pt, a: Pt, b: Pt) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    if l2 == 0.0 {
        return dist(p, a);
    }
    let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0);
    dist(p, [a[0] + t * d[0], a[1] + t * d[1]])
}

/// Distance between the closed segments `a b` and `c d` (0 when they touch, decided exactly).
pub fn seg_seg_distance(a: Pt, b: Pt, cc: Pt, d: Pt) -> f64 {
    if segments_intersect(a, b, cc, d) {
        return 0.0;
    }
    point_seg_distance(a, cc, d)
        .min(point_seg_distance(b, cc, d))
        .min(point_seg_distance(cc, a, b))
        .min(point_seg_distance(d, a, b))
}

/// Axis-aligned bounding box `[min_x, min_y, max_x, max_y]` of a point set.
pub fn bbox(poly: &[Pt]) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in poly {
        b[0] = b[0].min(p[0]);
        b[1] = b[1].min(p[1]);
        b[2] = b[2].max(p[0]);
        b[3] = b[3].max(p[1]);
    }
    b
}

/// The Hausdorff distance between two polylines, metres: the larger of the two directed
/// distances, each the largest distance from a point of one (sampled every `step` along it, and
/// at its vertices) to the other polyline. Exact up to `step / 2`.
pub fn hausdorff(a: &[Pt], b: &[Pt], step: f64) -> f64 {
    fn directed(a: &[Pt], b: &[Pt], step: f64) -> f64 {
        let to_b = |p: Pt| -> f64 {
            match b {
                [] => f64::INFINITY,
                [q] => dist(p, *q),
                _ => b
                    .windows(2)
                    .map(|s| point_seg_distance(p, s[0], s[1]))
                    .fold(f64::INFINITY, f64::min),
            }
        };
        let mut worst = a.first().map_or(0.0, |&p| to_b(p));
        for s in a.windows(2) {
            let n = (dist(s[0], s[1]) / step).ceil().max(1.0) as usize;
            for k in 1..=n {
                let t = k as f64 / n as f64;
                let p = [
                    s[0][0] + t * (s[1][0] - s[0][0]),
                    s[0][1] + t * (s[1][1] - s[0][1]),
                ];
                worst = worst.max(to_b(p));
            }
        }
        worst
    }
    directed(a, b, step).max(directed(b, a, step))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hausdorff_of_known_polylines() {
        // Parallel segments 3 m apart: 3 m.
        let a = [[0.0, 0.0], [10.0, 0.0]];
        let b = [[0.0, 3.0], [10.0, 3.0]];
        assert!((hausdorff(&a, &b, 0.5) - 3.0).abs() < 1e-12);
        // A detour of height 4 at the middle against the straight line: 4 m (the apex), whatever
        // the sampling of the straight line.
        let c = [[0.0, 0.0], [5.0, 4.0], [10.0, 0.0]];
        assert!((hausdorff(&a, &c, 0.5) - 4.0).abs() < 1e-12);
        // One polyline against itself reversed: 0.
        let mut r = c;
        r.reverse();
        assert!(hausdorff(&c, &r, 0.5).abs() < 1e-12);
        // A longer one: its extra end counts (10 → 14 along x: 4 m).
        let d = [[0.0, 0.0], [14.0, 0.0]];
        assert!((hausdorff(&a, &d, 0.5) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn segment_intersection_cases() {
        assert!(segments_intersect([0., 0.], [2., 2.], [0., 2.], [2., 0.]));
        assert!(segments_intersect([0., 0.], [2., 0.], [2., 0.], [3., 1.]));
        assert!(segments_intersect([0., 0.], [2., 0.], [1., 0.], [3., 0.]));
        assert!(!segments_intersect([0., 0.], [1., 0.], [2., 0.], [3., 0.]));
        assert!(!segments_intersect(
            [0., 0.],
            [1., 1.],
            [0., 1.],
            [0.4, 0.6]
        ));
    }

    #[test]
    fn point_in_square() {
        let sq = [[0., 0.], [1., 0.], [1., 1.], [0., 1.]];
        assert_eq!(point_in_polygon(&sq, [0.5, 0.5]), 1);
        assert_eq!(point_in_polygon(&sq, [1.0, 0.5]), 0);
        assert_eq!(point_in_polygon(&sq, [1.5, 0.5]), -1);
        assert_eq!(point_in_polygon(&sq, [0.5, 1.0]), 0);
        assert_eq!(point_in_polygon(&sq, [-0.5, 1.0]), -1);
    }

    #[test]
    fn hull_of_square_with_interior_and_collinear_points() {
        let h = convex_hull(&[[0., 0.], [1., 0.], [2., 0.], [2., 2.], [0., 2.], [1., 1.]]);
        assert_eq!(h.len(), 4);
        assert!((signed_area(&h) - 4.0).abs() < 1e-12);
    }
}
