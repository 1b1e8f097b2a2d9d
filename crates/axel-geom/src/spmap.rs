//! The shortest-path map of a sleeve from its anchor (Guibas, Hershberger, Leven, Sharir &
//! Tarjan 1987, in the sleeve form of Hershberger & Snoeyink 1994): one funnel walk along the
//! sleeve's portals that keeps the funnel at every portal, so that the taut tether to ANY point
//! of the sleeve — its most immediate anchor and its length — is answered by a wedge search in
//! the funnel of the point's triangle, without a funnel run per point (§4.5.5's grids).
//!
//! Entry points (axel-plan's reachable-set grids read them): [`SleeveMap::new`], [`SleeveMap::locate_in_near`] (the tether to a
//! point of the sleeve's `i`-th triangle), [`SleeveMap::node`] (the tree of funnel vertices:
//! each one's parent is the previous vertex of the taut tether to it).
//!
//! May touch: [`crate::btm`], `crate::funnel` (portals), [`crate::geom`]. Turns use the exact
//! `orient2d`; lengths are floating point.

use crate::btm::Btm;
use crate::funnel::portal;
use crate::geom::{Pt, dist, orient};

/// No parent: the root of the tree (the anchor a₀).
pub const ROOT_PARENT: u32 = u32::MAX;

/// One vertex of the shortest-path tree: a BTM vertex (or the anchor itself at index 0) with
/// the previous vertex of the taut tether from the anchor to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeNode {
    /// BTM vertex id (`u32::MAX` for the anchor a₀).
    pub vertex: u32,
    /// Position, metres (DEM frame).
    pub point: Pt,
    /// Index of the parent node ([`ROOT_PARENT`] for the anchor).
    pub parent: u32,
    /// Length of the taut tether from the anchor to this vertex in the horizontal plane, m.
    pub dist_m: f64,
}

/// The funnel at the entry portal of one triangle of the sleeve: its apex and its two concave
/// chains (apex excluded), as node indices.
#[derive(Debug, Clone, Default)]
struct TriFunnel {
    apex: u32,
    left: Vec<u32>,
    right: Vec<u32>,
}

/// The shortest-path map of one sleeve from its anchor.
#[derive(Debug, Clone)]
pub struct SleeveMap {
    nodes: Vec<TreeNode>,
    /// `funnels[i]`: the funnel at the portal into the sleeve's `i`-th triangle (`i = 0`: the
    /// anchor's triangle, where every point sees the anchor).
    funnels: Vec<TriFunnel>,
}

/// The incremental funnel of the walk, over node indices.
struct Walk<'a> {
    nodes: &'a mut Vec<TreeNode>,
    apex: u32,
    left: Vec<u32>,
    right: Vec<u32>,
}

impl Walk<'_> {
    fn pt(&self, n: u32) -> Pt {
        self.nodes[n as usize].point
    }

    fn add_node(&mut self, vertex: u32, point: Pt, parent: u32) -> u32 {
        let dist_m = self.nodes[parent as usize].dist_m + dist(self.pt(parent), point);
        self.nodes.push(TreeNode {
            vertex,
            point,
            parent,
            dist_m,
        });
        (self.nodes.len() - 1) as u32
    }

    /// The new portal's left end is `v` (the right end unchanged). As `Funnel::push_left`,
    /// recording the parent of `v` in the tree.
    fn push_left(&mut self, v: u32, p: Pt) {
        loop {
            if let Some(&x) = self.left.last() {
                let w = if self.left.len() >= 2 {
                    self.left[self.left.len() - 2]
                } else {
                    self.apex
                };
                if orient(self.pt(w), self.pt(x), p) > 0 {
                    break;
                }
                self.left.pop();
            } else if let Some(&r1) = self.right.first() {
                if orient(self.pt(self.apex), self.pt(r1), p) > 0 {
                    break;
                }
                self.right.remove(0);
                self.apex = r1;
            } else {
                break;
            }
        }
        let parent = self.left.last().copied().unwrap_or(self.apex);
        let n = self.add_node(v, p, parent);
        self.left.push(n);
    }

    /// The new portal's right end is `v` (the left end unchanged).
    fn push_right(&mut self, v: u32, p: Pt) {
        loop {
            if let Some(&x) = self.right.last() {
                let w = if self.right.len() >= 2 {
                    self.right[self.right.len() - 2]
                } else {
                    self.apex
                };
                if orient(self.pt(w), self.pt(x), p) < 0 {
                    break;
                }
                self.right.pop();
            } else if let Some(&l1) = self.left.first() {
                if orient(self.pt(self.apex), self.pt(l1), p) < 0 {
                    break;
                }
                self.left.remove(0);
                self.apex = l1;
            } else {
                break;
            }
        }
        let parent = self.right.last().copied().unwrap_or(self.apex);
        let n = self.add_node(v, p, parent);
        self.right.push(n);
    }

    fn snapshot(&self) -> TriFunnel {
        TriFunnel {
            apex: self.apex,
            left: self.left.clone(),
            right: self.right.clone(),
        }
    }
}

