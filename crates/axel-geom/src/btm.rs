//! The boundary triangulated 2-manifold (BTM) of a region, its dual graph and point location
//! (thesis §4.5.4).
//!
//! Entry points: [`Btm`] (built by [`crate::Region::triangulate`]), [`Btm::locate`],
//! [`Btm::neighbors`]. May touch: [`crate::geom`] only.
//!
//! # Construction, and why this one
//! The thesis builds the BTM with de Berg et al.'s two sweeps: a partition of the polygon with
//! holes into y-monotone pieces (start/split/end/merge/regular vertices, a status of the edges
//! left of the interior, helpers), then the greedy stack triangulation of each piece. That is
//! what is implemented here — O(n log n), every vertex a polygon vertex, every region and hole
//! edge kept — followed by Lawson edge flips on the interior edges with the exact in-circle test,
//! which turn any triangulation of the polygon into its *constrained Delaunay triangulation*
//! (all constrained edges are boundary edges of a BTM). So the result has the CDT's well-shaped
//! triangles (the funnel, the sleeve search and the pictures all prefer them), it is checkable
//! against an independent CDT (spade, in the tests), and the sweep stays simple and robust:
//!
//! - the sweep order is lexicographic (y descending, then x ascending), so equal y-coordinates
//!   are ordinary; every turn is decided by Shewchuk's exact `orient2d` (no epsilon anywhere);
//! - collinear (flat) vertices are regular vertices for the partition; inside each monotone face
//!   they are taken out before the stack triangulation and put back afterwards by splitting the
//!   one triangle on their edge into a fan — so no zero-area triangle is ever formed;
//! - nearly touching holes are fine: only signs of exact determinants are used.

use crate::error::{GeomError, Result};
use crate::geom::{Pt, in_circle, orient};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A multiply-rotate hasher (the Fx hash of rustc) for the vertex-pair keys of the edge maps:
/// several times faster than SipHash there, and the keys are not attacker-chosen.
#[derive(Default)]
struct FxHasher(u64);

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u32(&mut self, i: u32) {
        self.write_u64(u64::from(i));
    }

    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x517c_c1b7_2722_0a95);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

type EdgeMap<V> = HashMap<(u32, u32), V, BuildHasherDefault<FxHasher>>;

/// No neighbour across this edge: a boundary (region or hole) edge.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Boundary triangulated 2-manifold (§4.5.4): triangles over the region's polygon vertices,
/// boundary edges exactly the region and hole edges; the dual graph is `neighbors`.
#[derive(Debug, Clone)]
pub struct Btm {
    pub(crate) points: Vec<Pt>,
    /// Ring of each vertex: 0 the outer boundary, `k ≥ 1` hole `k − 1`.
    pub(crate) vertex_ring: Vec<u32>,
    pub(crate) triangles: Vec<[u32; 3]>,
    /// `neighbors[t][i]`: the triangle across the edge opposite vertex `i`, or [`NO_TRIANGLE`].
    pub(crate) neighbors: Vec<[u32; 3]>,
    /// Obstacle id of each hole (index `k − 1` for ring `k`).
    pub(crate) hole_obstacle: Vec<Option<u32>>,
    /// Obstacle id of each vertex (border vertices of obstacles merged into the border too).
    pub(crate) vertex_obstacle: Vec<Option<u32>>,
    pub(crate) flips: usize,
}

impl Btm {
    /// Vertices (all polygon vertices of the region and its holes), metres.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Triangles as counter-clockwise vertex index triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Dual graph: for triangle `t`, the triangle across the edge opposite each of its vertices
    /// ([`NO_TRIANGLE`] on a boundary edge).
    pub fn neighbors(&self) -> &[[u32; 3]] {
        &self.neighbors
    }

    /// Ring of each vertex: `None` on the region's outer boundary, `Some(k)` on hole `k`.
    pub fn vertex_hole(&self, v: u32) -> Option<usize> {
        match self.vertex_ring.get(v as usize) {
            Some(0) | None => None,
            Some(&r) => Some(r as usize - 1),
        }
    }

    /// Number of holes (obstacles) of the triangulated region.
    pub fn hole_count(&self) -> usize {
        self.hole_obstacle.len()
    }

