//! The real-kernel SocketCAN check, run inside qemu by `scripts/qemu-can/run` on a Debian
//! kernel with `can`, `can-raw`, `can-dev`, `vcan` loaded and `vcan0` up (MTU 72 for FD):
//! send and receive, timeouts, filters, an error frame, an FD frame, extended and remote
//! frames, and the drive protocol (SDO PDO mapping, NMT, CiA 402 enable and quick stop)
//! against a simulated drive on its own socket. Prints `AXEL-VCAN-PASS` when every check
//! passed (the host looks for that line; qemu's exit code is not enough).
//!
//! After the checks it measures frames per second from one socket to another on the
//! interface (8-byte frames, at most 64 in flight, median of 5 runs of 10 000) and prints
//! an `AXEL-VCAN-FIGURE` line. Inside `scripts/qemu-can/run` that is a figure of qemu's
//! software (TCG) emulation of the CPU, not of hardware. The figure does not decide the
//! pass line.
//!
//! Run: `vcan_check [IFACE]` (default vcan0).

#![allow(clippy::print_stdout, reason = "a test program reports on stdout")]

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use axel_hw::bus::socketcan_bus::SocketCanBus;
use axel_hw::bus::{BusError, BusEvent, CanBus, CanFrame, Filter};
use axel_hw::canopen::NmtCommand;
use axel_hw::canopen::cia402::{Command, State};
use axel_hw::canopen::pdo::{Direction, PdoMapping};
use axel_hw::canopen::sdo::{self, RealTime, Transport};
use axel_hw::sim::drive::{DriveParams, SimDrive};

