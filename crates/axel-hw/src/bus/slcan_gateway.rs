//! The adapter side of SLCAN, served over TCP: each client that connects to the gateway
//! gets its own endpoint of a [`VirtualBus`] and speaks Lawicel to it, as it would to a
//! USB–CAN adapter. This is how external tools (python-can's `slcan` interface with a
//! `socket://HOST:PORT` channel, our own `slcan+tcp://` bus) join a simulated rover's bus.
//!
//! May touch: std::net and threads, the virtual bus, the SLCAN codec.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use super::CanBus;
use super::frame::BusEvent;
use super::slcan::{Line, LineSplitter, Token, decode, encode};
use super::virtual_bus::{VirtualBus, VirtualEndpoint};
use crate::error::{HwError, Result};

/// A running gateway; dropping it stops accepting and ends the client threads.
#[derive(Debug)]
pub struct SlcanGateway {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    accept: Option<JoinHandle<()>>,
}

impl SlcanGateway {
    /// Listens on `bind` (e.g. `127.0.0.1:0`) for SLCAN clients of `bus`.
    pub fn serve(bus: &VirtualBus, bind: &str) -> Result<Self> {
        let listener =
            TcpListener::bind(bind).map_err(|e| HwError::io(format!("binding {bind}"), e))?;
        let addr = listener
            .local_addr()
            .map_err(|e| HwError::io("reading the gateway's address", e))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| HwError::io("making the gateway non-blocking", e))?;
        let stop = Arc::new(AtomicBool::new(false));
        let (bus, stop2) = (bus.clone(), stop.clone());
        let accept = std::thread::spawn(move || {
            while !stop2.load(Ordering::Acquire) {
                match listener.accept() {
                    Ok((stream, _)) => {
                        let endpoint = bus.endpoint();
                        let stop3 = stop2.clone();
                        std::thread::spawn(move || serve_client(stream, endpoint, &stop3));
                    }
                    Err(e) if e.kind() == ErrorKind::WouldBlock => {
                        std::thread::sleep(Duration::from_millis(2));
                    }
                    Err(_) => break,
                }
            }
        });
        Ok(Self {
            addr,
            stop,
            accept: Some(accept),
        })
    }

    /// The address clients connect to.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }
}

impl Drop for SlcanGateway {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(h) = self.accept.take() {
            let _ = h.join();
        }
    }
}

/// Bridges one client: its lines to the bus (replying as a Lawicel adapter), the bus's
/// frames to it. Ends when the client disconnects or the gateway stops.
fn serve_client(mut stream: TcpStream, mut endpoint: VirtualEndpoint, stop: &AtomicBool) {
    let _ = stream.set_nodelay(true);
    let _ = stream.set_read_timeout(Some(Duration::from_micros(200)));
    let mut lines = LineSplitter::default();
    let mut open = false;
    let mut buf = [0u8; 1024];
    while !stop.load(Ordering::Acquire) {
        match stream.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => lines.push(&buf[..n]),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => return,
        }
        let mut out = String::new();
        while let Some(token) = lines.next_token() {
            let Token::Line(line) = token else { continue };
            match decode(&line) {
                Ok(Line::Frame(f)) if open => {
                    if endpoint.send(&f).is_ok() {
                        out.push_str(if f.is_extended() { "Z\r" } else { "z\r" });
                    } else {
                        out.push('\x07');
                    }
                }
                Ok(Line::Command(c)) => {
                    match c.chars().next() {
                        Some('O') => open = true,
                        Some('C') => open = false,
                        _ => {}
                    }
                    out.push('\r');
                }
                Ok(Line::Reply(r)) if r == "V" => out.push_str("V0101\r"),
                Ok(Line::Reply(r)) if r == "N" => out.push_str("NAXEL\r"),
                Ok(Line::Reply(r)) if r == "F" => out.push_str("F00\r"),
                Ok(Line::Reply(r)) if r.is_empty() => {}
                Ok(_) | Err(_) => out.push('\x07'),
            }
        }
        // Closed, the adapter still drains its controller but forwards nothing.
        loop {
            match endpoint.receive(Duration::ZERO) {
                Ok(Some(BusEvent::Frame(f))) if open => out.push_str(&encode(&f)),
                Ok(Some(_)) => {}
                Ok(None) | Err(_) => break,
            }
        }
        if !out.is_empty() && stream.write_all(out.as_bytes()).is_err() {
            return;
        }
    }
}
