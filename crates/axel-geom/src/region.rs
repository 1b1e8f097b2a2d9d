//! The tether-demand region: a polygon in metres with the positive obstacles inside it as holes
//! (thesis §4.5.1, §4.7), cleaned so that it can be triangulated.
//!
//! Entry points: [`Region::new`], [`Region::with_obstacle_ids`], [`Region::between_rows`],
//! [`Region::triangulate`] → [`crate::Btm`]; what was changed is counted in [`RegionReport`].
//! May touch: [`crate::geom`], [`crate::btm`].
//!
//! Cleaning, in order (each step said and counted in the report):
//! 1. rings lose repeated consecutive points; rings with fewer than 3 distinct points or zero
//!    area are dropped (degenerate); holes smaller than `min_hole_area_m2` are dropped;
//! 2. a self-intersecting (or self-touching) hole outline is replaced by its convex hull;
//! 3. holes closer than `min_gap_m` to one another (0: touching or overlapping, decided exactly)
//!    are merged into the convex hull of the group, repeated until the holes are pairwise apart
//!    — the taut tether only ever touches hull vertices of such a cluster from outside, and no
//!    tether fits between touching obstacles;
//! 4. holes entirely outside the outer polygon are dropped;
//! 5. holes crossing (or within `min_gap_m` of) the border are merged into the border: the
//!    border then runs around the part of the hole's convex hull inside the region (for an
//!    axis-aligned rectangular region, the region of [`Region::between_rows`]). An obstacle that
//!    cuts the region into two is an error ([`GeomError::ObstacleSplitsRegion`]).

use crate::btm::{Btm, triangulate_rings};
use crate::error::{GeomError, Result};
use crate::geom::{
    Pt, bbox, convex_hull, on_segment_collinear, orient, point_in_polygon, seg_seg_distance,
    segments_intersect, signed_area,
};

/// Options of region cleaning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionOptions {
    /// Holes with a smaller area are dropped, m².
    pub min_hole_area_m2: f64,
    /// Holes closer than this to each other or to the border are merged, m (0: only touching).
    pub min_gap_m: f64,
}

impl Default for RegionOptions {
    fn default() -> Self {
        Self {
            min_hole_area_m2: 0.0,
            min_gap_m: 0.0,
        }
    }
}

/// What region cleaning changed: counts of dropped, repaired and merged holes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct RegionReport {
    /// Holes given.
    pub holes_given: usize,
    /// Holes dropped for fewer than 3 distinct points or zero area.
    pub dropped_degenerate: usize,
    /// Holes dropped as smaller than `min_hole_area_m2`.
    pub dropped_small: usize,
    /// Holes dropped as entirely outside the region.
    pub dropped_outside: usize,
    /// Self-intersecting hole outlines replaced by their convex hulls.
    pub repaired_self_intersecting: usize,
    /// Groups of touching/overlapping (or closer than `min_gap_m`) holes merged into one.
    pub merged_groups: usize,
    /// Holes that went into those groups.
    pub holes_merged: usize,
    /// Holes merged into the region's border.
    pub merged_into_border: usize,
    /// Holes of the final region.
    pub holes_kept: usize,
    /// Traced regions: free cells closed where two tether holes touch diagonally (the tether
    /// cannot pass between them; closing one free cell keeps every ring simple).
    pub pinch_cells_closed: usize,
    /// Traced regions: free cells of the anchor's component.
    pub free_cells: usize,
    /// Traced regions: ring vertices along the cell edges, and kept after simplification.
    pub vertices_traced: usize,
    /// See `vertices_traced`.
    pub vertices_kept: usize,
}

/// Region (§4.5.1): the tether-demand polygon with the positive obstacles inside as holes.
#[derive(Debug, Clone)]
pub struct Region {
    outer: Vec<Pt>,
    outer_obstacle: Vec<Option<u32>>,
    holes: Vec<Vec<Pt>>,
    hole_obstacle: Vec<Option<u32>>,
    /// Obstacle id at each hole vertex (a traced hole may join several obstacles).
    hole_vertex_obstacle: Vec<Vec<Option<u32>>>,
    report: RegionReport,
}

