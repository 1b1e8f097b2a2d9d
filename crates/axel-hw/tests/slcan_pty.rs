//! SLCAN over a real serial device: a pseudo-terminal pair (`openpty`), our SLCAN gateway on
//! its master side (as the firmware of a USB–CAN adapter would be) and our serial SLCAN
//! client (`slcan:/dev/pts/N`, the `serialport` path) on its slave side. The kernel's tty
//! layer sits between them, so the termios settings the serial path applies matter: a
//! cooked tty would turn the protocol's CR into NL (ICRNL), hold input until a newline
//! (ICANON) and echo the gateway's own lines back to it (ECHO). The test checks the
//! settings on the device and frames both ways through it.
#![cfg(target_os = "linux")]
#![allow(
    unsafe_code,
    reason = "openpty, tcgetattr and the TCGETS2 ioctl are C calls (libc), each with its SAFETY note"
)]

use std::fs::File;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::time::{Duration, Instant};

use axel_hw::bus::CanBus;
use axel_hw::bus::frame::{BusEvent, CanFrame};
use axel_hw::bus::slcan::SlcanBus;
use axel_hw::bus::slcan_gateway::serve_stream;
use axel_hw::bus::virtual_bus::VirtualBus;

/// A pseudo-terminal pair: (master, slave, the slave's path).
fn openpty() -> (OwnedFd, OwnedFd, String) {
    let (mut master, mut slave) = (-1, -1);
    let mut name = [0 as libc::c_char; 128];
    // SAFETY: openpty writes two fds and a NUL-terminated name into buffers we own (128
    // bytes is more than the kernel's /dev/pts/N); the termios and winsize are null.
    let rc = unsafe {
        libc::openpty(
            &raw mut master,
            &raw mut slave,
            name.as_mut_ptr(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: the name is NUL-terminated by openpty; the fds are fresh and ours.
    let path = unsafe { std::ffi::CStr::from_ptr(name.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    unsafe {
        (
            OwnedFd::from_raw_fd(master),
            OwnedFd::from_raw_fd(slave),
            path,
        )
    }
}

/// The termios of the tty behind `fd`.
fn termios(fd: &OwnedFd) -> libc::termios {
    // SAFETY: termios is plain data; tcgetattr fills it for a valid fd.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::tcgetattr(fd.as_raw_fd(), &raw mut t) };
    assert_eq!(rc, 0, "tcgetattr: {}", std::io::Error::last_os_error());
    t
}

/// The first frame `bus` receives within `timeout`.
fn next_frame(bus: &mut dyn CanBus, timeout: Duration) -> Option<CanFrame> {
    let deadline = Instant::now() + timeout;
    while Instant::now() < deadline {
        if let Ok(Some(BusEvent::Frame(f))) = bus.receive(Duration::from_millis(20)) {
            return Some(f);
        }
    }
    None
}

#[test]
fn slcan_runs_over_a_pseudo_terminal_with_the_serial_paths_termios() {
    let (master, slave, path) = openpty();
    // A fresh pty is cooked: the settings below are the serial path's doing, not a default.
    let before = termios(&slave);
    assert_ne!(before.c_lflag & libc::ICANON, 0);
    assert_ne!(before.c_lflag & libc::ECHO, 0);

    let bus = VirtualBus::new();
    let mut peer = bus.endpoint();
    let reader = File::from(master);
    let writer = reader.try_clone().unwrap();
    let gateway = serve_stream(&bus, reader, writer);

    let mut client = SlcanBus::open_serial(&path, 500_000).unwrap();
    // Raw mode on the device: no canonical input, no echo, no CR→NL, no output processing,
    // 8 data bits.
    let t = termios(&slave);
    assert_eq!(
        t.c_lflag & (libc::ICANON | libc::ECHO | libc::ISIG),
        0,
        "lflag {:o}",
        t.c_lflag
    );
    assert_eq!(
        t.c_iflag & (libc::ICRNL | libc::INLCR | libc::IGNCR | libc::IXON),
        0,
        "iflag {:o}",
        t.c_iflag
    );
    assert_eq!(t.c_oflag & libc::OPOST, 0, "oflag {:o}", t.c_oflag);
    assert_eq!(t.c_cflag & libc::CSIZE, libc::CS8, "cflag {:o}", t.c_cflag);
    // The line speed: serialport sets it by termios2 (BOTHER, any rate), so ask the kernel
    // with TCGETS2 (glibc's tcgetattr only knows the Bnnn codes).
    // SAFETY: termios2 is plain data; the ioctl fills it for a valid tty fd.
    let mut t2: libc::termios2 = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::ioctl(slave.as_raw_fd(), libc::TCGETS2, &raw mut t2) };
    assert_eq!(rc, 0, "TCGETS2: {}", std::io::Error::last_os_error());
    assert_eq!((t2.c_ispeed, t2.c_ospeed), (115_200, 115_200));

    // Client → bus: a standard and an extended frame, byte for byte.
    let a = CanFrame::new(0x123, &[0xDE, 0xAD, 0x0D, 0x0A]).unwrap();
    let b = CanFrame::new_extended(0x18DA_F110, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap();
    client.send(&a).unwrap();
    client.send(&b).unwrap();
    assert_eq!(next_frame(&mut peer, Duration::from_secs(2)), Some(a));
    assert_eq!(next_frame(&mut peer, Duration::from_secs(2)), Some(b));
    // Bus → client.
    let c = CanFrame::new(0x7FF, &[0x0D; 8]).unwrap();
    peer.send(&c).unwrap();
    assert_eq!(next_frame(&mut client, Duration::from_secs(2)), Some(c));
    // Nothing came back that the client sent (no echo): the bus saw each frame once.
    assert_eq!(next_frame(&mut peer, Duration::from_millis(200)), None);

    // Closing both slave fds ends the gateway (the master reads EIO).
    drop(client);
    drop(slave);
    let deadline = Instant::now() + Duration::from_secs(2);
    while !gateway.is_finished() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        gateway.is_finished(),
        "the gateway did not end with its device"
    );
}
