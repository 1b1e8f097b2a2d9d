//! The funnel algorithm (Lee & Preparata 1984; the sleeve form of Hershberger & Snoeyink 1994):
//! the shortest path between two points inside a sleeve, i.e. the taut tether (§4.5.3).
//!
//! Entry points (crate-internal): [`Funnel`] — incremental and cloneable, so the best-first sleeve
//! search carries one per partial sleeve — and [`portals`] (the diagonals crossed by a chain of
//! triangles, as (left, right) vertex pairs seen walking from anchor to goal).
//!
//! May touch: [`crate::geom`], [`crate::btm`]. Every turn is decided with the exact `orient2d`;
//! only lengths are floating point.

use crate::btm::{Btm, NO_TRIANGLE};
use crate::geom::{Pt, dist, orient};
use std::collections::VecDeque;

/// A path as (vertex id, point) pairs.
pub(crate) type Path = Vec<(u32, Pt)>;

/// Vertex id of the start point (not a BTM vertex).
pub(crate) const START: u32 = u32::MAX - 1;
/// Vertex id of the end point (not a BTM vertex).
pub(crate) const END: u32 = u32::MAX - 2;

/// A funnel: the apex (last vertex of the shortest path common to every point of the current
/// portal), its geodesic distance from the start, and the two concave chains to the portal ends.
#[derive(Clone, Debug)]
pub(crate) struct Funnel {
    apex: (u32, Pt),
    apex_dist: f64,
    left: VecDeque<(u32, Pt)>,
    right: VecDeque<(u32, Pt)>,
    /// Path vertices fixed so far (apexes passed), when recording.
    path: Option<Vec<(u32, Pt)>>,
    /// Segments fixed since the last [`Funnel::take_fixed`] (old apex → new apex).
    fixed: Vec<(Pt, Pt)>,
}

impl Funnel {
    /// A funnel at `start` whose first portal is `(l, r)` (left, right seen from `start`).
    pub(crate) fn new(start: Pt, l: (u32, Pt), r: (u32, Pt), record: bool) -> Self {
        Self {
            apex: (START, start),
            apex_dist: 0.0,
            left: VecDeque::from([l]),
            right: VecDeque::from([r]),
            path: record.then(|| vec![(START, start)]),
            fixed: Vec::new(),
        }
    }

    /// The funnel's shape without its distance: the apex and both chains, as vertex ids. Two
    /// funnels with equal shapes fed the same portals fix the same segments from here on.
    pub(crate) fn shape(&self) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.left.len() + self.right.len() + 2);
        out.push(self.apex.0);
        out.extend(self.left.iter().map(|v| v.0));
        out.push(u32::MAX);
        out.extend(self.right.iter().map(|v| v.0));
        out
    }

    /// The apex's vertex id ([`START`] at the start).
    pub(crate) fn apex_id(&self) -> u32 {
        self.apex.0
    }

    /// The apex's position.
    pub(crate) fn apex_point(&self) -> Pt {
        self.apex.1
    }

    /// The apex's geodesic distance from the start.
    pub(crate) fn apex_dist(&self) -> f64 {
        self.apex_dist
    }

    /// The SHP segments fixed since the last call (each: old apex → new apex).
    pub(crate) fn take_fixed(&mut self) -> std::vec::Drain<'_, (Pt, Pt)> {
        self.fixed.drain(..)
    }

    fn advance_apex(&mut self, to: (u32, Pt)) {
        self.fixed.push((self.apex.1, to.1));
        self.apex_dist += dist(self.apex.1, to.1);
        self.apex = to;
        if let Some(p) = &mut self.path {
            p.push(to);
        }
    }

    /// The new portal has `v` as its left end (the right end unchanged).
    pub(crate) fn push_left(&mut self, v: (u32, Pt)) {
        loop {
            if let Some(&x) = self.left.back() {
                let w = if self.left.len() >= 2 {
                    self.left[self.left.len() - 2].1
                } else {
                    self.apex.1
                };
                if orient(w, x.1, v.1) > 0 {
                    break;
                }
                self.left.pop_back();
            } else if let Some(&r1) = self.right.front() {
                if orient(self.apex.1, r1.1, v.1) > 0 {
                    break;
                }
                self.right.pop_front();
                self.advance_apex(r1);
            } else {
                break;
            }
        }
        self.left.push_back(v);
    }

    /// The new portal has `v` as its right end (the left end unchanged).
    pub(crate) fn push_right(&mut self, v: (u32, Pt)) {
        loop {
            if let Some(&x) = self.right.back() {
                let w = if self.right.len() >= 2 {
                    self.right[self.right.len() - 2].1
                } else {
                    self.apex.1
                };
                if orient(w, x.1, v.1) < 0 {
                    break;
                }
                self.right.pop_back();
            } else if let Some(&l1) = self.left.front() {
                if orient(self.apex.1, l1.1, v.1) < 0 {
                    break;
                }
                self.left.pop_front();
                self.advance_apex(l1);
            } else {
                break;
            }
        }
        self.right.push_back(v);
    }

    /// Walks into the next portal `(l, r)`: exactly one of its ends is new.
    pub(crate) fn push_portal(&mut self, l: (u32, Pt), r: (u32, Pt)) {
        let cur_l = self.left.back().map_or(self.apex.0, |x| x.0);
        if l.0 == cur_l {
            self.push_right(r);
        } else {
            self.push_left(l);
        }
    }

    /// A lower bound on the length of any path from the start that crosses the current portal
    /// and then reaches `goal`: apex distance + min over portal points p of |apex p| + |p goal|.
    pub(crate) fn lower_bound(&self, goal: Pt) -> f64 {
        let l = self.left.back().map_or(self.apex.1, |x| x.1);
        let r = self.right.back().map_or(self.apex.1, |x| x.1);
        self.apex_dist + min_via_segment(self.apex.1, l, r, goal)
    }

    /// Finishes at `end` (a point of the last triangle): the length of the shortest path, and
    /// its vertices when recording (start … end, collinear pass-throughs removed).
    pub(crate) fn finish(self, end: Pt) -> (f64, Option<Vec<(u32, Pt)>>) {
        let (len, _, path) = self.finish_with_last(end);
        (len, path)
    }

    /// [`Funnel::finish`], also giving the path's last vertex before `end` (the start, or the
    /// last tether vertex).
    pub(crate) fn finish_with_last(mut self, end: Pt) -> (f64, (u32, Pt), Option<Path>) {
        self.push_left((END, end));
        let last = if self.left.len() >= 2 {
            self.left[self.left.len() - 2]
        } else {
            self.apex
        };
        let mut len = self.apex_dist;
        let mut prev = self.apex.1;
        for &(_, p) in &self.left {
            len += dist(prev, p);
            prev = p;
        }
        let path = self.path.take().map(|mut path| {
            path.extend(self.left.iter().copied());
            // Drop vertices the path passes straight through.
            let mut out: Vec<(u32, Pt)> = Vec::with_capacity(path.len());
            for v in path {
                while out.len() >= 2 && orient(out[out.len() - 2].1, out[out.len() - 1].1, v.1) == 0
                {
                    out.pop();
                }
                out.push(v);
            }
            out
        });
        (len, last, path)
    }
}

