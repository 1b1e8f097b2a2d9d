//! The streaming run against the in-memory run: same obstacle table, statistics and labels,
//! bit for bit, whatever the band height; bands read from memory and from files.

use proptest::prelude::*;

use super::compat::Neighbourhood;
use super::*;
use crate::{DemFileRows, PlaneParams, TerrainModel, WallParams, synthetic_wall, write_dem};

/// The in-memory run (model built from the whole DEM).
fn in_memory(dem: &Dem, p: &DetectionParams) -> ObstacleMap {
    let model = TerrainModel::new(dem, &PlaneParams::default()).unwrap();
    detect_obstacles(dem, &model, p).unwrap()
}

/// Streams `src` in bands of `band_rows` and checks everything against `map`.
fn assert_same(map: &ObstacleMap, src: &mut dyn RowSource, band_rows: usize) {
    let mut labels = Vec::new();
    let s = detect_obstacles_streaming(
        src,
        &PlaneParams::default(),
        map.params(),
        &StreamOptions { band_rows },
        &mut labels,
    )
    .unwrap();
    assert!(s.bands() > 1 || map.height() <= band_rows.div_ceil(96) * 96);
    assert_eq!(s.stats(), map.stats(), "statistics, bands of {band_rows}");
    assert_eq!(s.len(), map.len());
    // Obstacle tables equal field by field, the f64 fields bit for bit.
    for (a, b) in s.obstacles().iter().zip(map.obstacles()) {
        assert_eq!(a, b, "obstacle {}, bands of {band_rows}", b.id);
        assert_eq!(a.mean_above_ring_m.to_bits(), b.mean_above_ring_m.to_bits());
        assert_eq!(
            a.peak_above_plane_m.to_bits(),
            b.peak_above_plane_m.to_bits()
        );
        assert_eq!(
            a.centroid_m.map(f64::to_bits),
            b.centroid_m.map(f64::to_bits)
        );
    }
    assert!(labels == map.labels(), "labels, bands of {band_rows}");
}

/// A strip of the synthetic wall across the crest: rim, crest and wall, obstacles crossing
/// many band seams.
fn wall_strip() -> Dem {
    let dem = synthetic_wall(&WallParams {
        width_m: 240.0,
        length_m: 1400.0,
        ..WallParams::default()
    })
    .unwrap();
    dem.window(0, 700, 240, 600).unwrap()
}

#[test]
fn wall_in_small_bands_matches_the_in_memory_run() {
    let dem = wall_strip();
    let map = in_memory(&dem, &DetectionParams::default());
    assert!(map.len() > 20, "the strip holds obstacles ({})", map.len());
    // Some obstacle crosses a seam of the smallest bands.
    assert!(
        map.obstacles()
            .iter()
            .any(|o| o.bbox.row_min / 96 != o.bbox.row_max / 96)
    );
    for band_rows in [1, 96, 200, 600, 10_000] {
        assert_same(&map, &mut DemRows(&dem), band_rows);
    }
}

#[test]
fn holes_and_seams_match_the_in_memory_run() {
    let dem = wall_strip();
    let (w, h) = (dem.width(), dem.height());
    // Holes: a block on a seam, scattered cells, a whole row.
    let mask: Vec<bool> = (0..w * h)
        .map(|i| {
            let (c, r) = (i % w, i / w);
            ((90..100).contains(&r) && (40..60).contains(&c)) || i.is_multiple_of(977) || r == 300
        })
        .collect();
    let dem = Dem::with_nodata(w, h, 1.0, 1.0, dem.heights().to_vec(), Some(mask))
        .unwrap()
        .with_origin(dem.origin_m());
    let map = in_memory(&dem, &DetectionParams::default());
    assert_same(&map, &mut DemRows(&dem), 96);
}

#[test]
fn geotiff_bands_and_labels_file_match_the_in_memory_run() {
    let dem = wall_strip();
    let map = in_memory(&dem, &DetectionParams::default());
    let dir = tempfile::tempdir().unwrap();
    let tif = dir.path().join("wall.tif");
    write_dem(&dem, &tif).unwrap();
    let mut src = DemFileRows::open(&tif).unwrap();
    assert_same(&map, &mut src, 192);
    // A tiled GeoTIFF: each band decodes the tiles it overlaps.
    let tiled = dir.path().join("tiled.tif");
    crate::write_geotiff_tiled(&dem, &tiled, 64).unwrap();
    let mut src = DemFileRows::open(&tiled).unwrap();
    assert_same(&map, &mut src, 96);
    assert!(src.bytes_read() > 0);
    let labels_tif = dir.path().join("labels.tif");
    let mut src = DemFileRows::open(&tif).unwrap();
    let s = detect_obstacles_streaming_to(
        &mut src,
        &PlaneParams::default(),
        map.params(),
        &StreamOptions { band_rows: 96 },
        &labels_tif,
    )
    .unwrap();
    assert_eq!(s.stats(), map.stats());
    let bytes = std::fs::read(&labels_tif).unwrap();
    let streamed = crate::formats::read_labels_for_tests(&bytes);
    assert!(streamed == map.labels());
    // The same file the in-memory writer makes, byte for byte.
    let whole = dir.path().join("whole.tif");
    write_labels(&map, &dem, &whole).unwrap();
    assert!(std::fs::read(&whole).unwrap() == bytes);
}

