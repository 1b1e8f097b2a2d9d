//! From the mask of compatible points to obstacle regions: diagonal contacts bridged, interiors
//! filled (Fig. 4.5d), 8-connected groups labelled in raster order.
//!
//! Entry points: [`bridge_diagonals`] (in place on the mask), [`Regions::from_mask`] (fill and
//! group, on row runs), [`Regions::write_labels`].
//!
//! Rules (each one mirrored by the brute-force reference in the tests):
//! - Bridging: while some 2 × 2 block holds two mask cells on one diagonal and two free cells
//!   on the other, every such block is made solid (all blocks of a round at once). A region
//!   then never touches itself or another region at a corner only, so its boundary is a
//!   simple polygon; bridging only adds cells.
//! - Fill: free cells (no-data included) that no 4-connected path of free cells links to the
//!   DEM border are enclosed and join the region around them; an obstacle nested inside
//!   another's ring joins it too.
//! - Groups: 8-connected components of the filled mask (after bridging 8- and 4-connectivity
//!   agree), numbered 1, 2, … in raster order of their first cell.
//!
//! May touch: the mask and the label grid it is given.

use rayon::prelude::*;

/// Makes every checkerboard 2 × 2 block of `mask` (w × h, 0/1) solid, round after round,
/// until none is left. Returns the number of cells added.
pub(crate) fn bridge_diagonals(mask: &mut [u8], w: usize, h: usize) -> usize {
    if w < 2 || h < 2 {
        return 0;
    }
    // Round 1 scans every block; later rounds only the blocks around added cells.
    let mut blocks: Vec<usize> = mask
        .par_chunks(w)
        .take(h - 1)
        .enumerate()
        .flat_map_iter(|(r, _)| {
            let (top, bot) = (&mask[r * w..(r + 1) * w], &mask[(r + 1) * w..(r + 2) * w]);
            // A branch-free pass first (vectorised); positions only where it found one.
            let mut any = 0u8;
            for (((&a, &b), &d), &e) in top.iter().zip(&top[1..]).zip(bot).zip(&bot[1..]) {
                any |= (a & e & !(b | d)) | (b & d & !(a | e));
            }
            let found = any & 1 != 0;
            (0..if found { w - 1 } else { 0 })
                .filter_map(move |c| is_checker(top, bot, c).then_some(r * w + c))
        })
        .collect();
    let mut added = 0;
    while !blocks.is_empty() {
        let mut changed = Vec::new();
        for &b in &blocks {
            for cell in [b, b + 1, b + w, b + w + 1] {
                if mask[cell] == 0 {
                    mask[cell] = 1;
                    changed.push(cell);
                }
            }
        }
        added += changed.len();
        let mut next: Vec<usize> = Vec::new();
        for &cell in &changed {
            let (r, c) = (cell / w, cell % w);
            for (br, bc) in [
                (r.wrapping_sub(1), c.wrapping_sub(1)),
                (r.wrapping_sub(1), c),
                (r, c.wrapping_sub(1)),
                (r, c),
            ] {
                if br < h - 1 && bc < w - 1 {
                    let top = &mask[br * w..(br + 1) * w];
                    let bot = &mask[(br + 1) * w..(br + 2) * w];
                    if is_checker(top, bot, bc) {
                        next.push(br * w + bc);
                    }
                }
            }
        }
        next.sort_unstable();
        next.dedup();
        blocks = next;
    }
    added
}

/// Whether the block with top-left cell `c` of rows `top`/`bot` is a checkerboard.
#[inline]
fn is_checker(top: &[u8], bot: &[u8], c: usize) -> bool {
    let (a, b, d, e) = (top[c], top[c + 1], bot[c], bot[c + 1]);
    (a & e & !(b | d) & 1) != 0 || (b & d & !(a | e) & 1) != 0
}

/// A maximal horizontal run of region cells, columns `start..end` of `row`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Run {
    pub row: u32,
    pub start: u32,
    pub end: u32,
}

/// Obstacle regions as row runs, each run tagged with its group (0-based).
#[derive(Debug, Clone)]
pub(crate) struct Regions {
    pub width: usize,
    /// Runs in raster order.
    pub runs: Vec<Run>,
    /// Group (0-based) of each run.
    pub group: Vec<u32>,
    /// Number of groups.
    pub groups: usize,
    /// Cells added by the fill (no-data included).
    pub filled_cells: usize,
}

