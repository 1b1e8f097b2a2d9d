//! DEM file formats against independent truth: fixtures written by tifffile, GDAL and numpy
//! (`tests/assets/make_fixtures.py`), the bad-file corpus, round trips and fuzzing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use axel_terrain::{
    Dem, DemFormat, TerrainError, TiffCompression, read_dem, read_dem_bytes, read_npy_with_cell,
    write_dem, write_geotiff,
};
use proptest::prelude::*;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/assets")
}

/// The truth grid and the per-file expectations of `good/expected.txt`.
struct Expected {
    width: usize,
    height: usize,
    /// Row-major, `None` = no-data.
    heights: Vec<Option<f64>>,
    /// file -> (tolerance, shift, `[cell_x, cell_y]`, origin); heights read = truth + shift.
    files: BTreeMap<String, (f64, f64, [f64; 2], [f64; 2])>,
}

fn expected() -> Expected {
    let text = std::fs::read_to_string(assets().join("good/expected.txt")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let grid: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    let (width, height) = (grid[0], grid[1]);
    let mut heights = Vec::new();
    for _ in 0..height {
        heights.extend(lines.next().unwrap().split_whitespace().map(|v| {
            let v: f64 = v.parse().unwrap();
            (!v.is_nan()).then_some(v)
        }));
    }
    let mut files = BTreeMap::new();
    for l in lines {
        let t: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(t[0], "file");
        let n = |i: usize| -> f64 { t[i].parse().unwrap() };
        files.insert(t[1].to_owned(), (n(2), n(3), [n(4), n(5)], [n(6), n(7)]));
    }
    Expected {
        width,
        height,
        heights,
        files,
    }
}

#[test]
fn third_party_fixtures_read_as_the_truth_grid() {
    let ex = expected();
    assert!(
        ex.files.len() >= 16,
        "every format and variant has a fixture"
    );
    for (name, (tol, shift, cell, origin)) in &ex.files {
        let path = assets().join("good").join(name);
        let dem = read_dem(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((dem.width(), dem.height()), (ex.width, ex.height), "{name}");
        assert_eq!([dem.cell_x_m(), dem.cell_y_m()], *cell, "{name}: cell size");
        for k in 0..2 {
            assert!(
                (dem.origin_m()[k] - origin[k]).abs() < 1e-9,
                "{name}: origin {:?} vs {origin:?}",
                dem.origin_m()
            );
        }
        for (i, want) in ex.heights.iter().enumerate() {
            let got = dem.get(i % ex.width, i / ex.width);
            match (want, got) {
                (None, None) => {}
                (Some(w), Some(g)) => {
                    assert!(
                        (w + shift - g).abs() <= *tol,
                        "{name}: cell {i}: {g} vs {w}"
                    );
                }
                _ => panic!("{name}: cell {i}: no-data mismatch ({got:?} vs {want:?})"),
            }
        }
    }
}

#[test]
fn every_good_fixture_has_an_expectation() {
    let ex = expected();
    for entry in std::fs::read_dir(assets().join("good")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        // The detached PDS3 image is read through its label.
        if ["expected.txt", "PDS_F32_DETACHED.IMG", "LDEM_STYLE.IMG"].contains(&name.as_str()) {
            continue;
        }
        assert!(
            ex.files.contains_key(&name),
            "{name} has no line in good/expected.txt"
        );
    }
}

/// The variant name of an error, `BadDem/<inner>` for wrapped DEM validation errors.
fn kind(e: &TerrainError) -> String {
    match e {
        TerrainError::BadDem { source, .. } => format!("BadDem/{}", kind(source)),
        TerrainError::InvalidDims { .. } => "InvalidDims".into(),
        TerrainError::TooLarge { .. } => "TooLarge".into(),
        TerrainError::LengthMismatch { .. } => "LengthMismatch".into(),
        TerrainError::InvalidCellSize { .. } => "InvalidCellSize".into(),
        TerrainError::NonFiniteHeight { .. } => "NonFiniteHeight".into(),
        TerrainError::WindowOffDem { .. } => "WindowOffDem".into(),
        TerrainError::Io { .. } => "Io".into(),
        TerrainError::UnknownFormat { .. } => "UnknownFormat".into(),
        TerrainError::NotFormat { .. } => "NotFormat".into(),
        TerrainError::Truncated { .. } => "Truncated".into(),
        TerrainError::Malformed { .. } => "Malformed".into(),
        TerrainError::UnsupportedSample { .. } => "UnsupportedSample".into(),
        TerrainError::UnsupportedCompression { .. } => "UnsupportedCompression".into(),
        TerrainError::Unsupported { .. } => "Unsupported".into(),
        TerrainError::DataMismatch { .. } => "DataMismatch".into(),
        TerrainError::InvalidParameter { .. } => "InvalidParameter".into(),
        other => format!("other: {other}"),
    }
}

#[test]
fn every_bad_file_fails_with_its_expected_error_naming_the_file() {
    let dir = assets().join("bad");
    let table: BTreeMap<String, String> = std::fs::read_to_string(dir.join("expected.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (f, k) = l.split_once(' ').unwrap();
            (f.to_owned(), k.trim().to_owned())
        })
        .collect();
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name == "expected.txt" {
            continue;
        }
        let want = table
            .get(&name)
            .unwrap_or_else(|| panic!("bad/{name} has no expected error in bad/expected.txt"));
        let path = dir.join(&name);
        let err = match read_dem(&path) {
            Ok(dem) => panic!(
                "bad/{name} was read as a {} x {} DEM",
                dem.width(),
                dem.height()
            ),
            Err(e) => e,
        };
        assert_eq!(&kind(&err), want, "bad/{name}: {err}");
        let stem = if want == "Io" {
            "NOT_THERE"
        } else {
            name.as_str()
        };
        assert!(
            err.to_string().contains(stem),
            "bad/{name}: message does not name the file: {err}"
        );
        seen += 1;
    }
    assert_eq!(
        seen,
        table.len(),
        "bad/expected.txt lists files that do not exist"
    );
}

#[test]
fn every_bad_file_read_through_a_window_is_an_error_naming_it_or_a_dem_never_a_panic() {
    // The window readers (GeoTIFF chunks, PDS3 lines, .npy seek, ESRI ASCII skip) have
    // their own header paths; a window read may succeed where the whole read fails only
    // because it does not read past the window (values after it are not seen, except
    // by an ESRI ASCII window that reaches the last row).
    let dir = assets().join("bad");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name == "expected.txt" {
            continue;
        }
        let path = dir.join(&name);
        for window in [[-1e12, -1e12, 1e12, 1e12], [0.0, -1.0, 1.0, 0.0]] {
            let opts = axel_terrain::LoadOptions {
                window: Some(window),
                ..axel_terrain::LoadOptions::default()
            };
            if let Err(err) = axel_terrain::load_dem(&path, &opts) {
                let msg = format!("{err}");
                assert!(
                    msg.contains(&name)
                        || kind(&err).ends_with("InvalidParameter")
                        || kind(&err) == "WindowOffDem"
                        || (kind(&err) == "Io" && msg.contains("NOT_THERE")),
                    "bad/{name} through a window: message does not name the file: {msg}"
                );
            }
        }
    }
}

