//! What made a plan ([`Provenance`]), written beside the plan's own keys in `plan.json` and
//! `replan.json` under `"provenance"`: the DEM (the path as given, its size and the SHA-256 of
//! its bytes, the window and load options, or the synthetic wall's parameters; the grid
//! planned on with a SHA-256 of its heights), its map frame and CRS, every planning option
//! (`PlanParams`: μ, the controllability test, snag height, tether length and friction, the
//! rover description with its gravity), the program and its version, and any check a caller
//! overrode. A plan read back ([`Provenance::of_plan_json`]) tells `axel replan` and
//! `axel hw sim --plan` which terrain and options to use, and which DEM to refuse.
//!
//! Entry points: [`Provenance`], [`DemProvenance`], [`file_sha256`], [`heights_sha256`].
//!
//! May touch: [`crate::planner`]'s `PlanParams` (data only), axel-terrain's `Dem`,
//! `MapFrame` and `WallParams` (data only), sha2, serde_json, the file named by the caller
//! (read only).

use std::io::Read;
use std::path::Path;

use axel_terrain::{CellSource, Dem, LoadOptions, MapFrame, WallParams};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::{PlanError, Result};
use crate::planner::PlanParams;

/// The JSON key of the provenance in `plan.json` and `replan.json`.
pub const PROVENANCE_KEY: &str = "provenance";

/// Where a plan's DEM came from, and the grid it was planned on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemProvenance {
    /// The DEM file's path as given on the command line (or to Python); `None` for the
    /// embedded synthetic wall.
    pub path: Option<String>,
    /// The file's size, bytes.
    pub file_bytes: Option<u64>,
    /// SHA-256 of the file's bytes (lower-case hex).
    pub file_sha256: Option<String>,
    /// The window read, "X0,Y0,X1,Y1" in the file's CRS (`--window`).
    pub window: Option<[f64; 4]>,
    /// The body radius given for a geographic grid, metres (`--body-radius-m`).
    #[serde(default)]
    pub body_radius_m: Option<f64>,
    /// The cell a geographic grid was resampled to, metres (`--resample-cell-m`).
    #[serde(default)]
    pub resample_cell_m: Option<f64>,
    /// The cell size given to a grid whose file gives none (a `.npy`), metres
    /// (`--dem-cell-m`).
    #[serde(default)]
    pub dem_cell_m: Option<f64>,
    /// The synthetic wall's generator parameters (no file).
    pub synthetic: Option<WallParams>,
    /// The grid planned on: columns, rows, cell sizes and origin (DEM frame, metres).
    pub width: usize,
    pub height: usize,
    pub cell_x_m: f64,
    pub cell_y_m: f64,
    pub origin_m: [f64; 2],
    /// SHA-256 of the grid's heights (f32 little-endian, row-major) and no-data mask: the
    /// terrain itself, whatever file it came from.
    pub heights_sha256: String,
    /// DEM frame ↔ the file's CRS.
    pub map_frame: MapFrame,
    /// The CRS of the map coordinates, as far as the file names it: "EPSG:NNNN", "geographic lon/lat
    /// (degrees), seen through an azimuthal equidistant projection", "projected, metres
    /// (the file's CRS; axel keeps its axes, not its name)", or "none (synthetic wall: map
    /// metres = easting x, northing −y)".
    pub crs: String,
}

impl DemProvenance {
    /// The provenance of `dem` as planned on: read from `path` (the path as given) with
    /// `opts` (the window, the geographic options, the cells of a grid its file places
    /// nowhere), or generated from `synthetic`.
    pub fn new(
        dem: &Dem,
        path: Option<&Path>,
        opts: &LoadOptions,
        synthetic: Option<WallParams>,
    ) -> Result<Self> {
        let io = |p: &Path| {
            let path = p.display().to_string();
            move |source| PlanError::Io { path, source }
        };
        let (file_bytes, file_sha256, cells) = match path {
            Some(p) => {
                let (n, h) = file_sha256(p).map_err(io(p))?;
                (Some(n), Some(h), Some(axel_terrain::cell_source(p, opts)?))
            }
            None => (None, None, None),
        };
        let crs = match (dem.map_frame(), path) {
            _ if dem.crs_epsg().is_some() => {
                format!("EPSG:{}", dem.crs_epsg().unwrap_or_default())
            }
            _ if cells == Some(CellSource::Given) => format!(
                "none (the file places its grid nowhere: DEM-frame metres from its first cell's centre, cells of {} m given)",
                dem.cell_x_m()
            ),
            _ if cells == Some(CellSource::Assumed) => "none (the file places its grid nowhere: DEM-frame metres from its first cell's centre, 1 m cells assumed)".to_owned(),
            (MapFrame::Geographic(_), _) => {
                "geographic lon/lat (degrees), resampled through an azimuthal equidistant projection".to_owned()
            }
            (MapFrame::Affine(_), Some(_)) => {
                "projected, metres (the file's CRS: its axes are kept, its name is not read)".to_owned()
            }
            (MapFrame::Affine(_), None) => {
                "none (synthetic wall: map metres are easting = x, northing = -y)".to_owned()
            }
        };
        Ok(Self {
            path: path.map(|p| p.display().to_string()),
            file_bytes,
            file_sha256,
            window: opts.window,
            body_radius_m: opts.body_radius_m,
            resample_cell_m: opts.cell_m,
            dem_cell_m: opts.unplaced_cell_m,
            synthetic,
            width: dem.width(),
            height: dem.height(),
            cell_x_m: dem.cell_x_m(),
            cell_y_m: dem.cell_y_m(),
            origin_m: dem.origin_m(),
            heights_sha256: heights_sha256(dem),
            map_frame: *dem.map_frame(),
            crs,
        })
    }

