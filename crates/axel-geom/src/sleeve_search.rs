//! Sleeves enumerated best first by the length of their shortest path (an A* over simple paths
//! of the dual graph), with the filters a caller may add (SHP segments, last tether vertices,
//! a length cap) and the search's counts.
//!
//! Entry points: [`Btm::sleeves`], [`Btm::sleeves_with`] → [`SleeveSearch`] (an iterator of
//! [`Sleeve`]), [`SleeveSearchOptions`], [`SearchStatus`].
//! May touch: [`crate::btm`], `crate::funnel`, [`crate::geom`], [`crate::sleeve`] (the
//! sleeve it yields).
//!
//! # The search
//! A sleeve is the chain of triangles of a simple path in the dual graph from the anchor's
//! triangle to the goal's. The search is A* over such paths. Two reductions keep it small:
//! triangles in dead-end subtrees of the dual graph (no simple path from anchor to goal can enter
//! them) are pruned, and chains of degree-2 triangles (corridors) are walked in one step, so a
//! search node sits at a junction triangle (three live neighbours) and carries the funnel of its
//! partial sleeve. Its key is a lower bound on the SHP length of every completion: the apex's
//! geodesic distance plus the shortest apex → portal → goal polyline. The key never decreases
//! along a path and equals the exact SHP length at the goal, so complete sleeves come out in
//! increasing SHP length (ties in discovery order). Simplicity is checked on junctions only: a
//! corridor can only be re-entered through its end junctions.

use crate::btm::{Btm, NO_TRIANGLE};
use crate::error::{GeomError, Result};
use crate::funnel::{Funnel, START, portal};
use crate::geom::{Pt, dist};
use crate::sleeve::Sleeve;
use std::borrow::Borrow;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Options of the sleeve search.
#[derive(Debug, Clone, Copy)]
pub struct SleeveSearchOptions {
    /// Cap on search-node expansions; when hit, the iterator ends and reports it.
    pub max_expansions: usize,
    /// Corridors (true) or every homotopy class (false, the default): with corridors, a partial
    /// sleeve that reaches a junction triangle through the same portal with the same funnel
    /// (apex and both chains) as another, but with a longer apex distance, is dropped — the two
    /// differ only in how they pass holes before that apex, and fed the same portals their
    /// funnels fix the same segments, so the longer one's continuations are longer copies of
    /// the other's. (Keying on the apex alone lost the best sleeve where the chains beyond the
    /// apex differed: `tests/shp.rs` keeps that field.)
    pub corridors: bool,
    /// Sleeves whose SHP is certainly longer than this (the search key is a lower bound) are
    /// never completed, metres (`f64::INFINITY`: no limit).
    pub max_length_m: f64,
}

impl Default for SleeveSearchOptions {
    fn default() -> Self {
        Self {
            max_expansions: 200_000,
            corridors: false,
            max_length_m: f64::INFINITY,
        }
    }
}

/// Which points may be the SHP's last vertex before the goal: one flag per BTM vertex, and one
/// for the anchor itself (no intermediate anchor). Sleeves ending otherwise are dropped, and a
/// partial sleeve's key adds the detour through the nearest allowed vertex.
#[derive(Debug, Clone)]
pub struct LastVertexFilter {
    /// Per BTM vertex.
    pub vertices: Vec<bool>,
    /// The anchor (start) point.
    pub start: bool,
}

/// A test of each SHP segment the search fixes, `(from, to)`: `false` prunes every sleeve
/// through it (e.g. a tether direction the rover can never hold past `to`).
pub type SegmentFilter = std::sync::Arc<dyn Fn(Pt, Pt) -> bool + Send + Sync>;

