//! Detection beyond memory: [`detect_obstacles_streaming`] reads a DEM band by band (each
//! band with a halo of the neighbourhood's reach), writes the label grid as it goes, and
//! gives the same obstacles, statistics and labels as [`super::detect_obstacles`], bit for
//! bit.
//!
//! Passes over the DEM, each reading bands of `band_rows` rows:
//! 1. Plane slopes: each row's mean ∂z/∂y (halo: one row each side), then the model.
//! 2. Pair scan (halo: the neighbourhood's reach in rows) into the obstacle mask; the bands
//!    start on the in-memory scan's band boundaries, so the f32 screens see the same
//!    values. Definition 4.3 components by union–find over the endpoints of the rows still
//!    in reach (a component is counted when its last endpoint leaves the reach).
//! 3. Labels and each obstacle's cell counts (no DEM read when the DEM has no hole).
//! 4. Heights above each obstacle's local plane, added per obstacle in raster order.
//!
//! Between passes 2 and 3 the mask is bridged, filled and grouped whole, by the very code of
//! the in-memory run: obstacles that cross bands are therefore merged exactly, and numbered
//! as in memory (raster order of their first cell). What stays in memory: one band of
//! heights, the mask (1 byte per point, against 10 bytes per point for the in-memory run:
//! heights, no-data mask, labels and obstacle mask), the regions as row runs, and one slope
//! per row.
//!
//! A memory budget means one thing wherever it is given ([`MemoryFit::for_budget`]): the
//! estimated peak the detection may hold — in memory where that run fits, else streamed in
//! the longest bands that fit ([`StreamOptions::within_budget`]), an error where not even
//! 96-row bands do.
//!
//! # Streamed or in memory: the rule
//! Where a detection may run either way (a whole file, and no output that needs the label
//! grid in memory: no GeoJSON or picture), it streams: [`MemoryFit::choose`]. Measured on
//! this project's 2-core machine (`farm-bench -n 5`, `axel detect --dem F --json` against
//! the same with `--stream`, load ≈ 1, release), streaming was both faster and lighter at
//! every size tried: 12M points 0.133 s against 0.156 s (25 against 98 MiB), 24M 0.239 s
//! against 0.306 s (43 against 189 MiB), 100M 0.942 s against 1.220 s (130 against 769
//! MiB); at 400M the issue saw 16.6 s and 0.5 GB streamed against a slower in-memory run
//! peaking at 3.1 GB. The in-memory run is kept where the outputs need its grid, and for a
//! caller that asks for it (`--in-memory`).
//!
//! [`detect_obstacles_streaming_with`] reports to a [`ProgressHook`]: one unit per band of
//! each pass that reads bands (passes 1, 3, 4), one per 96-row band of the pair scan, one
//! for bridging, filling and grouping; a `Break` stops it at the next band.
//!
//! May touch: the [`RowSource`] (read), the labels file it is asked to write.

use std::path::Path;

use rayon::prelude::*;

use super::classify::{LocalPlane, Sums, Tally, add_rows, finish, runs_by_group};
use super::compat::{BAND_ROWS, Neighbourhood, row_trig, scan_rows, settle_mask};
use super::grid::{Grid, Rows};
use super::region::{Regions, bridge_diagonals};
use super::{DetectionParams, DetectionStats, Obstacle, ObstacleClass, check_slopes};
use crate::error::{Result, TerrainError};
use crate::planes::{TerrainModel, row_means};
use crate::progress::{Progress, ProgressHook};
use crate::{Dem, MapFrame, PlaneParams};

/// A DEM that can be read a band of rows at a time.
pub trait RowSource {
    /// (width, height) of the whole grid.
    fn dims(&self) -> (usize, usize);

    /// Rows `row0 .. row0 + rows` as a DEM of the whole width, placed where they lie in
    /// the grid (its origin is the centre of cell (0, `row0`), its map frame the grid's).
    fn read_rows(&mut self, row0: usize, rows: usize) -> Result<Dem>;
}

/// A DEM already in memory, read band by band (tests, and the bench's reference).
#[derive(Debug, Clone, Copy)]
pub struct DemRows<'a>(pub &'a Dem);