    /// Obstacle id of hole `k` (when the region was built from detected obstacles).
    pub fn hole_obstacle_id(&self, k: usize) -> Option<u32> {
        self.hole_obstacle.get(k).copied().flatten()
    }

    /// Obstacle id of vertex `v` (a hole's, or a border vertex of an obstacle merged into the
    /// border), `None` for a plain border vertex or an unknown one.
    pub fn vertex_obstacle_id(&self, v: u32) -> Option<u32> {
        self.vertex_obstacle.get(v as usize).copied().flatten()
    }

    /// Number of Lawson flips that turned the sweep triangulation into the CDT.
    pub fn flip_count(&self) -> usize {
        self.flips
    }

    /// Total area of the triangles, m².
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                tri_area(
                    self.points[t[0] as usize],
                    self.points[t[1] as usize],
                    self.points[t[2] as usize],
                )
            })
            .sum()
    }

    /// The triangle containing `p` (closed; the lowest index when on a shared edge), or `None`
    /// outside the region or inside a hole.
    pub fn locate(&self, p: [f64; 2]) -> Option<u32> {
        self.triangles
            .iter()
            .position(|t| {
                let [a, b, c] = t.map(|i| self.points[i as usize]);
                orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0
            })
            .map(|i| i as u32)
    }

    /// Corner points of triangle `t`.
    pub fn tri_pts(&self, t: u32) -> [Pt; 3] {
        self.triangles[t as usize].map(|i| self.points[i as usize])
    }
}