/// How a sleeve search stands: expansions so far and whether the cap was hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SearchStatus {
    /// Nodes expanded so far.
    pub expansions: usize,
    /// Nodes created so far.
    pub nodes: usize,
    /// The expansion cap was hit: more sleeves may exist.
    pub capped: bool,
    /// The search space is exhausted: there are no more sleeves.
    pub exhausted: bool,
    /// Partial sleeves dropped as dominated (corridors only).
    pub dominated: usize,
    /// Partial sleeves dropped by the segment filter.
    pub filtered: usize,
    /// Partial sleeves dropped as longer than `max_length_m`.
    pub too_long: usize,
    /// Sleeves dropped because their last tether vertex is not allowed (the goal's tether angle
    /// from it cannot be held): complete ones, and partial ones when no allowed vertex is left.
    #[serde(default)]
    pub goal_unreachable: usize,
    /// Complete sleeves skipped as near-duplicates of a better corridor (see
    /// [`crate::Corridors`]).
    #[serde(default)]
    pub near_duplicates: usize,
    /// Sleeves the planner's loop put last because they share the anchors where a better
    /// sleeve's walk failed (examined only once nothing else is left; see the planner).
    #[serde(default)]
    pub deferred_sharing_failure: usize,
}

struct Node {
    parent: u32,
    /// Junction (or goal) triangle where the node sits.
    tri: u32,
    /// The triangle before `tri` on the path (`NO_TRIANGLE` at the root).
    came_from: u32,
    /// Slot of the parent's triangle through which the corridor to `tri` leaves.
    slot: u8,
    funnel: Option<Funnel>,
    complete: bool,
    length: f64,
}

#[derive(PartialEq)]
struct HeapItem(f64, u32);
impl Eq for HeapItem {}
impl PartialOrd for HeapItem {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for HeapItem {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on the key, then first created first.
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// Lazy best-first enumeration of the sleeves from the anchor to the goal (by SHP length).
///
/// `B` is how the search holds the BTM: borrowed (`&Btm`, from [`Btm::sleeves`]) or shared
/// (`Arc<Btm>`, for a search that outlives its caller's borrow, e.g. a Python iterator).
pub struct SleeveSearch<B: Borrow<Btm>> {
    btm: B,
    start: Pt,
    end: Pt,
    start_tri: u32,
    end_tri: u32,
    alive: Vec<bool>,
    nodes: Vec<Node>,
    /// `(parent, tri, depth)` of every node, compact for the walks up the tree.
    links: Vec<(u32, u32, u32)>,
    /// Smallest depth of a node at each triangle (`u32::MAX`: none yet).
    min_depth: Vec<u32>,
    heap: BinaryHeap<HeapItem>,
    opts: SleeveSearchOptions,
    status: SearchStatus,
    /// Corridors: the best node so far per (junction triangle, triangle before it, funnel
    /// shape: [`Funnel::shape`]), by apex distance.
    best_at: std::collections::HashMap<(u32, u32, Vec<u32>), (f64, u32)>,
    /// Nodes dominated after they were queued.
    dead: Vec<bool>,
    filter: Option<SegmentFilter>,
    /// Partial sleeves the filter dropped (counted inside the corridor walks).
    filtered: std::sync::atomic::AtomicUsize,
    /// The allowed last vertices and their points (see [`LastVertexFilter`]).
    last: Option<(LastVertexFilter, Vec<Pt>)>,
}

impl Btm {
    /// The sleeves from `anchor` to `goal`, best first by SHP length, lazily (default options).
    pub fn sleeves(&self, anchor: [f64; 2], goal: [f64; 2]) -> Result<SleeveSearch<&Btm>> {
        self.sleeves_with(anchor, goal, SleeveSearchOptions::default())
    }

    /// The sleeves from `anchor` to `goal` with a search cap.
    pub fn sleeves_with(
        &self,
        anchor: [f64; 2],
        goal: [f64; 2],
        opts: SleeveSearchOptions,
    ) -> Result<SleeveSearch<&Btm>> {
        SleeveSearch::new(self, anchor, goal, opts)
    }

