//! Sleeves (Definition 4.10) and their shortest homotopic path (SHP) with its intermediate
//! anchors (Definition 4.6) and SHP edges (§4.5.5); a slack tether pulled taut (its sleeve, and
//! the reduced dual walk of every prefix of a polyline). The search that lists sleeves best
//! first is [`crate::sleeve_search`].
//!
//! Entry points: [`Sleeve::shp`] → [`Shp`], [`Btm::shp_through`], [`Btm::tether_sleeve`],
//! [`Btm::prefix_walks`].
//! May touch: [`crate::btm`], `crate::funnel`, [`crate::geom`].
//!
use crate::btm::{Btm, NO_TRIANGLE};
use crate::error::{GeomError, Result};
use crate::funnel::{END, START, shortest_path};
use crate::geom::{Pt, orient};

/// Sleeve (Definition 4.10): a triangulated simple polygon whose dual tree is a simple path,
/// here the triangles from the anchor's to the goal's; with the length of its SHP.
#[derive(Debug, Clone, PartialEq)]
pub struct Sleeve {
    /// Triangle indices into [`Btm::triangles`], anchor's first, goal's last.
    pub triangles: Vec<u32>,
    /// Start point (the anchor), metres.
    pub start: [f64; 2],
    /// End point (the goal or robot), metres.
    pub end: [f64; 2],
    /// Length of the shortest path inside the sleeve, metres.
    pub shp_length_m: f64,
}

/// Which side of the taut tether an obstacle lies on, walking from the anchor to the goal,
/// seen from above (z up; x across, y down-slope: counter-clockwise is a left turn).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Side {
    /// The tether turns left around the obstacle (counter-clockwise).
    Left,
    /// The tether turns right around the obstacle (clockwise).
    Right,
}

/// Intermediate anchor point (Definition 4.6): a vertex where the taut tether touches an obstacle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Anchor {
    /// Position, metres.
    pub point: [f64; 2],
    /// BTM vertex index.
    pub vertex: u32,
    /// Hole of the region it belongs to (`None`: the region's outer border).
    pub hole: Option<usize>,
    /// Obstacle id (from the obstacle map) when known.
    pub obstacle_id: Option<u32>,
    /// Side of the tether the obstacle is on.
    pub side: Side,
}

/// SHP edge of an anchor reachable set (§4.5.5): the penultimate SHP segment extended past
/// anchor `a_j` to the sleeve's border; crossing it removes `a_j` from the SHP.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShpEdge {
    /// Index `j ≥ 1` of the anchor in [`Shp::anchors`] order (1 = first intermediate anchor).
    pub anchor_index: usize,
    /// The anchor point `a_j`.
    pub from: [f64; 2],
    /// Where the extension meets the sleeve's border.
    pub to: [f64; 2],
}

/// Shortest homotopic path (§4.5.3): the taut tether inside a sleeve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Shp {
    /// Polyline from the anchor `a_0` to the goal, metres.
    pub path: Vec<[f64; 2]>,
    /// Length, metres.
    pub length_m: f64,
    /// Intermediate anchors `a_1 … a_k` in order from the anchor.
    pub anchors: Vec<Anchor>,
    /// SHP edge of each intermediate anchor's reachable set.
    pub shp_edges: Vec<ShpEdge>,
}

impl Btm {
    /// The shortest path from `start` to `end` through a chain of adjacent triangles, with its
    /// anchors and SHP edges.
    pub fn shp_through(&self, triangles: &[u32], start: [f64; 2], end: [f64; 2]) -> Option<Shp> {
        let (len, verts) = shortest_path(self, triangles, start, end)?;
        let mut anchors = Vec::new();
        for w in verts.windows(3) {
            let (v, p) = w[1];
            if v == START || v == END {
                continue;
            }
            let side = if orient(w[0].1, p, w[2].1) > 0 {
                Side::Left
            } else {
                Side::Right
            };
            let hole = self.vertex_hole(v);
            let obstacle_id = self.vertex_obstacle.get(v as usize).copied().flatten();
            anchors.push(Anchor {
                point: p,
                vertex: v,
                hole,
                obstacle_id,
                side,
            });
        }
        let path: Vec<Pt> = verts.iter().map(|x| x.1).collect();
        let shp_edges = (1..path.len() - 1)
            .filter_map(|j| {
                let to = self.ray_to_border(triangles, path[j], path[j - 1], verts[j].0)?;
                Some(ShpEdge {
                    anchor_index: j,
                    from: path[j],
                    to,
                })
            })
            .collect();
        Some(Shp {
            path,
            length_m: len,
            anchors,
            shp_edges,
        })
    }

