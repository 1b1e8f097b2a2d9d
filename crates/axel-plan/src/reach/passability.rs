//! Passability (Definition 4.7) and the inner loop of Fig. 4.8 on a reachable-set grid: from
//! the goal back to the anchor, anchor by anchor.
//!
//! Entry point: [`walk`] → [`Walk`] (the anchor reachable sets `C_j` found, their union) or a
//! [`Failure`] that says which anchor is impassable and by how many degrees the tether angle
//! misses the controllable limit.
//!
//! The walk: start at the goal's cell `q`, whose taut tether has the intermediate anchors
//! `a_1 … a_k`. `C_k(q)` is the set of cells reachable from `q` while tied to `a_k` — the
//! 4-connected component of `q` among usable cells (free, controllable, within the tether
//! length — see [`super::grid`]) whose taut tether still holds `a_k` (its most immediate
//! anchor is `a_k` or a corner the tether wraps beyond it). `a_k` is passable when `C_k`
//! borders a usable cell whose tether no longer holds `a_k` but holds `a_{k−1}`: crossing the
//! SHP edge (the extension of `a_{k−1} a_k` past `a_k`) there removes `a_k` from the tether.
//! `C_k` and those crossing cells start `C_{k−1}`, and so on down to `a_0`, whose set must
//! hold the anchor's own cell: the rover is back at the anchor.
//!
//! Reading "tied to a_j" as "a_j on the tether" (rather than "a_j the most immediate anchor")
//! lets the rover pass behind another snagging obstacle on the way, the tether catching on it
//! — on the real wall every positive obstacle casts a shadow down-slope from the anchor, and
//! the strict reading would forbid crossing any of them. With this reading the walk succeeds
//! exactly when goal and anchor are connected through usable cells of the sleeve
//! ([`connected`], the whole-sleeve computation); a test checks that on random terrains.
//!
//! May touch: [`super::grid`] (read only), [`crate::world`]'s `AngleLimits`, [`crate::model`]'s
//! `Failure`, axel-geom's shortest-path map (its tree).

use axel_geom::spmap::ROOT_PARENT;
use rayon::prelude::*;

use super::cell_bits::CellBits;
use super::grid::{CONTROLLABLE, FITS, FREE, IN_SLEEVE, ReachGrid, USABLE};
use crate::model::Failure;
use crate::world::AngleLimits;

/// A successful walk: the chain of anchors and the anchor reachable sets found.
#[derive(Debug, Clone)]
pub struct Walk {
    /// Tree nodes a₀ … a_k (a₀ first) of the goal's taut tether.
    pub(crate) chain: Vec<u32>,
    /// Cells (window indices) of the union of the sets, in the order the walk found them:
    /// the goal's `C_k` first, then what each `C_{j−1}` adds to `C_j`.
    cells: Vec<usize>,
    /// `ends[j]`: `C_j` is `cells[..ends[j]]` (the sets are nested, `C_j ⊆ C_{j−1}`).
    ends: Vec<usize>,
}

