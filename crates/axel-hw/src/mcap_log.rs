//! The one MCAP writer of axel: JSON messages on named topics, each with a JSON schema (so
//! Foxglove shows them without configuration), chunked and flushed at least every half
//! second of wall time, so a killed process loses at most the last second. Each chunk is
//! buffered in memory and written whole, with its real length, when it closes, and the file
//! ends in a provisional footer between flushes (`mcap_file`): a killed file is a valid MCAP
//! without a summary, which every reader — the Python and Rust `mcap` readers, Foxglove —
//! reads to its last chunk. (The mcap writer's default streams a chunk to disk under a
//! placeholder length, patched when it closes; readers stop at such a chunk, and the
//! reference Python reader then yields nothing.) A tolerant reader
//! that returns everything up to the last complete chunk of a truncated file; and the two
//! recordings axel makes — a simulated trajectory (`axel simulate`) and hardware telemetry
//! (frames, drive states, tension, supervisor events), each with a metadata record of what
//! made it where the caller gives one ([`McapLog::write_metadata`]).
//!
//! May touch: the mcap crate, std::fs, serde_json, axel-dyn's `Trajectory`, `mcap_file`.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use axel_dyn::Trajectory;
use mcap::records::MessageHeader;
use serde::Serialize;

use crate::bus::CanFrame;
use crate::error::{HwError, Result};
use crate::mcap_file::CrashSafeFile;

/// Wall time between chunk flushes.
pub const FLUSH_EVERY: Duration = Duration::from_millis(500);

/// The rover-state topic of `axel simulate`.
pub const TOPIC_ROVER_STATE: &str = "/axel/rover_state";
/// CAN frames topic.
pub const TOPIC_FRAMES: &str = "/can/frames";
/// Decoded telemetry topic.
pub const TOPIC_TELEMETRY: &str = "/axel/telemetry";
/// Supervisor events topic.
pub const TOPIC_SUPERVISOR: &str = "/axel/supervisor";

/// JSON schema of one rover-state message.
pub const SCHEMA_ROVER_STATE: &str = r#"{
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

/// JSON schema of one CAN frame message.
pub const SCHEMA_FRAME: &str = r#"{
  "type": "object",
  "properties": {
    "t": {"type": "number", "description": "bus time, s"},
    "dir": {"type": "string", "description": "rx | tx (as the master saw it)"},
    "id": {"type": "integer", "description": "identifier"},
    "extended": {"type": "boolean"},
    "remote": {"type": "boolean"},
    "fd": {"type": "boolean"},
    "data": {"type": "string", "description": "payload, hex"},
    "text": {"type": "string", "description": "candump form"}
  }
}"#;

/// JSON schema of one telemetry sample.
pub const SCHEMA_TELEMETRY: &str = r#"{
  "type": "object",
  "properties": {
    "t": {"type": "number", "description": "s"},
    "drive_states": {"type": "array", "items": {"type": "string"}, "description": "CiA 402 states: wheel left, wheel right, caster, spool"},
    "drive_velocities": {"type": "array", "items": {"type": "number"}, "description": "velocity actual, rad/s"},
    "drive_targets": {"type": "array", "items": {"type": "number"}, "description": "target velocity, rad/s"},
    "tension_n": {"type": "number", "description": "measured tension (calibrated, filtered), N"},
    "tension_true_n": {"type": "number", "description": "plant tension (simulation only), N"},
    "setpoint_n": {"type": "number", "description": "tension set-point, N"},
    "spool_rate": {"type": "number", "description": "spool command, m/s (positive pays out)"},
    "x_m": {"type": "number", "description": "rover position up-slope (thesis frame), m"},
    "y_m": {"type": "number", "description": "rover position across the slope (thesis frame), m"},
    "heading_rad": {"type": "number", "description": "heading (thesis frame, 0 = caster arm up-slope), rad"},
    "tether_m": {"type": "number", "description": "tether out, m"},
    "tripped": {"type": "boolean", "description": "supervisor tripped"}
  }
}"#;

/// JSON schema of one supervisor event.
pub const SCHEMA_SUPERVISOR: &str = r#"{
  "type": "object",
  "properties": {
    "t_s": {"type": "number", "description": "detection time, s"},
    "cause": {"type": "string", "description": "tension-over-limit | emcy | drive-fault | heartbeat-lost | bus-off | sensor-implausible | anchor-margin | operator-stop"}
  }
}"#;

