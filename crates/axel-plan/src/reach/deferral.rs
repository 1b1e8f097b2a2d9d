//! Sleeves that share the part where a better sleeve failed (issue: "once a sleeve fails at an
//! impassable anchor, skip every sleeve that shares the failing part"), deferred rather than
//! dropped.
//!
//! When the passability walk of a sleeve fails at intermediate anchor a_j (the rover tied to
//! a_j cannot reach a cell where a_j leaves the tether), every later sleeve whose SHP starts
//! with the same a_1 … a_j (same vertices, same sides) is likely to fail there too: its
//! tether makes the same turns toward the anchor. Likely, not certainly: the walk's sets are
//! made of the sleeve's own cells, and a sleeve that differs elsewhere (another side of a rock
//! beyond a_j) has other cells next to a_j's edge. So such sleeves are examined after every
//! other one the search yields: skipped while anything else is left, never lost.
//!
//! Entry points: [`FailedPrefixes`] (the prefixes and the test), [`Deferrer`] (the order it
//! makes of a stream of sleeves). May touch: axel-geom's `Shp` (its anchors),
//! [`crate::model`]'s `Failure`.

use std::collections::VecDeque;

use axel_geom::{Shp, Side};

use crate::error::Result;
use crate::model::Failure;

/// A stream of candidates (corridors, best first) reordered by [`FailedPrefixes`]: one that
/// shares a failed prefix waits until the source runs dry, then the waiting ones come in the
/// order they arrived.
#[derive(Debug)]
pub(crate) struct Deferrer<T> {
    failed: FailedPrefixes,
    waiting: VecDeque<T>,
    deferred: usize,
}

impl<T> Default for Deferrer<T> {
    fn default() -> Self {
        Self {
            failed: FailedPrefixes::default(),
            waiting: VecDeque::new(),
            deferred: 0,
        }
    }
}

impl<T> Deferrer<T> {
    /// The next candidate to examine: the source's next that shares no failed prefix (those
    /// that do are set aside), else the first set aside; `None` when both are empty.
    pub(crate) fn next(
        &mut self,
        shp_of: impl Fn(&T) -> &Shp,
        source: &mut dyn FnMut() -> Result<Option<T>>,
    ) -> Result<Option<T>> {
        while let Some(c) = source()? {
            if self.failed.shares(shp_of(&c)) {
                self.waiting.push_back(c);
                self.deferred += 1;
            } else {
                return Ok(Some(c));
            }
        }
        Ok(self.waiting.pop_front())
    }

    /// Records a candidate's failure (see [`FailedPrefixes::record`]).
    pub(crate) fn record(&mut self, shp: &Shp, failure: &Failure) {
        self.failed.record(shp, failure);
    }

    /// Candidates set aside so far.
    pub(crate) fn deferred(&self) -> usize {
        self.deferred
    }
}

/// The tether prefixes a_1 … a_j at which sleeves failed.
#[derive(Debug, Clone, Default)]
pub(crate) struct FailedPrefixes {
    prefixes: Vec<Vec<(u32, Side)>>,
}

impl FailedPrefixes {
    /// Records the part of `shp` where `failure` happened: the anchors a_1 … a_j of an
    /// impassable a_j (other failures are not about a prefix). Nothing is recorded when the
    /// SHP's a_j is not the anchor the walk names (the walk follows the goal cell's tether,
    /// which may differ from the goal point's).
    pub(crate) fn record(&mut self, shp: &Shp, failure: &Failure) {
        let Failure::Impassable {
            anchor_index,
            point,
            ..
        } = *failure
        else {
            return;
        };
        let j = anchor_index;
        if j == 0 || j > shp.anchors.len() || shp.anchors[j - 1].point != point {
            return;
        }
        let prefix: Vec<(u32, Side)> = shp.anchors[..j]
            .iter()
            .map(|a| (a.vertex, a.side))
            .collect();
        if !self.prefixes.contains(&prefix) {
            self.prefixes.push(prefix);
        }
    }

    /// Whether `shp` starts with a recorded prefix.
    pub(crate) fn shares(&self, shp: &Shp) -> bool {
        self.prefixes.iter().any(|p| {
            p.len() <= shp.anchors.len()
                && p.iter()
                    .zip(&shp.anchors)
                    .all(|(&(v, s), a)| a.vertex == v && a.side == s)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axel_geom::Anchor;

    fn shp(anchors: &[(u32, Side)]) -> Shp {
        Shp {
            path: Vec::new(),
            length_m: 0.0,
            anchors: anchors
                .iter()
                .map(|&(vertex, side)| Anchor {
                    point: [f64::from(vertex), 0.0],
                    vertex,
                    hole: None,
                    obstacle_id: None,
                    side,
                })
                .collect(),
            shp_edges: Vec::new(),
        }
    }

    fn impassable_at(j: usize, vertex: u32) -> Failure {
        Failure::Impassable {
            anchor_index: j,
            point: [f64::from(vertex), 0.0],
            reachable_cells: 10,
            miss_deg: None,
        }
    }

    #[test]
    fn deferred_sleeves_come_after_the_others_in_their_order_and_none_is_lost() {
        use Side::{Left, Right};
        // Best first: A fails at a_2; B and D share A's a_1, a_2; C and E do not.
        let stream = vec![
            ("A", shp(&[(7, Left), (9, Right)])),
            ("B", shp(&[(7, Left), (9, Right), (4, Left)])),
            ("C", shp(&[(7, Left), (9, Left)])),
            ("D", shp(&[(7, Left), (9, Right), (5, Right)])),
            ("E", shp(&[(8, Right)])),
        ];
        let mut source = stream.into_iter();
        let mut next_of_source = || Ok(source.next());
        let mut d = Deferrer::default();
        let mut order = Vec::new();
        while let Some((name, s)) = d.next(|c: &(&str, Shp)| &c.1, &mut next_of_source).unwrap() {
            if name == "A" {
                d.record(&s, &impassable_at(2, 9));
            }
            order.push(name);
        }
        assert_eq!(order, ["A", "C", "E", "B", "D"]);
        assert_eq!(d.deferred(), 2);
    }

    #[test]
    fn a_failure_at_a_j_defers_the_sleeves_with_the_same_first_j_anchors_only() {
        use Side::{Left, Right};
        let mut failed = FailedPrefixes::default();
        let first = shp(&[(7, Left), (9, Right), (12, Left)]);
        failed.record(&first, &impassable_at(2, 9));
        // Same a_1, a_2 (and more beyond): shares; another side or vertex: does not.
        assert!(failed.shares(&shp(&[(7, Left), (9, Right)])));
        assert!(failed.shares(&shp(&[(7, Left), (9, Right), (30, Right)])));
        assert!(!failed.shares(&shp(&[(7, Left), (9, Left)])));
        assert!(!failed.shares(&shp(&[(7, Left)])));
        assert!(!failed.shares(&shp(&[(8, Left), (9, Right)])));
        // Other failures, and an a_j the SHP does not have there, record nothing.
        let mut none = FailedPrefixes::default();
        none.record(&first, &Failure::GoalBlocked);
        none.record(&first, &impassable_at(2, 12));
        none.record(&first, &impassable_at(5, 9));
        assert!(!none.shares(&first));
    }
}
