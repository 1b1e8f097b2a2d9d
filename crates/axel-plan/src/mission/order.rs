//! The order of a mission's targets, with the tether state part of the search.
//!
//! A node of the search is a partial tour: the targets visited (a set), the last one, and the
//! tether as laid there ([`super::TetherState`]: the path driven, its homotopy class). Its
//! children are the legs ([`crate::Planner::leg_options`]: continue, or retreat along the laid
//! tether) to each target not yet visited.
//!
//! - Exact ([`MissionOrder::Best`], at most [`super::MissionParams::max_exact`] targets):
//!   dynamic programming over subsets, layer by layer (one more target each layer); the state
//!   is (targets visited, last target, tether class), and of two partial tours in one state
//!   the cheaper is kept (equal costs: the one whose targets are reached sooner, the sum of
//!   the distances driven to each arrival; then the first found, in a fixed order). The tour
//!   is the one visiting the most targets, then the cheapest with the ascent home from its
//!   last target (the same tie-break).
//!   Two partial tours in one state end at the same target with the tether in the same class,
//!   so every leg either can take afterwards is open to both; they differ only in the path
//!   laid (a later retreat goes back along it, and may stop at other points), which the state
//!   does not hold — the exactness is over the leg choices the state admits, and the brute
//!   force of `tests/mission.rs` (every order, every leg choice) checks it on small terrains.
//! - Heuristic (more targets): greedy — from the current tether state, every remaining target's
//!   legs are planned and the cheapest leg taken, until no leg reaches a remaining target
//!   (O(n²) legs).
//! - Given ([`MissionOrder::Given`]): the targets in the order given, every leg choice kept
//!   (the same states as the exact search, one target per layer); a target no state reaches is
//!   skipped with its reason and the next one tried from the same states.
//!
//! Targets no sleeve admits even alone (the first leg's plan from the anchor fails) are left
//! out before the search, with every sleeve's failure.
//!
//! Entry points: [`crate::Planner::mission`], [`crate::Planner::mission_in`].
//!
//! May touch: [`super::legs`], [`super::assemble`], [`super::params`], [`super::model`],
//! [`crate::planner`], rayon.

use std::collections::BTreeMap;
use std::time::Instant;

use axel_geom::Pt;
use axel_geom::geom::dist;
use rayon::prelude::*;

use super::assemble::Chosen;
use super::legs::{LegCache, LegOption, LegOptions, MissionRegion, TetherState};
use super::model::{Mission, MissionSearch, Unvisited, UnvisitedReason};
use super::params::{MissionOrder, MissionParams};
use crate::error::{PlanError, Result};
use crate::planner::Planner;

/// The most targets one mission takes (the subsets are bit sets of a `u64`).
pub const MAX_TARGETS: usize = 64;

/// Per target tried without a leg found: the node tried from and what its legs' search said.
type Failed = BTreeMap<usize, (usize, LegOptions)>;

/// A partial tour.
#[derive(Debug, Clone)]
pub(super) struct Node {
    pub(super) mask: u64,
    pub(super) last: Option<usize>,
    pub(super) state: TetherState,
    /// Driven so far, metres.
    pub(super) length_m: f64,
    pub(super) visits: usize,
    /// The sum of the distances driven to each target's arrival, metres (the tie-break).
    pub(super) arrivals_m: f64,
    pub(super) parent: Option<usize>,
    /// The leg into this node.
    pub(super) leg: Option<LegOption>,
}

/// The search's bookkeeping.
struct Search<'a> {
    planner: &'a Planner,
    region: &'a MissionRegion,
    targets: &'a [Pt],
    params: &'a MissionParams,
    nodes: Vec<Node>,
    legs_planned: usize,
    cache: LegCache<'a>,
}

