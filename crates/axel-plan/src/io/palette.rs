//! The one visual language of axel's pictures: the colour and stroke of every layer (obstacle
//! classes, sleeves and corridors, reach sets, descent, ascent, taut tether, anchors, goal,
//! a mission's legs, retreats and targets), the hillshade's grey ramp and the value ramp,
//! written down once. The CLI's PNG/SVG figures and `plan.html` read it here; the Python side
//! (`axel.plot`) reads the same table from `palette.json` (written by [`palette_json`], kept
//! equal to it by a test).
//!
//! Colours are the Okabe–Ito set (distinguishable with the common colour-vision deficiencies)
//! where a layer is a category, and viridis for a value along the path.
//!
//! Entry points: [`Layer`], [`LAYERS`], [`layer`], [`ramp`], [`corridor_colour`],
//! [`palette_json`]. May touch: serde_json (nothing else).

use serde_json::{Value, json};

/// An RGB colour, 0–255 each.
pub type Rgb = [u8; 3];

/// How one layer looks, wherever it is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// The layer's key (SVG group id, HTML toggle, Python name).
    pub key: &'static str,
    /// What the legend calls it.
    pub label: &'static str,
    /// Its colour.
    pub rgb: Rgb,
    /// Opacity over the terrain (areas), or 1 for lines and markers.
    pub alpha: f64,
    /// Line width in pixels at the default scale (0 for areas and markers).
    pub width_px: f64,
    /// Dash on/off in pixels (`None`: solid).
    pub dash_px: Option<[f64; 2]>,
}

const fn area(key: &'static str, label: &'static str, rgb: Rgb, alpha: f64) -> Layer {
    Layer {
        key,
        label,
        rgb,
        alpha,
        width_px: 0.0,
        dash_px: None,
    }
}

const fn line(
    key: &'static str,
    label: &'static str,
    rgb: Rgb,
    width_px: f64,
    dash_px: Option<[f64; 2]>,
) -> Layer {
    Layer {
        key,
        label,
        rgb,
        alpha: 1.0,
        width_px,
        dash_px,
    }
}

/// Paper behind the plot.
pub const BACKGROUND: Rgb = [255, 255, 255];
/// Text, axes, outlines.
pub const INK: Rgb = [25, 25, 25];
/// The hillshade's darkest and lightest grey.
pub const HILLSHADE: [u8; 2] = [80, 235];

/// Every layer a figure may draw, in legend order.
pub const LAYERS: &[Layer] = &[
    area(
        "terrain",
        "terrain relief (hillshade)",
        [160, 160, 160],
        1.0,
    ),
    area("positive", "positive obstacle", [230, 159, 0], 0.9),
    area("negative", "negative obstacle", [0, 114, 178], 0.9),
    area(
        "tether_hole",
        "tether hole (holds the tether)",
        [90, 40, 20],
        0.9,
    ),
    area(
        "nodata_hole",
        "no-data hole (unknown; assumed to hold the tether)",
        [110, 50, 160],
        0.9,
    ),
    area("sleeve", "sleeve, not usable", [240, 228, 66], 0.45),
    area("descent_set", "descent safe set", [0, 158, 115], 0.4),
    area(
        "reach_even",
        "reach set of a0, a2, ...",
        [204, 121, 167],
        0.5,
    ),
    area("reach_odd", "reach set of a1, a3, ...", [86, 180, 233], 0.5),
    line("sleeve_border", "sleeve border", [128, 102, 0], 1.5, None),
    line("shp", "taut tether (SHP)", [0, 0, 0], 1.5, Some([6.0, 4.0])),
    line(
        "descent",
        "descent (colour: rover tension)",
        [0, 0, 0],
        9.0,
        None,
    ),
    line("ascent", "ascent", [213, 94, 0], 3.0, Some([10.0, 6.0])),
    area("anchor", "anchor a0", [0, 158, 115], 1.0),
    area("goal", "goal", [86, 180, 233], 1.0),
    area(
        "intermediate",
        "intermediate anchor aj",
        [255, 255, 255],
        1.0,
    ),
    line(
        "leg",
        "mission leg (its own colour, in visit order)",
        [0, 114, 178],
        5.0,
        None,
    ),
    line(
        "retreat",
        "retreat along the laid tether (dashed)",
        [0, 114, 178],
        4.0,
        Some([9.0, 6.0]),
    ),
    area(
        "target",
        "target, numbered in visit order",
        [0, 114, 178],
        1.0,
    ),
    area("unvisited", "target not visited", [200, 20, 20], 1.0),
    area(
        "new_obstacle",
        "new obstacle (seen by the rover)",
        [170, 0, 90],
        0.7,
    ),
    area("rover", "rover (where it replans)", [255, 255, 255], 1.0),
    area("free", "free region", [215, 225, 240], 1.0),
    line("btm_edges", "BTM edges", [150, 150, 170], 0.6, None),
    line(
        "profile_a",
        "profile: first quantity",
        [213, 94, 0],
        2.0,
        None,
    ),
    line(
        "profile_b",
        "profile: second quantity",
        [0, 114, 178],
        1.5,
        None,
    ),
    area(
        "obstacle",
        "obstacle (hole of the region)",
        [60, 60, 60],
        1.0,
    ),
];

