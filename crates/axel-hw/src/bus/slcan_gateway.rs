//! The adapter side of SLCAN, served over TCP: each client that connects to the gateway
//! gets its own endpoint of a [`VirtualBus`] and speaks Lawicel to it, as it would to a
//! USB–CAN adapter. This is how external tools (python-can's `slcan` interface with a
//! `socket://HOST:PORT` channel, our own `slcan+tcp://` bus) join a simulated rover's bus.
//!
//! Each client is served by two threads, both event-driven: one blocks reading the socket,
//! the other blocks in the bus endpoint's receive until a frame is due. [`serve_stream`]
//! serves one client the same way over any byte stream (a serial line, a pseudo-terminal).
//!
//! Anyone who reaches the port can put frames on the bus, that is drive the motors, so the
//! gateway listens on loopback only unless [`GatewayAccess::expose`] says otherwise, and
//! then reports its exposure ([`SlcanGateway::exposure`]) for the program to print; a list
//! of client addresses ([`GatewayAccess::allow`]) refuses every other client as it connects.
//!
//! May touch: std::net, std::io streams and threads, the virtual bus, the SLCAN codec.

use std::io::{ErrorKind, Read, Write};
use std::net::{IpAddr, Ipv4Addr, Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use super::CanBus;
use super::frame::BusEvent;
use super::slcan::{Line, LineSplitter, Token, decode, encode};
use super::virtual_bus::{VirtualBus, VirtualEndpoint, VirtualSender};
use crate::error::{HwError, Result};

/// Who may reach a gateway.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct GatewayAccess {
    /// Listen on an address other than loopback (reachable from the network). Without it,
    /// a bind address that is not loopback is refused.
    pub expose: bool,
    /// The client addresses served; every other client is disconnected as it connects.
    /// Empty: loopback clients only, or any client when `expose` is set.
    pub allow: Vec<IpAddr>,
}

impl GatewayAccess {
    /// Whether a client connecting from `peer` is served.
    pub fn admits(&self, peer: IpAddr) -> bool {
        let peer = canonical(peer);
        if self.allow.is_empty() {
            self.expose || peer.is_loopback()
        } else {
            self.allow.iter().any(|a| canonical(*a) == peer)
        }
    }
}

/// An IPv4 address mapped into IPv6 (a dual-stack socket's view of an IPv4 client) as IPv4.
fn canonical(ip: IpAddr) -> IpAddr {
    match ip {
        IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(ip, IpAddr::V4),
        IpAddr::V4(_) => ip,
    }
}

/// The socket addresses of a gateway's `bind`: `HOST:PORT`, or a bare `PORT` on
/// 127.0.0.1.
pub fn bind_addresses(bind: &str) -> Result<Vec<SocketAddr>> {
    let bad = |reason: String| HwError::BadAddress {
        address: bind.to_owned(),
        reason,
    };
    if let Ok(port) = bind.trim().parse::<u16>() {
        return Ok(vec![SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port)]);
    }
    let addrs: Vec<SocketAddr> = bind
        .to_socket_addrs()
        .map_err(|e| bad(format!("not HOST:PORT or PORT ({e})")))?
        .collect();
    if addrs.is_empty() {
        return Err(bad("resolves to no address".into()));
    }
    Ok(addrs)
}

/// A running gateway; dropping it stops accepting and ends the client threads.
#[derive(Debug)]
pub struct SlcanGateway {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    refused: Arc<AtomicUsize>,
    access: GatewayAccess,
    accept: Option<JoinHandle<()>>,
}

impl SlcanGateway {
    /// Listens on `bind` (a loopback address such as `127.0.0.1:0`, or a bare port) for
    /// SLCAN clients of `bus`, serving loopback clients only.
    pub fn serve(bus: &VirtualBus, bind: &str) -> Result<Self> {
        Self::serve_with(bus, bind, &GatewayAccess::default())
    }

