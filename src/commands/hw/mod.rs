//! `axel hw`: the rover's hardware over CAN — the simulated rover (`sim`), its devices alone
//! for an external master (`devices`), the master on a real bus (`run`, with `--plan` the
//! executor), a log summary (`log`) and the CANopen tools (`sdo`, `nmt`, `dump`). One
//! file per subcommand group; what `sim --plan` and `run --plan` share is in [`follow`].
//! Everything here parses, calls axel-hw and formats.
//!
//! May touch: axel-hw and the output helpers.

mod canopen;
mod devices;
mod follow;
mod gateway;
mod log;
mod mission;
mod run;
mod sim;

use std::path::PathBuf;

use anyhow::{Context, bail};
use axel_hw::bus::CanBus;
use axel_hw::bus::address::BusAddress;
use axel_hw::config::RoverConfig;
use clap::{Args, Subcommand};

use super::output::Output;

/// `axel hw ...`
#[derive(Debug, Args)]
pub struct HwArgs {
    #[command(subcommand)]
    pub command: HwCommand,
}

/// The hardware subcommands.
#[derive(Debug, Subcommand)]
pub enum HwCommand {
    /// Run the simulated rover (drives, load cell, anchor on a virtual bus, axel-dyn plant).
    Sim(sim::SimArgs),
    /// Serve the simulated devices (drives, load cell, anchor, plant) with no master, as an
    /// SLCAN adapter over TCP, for `axel hw run` or other tools to drive.
    Devices(devices::DevicesArgs),
    /// Run the master on a real bus with a rover description (with --plan: follow a plan).
    Run(run::RunArgs),
    /// Summarise an MCAP log.
    Log(log::LogArgs),
    /// Read or write an object by SDO.
    Sdo(canopen::SdoArgs),
    /// Send an NMT command.
    Nmt(canopen::NmtArgs),
    /// Print frames as they arrive.
    Dump(canopen::DumpArgs),
}

/// Runs `axel hw`.
pub fn run(args: &HwArgs, out: &Output) -> anyhow::Result<()> {
    match &args.command {
        HwCommand::Sim(a) => sim::run(a, out),
        HwCommand::Devices(a) => devices::run(a, out),
        HwCommand::Run(a) => run::run(a, out),
        HwCommand::Log(a) => log::run(a, out),
        HwCommand::Sdo(a) => canopen::sdo(a, out),
        HwCommand::Nmt(a) => canopen::nmt(a, out),
        HwCommand::Dump(a) => canopen::dump(a, out),
    }
}

/// The rover description at `path` (TOML), or Axel 2's.
fn load_config(path: Option<&PathBuf>) -> anyhow::Result<RoverConfig> {
    match path {
        None => Ok(RoverConfig::axel2()),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            RoverConfig::from_toml(&text).with_context(|| format!("in {}", p.display()))
        }
    }
}

/// Opens the bus at `address`.
fn open_bus(address: &str) -> anyhow::Result<Box<dyn CanBus>> {
    let a: BusAddress = address.parse()?;
    Ok(a.open()?)
}

/// Refuses a number of seconds outside (0, 3600], naming the option.
fn check_seconds(name: &str, s: f64) -> anyhow::Result<()> {
    if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
        bail!("{name} {s} must be in (0, 3600]");
    }
    Ok(())
}

/// Clap's parser of a down-slope speed option (`--speed`), m/s: a number, finite and within
/// ±[`axel_hw::master::DRIVE_SPEED_MAX_M_S`] (axel-hw's own check; negative: up-slope).
fn drive_speed_m_s(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a number (m/s)"))?;
    axel_hw::master::check_drive_speed("speed", v).map_err(|_| {
        format!(
            "must be finite and within ±{} m/s",
            axel_hw::master::DRIVE_SPEED_MAX_M_S
        )
    })?;
    Ok(v)
}