#[test]
fn text_and_npy_bands_match_the_in_memory_run() {
    let dem = wall_strip().window(0, 0, 100, 300).unwrap();
    let map = in_memory(&dem, &DetectionParams::default());
    let dir = tempfile::tempdir().unwrap();
    for name in ["wall.asc", "wall.npy"] {
        let path = dir.path().join(name);
        write_dem(&dem, &path).unwrap();
        // The files carry no (asc: a different) origin; the obstacles' cells are the same.
        let back = crate::read_dem(&path).unwrap();
        let map = in_memory(&back, &DetectionParams::default());
        assert_same(&map, &mut DemFileRows::open(&path).unwrap(), 96);
    }
    assert!(!map.is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random steps and bumps on a random slope, streamed in bands of 96 or 192 rows.
    #[test]
    fn random_dems_stream_like_in_memory(
        w in 8usize..40,
        h in 97usize..400,
        slope in -0.6f64..0.6,
        seed in any::<u64>(),
        density in 0.0f64..0.2,
        band in prop::sample::select(vec![96usize, 192]),
    ) {
        let mut state = seed | 1;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let heights: Vec<f32> = (0..w * h)
            .map(|i| {
                let r = (i / w) as f64;
                let bump = if next() < density { 0.3 + 2.0 * next() } else { 0.02 * next() };
                (r * slope + bump) as f32
            })
            .collect();
        let mask: Vec<bool> = (0..w * h).map(|_| next() < 0.01).collect();
        let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights, Some(mask)).unwrap();
        let map = in_memory(&dem, &DetectionParams::default());
        assert_same(&map, &mut DemRows(&dem), band);
    }
}

#[test]
fn progress_counts_every_band_of_every_pass_and_changes_nothing() {
    use std::ops::ControlFlow;
    use std::sync::Mutex;
    let dem = wall_strip();
    let map = in_memory(&dem, &DetectionParams::default());
    let seen = Mutex::new(Vec::new());
    let hook = |d: usize, t: usize| {
        seen.lock().unwrap().push((d, t));
        ControlFlow::Continue(())
    };
    let mut labels = Vec::new();
    let s = detect_obstacles_streaming_with(
        &mut DemRows(&dem),
        &PlaneParams::default(),
        map.params(),
        &StreamOptions { band_rows: 200 },
        &mut labels,
        Some(&hook),
    )
    .unwrap();
    // 600 rows in bands of 288: 3 bands in passes 1, 3, 4; 7 scan bands of 96; 1 for grouping.
    let total = 3 * 3 + 7 + 1;
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.first(), Some(&(0, total)));
    assert_eq!(seen.last(), Some(&(total, total)));
    assert_eq!(seen.len(), total + 1);
    assert!(seen.windows(2).all(|p| p[0].0 < p[1].0 && p[1].1 == total));
    assert_eq!(s.stats(), map.stats());
    assert_eq!(s.obstacles(), map.obstacles());
    assert!(labels == map.labels());
}