    /// Live triangles: those left after repeatedly removing dual-graph leaves other than `a`, `b`.
    fn prune_dead_ends(&self, a: u32, b: u32) -> Vec<bool> {
        let n = self.triangles.len();
        let mut alive = vec![true; n];
        let mut deg: Vec<u8> = self
            .neighbors
            .iter()
            .map(|nb| nb.iter().filter(|&&u| u != NO_TRIANGLE).count() as u8)
            .collect();
        let mut queue: Vec<u32> = (0..n as u32)
            .filter(|&t| deg[t as usize] <= 1 && t != a && t != b)
            .collect();
        while let Some(t) = queue.pop() {
            if !alive[t as usize] {
                continue;
            }
            alive[t as usize] = false;
            for &u in &self.neighbors[t as usize] {
                if u != NO_TRIANGLE && alive[u as usize] {
                    deg[u as usize] -= 1;
                    if deg[u as usize] <= 1 && u != a && u != b {
                        queue.push(u);
                    }
                }
            }
        }
        alive
    }
}

impl<B: Borrow<Btm>> SleeveSearch<B> {
    /// Starts the search from `anchor` to `goal` over `btm` (see [`Btm::sleeves_with`]).
    pub fn new(
        btm: B,
        anchor: [f64; 2],
        goal: [f64; 2],
        opts: SleeveSearchOptions,
    ) -> Result<Self> {
        let bt: &Btm = btm.borrow();
        let locate = |p: Pt, what| {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(GeomError::PointOutsideRegion {
                    what,
                    x: p[0],
                    y: p[1],
                });
            }
            bt.locate(p).ok_or(GeomError::PointOutsideRegion {
                what,
                x: p[0],
                y: p[1],
            })
        };
        let start_tri = locate(anchor, "anchor")?;
        let end_tri = locate(goal, "goal")?;
        let alive = bt.prune_dead_ends(start_tri, end_tri);
        let triangle_count = bt.triangles.len();
        let mut s = SleeveSearch {
            btm,
            start: anchor,
            end: goal,
            start_tri,
            end_tri,
            alive,
            nodes: Vec::new(),
            links: vec![(u32::MAX, start_tri, 0)],
            min_depth: vec![u32::MAX; triangle_count],
            heap: BinaryHeap::new(),
            opts,
            status: SearchStatus {
                expansions: 0,
                nodes: 0,
                capped: false,
                exhausted: false,
                dominated: 0,
                filtered: 0,
                too_long: 0,
                goal_unreachable: 0,
                near_duplicates: 0,
                deferred_sharing_failure: 0,
            },
            last: None,
            best_at: std::collections::HashMap::new(),
            dead: vec![false],
            filter: None,
            filtered: std::sync::atomic::AtomicUsize::new(0),
        };
        let complete = start_tri == end_tri;
        s.nodes.push(Node {
            parent: u32::MAX,
            tri: start_tri,
            came_from: NO_TRIANGLE,
            slot: 0,
            funnel: None,
            complete,
            length: if complete { dist(anchor, goal) } else { 0.0 },
        });
        s.heap.push(HeapItem(s.nodes[0].length, 0));
        s.min_depth[start_tri as usize] = 0;
        s.status.nodes = 1;
        Ok(s)
    }

    /// Applies `filter` to every SHP segment the search fixes from now on (see
    /// [`SegmentFilter`]).
    #[must_use]
    pub fn with_segment_filter(mut self, filter: SegmentFilter) -> Self {
        self.filter = Some(filter);
        self
    }

    /// Allows only the last tether vertices of `filter` (see [`LastVertexFilter`]).
    #[must_use]
    pub fn with_last_vertex_filter(mut self, filter: LastVertexFilter) -> Self {
        let bt: &Btm = self.btm.borrow();
        let allowed = filter
            .vertices
            .iter()
            .enumerate()
            .filter(|&(_, &ok)| ok)
            .map(|(v, _)| bt.points[v])
            .collect();
        self.last = Some((filter, allowed));
        self
    }

