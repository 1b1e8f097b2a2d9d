//! Local update of a BTM: new holes (obstacles seen on the way, Tanner, Burdick & Nesnas,
//! ICRA 2013) inserted into an existing constrained Delaunay triangulation without rebuilding
//! it.
//!
//! Entry point: [`Btm::insert_holes`] → [`HoleInsertion`]. May touch: [`crate::btm`] (its
//! triangles, neighbours and rings, its sweep and its Lawson flips), [`crate::geom`].
//!
//! Per hole `H` (a simple polygon strictly inside the free region):
//! 1. the cavity: the triangles that meet the closed `H` (a flood over the dual graph from the
//!    triangle holding `H`'s first vertex), grown around any vertex where the cavity's boundary
//!    pinches, so that its boundary is one counter-clockwise cycle plus clockwise inner cycles
//!    (kept triangles or old holes it surrounds);
//! 2. the cavity with `H` as a further hole is triangulated by the BTM's own sweep
//!    ([`crate::btm`]: monotone pieces, stack triangulation, Lawson flips) — a small polygon;
//! 3. the new triangles take the cavity's slots (and new ones appended: a hole of `m` vertices
//!    adds `m + 2` triangles, so none is ever freed and every other triangle keeps its index),
//!    stitched to the neighbours across the cavity's boundary;
//! 4. Lawson flips seeded with every edge of the new triangles restore the CDT property
//!    across the cavity's boundary (flips propagate outward as far as they must).
//!
//! Any constrained triangulation of a domain turns into its CDT by Lawson flips, so the result
//! is the CDT of the region with the new holes: the triangulation a full rebuild makes, up to
//! the choice of diagonal inside groups of four or more cocircular points (where every CDT
//! is as good; the tests compare the triangles' Delaunay cells there).
//!
//! A hole that touches or overlaps an existing hole, another new hole or the region's border is
//! refused ([`GeomError::HoleTouches`], naming what it touches): merging obstacles is the
//! region's job ([`crate::Region`]), so the caller rebuilds the region then. The BTM is left
//! unchanged on any error.

use std::collections::{HashMap, HashSet};

use crate::btm::{Btm, NO_TRIANGLE, lawson_flips_from, triangulate_rings};
use crate::error::{GeomError, Result};
use crate::geom::{Pt, orient, point_in_polygon, segments_intersect, signed_area};
use crate::region::ring_is_simple;

/// What [`Btm::insert_holes`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct HoleInsertion {
    /// Holes inserted.
    pub holes: usize,
    /// Triangles removed (the cavities), in all.
    pub triangles_removed: usize,
    /// Triangles made in their place.
    pub triangles_added: usize,
    /// Lawson flips after stitching.
    pub flips: usize,
}

/// How many times a cavity may grow around pinched vertices before the update gives up.
const MAX_GROW_ROUNDS: usize = 16;

impl Btm {
    /// Inserts `holes` (each an obstacle id, when known, and a polygon in the BTM's frame, any
    /// orientation, closed or not) as new holes, retriangulating only around them; the result
    /// is the CDT of the region with the new holes (see the module doc). The new holes are
    /// rings `hole_count()..` in order, with their obstacle ids.
    ///
    /// Errors: [`GeomError::InvalidPolygon`] for a ring that is not finite, has fewer than 3
    /// distinct points or zero area, or is self-intersecting; [`GeomError::HoleTouches`] for a
    /// hole that touches or overlaps an existing hole, an earlier new hole or the border. On
    /// error the BTM is unchanged.
    pub fn insert_holes(
        &mut self,
        holes: &[(Option<u32>, Vec<[f64; 2]>)],
    ) -> Result<HoleInsertion> {
        let mut work = self.clone();
        let first_new_ring = work.hole_obstacle.len() as u32 + 1;
        let mut report = HoleInsertion::default();
        for (i, (id, ring)) in holes.iter().enumerate() {
            let ring = clean_hole(ring, i)?;
            work.insert_one(&ring, *id, i, first_new_ring, &mut report)?;
            report.holes += 1;
        }
        *self = work;
        Ok(report)
    }

