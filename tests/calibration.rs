//! Calibration of the embedded crater wall against the thesis (§4.7, Fig. 4.16), and the
//! detector against the generator's ground truth.
//!
//! 1. A REGRESSION GUARD, not an independent check against the thesis: with the thesis's
//!    parameters (H_min = 0.1 m, H_max = 3 m, θ_max = 40°) the default wall (seed 0) holds
//!    exactly [`SEED0_GROUPS`] obstacle groups in y ∈ [1 km, 5 km], [`SEED0_POSITIVE`] of them
//!    positive. The generator's crater density and rock cover were tuned until this count
//!    landed near the thesis's (almost 1,500 groups, about 25 % positive), so the exact figure
//!    only says that neither the generator nor the detector has drifted; the 1,000–2,000 band
//!    and 15–35 % beside it are the thesis's figures, met by construction. The count is of the
//!    merged obstacle groups (Fig. 4.16's "distinct obstacle groups"); Definition 4.3's
//!    components (chains of compatible pairs, before segments, bridging and the fill merge
//!    touching ones) are at least as many, and a different figure.
//! 2. RECALL against planted ground truth ([`planted_features`]): the craters and boulders
//!    on the planar 30° wall that Definition 4.4 can see on the 1 m grid are found. "Can see"
//!    is decided per feature by brute force on the noise-free surface (the plane plus every
//!    planted relief there) at the grid's own cells: some pair of cells, one on the feature's
//!    steep part (inside its rim or base), the other within the definition's reach
//!    H_max / sin θ_max, satisfies Definition 4.4 against its row's plane (the model's α, the
//!    detector's input) with a margin on each of its three inequalities (d > H_min,
//!    d < H_max, d / ‖p₂ − p₁‖ > sin θ_max). In closed form that keeps the features whose
//!    flanks are steeper than θ_max over at least a cell with a step above H_min: boulders
//!    (half-spheres, h = D / 2) from D ≈ 1.7–3 m up, depending on where the cells fall and on
//!    the margin; craters whose straight wall, slope (d + h_r) / (R − R_floor), is steeper
//!    than tan 40° ≈ 0.84 over at least a cell: the deep ones (d/D near 0.2) with wide flat
//!    floors. Found means: an obstacle cell within a cell of that steep part, where the
//!    visible pair's end lies.
//!    (a) On a wall of the default parameters without roughness (2.5 km long, rows 1.2–2.5 km)
//!    the verdict is exact, the margin only the f32 rounding of the heights
//!    ([`F32_MARGIN_M`]): every visible feature must be found (hundreds of craters, tens of
//!    boulders).
//!    (b) On the rough default wall, the features whose steep part has no other within reach
//!    ("isolated", so that what is found there is theirs), with a margin of
//!    [`NOISE_SIGMAS`] times the roughness's RMS height difference at the pair's distance
//!    (0.1 m × h^0.9): at least [`MIN_RECALL`] of them. A kept feature has a pair whose
//!    noise-free margin is two standard deviations of the roughness at that lag, so that
//!    pair alone fails with probability at most P(Z > 2) ≈ 2.3 % (and the feature has many
//!    other pairs round its rim or flank); 95 % leaves room for that bound and the binomial
//!    spread of a few tens of features, while a detector that loses a whole class of them
//!    (one kind, one side, the steep ones) falls far below it.
//! 3. PRECISION: no obstacle where nothing was planted. Outside every planted footprint
//!    (the ejecta included) the wall is the profile plus the roughness, and the roughness
//!    alone cannot hold a compatible pair: its RMS slope between cells 1 m apart is 0.1,
//!    against the sin 40° = 0.64 a pair needs, over six standard deviations (about 10⁻¹⁰ a
//!    pair, against some 10⁸ pairs in the band). Every obstacle group must therefore hold a
//!    cell inside a planted footprint (a group is the ends of its pairs, the cells between
//!    and what bridging and the fill add). On failure the roughness-only wall (the same seed
//!    without craters and boulders, the same heights outside the footprints) is detected on
//!    the same row planes, to tell a detector that sees obstacles in bare roughness from a
//!    generator whose roughness grew steep enough to hold some. On the noise-free wall the
//!    same holds exactly (outside the footprints: the bare plane).
//!
//! The whole default wall is generated (12M points) and its rows from y = 1 km to 5 km
//! detected, as `axel detect --y-range 1000:5000` does, once for all tests here, and the
//! noise-free wall once: about a minute in a debug build on two busy cores, most of it the
//! default wall (as before these checks).