/// An MCAP file being written.
pub struct McapLog {
    writer: mcap::Writer<CrashSafeFile>,
    path: PathBuf,
    channels: BTreeMap<String, u16>,
    sequence: u32,
    written: u64,
    last_flush: Instant,
}

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl McapLog {
    /// Creates `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path)
            .map_err(|e| HwError::io(format!("creating {}", path.display()), e))?;
        let mut log = Self {
            // No seeking: each chunk is buffered and written whole with its length (see the
            // module doc), at the cost of holding one chunk (≤ FLUSH_EVERY of messages) in
            // memory.
            writer: mcap::WriteOptions::new()
                .profile("")
                .disable_seeking(true)
                .create(CrashSafeFile::new(file))
                .map_err(|e| mcap_err(path, &e))?,
            path: path.to_owned(),
            channels: BTreeMap::new(),
            sequence: 0,
            written: 0,
            last_flush: Instant::now(),
        };
        log.flush()?;
        Ok(log)
    }

    fn err(&self, e: &mcap::McapError) -> HwError {
        mcap_err(&self.path, e)
    }

    /// Adds a JSON topic with its schema (once per topic).
    pub fn add_topic(&mut self, topic: &str, schema_name: &str, schema: &str) -> Result<()> {
        if self.channels.contains_key(topic) {
            return Ok(());
        }
        let s = self
            .writer
            .add_schema(schema_name, "jsonschema", schema.as_bytes())
            .map_err(|e| self.err(&e))?;
        let c = self
            .writer
            .add_channel(s, topic, "json", &BTreeMap::new())
            .map_err(|e| self.err(&e))?;
        self.channels.insert(topic.to_owned(), c);
        Ok(())
    }

    /// Writes one message at `t` on `topic` (added before).
    pub fn write(&mut self, topic: &str, t: Duration, message: &impl Serialize) -> Result<()> {
        let Some(&channel_id) = self.channels.get(topic) else {
            return Err(HwError::Mcap {
                path: self.path.display().to_string(),
                message: format!("topic {topic} was not added"),
            });
        };
        let data = serde_json::to_vec(message).map_err(|e| HwError::Mcap {
            path: self.path.display().to_string(),
            message: e.to_string(),
        })?;
        let nanos = t.as_nanos() as u64;
        self.writer
            .write_to_known_channel(
                &MessageHeader {
                    channel_id,
                    sequence: self.sequence,
                    log_time: nanos,
                    publish_time: nanos,
                },
                &data,
            )
            .map_err(|e| self.err(&e))?;
        self.sequence = self.sequence.wrapping_add(1);
        self.written += 1;
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes a metadata record `name` holding `fields` (a recording's provenance: what
    /// made it, with which options), between chunks; the summary indexes it.
    pub fn write_metadata(&mut self, name: &str, fields: &BTreeMap<String, String>) -> Result<()> {
        self.writer
            .write_metadata(&mcap::records::Metadata {
                name: name.to_owned(),
                metadata: fields.clone(),
            })
            .map_err(|e| self.err(&e))?;
        self.flush()
    }

    /// Messages written so far (on every topic).
    pub fn messages_written(&self) -> u64 {
        self.written
    }

    /// Closes the current chunk and writes it to disk.
    pub fn flush(&mut self) -> Result<()> {
        self.last_flush = Instant::now();
        self.writer.flush().map_err(|e| self.err(&e))
    }

    /// Writes the summary and closes the file.
    pub fn finish(self) -> Result<()> {
        let Self {
            mut writer, path, ..
        } = self;
        writer.finish().map_err(|e| mcap_err(&path, &e))?;
        writer
            .into_inner()
            .close()
            .map_err(|e| HwError::io(format!("closing {}", path.display()), e))
    }

    /// Adds the hardware topics (frames, telemetry, supervisor).
    pub fn add_hardware_topics(&mut self) -> Result<()> {
        self.add_topic(TOPIC_FRAMES, "axel.CanFrame", SCHEMA_FRAME)?;
        self.add_topic(TOPIC_TELEMETRY, "axel.Telemetry", SCHEMA_TELEMETRY)?;
        self.add_topic(TOPIC_SUPERVISOR, "axel.SupervisorEvent", SCHEMA_SUPERVISOR)
    }

    /// Writes one CAN frame.
    pub fn write_frame(&mut self, t: Duration, rx: bool, frame: &CanFrame) -> Result<()> {
        let hex = crate::canopen::value::to_hex(frame.data());
        let msg = serde_json::json!({
            "t": t.as_secs_f64(),
            "dir": if rx { "rx" } else { "tx" },
            "id": frame.id(),
            "extended": frame.is_extended(),
            "remote": frame.is_remote(),
            "fd": frame.is_fd(),
            "data": hex,
            "text": frame.to_string(),
        });
        self.write(TOPIC_FRAMES, t, &msg)
    }
}

fn mcap_err(path: &Path, e: &mcap::McapError) -> HwError {
    HwError::Mcap {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes a simulated trajectory as MCAP, one message per sample on [`TOPIC_ROVER_STATE`].
pub fn write_trajectory(trajectory: &Trajectory, path: &Path) -> Result<()> {
    write_trajectory_with_metadata(trajectory, path, None)
}

/// [`write_trajectory`], with a metadata record (`name`, `fields`: the run's provenance)
/// ahead of the messages.
pub fn write_trajectory_with_metadata(
    trajectory: &Trajectory,
    path: &Path,
    metadata: Option<(&str, &BTreeMap<String, String>)>,
) -> Result<()> {
    let mut log = McapLog::create(path)?;
    if let Some((name, fields)) = metadata {
        log.write_metadata(name, fields)?;
    }
    log.add_topic(TOPIC_ROVER_STATE, "axel.RoverState", SCHEMA_ROVER_STATE)?;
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
        log.write(
            TOPIC_ROVER_STATE,
            Duration::from_secs_f64(trajectory.time[i].max(0.0)),
            &message,
        )?;
    }
    log.finish()
}

/// One message read back.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedMessage {
    /// Topic.
    pub topic: String,
    /// Log time.
    pub t: Duration,
    /// JSON payload.
    pub data: Vec<u8>,
}

/// What [`read_messages`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadBack {
    /// Every message up to the last complete chunk.
    pub messages: Vec<LoggedMessage>,
    /// Whether the recorder closed the file (its summary written); a killed recorder's file
    /// ends in a footer that announces no summary.
    pub complete: bool,
}