    /// The name of ring `r` for messages.
    fn ring_name(&self, r: u32, first_new_ring: u32) -> String {
        if r == 0 {
            return "the region's border".into();
        }
        match self.hole_obstacle.get(r as usize - 1).copied().flatten() {
            Some(id) => format!("obstacle {id}"),
            None if r >= first_new_ring => format!("new hole {}", r - first_new_ring),
            None => format!("hole {}", r - 1),
        }
    }

    /// The vertices of ring `r` in order.
    fn ring_points(&self, r: u32) -> Vec<Pt> {
        self.vertex_ring
            .iter()
            .zip(&self.points)
            .filter(|(ring, _)| **ring == r)
            .map(|(_, p)| *p)
            .collect()
    }

    /// What a point outside every triangle lies in: the hole holding it, else the border.
    fn container_name(&self, p: Pt, first_new_ring: u32) -> String {
        let rings = self.hole_obstacle.len() as u32;
        (1..=rings)
            .find(|&r| point_in_polygon(&self.ring_points(r), p) >= 0)
            .map_or_else(
                || self.ring_name(0, first_new_ring),
                |r| self.ring_name(r, first_new_ring),
            )
    }

    /// Whether triangle `t` meets the closed polygon `h`; `Err(ring)` when `h` meets a ring
    /// (a vertex of `t` inside or on `h`, or one of `t`'s boundary edges crossing `h`).
    fn meets_hole(&self, t: u32, h: &[Pt]) -> std::result::Result<bool, u32> {
        let tri = self.triangles[t as usize];
        let [a, b, c] = self.tri_pts(t);
        for &v in &tri {
            if point_in_polygon(h, self.points[v as usize]) >= 0 {
                return Err(self.vertex_ring[v as usize]);
            }
        }
        let n = h.len();
        let mut meets = false;
        for k in 0..3 {
            let (p, q) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            let (pp, qp) = (self.points[p as usize], self.points[q as usize]);
            let crosses = (0..n).any(|i| segments_intersect(pp, qp, h[i], h[(i + 1) % n]));
            if crosses {
                if self.neighbors[t as usize][k] == NO_TRIANGLE {
                    return Err(self.vertex_ring[p as usize]);
                }
                meets = true;
            }
        }
        Ok(meets
            || h.iter()
                .any(|&v| orient(a, b, v) >= 0 && orient(b, c, v) >= 0 && orient(c, a, v) >= 0))
    }