/// A test DEM with non-square cells, an origin, negative and fractional heights and holes.
fn sample_dem() -> Dem {
    let (w, h) = (13, 9);
    let heights: Vec<f32> = (0..w * h)
        .map(|i| (i as f32 * 0.37).sin() * 50.0 - 3.0)
        .collect();
    let mask: Vec<bool> = (0..w * h).map(|i| i % 11 == 4).collect();
    Dem::with_nodata(w, h, 0.5, 2.0, heights, Some(mask))
        .unwrap()
        .with_origin([123.25, -456.5])
}

fn same_grid(a: &Dem, b: &Dem) {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    assert_eq!(a.nodata_mask(), b.nodata_mask());
    for row in 0..a.height() {
        for col in 0..a.width() {
            assert_eq!(a.get(col, row), b.get(col, row), "cell ({col}, {row})");
        }
    }
}

fn same_georef(a: &Dem, b: &Dem) {
    assert_eq!([a.cell_x_m(), a.cell_y_m()], [b.cell_x_m(), b.cell_y_m()]);
    for k in 0..2 {
        assert!(
            (a.origin_m()[k] - b.origin_m()[k]).abs() < 1e-9,
            "{:?} vs {:?}",
            a.origin_m(),
            b.origin_m()
        );
    }
}