impl Search<'_> {
    /// The legs from node `from` to each target of `to`, planned in parallel.
    fn expand(&mut self, pairs: &[(usize, usize)]) -> Result<Vec<LegOptions>> {
        self.legs_planned += pairs.len();
        let (planner, region, targets, allow) =
            (self.planner, self.region, self.targets, self.params.retreat);
        let (nodes, cache) = (&self.nodes, &self.cache);
        pairs
            .par_iter()
            .map(|&(n, j)| {
                planner.leg_options_in(region, &nodes[n].state, targets[j], allow, cache)
            })
            .collect()
    }

    /// The child of `n` by `leg` to target `j`.
    fn child(&self, n: usize, j: usize, leg: LegOption) -> Node {
        let p = &self.nodes[n];
        Node {
            mask: p.mask | (1 << j),
            last: Some(j),
            state: leg.after.clone(),
            length_m: p.length_m + leg.length_m(),
            visits: p.visits + 1,
            arrivals_m: p.arrivals_m + p.length_m + leg.length_m(),
            parent: Some(n),
            leg: Some(leg),
        }
    }

    fn cost(&self, node: &Node) -> f64 {
        self.params.cost_of(node.length_m, node.visits)
    }

    /// The cost of a whole tour ending at `node`: with the ascent home.
    fn tour_cost(&self, node: &Node) -> f64 {
        let ascent = node.leg.as_ref().map_or(0.0, |l| l.plan.ascent_length_m);
        self.params.cost_of(node.length_m + ascent, node.visits)
    }

    /// One layer of the DP: every node of `layer` to every target of `next(node)`; the
    /// children deduplicated by state, the cheaper kept. Returns the new layer (in key order)
    /// and, per target tried, the failures of its first attempt that found no leg.
    fn layer(
        &mut self,
        layer: &[usize],
        next: &dyn Fn(&Node) -> Vec<usize>,
    ) -> Result<(Vec<usize>, Failed)> {
        let pairs: Vec<(usize, usize)> = layer
            .iter()
            .flat_map(|&n| next(&self.nodes[n]).into_iter().map(move |j| (n, j)))
            .collect();
        let results = self.expand(&pairs)?;
        let mut best: BTreeMap<(u64, usize, Vec<u32>), Node> = BTreeMap::new();
        let mut failed: Failed = BTreeMap::new();
        for (&(n, j), opts) in pairs.iter().zip(results) {
            if opts.options.is_empty() {
                failed.entry(j).or_insert((n, opts));
                continue;
            }
            for leg in opts.options {
                let child = self.child(n, j, leg);
                let key = (child.mask, j, child.state.class().to_vec());
                match best.get(&key) {
                    Some(old)
                        if !cheaper(
                            (self.cost(&child), child.arrivals_m),
                            (self.cost(old), old.arrivals_m),
                        ) => {}
                    _ => {
                        best.insert(key, child);
                    }
                }
            }
        }
        let mut out = Vec::with_capacity(best.len());
        for (_, node) in best {
            out.push(self.nodes.len());
            self.nodes.push(node);
        }
        Ok((out, failed))
    }

    /// The greedy tour: from the cheapest of the first legs `firsts`, the cheapest leg to any
    /// remaining target of `feasible`, until none is left or no leg reaches one (those then
    /// with their reasons). Returns the last node.
    fn greedy(
        &mut self,
        firsts: &[usize],
        feasible: &[usize],
    ) -> Result<(usize, Vec<(usize, UnvisitedReason)>)> {
        let mut pending = Vec::new();
        let Some(mut at) = firsts.iter().copied().min_by(|&a, &b| {
            let (na, nb) = (&self.nodes[a], &self.nodes[b]);
            if cheaper(
                (self.cost(na), na.arrivals_m),
                (self.cost(nb), nb.arrivals_m),
            ) {
                std::cmp::Ordering::Less
            } else {
                std::cmp::Ordering::Greater
            }
        }) else {
            return Ok((0, pending));
        };
        loop {
            let left: Vec<usize> = feasible
                .iter()
                .copied()
                .filter(|&j| self.nodes[at].mask & (1 << j) == 0)
                .collect();
            if left.is_empty() {
                break;
            }
            let pairs: Vec<(usize, usize)> = left.iter().map(|&j| (at, j)).collect();
            let opts = self.expand(&pairs)?;
            let mut pick: Option<Node> = None;
            let mut fails = Vec::new();
            for (&j, o) in left.iter().zip(opts) {
                if o.options.is_empty() {
                    fails.push((j, o));
                    continue;
                }
                for leg in o.options {
                    let c = self.child(at, j, leg);
                    if pick.as_ref().is_none_or(|p| {
                        cheaper((self.cost(&c), c.arrivals_m), (self.cost(p), p.arrivals_m))
                    }) {
                        pick = Some(c);
                    }
                }
            }
            let Some(c) = pick else {
                for (j, o) in fails {
                    pending.push((j, not_after(self, at, &o)));
                }
                break;
            };
            self.nodes.push(c);
            at = self.nodes.len() - 1;
        }
        Ok((at, pending))
    }

    /// The targets visited on the way to node `n`, in order.
    fn visited(&self, mut n: usize) -> Vec<usize> {
        let mut out = Vec::new();
        while let Some(j) = self.nodes[n].last {
            out.push(j);
            n = self.nodes[n].parent.unwrap_or(0);
        }
        out.reverse();
        out
    }

    /// The better of two complete tours: more targets, then cheaper (ties: `a`).
    fn better(&self, a: usize, b: usize) -> usize {
        let (na, nb) = (&self.nodes[a], &self.nodes[b]);
        let (ka, kb) = (
            (self.tour_cost(na), na.arrivals_m),
            (self.tour_cost(nb), nb.arrivals_m),
        );
        if nb.visits > na.visits || (nb.visits == na.visits && cheaper(kb, ka)) {
            b
        } else {
            a
        }
    }
}