type Check = Result<(), String>;
/// A named check.
type NamedCheck = (&'static str, fn(&str) -> Check);

fn expect_frame(bus: &mut SocketCanBus, want: &CanFrame) -> Check {
    match bus.receive(Duration::from_secs(1)) {
        Ok(Some(BusEvent::Frame(f))) if f == *want => Ok(()),
        other => Err(format!("expected {want}, got {other:?}")),
    }
}

fn round_trip(iface: &str) -> Check {
    let (mut a, mut b) = (
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
    );
    for f in [
        CanFrame::new(0x123, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap(),
        CanFrame::new_extended(0x1ABC_DEF0, &[9]).unwrap(),
        CanFrame::new_remote(0x701, false, 1).unwrap(),
    ] {
        a.send(&f).map_err(|e| e.to_string())?;
        expect_frame(&mut b, &f)?;
    }
    Ok(())
}

fn timeout(iface: &str) -> Check {
    let mut b = SocketCanBus::open(iface).map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    match b.receive(Duration::from_millis(100)) {
        Ok(None) if t0.elapsed() >= Duration::from_millis(95) => Ok(()),
        other => Err(format!("{other:?} after {:?}", t0.elapsed())),
    }
}

fn filters(iface: &str) -> Check {
    let (mut a, mut b) = (
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
    );
    b.set_filters(&[Filter {
        id: 0x580,
        mask: 0x780,
        extended: false,
    }])
    .map_err(|e| e.to_string())?;
    let pass = CanFrame::new(0x585, &[1]).unwrap();
    for f in [
        CanFrame::new(0x605, &[0]).unwrap(),
        CanFrame::new_extended(0x585, &[0]).unwrap(),
        pass,
    ] {
        a.send(&f).map_err(|e| e.to_string())?;
    }
    expect_frame(&mut b, &pass)?;
    match b.receive(Duration::from_millis(100)) {
        Ok(None) => Ok(()),
        other => Err(format!("filtered frame came through: {other:?}")),
    }
}

fn error_frame(iface: &str) -> Check {
    let (mut a, mut b) = (
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
    );
    a.send_error_frame(0x40, &[0; 8])
        .map_err(|e| e.to_string())?;
    match b.receive(Duration::from_secs(1)) {
        Ok(Some(BusEvent::Error(BusError::BusOff))) => Ok(()),
        other => Err(format!("expected a bus-off error frame, got {other:?}")),
    }
}

fn fd_frame(iface: &str) -> Check {
    let (mut a, mut b) = (
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
        SocketCanBus::open(iface).map_err(|e| e.to_string())?,
    );
    let data: Vec<u8> = (0..48).collect();
    let f = CanFrame::new_fd(0x10, false, &data, true).unwrap();
    a.send(&f).map_err(|e| e.to_string())?;
    expect_frame(&mut b, &f)
}

fn drive_protocol(iface: &str) -> Check {
    let node = 5;
    let drive_bus = SocketCanBus::open(iface).map_err(|e| e.to_string())?;
    let params = DriveParams {
        rated_torque: 60.0,
        kp: 150.0,
        ki: 4000.0,
        quick_stop_decel: 50.0,
        accel: 10.0,
        rpdo_timeout: Duration::from_secs(5),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let stop2 = stop.clone();
    let drive_thread = std::thread::spawn(move || {
        let mut drive = SimDrive::new(node, drive_bus, "vcan drive", params, 10);
        let t0 = Instant::now();
        while !stop2.load(Ordering::Acquire) {
            let now = t0.elapsed();
            drive.poll(now);
            drive.control(now, 0.0, 0.0, None);
            std::thread::sleep(Duration::from_micros(200));
        }
    });
    let result = (|| -> Check {
        let mut t = RealTime::new(SocketCanBus::open(iface).map_err(|e| e.to_string())?);
        let e = |e: axel_hw::HwError| e.to_string();
        let name = sdo::read(&mut t, node, 0x1008, 0).map_err(e)?;
        if name != b"vcan drive" {
            return Err(format!("device name {name:?}"));
        }
        PdoMapping {
            direction: Direction::Receive,
            number: 0,
            transmission: 255,
            entries: vec![(0x6040, 0, 16), (0x60FF, 0, 32)],
        }
        .configure(&mut t, node)
        .map_err(e)?;
        PdoMapping {
            direction: Direction::Transmit,
            number: 0,
            transmission: 255,
            entries: vec![(0x6041, 0, 16)],
        }
        .configure(&mut t, node)
        .map_err(e)?;
        sdo::write(&mut t, node, 0x6060, 0, &[9]).map_err(e)?;
        t.send(&NmtCommand::Start.frame(node)).map_err(e)?;
        let mut state = State::NotReadyToSwitchOn;
        let rpdo = |cw: u16| {
            CanFrame::new(
                0x200 + u32::from(node),
                &[cw.to_le_bytes()[0], cw.to_le_bytes()[1], 0, 0, 0, 0],
            )
            .unwrap()
        };
        let mut wait_state = |t: &mut RealTime<SocketCanBus>, want: State| -> Check {
            let end = Instant::now() + Duration::from_secs(2);
            while Instant::now() < end {
                if let Ok(Some(BusEvent::Frame(f))) = t.receive(Duration::from_millis(50))
                    && f.id() == 0x180 + u32::from(node)
                    && f.len() == 2
                {
                    state = State::from_statusword(u16::from_le_bytes([f.data()[0], f.data()[1]]));
                    if state == want {
                        return Ok(());
                    }
                }
            }
            Err(format!("drive in {state:?}, wanted {want:?}"))
        };
        for (cmd, want) in [
            (Command::Shutdown, State::ReadyToSwitchOn),
            (Command::SwitchOn, State::SwitchedOn),
            (Command::EnableOperation, State::OperationEnabled),
            (Command::QuickStop, State::QuickStopActive),
        ] {
            t.send(&rpdo(cmd.controlword())).map_err(e)?;
            wait_state(&mut t, want)?;
        }
        Ok(())
    })();
    stop.store(true, Ordering::Release);
    let _ = drive_thread.join();
    result
}

/// Frames per second from `tx` to `rx`: sends `n` with at most `window` in flight and
/// receives every one (a lost frame is an error, not a slower figure).
fn frames_per_second(
    tx: &mut SocketCanBus,
    rx: &mut SocketCanBus,
    n: usize,
) -> Result<f64, String> {
    let f = CanFrame::new(0x123, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap();
    let window = 64;
    let (mut sent, mut got) = (0, 0);
    let start = Instant::now();
    while got < n {
        while sent < n && sent - got < window {
            tx.send(&f).map_err(|e| e.to_string())?;
            sent += 1;
        }
        match rx
            .receive(Duration::from_secs(1))
            .map_err(|e| e.to_string())?
        {
            Some(BusEvent::Frame(r)) if r == f => got += 1,
            Some(other) => return Err(format!("unexpected {other:?}")),
            None => return Err(format!("frame lost after {got} of {n}")),
        }
    }
    Ok(n as f64 / start.elapsed().as_secs_f64())
}

/// The throughput figure line.
fn throughput_figure(iface: &str) -> String {
    let measure = || -> Result<Vec<f64>, String> {
        let mut a = SocketCanBus::open(iface).map_err(|e| e.to_string())?;
        let mut b = SocketCanBus::open(iface).map_err(|e| e.to_string())?;
        (0..5)
            .map(|_| frames_per_second(&mut a, &mut b, 10_000))
            .collect()
    };
    match measure() {
        Ok(mut runs) => {
            runs.sort_by(f64::total_cmp);
            format!(
                "AXEL-VCAN-FIGURE socketcan {iface} frames_per_s={:.0} min={:.0} max={:.0} runs=5x10000 8-byte frames, window 64",
                runs[2], runs[0], runs[4]
            )
        }
        Err(e) => format!("AXEL-VCAN-FIGURE socketcan {iface} not measured: {e}"),
    }
}

fn main() -> ExitCode {
    let iface = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "vcan0".to_owned());
    let checks: [NamedCheck; 6] = [
        ("send-receive (standard, extended, remote)", round_trip),
        ("receive timeout", timeout),
        ("acceptance filters", filters),
        ("error frame", error_frame),
        ("FD frame with BRS", fd_frame),
        (
            "drive protocol: SDO, PDO mapping, NMT, CiA 402 enable and quick stop",
            drive_protocol,
        ),
    ];
    let mut failed = 0;
    for (name, check) in checks {
        match check(&iface) {
            Ok(()) => println!("ok   {name}"),
            Err(e) => {
                failed += 1;
                println!("FAIL {name}: {e}");
            }
        }
    }
    println!("{}", throughput_figure(&iface));
    if failed == 0 {
        println!("AXEL-VCAN-PASS");
        ExitCode::SUCCESS
    } else {
        println!("AXEL-VCAN-FAIL {failed}");
        ExitCode::FAILURE
    }
}