    /// Why `other` is not the same DEM as this one (the first difference, in words), or
    /// `None`: file bytes first, then the window, then the grid's cells, then its heights.
    pub fn difference(&self, other: &DemProvenance) -> Option<String> {
        if self.file_sha256 != other.file_sha256 {
            return Some(match (&self.file_sha256, &other.file_sha256) {
                (Some(a), Some(b)) => format!(
                    "the DEM file's SHA-256 is {b} ({}), the plan's was {a} ({})",
                    other.path.as_deref().unwrap_or("-"),
                    self.path.as_deref().unwrap_or("-")
                ),
                (Some(_), None) => format!(
                    "the plan was made on the file {}, not on the synthetic wall",
                    self.path.as_deref().unwrap_or("-")
                ),
                _ => format!(
                    "the plan was made on the synthetic wall, not on the file {}",
                    other.path.as_deref().unwrap_or("-")
                ),
            });
        }
        if self.window != other.window {
            return Some(format!(
                "the window is {:?}, the plan's was {:?}",
                other.window, self.window
            ));
        }
        if [self.cell_x_m, self.cell_y_m] != [other.cell_x_m, other.cell_y_m] {
            return Some(format!(
                "the grid's cells are {} x {} m, the plan's were {} x {} m",
                other.cell_x_m, other.cell_y_m, self.cell_x_m, self.cell_y_m
            ));
        }
        if self.heights_sha256 != other.heights_sha256 {
            return Some(format!(
                "the grid's heights differ (SHA-256 {} here, {} in the plan; {} x {} cells here, {} x {} there)",
                other.heights_sha256,
                self.heights_sha256,
                other.width,
                other.height,
                self.width,
                self.height
            ));
        }
        None
    }
}

/// What made a plan: its DEM, its options, the program.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The program and its version, e.g. "axel 0.1.0".
    pub program: String,
    /// What made it: "axel plan", "axel replan", "axel.plan" (Python) ...
    pub made_by: String,
    /// The DEM.
    pub dem: DemProvenance,
    /// Every planning option (the rover description and its gravity included).
    pub params: PlanParams,
    /// The rover's gravity, m/s² (also in `params.rover`; here for a reader's eye).
    pub gravity_m_s2: f64,
    /// The rover's name.
    pub rover: String,
    /// Checks the caller overrode, in words (e.g. a DEM whose hash differs from the plan's).
    #[serde(default)]
    pub overrides: Vec<String>,
}

impl Provenance {
    /// The provenance of a plan made by `made_by` on `dem` with `params`.
    pub fn new(made_by: &str, dem: DemProvenance, params: &PlanParams) -> Self {
        Self {
            program: format!("axel {}", env!("CARGO_PKG_VERSION")),
            made_by: made_by.to_owned(),
            dem,
            gravity_m_s2: params.rover.gravity,
            rover: params.rover.name.clone(),
            params: params.clone(),
            overrides: Vec::new(),
        }
    }

    /// `value` (a plan's or a replan's JSON object) with this provenance under
    /// [`PROVENANCE_KEY`].
    pub fn attach(&self, value: serde_json::Value) -> Result<serde_json::Value> {
        let serde_json::Value::Object(mut fields) = value else {
            return Err(PlanError::Serialise {
                what: "a plan with its provenance",
                message: "not a JSON object".into(),
            });
        };
        let me = serde_json::to_value(self).map_err(|e| PlanError::Serialise {
            what: "a plan's provenance",
            message: e.to_string(),
        })?;
        fields.insert(PROVENANCE_KEY.to_owned(), me);
        Ok(serde_json::Value::Object(fields))
    }

