//! The adapter side of SLCAN, served over TCP: each client that connects to the gateway
//! gets its own endpoint of a [`VirtualBus`] and speaks Lawicel to it, as it would to a
//! USB–CAN adapter. This is how external tools (python-can's `slcan` interface with a
//! `socket://HOST:PORT` channel, our own `slcan+tcp://` bus) join a simulated rover's bus.
//!
//! Each client is served by two threads, both event-driven: one blocks reading the socket,
//! the other blocks in the bus endpoint's receive until a frame is due. [`serve_stream`]
//! serves one client the same way over any byte stream (a serial line, a pseudo-terminal).
//!
//! May touch: std::net, std::io streams and threads, the virtual bus, the SLCAN codec.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use super::CanBus;
use super::frame::BusEvent;
use super::slcan::{Line, LineSplitter, Token, decode, encode};
use super::virtual_bus::{VirtualBus, VirtualEndpoint, VirtualSender};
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

/// How often the client threads look at the stop flag while idle.
const IDLE: Duration = Duration::from_millis(50);

/// Bridges one client with two threads: this one reads the client's lines and puts its
/// frames on the bus (replying as a Lawicel adapter); a forwarder blocks in the endpoint's
/// receive and writes the bus's frames to the client the moment they are due (no polling).
/// Ends when the client disconnects or the gateway stops.
fn serve_client(stream: TcpStream, endpoint: VirtualEndpoint, stop: &Arc<AtomicBool>) {
    let _ = stream.set_nodelay(true);
    let _ = stream.set_read_timeout(Some(IDLE));
    let Ok(write_half) = stream.try_clone() else {
        return;
    };
    bridge(stream, write_half, endpoint, stop);
}

/// Serves one SLCAN client over a byte stream that is not a socket — a serial line, the
/// master side of a pseudo-terminal whose slave a serial client opens — on an endpoint of
/// `bus`, in two threads as the TCP clients are; the returned thread ends when `reader`
/// reports end of file or an error (a pseudo-terminal's master: its slave was closed).
pub fn serve_stream<R, W>(bus: &VirtualBus, reader: R, writer: W) -> JoinHandle<()>
where
    R: Read + Send + 'static,
    W: Write + Send + 'static,
{
    let endpoint = bus.endpoint();
    std::thread::spawn(move || bridge(reader, writer, endpoint, &Arc::new(AtomicBool::new(false))))
}

/// The two threads of one client: see [`serve_client`].
fn bridge<R: Read, W: Write + Send + 'static>(
    reader: R,
    writer: W,
    endpoint: VirtualEndpoint,
    stop: &Arc<AtomicBool>,
) {
    let writer = Arc::new(Mutex::new(writer));
    let open = Arc::new(AtomicBool::new(false));
    let done = Arc::new(AtomicBool::new(false));
    let sender = endpoint.sender();
    let forwarder = {
        let (writer, open, done, stop) = (writer.clone(), open.clone(), done.clone(), stop.clone());
        std::thread::spawn(move || forward(endpoint, &writer, &open, &done, &stop))
    };
    read_lines(reader, &sender, &writer, &open, stop);
    done.store(true, Ordering::Release);
    let _ = forwarder.join();
}

/// Bus → client: every due frame, batched into one write per wake-up.
fn forward<W: Write>(
    mut endpoint: VirtualEndpoint,
    writer: &Mutex<W>,
    open: &AtomicBool,
    done: &AtomicBool,
    stop: &AtomicBool,
) {
    let mut out = String::new();
    while !done.load(Ordering::Acquire) && !stop.load(Ordering::Acquire) {
        let mut next = endpoint.receive_wall(IDLE);
        while let Ok(Some(ev)) = next {
            // Closed, the adapter still drains its controller but forwards nothing.
            if let BusEvent::Frame(f) = ev
                && open.load(Ordering::Acquire)
            {
                out.push_str(&encode(&f));
            }
            next = endpoint.receive(Duration::ZERO);
        }
        if !out.is_empty() {
            let mut w = writer.lock().unwrap_or_else(PoisonError::into_inner);
            if w.write_all(out.as_bytes()).is_err() {
                return;
            }
            out.clear();
        }
    }
}

/// Client → bus: Lawicel lines decoded, frames sent, commands answered.
fn read_lines<R: Read, W: Write>(
    mut stream: R,
    sender: &VirtualSender,
    writer: &Mutex<W>,
    open: &AtomicBool,
    stop: &AtomicBool,
) {
    let mut lines = LineSplitter::default();
    let mut buf = [0u8; 4096];
    while !stop.load(Ordering::Acquire) {
        match stream.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => lines.push(&buf[..n]),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => continue,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(_) => return,
        }
        let mut out = String::new();
        while let Some(token) = lines.next_token() {
            let Token::Line(line) = token else { continue };
            match decode(&line) {
                Ok(Line::Frame(f)) if open.load(Ordering::Acquire) => {
                    if sender.send(&f).is_ok() {
                        out.push_str(if f.is_extended() { "Z\r" } else { "z\r" });
                    } else {
                        out.push('\x07');
                    }
                }
                Ok(Line::Command(c)) => {
                    match c.chars().next() {
                        Some('O') => open.store(true, Ordering::Release),
                        Some('C') => open.store(false, Ordering::Release),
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
        if !out.is_empty() {
            let mut w = writer.lock().unwrap_or_else(PoisonError::into_inner);
            if w.write_all(out.as_bytes()).is_err() {
                return;
            }
        }
    }
}