/// min over p ∈ [l, r] of |a p| + |p g| (reflection of `g` across the portal's line).
pub(crate) fn min_via_segment(a: Pt, l: Pt, r: Pt, g: Pt) -> f64 {
    let ends = (dist(a, l) + dist(l, g)).min(dist(a, r) + dist(r, g));
    let d = [r[0] - l[0], r[1] - l[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if len2 == 0.0 {
        return ends;
    }
    let side = |p: Pt| d[0] * (p[1] - l[1]) - d[1] * (p[0] - l[0]);
    let (sa, mut sg) = (side(a), side(g));
    let mut gg = g;
    if sa * sg > 0.0 {
        // Same side: reflect g.
        let t = ((g[0] - l[0]) * d[0] + (g[1] - l[1]) * d[1]) / len2;
        let foot = [l[0] + t * d[0], l[1] + t * d[1]];
        gg = [2.0 * foot[0] - g[0], 2.0 * foot[1] - g[1]];
        sg = -sg;
    }
    let denom = sa - sg;
    if denom == 0.0 {
        return ends;
    }
    let s = sa / denom;
    let x = [a[0] + s * (gg[0] - a[0]), a[1] + s * (gg[1] - a[1])];
    let t = ((x[0] - l[0]) * d[0] + (x[1] - l[1]) * d[1]) / len2;
    if (0.0..=1.0).contains(&t) {
        dist(a, gg).min(ends)
    } else {
        ends
    }
}

/// The portals crossed walking the triangle chain `tris` (consecutive triangles adjacent):
/// `(left, right)` vertex ids seen from the start. `None` when two triangles are not adjacent.
pub(crate) fn portals(btm: &Btm, tris: &[u32]) -> Option<Vec<(u32, u32)>> {
    let mut out = Vec::with_capacity(tris.len().saturating_sub(1));
    for w in tris.windows(2) {
        out.push(portal(btm, w[0], w[1])?);
    }
    Some(out)
}

/// The portal from triangle `t` into its neighbour `u`, as (left, right) vertex ids.
pub(crate) fn portal(btm: &Btm, t: u32, u: u32) -> Option<(u32, u32)> {
    if u == NO_TRIANGLE {
        return None;
    }
    let k = btm.neighbors[t as usize].iter().position(|&x| x == u)?;
    let tri = btm.triangles[t as usize];
    Some((tri[(k + 2) % 3], tri[(k + 1) % 3]))
}

/// The shortest path from `start` to `end` through the chain of triangles `tris` (start in the
/// first, end in the last): its length and its vertices with BTM vertex ids (START/END at ends).
pub(crate) fn shortest_path(
    btm: &Btm,
    tris: &[u32],
    start: Pt,
    end: Pt,
) -> Option<(f64, Vec<(u32, Pt)>)> {
    let ports = portals(btm, tris)?;
    let p = |v: u32| (v, btm.points[v as usize]);
    let Some(&(l0, r0)) = ports.first() else {
        return Some((dist(start, end), vec![(START, start), (END, end)]));
    };
    let mut f = Funnel::new(start, p(l0), p(r0), true);
    for &(l, r) in &ports[1..] {
        f.push_portal(p(l), p(r));
    }
    let (len, path) = f.finish(end);
    Some((len, path.unwrap_or_default()))
}