impl SleeveMap {
    /// The map of the sleeve `tris` (consecutive triangles adjacent) from `anchor` (a point of
    /// its first triangle). `None` when two consecutive triangles are not adjacent.
    pub fn new(btm: &Btm, tris: &[u32], anchor: Pt) -> Option<Self> {
        let mut nodes = vec![TreeNode {
            vertex: u32::MAX,
            point: anchor,
            parent: ROOT_PARENT,
            dist_m: 0.0,
        }];
        let mut funnels = Vec::with_capacity(tris.len());
        funnels.push(TriFunnel::default());
        let mut walk = Walk {
            nodes: &mut nodes,
            apex: 0,
            left: Vec::new(),
            right: Vec::new(),
        };
        for (k, w) in tris.windows(2).enumerate() {
            let (l, r) = portal(btm, w[0], w[1])?;
            let (pl, pr) = (btm.points[l as usize], btm.points[r as usize]);
            if k == 0 {
                let nl = walk.add_node(l, pl, 0);
                let nr = walk.add_node(r, pr, 0);
                walk.left.push(nl);
                walk.right.push(nr);
            } else {
                let cur_l =
                    walk.nodes[walk.left.last().copied().unwrap_or(walk.apex) as usize].vertex;
                if cur_l == l {
                    walk.push_right(r, pr);
                } else {
                    walk.push_left(l, pl);
                }
            }
            funnels.push(walk.snapshot());
        }
        Some(Self { nodes, funnels })
    }

    /// Node `n` of the shortest-path tree.
    pub fn node(&self, n: u32) -> &TreeNode {
        &self.nodes[n as usize]
    }

    /// Number of nodes of the tree (the anchor and every funnel vertex).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The most immediate anchor (a tree node) of point `p` of the sleeve's `i`-th triangle:
    /// the last vertex of the taut tether from the anchor to `p` before `p` (Definition 4.6).
    #[cfg(test)]
    pub(crate) fn locate_in(&self, i: usize, p: Pt) -> u32 {
        self.locate_in_near(i, p, &mut (0, 0))
    }

    /// `SleeveMap::locate_in` (the tests' version) starting from `hint`, the two chains' prefix lengths found for
    /// a point nearby (updated to `p`'s): along a row of cells the answer rarely changes, and a
    /// right hint costs two orientation tests per chain instead of a binary search.
    pub fn locate_in_near(&self, i: usize, p: Pt, hint: &mut (usize, usize)) -> u32 {
        let f = &self.funnels[i];
        let pt = |n: u32| self.nodes[n as usize].point;
        // Left chain: p strictly left of apex → l₁ must wrap l₁, then possibly l₂, … — the
        // chain turns left at every vertex, so "strictly left of l_{k−1} → l_k" holds for a
        // prefix of k; the last such l_k is the tether's last vertex.
        let prefix = |chain: &[u32], side: i8, h: usize| -> usize {
            let holds = |n: u32| {
                let prev = self.nodes[n as usize].parent;
                orient(pt(prev), pt(n), p) == side
            };
            // The prefix is where `holds` turns false: check the hint's boundary first.
            let h = h.min(chain.len());
            if (h == 0 || holds(chain[h - 1])) && (h == chain.len() || !holds(chain[h])) {
                h
            } else {
                chain.partition_point(|&n| holds(n))
            }
        };
        let kl = prefix(&f.left, 1, hint.0);
        hint.0 = kl;
        if kl > 0 {
            return f.left[kl - 1];
        }
        let kr = prefix(&f.right, -1, hint.1);
        hint.1 = kr;
        if kr > 0 {
            return f.right[kr - 1];
        }
        f.apex
    }

    /// The chain of tree nodes from the anchor (first) to node `n` (last).
    pub fn chain_to(&self, mut n: u32) -> Vec<u32> {
        let mut out = vec![n];
        while self.nodes[n as usize].parent != ROOT_PARENT {
            n = self.nodes[n as usize].parent;
            out.push(n);
        }
        out.reverse();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Region, RegionOptions};

