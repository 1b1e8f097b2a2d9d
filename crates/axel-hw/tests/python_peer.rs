//! Third-party peer: python-canopen's LocalNode on python-can's slcan interface over TCP
//! (through our SLCAN gateway onto a virtual bus) answers our SDO client (expedited,
//! segmented, aborts), takes the PDO mapping our master writes, follows our NMT and
//! receives our RPDO. The Rust side talks SLCAN too (our `SlcanBus` over TCP).
//!
//! Python is the project venv's (`<workspace>/.venv`, or `AXEL_PYTHON`). Without python,
//! canopen or python-can the test skips with a message, except under `CI=true`, where a
//! missing peer fails.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use axel_hw::HwError;
use axel_hw::bus::slcan::SlcanBus;
use axel_hw::bus::slcan_gateway::SlcanGateway;
use axel_hw::bus::virtual_bus::VirtualBus;
use axel_hw::bus::{BusEvent, CanFrame};
use axel_hw::canopen::NmtCommand;
use axel_hw::canopen::pdo::{Direction, PdoMapping};
use axel_hw::canopen::sdo::{self, RealTime, Transport};
use axel_hw::canopen::sdo_abort::AbortCode;

const NODE: u8 = 0x30;

fn python() -> Option<PathBuf> {
    let p = std::env::var_os("AXEL_PYTHON").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python"),
        PathBuf::from,
    );
    let ok = Command::new(&p)
        .args(["-c", "import canopen, can, serial"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some(p);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true: the python-canopen peer is missing ({}: install crates/axel-py/requirements-test.txt)",
        p.display()
    );
    eprintln!(
        "skipping: no python with canopen and python-can at {} (set AXEL_PYTHON)",
        p.display()
    );
    None
}

/// Waits for a heartbeat of NODE with state byte `state`.
fn await_heartbeat(t: &mut RealTime<SlcanBus>, state: u8) -> bool {
    let end = Instant::now() + Duration::from_secs(3);
    while Instant::now() < end {
        if let Ok(Some(BusEvent::Frame(f))) = t.receive(Duration::from_millis(50))
            && f.id() == 0x700 + u32::from(NODE)
            && f.data() == [state]
        {
            return true;
        }
    }
    false
}

#[test]
fn python_canopen_local_node_answers_our_master() {
    let Some(py) = python() else { return };
    let bus = VirtualBus::new();
    let gateway = SlcanGateway::serve(&bus, "127.0.0.1:0").unwrap();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/peers/localnode_peer.py");
    let mut child = Command::new(py)
        .arg(&script)
        .arg(gateway.addr().port().to_string())
        .arg(NODE.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert_eq!(line.trim(), "ready", "peer did not start");

    let mut t =
        RealTime::new(SlcanBus::connect_tcp(&gateway.addr().to_string(), 1_000_000).unwrap());
    // Segmented upload (19 bytes) and expedited upload. The first request may race the
    // peer's receive thread starting: allow it a few SDO timeouts.
    let mut name = sdo::read(&mut t, NODE, 0x1008, 0);
    for _ in 0..5 {
        if !matches!(name, Err(HwError::Timeout { .. })) {
            break;
        }
        name = sdo::read(&mut t, NODE, 0x1008, 0);
    }
    assert_eq!(name.unwrap(), b"python canopen peer");
    assert_eq!(
        sdo::read(&mut t, NODE, 0x1000, 0).unwrap(),
        0u32.to_le_bytes()
    );
    // Aborts from the peer, decoded.
    match sdo::read(&mut t, NODE, 0x3000, 0) {
        Err(HwError::SdoAbort { code, .. }) => assert_eq!(code, AbortCode::NO_OBJECT),
        other => panic!("{other:?}"),
    }
    match sdo::write(&mut t, NODE, 0x2001, 0, &[1, 2, 3, 4]) {
        Err(HwError::SdoAbort { code, .. }) => assert_eq!(code, AbortCode::READ_ONLY),
        other => panic!("{other:?}"),
    }
    // Expedited and segmented downloads, read back.
    sdo::write(&mut t, NODE, 0x2000, 0, &0x1234_5678u32.to_le_bytes()).unwrap();
    assert_eq!(
        sdo::read(&mut t, NODE, 0x2000, 0).unwrap(),
        0x1234_5678u32.to_le_bytes()
    );
    let blob: Vec<u8> = (0..40).collect();
    sdo::write(&mut t, NODE, 0x2003, 0, &blob).unwrap();
    assert_eq!(sdo::read(&mut t, NODE, 0x2003, 0).unwrap(), blob);

    // Heartbeat producer started by our write of 0x1017; pre-operational first.
    sdo::write(&mut t, NODE, 0x1017, 0, &20u16.to_le_bytes()).unwrap();
    assert!(
        await_heartbeat(&mut t, 0x7F),
        "no pre-operational heartbeat"
    );
    // PDO mapping by SDO, the CiA 301 sequence our master uses for drives.
    let rpdo = PdoMapping {
        direction: Direction::Receive,
        number: 0,
        transmission: 255,
        entries: vec![(0x2000, 0, 32)],
    };
    rpdo.configure(&mut t, NODE).unwrap();
    assert_eq!(
        sdo::read(&mut t, NODE, 0x1600, 1).unwrap(),
        0x2000_0020u32.to_le_bytes()
    );
    // NMT start: the peer goes operational and takes over the mapping.
    t.send(&NmtCommand::Start.frame(NODE)).unwrap();
    assert!(await_heartbeat(&mut t, 0x05), "no operational heartbeat");
    let end = Instant::now() + Duration::from_secs(3);
    while sdo::read(&mut t, NODE, 0x2002, 0).unwrap() != [1] {
        assert!(Instant::now() < end, "peer never subscribed its RPDO");
        std::thread::sleep(Duration::from_millis(20));
    }
    // Our RPDO reaches it: the peer copies the value into 0x2001.
    let value = 0xCAFE_BABEu32;
    t.send(&CanFrame::new(0x200 + u32::from(NODE), &value.to_le_bytes()).unwrap())
        .unwrap();
    let end = Instant::now() + Duration::from_secs(3);
    while sdo::read(&mut t, NODE, 0x2001, 0).unwrap() != value.to_le_bytes() {
        assert!(Instant::now() < end, "RPDO value never arrived");
        std::thread::sleep(Duration::from_millis(20));
    }
    // NMT stop: heartbeat says stopped.
    t.send(&NmtCommand::Stop.frame(NODE)).unwrap();
    assert!(await_heartbeat(&mut t, 0x04), "no stopped heartbeat");
    let _ = child.kill();
    let _ = child.wait();
}