/// Whether `a` = (cost, sum of arrival distances) is cheaper than `b`: the cost first, equal
/// costs (within 1e-9 relative: sums of the same legs in another order) by the arrivals — of
/// two tours of one cost, the one reaching its targets sooner (on a line below the anchor:
/// by depth, where every order going down then up has the same length).
fn cheaper(a: (f64, f64), b: (f64, f64)) -> bool {
    let tol = 1e-9 * a.0.abs().max(b.0.abs()).max(1.0);
    if (a.0 - b.0).abs() > tol {
        a.0 < b.0
    } else {
        a.1 < b.1 - 1e-9 * a.1.abs().max(b.1.abs()).max(1.0)
    }
}

/// The length of a minimum spanning tree of `points` (straight lines, metres; Prim's
/// algorithm, O(n²) for the few points of a mission).
fn spanning_tree_length_m(points: &[Pt]) -> f64 {
    let Some((&first, rest)) = points.split_first() else {
        return 0.0;
    };
    let mut reach: Vec<(Pt, f64)> = rest.iter().map(|&p| (p, dist(first, p))).collect();
    let mut total = 0.0;
    while let Some(k) = (0..reach.len()).min_by(|&a, &b| reach[a].1.total_cmp(&reach[b].1)) {
        let (p, d) = reach.swap_remove(k);
        total += d;
        for (q, dq) in &mut reach {
            *dq = dq.min(dist(p, *q));
        }
    }
    total
}

/// The reason of a target no leg reached from node `n`.
fn not_after(search: &Search<'_>, n: usize, opts: &LegOptions) -> UnvisitedReason {
    UnvisitedReason::NotAfter {
        after: search.visited(n),
        failures: opts.failures.iter().map(|v| v.failure.clone()).collect(),
    }
}

impl Planner {
    /// One rappel from `anchor` visiting `targets` (DEM frame) and back: see the module doc
    /// and [`super::legs`]. An error for bad parameters, an anchor the rover cannot stand on,
    /// no target or a target off the DEM; targets that cannot be visited are in
    /// [`Mission::unvisited`] with their reasons.
    pub fn mission(&self, anchor: Pt, targets: &[Pt], params: &MissionParams) -> Result<Mission> {
        params.validate()?;
        self.check_point(anchor, "anchor")?;
        if targets.is_empty() {
            return Err(PlanError::InvalidParameter {
                name: "targets",
                value: 0.0,
                reason: "a mission needs at least one target",
            });
        }
        if targets.len() > MAX_TARGETS {
            return Err(PlanError::InvalidParameter {
                name: "targets",
                value: targets.len() as f64,
                reason: "at most 64 targets on one rappel",
            });
        }
        let t = self.terrain();
        for &p in targets {
            if t.cell_of(p).is_none() {
                return Err(crate::planner::build::off_grid(
                    "target",
                    p,
                    t.origin_m(),
                    t.cell_m(),
                    (t.width(), t.height()),
                ));
            }
        }
        match self.mission_region(anchor, targets) {
            Ok(region) => self.mission_in(&region, targets, params),
            Err(e) => {
                let message = e.without_point();
                Ok(super::assemble::empty(
                    self,
                    anchor,
                    targets,
                    params,
                    |_| UnvisitedReason::Point {
                        message: message.clone(),
                    },
                ))
            }
        }
    }