struct Hole {
    pts: Vec<Pt>,
    id: Option<u32>,
    bb: [f64; 4],
}

impl Hole {
    fn new(pts: Vec<Pt>, id: Option<u32>) -> Self {
        let bb = bbox(&pts);
        Self { pts, id, bb }
    }
}

impl Region {
    /// A region from an outer polygon and hole polygons (any orientation), metres.
    pub fn new(outer: &[[f64; 2]], holes: Vec<Vec<[f64; 2]>>, opts: RegionOptions) -> Result<Self> {
        Self::build(outer, holes.into_iter().map(|h| (None, h)).collect(), opts)
    }

    /// A region whose holes carry obstacle ids (reported with the intermediate anchors).
    pub fn with_obstacle_ids(
        outer: &[[f64; 2]],
        holes: Vec<(u32, Vec<[f64; 2]>)>,
        opts: RegionOptions,
    ) -> Result<Self> {
        Self::build(
            outer,
            holes.into_iter().map(|(id, h)| (Some(id), h)).collect(),
            opts,
        )
    }

    /// The rectangle `x ∈ [x_min, x_max]`, `y ∈ [y_top, y_bottom]` (the rows between the anchor's
    /// and the goal's) with the obstacles given (crossing ones merged into the border).
    pub fn between_rows(
        x_min: f64,
        x_max: f64,
        y_top: f64,
        y_bottom: f64,
        holes: Vec<(u32, Vec<[f64; 2]>)>,
        opts: RegionOptions,
    ) -> Result<Self> {
        for (name, v) in [
            ("x_min", x_min),
            ("x_max", x_max),
            ("y_top", y_top),
            ("y_bottom", y_bottom),
        ] {
            if !v.is_finite() {
                return Err(GeomError::InvalidParameter {
                    name,
                    value: v,
                    reason: "must be finite",
                });
            }
        }
        if x_max <= x_min {
            return Err(GeomError::InvalidParameter {
                name: "x_max",
                value: x_max,
                reason: "must exceed x_min",
            });
        }
        if y_bottom <= y_top {
            return Err(GeomError::InvalidParameter {
                name: "y_bottom",
                value: y_bottom,
                reason: "must exceed y_top",
            });
        }
        let outer = vec![
            [x_min, y_top],
            [x_max, y_top],
            [x_max, y_bottom],
            [x_min, y_bottom],
        ];
        Self::with_obstacle_ids(&outer, holes, opts)
    }

    /// The outer boundary, counter-clockwise.
    pub fn outer(&self) -> &[[f64; 2]] {
        &self.outer
    }

    /// The holes, clockwise.
    pub fn holes(&self) -> &[Vec<[f64; 2]>] {
        &self.holes
    }

    /// Obstacle id of each hole, when known.
    pub fn hole_obstacle_ids(&self) -> &[Option<u32>] {
        &self.hole_obstacle
    }

    /// What cleaning changed.
    pub fn report(&self) -> RegionReport {
        self.report
    }

    /// Area of the region minus its holes, m².
    pub fn area(&self) -> f64 {
        signed_area(&self.outer) + self.holes.iter().map(|h| signed_area(h)).sum::<f64>()
    }

    /// The boundary triangulated 2-manifold of the region (§4.5.4).
    pub fn triangulate(&self) -> Result<Btm> {
        let mut rings = Vec::with_capacity(self.holes.len() + 1);
        rings.push(self.outer.clone());
        rings.extend(self.holes.iter().cloned());
        let mut ids = self.outer_obstacle.clone();
        for v in &self.hole_vertex_obstacle {
            ids.extend(v.iter().copied());
        }
        triangulate_rings(&rings, ids)
    }

    /// A region from rings already clean (simple, pairwise disjoint, the outer one
    /// counter-clockwise and the holes clockwise, as axel-plan's `free_region` traces them),
    /// with the obstacle id at every vertex; nothing is merged or repaired.
    pub fn from_clean_rings(
        outer: Vec<Pt>,
        outer_obstacle: Vec<Option<u32>>,
        holes: Vec<(Vec<Pt>, Vec<Option<u32>>)>,
        report: RegionReport,
    ) -> Self {
        let hole_obstacle = holes
            .iter()
            .map(|(_, ids)| ids.iter().flatten().copied().min())
            .collect();
        let (holes, hole_vertex_obstacle) = holes.into_iter().unzip();
        Self {
            outer,
            outer_obstacle,
            holes,
            hole_obstacle,
            hole_vertex_obstacle,
            report,
        }
    }

