//! Passability (Definition 4.7) and the inner loop of Fig. 4.8 on a reachable-set grid: from
//! the goal back to the anchor, anchor by anchor.
//!
//! Entry point: [`walk`] → [`Walk`] (the anchor reachable sets `C_j` found, their union) or a
//! [`Failure`] that says which anchor is impassable and by how many degrees the tether angle
//! misses the controllable limit.
//!
//! The walk, as the thesis states it: start at the goal's cell `q`, tied to the goal's most
//! immediate anchor `a_k`. `C_k(q)` is the set of cells reachable from `q` while tied to `a_k`:
//! the 4-connected component of `q` among usable cells (free, controllable, within the tether
//! length — see [`crate::reach`]) whose most immediate anchor is `a_k`. `a_k` is passable when
//! `C_k` borders a usable cell whose most immediate anchor is `a_{k−1}` — crossing the SHP edge
//! (the extension of `a_{k−1} a_k` past `a_k`) there removes `a_k` from the tether. Those
//! crossing cells are the (set-valued) start of `C_{k−1}`, and so on down to `a_0`, whose set
//! must hold the anchor's own cell: the rover is back at the anchor.
//!
//! May touch: [`crate::reach`] (read only).

use crate::reach::{CONTROLLABLE, FITS, FREE, IN_SLEEVE, ReachGrid, USABLE};

/// Why a sleeve admits no ascent.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// The goal's cell is an obstacle or has no data.
    GoalBlocked,
    /// The taut tether to the goal is longer than the tether.
    TetherTooShort {
        /// Length of the taut tether to the goal, metres.
        needed_m: f64,
        /// The tether's length, metres.
        limit_m: f64,
    },
    /// The rover is not controllable at the goal: its tether angle exceeds the limit.
    GoalNotControllable {
        /// Index of the goal's most immediate anchor (0 = a₀).
        anchor_index: usize,
        /// Tether angle at the goal in its slope plane, degrees.
        tether_angle_deg: f64,
        /// The controllable limit there, degrees (negative: not even straight up-slope).
        theta_max_deg: f64,
        /// By how much the angle misses the limit, degrees.
        miss_deg: f64,
    },
    /// Intermediate anchor `a_j` is impassable: no usable cell across its SHP edge borders
    /// its reachable set.
    Impassable {
        /// `j ≥ 1`, the anchor's index along the tether from a₀.
        anchor_index: usize,
        /// Its position, metres.
        point: [f64; 2],
        /// Cells of its reachable set.
        reachable_cells: usize,
        /// The smallest amount by which a cell bordering the set, tied to the next anchor down
        /// the tether (or, when none borders it, tied to this one), misses the controllable
        /// angle, degrees; `None` when every bordering cell is blocked or out of tether.
        miss_deg: Option<f64>,
    },
    /// The anchor a₀'s reachable set, entered from the last crossing, does not reach the
    /// anchor's own cell.
    NoReturn {
        /// Cells of a₀'s reachable set.
        reachable_cells: usize,
        /// As for [`Failure::Impassable`].
        miss_deg: Option<f64>,
    },
}

/// A successful walk: the chain of anchors and the anchor reachable sets found.
#[derive(Debug, Clone)]
pub struct Walk {
    /// Tree nodes a₀ … a_k (a₀ first) of the goal's taut tether.
    pub(crate) chain: Vec<u32>,
    /// Cells (window indices) of each `C_j`, `j = 0 … k`.
    pub(crate) sets: Vec<Vec<usize>>,
}

impl Walk {
    /// Every cell of the union of the reachable sets, as a mask over the grid's window.
    pub(crate) fn union_mask(&self, grid: &ReachGrid) -> Vec<bool> {
        let mut m = vec![false; grid.flags.len()];
        for set in &self.sets {
            for &i in set {
                m[i] = true;
            }
        }
        m
    }
}

/// 4-neighbours of window index `i`.
pub(crate) fn neighbours4(grid: &ReachGrid, i: usize) -> impl Iterator<Item = usize> + '_ {
    let (c, r) = (i % grid.cols, i / grid.cols);
    let cols = grid.cols;
    [
        (c > 0).then(|| i - 1),
        (c + 1 < cols).then(|| i + 1),
        (r > 0).then(|| i - cols),
        (r + 1 < grid.rows).then(|| i + cols),
    ]
    .into_iter()
    .flatten()
}