    /// Whether point `v` (a vertex id, or [`START`]) may be the last tether vertex.
    fn last_allowed(&self, v: u32) -> bool {
        self.last.as_ref().is_none_or(|(f, _)| {
            if v == START {
                f.start
            } else {
                f.vertices.get(v as usize).copied().unwrap_or(false)
            }
        })
    }

    /// A lower bound on the SHP length from an apex not allowed as the last vertex: through the
    /// nearest allowed vertex to the goal.
    fn detour_bound(&self, apex: (u32, Pt), apex_dist: f64) -> f64 {
        match &self.last {
            Some((_, pts)) if !self.last_allowed(apex.0) => {
                apex_dist
                    + pts
                        .iter()
                        .map(|&q| dist(apex.1, q) + dist(q, self.end))
                        .fold(f64::INFINITY, f64::min)
            }
            _ => 0.0,
        }
    }

    /// The BTM searched, as the search holds it.
    pub fn btm(&self) -> &B {
        &self.btm
    }

    /// Where the search stands (expansions, cap hit, exhausted).
    pub fn status(&self) -> SearchStatus {
        SearchStatus {
            filtered: self.filtered.load(std::sync::atomic::Ordering::Relaxed),
            ..self.status
        }
    }

    /// Whether junction `tri` is on node `node`'s path: a walk up the tree that stops above the
    /// shallowest node ever placed at `tri`.
    fn on_path(&self, mut node: u32, tri: u32) -> bool {
        let floor = self.min_depth[tri as usize];
        while node != u32::MAX {
            let (parent, t, depth) = self.links[node as usize];
            if depth < floor {
                return false;
            }
            if t == tri {
                return true;
            }
            node = parent;
        }
        false
    }

    /// Walks the corridor leaving `from` through `slot`, feeding the funnel (when given); stops
    /// at a junction, the goal's triangle, the start's triangle or a dead end. Returns the last
    /// triangle and the one before it.
    fn walk_corridor(
        &self,
        from: u32,
        slot: usize,
        mut funnel: Option<&mut Option<Funnel>>,
        mut visit: impl FnMut(u32),
    ) -> Option<(u32, u32)> {
        let btm: &Btm = self.btm.borrow();
        let p = |v: u32| (v, btm.points[v as usize]);
        let (mut prev, mut cur) = (from, btm.neighbors[from as usize][slot]);
        loop {
            if cur == NO_TRIANGLE || !self.alive[cur as usize] {
                return None;
            }
            if let Some(f) = funnel.as_deref_mut() {
                let (l, r) = portal(btm, prev, cur)?;
                match f {
                    Some(f) => {
                        f.push_portal(p(l), p(r));
                        if let Some(filter) = &self.filter
                            && f.take_fixed().any(|(a, b)| !filter(a, b))
                        {
                            self.filtered
                                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            return None;
                        }
                    }
                    None => *f = Some(Funnel::new(self.start, p(l), p(r), false)),
                }
            }
            visit(cur);
            if cur == self.end_tri || cur == self.start_tri {
                return Some((cur, prev));
            }
            let nb = btm.neighbors[cur as usize];
            let mut live = nb
                .iter()
                .copied()
                .filter(|&u| u != NO_TRIANGLE && self.alive[u as usize]);
            let (Some(a), Some(b), None) = (live.next(), live.next(), live.next()) else {
                return Some((cur, prev));
            };
            let next = if a == prev { b } else { a };
            prev = cur;
            cur = next;
        }
    }