#[test]
fn round_trip_per_format_and_every_format_gives_the_same_heights() {
    let dem = sample_dem();
    let dir = tempfile::tempdir().unwrap();
    let mut back = Vec::new();
    for name in ["a.tif", "a.asc", "a.npy"] {
        let p = dir.path().join(name);
        write_dem(&dem, &p).unwrap();
        back.push((name, read_dem(&p).unwrap()));
    }
    for c in [TiffCompression::Lzw, TiffCompression::Deflate] {
        let p = dir.path().join(format!("{c:?}.tiff"));
        write_geotiff(&dem, &p, c).unwrap();
        back.push(("compressed tiff", read_dem(&p).unwrap()));
    }
    for (name, b) in &back {
        same_grid(&dem, b);
        if *name != "a.npy" {
            same_georef(&dem, b);
        }
    }
    let npy = read_npy_with_cell(&dir.path().join("a.npy"), 0.5, 2.0).unwrap();
    assert_eq!([npy.cell_x_m(), npy.cell_y_m()], [0.5, 2.0]);
    assert!(write_dem(&dem, &dir.path().join("a.img")).is_err());
    assert!(matches!(
        write_dem(&dem, &dir.path().join("a.xyz")),
        Err(TerrainError::UnknownFormat { .. })
    ));
}

#[test]
fn our_files_read_by_gdal_conventions_match_the_fixtures() {
    // The GDAL-made fixture and our rewrite of it agree on heights and georeference.
    let src = read_dem(&assets().join("good/gdal_f32_lzw_pred.tif")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for name in ["b.tif", "b.asc"] {
        let p = dir.path().join(name);
        write_dem(&src, &p).unwrap();
        let b = read_dem(&p).unwrap();
        same_grid(&src, &b);
        same_georef(&src, &b);
    }
}

#[test]
fn magic_bytes_decide_for_unknown_extensions_and_check_known_ones() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("dem.bin");
    std::fs::copy(assets().join("good/tf_f32_strips.tif"), &p).unwrap();
    assert_eq!(read_dem(&p).unwrap().width(), 7);
    let bytes = std::fs::read(assets().join("good/np_f4_v1.npy")).unwrap();
    assert!(matches!(
        read_dem_bytes(&bytes, DemFormat::GeoTiff, Path::new("x.tif")),
        Err(TerrainError::NotFormat { .. })
    ));
    assert_eq!(
        DemFormat::from_extension(Path::new("A.TIF")),
        Some(DemFormat::GeoTiff)
    );
    assert_eq!(DemFormat::sniff(&bytes), Some(DemFormat::Npy));
}