/// Reads every message of an MCAP file; a killed recorder's file (or a truncated one) yields
/// what its complete chunks hold, with `complete = false`.
pub fn read_messages(bytes: &[u8]) -> Result<ReadBack> {
    let stream = mcap::MessageStream::new(bytes).map_err(|e| HwError::Mcap {
        path: "<bytes>".into(),
        message: e.to_string(),
    })?;
    let mut messages = Vec::new();
    let mut complete = mcap::read::footer(bytes).is_ok_and(|f| f.summary_start != 0);
    for m in stream {
        if let Ok(m) = m {
            messages.push(LoggedMessage {
                topic: m.channel.topic.clone(),
                t: Duration::from_nanos(m.log_time),
                data: m.data.into_owned(),
            });
        } else {
            complete = false;
            break;
        }
    }
    Ok(ReadBack { messages, complete })
}

/// Per topic: message count, first and last time \[s\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicSummary {
    /// Topic.
    pub topic: String,
    /// Messages.
    pub count: usize,
    /// First log time \[s\].
    pub first_s: f64,
    /// Last log time \[s\].
    pub last_s: f64,
}

/// A summary of a log (for `axel hw log`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogSummary {
    /// Topics.
    pub topics: Vec<TopicSummary>,
    /// Whether the file was closed properly.
    pub complete: bool,
    /// Supervisor events (their JSON).
    pub events: Vec<serde_json::Value>,
}

/// Summarises an MCAP file.
pub fn summarize(path: &Path) -> Result<LogSummary> {
    let bytes =
        std::fs::read(path).map_err(|e| HwError::io(format!("reading {}", path.display()), e))?;
    let back = read_messages(&bytes).map_err(|e| match e {
        HwError::Mcap { message, .. } => HwError::Mcap {
            path: path.display().to_string(),
            message,
        },
        other => other,
    })?;
    let mut topics: BTreeMap<String, TopicSummary> = BTreeMap::new();
    let mut events = Vec::new();
    for m in &back.messages {
        let t = m.t.as_secs_f64();
        let e = topics.entry(m.topic.clone()).or_insert(TopicSummary {
            topic: m.topic.clone(),
            count: 0,
            first_s: t,
            last_s: t,
        });
        e.count += 1;
        e.first_s = e.first_s.min(t);
        e.last_s = e.last_s.max(t);
        if m.topic == TOPIC_SUPERVISOR
            && let Ok(v) = serde_json::from_slice(&m.data)
        {
            events.push(v);
        }
    }
    Ok(LogSummary {
        topics: topics.into_values().collect(),
        complete: back.complete,
        events,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncated_file_reads_back_to_its_last_chunk() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.mcap");
        let mut log = McapLog::create(&path).unwrap();
        log.add_hardware_topics().unwrap();
        let f = CanFrame::new(0x181, &[1, 2]).unwrap();
        for k in 0..100u64 {
            log.write_frame(Duration::from_millis(k), true, &f).unwrap();
        }
        log.flush().unwrap();
        let flushed = std::fs::metadata(&path).unwrap().len();
        for k in 100..150u64 {
            log.write_frame(Duration::from_millis(k), true, &f).unwrap();
        }
        assert_eq!(log.messages_written(), 150);
        // Simulate a kill: the bytes on disk are the flushed chunks and nothing of the open
        // one, which is still in memory.
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(
            bytes.len() as u64,
            flushed,
            "the open chunk reached the disk"
        );
        // A valid MCAP as it stands: a footer that announces no summary.
        assert_eq!(mcap::read::footer(&bytes).unwrap().summary_start, 0);
        assert!(mcap::Summary::read(&bytes).unwrap().is_none());
        let back = read_messages(&bytes).unwrap();
        assert!(!back.complete);
        assert_eq!(back.messages.len(), 100);
        let v: serde_json::Value = serde_json::from_slice(&back.messages[99].data).unwrap();
        assert_eq!(v["text"], "181#0102");
        assert_eq!(back.messages[99].t, Duration::from_millis(99));
        log.finish().unwrap();
        let s = summarize(&path).unwrap();
        assert!(s.complete);
        assert_eq!(s.topics[0].count, 150);
    }
}