impl Walk {
    /// The cells (window indices) of each `C_j`, `j = 0 … k`.
    pub(crate) fn sets(&self) -> impl ExactSizeIterator<Item = &[usize]> + '_ {
        self.ends.iter().map(|&e| &self.cells[..e])
    }

    /// Every cell of the union of the reachable sets, as a mask over the grid's window.
    pub(crate) fn union_mask(&self, grid: &ReachGrid) -> Vec<bool> {
        let mut m = vec![false; grid.flags.len()];
        for &i in &self.cells {
            m[i] = true;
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

/// The 4-connected component of `seeds` among cells that `allowed` admits, sorted (the
/// tests' oracles flood with it).
#[cfg(test)]
pub(crate) fn flood(
    grid: &ReachGrid,
    seeds: &[usize],
    allowed: impl Fn(usize) -> bool,
) -> Vec<usize> {
    let mut out = flood_with_mask(grid, seeds, allowed).1;
    out.sort_unstable();
    out
}

/// The 4-connected component of `seeds` among cells that `allowed` admits, as a mask over
/// the window and its cell count.
pub(crate) fn flood_mask(
    grid: &ReachGrid,
    seeds: &[usize],
    allowed: impl Fn(usize) -> bool,
) -> (Vec<bool>, usize) {
    let (mask, cells) = flood_with_mask(grid, seeds, allowed);
    (mask, cells.len())
}

/// The component as a mask and as its cells in flooding order.
fn flood_with_mask(
    grid: &ReachGrid,
    seeds: &[usize],
    allowed: impl Fn(usize) -> bool,
) -> (Vec<bool>, Vec<usize>) {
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
    (seen, out)
}

/// θ_max at window cell `i` toward the side of its tether angle (its local slope and the
/// tether's elevation), radians; negative where not even straight up-slope holds.
pub(crate) fn cell_limit(grid: &ReachGrid, limits: &AngleLimits, i: usize) -> f64 {
    limits.limit_cell(
        f64::from(grid.at_or_outside(i).alpha),
        f64::from(grid.at_or_outside(i).angle),
        f64::from(grid.at_or_outside(i).elevation),
    )
}

/// The tether angle at window cell `i` minus its limit there on that side, degrees.
fn miss_deg(grid: &ReachGrid, limits: &AngleLimits, i: usize) -> f64 {
    let theta = f64::from(grid.at_or_outside(i).angle);
    let lim = cell_limit(grid, limits, i);
    if lim < 0.0 {
        theta.abs().to_degrees()
    } else {
        (theta.abs() - lim).to_degrees()
    }
}

/// For every tree node, the deepest `j` such that `chain[j]` is the node or one of its
/// ancestors: a cell whose most immediate anchor is node `n` is "tied to" `a_j` (has `a_j` on
/// its taut tether) exactly when `level[n] ≥ j`.
fn chain_levels(grid: &ReachGrid, chain: &[u32]) -> Vec<usize> {
    let n = grid.map.node_count();
    let mut on_chain = vec![usize::MAX; n];
    for (j, &c) in chain.iter().enumerate() {
        on_chain[c as usize] = j;
    }
    let mut level = vec![0usize; n];
    // Parents are created before their children, so one pass in index order suffices.
    for i in 0..n {
        level[i] = if on_chain[i] == usize::MAX {
            let parent = grid.map.node(i as u32).parent;
            if parent == ROOT_PARENT {
                0
            } else {
                level[parent as usize]
            }
        } else {
            on_chain[i]
        };
    }
    level
}

/// The Fig. 4.8 walk on `grid` from the goal's window cell `goal` back to the anchor's `anchor`.
///
/// "Tied to `a_j`" (Definition 4.8) is read as "with `a_j` on the taut tether": while the rover
/// is tied to `a_j` its tether may wrap further corners beyond `a_j` (the rover may pass
/// behind another obstacle and the tether catches on it). `C_j` is then the component of the
/// usable cells whose tether holds `a_j`, and crossing its SHP edge removes `a_j` from the
/// tether. With that reading the walk succeeds exactly when the goal and the anchor are
/// connected through usable cells of the sleeve ([`connected`]; a test checks the two agree).
pub(crate) fn walk(
    grid: &ReachGrid,
    limits: &AngleLimits,
    goal: usize,
    anchor: usize,
    tether_length_m: f64,
) -> Result<Walk, Failure> {
    let f = grid.flags[goal];
    if f & IN_SLEEVE == 0 || f & FREE == 0 {
        return Err(Failure::GoalBlocked);
    }
    if f & FITS == 0 {
        return Err(Failure::TetherTooShort {
            needed_m: f64::from(grid.at_or_outside(goal).tether_m),
            limit_m: tether_length_m,
        });
    }
    let chain = grid.map.chain_to(grid.at_or_outside(goal).node);
    let k = chain.len() - 1;
    if f & CONTROLLABLE == 0 {
        let theta = f64::from(grid.at_or_outside(goal).angle);
        let lim = cell_limit(grid, limits, goal);
        return Err(Failure::GoalNotControllable {
            anchor_index: k,
            tether_angle_deg: theta.to_degrees(),
            theta_max_deg: lim.to_degrees(),
            miss_deg: miss_deg(grid, limits, goal),
        });
    }
    let level = chain_levels(grid, &chain);
    // Each sleeve cell's level, read from the window's slot (not through its whole record);
    // `u32::MAX` for none.
    let cell_level: Vec<u32> = grid
        .cells
        .par_iter()
        .with_min_len(1 << 14)
        .map(|c| level.get(c.node as usize).map_or(u32::MAX, |&l| l as u32))
        .collect();
    let level_of = |i: usize| match grid.slot[i] {
        u32::MAX => None,
        s => match cell_level[s as usize] {
            u32::MAX => None,
            l => Some(l as usize),
        },
    };
    let usable = |i: usize| grid.flags[i] & USABLE == USABLE;
    // C_{j−1} ⊇ C_j: the sets grow in one vector, each level flooding only from its new seeds
    // (the crossings found so far whose level admits them); `seen` marks the cells of the
    // current set, `queued` the cells waiting in the frontier.
    let n = grid.flags.len();
    let mut seen = CellBits::new(n);
    let mut queued = CellBits::new(n);
    let mut cells: Vec<usize> = Vec::new();
    let mut ends = Vec::with_capacity(k + 1);
    let mut frontier = vec![goal];
    queued.set(goal, true);
    let mut stack = Vec::new();
    for j in (0..=k).rev() {
        let admitted = |i: usize| usable(i) && level_of(i).is_some_and(|l| l >= j);
        let new_from = cells.len();
        for &i in &frontier {
            if !seen.contains(i) && admitted(i) {
                seen.set(i, true);
                stack.push(i);
            }
        }
        while let Some(i) = stack.pop() {
            cells.push(i);
            for nb in neighbours4(grid, i) {
                if !seen.contains(nb) && admitted(nb) {
                    seen.set(nb, true);
                    stack.push(nb);
                }
            }
        }
        // The frontier keeps the crossings tied to an anchor further down the tether; those
        // bordering older cells were found by earlier levels.
        frontier.retain(|&i| {
            let keep = !seen.contains(i) && level_of(i).is_some_and(|l| l < j);
            queued.set(i, keep);
            keep
        });
        // New crossings: usable cells next to this level's new cells whose tether has lost a_j.
        for &i in &cells[new_from..] {
            for nb in neighbours4(grid, i) {
                if !seen.contains(nb)
                    && !queued.contains(nb)
                    && usable(nb)
                    && level_of(nb).is_some_and(|l| l < j)
                {
                    queued.set(nb, true);
                    frontier.push(nb);
                }
            }
        }
        if j == 0 {
            if seen.contains(anchor) || grid.dock.iter().any(|&d| seen.contains(d)) {
                ends.push(cells.len());
                break;
            }
            let (_, best_same) = border_misses(grid, limits, &cells, &seen, &level_of, j);
            return Err(Failure::NoReturn {
                reachable_cells: cells.len(),
                miss_deg: best_same,
            });
        }
        if frontier.is_empty() {
            let (best_cross, best_same) = border_misses(grid, limits, &cells, &seen, &level_of, j);
            return Err(Failure::Impassable {
                anchor_index: j,
                point: grid.map.node(chain[j]).point,
                reachable_cells: cells.len(),
                miss_deg: best_cross.or(best_same),
            });
        }
        ends.push(cells.len());
    }
    ends.reverse();
    Ok(Walk { chain, cells, ends })
}

/// For a walk that failed at level `j` with the set `cells` (marked in `in_set`): the smallest
/// miss of the controllable angle (degrees) among the cells bordering it that are open (in the
/// sleeve, free, within the tether) but not usable — across the SHP edge (tether without a_j),
/// and on a_j's own side; `None` where there is none.
fn border_misses(
    grid: &ReachGrid,
    limits: &AngleLimits,
    cells: &[usize],
    in_set: &CellBits,
    level_of: &dyn Fn(usize) -> Option<usize>,
    j: usize,
) -> (Option<f64>, Option<f64>) {
    let mut best_cross: Option<f64> = None;
    let mut best_same: Option<f64> = None;
    for &i in cells {
        for n in neighbours4(grid, i) {
            if in_set.contains(n) {
                continue;
            }
            let Some(l) = level_of(n) else { continue };
            let fl = grid.flags[n];
            let open = fl & (IN_SLEEVE | FREE | FITS) == (IN_SLEEVE | FREE | FITS);
            let keep_min = |b: &mut Option<f64>| {
                let m = miss_deg(grid, limits, n);
                *b = Some(b.map_or(m, |x: f64| x.min(m)));
            };
            if l < j {
                if fl & USABLE != USABLE && open {
                    keep_min(&mut best_cross);
                }
            } else if open && fl & CONTROLLABLE == 0 {
                keep_min(&mut best_same);
            }
        }
    }
    (best_cross, best_same)
}

/// The whole-sleeve computation: whether the goal's and the anchor's cells are connected
/// through usable cells of the sleeve (4-connected). The walk's oracle in the tests.
#[cfg(test)]
pub(crate) fn connected(grid: &ReachGrid, goal: usize, anchor: usize) -> bool {
    let set = flood(grid, &[goal], |i| grid.flags[i] & USABLE == USABLE);
    set.binary_search(&anchor).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllabilityChoice, PlanParams, Planner};
    use axel_terrain::Dem;
    use proptest::prelude::*;

    /// The walk as it was first written (each `C_j` flooded afresh from the whole of `C_{j+1}`
    /// and the crossings): the reference the incremental walk must equal, set by set.
    #[allow(clippy::too_many_lines)]
    fn reference_walk(
        grid: &ReachGrid,
        limits: &AngleLimits,
        goal: usize,
        anchor: usize,
        tether_length_m: f64,
    ) -> Result<Vec<Vec<usize>>, Failure> {
        let f = grid.flags[goal];
        if f & IN_SLEEVE == 0 || f & FREE == 0 {
            return Err(Failure::GoalBlocked);
        }
        if f & FITS == 0 {
            return Err(Failure::TetherTooShort {
                needed_m: f64::from(grid.at_or_outside(goal).tether_m),
                limit_m: tether_length_m,
            });
        }
        let chain = grid.map.chain_to(grid.at_or_outside(goal).node);
        let k = chain.len() - 1;
        if f & CONTROLLABLE == 0 {
            let theta = f64::from(grid.at_or_outside(goal).angle);
            let lim = cell_limit(grid, limits, goal);
            return Err(Failure::GoalNotControllable {
                anchor_index: k,
                tether_angle_deg: theta.to_degrees(),
                theta_max_deg: lim.to_degrees(),
                miss_deg: miss_deg(grid, limits, goal),
            });
        }
        let level = chain_levels(grid, &chain);
        let level_of = |i: usize| {
            let n = grid.at_or_outside(i).node;
            if n == u32::MAX {
                None
            } else {
                Some(level[n as usize])
            }
        };
        let usable = |i: usize| grid.flags[i] & USABLE == USABLE;
        // Seeds of the next sets: the last set and every crossing cell found so far (a crossing
        // cell whose tether has lost more than a_j joins the set of its own level further down).
        let mut frontier = vec![goal];
        let mut sets = Vec::with_capacity(k + 1);
        for j in (0..=k).rev() {
            let set = flood(grid, &frontier, |i| {
                usable(i) && level_of(i).is_some_and(|l| l >= j)
            });
            frontier.retain(|&i| level_of(i).is_some_and(|l| l < j));
            let mut in_set = vec![false; grid.flags.len()];
            for &i in &set {
                in_set[i] = true;
            }
            // The cells bordering the set: across the SHP edge (a_j off the tether, a_{j−1} on
            // it) and the rest of a_j's side.
            let mut crossing = Vec::new();
            let mut best_cross: Option<f64> = None;
            let mut best_same: Option<f64> = None;
            for &i in &set {
                for n in neighbours4(grid, i) {
                    if in_set[n] {
                        continue;
                    }
                    let Some(l) = level_of(n) else { continue };
                    let fl = grid.flags[n];
                    let open = fl & (IN_SLEEVE | FREE | FITS) == (IN_SLEEVE | FREE | FITS);
                    let keep_min = |b: &mut Option<f64>| {
                        let m = miss_deg(grid, limits, n);
                        *b = Some(b.map_or(m, |x: f64| x.min(m)));
                    };
                    if l < j {
                        if fl & USABLE == USABLE {
                            crossing.push(n);
                        } else if open {
                            keep_min(&mut best_cross);
                        }
                    } else if l >= j && open && fl & CONTROLLABLE == 0 {
                        keep_min(&mut best_same);
                    }
                }
            }
            let reachable_cells = set.len();
            if j == 0 {
                if in_set[anchor] || grid.dock.iter().any(|&d| in_set[d]) {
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
                    point: grid.map.node(chain[j]).point,
                    reachable_cells,
                    miss_deg: best_cross.or(best_same),
                });
            }
            crossing.sort_unstable();
            crossing.dedup();
            // C_{j−1} grows from C_j and the crossings (C_j ⊆ C_{j−1}).
            frontier.extend(set.iter().copied().chain(crossing));
            frontier.sort_unstable();
            frontier.dedup();
            sets.push(set);
        }
        sets.reverse();
        Ok(sets)
    }

    /// The anchor-by-anchor walk and the whole-sleeve connectivity agree on every sleeve
    /// of random box fields on a 30° plane, for several μ. Cases whose field has no sleeve
    /// between the points, and sleeves that miss a point, check nothing: the test counts the
    /// sleeves it did compare and needs most cases to have given some.
    #[test]
    fn walk_agrees_with_whole_sleeve_connectivity() {
        use proptest::test_runner::{Config, TestRunner};
        const CASES: u32 = 64;
        let strategy = (
            proptest::collection::vec((10.0f64..110.0, 15.0f64..110.0, 3.0f64..12.0), 1..8),
            0.2f64..0.6,
            20.0f64..100.0,
        );
        let checked = std::cell::Cell::new((0usize, 0usize)); // (cases with a sleeve, sleeves)
        // A runner, unlike `proptest!`, knows no source file unless told: without it the
        // cases saved in proptest-regressions/ would never be read back (nor new ones saved).
        let config = Config {
            cases: CASES,
            source_file: Some(file!()),
            ..Config::default()
        };
        TestRunner::new(config)
            .run(&strategy, |(boxes, mu, gx)| {
                let t = 30f64.to_radians().tan();
                let dem = Dem::from_fn(120, 130, 1.0, 1.0, |x, y| {
                    let up = boxes
                        .iter()
                        .any(|&(bx, by, s)| x >= bx && x <= bx + s && y >= by && y <= by + s);
                    -y * t + if up { 2.0 } else { 0.0 }
                })
                .unwrap();
                let params = PlanParams {
                    controllability: ControllabilityChoice::Coulomb { mu },
                    ..PlanParams::default()
                };
                let planner = Planner::new(&dem, params).unwrap();
                let (anchor, goal) = ([60.0, 3.0], [gx.round(), 125.0]);
                let Ok(set) = planner.sleeves(anchor, goal, 6) else {
                    return Ok(());
                };
                let mut sleeves = 0;
                for k in 0..set.sleeves.len() {
                    let grid = planner.reach_grid(&set, k).unwrap();
                    let (Some(g), Some(a)) = (grid.index(goal[0] as usize, 125), grid.index(60, 3))
                    else {
                        continue;
                    };
                    if grid.flags[g] & IN_SLEEVE == 0 || grid.flags[a] & IN_SLEEVE == 0 {
                        continue;
                    }
                    sleeves += 1;
                    let got = walk(&grid, planner.angle_limits(), g, a, 1e9);
                    prop_assert_eq!(got.is_ok(), connected(&grid, g, a), "sleeve {}", k);
                    // The incremental walk equals the first one, set by set (as sets of cells).
                    let want = reference_walk(&grid, planner.angle_limits(), g, a, 1e9);
                    match (&got, &want) {
                        (Ok(w), Ok(sets)) => {
                            let got_sets: Vec<Vec<usize>> = w
                                .sets()
                                .map(|s| {
                                    let mut v = s.to_vec();
                                    v.sort_unstable();
                                    v
                                })
                                .collect();
                            prop_assert_eq!(&got_sets, sets, "sleeve {}", k);
                        }
                        (Err(e), Err(f)) => prop_assert_eq!(e, f, "sleeve {}", k),
                        _ => prop_assert!(false, "sleeve {k}: {got:?} vs {want:?}"),
                    }
                }
                let (c, n) = checked.get();
                checked.set((c + usize::from(sleeves > 0), n + sleeves));
                Ok(())
            })
            .unwrap();
        let (cases, sleeves) = checked.get();
        // Boxes cover at most 7 × 144 m² of the 15,600 m² field: most fields leave a way down.
        assert!(
            cases >= CASES as usize * 3 / 4,
            "only {cases} of {CASES} cases compared a sleeve"
        );
        assert!(sleeves >= cases, "{sleeves} sleeves in {cases} cases");
        eprintln!("{cases} of {CASES} cases compared {sleeves} sleeves");
    }
}