/// A random DEM: dims 1..=12, arbitrary finite f32 heights, random holes and georeference.
fn arb_dem() -> impl Strategy<Value = Dem> {
    (1usize..=12, 1usize..=12).prop_flat_map(|(w, h)| {
        (
            prop::collection::vec(
                prop_oneof![
                    -1e6f32..1e6f32,
                    any::<f32>().prop_filter("finite", |v| v.is_finite())
                ],
                w * h,
            ),
            prop::collection::vec(prop::bool::weighted(0.1), w * h),
            0.01f64..100.0,
            0.01f64..100.0,
            -1e6f64..1e6,
            -1e6f64..1e6,
        )
            .prop_map(move |(heights, mask, cx, cy, ox, oy)| {
                Dem::with_nodata(w, h, cx, cy, heights, Some(mask))
                    .unwrap()
                    .with_origin([ox, oy])
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn random_grids_round_trip_through_every_writable_format(dem in arb_dem()) {
        let dir = tempfile::tempdir().unwrap();
        for name in ["r.tif", "r.asc", "r.npy"] {
            let p = dir.path().join(name);
            write_dem(&dem, &p).unwrap();
            let back = read_dem(&p).unwrap();
            prop_assert_eq!(back.nodata_mask(), dem.nodata_mask());
            for i in 0..dem.len() {
                let (c, r) = (i % dem.width(), i / dem.width());
                prop_assert_eq!(back.get(c, r), dem.get(c, r));
            }
            if name != "r.npy" {
                prop_assert_eq!([back.cell_x_m(), back.cell_y_m()], [dem.cell_x_m(), dem.cell_y_m()]);
                for k in 0..2 {
                    prop_assert!((back.origin_m()[k] - dem.origin_m()[k]).abs() < 1e-6);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    #[test]
    fn mutated_files_never_panic(
        file in prop::sample::select(vec![
            "tf_f32_strips.tif", "tf_f64_tiled_deflate.tif", "tf_i16_scaled.tif",
            "gdal_f32_lzw_pred.tif", "gdal_i16_tiled_deflate.tif", "gdal.asc",
            "np_f4_v1.npy", "np_f8_v2.npy", "pds_lsb16_attached.img", "pds_pcreal_prefix.img",
        ]),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let path = assets().join("good").join(file);
        let mut bytes = std::fs::read(&path).unwrap();
        for (at, v) in edits {
            let i = at.index(bytes.len());
            bytes[i] = v;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        let format = DemFormat::from_extension(&path).unwrap();
        // Any Result is fine; a panic or an abort is not.
        let _ = read_dem_bytes(&bytes, format, &path);
    }
}

/// A PDS3 file with an attached label, written plainly from the PDS3 standard.
fn pds3_file(w: usize, h: usize, sample: usize, raw: &[i16], scale: f64, offset: f64) -> Vec<u8> {
    let (name, bits) = [
        ("LSB_INTEGER", 16),
        ("MSB_INTEGER", 16),
        ("LSB_INTEGER", 32),
        ("MSB_UNSIGNED_INTEGER", 32),
        ("PC_REAL", 32),
        ("IEEE_REAL", 64),
    ][sample];
    let mut data = Vec::new();
    for &v in raw {
        match sample {
            0 => data.extend_from_slice(&v.to_le_bytes()),
            1 => data.extend_from_slice(&v.to_be_bytes()),
            2 => data.extend_from_slice(&i32::from(v).to_le_bytes()),
            3 => {
                let dn = u32::try_from(i32::from(v) + 40_000).unwrap();
                data.extend_from_slice(&dn.to_be_bytes());
            }
            4 => data.extend_from_slice(&f32::from(v).to_le_bytes()),
            _ => data.extend_from_slice(&f64::from(v).to_be_bytes()),
        }
    }
    let record = w * bits / 8;
    let label = |n: usize| {
        format!(
            "PDS_VERSION_ID = PDS3\nRECORD_TYPE = FIXED_LENGTH\nRECORD_BYTES = {record}\n\
             LABEL_RECORDS = {n}\n^IMAGE = {}\nOBJECT = IMAGE\n  LINES = {h}\n  \
             LINE_SAMPLES = {w}\n  SAMPLE_TYPE = {name}\n  SAMPLE_BITS = {bits}\n  \
             SCALING_FACTOR = {scale:?}\n  OFFSET = {offset:?}\nEND_OBJECT = IMAGE\nEND\n",
            n + 1
        )
    };
    let n = (1..=4096).find(|&n| label(n).len() <= n * record).unwrap();
    let mut out = label(n).into_bytes();
    out.resize(n * record, b' ');
    out.extend_from_slice(&data);
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_pds3_images_read_back(
        (w, h, raw) in (1usize..=9, 1usize..=9).prop_flat_map(|(w, h)| {
            (Just(w), Just(h), prop::collection::vec(any::<i16>(), w * h))
        }),
        sample in 0usize..6,
        scale in prop_oneof![Just(1.0), Just(0.5), 0.001f64..10.0],
        offset in prop_oneof![Just(0.0), Just(1_737_400.0), -1e4f64..1e4],
    ) {
        let bytes = pds3_file(w, h, sample, &raw, scale, offset);
        let dem = read_dem_bytes(&bytes, DemFormat::Pds3, Path::new("r.img")).unwrap();
        prop_assert_eq!((dem.width(), dem.height()), (w, h));
        for (i, &v) in raw.iter().enumerate() {
            let dn = if sample == 3 { f64::from(v) + 40_000.0 } else { f64::from(v) };
            let want = (dn * scale + offset) as f32;
            prop_assert_eq!(dem.get(i % w, i / w), Some(f64::from(want)));
        }
    }
}