#[test]
fn a_break_stops_the_run_at_the_next_band() {
    use std::ops::ControlFlow;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let dem = wall_strip();
    let calls = AtomicUsize::new(0);
    let hook = |d: usize, _t: usize| {
        calls.fetch_add(1, Ordering::Relaxed);
        if d >= 2 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let mut labels = Vec::new();
    let r = detect_obstacles_streaming_with(
        &mut DemRows(&dem),
        &PlaneParams::default(),
        &DetectionParams::default(),
        &StreamOptions { band_rows: 96 },
        &mut labels,
        Some(&hook),
    );
    assert!(matches!(r, Err(TerrainError::Cancelled { .. })), "{r:?}");
    // Stopped in pass 1 (7 bands of 96 rows): no label written, 3 reports (0, 1, 2).
    assert!(labels.is_empty());
    assert_eq!(calls.load(Ordering::Relaxed), 3);
    // The file variant leaves no labels file behind.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("labels.tif");
    let r = detect_obstacles_streaming_to_with(
        &mut DemRows(&dem),
        &PlaneParams::default(),
        &DetectionParams::default(),
        &StreamOptions { band_rows: 96 },
        &out,
        Some(&hook),
    );
    assert!(matches!(r, Err(TerrainError::Cancelled { .. })), "{r:?}");
    assert!(!out.exists());
}

#[test]
fn a_memory_budget_picks_the_longest_band_that_fits() {
    let dem = wall_strip();
    let (w, h) = (dem.width(), dem.height());
    let p = DetectionParams::default();
    // The neighbourhood's reach in rows, as the scan uses it (1 m cells).
    let reach = Neighbourhood::new(1.0, 1.0, &p).unwrap().reach_rows;
    let peak = |rows: usize| StreamOptions { band_rows: rows }.peak_bytes(w, h, reach);
    // By hand: mask w·h, band with halo w·(rows + 2·reach)·5 (clamped to h), labels w·rows·4.
    assert_eq!(
        peak(96),
        (w * h + w * (96 + 2 * reach).min(h) * 5 + w * 96 * 4) as u64
    );
    let budget = peak(288) + 1;
    let o = StreamOptions::within_budget(&mut DemRows(&dem), &p, budget).unwrap();
    assert_eq!(o.band_rows, 288);
    assert!(peak(384) > budget);
    // A budget above the whole grid's run gives one band.
    let all = StreamOptions::within_budget(&mut DemRows(&dem), &p, u64::MAX).unwrap();
    assert_eq!(all.block_rows(), 672);
    assert!(StreamOptions::new(0).is_err());
    assert_eq!(StreamOptions::new(97).unwrap().block_rows(), 192);
    // Below the mask and one band: refused, by name.
    let e = StreamOptions::within_budget(&mut DemRows(&dem), &p, peak(96) - 1).unwrap_err();
    assert!(matches!(
        e,
        TerrainError::InvalidParameter {
            name: "memory_budget_mb",
            ..
        }
    ));
}

#[test]
fn a_text_grid_with_values_past_its_end_is_refused_when_streamed() {
    let dem = wall_strip().window(0, 0, 20, 200).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("extra.asc");
    write_dem(&dem, &path).unwrap();
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str(" 1.5\n");
    std::fs::write(&path, text).unwrap();
    // The whole read refuses it; so does the band that reaches the last row.
    assert!(matches!(
        crate::read_dem(&path),
        Err(TerrainError::DataMismatch { .. })
    ));
    let e = detect_obstacles_streaming(
        &mut DemFileRows::open(&path).unwrap(),
        &PlaneParams::default(),
        &DetectionParams::default(),
        &StreamOptions { band_rows: 96 },
        &mut NoLabels,
    )
    .unwrap_err();
    assert!(matches!(e, TerrainError::DataMismatch { .. }), "{e}");
}

/// A budget's one meaning: in memory where the in-memory run's 10 bytes a point fit, else
/// the bands of `within_budget`, else the same error.
#[test]
fn a_memory_budget_decides_in_memory_or_streamed() {
    let dem = wall_strip();
    let p = DetectionParams::default();
    let whole = MemoryFit::in_memory_peak_bytes(dem.width(), dem.height());
    assert_eq!(whole, (dem.width() * dem.height() * 10) as u64);
    assert_eq!(
        MemoryFit::for_budget(&mut DemRows(&dem), &p, whole).unwrap(),
        MemoryFit::InMemory
    );
    let half = whole / 2;
    assert_eq!(
        MemoryFit::for_budget(&mut DemRows(&dem), &p, half).unwrap(),
        MemoryFit::Stream(StreamOptions::within_budget(&mut DemRows(&dem), &p, half).unwrap())
    );
    let e = MemoryFit::for_budget(&mut DemRows(&dem), &p, 1).unwrap_err();
    assert!(e.to_string().contains("memory_budget_mb"), "{e}");
}

/// The rule: a run that may stream streams, in the preferred bands where they fit the
/// budget, else the longest that do; one whose outputs need the grid keeps the budget's
/// meaning; too small a budget is refused either way.
#[test]
fn a_run_that_may_stream_streams_in_the_preferred_bands_within_the_budget() {
    let dem = wall_strip();
    let p = DetectionParams::default();
    let whole = MemoryFit::in_memory_peak_bytes(dem.width(), dem.height());
    let preferred = StreamOptions { band_rows: 192 };
    assert_eq!(
        MemoryFit::choose(&mut DemRows(&dem), &p, whole, preferred, false).unwrap(),
        MemoryFit::Stream(StreamOptions { band_rows: 192 })
    );
    assert_eq!(
        MemoryFit::choose(&mut DemRows(&dem), &p, whole, preferred, true).unwrap(),
        MemoryFit::InMemory
    );
    // A budget that holds 96-row bands but not 192-row ones: the 96-row bands.
    let peak = |rows: usize| {
        let reach = super::compat::Neighbourhood::new(dem.cell_x_m(), dem.cell_y_m(), &p)
            .unwrap()
            .reach_rows;
        StreamOptions { band_rows: rows }.peak_bytes(dem.width(), dem.height(), reach)
    };
    let tight = peak(96);
    assert!(peak(192) > tight);
    assert_eq!(
        MemoryFit::choose(&mut DemRows(&dem), &p, tight, preferred, false).unwrap(),
        MemoryFit::Stream(StreamOptions { band_rows: 96 })
    );
    let e = MemoryFit::choose(&mut DemRows(&dem), &p, 1, preferred, false).unwrap_err();
    assert!(e.to_string().contains("memory_budget_mb"), "{e}");
}