use std::sync::OnceLock;

use axel_terrain::{
    DetectionParams, FeatureKind, ObstacleClass, ObstacleMap, PlaneParams, PlantedFeature,
    TerrainModel, WallParams, detect_obstacles, planted_features, synthetic_wall,
};

/// Obstacle groups of the default wall (seed 0) in y ∈ [1, 5] km: the calibration figure
/// (synth module doc), measured when the generator was tuned.
const SEED0_GROUPS: usize = 1394;
/// Positive groups among them (26.5 %).
const SEED0_POSITIVE: usize = 370;
/// Rows of the detected band, y in metres.
const BAND_Y_M: (f64, f64) = (1000.0, 5000.0);
/// The planar wall inside the band: below the crest bend (which ends 100 m past its centre,
/// ≈ 1,077 m on the default wall) and above the band's end.
const PLANAR_Y_M: (f64, f64) = (1200.0, 4950.0);
/// Margin of the visibility test, in RMS roughness differences.
const NOISE_SIGMAS: f64 = 2.0;
/// Margin kept on every inequality for the f32 heights of the DEM (heights to ≈ 2 km: an f32
/// step there is 1.2e-4 m), m.
const F32_MARGIN_M: f64 = 1e-3;
/// Smallest share of the visible isolated features detected (module doc).
const MIN_RECALL: f64 = 0.95;

/// A detected band of a synthetic wall, with what was planted on it.
struct Detected {
    params: WallParams,
    /// First row of the band in the full strip.
    r0: usize,
    width: usize,
    model: TerrainModel,
    map: ObstacleMap,
    planted: Vec<PlantedFeature>,
    /// The planar wall inside the band, y in metres.
    planar_y_m: (f64, f64),
}

/// Generates `params`, detects rows `band_y_m` with the thesis's parameters.
fn detect_band(params: WallParams, band_y_m: (f64, f64), planar_y_m: (f64, f64)) -> Detected {
    let dem = synthetic_wall(&params).expect("wall");
    let row = |y_m: f64| ((y_m - dem.origin_m()[1]) / dem.cell_y_m()).round() as usize;
    let (r0, r1) = (row(band_y_m.0), row(band_y_m.1));
    let band = dem.window(0, r0, dem.width(), r1 - r0).expect("band");
    drop(dem);
    let model = TerrainModel::new(&band, &PlaneParams::default()).expect("planes");
    let map = detect_obstacles(&band, &model, &DetectionParams::default()).expect("detect");
    Detected {
        params,
        r0,
        width: band.width(),
        model,
        map,
        planted: planted_features(&params).expect("planted"),
        planar_y_m,
    }
}

/// The default wall (seed 0), rows 1-5 km.
fn detected() -> &'static Detected {
    static CELL: OnceLock<Detected> = OnceLock::new();
    CELL.get_or_init(|| detect_band(WallParams::default(), BAND_Y_M, PLANAR_Y_M))
}

/// The default wall's parameters without roughness, 2.5 km long, rows 1.2-2.5 km (the planar
/// wall): its features are drawn anew for the shorter strip, and the noise-free relief they
/// make is the whole surface, so Definition 4.4's verdict on each is exact.
fn noise_free() -> &'static Detected {
    static CELL: OnceLock<Detected> = OnceLock::new();
    CELL.get_or_init(|| {
        let params = WallParams {
            roughness_m: 0.0,
            length_m: 2500.0,
            ..WallParams::default()
        };
        detect_band(params, (1200.0, 2500.0), (1200.0, 2500.0))
    })
}

/// The roughness-only wall over the default band's rows, detected on the default wall's row
/// planes (module doc): a diagnosis, built only when a group lies off every footprint.
fn roughness_only(d: &Detected) -> ObstacleMap {
    let plain = WallParams {
        crater_density: 0.0,
        rock_cover: 0.0,
        length_m: BAND_Y_M.1,
        ..d.params
    };
    let dem = synthetic_wall(&plain).expect("roughness-only wall");
    let band = dem
        .window(0, d.r0, dem.width(), d.map.height())
        .expect("band");
    detect_obstacles(&band, &d.model, &DetectionParams::default()).expect("detect roughness")
}