    /// Listens on `bind` for SLCAN clients of `bus` under `access`: a bind address that is
    /// not loopback is refused unless `access.expose` is set.
    pub fn serve_with(bus: &VirtualBus, bind: &str, access: &GatewayAccess) -> Result<Self> {
        let addrs = bind_addresses(bind)?;
        if !access.expose
            && let Some(open) = addrs.iter().find(|a| !a.ip().is_loopback())
        {
            return Err(HwError::BadAddress {
                address: bind.to_owned(),
                reason: format!(
                    "{} is not a loopback address: whoever reaches the gateway can put frames \
                     on the bus and drive the motors; listen on 127.0.0.1 or [::1], or expose \
                     it explicitly (--slcan-expose, with --slcan-allow ADDR for the clients)",
                    open.ip()
                ),
            });
        }
        let listener = TcpListener::bind(addrs.as_slice())
            .map_err(|e| HwError::io(format!("binding {bind}"), e))?;
        let addr = listener
            .local_addr()
            .map_err(|e| HwError::io("reading the gateway's address", e))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| HwError::io("making the gateway non-blocking", e))?;
        let stop = Arc::new(AtomicBool::new(false));
        let refused = Arc::new(AtomicUsize::new(0));
        let (bus, stop2, refused2, admit) =
            (bus.clone(), stop.clone(), refused.clone(), access.clone());
        let accept = std::thread::spawn(move || {
            while !stop2.load(Ordering::Acquire) {
                match listener.accept() {
                    Ok((stream, peer)) if !admit.admits(peer.ip()) => {
                        refused2.fetch_add(1, Ordering::AcqRel);
                        let _ = stream.shutdown(Shutdown::Both);
                    }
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
            refused,
            access: access.clone(),
            accept: Some(accept),
        })
    }

    /// The address clients connect to.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// How many clients were disconnected as they connected, not being admitted.
    pub fn refused(&self) -> usize {
        self.refused.load(Ordering::Acquire)
    }

    /// A warning naming the gateway's exposure when it listens on an address other than
    /// loopback, for the program to print; `None` on loopback.
    pub fn exposure(&self) -> Option<String> {
        if self.addr.ip().is_loopback() {
            return None;
        }
        let who = if self.access.allow.is_empty() {
            "any host that can reach it".to_owned()
        } else {
            let list: Vec<String> = self.access.allow.iter().map(ToString::to_string).collect();
            format!("the clients {}", list.join(", "))
        };
        Some(format!(
            "the SLCAN gateway listens on {}, outside loopback: {who} can put frames on the \
             bus and drive the motors",
            self.addr
        ))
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::BufRead;

    /// Asks the gateway at `addr` for its version; `None` when it hung up without a reply.
    fn version_reply(addr: SocketAddr) -> Option<String> {
        let stream = TcpStream::connect(addr).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        (&stream).write_all(b"V\r").unwrap();
        let mut reply = Vec::new();
        let n = std::io::BufReader::new(&stream)
            .read_until(b'\r', &mut reply)
            .unwrap_or(0);
        (n > 0).then(|| String::from_utf8_lossy(&reply).into_owned())
    }

    #[test]
    fn a_bind_off_loopback_is_refused_unless_exposed() {
        let bus = VirtualBus::new();
        let e = SlcanGateway::serve(&bus, "0.0.0.0:0")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("0.0.0.0:0") && e.contains("not a loopback"),
            "{e}"
        );
        let exposed = GatewayAccess {
            expose: true,
            allow: vec![],
        };
        let g = SlcanGateway::serve_with(&bus, "0.0.0.0:0", &exposed).unwrap();
        let warning = g.exposure().expect("an exposed gateway names its exposure");
        assert!(warning.contains(&g.addr().to_string()), "{warning}");
        assert!(warning.contains("any host"), "{warning}");
        let local = SlcanGateway::serve(&bus, "127.0.0.1:0").unwrap();
        assert_eq!(local.exposure(), None);
    }

    #[test]
    fn a_bare_port_listens_on_loopback() {
        assert_eq!(
            bind_addresses("7011").unwrap(),
            vec!["127.0.0.1:7011".parse().unwrap()]
        );
        let e = bind_addresses("no-such-host.invalid:x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no-such-host.invalid:x"), "{e}");
    }

    #[test]
    fn clients_outside_the_allow_list_are_disconnected() {
        let bus = VirtualBus::new();
        let only_other = GatewayAccess {
            expose: false,
            allow: vec!["127.0.0.2".parse().unwrap()],
        };
        let g = SlcanGateway::serve_with(&bus, "127.0.0.1:0", &only_other).unwrap();
        assert_eq!(version_reply(g.addr()), None);
        assert_eq!(g.refused(), 1);
        let only_us = GatewayAccess {
            expose: false,
            allow: vec!["127.0.0.1".parse().unwrap()],
        };
        let g = SlcanGateway::serve_with(&bus, "127.0.0.1:0", &only_us).unwrap();
        assert_eq!(version_reply(g.addr()).as_deref(), Some("V0101\r"));
        assert_eq!(g.refused(), 0);
    }

    #[test]
    fn admission_without_a_list_follows_the_exposure() {
        let loopback_only = GatewayAccess::default();
        assert!(loopback_only.admits("127.0.0.1".parse().unwrap()));
        assert!(loopback_only.admits("::ffff:127.0.0.1".parse().unwrap()));
        assert!(!loopback_only.admits("192.0.2.7".parse().unwrap()));
        let exposed = GatewayAccess {
            expose: true,
            allow: vec![],
        };
        assert!(exposed.admits("192.0.2.7".parse().unwrap()));
        let listed = GatewayAccess {
            expose: true,
            allow: vec!["192.0.2.7".parse().unwrap()],
        };
        assert!(listed.admits("::ffff:192.0.2.7".parse().unwrap()));
        assert!(!listed.admits("192.0.2.8".parse().unwrap()));
    }
}
