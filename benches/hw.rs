//! Speed of axel-hw: the master's control cycle at 1 kHz on the virtual bus (cycle-start
//! jitter p50/p99/max over 5 s, target p99 ≤ 100 µs; drives and load cell answer every SYNC
//! from another thread; with normal scheduling and with SCHED_FIFO 50, alternating, side by
//! side), and frames per second through each bus implementation (virtual
//! bus endpoint to endpoint; SLCAN over TCP through the gateway, both ways, beside the
//! virtual bus; SocketCAN on vcan0 when the kernel has it — otherwise the qemu vcan test,
//! `scripts/qemu-can/run`, measures it under emulation). Each figure is the median of 5
//! repetitions.
//! Run: `cargo bench --bench hw`.

#![allow(clippy::print_stdout, reason = "a benchmark prints its figures")]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use axel_hw::bus::slcan::SlcanBus;
use axel_hw::bus::slcan_gateway::SlcanGateway;
use axel_hw::bus::virtual_bus::VirtualBus;
use axel_hw::bus::{BusEvent, CanBus, CanFrame};
use axel_hw::canopen::sdo::RealTime;
use axel_hw::config::RoverConfig;
use axel_hw::master::Master;
use axel_hw::realtime::cycle_loop;
use axel_hw::scheduling::{Scheduling, schedule_current_thread};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg").unwrap_or_else(|_| "unknown".into())
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    axel_hw::control::percentile::percentile(sorted, p)
}

/// The 1 kHz cycle on a thread of its own scheduled as `rt_priority` asks (0: normal):
/// how it was scheduled, and the lateness of each cycle start, µs.
fn cycle_jitter(seconds: f64, rt_priority: u8) -> (Scheduling, Vec<f64>) {
    std::thread::spawn(move || {
        let scheduling = schedule_current_thread(rt_priority).unwrap();
        (scheduling, cycle_jitter_here(seconds))
    })
    .join()
    .unwrap()
}

/// The 1 kHz cycle on this thread: lateness of each cycle start, µs.
fn cycle_jitter_here(seconds: f64) -> Vec<f64> {
    let bus = VirtualBus::new();
    let mut responder = bus.endpoint();
    let stop = Arc::new(AtomicBool::new(false));
    let stop2 = stop.clone();
    let answer = std::thread::spawn(move || {
        // Four drives (TPDO2: velocity + torque) and the load cell answer every SYNC.
        let frames: Vec<CanFrame> = (1..=4u32)
            .map(|n| CanFrame::new(0x280 + n, &[0, 0, 0, 0, 0, 0]).unwrap())
            .chain(std::iter::once(
                CanFrame::new(0x18A, &8_600_000i32.to_le_bytes()).unwrap(),
            ))
            .collect();
        while !stop2.load(Ordering::Acquire) {
            if let Ok(Some(BusEvent::Frame(f))) = responder.receive(Duration::from_millis(5))
                && f.id() == 0x080
            {
                for r in &frames {
                    let _ = responder.send(r);
                }
            }
        }
    });
    let mut cfg = RoverConfig::axel2();
    cfg.cycle_ms = 1.0;
    cfg.nodes.anchor = None;
    let mut master = Master::new(cfg, false);
    let mut t = RealTime::new(bus.endpoint());
    let late = cycle_loop(&mut master, &mut t, seconds, None, &mut |_, _, _| {}).unwrap();
    stop.store(true, Ordering::Release);
    let _ = answer.join();
    let mut us: Vec<f64> = late.iter().map(|d| d.as_secs_f64() * 1e6).collect();
    us.sort_by(f64::total_cmp);
    us
}

/// Frames per second from `tx` to `rx` (sends `n`, receives all).
fn throughput(tx: &mut dyn CanBus, rx: &mut dyn CanBus, n: usize) -> f64 {
    let f = CanFrame::new(0x123, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap();
    let start = Instant::now();
    let mut got = 0;
    let window = 64;
    let mut sent = 0;
    while got < n {
        while sent < n && sent - got < window {
            tx.send(&f).unwrap();
            sent += 1;
        }
        match rx.receive(Duration::from_millis(500)).unwrap() {
            Some(BusEvent::Frame(_)) => got += 1,
            Some(BusEvent::Error(_)) => {}
            None => panic!("frame lost after {got} of {n}"),
        }
    }
    n as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let reps = 5;
    println!("load average before: {}", loadavg().trim());
    // Normal scheduling and SCHED_FIFO side by side, alternating, on the same machine state.
    let mut normal = Vec::new();
    let mut fifo = Vec::new();
    let mut granted = None;
    for _ in 0..reps {
        normal.push(cycle_jitter(5.0, 0).1);
        let (scheduling, late) = cycle_jitter(5.0, 50);
        granted = Some(scheduling);
        fifo.push(late);
    }
    for (what, runs) in [("normal scheduling", &normal), ("SCHED_FIFO 50", &fifo)] {
        let p50 = median(runs.iter().map(|r| pct(r, 50.0)).collect());
        let p99 = median(runs.iter().map(|r| pct(r, 99.0)).collect());
        let max = median(runs.iter().map(|r| *r.last().unwrap()).collect());
        println!(
            "1 kHz cycle on the virtual bus, {what}, {} cycles x {reps}: start lateness p50 {p50:.1} µs, p99 {p99:.1} µs, max {max:.1} µs (target p99 <= 100 µs: {})",
            runs[0].len(),
            if p99 <= 100.0 { "met" } else { "NOT met" }
        );
    }
    if let Some(g) = granted {
        println!("the SCHED_FIFO runs got: {}", g.describe());
    }
    println!("load average after: {}", loadavg().trim());

    let bus = VirtualBus::new();
    let (mut a, mut b) = (bus.endpoint(), bus.endpoint());
    let v = median(
        (0..reps)
            .map(|_| throughput(&mut a, &mut b, 200_000))
            .collect(),
    );
    println!("virtual bus: {v:.0} frames/s (endpoint to endpoint, 8-byte frames)");

    let gw = SlcanGateway::serve(&bus, "127.0.0.1:0").unwrap();
    let mut s = SlcanBus::connect_tcp(&gw.addr().to_string(), 1_000_000).unwrap();
    std::thread::sleep(Duration::from_millis(50));
    let mut c = bus.endpoint();
    let up = median(
        (0..reps)
            .map(|_| throughput(&mut s, &mut c, 20_000))
            .collect(),
    );
    let down = median(
        (0..reps)
            .map(|_| throughput(&mut c, &mut s, 20_000))
            .collect(),
    );
    println!(
        "SLCAN over TCP via the gateway (event-driven: blocking socket read, condvar wake-up): host->bus {up:.0} frames/s ({:.3} of the virtual bus), bus->host {down:.0} frames/s ({:.3} of the virtual bus)",
        up / v,
        down / v
    );

    match axel_hw::bus::socketcan_bus::SocketCanBus::open("vcan0") {
        Ok(mut x) => {
            let mut y = axel_hw::bus::socketcan_bus::SocketCanBus::open("vcan0").unwrap();
            let sc = median(
                (0..reps)
                    .map(|_| throughput(&mut x, &mut y, 200_000))
                    .collect(),
            );
            println!("SocketCAN vcan0: {sc:.0} frames/s");
        }
        Err(e) => println!("SocketCAN: not measured here ({e})"),
    }
}