/// The 4-connected component of `seeds` among cells that `allowed` admits.
pub(crate) fn flood(
    grid: &ReachGrid,
    seeds: &[usize],
    allowed: impl Fn(usize) -> bool,
) -> Vec<usize> {
    let mut seen = vec![false; grid.flags.len()];
    let mut out = Vec::new();
    let mut stack: Vec<usize> = seeds.iter().copied().filter(|&i| allowed(i)).collect();
    for &i in &stack {
        seen[i] = true;
    }
    while let Some(i) = stack.pop() {
        out.push(i);
        for j in neighbours4(grid, i) {
            if !seen[j] && allowed(j) {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    out.sort_unstable();
    out
}

/// The tether angle at window cell `i` minus its row's limit on that side, degrees.
fn miss_deg(grid: &ReachGrid, limits: &crate::reach::AngleLimits, i: usize) -> f64 {
    let (_, row) = grid.cell(i);
    let theta = f64::from(grid.angle[i]);
    let lim = limits.limit_toward(row, theta);
    if lim < 0.0 {
        theta.abs().to_degrees()
    } else {
        (theta.abs() - lim).to_degrees()
    }
}

/// The Fig. 4.8 walk on `grid` from the goal's window cell `goal` back to the anchor's `anchor`.
pub(crate) fn walk(
    grid: &ReachGrid,
    limits: &crate::reach::AngleLimits,
    goal: usize,
    anchor: usize,
    tether_length_m: f64,
) -> Result<Walk, Failure> {
    let f = grid.flags[goal];
    debug_assert!(f & IN_SLEEVE != 0);
    if f & FREE == 0 {
        return Err(Failure::GoalBlocked);
    }
    if f & FITS == 0 {
        return Err(Failure::TetherTooShort {
            needed_m: f64::from(grid.tether_m[goal]),
            limit_m: tether_length_m,
        });
    }
    let chain = grid.map.chain_to(grid.node[goal]);
    let k = chain.len() - 1;
    if f & CONTROLLABLE == 0 {
        let (_, row) = grid.cell(goal);
        let theta = f64::from(grid.angle[goal]);
        let lim = limits.limit_toward(row, theta);
        return Err(Failure::GoalNotControllable {
            anchor_index: k,
            tether_angle_deg: theta.to_degrees(),
            theta_max_deg: lim.to_degrees(),
            miss_deg: miss_deg(grid, limits, goal),
        });
    }
    let usable = |i: usize| grid.flags[i] & USABLE == USABLE;
    let mut frontier = vec![goal];
    let mut sets = Vec::with_capacity(k + 1);
    for j in (0..=k).rev() {
        let tied = chain[j];
        let set = flood(grid, &frontier, |i| usable(i) && grid.node[i] == tied);
        // The cells bordering the set: crossing cells (tied to a_{j−1}) and the rest.
        let next = j.checked_sub(1).map(|jj| chain[jj]);
        let mut crossing = Vec::new();
        let mut best_cross: Option<f64> = None;
        let mut best_same: Option<f64> = None;
        let mut in_set = vec![false; grid.flags.len()];
        for &i in &set {
            in_set[i] = true;
        }
        for &i in &set {
            for n in neighbours4(grid, i) {
                if in_set[n] {
                    continue;
                }
                let fl = grid.flags[n];
                let open = fl & (IN_SLEEVE | FREE | FITS) == (IN_SLEEVE | FREE | FITS);
                if Some(grid.node[n]) == next {
                    if fl & USABLE == USABLE {
                        crossing.push(n);
                    } else if open {
                        let m = miss_deg(grid, limits, n);
                        best_cross = Some(best_cross.map_or(m, |b: f64| b.min(m)));
                    }
                } else if grid.node[n] == tied && open && fl & CONTROLLABLE == 0 {
                    let m = miss_deg(grid, limits, n);
                    best_same = Some(best_same.map_or(m, |b: f64| b.min(m)));
                }
            }
        }
        let reachable_cells = set.len();
        if j == 0 {
            if in_set[anchor] {
                sets.push(set);
                break;
            }
            return Err(Failure::NoReturn {
                reachable_cells,
                miss_deg: best_same,
            });
        }
        if crossing.is_empty() {
            return Err(Failure::Impassable {
                anchor_index: j,
                point: grid.map.node(tied).point,
                reachable_cells,
                miss_deg: best_cross.or(best_same),
            });
        }
        crossing.sort_unstable();
        crossing.dedup();
        sets.push(set);
        frontier = crossing;
    }
    sets.reverse();
    Ok(Walk { chain, sets })
}
