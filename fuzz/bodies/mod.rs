//! What each fuzz target does with one input, shared by the cargo-fuzz targets
//! (`fuzz/fuzz_targets/*.rs`, nightly) and by the corpus replay of the main workspace
//! (`tests/fuzz_corpus.rs`, stable, run by `cargo test`), so the smoke over the kept corpora
//! checks exactly what the fuzzers check. Any input: an error or a value, never a panic; where
//! a second path reads the same input (a window, a round trip), the two must agree.
//!
//! May touch: the axel crates' public parsers (no files, no network).

#![allow(dead_code)] // each fuzz target uses one body

use std::path::Path;

use axel_terrain::{
    DemFormat, MapFrame, Raster, read_geotiff_window_bytes, read_raster_bytes,
    read_text_or_npy_window_bytes,
};

/// What a target does with one input.
pub type Body = fn(&[u8]);

/// The targets, by name (the folder of each corpus under `fuzz/corpus/`).
pub const TARGETS: &[(&str, Body)] = &[
    ("geotiff", geotiff),
    ("pds3", pds3),
    ("esri_ascii", esri_ascii),
    ("npy", npy),
    ("rover", rover),
    ("scenario", scenario),
    ("plan_json", plan_json),
    ("obstacles_geojson", obstacles_geojson),
    ("slcan_lines", slcan_lines),
];

/// GeoTIFF: the whole-file reader, and the windowed reader (only some strips/tiles) on a
/// window chosen by the input's first bytes.
pub fn geotiff(data: &[u8]) {
    let path = Path::new("fuzz.tif");
    let _ = read_raster_bytes(data, DemFormat::GeoTiff, path);
    if data.len() > 4 {
        let w = [
            usize::from(data[0] & 7),
            usize::from(data[1] & 7),
            usize::from(data[2] & 15) + 1,
            usize::from(data[3] & 15) + 1,
        ];
        let _ = read_geotiff_window_bytes(&data[4..], w, path);
    }
}

/// PDS3: an attached ODL label and its image (projected or SIMPLE CYLINDRICAL).
pub fn pds3(data: &[u8]) {
    let _ = read_raster_bytes(data, DemFormat::Pds3, Path::new("fuzz.img"));
}

/// ESRI ASCII grid: the whole read, and a window read checked against the whole read cut to
/// the same window.
pub fn esri_ascii(data: &[u8]) {
    whole_and_window(data, DemFormat::EsriAscii, Path::new("fuzz.asc"));
}

/// NumPy .npy: as [`esri_ascii`].
pub fn npy(data: &[u8]) {
    whole_and_window(data, DemFormat::Npy, Path::new("fuzz.npy"));
}

/// The whole read of a text or `.npy` grid, and a window (chosen by the input's last bytes)
/// that must equal the whole read cut to it.
fn whole_and_window(data: &[u8], format: DemFormat, path: &Path) {
    let whole = read_raster_bytes(data, format, path);
    let k = |i: usize| usize::from(data.len().checked_sub(i + 1).map_or(0, |j| data[j]));
    let Ok(Raster::Metric(dem)) = whole else {
        let _ = read_text_or_npy_window_bytes(data, format, [0, k(0), 1, 1 + k(1)], path);
        return;
    };
    let (w, h) = (dem.width(), dem.height());
    let (c0, r0) = (k(0) % w, k(1) % h);
    let win = [c0, r0, 1 + k(2) % (w - c0), 1 + k(3) % (h - r0)];
    let Ok((Raster::Metric(got), _)) = read_text_or_npy_window_bytes(data, format, win, path)
    else {
        panic!("the whole file reads but its window {win:?} does not");
    };
    let cut = dem.window(win[0], win[1], win[2], win[3]).unwrap();
    assert_eq!((got.width(), got.height()), (cut.width(), cut.height()));
    assert_eq!(
        got.origin_m().map(f64::to_bits),
        cut.origin_m().map(f64::to_bits)
    );
    for r in 0..cut.height() {
        for c in 0..cut.width() {
            assert_eq!(got.is_valid(c, r), cut.is_valid(c, r));
            if cut.is_valid(c, r) {
                let i = r * cut.width() + c;
                assert_eq!(got.heights()[i].to_bits(), cut.heights()[i].to_bits());
            }
        }
    }
}

/// Rover descriptions (axel-dyn's loader): TOML and JSON, validated.
pub fn rover(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = axel_dyn::Rover::from_toml_str(text);
        let _ = axel_dyn::Rover::from_json_str(text);
    }
}

/// Simulation scenarios (axel-dyn): JSON, validated.
pub fn scenario(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = axel_dyn::Scenario::from_json_str(text);
    }
}

/// A `plan.json` as `axel hw sim --plan` reads it (every leg, from its default start and from
/// a start chosen by the input's length), and as `axel replan` parses it; a plan that parses
/// writes back to JSON that parses to the same plan.
pub fn plan_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let rover = axel_dyn::Rover::axel2();
    for leg in [
        axel_hw::executor::Leg::Descent,
        axel_hw::executor::Leg::Ascent,
        axel_hw::executor::Leg::RoundTrip,
    ] {
        let _ = axel_hw::executor::PlanInput::with_plant(text, 0.1, leg, None, &rover);
        let _ =
            axel_hw::executor::PlanInput::with_plant(text, 0.1, leg, Some(data.len() % 7), &rover);
    }
    if let Ok(plan) = serde_json::from_str::<axel_plan::Plan>(text) {
        let again = serde_json::to_string(&plan).expect("a parsed plan writes back");
        let back: axel_plan::Plan =
            serde_json::from_str(&again).expect("a written plan parses back");
        assert_eq!(
            serde_json::to_string(&back).unwrap(),
            again,
            "a plan's JSON round trip changed it"
        );
    }
}

/// Replan obstacles: GeoJSON polygons read in a north-up map frame and in a rotated one.
pub fn obstacles_geojson(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let north_up = MapFrame::default();
    let _ = axel_plan::obstacles_from_geojson(text, &north_up);
    let (s, c) = 0.5_f64.sin_cos();
    let rotated = MapFrame::Affine(axel_terrain::AffineFrame {
        origin_map: [500_000.0, -1_200_000.0],
        x_axis_map: [c, s],
        y_axis_map: [s, -c],
    });
    let _ = axel_plan::obstacles_from_geojson(text, &rotated);
}

/// SLCAN (Lawicel) lines as the gateway and the serial bus split and decode them; a decoded
/// frame encodes to a line that decodes to the same frame.
pub fn slcan_lines(data: &[u8]) {
    use axel_hw::bus::slcan::{Line, LineSplitter, Token, decode, encode};
    let mut lines = LineSplitter::default();
    lines.push(data);
    while let Some(token) = lines.next_token() {
        let Token::Line(line) = token else { continue };
        if let Ok(Line::Frame(f)) = decode(&line) {
            let again = encode(&f);
            let back = decode(again.trim_end_matches('\r'));
            assert!(
                matches!(&back, Ok(Line::Frame(g)) if *g == f),
                "{line:?} decodes to {f:?}, which encodes to {again:?}, which decodes to {back:?}"
            );
        }
    }
}
