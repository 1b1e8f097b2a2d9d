//! End-to-end tests of the SLCAN gateway of `axel hw devices` and `axel hw sim`: who may
//! reach it (`--serve-slcan`, `--slcan-expose`, `--slcan-allow`: loopback unless exposed
//! explicitly, a warning naming the exposure, clients outside the allow list disconnected and
//! counted), and garbage from many clients leaving it serving.

mod common;
mod rng;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use common::{axel, json};
use rng::SplitMix;

/// A running `axel hw devices`: the child, its stderr lines up to the one announcing the
/// address, that address, and the rest of its stderr once it ends.
struct Devices {
    child: Child,
    lines: Vec<String>,
    addr: SocketAddr,
    rest: JoinHandle<String>,
}

impl Devices {
    /// Waits for the end: its JSON report (the test fails unless it succeeded) and the rest
    /// of its stderr.
    fn finish(self) -> (serde_json::Value, String) {
        let out = self.child.wait_with_output().unwrap();
        (json(&out), self.rest.join().unwrap())
    }
}

/// Starts `axel hw devices` serving at `bind` with `extra` options.
#[allow(
    clippy::zombie_processes,
    reason = "the child goes back inside `Devices`, whose `finish` waits for it"
)]
fn devices(bind: &str, extra: &[&str]) -> Devices {
    let mut child = axel()
        .args([
            "hw",
            "devices",
            "--json",
            "--seconds",
            "3",
            "--serve-slcan",
            bind,
        ])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut lines = Vec::new();
    loop {
        let mut line = String::new();
        if err.read_line(&mut line).unwrap() == 0 {
            let status = child.wait().unwrap();
            panic!("the devices ended ({status}) without an address: {lines:?}");
        }
        let line = line.trim().to_owned();
        if let Some(addr) = line.strip_prefix("serving SLCAN on ") {
            let addr: SocketAddr = addr.parse().unwrap();
            lines.push(line.clone());
            let rest = std::thread::spawn(move || {
                let mut rest = String::new();
                let _ = err.read_to_string(&mut rest);
                rest
            });
            return Devices {
                child,
                lines,
                addr,
                rest,
            };
        }
        lines.push(line);
    }
}

/// What a client connecting from loopback to `port` and opening the channel (`O`) receives
/// within two seconds: the adapter's answer and the devices' frames as SLCAN text when it is
/// served, nothing (end of stream) when refused.
fn received_from_loopback(port: u16) -> usize {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    // A refused client may find the stream closed already: its write error is no answer.
    let _ = s.write_all(b"O\r");
    s.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let until = Instant::now() + Duration::from_secs(2);
    let mut got = 0;
    let mut buf = [0u8; 512];
    while Instant::now() < until {
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(_) => break,
        }
    }
    got
}

#[test]
fn an_address_outside_loopback_is_refused_unless_exposed() {
    for cmd in [
        vec![
            "hw",
            "devices",
            "--serve-slcan",
            "0.0.0.0:0",
            "--seconds",
            "1",
        ],
        vec!["hw", "sim", "--serve-slcan", "0.0.0.0:0", "--seconds", "1"],
    ] {
        let out = axel().args(&cmd).output().unwrap();
        assert!(!out.status.success(), "{cmd:?} served on every interface");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("0.0.0.0") && err.contains("--slcan-expose"),
            "{cmd:?}: {err}"
        );
    }
}

#[test]
fn an_exposed_gateway_says_so_and_serves() {
    let d = devices("0.0.0.0:0", &["--slcan-expose"]);
    let warning = d.lines.iter().find(|l| l.starts_with("warning:"));
    assert!(
        warning.is_some_and(|w| w.contains("0.0.0.0") && w.contains("any host")),
        "{:?}",
        d.lines
    );
    assert!(received_from_loopback(d.addr.port()) > 0, "not served");
    let (report, _) = d.finish();
    assert!(report["frames"].as_u64().is_some_and(|n| n > 0), "{report}");
}

#[test]
fn clients_outside_the_allow_list_are_disconnected_and_counted() {
    // 192.0.2.1 is TEST-NET-1 (RFC 5737): the loopback client is not on the list.
    let d = devices("127.0.0.1:0", &["--slcan-allow", "192.0.2.1"]);
    assert!(
        !d.lines.iter().any(|l| l.starts_with("warning:")),
        "{:?}",
        d.lines
    );
    assert_eq!(
        received_from_loopback(d.addr.port()),
        0,
        "a refused client was served"
    );
    let (_, rest) = d.finish();
    assert!(rest.contains("refused 1 client"), "{rest}");

    let d = devices("127.0.0.1:0", &["--slcan-allow", "127.0.0.1"]);
    assert!(
        received_from_loopback(d.addr.port()) > 0,
        "an allowed client was refused"
    );
    let (_, rest) = d.finish();
    assert!(!rest.contains("refused"), "{rest}");
}

#[test]
fn access_options_need_a_gateway_and_a_valid_address() {
    for (args, needle) in [
        (vec!["hw", "sim", "--slcan-expose"], "--serve-slcan"),
        (
            vec!["hw", "sim", "--slcan-allow", "127.0.0.1"],
            "--serve-slcan",
        ),
        (
            vec![
                "hw",
                "devices",
                "--serve-slcan",
                "127.0.0.1:0",
                "--slcan-allow",
                "nine",
            ],
            "nine",
        ),
    ] {
        let out = axel().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn garbage_from_twenty_clients_leaves_the_gateway_serving() {
    let mut sim = axel()
        .args([
            "hw",
            "sim",
            "--seconds",
            "60",
            "--serve-slcan",
            "127.0.0.1:0",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(sim.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    let addr: SocketAddr = line
        .trim()
        .strip_prefix("serving SLCAN on ")
        .unwrap_or_else(|| panic!("the sim said {line:?}"))
        .parse()
        .unwrap();
    // 1000 messages of random bytes (SplitMix64, seed 27) over 20 connections, 50 each:
    // arbitrary bytes, Lawicel-looking lines with bad lengths and digits, lone CRs.
    let mut rng = SplitMix(27);
    let pool = b"tTrRzZOCSsVNF0123456789abcdefXYZ\r\x07\x00\xff";
    let mut sent = 0;
    for _ in 0..20 {
        let mut s = TcpStream::connect(addr).unwrap();
        for _ in 0..50 {
            let len = 1 + rng.below(40);
            let msg: Vec<u8> = (0..len)
                .map(|_| {
                    let r = rng.next_u64();
                    if r.is_multiple_of(2) {
                        pool[(r >> 8) as usize % pool.len()]
                    } else {
                        (r >> 16) as u8
                    }
                })
                .collect();
            // The gateway may close a connection it cannot read: then the next one goes on.
            if s.write_all(&msg).is_err() {
                break;
            }
            sent += 1;
        }
    }
    assert!(sent >= 20, "only {sent} messages went out");
    let out = axel()
        .args(["hw", "sdo", "--bus", &format!("slcan+tcp://{addr}")])
        .args(["--node", "3", "--type", "str", "read", "0x1008"])
        .output()
        .unwrap();
    let _ = sim.kill();
    let _ = sim.wait();
    assert!(
        out.status.success(),
        "the SDO read after the garbage failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!String::from_utf8_lossy(&out.stdout).trim().is_empty());
}
