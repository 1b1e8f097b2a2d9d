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
//! heights, the mask (1 byte per point, against ≥ 9 bytes per point for the in-memory run:
//! heights, labels and mask), the regions as row runs, and one slope per row.
//!
//! May touch: the [`RowSource`] (read), the labels file it is asked to write.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use rayon::prelude::*;

use super::classify::{LocalPlane, Sums, Tally, add_rows, finish, runs_by_group};
use super::compat::{BAND_ROWS, Neighbourhood, row_trig, scan_rows, settle_mask};
use super::grid::{Grid, Rows};
use super::region::{Regions, bridge_diagonals};
use super::{DetectionParams, DetectionStats, Obstacle, ObstacleClass, check_slopes};
use crate::error::{Result, TerrainError};
use crate::planes::{TerrainModel, row_means};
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

/// What [`detect_obstacles_streaming`] found: the obstacle table and the regions, without
/// the label grid (it went to the labels file).
#[derive(Debug, Clone)]
pub struct StreamedObstacles {
    grid: Grid,
    map: MapFrame,
    params: DetectionParams,
    obstacles: Vec<Obstacle>,
    stats: DetectionStats,
    bands: usize,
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
    let block = opts.band_rows.max(1).div_ceil(BAND_ROWS) * BAND_ROWS;
    let starts: Vec<usize> = (0..h).step_by(block).collect();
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

    // Pass 1: the plane model.
    let mut means = Vec::with_capacity(h);
    for &a in &starts {
        let (b, f) = (end_of(a), a.saturating_sub(1));
        let band = read(f, (end_of(a) + 1).min(h))?;
        means.extend(row_means(&band, f, a..b));
    }
    let model = TerrainModel::from_row_means(&means, w, |r| grid.y_m(r), *plane_params)?;
    drop(means);
    let slopes: Vec<f64> = model.planes().iter().map(|p| p.slope_rad).collect();
    check_slopes(&slopes)?;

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
        for out in scan_rows(&rows, &slopes, &trig, params, &nb, a, b, &mut mask) {
            pairs += out.pairs;
            components.add(&out.edges);
        }
        // Later bands' pairs reach no row above b − reach.
        components.retire_below((b.saturating_sub(nb.reach_rows) * w) as u64);
    }
    let pair_components = components.finish();
    let (endpoints, marked) = settle_mask(&mut mask);
    let bridged = bridge_diagonals(&mut mask, w, h);
    let regions = Regions::from_mask(&mask, w, h);
    drop(mask);
    let by_group = runs_by_group(&regions);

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
    }
    let planes: Vec<LocalPlane> = tallies.iter().map(|t| t.plane(&slopes, &grid)).collect();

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
    }
    let obstacles = (0..regions.groups)
        .map(|g| finish(g as u32 + 1, &tallies[g], &sums[g], &grid))
        .collect();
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
    let (w, h) = src.dims();
    let like = src.read_rows(0, 1)?;
    let mut result = None;
    crate::formats::write_label_geotiff_streamed(&like, h, labels_out, &mut |sink| {
        result = Some(detect_obstacles_streaming(
            src,
            plane_params,
            params,
            opts,
            sink,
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

/// Connected components of a graph whose edges arrive in bands: union–find over the
/// vertices (cell indices) still in reach; vertices below a cut are retired, and a component
/// is counted once none of its vertices is left.
#[derive(Debug, Default)]
struct SlidingComponents {
    parent: HashMap<u32, u32>,
    done: usize,
}

impl SlidingComponents {
    /// Root of `x` (inserted as its own set when new), halving the path on the way.
    fn find(&mut self, x: u32) -> u32 {
        let mut x = *self.parent.entry(x).or_insert(x);
        loop {
            let p = self.parent[&x];
            if p == x {
                return x;
            }
            let gp = self.parent[&p];
            if gp != p {
                self.parent.insert(x, gp);
            }
            x = gp;
        }
    }

    /// Adds edges; the root of a set is its smallest vertex.
    fn add(&mut self, edges: &[[u32; 2]]) {
        for &[a, b] in edges {
            let (ra, rb) = (self.find(a), self.find(b));
            if ra != rb {
                self.parent.insert(ra.max(rb), ra.min(rb));
            }
        }
    }

    /// Retires every vertex below `cut`: components with no vertex left at or above it are
    /// counted; the others keep their smallest remaining vertex as root.
    fn retire_below(&mut self, cut: u64) {
        let mut nodes: Vec<u32> = self.parent.keys().copied().collect();
        nodes.sort_unstable();
        let roots: Vec<u32> = nodes.iter().map(|&v| self.find(v)).collect();
        let k = nodes.partition_point(|&v| u64::from(v) < cut);
        let mut rep: HashMap<u32, u32> = HashMap::new();
        for (&v, &r) in nodes[k..].iter().zip(&roots[k..]) {
            rep.entry(r).or_insert(v);
        }
        let dead: HashSet<u32> = roots[..k]
            .iter()
            .copied()
            .filter(|r| !rep.contains_key(r))
            .collect();
        self.done += dead.len();
        self.parent = nodes[k..]
            .iter()
            .zip(&roots[k..])
            .map(|(&v, r)| (v, rep[r]))
            .collect();
    }

    /// The number of components, all vertices retired.
    fn finish(mut self) -> usize {
        self.retire_below(u64::MAX);
        self.done
    }
}