    fn build(
        outer: &[Pt],
        holes: Vec<(Option<u32>, Vec<Pt>)>,
        opts: RegionOptions,
    ) -> Result<Self> {
        for (name, v) in [
            ("min_hole_area_m2", opts.min_hole_area_m2),
            ("min_gap_m", opts.min_gap_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(GeomError::InvalidParameter {
                    name,
                    value: v,
                    reason: "must be finite and ≥ 0",
                });
            }
        }
        let mut report = RegionReport {
            holes_given: holes.len(),
            ..RegionReport::default()
        };
        let mut outer = clean_ring(outer, "outer")?.ok_or(GeomError::InvalidPolygon {
            which: "outer".into(),
            reason: "fewer than 3 distinct points or zero area",
        })?;
        if !ring_is_simple(&outer) {
            return Err(GeomError::InvalidPolygon {
                which: "outer".into(),
                reason: "self-intersecting",
            });
        }
        if signed_area(&outer) < 0.0 {
            outer.reverse();
        }
        // 1–2: clean, drop, repair.
        let mut list: Vec<Hole> = Vec::with_capacity(holes.len());
        for (i, (id, h)) in holes.into_iter().enumerate() {
            let Some(mut pts) = clean_ring(&h, &format!("hole {i}"))? else {
                report.dropped_degenerate += 1;
                continue;
            };
            if signed_area(&pts).abs() < opts.min_hole_area_m2 {
                report.dropped_small += 1;
                continue;
            }
            if !ring_is_simple(&pts) {
                pts = convex_hull(&pts);
                report.repaired_self_intersecting += 1;
            }
            list.push(Hole::new(pts, id));
        }
        // 3: merge close holes.
        merge_close(&mut list, opts.min_gap_m, &mut report);
        // 4–5: inside / outside / border.
        let mut inside = Vec::new();
        let mut border = Vec::new();
        for h in list {
            if rings_close(&h.pts, &outer, opts.min_gap_m) {
                border.push(h);
            } else if point_in_polygon(&outer, h.pts[0]) > 0 {
                inside.push(h);
            } else if point_in_polygon(&h.pts, outer[0]) > 0 {
                return Err(GeomError::ObstacleSplitsRegion { hole: inside.len() });
            } else {
                report.dropped_outside += 1;
            }
        }
        let mut outer_obstacle = vec![None; outer.len()];
        if !border.is_empty() {
            let rect = axis_rect(&outer).ok_or(GeomError::InvalidPolygon {
                which: "outer".into(),
                reason: "obstacles cross the border of a region that is not an axis-aligned rectangle",
            })?;
            report.merged_into_border = border.len();
            (outer, outer_obstacle) =
                merge_into_border(rect, border, &mut inside, opts.min_gap_m, &mut report)?;
        }
        let mut holes = Vec::with_capacity(inside.len());
        let mut hole_obstacle = Vec::with_capacity(inside.len());
        let mut hole_vertex_obstacle = Vec::with_capacity(inside.len());
        for mut h in inside {
            if signed_area(&h.pts) > 0.0 {
                h.pts.reverse();
            }
            hole_vertex_obstacle.push(vec![h.id; h.pts.len()]);
            holes.push(h.pts);
            hole_obstacle.push(h.id);
        }
        report.holes_kept = holes.len();
        Ok(Self {
            outer,
            outer_obstacle,
            holes,
            hole_obstacle,
            hole_vertex_obstacle,
            report,
        })
    }
}