impl Regions {
    /// Fills the enclosed free cells of `mask` and groups the result.
    pub fn from_mask(mask: &[u8], w: usize, h: usize) -> Self {
        let per_row: Vec<Vec<Run>> = mask
            .par_chunks(w)
            .enumerate()
            .map(|(r, row)| row_runs(row, r as u32))
            .collect();
        let (filled_rows, filled_cells) = fill_holes(&per_row, w, h);
        let runs: Vec<Run> = filled_rows.into_iter().flatten().collect();
        let (group, groups) = group_runs(&runs);
        Self {
            width: w,
            runs,
            group,
            groups,
            filled_cells,
        }
    }

    /// Group (0-based) of the region holding cell (c, r), if any.
    pub fn group_at(&self, c: usize, r: usize) -> Option<u32> {
        let (r, c) = (r as u32, c as u32);
        let k = self.runs.partition_point(|x| (x.row, x.end) <= (r, c));
        self.runs
            .get(k)
            .filter(|x| x.row == r && x.start <= c)
            .map(|_| self.group[k])
    }

    /// Writes group id + 1 into `labels` (w × h, zeroed) for every region cell that holds
    /// data; no-data cells stay 0.
    pub fn write_labels(&self, labels: &mut [u32], nodata: Option<&[bool]>) {
        let w = self.width;
        // Runs per row, by binary search on the raster-ordered runs.
        let first_run = |row: usize| self.runs.partition_point(|r| (r.row as usize) < row);
        labels
            .par_chunks_mut(w * 64)
            .enumerate()
            .for_each(|(band, out)| {
                let row0 = band * 64;
                let rows = out.len() / w;
                let (a, b) = (first_run(row0), first_run(row0 + rows));
                for (run, &g) in self.runs[a..b].iter().zip(&self.group[a..b]) {
                    let r = run.row as usize;
                    for c in run.start as usize..run.end as usize {
                        if nodata.is_none_or(|m| !m[r * w + c]) {
                            out[(r - row0) * w + c] = g + 1;
                        }
                    }
                }
            });
    }
}

/// The runs of set cells of one mask row.
fn row_runs(row: &[u8], r: u32) -> Vec<Run> {
    let mut runs = Vec::new();
    let mut c = 0;
    while c < row.len() {
        if row[c] == 0 {
            c += 1;
            continue;
        }
        let start = c;
        while c < row.len() && row[c] != 0 {
            c += 1;
        }
        runs.push(Run {
            row: r,
            start: start as u32,
            end: c as u32,
        });
    }
    runs
}

/// Disjoint-set forest over run indices; the root of a set is its smallest index.
struct Dsu(Vec<u32>);

impl Dsu {
    fn new(n: usize) -> Self {
        Self((0..n as u32).collect())
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[x as usize];
            self.0[x as usize] = self.0[p as usize];
            x = p;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

/// Calls `f(i, j)` for every pair of runs `a[i]`, `b[j]` (sorted, of consecutive rows) whose
/// column spans, widened by `grow` on each side, overlap.
fn overlapping(a: &[Run], b: &[Run], grow: u32, mut f: impl FnMut(usize, usize)) {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i].start < b[j].end + grow && b[j].start < a[i].end + grow {
            f(i, j);
        }
        if a[i].end < b[j].end {
            i += 1;
        } else {
            j += 1;
        }
    }
}

/// The free runs of a row: the gaps between its region runs.
fn gaps(runs: &[Run], r: u32, w: u32) -> Vec<Run> {
    let mut out = Vec::with_capacity(runs.len() + 1);
    let mut c = 0;
    for run in runs {
        if run.start > c {
            out.push(Run {
                row: r,
                start: c,
                end: run.start,
            });
        }
        c = run.end;
    }
    if c < w {
        out.push(Run {
            row: r,
            start: c,
            end: w,
        });
    }
    out
}