    /// Where the ray from `a` away from `from` first meets the border of the sleeve `tris`.
    fn ray_to_border(&self, tris: &[u32], a: Pt, from: Pt, a_vertex: u32) -> Option<Pt> {
        let d = [a[0] - from[0], a[1] - from[1]];
        let mut best: Option<(f64, Pt)> = None;
        for (i, &t) in tris.iter().enumerate() {
            let tri = self.triangles[t as usize];
            for k in 0..3 {
                let u = self.neighbors[t as usize][k];
                let prev = i.checked_sub(1).map(|j| tris[j]);
                let next = tris.get(i + 1).copied();
                if u != NO_TRIANGLE && (Some(u) == prev || Some(u) == next) {
                    continue; // a portal, inside the sleeve
                }
                let (p, q) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                if p == a_vertex || q == a_vertex {
                    continue;
                }
                let (p, q) = (self.points[p as usize], self.points[q as usize]);
                let e = [q[0] - p[0], q[1] - p[1]];
                let den = d[0] * e[1] - d[1] * e[0];
                if den == 0.0 {
                    continue;
                }
                let w = [p[0] - a[0], p[1] - a[1]];
                let s = (w[0] * e[1] - w[1] * e[0]) / den;
                let r = (w[0] * d[1] - w[1] * d[0]) / den;
                if s > 0.0 && (0.0..=1.0).contains(&r) && best.is_none_or(|b| s < b.0) {
                    best = Some((s, [a[0] + s * d[0], a[1] + s * d[1]]));
                }
            }
        }
        best.map(|b| b.1)
    }

    /// The reduced dual walk (triangles from the first point's, backtracks cancelled) of every
    /// prefix of `line` ending at one of its vertices: `walks[i]` for `line[..=i]`. Each segment
    /// leaves a triangle through the counter-clockwise edge from a right vertex to a left one
    /// (collinear counts as left: the segment is pushed infinitesimally right).
    pub fn prefix_walks(&self, line: &[Pt]) -> Result<Vec<Vec<u32>>> {
        let Some(&first) = line.first() else {
            return Ok(Vec::new());
        };
        let mut t = self.locate(first).ok_or(GeomError::PointOutsideRegion {
            what: "tether start",
            x: first[0],
            y: first[1],
        })?;
        let mut walk = vec![t];
        let mut walks = vec![walk.clone()];
        for (i, w) in line.windows(2).enumerate() {
            let (p, q) = (w[0], w[1]);
            if !(q[0].is_finite() && q[1].is_finite()) {
                return Err(GeomError::PointOutsideRegion {
                    what: "tether vertex",
                    x: q[0],
                    y: q[1],
                });
            }
            let mut steps = 0usize;
            loop {
                let [a, b, c] = self.tri_pts(t);
                if orient(a, b, q) >= 0 && orient(b, c, q) >= 0 && orient(c, a, q) >= 0 {
                    break;
                }
                let tri = self.triangles[t as usize];
                let left = |v: u32| orient(p, q, self.points[v as usize]) >= 0;
                let k = (0..3).find(|&k| !left(tri[(k + 1) % 3]) && left(tri[(k + 2) % 3]));
                let u = k.map_or(NO_TRIANGLE, |k| self.neighbors[t as usize][k]);
                steps += 1;
                if u == NO_TRIANGLE || steps > self.triangles.len() {
                    return Err(GeomError::TetherLeavesRegion { segment: i });
                }
                t = u;
                if walk.len() >= 2 && walk[walk.len() - 2] == u {
                    walk.pop();
                } else {
                    walk.push(u);
                }
            }
            walks.push(walk.clone());
        }
        Ok(walks)
    }

    /// A slack tether polyline (anchor first, e.g. the path driven) → its sleeve and its SHP
    /// (the tether pulled taut).
    pub fn tether_sleeve(&self, polyline: &[[f64; 2]]) -> Result<(Sleeve, Shp)> {
        let (Some(&first), Some(&last)) = (polyline.first(), polyline.last()) else {
            return Err(GeomError::InvalidParameter {
                name: "polyline",
                value: 0.0,
                reason: "needs at least one point",
            });
        };
        let walk = self.prefix_walks(polyline)?.pop().unwrap_or_default();
        let mut seen = vec![false; self.triangles.len()];
        for &t in &walk {
            if std::mem::replace(&mut seen[t as usize], true) {
                return Err(GeomError::TetherWindsAround { triangle: t });
            }
        }
        let shp = self
            .shp_through(&walk, first, last)
            .ok_or(GeomError::InvalidGeometry {
                what: "tether walk not adjacent",
            })?;
        Ok((
            Sleeve {
                triangles: walk,
                start: first,
                end: last,
                shp_length_m: shp.length_m,
            },
            shp,
        ))
    }
}

impl Sleeve {
    /// The shortest homotopic path in this sleeve, with its intermediate anchors and SHP edges.
    pub fn shp(&self, btm: &Btm) -> Result<Shp> {
        btm.shp_through(&self.triangles, self.start, self.end)
            .ok_or(GeomError::InvalidGeometry {
                what: "sleeve triangles not adjacent",
            })
    }

    /// The sleeve's polygon border: every triangle edge not shared by consecutive triangles.
    pub fn border_edges(&self, btm: &Btm) -> Vec<[[f64; 2]; 2]> {
        let mut out = Vec::new();
        for (i, &t) in self.triangles.iter().enumerate() {
            let tri = btm.triangles[t as usize];
            for k in 0..3 {
                let u = btm.neighbors[t as usize][k];
                let adj = u != NO_TRIANGLE
                    && (i.checked_sub(1).map(|j| self.triangles[j]) == Some(u)
                        || self.triangles.get(i + 1) == Some(&u));
                if !adj {
                    out.push([
                        btm.points[tri[(k + 1) % 3] as usize],
                        btm.points[tri[(k + 2) % 3] as usize],
                    ]);
                }
            }
        }
        out
    }
}