    fn expand(&mut self, id: u32) {
        // A node is expanded once: its funnel moves out to its children.
        let (tri, came_from, funnel) = {
            let n = &mut self.nodes[id as usize];
            (n.tri, n.came_from, n.funnel.take())
        };
        for slot in 0..3 {
            let u = self.btm.borrow().neighbors[tri as usize][slot];
            if u == NO_TRIANGLE || !self.alive[u as usize] || u == came_from {
                continue;
            }
            let mut f = funnel.clone();
            if let Some(f) = f.as_mut() {
                f.take_fixed().for_each(drop);
            }
            let Some((end, before)) = self.walk_corridor(tri, slot, Some(&mut f), |_| {}) else {
                continue;
            };
            if end == self.start_tri || self.on_path(id, end) {
                continue;
            }
            let Some(f) = f else { continue };
            let (apex, apex_dist) = (f.apex_id(), f.apex_dist());
            let apex_pt = f.apex_point();
            let shape = self.opts.corridors.then(|| f.shape());
            let (complete, key, funnel) = if end == self.end_tri {
                let (len, last, _) = f.finish_with_last(self.end);
                if !self.last_allowed(last.0) {
                    self.status.goal_unreachable += 1;
                    continue;
                }
                (true, len, None)
            } else {
                let detour = self.detour_bound((apex, apex_pt), apex_dist);
                if detour == f64::INFINITY {
                    // No vertex from which the goal can be held lies ahead.
                    self.status.goal_unreachable += 1;
                    continue;
                }
                let key = f.lower_bound(self.end).max(detour);
                (false, key, Some(f))
            };
            if key > self.opts.max_length_m {
                self.status.too_long += 1;
                continue;
            }
            let nid = self.nodes.len() as u32;
            if let Some(shape) = shape {
                match self.best_at.entry((end, before, shape)) {
                    std::collections::hash_map::Entry::Occupied(mut e) => {
                        let (d, old) = *e.get();
                        if d <= apex_dist {
                            self.status.dominated += 1;
                            continue;
                        }
                        self.dead[old as usize] = true;
                        self.status.dominated += 1;
                        e.insert((apex_dist, nid));
                    }
                    std::collections::hash_map::Entry::Vacant(e) => {
                        e.insert((apex_dist, nid));
                    }
                }
            }
            let depth = self.links[id as usize].2 + 1;
            self.links.push((id, end, depth));
            let m = &mut self.min_depth[end as usize];
            *m = (*m).min(depth);
            self.nodes.push(Node {
                parent: id,
                tri: end,
                came_from: before,
                slot: slot as u8,
                funnel,
                complete,
                length: key,
            });
            self.dead.push(false);
            self.heap.push(HeapItem(key, nid));
        }
        self.status.nodes = self.nodes.len();
    }

    fn triangles_of(&self, id: u32) -> Vec<u32> {
        let mut chain = Vec::new();
        let mut node = id;
        while node != u32::MAX {
            chain.push(node);
            node = self.nodes[node as usize].parent;
        }
        chain.reverse();
        let mut tris = vec![self.start_tri];
        for w in chain.windows(2) {
            let (pn, cn) = (&self.nodes[w[0] as usize], &self.nodes[w[1] as usize]);
            self.walk_corridor(pn.tri, cn.slot as usize, None, |t| tris.push(t));
        }
        tris
    }
}

impl<B: Borrow<Btm>> Iterator for SleeveSearch<B> {
    type Item = Sleeve;

    fn next(&mut self) -> Option<Sleeve> {
        while let Some(HeapItem(_, id)) = self.heap.pop() {
            if self.dead[id as usize] {
                continue;
            }
            let n = &self.nodes[id as usize];
            if n.complete {
                let length = n.length;
                return Some(Sleeve {
                    triangles: self.triangles_of(id),
                    start: self.start,
                    end: self.end,
                    shp_length_m: length,
                });
            }
            if self.status.expansions >= self.opts.max_expansions {
                self.status.capped = true;
                self.heap.clear();
                return None;
            }
            self.status.expansions += 1;
            self.expand(id);
        }
        self.status.exhausted = !self.status.capped;
        None
    }
}