    /// The provenance a `plan.json` (or `replan.json`) carries, `None` when it carries none
    /// (a plan written before axel recorded it, or by another tool).
    pub fn of_plan_json(text: &str) -> Result<Option<Self>> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| PlanError::Serialise {
                what: "a plan.json",
                message: e.to_string(),
            })?;
        match value.get(PROVENANCE_KEY) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(p) => {
                serde_json::from_value(p.clone())
                    .map(Some)
                    .map_err(|e| PlanError::Serialise {
                        what: "a plan's provenance",
                        message: e.to_string(),
                    })
            }
        }
    }
}

/// The size and SHA-256 (lower-case hex) of the file at `path`, read in 1 MiB pieces.
pub fn file_sha256(path: &Path) -> std::io::Result<(u64, String)> {
    let mut file = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0_u8; 1 << 20];
    let mut n = 0_u64;
    loop {
        let got = file.read(&mut buf)?;
        if got == 0 {
            break;
        }
        n += got as u64;
        hasher.update(&buf[..got]);
    }
    Ok((n, hex(&hasher.finalize())))
}

/// Bytes handed to the hasher at a time by [`heights_sha256`].
const HASH_PIECE: usize = 16 << 10;

/// SHA-256 of a grid: its dimensions, its heights (f32 little-endian, row-major) and its
/// no-data mask.
pub fn heights_sha256(dem: &Dem) -> String {
    let mut hasher = Sha256::new();
    hasher.update((dem.width() as u64).to_le_bytes());
    hasher.update((dem.height() as u64).to_le_bytes());
    // The bytes go to the hasher 16 KiB at a time (an update per height cost as much as the
    // hashing itself).
    let mut buf = Vec::with_capacity(HASH_PIECE);
    for piece in dem.heights().chunks(HASH_PIECE / 4) {
        buf.clear();
        buf.extend(piece.iter().flat_map(|h| h.to_le_bytes()));
        hasher.update(&buf);
    }
    if let Some(mask) = dem.nodata_mask() {
        for piece in mask.chunks(HASH_PIECE) {
            buf.clear();
            buf.extend(piece.iter().map(|&m| u8::from(m)));
            hasher.update(&buf);
        }
    }
    hex(&hasher.finalize())
}

fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sha256_of_abc_is_the_standards() {
        // FIPS 180-2, appendix B.1.
        let dir = std::env::temp_dir().join(format!("axel-prov-{}", std::process::id()));
        std::fs::write(&dir, b"abc").unwrap();
        let (n, h) = file_sha256(&dir).unwrap();
        std::fs::remove_file(&dir).unwrap();
        assert_eq!(n, 3);
        assert_eq!(
            h,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    /// The heights' hash is that of the documented bytes (dimensions as u64, heights as f32,
    /// little-endian, then one byte a cell of the no-data mask), as Python's `hashlib` gives
    /// it: `hashlib.sha256(struct.pack('<QQ', w, h) + struct.pack('<%df' % (w * h), *z) +
    /// bytes(mask))` with z and the mask below. 35 000 cells cross the hasher's pieces.
    #[test]
    fn the_heights_hash_is_hashlibs_of_the_documented_bytes() {
        let (w, h) = (5000, 7);
        let z: Vec<f32> = (0..w * h)
            .map(|i| ((i * 37) % 1001) as f32 * 0.25 - 100.0)
            .collect();
        let mask: Vec<bool> = (0..w * h).map(|i| i % 13 == 0).collect();
        let bare = Dem::new(w, h, 1.0, 1.0, z.clone()).unwrap();
        assert_eq!(
            heights_sha256(&bare),
            "f28096caddbb78529f858c5011800f47c1de6c419af5e47a530652e0154afdd1"
        );
        let holed = Dem::with_nodata(w, h, 1.0, 1.0, z, Some(mask)).unwrap();
        assert_eq!(
            heights_sha256(&holed),
            "57f5d83f1ab2b5e8001da9b383819e82c376d8a3fafbef9b40c779d5b0c3c1ce"
        );
    }

    #[test]
    fn provenance_round_trips_through_a_plan_json() {
        let dem = Dem::new(3, 2, 1.0, 1.0, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        let d = DemProvenance::new(&dem, None, &LoadOptions::default(), None).unwrap();
        let p = Provenance::new("test", d, &PlanParams::default());
        let v = p
            .attach(serde_json::json!({"feasible": true}))
            .unwrap()
            .to_string();
        assert_eq!(Provenance::of_plan_json(&v).unwrap(), Some(p.clone()));
        assert_eq!(Provenance::of_plan_json("{}").unwrap(), None);
        // Another grid is another DEM.
        let other = Dem::new(3, 2, 1.0, 1.0, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.5]).unwrap();
        let d2 = DemProvenance::new(&other, None, &LoadOptions::default(), None).unwrap();
        assert!(p.dem.difference(&d2).unwrap().contains("heights differ"));
        assert_eq!(p.dem.difference(&p.dem), None);
    }
}