    fn square(x: f64, y: f64, s: f64) -> Vec<Pt> {
        vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]]
    }

    /// Every point of every sleeve: the map's answer (the last tether vertex and the tether's
    /// length through it) equals a fresh funnel run to that point (the SHP of the sleeve's
    /// prefix up to the point's triangle).
    /// Checks every probe inside each of the first 6 sleeves' triangles; returns how many
    /// (probe, triangle) pairs it compared.
    fn check_against_funnel(btm: &Btm, anchor: Pt, goal: Pt, probes: &[Pt]) -> usize {
        let mut checked = 0;
        for sleeve in btm.sleeves(anchor, goal).unwrap().take(6) {
            let map = SleeveMap::new(btm, &sleeve.triangles, anchor).unwrap();
            for (i, &t) in sleeve.triangles.iter().enumerate() {
                let [a, b, c] = btm.tri_pts(t);
                // A hint carried from probe to probe (right or wrong): the answer is the same.
                let mut hint = (i % 4, i % 3);
                for &p in probes {
                    let inside = orient(a, b, p) > 0 && orient(b, c, p) > 0 && orient(c, a, p) > 0;
                    if !inside {
                        continue;
                    }
                    checked += 1;
                    let n = map.locate_in(i, p);
                    assert_eq!(map.locate_in_near(i, p, &mut hint), n, "hinted at {p:?}");
                    let node = map.node(n);
                    let len = node.dist_m + dist(node.point, p);
                    let shp = btm.shp_through(&sleeve.triangles[..=i], anchor, p).unwrap();
                    assert!(
                        (len - shp.length_m).abs() < 1e-9 * (1.0 + shp.length_m),
                        "length {len} vs funnel {} at {p:?}",
                        shp.length_m
                    );
                    let last = shp.path[shp.path.len() - 2];
                    assert!(
                        dist(last, node.point) < 1e-9,
                        "{last:?} vs {:?}",
                        node.point
                    );
                }
            }
        }
        checked
    }

    #[test]
    fn map_agrees_with_a_funnel_run_per_point() {
        let holes = vec![
            square(20., 20., 10.),
            square(45., 30., 8.),
            square(25., 55., 12.),
        ];
        let region = Region::new(&square(0., 0., 80.), holes, RegionOptions::default()).unwrap();
        let btm = region.triangulate().unwrap();
        let probes: Vec<Pt> = (0..80)
            .flat_map(|i| (0..80).map(move |j| [f64::from(i) + 0.37, f64::from(j) + 0.61]))
            .collect();
        assert!(check_against_funnel(&btm, [40., 2.], [40., 78.], &probes) > 1000);
    }

    /// The map against a funnel run per probe on random box fields. Fields whose boxes the
    /// region refuses, or that cover the anchor or the goal, check nothing: the test counts
    /// the cases that compared probes and needs most of them to have.
    #[test]
    fn map_agrees_with_funnel_on_random_boxes() {
        use proptest::test_runner::{Config, TestRunner};
        const CASES: u32 = 48;
        let strategy = (
            proptest::collection::vec((5.0f64..85.0, 8.0f64..85.0, 2.0f64..9.0), 1..7),
            proptest::collection::vec((0.5f64..99.5, 0.5f64..99.5), 200),
        );
        let checked = std::cell::Cell::new((0usize, 0usize)); // (cases, probes compared)
        // A runner, unlike `proptest!`, knows no source file unless told: without it the
        // cases saved in proptest-regressions/ would never be read back (nor new ones saved).
        let config = Config {
            cases: CASES,
            source_file: Some(file!()),
            ..Config::default()
        };
        TestRunner::new(config)
            .run(&strategy, |(boxes, probes)| {
                // Boxes that overlap are merged by the region; that is fine for this check.
                let holes: Vec<Vec<Pt>> = boxes.iter().map(|&(x, y, s)| square(x, y, s)).collect();
                let Ok(region) =
                    Region::new(&square(0., 0., 100.), holes, RegionOptions::default())
                else {
                    return Ok(());
                };
                let Ok(btm) = region.triangulate() else {
                    return Ok(());
                };
                let (a, g) = ([50.3, 1.1], [49.7, 98.9]);
                if btm.locate(a).is_none() || btm.locate(g).is_none() {
                    return Ok(());
                }
                let probes: Vec<Pt> = probes.iter().map(|&(x, y)| [x, y]).collect();
                let n = check_against_funnel(&btm, a, g, &probes);
                let (c, m) = checked.get();
                checked.set((c + usize::from(n > 0), m + n));
                Ok(())
            })
            .unwrap();
        let (cases, probes) = checked.get();
        // The boxes lie in y ∈ [8, 94): the anchor (y 1.1) and the goal (y 98.9) are always
        // free, so only a field the region refuses checks nothing.
        assert!(
            cases >= CASES as usize * 3 / 4,
            "only {cases} of {CASES} cases compared probes"
        );
        assert!(probes >= cases, "{probes} probes in {cases} cases");
        eprintln!("{cases} of {CASES} cases compared {probes} probes");
    }
}