#[test]
fn wall_from_1_to_5_km_holds_the_thesis_obstacle_groups() {
    let d = detected();
    let map = &d.map;
    let groups = map.len();
    let positive = map.positive_count();
    eprintln!(
        "y in [1, 5] km: {groups} obstacle groups ({} Definition 4.3 components), {positive} positive ({:.1} %), {} obstacle cells",
        map.pair_components(),
        100.0 * positive as f64 / groups.max(1) as f64,
        map.obstacle_cells()
    );
    // The regression guard: the figures the generator was tuned to, exactly.
    assert_eq!(
        (groups, positive),
        (SEED0_GROUPS, SEED0_POSITIVE),
        "the seed-0 calibration moved"
    );
    // The thesis's figures (met by construction, module doc).
    assert!((1000..=2000).contains(&groups), "{groups} groups");
    assert!(map.pair_components() >= groups);
    let share = positive as f64 / groups as f64;
    assert!(
        (0.15..=0.35).contains(&share),
        "{:.1} % positive",
        100.0 * share
    );
}

/// Slope-plane distance between two DEM-frame points near a feature of slope α.
fn slope_dist(a: [f64; 2], b: [f64; 2], cos_a: f64) -> f64 {
    (a[0] - b[0]).hypot((a[1] - b[1]) / cos_a)
}