    /// One new hole `h` (clockwise, clean) inserted: the triangles it meets found from the one
    /// holding its first point (growing the cavity until no triangle outside meets it, or a
    /// touch refused by name), the cavity's boundary cycles, each ring between the cavity's
    /// border and the hole triangulated by the BTM's own sweep, the neighbours relinked and
    /// Lawson flips from the new edges.
    ///
    /// Long (about 145 lines) on purpose: the steps edit one cavity in place (its triangle
    /// set, the free slots they leave, the edges to relink) and each step reads what the one
    /// before left; split, they would pass that state around for a single caller.
    fn insert_one(
        &mut self,
        h: &[Pt],
        id: Option<u32>,
        index: usize,
        first_new_ring: u32,
        report: &mut HoleInsertion,
    ) -> Result<()> {
        let touches = |by: String| GeomError::HoleTouches { hole: index, by };
        let Some(t0) = self.locate(h[0]) else {
            return Err(touches(self.container_name(h[0], first_new_ring)));
        };
        // 1. The cavity: a flood over the triangles that meet H.
        let n = self.triangles.len();
        let mut in_cavity = vec![false; n];
        let mut cavity = vec![t0];
        in_cavity[t0 as usize] = true;
        let mut k = 0;
        while k < cavity.len() {
            let t = cavity[k];
            k += 1;
            if let Err(r) = self.meets_hole(t, h) {
                return Err(touches(self.ring_name(r, first_new_ring)));
            }
            for &u in &self.neighbors[t as usize] {
                if u != NO_TRIANGLE && !in_cavity[u as usize] {
                    match self.meets_hole(u, h) {
                        Err(r) => return Err(touches(self.ring_name(r, first_new_ring))),
                        Ok(true) => {
                            in_cavity[u as usize] = true;
                            cavity.push(u);
                        }
                        Ok(false) => {}
                    }
                }
            }
        }
        // The cavity's boundary, grown until it has no pinched vertex.
        let mut rounds = 0;
        let cycles = loop {
            match self.boundary_cycles(&cavity, &in_cavity) {
                Ok(cycles) => break cycles,
                Err(pinched) => {
                    rounds += 1;
                    if rounds > MAX_GROW_ROUNDS {
                        return Err(GeomError::InvalidGeometry {
                            what: "a hole's cavity that keeps pinching",
                        });
                    }
                    for (t, tri) in self.triangles.iter().enumerate() {
                        if !in_cavity[t] && tri.iter().any(|v| pinched.contains(v)) {
                            in_cavity[t] = true;
                            cavity.push(t as u32);
                        }
                    }
                }
            }
        };
        // 2. The cavity with H as a hole, triangulated on its own.
        let base = self.points.len() as u32;
        let mut global: Vec<u32> = Vec::new();
        let mut rings: Vec<Vec<Pt>> = Vec::with_capacity(cycles.len() + 1);
        for c in &cycles {
            global.extend_from_slice(c);
            rings.push(c.iter().map(|&v| self.points[v as usize]).collect());
        }
        global.extend((0..h.len() as u32).map(|i| base + i));
        rings.push(h.to_vec());
        let local = triangulate_rings(&rings, Vec::new())?;
        // Across each boundary edge (directed as in its cavity triangle): the triangle outside
        // and its slot, or NO_TRIANGLE on a ring edge.
        let mut outside: HashMap<(u32, u32), (u32, u8)> = HashMap::new();
        for &t in &cavity {
            let tri = self.triangles[t as usize];
            for k in 0..3 {
                let u = self.neighbors[t as usize][k];
                if u == NO_TRIANGLE || !in_cavity[u as usize] {
                    let ku = if u == NO_TRIANGLE {
                        0
                    } else {
                        (0..3)
                            .find(|&j| self.neighbors[u as usize][j] == t)
                            .unwrap_or(0) as u8
                    };
                    outside.insert((tri[(k + 1) % 3], tri[(k + 2) % 3]), (u, ku));
                }
            }
        }
        // 3. Slots: the cavity's, then new ones.
        cavity.sort_unstable();
        let m = local.triangles.len();
        if m < cavity.len() {
            return Err(GeomError::InvalidGeometry {
                what: "a hole's cavity retriangulated into fewer triangles",
            });
        }
        let mut slots = cavity.clone();
        slots.extend((0..(m - cavity.len()) as u32).map(|i| n as u32 + i));
        self.triangles.resize(n + m - cavity.len(), [0; 3]);
        self.neighbors
            .resize(n + m - cavity.len(), [NO_TRIANGLE; 3]);
        let mut seeds = Vec::with_capacity(3 * m);
        for (j, (ltri, lnb)) in local.triangles.iter().zip(&local.neighbors).enumerate() {
            let s = slots[j];
            let tri = ltri.map(|v| global[v as usize]);
            self.triangles[s as usize] = tri;
            for k in 0..3 {
                let nbk = if lnb[k] == NO_TRIANGLE {
                    let e = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                    match outside.get(&e) {
                        Some(&(u, ku)) => {
                            if u != NO_TRIANGLE {
                                self.neighbors[u as usize][ku as usize] = s;
                            }
                            u
                        }
                        None => NO_TRIANGLE, // an edge of H
                    }
                } else {
                    slots[lnb[k] as usize]
                };
                self.neighbors[s as usize][k] = nbk;
                seeds.push((s, k as u8));
            }
        }
        // The new vertices, then 4. the flips.
        let ring = self.hole_obstacle.len() as u32 + 1;
        self.points.extend_from_slice(h);
        self.vertex_ring.extend(std::iter::repeat_n(ring, h.len()));
        self.vertex_obstacle
            .extend(std::iter::repeat_n(id, h.len()));
        self.hole_obstacle.push(id);
        let flips = lawson_flips_from(
            &self.points,
            &mut self.triangles,
            &mut self.neighbors,
            seeds,
        );
        self.flips += flips;
        report.triangles_removed += cavity.len();
        report.triangles_added += m;
        report.flips += flips;
        Ok(())
    }

