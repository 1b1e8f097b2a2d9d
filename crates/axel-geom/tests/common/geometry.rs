//! Plain geometry the tests check against, independent of the crate's exact predicates.

#![allow(dead_code)]

/// Even-odd point-in-polygon (floating point), for points never on an edge (centroids).
pub fn inside(r: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = r.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (r[i], r[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        {
            c = !c;
        }
    }
    c
}