fn tri_area(a: Pt, b: Pt, c: Pt) -> f64 {
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

/// `p` comes before `q` in the sweep: higher y first, then lower x.
fn above(p: Pt, q: Pt) -> bool {
    p[1] > q[1] || (p[1] == q[1] && p[0] < q[0])
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Start,
    Split,
    End,
    Merge,
    Regular,
}

fn geometry_error(what: &'static str) -> GeomError {
    GeomError::InvalidGeometry { what }
}

/// Triangulates rings (ring 0 counter-clockwise outer boundary, others clockwise holes; simple,
/// pairwise disjoint, no repeated points) into a BTM.
/// `vertex_obstacle` holds the obstacle id of each vertex in ring order (may be empty).
pub(crate) fn triangulate_rings(
    rings: &[Vec<Pt>],
    mut vertex_obstacle: Vec<Option<u32>>,
) -> Result<Btm> {
    let n: usize = rings.iter().map(Vec::len).sum();
    let mut points = Vec::with_capacity(n);
    let mut vertex_ring = Vec::with_capacity(n);
    let mut next = vec![0u32; n];
    let mut prev = vec![0u32; n];
    for (r, ring) in rings.iter().enumerate() {
        if ring.len() < 3 {
            return Err(geometry_error("a ring with fewer than 3 vertices"));
        }
        let base = points.len();
        let m = ring.len();
        for (i, p) in ring.iter().enumerate() {
            points.push(*p);
            vertex_ring.push(r as u32);
            next[base + i] = (base + (i + 1) % m) as u32;
            prev[base + i] = (base + (i + m - 1) % m) as u32;
        }
    }
    vertex_obstacle.resize(n, None);
    let mut hole_obstacle = Vec::with_capacity(rings.len().saturating_sub(1));
    let mut base = rings.first().map_or(0, Vec::len);
    for ring in rings.iter().skip(1) {
        hole_obstacle.push(vertex_obstacle[base]);
        base += ring.len();
    }
    let diagonals = monotone_diagonals(&points, &next, &prev)?;
    let faces = trace_faces(&points, &next, &prev, &diagonals)?;
    let mut triangles = Vec::with_capacity(n + 2 * rings.len());
    for face in &faces {
        triangulate_monotone(&points, face, &mut triangles)?;
    }
    let mut neighbors = build_neighbors(&triangles)?;
    let flips = lawson_flips(&points, &mut triangles, &mut neighbors);
    Ok(Btm {
        points,
        vertex_ring,
        triangles,
        neighbors,
        hole_obstacle,
        vertex_obstacle,
        flips,
    })
}

/// de Berg's MakeMonotone: the diagonals that cut the polygon with holes into y-monotone pieces.
fn monotone_diagonals(points: &[Pt], next: &[u32], prev: &[u32]) -> Result<Vec<(u32, u32)>> {
    let n = points.len();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by(|&a, &b| {
        let (p, q) = (points[a as usize], points[b as usize]);
        q[1].total_cmp(&p[1]).then(p[0].total_cmp(&q[0]))
    });
    for w in order.windows(2) {
        if points[w[0] as usize] == points[w[1] as usize] {
            return Err(geometry_error("a repeated vertex"));
        }
    }
    let kind: Vec<Kind> = (0..n)
        .map(|v| {
            let (p, q, r) = (
                points[prev[v] as usize],
                points[v],
                points[next[v] as usize],
            );
            let o = orient(p, q, r);
            match (above(q, p), above(q, r)) {
                (true, true) if o > 0 => Kind::Start,
                (true, true) => Kind::Split,
                (false, false) if o > 0 => Kind::End,
                (false, false) => Kind::Merge,
                _ => Kind::Regular,
            }
        })
        .collect();
    // Status: edges (by start vertex, directed downward) left of the interior, west to east,
    // each with its helper.
    let mut status: Vec<(u32, u32)> = Vec::new();
    let mut diagonals = Vec::new();
    let left_of = |status: &[(u32, u32)], v: u32| -> usize {
        let p = points[v as usize];
        status.partition_point(|&(e, _)| {
            orient(points[e as usize], points[next[e as usize] as usize], p) > 0
        })
    };
    let find = |status: &[(u32, u32)], e: u32| status.iter().position(|&(s, _)| s == e);
    for &v in &order {
        let vi = v as usize;
        match kind[vi] {
            Kind::Start => {
                let k = left_of(&status, v);
                status.insert(k, (v, v));
            }
            Kind::End => {
                let k =
                    find(&status, prev[vi]).ok_or(geometry_error("status lost an edge (end)"))?;
                let h = status[k].1;
                if kind[h as usize] == Kind::Merge {
                    diagonals.push((v, h));
                }
                status.remove(k);
            }
            Kind::Split => {
                let k = left_of(&status, v);
                let j = k
                    .checked_sub(1)
                    .ok_or(geometry_error("no edge left of a split vertex"))?;
                diagonals.push((v, status[j].1));
                status[j].1 = v;
                status.insert(k, (v, v));
            }
            Kind::Merge => {
                let k =
                    find(&status, prev[vi]).ok_or(geometry_error("status lost an edge (merge)"))?;
                let h = status[k].1;
                if kind[h as usize] == Kind::Merge {
                    diagonals.push((v, h));
                }
                status.remove(k);
                let k = left_of(&status, v);
                let j = k
                    .checked_sub(1)
                    .ok_or(geometry_error("no edge left of a merge vertex"))?;
                let h = status[j].1;
                if kind[h as usize] == Kind::Merge {
                    diagonals.push((v, h));
                }
                status[j].1 = v;
            }
            Kind::Regular => {
                if above(points[prev[vi] as usize], points[vi]) {
                    let k = find(&status, prev[vi])
                        .ok_or(geometry_error("status lost an edge (regular)"))?;
                    let h = status[k].1;
                    if kind[h as usize] == Kind::Merge {
                        diagonals.push((v, h));
                    }
                    status.remove(k);
                    let k = left_of(&status, v);
                    status.insert(k, (v, v));
                } else {
                    let k = left_of(&status, v);
                    let j = k
                        .checked_sub(1)
                        .ok_or(geometry_error("no edge left of a regular vertex"))?;
                    let h = status[j].1;
                    if kind[h as usize] == Kind::Merge {
                        diagonals.push((v, h));
                    }
                    status[j].1 = v;
                }
            }
        }
    }
    Ok(diagonals)
}

/// Counter-clockwise angular order of direction `d` (exact): half-plane, then orientation.
fn angle_cmp(o: Pt, a: Pt, b: Pt) -> std::cmp::Ordering {
    use std::cmp::Ordering;
    // Upper half-plane (angle in [0, π)) first; comparisons of coordinates are exact.
    let half = |p: Pt| u8::from(!(p[1] > o[1] || (p[1] == o[1] && p[0] > o[0])));
    match half(a).cmp(&half(b)) {
        Ordering::Equal => match orient(o, a, b) {
            1 => Ordering::Less,
            -1 => Ordering::Greater,
            _ => Ordering::Equal,
        },
        other => other,
    }
}

/// The faces (vertex cycles, counter-clockwise) of the polygon cut by the diagonals.
fn trace_faces(
    points: &[Pt],
    next: &[u32],
    prev: &[u32],
    diagonals: &[(u32, u32)],
) -> Result<Vec<Vec<u32>>> {
    let n = points.len();
    let mut adj: Vec<Vec<u32>> = (0..n).map(|v| vec![next[v], prev[v]]).collect();
    for &(a, b) in diagonals {
        adj[a as usize].push(b);
        adj[b as usize].push(a);
    }
    for (v, list) in adj.iter_mut().enumerate() {
        if list.len() > 2 {
            let o = points[v];
            list.sort_by(|&a, &b| angle_cmp(o, points[a as usize], points[b as usize]));
        }
    }
    // visited[v][k]: half-edge v → adj[v][k] already on a face.
    let mut visited: Vec<Vec<bool>> = adj.iter().map(|l| vec![false; l.len()]).collect();
    let pos = |adj: &[Vec<u32>], v: u32, w: u32| adj[v as usize].iter().position(|&x| x == w);
    let mut faces = Vec::new();
    for v in 0..n as u32 {
        for k in 0..adj[v as usize].len() {
            let w = adj[v as usize][k];
            let interior = w == next[v as usize] || (w != prev[v as usize]);
            if !interior || visited[v as usize][k] {
                continue;
            }
            let mut face = Vec::new();
            let (mut a, mut ka) = (v, k);
            loop {
                if visited[a as usize][ka] {
                    break;
                }
                visited[a as usize][ka] = true;
                face.push(a);
                let b = adj[a as usize][ka];
                let list = &adj[b as usize];
                let kt = pos(&adj, b, a).ok_or(geometry_error("half-edge without twin"))?;
                let kn = (kt + list.len() - 1) % list.len();
                a = b;
                ka = kn;
                if face.len() > n + 1 {
                    return Err(geometry_error("a face that does not close"));
                }
            }
            if a != v {
                return Err(geometry_error("a face that does not close"));
            }
            faces.push(face);
        }
    }
    Ok(faces)
}

/// Triangulates one y-monotone face (counter-clockwise cycle), appending CCW triangles.
/// Flat vertices are removed first and put back as fans afterwards.
fn triangulate_monotone(points: &[Pt], face: &[u32], out: &mut Vec<[u32; 3]>) -> Result<()> {
    // 1. Take out flat vertices (angle π). A maximal run of them lies on the straight segment
    //    between the non-flat vertices at its ends, so all can be taken out at once.
    let m = face.len();
    let pt = |i: usize| points[face[i % m] as usize];
    let flat: Vec<bool> = (0..m)
        .map(|i| orient(pt(i + m - 1), pt(i), pt(i + 1)) == 0)
        .collect();
    let start = flat
        .iter()
        .position(|f| !f)
        .ok_or(geometry_error("a face with zero area"))?;
    let mut kept: Vec<u32> = Vec::with_capacity(m);
    let mut flat_after: Vec<Vec<u32>> = Vec::with_capacity(m); // flats after kept[i]
    for s in 0..m {
        let i = (start + s) % m;
        if flat[i] {
            if let Some(f) = flat_after.last_mut() {
                f.push(face[i]);
            }
        } else {
            kept.push(face[i]);
            flat_after.push(Vec::new());
        }
    }
    if kept.len() < 3 {
        return Err(geometry_error("a face with zero area"));
    }
    let base = out.len();
    stack_triangulate(points, &kept, out)?;
    // 3. Put the flat vertices back: split the triangle on each reduced edge into a fan.
    if flat_after.iter().any(|f| !f.is_empty()) {
        let mut edge_tri: EdgeMap<usize> = EdgeMap::default();
        for (i, t) in out.iter().enumerate().skip(base) {
            for k in 0..3 {
                edge_tri.insert((t[k], t[(k + 1) % 3]), i);
            }
        }
        let l = kept.len();
        for i in 0..l {
            if flat_after[i].is_empty() {
                continue;
            }
            let (a, b) = (kept[i], kept[(i + 1) % l]);
            let ti = *edge_tri
                .get(&(a, b))
                .ok_or(geometry_error("a face edge without triangle"))?;
            let t = out[ti];
            let k = (0..3)
                .find(|&k| t[k] == a && t[(k + 1) % 3] == b)
                .ok_or(geometry_error("edge lookup"))?;
            let c = t[(k + 2) % 3];
            let mut chain = vec![a];
            chain.extend_from_slice(&flat_after[i]);
            chain.push(b);
            let mut first = true;
            for w in chain.windows(2) {
                let tri = [w[0], w[1], c];
                let idx = if first {
                    out[ti] = tri;
                    first = false;
                    ti
                } else {
                    out.push(tri);
                    out.len() - 1
                };
                edge_tri.insert((w[0], w[1]), idx);
                edge_tri.insert((w[1], c), idx);
                edge_tri.insert((c, w[0]), idx);
            }
        }
    }
    Ok(())
}

/// de Berg's TriangulateMonotonePolygon on a face without flat vertices.
fn stack_triangulate(points: &[Pt], poly: &[u32], out: &mut Vec<[u32; 3]>) -> Result<()> {
    let n = poly.len();
    if n == 3 {
        out.push([poly[0], poly[1], poly[2]]);
        return Ok(());
    }
    let p = |v: u32| points[v as usize];
    let top = (0..n)
        .min_by(|&i, &j| {
            if above(p(poly[i]), p(poly[j])) {
                std::cmp::Ordering::Less
            } else {
                std::cmp::Ordering::Greater
            }
        })
        .unwrap_or(0);
    let bottom = (0..n)
        .min_by(|&i, &j| {
            if above(p(poly[j]), p(poly[i])) {
                std::cmp::Ordering::Less
            } else {
                std::cmp::Ordering::Greater
            }
        })
        .unwrap_or(0);
    // Left chain: counter-clockwise from top to bottom; right chain: bottom back to top.
    let mut left = Vec::new();
    let mut i = top;
    while i != bottom {
        left.push(poly[i]);
        i = (i + 1) % n;
    }
    let mut right = Vec::new();
    let mut i = (top + n - 1) % n;
    while i != bottom {
        right.push(poly[i]);
        i = (i + n - 1) % n;
    }
    // Merge both (each sorted top to bottom) into sweep order; `true` = left chain.
    let mut u: Vec<(u32, bool)> = Vec::with_capacity(n);
    let (mut a, mut b) = (0, 0);
    while a < left.len() || b < right.len() {
        let take_left = b >= right.len() || (a < left.len() && above(p(left[a]), p(right[b])));
        if take_left {
            u.push((left[a], true));
            a += 1;
        } else {
            u.push((right[b], false));
            b += 1;
        }
    }
    u.push((poly[bottom], false));
    let mut emit = |a: u32, b: u32, c: u32| -> Result<()> {
        match orient(p(a), p(b), p(c)) {
            1 => out.push([a, b, c]),
            -1 => out.push([a, c, b]),
            _ => return Err(geometry_error("a degenerate triangle in a monotone piece")),
        }
        Ok(())
    };
    let mut stack: Vec<(u32, bool)> = vec![u[0], u[1]];
    for j in 2..n - 1 {
        let (vj, lj) = u[j];
        let top_side = stack.last().map_or(lj, |s| s.1);
        if top_side == lj {
            let mut t = stack.pop().ok_or(geometry_error("empty stack"))?;
            while let Some(&s) = stack.last() {
                let visible = if lj {
                    orient(p(s.0), p(t.0), p(vj)) > 0
                } else {
                    orient(p(vj), p(t.0), p(s.0)) > 0
                };
                if !visible {
                    break;
                }
                emit(s.0, t.0, vj)?;
                t = s;
                stack.pop();
            }
            stack.push(t);
            stack.push(u[j]);
        } else {
            for w in stack.windows(2) {
                emit(vj, w[0].0, w[1].0)?;
            }
            stack.clear();
            stack.push(u[j - 1]);
            stack.push(u[j]);
        }
    }
    let vn = u[n - 1].0;
    for w in stack.windows(2) {
        emit(vn, w[0].0, w[1].0)?;
    }
    Ok(())
}

/// Dual graph: the neighbour across the edge opposite each vertex.
fn build_neighbors(triangles: &[[u32; 3]]) -> Result<Vec<[u32; 3]>> {
    let mut nb = vec![[NO_TRIANGLE; 3]; triangles.len()];
    let mut open: EdgeMap<(u32, u8)> =
        EdgeMap::with_capacity_and_hasher(triangles.len() * 2, BuildHasherDefault::default());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            if let Some((u, ku)) = open.remove(&(b, a)) {
                nb[t][k] = u;
                nb[u as usize][ku as usize] = t as u32;
            } else if open.insert((a, b), (t as u32, k as u8)).is_some() {
                return Err(geometry_error("an edge used twice in the same direction"));
            }
        }
    }
    Ok(nb)
}

