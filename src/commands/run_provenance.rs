//! What made a simulation: the provenance block of `axel simulate` and `axel hw sim` (a
//! session, `--plan`, `--mission`), in the style of plan.json's `provenance` — the program
//! and its version, the command, the rover and its gravity, every option as given, and
//! when a plan or a mission is followed, that file (its path as given, its size and
//! SHA-256) with the provenance it carries. It goes under `"provenance"` in the JSON report
//! and, for an MCAP written by `--record` / `--out *.mcap`, into a metadata record named
//! [`MCAP_METADATA_NAME`] (the whole block as JSON under `provenance`, and its headline
//! fields as plain strings).
//!
//! May touch: serde_json, axel-plan's `file_sha256`, the file named by the caller (read
//! only).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

/// The name of the MCAP metadata record that holds a recording's provenance.
pub const MCAP_METADATA_NAME: &str = "axel.provenance";

/// The plan or mission file a simulation followed.
#[derive(Debug, Clone, Serialize)]
pub struct Followed {
    /// The path as given on the command line.
    pub path: String,
    /// The file's size, bytes.
    pub file_bytes: u64,
    /// SHA-256 of the file's bytes (lower-case hex).
    pub file_sha256: String,
    /// The provenance the file carries (plan.json's or mission.json's `provenance`), or
    /// null when it carries none.
    pub provenance: serde_json::Value,
}

impl Followed {
    /// The file at `path`.
    pub fn of_file(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let (file_bytes, file_sha256) = axel_plan::file_sha256(path)
            .with_context(|| format!("reading {} for its SHA-256", path.display()))?;
        let provenance = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v.get(axel_plan::PROVENANCE_KEY).cloned())
            .unwrap_or(serde_json::Value::Null);
        Ok(Self {
            path: path.display().to_string(),
            file_bytes,
            file_sha256,
            provenance,
        })
    }
}

/// What made a simulation's output.
#[derive(Debug, Clone, Serialize)]
pub struct RunProvenance {
    /// The program and its version, e.g. "axel 0.1.0".
    pub program: String,
    /// The command: "axel simulate", "axel hw sim", "axel hw sim --plan", ...
    pub made_by: String,
    /// The simulated rover's name.
    pub rover: String,
    /// The gravity simulated, m/s².
    pub gravity_m_s2: f64,
    /// The rover description simulated (axel-dyn's, with its gravity).
    pub rover_description: serde_json::Value,
    /// Every option of the command, as given or defaulted.
    pub options: serde_json::Value,
    /// The plan or mission followed, with its own provenance.
    pub followed: Option<Followed>,
}

impl RunProvenance {
    /// The provenance of a run of `made_by` on `rover` with `options`.
    pub fn new(
        made_by: &str,
        rover: &axel_dyn::Rover,
        options: &impl Serialize,
        followed: Option<Followed>,
    ) -> anyhow::Result<Self> {
        Ok(Self {
            program: format!("axel {}", env!("CARGO_PKG_VERSION")),
            made_by: made_by.to_owned(),
            rover: rover.name.clone(),
            gravity_m_s2: rover.gravity,
            rover_description: serde_json::to_value(rover)
                .context("describing the rover for the provenance")?,
            options: serde_json::to_value(options)
                .context("describing the options for the provenance")?,
            followed,
        })
    }

    /// `report` as a JSON object with this provenance under `"provenance"`.
    pub fn attach(&self, report: &impl Serialize) -> anyhow::Result<serde_json::Value> {
        let mut value = serde_json::to_value(report).context("writing the report as JSON")?;
        let serde_json::Value::Object(fields) = &mut value else {
            anyhow::bail!("the report is not a JSON object: no place for its provenance");
        };
        fields.insert(
            axel_plan::PROVENANCE_KEY.to_owned(),
            serde_json::to_value(self).context("writing the provenance as JSON")?,
        );
        Ok(value)
    }

    /// The MCAP metadata record's fields: `provenance` (this block as JSON) and the
    /// headline fields as plain strings.
    pub fn mcap_metadata(&self) -> anyhow::Result<BTreeMap<String, String>> {
        let mut m = BTreeMap::new();
        m.insert("program".to_owned(), self.program.clone());
        m.insert("made_by".to_owned(), self.made_by.clone());
        m.insert("rover".to_owned(), self.rover.clone());
        m.insert("gravity_m_s2".to_owned(), self.gravity_m_s2.to_string());
        m.insert(
            axel_plan::PROVENANCE_KEY.to_owned(),
            serde_json::to_string(self).context("writing the provenance as JSON")?,
        );
        Ok(m)
    }
}