/// Removes repeated consecutive points; `None` for fewer than 3 distinct points or zero area.
fn clean_ring(ring: &[Pt], which: &str) -> Result<Option<Vec<Pt>>> {
    if ring.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(GeomError::InvalidPolygon {
            which: which.into(),
            reason: "a coordinate that is not finite",
        });
    }
    let mut out: Vec<Pt> = Vec::with_capacity(ring.len());
    for &p in ring {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    if out.len() < 3 || signed_area(&out) == 0.0 {
        return Ok(None);
    }
    Ok(Some(out))
}

/// Whether a ring is simple: no two edges meet except consecutive ones at their shared vertex.
pub(crate) fn ring_is_simple(ring: &[Pt]) -> bool {
    let n = ring.len();
    let mut edges: Vec<(f64, f64, usize)> = (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            (a[0].min(b[0]), a[0].max(b[0]), i)
        })
        .collect();
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, &(_, hi, i)) in edges.iter().enumerate() {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        for &(lo2, _, j) in &edges[k + 1..] {
            if lo2 > hi {
                break;
            }
            let (c, d) = (ring[j], ring[(j + 1) % n]);
            if (i + 1) % n == j || (j + 1) % n == i {
                // Consecutive: they must not fold back onto each other.
                let (p, q, r) = if (i + 1) % n == j {
                    (a, b, d)
                } else {
                    (c, d, b)
                };
                if orient(p, q, r) == 0
                    && (on_segment_collinear(p, q, r) || on_segment_collinear(q, r, p))
                {
                    return false;
                }
                if n == 3 {
                    continue;
                }
                continue;
            }
            if segments_intersect(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

/// Whether two rings come within `gap` of each other (touching, crossing or nested when 0).
fn rings_close(a: &[Pt], b: &[Pt], gap: f64) -> bool {
    let (ba, bb) = (bbox(a), bbox(b));
    if ba[0] > bb[2] + gap || bb[0] > ba[2] + gap || ba[1] > bb[3] + gap || bb[1] > ba[3] + gap {
        return false;
    }
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        let (p, q) = (a[i], a[(i + 1) % na]);
        let e = [
            p[0].min(q[0]) - gap,
            p[1].min(q[1]) - gap,
            p[0].max(q[0]) + gap,
            p[1].max(q[1]) + gap,
        ];
        for j in 0..nb {
            let (r, s) = (b[j], b[(j + 1) % nb]);
            if r[0].max(s[0]) < e[0]
                || r[0].min(s[0]) > e[2]
                || r[1].max(s[1]) < e[1]
                || r[1].min(s[1]) > e[3]
            {
                continue;
            }
            let hit = if gap == 0.0 {
                segments_intersect(p, q, r, s)
            } else {
                seg_seg_distance(p, q, r, s) <= gap
            };
            if hit {
                return true;
            }
        }
    }
    false
}

/// Whether `a` lies inside `b` or `b` inside `a` (rings known not to cross).
fn nested(a: &[Pt], b: &[Pt]) -> bool {
    point_in_polygon(b, a[0]) >= 0 || point_in_polygon(a, b[0]) >= 0
}

/// Merges holes closer than `gap` (or nested) into convex hulls until they are pairwise apart.
fn merge_close(list: &mut Vec<Hole>, gap: f64, report: &mut RegionReport) {
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    loop {
        let n = list.len();
        let mut parent: Vec<usize> = (0..n).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| list[a].bb[0].total_cmp(&list[b].bb[0]));
        let mut any = false;
        for (k, &i) in order.iter().enumerate() {
            for &j in &order[k + 1..] {
                if list[j].bb[0] > list[i].bb[2] + gap {
                    break;
                }
                let (a, b) = (&list[i], &list[j]);
                if a.bb[1] > b.bb[3] + gap || b.bb[1] > a.bb[3] + gap {
                    continue;
                }
                if rings_close(&a.pts, &b.pts, gap) || nested(&a.pts, &b.pts) {
                    let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                    if ri != rj {
                        parent[ri] = rj;
                        any = true;
                    }
                }
            }
        }
        if !any {
            return;
        }
        let mut groups: Vec<Vec<usize>> = vec![Vec::new(); n];
        for i in 0..n {
            let r = find(&mut parent, i);
            groups[r].push(i);
        }
        let old = std::mem::take(list);
        let mut slots: Vec<Option<Hole>> = old.into_iter().map(Some).collect();
        for g in groups.into_iter().filter(|g| !g.is_empty()) {
            if g.len() == 1 {
                if let Some(h) = slots[g[0]].take() {
                    list.push(h);
                }
                continue;
            }
            report.merged_groups += 1;
            report.holes_merged += g.len();
            let mut pts = Vec::new();
            let mut id = None::<u32>;
            for i in g {
                if let Some(h) = slots[i].take() {
                    pts.extend(h.pts);
                    id = match (id, h.id) {
                        (Some(a), Some(b)) => Some(a.min(b)),
                        (a, b) => a.or(b),
                    };
                }
            }
            list.push(Hole::new(convex_hull(&pts), id));
        }
    }
}

/// `[x0, y0, x1, y1]` when the ring is an axis-aligned rectangle (possibly with collinear points).
fn axis_rect(ring: &[Pt]) -> Option<[f64; 4]> {
    let b = bbox(ring);
    let on = |p: &Pt| p[0] == b[0] || p[0] == b[2] || p[1] == b[1] || p[1] == b[3];
    let area = (b[2] - b[0]) * (b[3] - b[1]);
    (ring.iter().all(on) && (signed_area(ring) - area).abs() <= 1e-12 * area).then_some(b)
}

/// Sutherland–Hodgman clip of a convex polygon to a rectangle (exact coordinates on the sides).
fn clip_to_rect(poly: &[Pt], r: [f64; 4]) -> Vec<Pt> {
    let mut cur = poly.to_vec();
    for side in 0..4 {
        let inside = |p: Pt| match side {
            0 => p[0] >= r[0],
            1 => p[0] <= r[2],
            2 => p[1] >= r[1],
            _ => p[1] <= r[3],
        };
        let cut = |a: Pt, b: Pt| -> Pt {
            match side {
                0 | 1 => {
                    let x = if side == 0 { r[0] } else { r[2] };
                    let t = (x - a[0]) / (b[0] - a[0]);
                    [x, (a[1] + t * (b[1] - a[1])).clamp(r[1], r[3])]
                }
                _ => {
                    let y = if side == 2 { r[1] } else { r[3] };
                    let t = (y - a[1]) / (b[1] - a[1]);
                    [(a[0] + t * (b[0] - a[0])).clamp(r[0], r[2]), y]
                }
            }
        };
        let n = cur.len();
        let mut out = Vec::with_capacity(n + 2);
        for i in 0..n {
            let (a, b) = (cur[i], cur[(i + 1) % n]);
            match (inside(a), inside(b)) {
                (true, true) => out.push(b),
                (true, false) => out.push(cut(a, b)),
                (false, true) => {
                    out.push(cut(a, b));
                    out.push(b);
                }
                (false, false) => {}
            }
        }
        cur = out;
        if cur.is_empty() {
            break;
        }
    }
    convex_hull(&cur)
}

/// The convex piece of a border hole inside the rectangle, pushed across the border it nears.
fn border_piece(pts: &[Pt], r: [f64; 4], gap: f64) -> Vec<Pt> {
    let scale = r.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let delta = gap.max(1e-6 * scale);
    let mut all = pts.to_vec();
    for p in pts {
        if p[0] - r[0] <= gap {
            all.push([r[0] - delta, p[1]]);
        }
        if r[2] - p[0] <= gap {
            all.push([r[2] + delta, p[1]]);
        }
        if p[1] - r[1] <= gap {
            all.push([p[0], r[1] - delta]);
        }
        if r[3] - p[1] <= gap {
            all.push([p[0], r[3] + delta]);
        }
    }
    clip_to_rect(&convex_hull(&all), r)
}

/// Arc-length position of a point on the rectangle's border, counter-clockwise from (x0, y0).
fn border_s(p: Pt, r: [f64; 4]) -> Option<f64> {
    let (w, h) = (r[2] - r[0], r[3] - r[1]);
    if p[1] == r[1] && p[0] < r[2] {
        Some(p[0] - r[0])
    } else if p[0] == r[2] && p[1] < r[3] {
        Some(w + (p[1] - r[1]))
    } else if p[1] == r[3] && p[0] > r[0] {
        Some(w + h + (r[2] - p[0]))
    } else if p[0] == r[0] && p[1] > r[1] {
        Some(2.0 * w + h + (r[3] - p[1]))
    } else {
        None
    }
}

fn on_common_side(a: Pt, b: Pt, r: [f64; 4]) -> bool {
    (a[0] == r[0] && b[0] == r[0])
        || (a[0] == r[2] && b[0] == r[2])
        || (a[1] == r[1] && b[1] == r[1])
        || (a[1] == r[3] && b[1] == r[3])
}

/// Builds the border of the rectangle minus the border pieces (merging pieces that come close to
/// each other or to interior holes first).
///
/// Long (about 135 lines) on purpose: one walk round the rectangle's border, which orders the
/// pieces by their arc position, merges overlapping arcs and splices each piece's inner chain
/// into the ring as it passes; the order and the splicing share the walk's state.
fn merge_into_border(
    r: [f64; 4],
    mut border: Vec<Hole>,
    inside: &mut Vec<Hole>,
    gap: f64,
    report: &mut RegionReport,
) -> Result<(Vec<Pt>, Vec<Option<u32>>)> {
    // Pieces; merge pieces that come close to each other or to interior holes.
    let pieces = loop {
        let pieces: Vec<Vec<Pt>> = border
            .iter()
            .map(|h| border_piece(&h.pts, r, gap))
            .collect();
        let mut merged = false;
        'outer: for i in 0..pieces.len() {
            for j in i + 1..pieces.len() {
                if rings_close(&pieces[i], &pieces[j], gap) || nested(&pieces[i], &pieces[j]) {
                    let b = border.swap_remove(j);
                    let a = &mut border[i];
                    a.pts.extend(b.pts);
                    a.pts = convex_hull(&a.pts);
                    a.id = a.id.or(b.id);
                    merged = true;
                    break 'outer;
                }
            }
            if let Some(k) = inside
                .iter()
                .position(|h| rings_close(&h.pts, &pieces[i], gap) || nested(&h.pts, &pieces[i]))
            {
                let b = inside.swap_remove(k);
                report.merged_into_border += 1;
                let a = &mut border[i];
                a.pts.extend(b.pts);
                a.pts = convex_hull(&a.pts);
                a.id = a.id.or(b.id);
                merged = true;
                break;
            }
        }
        if !merged {
            break pieces;
        }
    };
    let (w, h) = (r[2] - r[0], r[3] - r[1]);
    let perimeter = 2.0 * (w + h);
    // Arcs: (s_a, len, chain A..B, id).
    let mut arcs: Vec<(f64, f64, Vec<Pt>, Option<u32>)> = Vec::new();
    for (k, p) in pieces.iter().enumerate() {
        let n = p.len();
        if n < 3 {
            continue;
        }
        let is_border: Vec<bool> = (0..n)
            .map(|i| on_common_side(p[i], p[(i + 1) % n], r))
            .collect();
        let runs = (0..n)
            .filter(|&i| is_border[i] && !is_border[(i + n - 1) % n])
            .count();
        if runs != 1 {
            if is_border.iter().all(|&b| b) {
                return Err(GeomError::ObstacleSplitsRegion { hole: k });
            }
            if runs > 1 {
                return Err(GeomError::ObstacleSplitsRegion { hole: k });
            }
            continue;
        }
        let a = (0..n)
            .find(|&i| is_border[i] && !is_border[(i + n - 1) % n])
            .unwrap_or(0);
        let mut b = a;
        while is_border[b] {
            b = (b + 1) % n;
        }
        // Chain: from A = p[a] clockwise around the piece to B = p[b].
        let mut chain = Vec::new();
        let mut i = a;
        loop {
            chain.push(p[i]);
            if i == b {
                break;
            }
            i = (i + n - 1) % n;
        }
        let (Some(sa), Some(sb)) = (border_s(p[a], r), border_s(p[b], r)) else {
            return Err(GeomError::InvalidGeometry {
                what: "a border piece off the border",
            });
        };
        let len = (sb - sa).rem_euclid(perimeter);
        arcs.push((sa, len, chain, border[k].id));
    }
    let corners = [[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
    let Some(first) = arcs.first() else {
        return Ok((corners.to_vec(), vec![None; 4]));
    };
    let s0 = (first.0 + first.1).rem_euclid(perimeter);
    let rel = |s: f64| (s - s0).rem_euclid(perimeter);
    let mut items: Vec<(f64, f64, usize)> = arcs
        .iter()
        .enumerate()
        .map(|(i, a)| (rel(a.0), a.1, i))
        .collect();
    if let Some(x) = items.first_mut() {
        x.0 = perimeter - x.1;
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut corner_s: Vec<(f64, Pt)> = corners
        .iter()
        .map(|&c| (rel(border_s(c, r).unwrap_or(0.0)), c))
        .collect();
    corner_s.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let mut ids = Vec::new();
    let mut cur = 0.0;
    for &(sa, len, i) in &items {
        if sa < cur {
            return Err(GeomError::InvalidGeometry {
                what: "border obstacles overlap",
            });
        }
        for &(cs, c) in &corner_s {
            if cs > cur && cs < sa {
                out.push(c);
                ids.push(None);
            }
        }
        for &q in &arcs[i].2 {
            out.push(q);
            ids.push(arcs[i].3);
        }
        cur = sa + len;
    }
    Ok((out, ids))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sq(x: f64, y: f64, s: f64) -> Vec<Pt> {
        vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]]
    }

    #[test]
    fn drops_small_and_outside_and_merges_touching() {
        let holes = vec![
            sq(1., 1., 1.),
            sq(2., 1., 1.),
            sq(5., 5., 0.1),
            sq(20., 20., 1.),
            sq(6., 1., 1.),
        ];
        let r = Region::new(
            &sq(0., 0., 10.),
            holes,
            RegionOptions {
                min_hole_area_m2: 0.05,
                min_gap_m: 0.0,
            },
        )
        .unwrap();
        let rep = r.report();
        assert_eq!(rep.dropped_outside, 1);
        assert_eq!(rep.dropped_small, 1);
        assert_eq!((rep.merged_groups, rep.holes_merged), (1, 2));
        assert_eq!(rep.holes_kept, 2);
        assert!((r.area() - (100.0 - 2.0 - 1.0)).abs() < 1e-9);
        let r = Region::new(
            &sq(0., 0., 10.),
            vec![sq(5., 5., 0.1)],
            RegionOptions::default(),
        )
        .unwrap();
        assert_eq!(r.report().dropped_small, 0);
        assert!((r.area() - (100.0 - 0.01)).abs() < 1e-9);
    }

    #[test]
    fn border_crossing_hole_becomes_a_notch() {
        let r = Region::between_rows(
            0.,
            10.,
            0.,
            10.,
            vec![(7, sq(4., -1., 2.)), (8, sq(-1., 4., 2.))],
            RegionOptions::default(),
        )
        .unwrap();
        assert_eq!(r.report().merged_into_border, 2);
        assert_eq!(r.holes().len(), 0);
        assert!(
            (r.area() - (100.0 - 2.0 - 2.0)).abs() < 1e-6,
            "{}",
            r.area()
        );
        assert!(ring_is_simple(r.outer()));
        let btm = r.triangulate().unwrap();
        assert!((btm.area() - r.area()).abs() < 1e-9);
    }

    #[test]
    fn touching_the_border_at_a_point_merges() {
        let tri = vec![[5., 0.], [6., 1.], [4., 1.]];
        let r = Region::between_rows(0., 10., 0., 10., vec![(1, tri)], RegionOptions::default())
            .unwrap();
        assert_eq!(r.report().merged_into_border, 1);
        assert!(ring_is_simple(r.outer()));
        r.triangulate().unwrap();
    }

    #[test]
    fn spanning_obstacle_is_an_error() {
        let e = Region::between_rows(
            0.,
            10.,
            0.,
            10.,
            vec![(1, vec![[-1., 4.], [11., 4.], [11., 5.], [-1., 5.]])],
            RegionOptions::default(),
        );
        assert!(matches!(e, Err(GeomError::ObstacleSplitsRegion { .. })));
    }
}