    /// The boundary of the cavity as vertex cycles (the outer one, counter-clockwise, first;
    /// inner ones clockwise), or the vertices where it pinches (two boundary edges leave them).
    fn boundary_cycles(
        &self,
        cavity: &[u32],
        in_cavity: &[bool],
    ) -> std::result::Result<Vec<Vec<u32>>, Vec<u32>> {
        let mut next: HashMap<u32, u32> = HashMap::new();
        let mut pinched = Vec::new();
        for &t in cavity {
            let tri = self.triangles[t as usize];
            for k in 0..3 {
                let u = self.neighbors[t as usize][k];
                if (u == NO_TRIANGLE || !in_cavity[u as usize])
                    && next.insert(tri[(k + 1) % 3], tri[(k + 2) % 3]).is_some()
                {
                    pinched.push(tri[(k + 1) % 3]);
                }
            }
        }
        if !pinched.is_empty() {
            return Err(pinched);
        }
        let mut cycles: Vec<Vec<u32>> = Vec::new();
        let mut seen: HashSet<u32> = HashSet::new();
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        for s in starts {
            if !seen.insert(s) {
                continue;
            }
            let mut c = vec![s];
            let mut v = next[&s];
            while v != s {
                if !seen.insert(v) {
                    return Err(vec![v]);
                }
                c.push(v);
                v = next[&v];
            }
            cycles.push(c);
        }
        let area = |c: &Vec<u32>| {
            let pts: Vec<Pt> = c.iter().map(|&v| self.points[v as usize]).collect();
            signed_area(&pts)
        };
        let outer: Vec<usize> = (0..cycles.len())
            .filter(|&i| area(&cycles[i]) > 0.0)
            .collect();
        if outer.len() != 1 {
            // Two outer cycles would mean a cavity in two pieces: grow around all of them.
            return Err(cycles.iter().flatten().copied().collect());
        }
        cycles.swap(0, outer[0]);
        Ok(cycles)
    }
}

/// A new hole's ring: finite, closing point and repeated points dropped, at least 3 points,
/// non-zero area, simple; clockwise (the BTM's hole orientation).
pub fn clean_hole(ring: &[Pt], index: usize) -> Result<Vec<Pt>> {
    let bad = |reason| GeomError::InvalidPolygon {
        which: format!("new hole {index}"),
        reason,
    };
    if ring.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(bad("a coordinate that is not finite"));
    }
    let mut pts: Vec<Pt> = Vec::with_capacity(ring.len());
    for &p in ring {
        if pts.last() != Some(&p) {
            pts.push(p);
        }
    }
    while pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    if pts.len() < 3 || signed_area(&pts) == 0.0 {
        return Err(bad("fewer than 3 distinct points or zero area"));
    }
    if !ring_is_simple(&pts) {
        return Err(bad("self-intersecting"));
    }
    if signed_area(&pts) > 0.0 {
        pts.reverse();
    }
    Ok(pts)
}
