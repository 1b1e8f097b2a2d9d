//! Writes a simulated trajectory as an MCAP log (one JSON message per sample on
//! `/axel/rover_state`, with its JSON schema), for Foxglove and the MCAP tools.
//!
//! May touch: the mcap writer and axel-dyn's `Trajectory` only.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::Context;
use axel_dyn::Trajectory;
use mcap::records::MessageHeader;

/// The topic of the rover-state messages.
pub const TOPIC: &str = "/axel/rover_state";

/// JSON schema of one rover-state message.
const SCHEMA: &str = r#"{
  "type": "object",
  "properties": {
    "t": {"type": "number", "description": "time, s"},
    "q": {"type": "array", "items": {"type": "number"}, "description": "[x, y, alpha, beta, phi1, phi2, theta_c] (Eq. 4.20), m and rad"},
    "qd": {"type": "array", "items": {"type": "number"}, "description": "time derivative of q"},
    "tension_n": {"type": "number"},
    "tether_length_m": {"type": "number"},
    "slip": {"type": "string", "description": "no_slip | left_slips | right_slips | both_slip"},
    "wheel_forces_n": {"type": "array", "items": {"type": "number"}, "description": "[f1x, f1y, f2x, f2y]"}
  }
}"#;

/// Writes `trajectory` to `path` as MCAP.
pub fn write(trajectory: &Trajectory, path: &Path) -> anyhow::Result<()> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let context = || format!("writing the MCAP log {}", path.display());
    let mut writer = mcap::Writer::new(BufWriter::new(file)).with_context(context)?;
    let schema = writer
        .add_schema("axel.RoverState", "jsonschema", SCHEMA.as_bytes())
        .with_context(context)?;
    let channel = writer
        .add_channel(schema, TOPIC, "json", &BTreeMap::new())
        .with_context(context)?;
    for i in 0..trajectory.len() {
        let f = &trajectory.forces[i];
        let message = serde_json::json!({
            "t": trajectory.time[i],
            "q": trajectory.q[i],
            "qd": trajectory.qd[i],
            "tension_n": trajectory.tension[i],
            "tether_length_m": trajectory.tether_length[i],
            "slip": trajectory.slip[i].as_str(),
            "wheel_forces_n": [f.f1x, f.f1y, f.f2x, f.f2y],
        });
        let nanos = (trajectory.time[i] * 1e9).round() as u64;
        writer
            .write_to_known_channel(
                &MessageHeader {
                    channel_id: channel,
                    sequence: i as u32,
                    log_time: nanos,
                    publish_time: nanos,
                },
                message.to_string().as_bytes(),
            )
            .with_context(context)?;
    }
    writer.finish().with_context(context)?;
    Ok(())
}