/// Region runs per row with every enclosed free component added; returns them and the
/// number of cells added.
fn fill_holes(per_row: &[Vec<Run>], w: usize, h: usize) -> (Vec<Vec<Run>>, usize) {
    let wu = w as u32;
    // Only rows near region runs can hold holes; free runs elsewhere are whole rows.
    let free: Vec<Vec<Run>> = per_row
        .par_iter()
        .enumerate()
        .map(|(r, runs)| gaps(runs, r as u32, wu))
        .collect();
    let offsets: Vec<usize> = std::iter::once(0)
        .chain(free.iter().scan(0, |acc, v| {
            *acc += v.len();
            Some(*acc)
        }))
        .collect();
    let n = offsets[h];
    let mut dsu = Dsu::new(n);
    for r in 0..h.saturating_sub(1) {
        let (o1, o2) = (offsets[r], offsets[r + 1]);
        overlapping(&free[r], &free[r + 1], 0, |i, j| {
            dsu.union((o1 + i) as u32, (o2 + j) as u32);
        });
    }
    let mut open = vec![false; n];
    for r in 0..h {
        for (i, run) in free[r].iter().enumerate() {
            if r == 0 || r == h - 1 || run.start == 0 || run.end == wu {
                let root = dsu.find((offsets[r] + i) as u32) as usize;
                open[root] = true;
            }
        }
    }
    let mut filled = 0usize;
    let mut out = Vec::with_capacity(h);
    for r in 0..h {
        let holes: Vec<Run> = free[r]
            .iter()
            .enumerate()
            .filter(|&(i, _)| !open[dsu.find((offsets[r] + i) as u32) as usize])
            .map(|(_, run)| *run)
            .collect();
        if holes.is_empty() {
            out.push(per_row[r].clone());
            continue;
        }
        filled += holes
            .iter()
            .map(|run| (run.end - run.start) as usize)
            .sum::<usize>();
        let mut all: Vec<Run> = per_row[r].iter().chain(&holes).copied().collect();
        all.sort_unstable_by_key(|run| run.start);
        let mut merged: Vec<Run> = Vec::with_capacity(all.len());
        for run in all {
            match merged.last_mut() {
                Some(last) if last.end == run.start => last.end = run.end,
                _ => merged.push(run),
            }
        }
        out.push(merged);
    }
    (out, filled)
}

/// 8-connected groups of raster-ordered runs, numbered in raster order of their first run.
fn group_runs(runs: &[Run]) -> (Vec<u32>, usize) {
    let mut dsu = Dsu::new(runs.len());
    // Row starts in `runs`.
    let mut i = 0;
    let mut prev: Option<(usize, usize)> = None;
    while i < runs.len() {
        let row = runs[i].row;
        let mut j = i;
        while j < runs.len() && runs[j].row == row {
            j += 1;
        }
        if let Some((a, b)) = prev
            && runs[a].row + 1 == row
        {
            overlapping(&runs[a..b], &runs[i..j], 1, |p, q| {
                dsu.union((a + p) as u32, (i + q) as u32);
            });
        }
        prev = Some((i, j));
        i = j;
    }
    let mut id = vec![u32::MAX; runs.len()];
    let mut groups = 0u32;
    for k in 0..runs.len() {
        let root = dsu.find(k as u32) as usize;
        if root == k {
            id[k] = groups;
            groups += 1;
        } else {
            id[k] = id[root];
        }
    }
    (id, groups as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> (Vec<u8>, usize, usize) {
        let w = rows[0].len();
        let mask = rows
            .iter()
            .flat_map(|r| r.bytes().map(|b| u8::from(b == b'#')))
            .collect();
        (mask, w, rows.len())
    }

    #[test]
    fn diagonal_contact_is_bridged() {
        let (mut m, w, h) = grid(&["#...", ".#..", "....", "...."]);
        assert_eq!(bridge_diagonals(&mut m, w, h), 2);
        assert_eq!(&m[..8], &[1, 1, 0, 0, 1, 1, 0, 0]);
    }

    #[test]
    fn ring_is_filled_and_nested_obstacle_joins_it() {
        let (m, w, h) = grid(&[
            ".......", ".#####.", ".#...#.", ".#.#.#.", ".#...#.", ".#####.", ".......",
        ]);
        let reg = Regions::from_mask(&m, w, h);
        assert_eq!(reg.groups, 1);
        assert_eq!(reg.filled_cells, 8);
        let mut labels = vec![0; w * h];
        reg.write_labels(&mut labels, None);
        assert_eq!(labels.iter().filter(|&&l| l == 1).count(), 25);
    }

    #[test]
    fn open_ring_and_border_pockets_stay_free() {
        let (m, w, h) = grid(&["#.#", "#.#", "###"]);
        let reg = Regions::from_mask(&m, w, h);
        assert_eq!(reg.filled_cells, 0);
        assert_eq!(reg.groups, 1);
    }

    #[test]
    fn groups_are_numbered_in_raster_order() {
        let (m, w, h) = grid(&["...#", "#...", "....", ".##."]);
        let reg = Regions::from_mask(&m, w, h);
        assert_eq!(reg.groups, 3);
        let mut labels = vec![0; w * h];
        reg.write_labels(&mut labels, None);
        assert_eq!(labels[3], 1);
        assert_eq!(labels[4], 2);
        assert_eq!(labels[13], 3);
    }
}