/// Whether Definition 4.4 can see `f` on the grid (module doc): some pair of cells, one on
/// its steep part (inside its rim or base), the other within the definition's reach, passes
/// every inequality with the margin, on the noise-free surface of every planted relief there
/// (`near`: the features whose footprints reach the pairs) against its row's plane.
fn visible(
    f: &PlantedFeature,
    near: &[&PlantedFeature],
    d: &Detected,
    det: &DetectionParams,
) -> bool {
    let p = &d.params;
    let (tan_f, cos_f) = (f.slope_rad.tan(), f.slope_rad.cos());
    let sin_t = det.theta_max_rad.sin();
    let reach = (det.h_max_m / sin_t).floor() as isize;
    // Noise-free height relative to the feature's centre: the planar profile plus the reliefs
    // (each stamped vertically as relief / cos α).
    let z = |x: f64, y: f64| {
        tan_f * (y - f.centre_m[1])
            + near
                .iter()
                .map(|g| g.relief_m(x, y) / g.slope_rad.cos())
                .sum::<f64>()
    };
    let inner = 0.5 * f.diameter_m;
    let (xc, yc) = (
        f.centre_m[0].round() as isize,
        f.centre_m[1].round() as isize,
    );
    let half_x = inner.ceil() as isize + 1;
    let half_y = (inner * cos_f).ceil() as isize + 1;
    // Heights of the box the pairs span, computed once.
    let (bx, by) = (half_x + reach, half_y + reach);
    let side = (2 * bx + 1) as usize;
    let heights: Vec<f64> = (yc - by..=yc + by)
        .flat_map(|r| (xc - bx..=xc + bx).map(move |c| (c, r)))
        .map(|(c, r)| z(c as f64, r as f64))
        .collect();
    let at =
        |c: isize, r: isize| heights[(r - (yc - by)) as usize * side + (c - (xc - bx)) as usize];
    for r1 in yc - half_y..=yc + half_y {
        let alpha = d.model.slope_rad(r1 as usize - d.r0);
        let (ca, sa) = (alpha.cos(), alpha.sin());
        for c1 in xc - half_x..=xc + half_x {
            let (x1, y1) = (c1 as f64, r1 as f64);
            if slope_dist([x1, y1], f.centre_m, cos_f) > inner {
                continue;
            }
            let z1 = at(c1, r1);
            for dr in -reach..=reach {
                for dc in -reach..=reach {
                    let h = (dc as f64).hypot(dr as f64);
                    if h == 0.0 || sin_t * h >= det.h_max_m {
                        continue;
                    }
                    let z2 = at(c1 + dc, r1 + dr);
                    let dist = (h * h + (z2 - z1).powi(2)).sqrt();
                    let dn = ((z1 - z2) * ca + dr as f64 * sa).abs();
                    let m = NOISE_SIGMAS * p.roughness_m * h.powf(p.roughness_hurst) + F32_MARGIN_M;
                    if dn - m > det.h_min_m && dn + m < det.h_max_m && dn - m > sin_t * dist {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// The class of an obstacle with a cell on `f`'s steep part (inside its rim or base, one cell
/// more for where the cells fall), if any: where the ends of its compatible pairs lie.
fn found(f: &PlantedFeature, d: &Detected) -> Option<ObstacleClass> {
    let cos_f = f.slope_rad.cos();
    let r = 0.5 * f.diameter_m + 1.0;
    let cols = (f.centre_m[0] - r).floor() as usize..=(f.centre_m[0] + r).ceil() as usize;
    let rows =
        (f.centre_m[1] - r * cos_f).floor() as usize..=(f.centre_m[1] + r * cos_f).ceil() as usize;
    for row in rows {
        for col in cols.clone() {
            if slope_dist([col as f64, row as f64], f.centre_m, cos_f) > r {
                continue;
            }
            match d.map.label(col, row - d.r0) {
                Some(0) | None => {}
                Some(id) => return Some(d.map.obstacle(id).expect("a labelled obstacle").class),
            }
        }
    }
    None
}

/// Counts of the visible features of `d` inside its planar wall (`isolated`: only those whose
/// steep part has no other within reach, module doc), by kind [craters, boulders]: how many are
/// visible, how many found; and the missed ones.
fn recall(d: &Detected, isolated: bool) -> ([usize; 2], [usize; 2], Vec<PlantedFeature>) {
    let det = DetectionParams::default();
    let reach_m = det.h_max_m / det.theta_max_rad.sin();
    let planted = &d.planted;
    // Neighbours by 50 m tiles of the centres.
    let tile = 50.0;
    let key = |f: &PlantedFeature| {
        (
            (f.centre_m[0] / tile).floor() as i64,
            (f.centre_m[1] / tile).floor() as i64,
        )
    };
    let mut tiles: std::collections::HashMap<(i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    for (i, f) in planted.iter().enumerate() {
        tiles.entry(key(f)).or_default().push(i);
    }
    let widest = planted
        .iter()
        .map(|f| f.footprint_radius_m)
        .fold(0.0, f64::max);
    // The features within `gap` of f's steep part (by `radius` of theirs), f included.
    let around = |f: &PlantedFeature, gap: f64, radius: &dyn Fn(&PlantedFeature) -> f64| {
        let inner = 0.5 * f.diameter_m;
        let span = ((inner + widest + gap) / tile).ceil() as i64 + 1;
        let (kx, ky) = key(f);
        let mut out = Vec::new();
        for tx in kx - span..=kx + span {
            for ty in ky - span..=ky + span {
                for &j in tiles.get(&(tx, ty)).into_iter().flatten() {
                    let g = &planted[j];
                    if slope_dist(f.centre_m, g.centre_m, f.slope_rad.cos())
                        < inner + radius(g) + gap
                    {
                        out.push(j);
                    }
                }
            }
        }
        out
    };
    let steep = |g: &PlantedFeature| 0.5 * g.diameter_m;
    let foot = |g: &PlantedFeature| g.footprint_radius_m;
    let width = d.width as f64;
    let (mut seen, mut hits, mut missed) = ([0usize; 2], [0usize; 2], Vec::new());
    for f in planted {
        // Its steep part and every pair's reach inside the planar wall and the strip.
        let r = 0.5 * f.diameter_m + reach_m + 1.0;
        let [x, y] = f.centre_m;
        if !(x - r >= 0.0
            && x + r <= width - 1.0
            && y - r >= d.planar_y_m.0
            && y + r <= d.planar_y_m.1)
        {
            continue;
        }
        if isolated && around(f, reach_m, &steep).len() > 1 {
            continue;
        }
        let near: Vec<&PlantedFeature> = around(f, reach_m + 2.0, &foot)
            .into_iter()
            .map(|j| &planted[j])
            .collect();
        if !visible(f, &near, d, &det) {
            continue;
        }
        let k = usize::from(f.kind == FeatureKind::Boulder);
        seen[k] += 1;
        if found(f, d).is_some() {
            hits[k] += 1;
        } else {
            missed.push(*f);
        }
    }
    (seen, hits, missed)
}

/// Every group of `d` with a cell in a planted footprint, by id (index 0 unused).
fn explained_by_planted(d: &Detected) -> Vec<bool> {
    let map = &d.map;
    let (w, h) = (map.width(), map.height());
    let mut explained = vec![false; map.len() + 1];
    for f in &d.planted {
        let cos_f = f.slope_rad.cos();
        let r = f.footprint_radius_m;
        let (x0, x1) = ((f.centre_m[0] - r).floor(), (f.centre_m[0] + r).ceil());
        let (y0, y1) = (
            (f.centre_m[1] - r * cos_f).floor() - d.r0 as f64,
            (f.centre_m[1] + r * cos_f).ceil() - d.r0 as f64,
        );
        if x1 < 0.0 || y1 < 0.0 || x0 >= w as f64 || y0 >= h as f64 {
            continue;
        }
        for row in (y0.max(0.0) as usize)..=(y1 as usize).min(h - 1) {
            for col in (x0.max(0.0) as usize)..=(x1 as usize).min(w - 1) {
                let id = map.labels()[row * w + col] as usize;
                if id != 0 && slope_dist([col as f64, (row + d.r0) as f64], f.centre_m, cos_f) < r {
                    explained[id] = true;
                }
            }
        }
    }
    explained
}

fn report(what: &str, seen: [usize; 2], hits: [usize; 2], missed: &[PlantedFeature]) {
    eprintln!(
        "{what}: {} craters visible ({} found), {} boulders visible ({} found)",
        seen[0], hits[0], seen[1], hits[1]
    );
    for f in missed.iter().take(10) {
        eprintln!("missed {f:?}");
    }
}

/// On the noise-free wall Definition 4.4's verdict is exact: every feature with a compatible
/// pair on its steep part must be found, and every obstacle group lies on a planted feature
/// (outside the footprints the surface is the bare plane).
#[test]
fn detection_finds_every_feature_definition_4_4_sees_on_a_noise_free_wall() {
    let d = noise_free();
    let (seen, hits, missed) = recall(d, false);
    report("noise-free wall", seen, hits, &missed);
    assert!(
        seen[0] >= 20 && seen[1] >= 20,
        "too few visible features: {seen:?}"
    );
    assert_eq!(hits, seen, "visible features missed");
    let explained = explained_by_planted(d);
    let stray: Vec<_> = d
        .map
        .obstacles()
        .iter()
        .filter(|o| !explained[o.id as usize])
        .map(|o| o.centroid_m)
        .collect();
    assert!(
        stray.is_empty(),
        "{} groups off every feature: {stray:?}",
        stray.len()
    );
}

/// On the rough default wall: the isolated features visible with the roughness margin.
#[test]
fn detection_finds_the_visible_isolated_features_of_the_rough_wall() {
    let d = detected();
    let (seen, hits, missed) = recall(d, true);
    report("default wall, isolated", seen, hits, &missed);
    let (n, found) = (seen[0] + seen[1], hits[0] + hits[1]);
    assert!(n >= 20, "only {n} visible isolated features");
    let share = found as f64 / n as f64;
    assert!(share >= MIN_RECALL, "recall {share:.3} ({found} of {n})");
}

#[test]
fn detection_puts_no_obstacle_where_nothing_was_planted() {
    let d = detected();
    let map = &d.map;
    let explained = explained_by_planted(d);
    let left: Vec<u32> = map
        .obstacles()
        .iter()
        .filter(|o| !explained[o.id as usize])
        .map(|o| o.id)
        .collect();
    eprintln!(
        "{} groups, {} off every planted footprint",
        map.len(),
        left.len()
    );
    if !left.is_empty() {
        // Tell a detector that sees obstacles in the bare roughness from a generator whose
        // roughness grew steep enough to hold some (module doc).
        let rough = roughness_only(d);
        let mut on_rough = vec![false; map.len() + 1];
        for (&l, &r) in map.labels().iter().zip(rough.labels()) {
            if l != 0 && r != 0 {
                on_rough[l as usize] = true;
            }
        }
        let shared = left.iter().filter(|&&id| on_rough[id as usize]).count();
        let centroids: Vec<_> = left
            .iter()
            .take(10)
            .map(|&id| map.obstacle(id).unwrap().centroid_m)
            .collect();
        panic!(
            "{} obstacle groups where nothing was planted, e.g. at {centroids:?}; the \
             roughness-only wall has {} groups, {shared} of those groups on them",
            left.len(),
            rough.len()
        );
    }
}