/// The layer named `key`; every key used by the figures is in [`LAYERS`] (a test checks).
pub fn layer(key: &str) -> Layer {
    LAYERS
        .iter()
        .copied()
        .find(|l| l.key == key)
        .unwrap_or(LAYERS[0])
}

/// Stops of the value ramp (viridis), low to high.
pub const RAMP: [Rgb; 5] = [
    [68, 1, 84],
    [59, 82, 139],
    [33, 145, 140],
    [94, 201, 98],
    [253, 231, 37],
];

/// The ramp's colour at `t` in [0, 1] (clamped; NaN reads as 0).
pub fn ramp(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let f = t * (RAMP.len() - 1) as f64;
    let i = (f.floor() as usize).min(RAMP.len() - 2);
    let u = f - i as f64;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    [0, 1, 2].map(|k| (f64::from(a[k]) + u * (f64::from(b[k]) - f64::from(a[k]))).round() as u8)
}

/// Distinct colours for corridors by rank (rank 0 first), cycling past the eighth.
pub const CORRIDORS: [Rgb; 8] = [
    [213, 94, 0],
    [0, 114, 178],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [120, 120, 120],
    [240, 228, 66],
];

/// Corridor `rank`'s colour.
pub fn corridor_colour(rank: usize) -> Rgb {
    CORRIDORS[rank % CORRIDORS.len()]
}

/// `#rrggbb`.
pub fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The palette as JSON (what `axel.plot` and `plan.html` read): layers by key with label,
/// colour, alpha, width and dash; the ramp; the corridor colours; ink, background, hillshade.
pub fn palette_json() -> Value {
    let layers: serde_json::Map<String, Value> = LAYERS
        .iter()
        .map(|l| {
            (
                l.key.to_owned(),
                json!({"label": l.label, "color": hex(l.rgb), "alpha": l.alpha,
                       "width_px": l.width_px, "dash_px": l.dash_px}),
            )
        })
        .collect();
    json!({
        "layers": layers,
        "order": LAYERS.iter().map(|l| l.key).collect::<Vec<_>>(),
        "ramp": RAMP.iter().map(|&c| hex(c)).collect::<Vec<_>>(),
        "corridors": CORRIDORS.iter().map(|&c| hex(c)).collect::<Vec<_>>(),
        "ink": hex(INK),
        "background": hex(BACKGROUND),
        "hillshade_grey": HILLSHADE,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_python_side_reads_this_palette() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../axel-py/python/axel/palette.json"
        );
        let text = std::fs::read_to_string(path).expect("palette.json beside axel.plot");
        let theirs: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            theirs,
            palette_json(),
            "regenerate with `cargo run -p axel-plan --example palette_json > {path}`"
        );
    }

    #[test]
    fn keys_are_unique_and_the_ramp_ends_at_its_stops() {
        let mut keys: Vec<_> = LAYERS.iter().map(|l| l.key).collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), LAYERS.len());
        assert_eq!(ramp(0.0), RAMP[0]);
        assert_eq!(ramp(1.0), RAMP[4]);
        assert_eq!(ramp(0.5), RAMP[2]);
    }
}