    /// [`Planner::mission`] in a region already traced ([`Planner::mission_region`], which
    /// must hold every target that is to be visited): what a campaign reuses.
    pub fn mission_in(
        &self,
        region: &MissionRegion,
        targets: &[Pt],
        params: &MissionParams,
    ) -> Result<Mission> {
        params.validate()?;
        let t0 = Instant::now();
        let mut search = Search {
            planner: self,
            region,
            targets,
            params,
            nodes: vec![Node {
                mask: 0,
                last: None,
                state: TetherState::at_anchor(region.anchor),
                length_m: 0.0,
                visits: 0,
                arrivals_m: 0.0,
                parent: None,
                leg: None,
            }],
            legs_planned: 0,
            cache: LegCache::default(),
        };
        let mut unvisited: Vec<Unvisited> = Vec::new();
        let mut reason_of = |j: usize, reason: UnvisitedReason| {
            unvisited.push(Unvisited {
                target: j,
                point: targets[j],
                message: reason.describe(),
                reason,
            });
        };
        // The first legs: each target alone from the anchor.
        let mut alone = Vec::new();
        let mut first_layer = Vec::new();
        for (j, &p) in targets.iter().enumerate() {
            if let Err(e) = self.check_point(p, "target") {
                reason_of(
                    j,
                    UnvisitedReason::Point {
                        message: e.without_point(),
                    },
                );
            } else {
                alone.push(j);
            }
        }
        search.legs_planned += alone.len();
        let root_state = TetherState::at_anchor(region.anchor);
        let firsts: Vec<Result<LegOptions>> = alone
            .par_iter()
            .map(|&j| self.leg_options(region, &root_state, targets[j], params.retreat))
            .collect();
        let mut feasible = Vec::new();
        for (&j, r) in alone.iter().zip(firsts) {
            match r {
                Ok(opts) if !opts.options.is_empty() => {
                    feasible.push(j);
                    for leg in opts.options {
                        let child = search.child(0, j, leg);
                        first_layer.push(search.nodes.len());
                        search.nodes.push(child);
                    }
                }
                Ok(opts) => reason_of(
                    j,
                    UnvisitedReason::NotAlone {
                        message: opts
                            .summary
                            .unwrap_or_else(|| format!("{} sleeves failed", opts.failures.len())),
                        failures: opts.failures.into_iter().map(|v| v.failure).collect(),
                    },
                ),
                Err(e) => reason_of(
                    j,
                    UnvisitedReason::Point {
                        message: e.without_point(),
                    },
                ),
            }
        }
        let exact = feasible.len() <= params.max_exact;
        let method = match params.order {
            MissionOrder::Given => "given",
            MissionOrder::Best if exact => "exact",
            MissionOrder::Best => "heuristic",
        };
        let mut best = 0;
        let mut pending: Vec<(usize, UnvisitedReason)> = Vec::new();
        match (params.order, exact) {
            (MissionOrder::Best, true) => {
                let mut layer = first_layer.clone();
                for &n in &layer {
                    best = search.better(best, n);
                }
                // Branch and bound: the greedy tour, when it visits every target, bounds the
                // cost; a leg is not planned when even the straight lines from it exceed it:
                // to its target, then the rest of the tour, at least the larger of the
                // farthest detour still to make (to a target left, then home) and the minimum
                // spanning tree of the target, the targets left and the anchor (the rest of
                // the tour is a path through them all, so one of their spanning trees). Every
                // path driven is at least as long as the straight line between its ends, so
                // the bound drops no tour the search would keep (lengths; the time of a tour
                // visiting every target is its length's, plus the same dwells).
                let (g, _) = search.greedy(&first_layer, &feasible)?;
                best = search.better(best, g);
                let ub = (search.nodes[g].visits == feasible.len()).then(|| {
                    let n = &search.nodes[g];
                    n.length_m + n.leg.as_ref().map_or(0.0, |l| l.plan.ascent_length_m)
                });
                let all = feasible.clone();
                let anchor = region.anchor;
                while !layer.is_empty() {
                    let next = |node: &Node| {
                        let at = node.last.map_or(anchor, |k| targets[k]);
                        all.iter()
                            .copied()
                            .filter(|&j| node.mask & (1 << j) == 0)
                            .filter(|&j| {
                                ub.is_none_or(|ub| {
                                    let t = targets[j];
                                    let left = || {
                                        all.iter()
                                            .filter(|&&k| k != j && node.mask & (1 << k) == 0)
                                            .map(|&k| targets[k])
                                    };
                                    let detour = left()
                                        .map(|k| dist(t, k) + dist(k, anchor))
                                        .fold(dist(t, anchor), f64::max);
                                    let tree: Vec<Pt> =
                                        [t, anchor].into_iter().chain(left()).collect();
                                    let rest = detour.max(spanning_tree_length_m(&tree));
                                    let lb = node.length_m + dist(at, t) + rest;
                                    lb <= ub * (1.0 + 1e-9)
                                })
                            })
                            .collect::<Vec<_>>()
                    };
                    let (new_layer, _) = search.layer(&layer, &next)?;
                    for &n in &new_layer {
                        best = search.better(best, n);
                    }
                    layer = new_layer;
                }
                // The targets left out: why not after the tour chosen.
                let left: Vec<usize> = feasible
                    .iter()
                    .copied()
                    .filter(|&j| search.nodes[best].mask & (1 << j) == 0)
                    .collect();
                if !left.is_empty() {
                    let pairs: Vec<(usize, usize)> = left.iter().map(|&j| (best, j)).collect();
                    let opts = search.expand(&pairs)?;
                    for (&j, o) in left.iter().zip(&opts) {
                        pending.push((j, not_after(&search, best, o)));
                    }
                }
            }
            (MissionOrder::Best, false) => {
                let (g, why) = search.greedy(&first_layer, &feasible)?;
                best = g;
                pending.extend(why);
            }
            (MissionOrder::Given, _) => {
                // One target per layer, in the order given.
                let mut layer: Vec<usize> = Vec::new();
                let mut started = false;
                for &j in &feasible {
                    let (new_layer, failed) = if started {
                        search.layer(&layer, &|_| vec![j])?
                    } else {
                        let l: Vec<usize> = first_layer
                            .iter()
                            .copied()
                            .filter(|&n| search.nodes[n].last == Some(j))
                            .collect();
                        (l, BTreeMap::new())
                    };
                    if new_layer.is_empty() {
                        if let Some((n, o)) = failed.get(&j) {
                            pending.push((j, not_after(&search, *n, o)));
                        }
                        continue;
                    }
                    started = true;
                    layer = new_layer;
                }
                for &n in &layer {
                    best = if best == 0 { n } else { search.better(best, n) };
                }
            }
        }
        for (j, r) in pending {
            reason_of(j, r);
        }
        unvisited.sort_by_key(|u| u.target);
        let search_info = MissionSearch {
            method: method.into(),
            states: search.nodes.len(),
            legs_planned: search.legs_planned,
            seconds: 0.0,
        };
        // The chosen tour's legs, from the anchor.
        let mut legs = Vec::new();
        let mut n = best;
        while let Some(p) = search.nodes[n].parent {
            legs.push((search.nodes[n].last.unwrap_or(0), n));
            n = p;
        }
        legs.reverse();
        let chosen: Vec<(usize, LegOption)> = legs
            .into_iter()
            .map(|(j, n)| {
                let leg = search.nodes[n].leg.take();
                (j, leg)
            })
            .filter_map(|(j, l)| l.map(|l| (j, l)))
            .collect();
        let mut mission = super::assemble::assemble(
            self,
            Chosen {
                anchor: region.anchor,
                targets,
                legs: chosen,
                unvisited,
                params,
                search: search_info,
            },
        );
        mission.search.seconds = t0.elapsed().as_secs_f64();
        Ok(mission)
    }
}

#[cfg(test)]
mod tests {
    use super::spanning_tree_length_m;

    /// Against trees worked by hand: a unit square's corners (three sides, 3), a line given out
    /// of order (its span), one point (0), and a square with its centre (four half-diagonals).
    #[test]
    fn spanning_trees_of_known_point_sets() {
        let square = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!((spanning_tree_length_m(&square) - 3.0).abs() < 1e-12);
        let line = [[5.0, 0.0], [0.0, 0.0], [9.0, 0.0], [2.0, 0.0]];
        assert!((spanning_tree_length_m(&line) - 9.0).abs() < 1e-12);
        assert_eq!(spanning_tree_length_m(&[[3.0, 4.0]]), 0.0);
        let centred = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]];
        let expected = 4.0 * 2f64.sqrt();
        assert!((spanning_tree_length_m(&centred) - expected).abs() < 1e-12);
    }
}
