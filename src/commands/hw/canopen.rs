//! The CANopen tools on any bus: `axel hw sdo` (read or write an object), `axel hw nmt`
//! (send an NMT command), `axel hw dump` (print frames as they arrive). Parse, call
//! axel-hw's `canopen` and format.
//!
//! May touch: axel-hw's bus and CANopen modules, stdout, the output helpers.

use std::io::Write;
use std::time::{Duration, Instant};

use anyhow::bail;
use axel_hw::bus::BusEvent;
use axel_hw::canopen::NmtCommand;
use axel_hw::canopen::sdo::{self, RealTime};
use axel_hw::canopen::value::{self, DataType};
use clap::{Args, Subcommand};
use serde::Serialize;

use super::open_bus;
use crate::commands::output::Output;

/// `axel hw sdo`
#[derive(Debug, Args)]
pub struct SdoArgs {
    /// Bus address.
    #[arg(long)]
    pub bus: String,
    /// Node id.
    #[arg(long)]
    pub node: u8,
    /// Data type for writing (and for showing a read).
    #[arg(long = "type", global = true)]
    pub ty: Option<String>,
    #[command(subcommand)]
    pub op: SdoOp,
}

/// SDO operations.
#[derive(Debug, Subcommand)]
pub enum SdoOp {
    /// Read INDEX[:SUB].
    Read {
        /// e.g. 0x1018:1
        object: String,
    },
    /// Write VALUE to INDEX[:SUB] (needs --type).
    Write {
        /// e.g. 0x6040:0
        object: String,
        /// The value.
        value: String,
    },
}

/// `axel hw nmt`
#[derive(Debug, Args)]
pub struct NmtArgs {
    /// Bus address.
    #[arg(long)]
    pub bus: String,
    /// start, stop, pre-op, reset, reset-comm.
    pub command: String,
    /// Node id (0 = all).
    pub node: u8,
}

/// `axel hw dump`
#[derive(Debug, Args)]
pub struct DumpArgs {
    /// Bus address.
    #[arg(long)]
    pub bus: String,
    /// Stop after this many frames.
    #[arg(long)]
    pub count: Option<usize>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// What `axel hw sdo --json` prints.
#[derive(Serialize)]
struct SdoReport {
    node: u8,
    index: u16,
    subindex: u8,
    bytes: String,
    value: String,
}

/// Runs `axel hw sdo`.
pub fn sdo(a: &SdoArgs, out: &Output) -> anyhow::Result<()> {
    let ty: Option<DataType> = a.ty.as_deref().map(str::parse).transpose()?;
    let mut t = RealTime::new(open_bus(&a.bus)?);
    let (object, data) = match &a.op {
        SdoOp::Read { object } => {
            let (index, sub) = value::parse_object(object)?;
            let data = sdo::read(&mut t, a.node, index, sub)?;
            ((index, sub), data)
        }
        SdoOp::Write { object, value: v } => {
            let (index, sub) = value::parse_object(object)?;
            let Some(ty) = ty else {
                bail!("writing needs --type (u8, u16, u32, i8, i16, i32, str, hex, ...)")
            };
            let data = value::encode(ty, v)?;
            sdo::write(&mut t, a.node, index, sub, &data)?;
            ((index, sub), data)
        }
    };
    let report = SdoReport {
        node: a.node,
        index: object.0,
        subindex: object.1,
        bytes: value::to_hex(&data),
        value: value::format(ty, &data)?,
    };
    out.emit(&report, || report.value.clone())
}

/// Runs `axel hw nmt`.
pub fn nmt(a: &NmtArgs, out: &Output) -> anyhow::Result<()> {
    let cmd = NmtCommand::parse(&a.command)?;
    if a.node > 127 {
        bail!("node {} is not 0 (all) or 1–127", a.node);
    }
    let mut bus = open_bus(&a.bus)?;
    let frame = cmd.frame(a.node);
    bus.send(&frame)?;
    out.emit(&serde_json::json!({"sent": frame.to_string()}), || {
        format!("sent {frame}")
    })
}

/// Runs `axel hw dump`.
pub fn dump(a: &DumpArgs, out: &Output) -> anyhow::Result<()> {
    let mut bus = open_bus(&a.bus)?;
    let start = Instant::now();
    let end = a
        .seconds
        .map(|s| start + Duration::from_secs_f64(s.max(0.0)));
    let mut n = 0usize;
    let mut stdout = std::io::stdout().lock();
    while a.count.is_none_or(|c| n < c) {
        let wait = end.map_or(Duration::from_millis(100), |e| {
            e.saturating_duration_since(Instant::now())
                .min(Duration::from_millis(100))
        });
        if end.is_some_and(|e| Instant::now() >= e) {
            break;
        }
        match bus.receive(wait)? {
            Some(BusEvent::Frame(f)) => {
                n += 1;
                let t = start.elapsed().as_secs_f64();
                if out.json {
                    writeln!(
                        stdout,
                        "{}",
                        serde_json::json!({"t": t, "frame": f.to_string()})
                    )?;
                } else {
                    writeln!(stdout, "({t:.6}) {} {f}", bus.name())?;
                }
            }
            Some(BusEvent::Error(e)) => writeln!(stdout, "error frame: {e:?}")?,
            None => {}
        }
    }
    Ok(())
}