impl RowSource for DemRows<'_> {
    fn dims(&self) -> (usize, usize) {
        (self.0.width(), self.0.height())
    }

    fn read_rows(&mut self, row0: usize, rows: usize) -> Result<Dem> {
        self.0.window(0, row0, self.0.width(), rows)
    }
}

/// How to stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamOptions {
    /// Rows per band (rounded up to a multiple of 96, the scan's band).
    pub band_rows: usize,
}

impl Default for StreamOptions {
    /// 960 rows per band.
    fn default() -> Self {
        Self { band_rows: 960 }
    }
}

impl StreamOptions {
    /// Bands of `band_rows` rows (at least 1; rounded up to a multiple of 96 when run).
    pub fn new(band_rows: usize) -> Result<Self> {
        if band_rows == 0 {
            return Err(TerrainError::InvalidParameter {
                name: "band_rows",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(Self { band_rows })
    }

    /// Rows per band as the run uses them: `band_rows` rounded up to a multiple of 96.
    pub fn block_rows(&self) -> usize {
        self.band_rows.max(1).div_ceil(BAND_ROWS) * BAND_ROWS
    }

    /// Bytes a run on a `width` × `height` grid whose neighbourhood reaches `reach_rows`
    /// rows holds at its peak, estimated: the mask (1 byte per point), one band of heights
    /// with its halo (4 bytes of height and 1 no-data flag per point) and one band of labels
    /// (4 bytes per point). The obstacle regions (row runs) and the pair scan's buffers come
    /// on top (they grow with the obstacles, not with the grid), and so do the reader's
    /// buffers and the threads (a few MB whatever the grid).
    pub fn peak_bytes(&self, width: usize, height: usize, reach_rows: usize) -> u64 {
        let block = self.block_rows().min(height) as u64;
        let halo = (block + 2 * reach_rows as u64).min(height as u64);
        let w = width as u64;
        w * height as u64 + w * halo * 5 + w * block * 4
    }

    /// The longest bands (a multiple of 96 rows) whose run on `src` with `params` fits
    /// `budget_bytes` by [`Self::peak_bytes`]; errs when not even one 96-row band fits
    /// (the mask alone needs a byte per point).
    pub fn within_budget(
        src: &mut dyn RowSource,
        params: &DetectionParams,
        budget_bytes: u64,
    ) -> Result<Self> {
        params.validate()?;
        let (w, h) = src.dims();
        Dem::checked_len(w, h)?;
        let first = src.read_rows(0, 1)?;
        let reach = Neighbourhood::new(first.cell_x_m(), first.cell_y_m(), params)?.reach_rows;
        let fits = |bands: usize| {
            Self {
                band_rows: bands * BAND_ROWS,
            }
            .peak_bytes(w, h, reach)
                <= budget_bytes
        };
        if !fits(1) {
            return Err(TerrainError::InvalidParameter {
                name: "memory_budget_mb",
                value: budget_bytes as f64 / f64::from(1u32 << 20),
                reason: "is below what streaming this grid needs with 96-row bands \
                         (1 byte per point for the mask, plus one band)",
            });
        }
        // The largest number of 96-row bands that fits (the estimate grows with the band).
        let most = h.div_ceil(BAND_ROWS).max(1);
        let (mut lo, mut hi) = (1, most);
        while lo < hi {
            let mid = lo + (hi - lo).div_ceil(2);
            if fits(mid) {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        Ok(Self {
            band_rows: lo * BAND_ROWS,
        })
    }
}

/// How a detection on a whole grid fits a memory budget ([`MemoryFit::for_budget`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemoryFit {
    /// The in-memory run fits ([`MemoryFit::in_memory_peak_bytes`]).
    InMemory,
    /// It does not: streamed in these bands, the longest that fit.
    Stream(StreamOptions),
}

impl MemoryFit {
    /// Bytes the in-memory run (read the DEM, its planes, detection) on a `width` ×
    /// `height` grid holds at its peak, estimated: 10 per point — the DEM's heights (4) and
    /// no-data mask (1), the label grid (4) and the obstacle mask (1). The obstacles' own
    /// records and what does not grow with the grid come on top.
    pub fn in_memory_peak_bytes(width: usize, height: usize) -> u64 {
        width as u64 * height as u64 * 10
    }

    /// The one meaning of a memory budget of `budget_bytes` for detection on the whole of
    /// `src` with `params`: the estimated peak the run may hold. In memory where
    /// [`MemoryFit::in_memory_peak_bytes`] fits it; else streamed in the longest bands
    /// whose peak fits ([`StreamOptions::within_budget`]); an error naming
    /// `memory_budget_mb` where not even 96-row bands fit.
    pub fn for_budget(
        src: &mut dyn RowSource,
        params: &DetectionParams,
        budget_bytes: u64,
    ) -> Result<Self> {
        let (w, h) = src.dims();
        if Self::in_memory_peak_bytes(w, h) <= budget_bytes {
            return Ok(Self::InMemory);
        }
        StreamOptions::within_budget(src, params, budget_bytes).map(Self::Stream)
    }

    /// How a detection on the whole of `src` runs (the module doc's rule): in memory when
    /// `needs_grid` (its outputs need the label grid whole) and that fits `budget_bytes`
    /// (else as [`MemoryFit::for_budget`]); otherwise streamed, in `preferred`'s bands where
    /// they fit the budget, else in the longest that do; an error naming `memory_budget_mb`
    /// where not even 96-row bands fit.
    pub fn choose(
        src: &mut dyn RowSource,
        params: &DetectionParams,
        budget_bytes: u64,
        preferred: StreamOptions,
        needs_grid: bool,
    ) -> Result<Self> {
        if needs_grid {
            return Self::for_budget(src, params, budget_bytes);
        }
        let longest = StreamOptions::within_budget(src, params, budget_bytes)?;
        Ok(Self::Stream(StreamOptions {
            band_rows: preferred.block_rows().min(longest.block_rows()),
        }))
    }
}

/// What [`detect_obstacles_streaming`] found: the obstacle table and statistics, without
/// the label grid (it went to the labels file). Serialisable whole (a plain result: it
/// pickles in Python).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StreamedObstacles {
    grid: Grid,
    map: MapFrame,
    params: DetectionParams,
    obstacles: Vec<Obstacle>,
    stats: DetectionStats,
    bands: usize,
    pass_seconds: [f64; 4],
}

impl StreamedObstacles {
    /// Columns of the grid.
    pub fn width(&self) -> usize {
        self.grid.width
    }

    /// Rows of the grid.
    pub fn height(&self) -> usize {
        self.grid.height
    }

    /// Centre of cell (0, 0), [x, y] m (as [`Dem::origin_m`]).
    pub fn origin_m(&self) -> [f64; 2] {
        self.grid.origin_m
    }

    /// Cell size [x, y], m.
    pub fn cell_m(&self) -> [f64; 2] {
        self.grid.cell_m
    }

    /// The DEM's georeference.
    pub fn map_frame(&self) -> &MapFrame {
        &self.map
    }

    /// The parameters used.
    pub fn params(&self) -> &DetectionParams {
        &self.params
    }

    /// Every obstacle, in id order (as [`super::ObstacleMap::obstacles`]).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Number of obstacle groups.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// Whether no obstacle was found.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Number of obstacles of `class`.
    pub fn count(&self, class: ObstacleClass) -> usize {
        self.obstacles.iter().filter(|o| o.class == class).count()
    }

    /// Labelled (obstacle) cells.
    pub fn obstacle_cells(&self) -> usize {
        self.obstacles.iter().map(|o| o.cells).sum()
    }

    /// Counts gathered while detecting (as [`super::ObstacleMap::stats`]).
    pub fn stats(&self) -> &DetectionStats {
        &self.stats
    }

    /// Definition 4.3 obstacles (chains of compatible pairs), beside [`Self::len`].
    pub fn pair_components(&self) -> usize {
        self.stats.pair_components
    }

    /// Bands each pass read.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// Wall-clock seconds of the four passes (slopes; pair scan with bridging, fill and
    /// grouping; labels; heights above the planes), reads included.
    pub fn pass_seconds(&self) -> [f64; 4] {
        self.pass_seconds
    }
}

/// Where the labels go, row band by row band, in raster order.
pub trait LabelSink {
    /// Takes the labels of the next `labels.len() / width` rows.
    fn put_rows(&mut self, labels: &[u32]) -> Result<()>;
}

impl LabelSink for Vec<u32> {
    fn put_rows(&mut self, labels: &[u32]) -> Result<()> {
        self.extend_from_slice(labels);
        Ok(())
    }
}

/// Discards the labels (only the obstacle table is wanted).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoLabels;

impl LabelSink for NoLabels {
    fn put_rows(&mut self, _: &[u32]) -> Result<()> {
        Ok(())
    }
}

/// [`super::detect_obstacles`] on a DEM read band by band from `src`, with the plane model
/// of `plane_params` built on the way (as [`TerrainModel::new`] builds it), the labels
/// handed to `labels` in raster order. Same obstacles, statistics and labels as the
/// in-memory run.
pub fn detect_obstacles_streaming(
    src: &mut dyn RowSource,
    plane_params: &PlaneParams,
    params: &DetectionParams,
    opts: &StreamOptions,
    labels: &mut dyn LabelSink,
) -> Result<StreamedObstacles> {
    detect_obstacles_streaming_with(src, plane_params, params, opts, labels, None)
}

/// [`detect_obstacles_streaming`] reporting to `progress` (see [`ProgressHook`]; the units
/// are in the module's doc); a `Break` from the hook stops it before the next band with
/// [`TerrainError::Cancelled`]. The result is the same with or without a hook.
///
/// Long (about 165 lines) on purpose: its four passes over the file (plane model, pair scan,
/// labels and tallies, heights above the local planes; each 20–30 lines, marked) share the
/// row reader, the progress units and the per-pass clock, and each reads what the one before
/// left; split, they would pass that state around for a single caller.
pub fn detect_obstacles_streaming_with(
    src: &mut dyn RowSource,
    plane_params: &PlaneParams,
    params: &DetectionParams,
    opts: &StreamOptions,
    labels: &mut dyn LabelSink,
    progress: Option<ProgressHook<'_>>,
) -> Result<StreamedObstacles> {
    params.validate()?;
    let (w, h) = src.dims();
    Dem::checked_len(w, h)?;
    let first = src.read_rows(0, 1)?;
    let grid = Grid {
        width: w,
        height: h,
        ..Grid::of(&first)
    };
    let map = *first.map_frame();
    drop(first);
    let nb = Neighbourhood::new(grid.cell_m[0], grid.cell_m[1], params)?;
    let block = opts.block_rows();
    let starts: Vec<usize> = (0..h).step_by(block).collect();
    // Passes 1, 3 and 4: a unit per band; pass 2: one per 96-row scan band, one for the rest.
    let units = 3 * starts.len() + h.div_ceil(BAND_ROWS) + 1;
    let progress = Progress::new(progress, units, "streaming obstacle detection");
    let band_done = || {
        progress.advance(1);
        progress.check()
    };
    let end_of = |a: usize| (a + block).min(h);
    let mut read = |r0: usize, r1: usize| -> Result<Dem> {
        let band = src.read_rows(r0, r1 - r0)?;
        if band.width() != w || band.height() != r1 - r0 {
            return Err(TerrainError::InvalidParameter {
                name: "band",
                value: r0 as f64,
                reason: "the row source returned a band of the wrong size",
            });
        }
        Ok(band)
    };

    let mut pass_seconds = [0.0; 4];
    let mut clock = std::time::Instant::now();
    // Seconds since the last lap into pass_seconds[k].
    let mut lap = |k: usize, at: &mut [f64; 4]| {
        at[k] = clock.elapsed().as_secs_f64();
        clock = std::time::Instant::now();
    };
    // Pass 1: the plane model.
    let mut means = Vec::with_capacity(h);
    for &a in &starts {
        let (b, f) = (end_of(a), a.saturating_sub(1));
        let band = read(f, (end_of(a) + 1).min(h))?;
        means.extend(row_means(&band, f, a..b));
        band_done()?;
    }
    let model = TerrainModel::from_row_means(&means, w, |r| grid.y_m(r), *plane_params)?;
    drop(means);
    let slopes: Vec<f64> = model.planes().iter().map(|p| p.slope_rad).collect();
    check_slopes(&slopes)?;
    lap(0, &mut pass_seconds);

    // Pass 2: the pair scan into the mask.
    let trig = row_trig(&slopes);
    let mut mask = vec![0u8; w * h];
    let mut components = SlidingComponents::default();
    let (mut pairs, mut holes) = (0usize, false);
    for &a in &starts {
        let b = end_of(a);
        let f = a.saturating_sub(nb.reach_rows);
        let band = read(f, (b + nb.reach_rows).min(h))?;
        holes |= band.nodata_count() > 0;
        let rows = Rows::band(grid, f, &band);
        let outs = scan_rows(
            &rows,
            &slopes,
            &trig,
            params,
            &nb,
            (a, b),
            &mut mask,
            &progress,
        );
        progress.check()?;
        for (k, out) in outs.iter().enumerate() {
            pairs += out.pairs;
            // Pairs of later sub-bands reach no row above their first row − reach.
            let next = (a + (k + 1) * BAND_ROWS).min(b);
            components.step(&out.edges, (next.saturating_sub(nb.reach_rows) * w) as u64);
        }
    }
    let pair_components = components.finish();
    let (endpoints, marked) = settle_mask(&mut mask);
    let bridged = bridge_diagonals(&mut mask, w, h);
    let regions = Regions::from_mask(&mask, w, h);
    drop(mask);
    let by_group = runs_by_group(&regions);
    band_done()?;
    lap(1, &mut pass_seconds);

    // Pass 3: labels and cell counts.
    let mut tallies = vec![Tally::new(); regions.groups];
    for &a in &starts {
        let b = end_of(a);
        let band = if holes { Some(read(a, b)?) } else { None };
        let rows = band.as_ref().map(|d| Rows::band(grid, a, d));
        let hole = |c: usize, r: usize| rows.as_ref().is_some_and(|x| x.hole(c, r));
        let mut out = vec![0u32; (b - a) * w];
        let (i, j) = run_range(&regions, a, b);
        for (run, &g) in regions.runs[i..j].iter().zip(&regions.group[i..j]) {
            let r = run.row as usize;
            tallies[g as usize].add_run(run, |c| hole(c, r));
            for c in run.start as usize..run.end as usize {
                if !hole(c, r) {
                    out[(r - a) * w + c] = g + 1;
                }
            }
        }
        labels.put_rows(&out)?;
        band_done()?;
    }
    let planes: Vec<LocalPlane> = tallies.iter().map(|t| t.plane(&slopes, &grid)).collect();
    lap(2, &mut pass_seconds);

    // Pass 4: heights above the local planes, per obstacle in raster order.
    let mut sums = vec![Sums::default(); regions.groups];
    for &a in &starts {
        let b = end_of(a);
        let band = read(a, b)?;
        let rows = Rows::band(grid, a, &band);
        // Groups with a cell in rows a − 1 ..= b: those with a point or a ring cell here.
        let (i, j) = run_range(&regions, a.saturating_sub(1), (b + 1).min(h));
        let mut touched: Vec<u32> = regions.group[i..j].to_vec();
        touched.sort_unstable();
        touched.dedup();
        let mut work: Vec<(u32, Sums)> = touched.iter().map(|&g| (g, sums[g as usize])).collect();
        work.par_iter_mut().for_each(|(g, s)| {
            let g = *g as usize;
            add_rows(&rows, &by_group[g], &planes[g], a..b, s);
        });
        for (g, s) in work {
            sums[g as usize] = s;
        }
        band_done()?;
    }
    let obstacles = (0..regions.groups)
        .map(|g| finish(g as u32 + 1, &tallies[g], &sums[g], &grid))
        .collect();
    lap(3, &mut pass_seconds);
    Ok(StreamedObstacles {
        grid,
        map,
        params: *params,
        obstacles,
        stats: DetectionStats {
            compatible_pairs: pairs,
            compatible_points: endpoints,
            segment_cells: marked - endpoints,
            bridged_cells: bridged,
            filled_cells: regions.filled_cells,
            pair_components,
        },
        bands: starts.len(),
        pass_seconds,
    })
}

/// [`detect_obstacles_streaming`] writing the labels to a u32 `GeoTIFF` at `labels_out`
/// (Deflate strips, as [`crate::write_label_geotiff`] writes them) as they are found.
pub fn detect_obstacles_streaming_to(
    src: &mut dyn RowSource,
    plane_params: &PlaneParams,
    params: &DetectionParams,
    opts: &StreamOptions,
    labels_out: &Path,
) -> Result<StreamedObstacles> {
    detect_obstacles_streaming_to_with(src, plane_params, params, opts, labels_out, None)
}

/// [`detect_obstacles_streaming_to`] reporting to `progress` (as
/// [`detect_obstacles_streaming_with`]); a stopped run leaves no labels file.
pub fn detect_obstacles_streaming_to_with(
    src: &mut dyn RowSource,
    plane_params: &PlaneParams,
    params: &DetectionParams,
    opts: &StreamOptions,
    labels_out: &Path,
    progress: Option<ProgressHook<'_>>,
) -> Result<StreamedObstacles> {
    let (w, h) = src.dims();
    let like = src.read_rows(0, 1)?;
    let mut result = None;
    crate::formats::write_label_geotiff_streamed(&like, h, labels_out, &mut |sink| {
        result = Some(detect_obstacles_streaming_with(
            src,
            plane_params,
            params,
            opts,
            sink,
            progress,
        )?);
        Ok(())
    })?;
    debug_assert_eq!(like.width(), w);
    result.ok_or_else(|| TerrainError::CannotWrite {
        path: labels_out.to_path_buf(),
        format: "GeoTIFF",
        reason: "no labels were produced".to_owned(),
    })
}

/// Indices `i .. j` of the runs of rows `r0 .. r1` (runs are in raster order).
fn run_range(regions: &Regions, r0: usize, r1: usize) -> (usize, usize) {
    let at = |row: usize| regions.runs.partition_point(|x| (x.row as usize) < row);
    (at(r0), at(r1))
}

/// Connected components of a graph whose edges arrive in bands, counted with memory for
/// one band: each step runs union–find (sorted vertex list, binary search, as the
/// in-memory count does) over the band's edges and the vertices still in reach, each
/// carried with a representative of its component; components with no vertex left in
/// reach are counted and dropped.
#[derive(Debug, Default)]
struct SlidingComponents {
    /// Vertices at or above the last cut, (cell, representative cell), the representative
    /// itself among them.
    alive: Vec<(u32, u32)>,
    done: usize,
}

impl SlidingComponents {
    /// Adds `edges`, then retires every vertex below `cut` (no later edge reaches one).
    fn step(&mut self, edges: &[[u32; 2]], cut: u64) {
        /// Root of `i`, halving the path on the way.
        fn root(parent: &mut [u32], mut i: u32) -> u32 {
            while parent[i as usize] != i {
                parent[i as usize] = parent[parent[i as usize] as usize];
                i = parent[i as usize];
            }
            i
        }
        let mut ends: Vec<u32> = edges
            .iter()
            .flat_map(|e| [e[0], e[1]])
            .chain(self.alive.iter().map(|&(v, _)| v))
            .collect();
        ends.par_sort_unstable();
        ends.dedup();
        let id = |cell: u32| ends.binary_search(&cell).unwrap_or(0) as u32;
        let n = ends.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        let mut union = |a: u32, b: u32| {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        };
        for &(v, r) in &self.alive {
            union(id(v), id(r));
        }
        for e in edges {
            union(id(e[0]), id(e[1]));
        }
        let roots: Vec<u32> = (0..n as u32).map(|i| root(&mut parent, i)).collect();
        let k = ends.partition_point(|&v| u64::from(v) < cut);
        // First vertex at or above the cut of each component (u32::MAX: none).
        let mut first = vec![u32::MAX; n];
        for i in (k..n).rev() {
            first[roots[i] as usize] = i as u32;
        }
        let mut counted = vec![false; n];
        for &r in &roots[..k] {
            if first[r as usize] == u32::MAX && !counted[r as usize] {
                counted[r as usize] = true;
                self.done += 1;
            }
        }
        self.alive = (k..n)
            .map(|i| (ends[i], ends[first[roots[i] as usize] as usize]))
            .collect();
    }

    /// The number of components, all vertices retired.
    fn finish(mut self) -> usize {
        self.step(&[], u64::MAX);
        self.done
    }
}