/// Lawson flips of the interior edges until every one is locally Delaunay (exact in-circle).
fn lawson_flips(points: &[Pt], tris: &mut [[u32; 3]], nb: &mut [[u32; 3]]) -> usize {
    let mut stack: Vec<(u32, u8)> = Vec::with_capacity(tris.len() * 3);
    for (t, nbt) in nb.iter().enumerate() {
        for k in 0..3u8 {
            let u = nbt[k as usize];
            if u != NO_TRIANGLE && (t as u32) < u {
                stack.push((t as u32, k));
            }
        }
    }
    lawson_flips_from(points, tris, nb, stack)
}

/// Lawson flips starting from the edges on `stack` (triangle, edge opposite vertex `k`): every
/// flip pushes the four edges around it, so when the edges not on the stack are already locally
/// Delaunay (a local update, [`crate::btm_update`]) the result is the CDT all the same.
pub(crate) fn lawson_flips_from(
    points: &[Pt],
    tris: &mut [[u32; 3]],
    nb: &mut [[u32; 3]],
    mut stack: Vec<(u32, u8)>,
) -> usize {
    let p = |v: u32| points[v as usize];
    let mut flips = 0;
    while let Some((t, k)) = stack.pop() {
        let u = nb[t as usize][k as usize];
        if u == NO_TRIANGLE {
            continue;
        }
        let tt = tris[t as usize];
        let pv = tt[k as usize];
        let a = tt[(k as usize + 1) % 3];
        let b = tt[(k as usize + 2) % 3];
        let tu = tris[u as usize];
        let Some(ku) = (0..3).find(|&i| nb[u as usize][i] == t) else {
            continue;
        };
        let q = tu[ku];
        if in_circle(p(pv), p(a), p(b), p(q)) <= 0 {
            continue;
        }
        // t = [p, a, b], u = [q, b, a] → t = [p, a, q], u = [q, b, p].
        let nt_a = nb[t as usize][(k as usize + 1) % 3]; // across (b, p)
        let nt_b = nb[t as usize][(k as usize + 2) % 3]; // across (p, a)
        // In u = [q, b, a] (rotated at ku): vertex b at ku+1, a at ku+2.
        let nu_b = nb[u as usize][(ku + 1) % 3]; // across (a, q)
        let nu_a = nb[u as usize][(ku + 2) % 3]; // across (q, b)
        tris[t as usize] = [pv, a, q];
        nb[t as usize] = [nu_b, u, nt_b];
        tris[u as usize] = [q, b, pv];
        nb[u as usize] = [nt_a, t, nu_a];
        if nt_a != NO_TRIANGLE {
            for s in &mut nb[nt_a as usize] {
                if *s == t {
                    *s = u;
                }
            }
        }
        if nu_b != NO_TRIANGLE {
            for s in &mut nb[nu_b as usize] {
                if *s == u {
                    *s = t;
                }
            }
        }
        flips += 1;
        stack.push((t, 0));
        stack.push((t, 2));
        stack.push((u, 0));
        stack.push((u, 2));
    }
    flips
}

#[cfg(test)]
#[path = "btm_tests.rs"]
mod tests;
