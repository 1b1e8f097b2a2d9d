//! SLCAN, the Lawicel text protocol of common USB–CAN adapters (CANable, CANtact, USBtin,
//! Lawicel CANUSB): the line codec (classic `t`/`T`/`r`/`R`, the CAN FD extension `d`/`D`
//! without and `b`/`B` with bit-rate switch) and [`SlcanBus`], a [`CanBus`] over a serial
//! port or a TCP socket.
//!
//! SLCAN carries no bus error frames; an adapter's BEL (0x07) reply to a refused command is
//! reported as [`BusError::Protocol`].
//!
//! May touch: std::net and a reader thread per TCP connection, the serialport crate.

use std::io::{ErrorKind, Read, Write};
use std::net::{Shutdown, TcpStream};
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::CanBus;
use super::frame::{BusError, BusEvent, CanFrame, FD_LENGTHS, Filter, passes};
use crate::error::{HwError, Result};

/// Encodes a frame as one SLCAN line, carriage return included.
pub fn encode(frame: &CanFrame) -> String {
    use std::fmt::Write as _;
    let kind = match (
        frame.is_fd(),
        frame.is_brs(),
        frame.is_remote(),
        frame.is_extended(),
    ) {
        (true, true, _, false) => 'b',
        (true, true, _, true) => 'B',
        (true, false, _, false) => 'd',
        (true, false, _, true) => 'D',
        (false, _, true, false) => 'r',
        (false, _, true, true) => 'R',
        (false, _, false, false) => 't',
        (false, _, false, true) => 'T',
    };
    let mut s = String::with_capacity(2 + 8 + 1 + 2 * frame.len() + 1);
    s.push(kind);
    if frame.is_extended() {
        let _ = write!(s, "{:08X}", frame.id());
    } else {
        let _ = write!(s, "{:03X}", frame.id());
    }
    let dlc = if frame.is_fd() {
        FD_LENGTHS
            .iter()
            .position(|&l| l == frame.len())
            .unwrap_or(0)
    } else {
        frame.len()
    };
    let _ = write!(s, "{dlc:X}");
    for b in frame.data() {
        let _ = write!(s, "{b:02X}");
    }
    s.push('\r');
    s
}

/// What one received SLCAN line means.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Line {
    /// A frame.
    Frame(CanFrame),
    /// An adapter's acknowledgement (`\r`, `z`, `Z`) or a reply to a command (`V…`, `N…`, `F…`).
    Reply(String),
    /// A host command (`O`, `C`, `S6`, …) — what an adapter receives.
    Command(String),
}

fn hex(line: &str, s: &str) -> Result<u32> {
    u32::from_str_radix(s, 16).map_err(|_| HwError::Slcan {
        line: line.to_owned(),
        reason: "not hexadecimal",
    })
}

/// Decodes one line (without its carriage return).
pub fn decode(line: &str) -> Result<Line> {
    let bad = |reason| HwError::Slcan {
        line: line.to_owned(),
        reason,
    };
    let Some(kind) = line.chars().next() else {
        return Ok(Line::Reply(String::new()));
    };
    let (extended, remote, fd, brs) = match kind {
        't' => (false, false, false, false),
        'T' => (true, false, false, false),
        'r' => (false, true, false, false),
        'R' => (true, true, false, false),
        'd' => (false, false, true, false),
        'D' => (true, false, true, false),
        'b' => (false, false, true, true),
        'B' => (true, false, true, true),
        'z' | 'Z' | 'V' | 'v' | 'N' | 'F' => return Ok(Line::Reply(line.to_owned())),
        _ => return Ok(Line::Command(line.to_owned())),
    };
    if !line.is_ascii() {
        return Err(bad("not ASCII"));
    }
    let id_len = if extended { 8 } else { 3 };
    if line.len() < 1 + id_len + 1 {
        return Err(bad("too short for identifier and length"));
    }
    let id = hex(line, &line[1..=id_len])?;
    let dlc = hex(line, &line[1 + id_len..2 + id_len])? as usize;
    let len = if fd {
        FD_LENGTHS[dlc]
    } else if dlc <= 8 {
        dlc
    } else {
        return Err(bad("classic length digit above 8"));
    };
    let payload = &line[2 + id_len..];
    if remote {
        if !payload.is_empty() {
            return Err(bad("data after a remote frame"));
        }
        return CanFrame::new_remote(id, extended, len).map(Line::Frame);
    }
    if payload.len() != 2 * len {
        return Err(bad("payload length does not match the length digit"));
    }
    let mut data = [0u8; 64];
    for (i, b) in data.iter_mut().take(len).enumerate() {
        *b = hex(line, &payload[2 * i..2 * i + 2])? as u8;
    }
    let data = &data[..len];
    let frame = match (fd, extended) {
        (true, _) => CanFrame::new_fd(id, extended, data, brs)?,
        (false, true) => CanFrame::new_extended(id, data)?,
        (false, false) => CanFrame::new(id, data)?,
    };
    Ok(Line::Frame(frame))
}

/// The Lawicel `S` digit of a nominal bit rate.
pub fn bitrate_command(bitrate: u32) -> Result<&'static str> {
    Ok(match bitrate {
        10_000 => "S0",
        20_000 => "S1",
        50_000 => "S2",
        100_000 => "S3",
        125_000 => "S4",
        250_000 => "S5",
        500_000 => "S6",
        800_000 => "S7",
        1_000_000 => "S8",
        _ => {
            return Err(HwError::InvalidParameter {
                name: "bitrate",
                value: bitrate.to_string(),
                reason: "SLCAN knows 10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k and 1M",
            });
        }
    })
}

/// A byte stream an SLCAN adapter sits behind.
pub trait SlcanPort: Read + Write + Send {
    /// Sets how long a read may block.
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()>;
}

/// An SLCAN adapter behind a TCP socket. A socket's own read timeout (`SO_RCVTIMEO`) counts
/// in kernel ticks: a 1 µs timeout waits 4–8 ms on a 250 Hz kernel when nothing comes, which
/// would make every poll of a control cycle late by that much. So a thread blocks in the
/// socket's read and hands what arrives over a channel, whose timed wait is precise.
#[derive(Debug)]
pub struct TcpPort {
    stream: TcpStream,
    incoming: Receiver<std::io::Result<Vec<u8>>>,
    pending: Vec<u8>,
    timeout: Duration,
    reader: Option<JoinHandle<()>>,
}

impl TcpPort {
    /// Wraps a connected stream and starts its reader thread.
    pub fn new(stream: TcpStream) -> std::io::Result<Self> {
        let mut read_half = stream.try_clone()?;
        let (tx, incoming) = std::sync::mpsc::channel();
        let reader = std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            loop {
                let r = read_half.read(&mut buf);
                if matches!(&r, Err(e) if e.kind() == ErrorKind::Interrupted) {
                    continue;
                }
                let end = !matches!(r, Ok(n) if n > 0);
                if tx.send(r.map(|n| buf[..n].to_vec())).is_err() || end {
                    return;
                }
            }
        });
        Ok(Self {
            stream,
            incoming,
            pending: Vec::new(),
            timeout: Duration::ZERO,
            reader: Some(reader),
        })
    }
}

impl Read for TcpPort {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            let next = if self.timeout.is_zero() {
                self.incoming.try_recv().map_err(|e| match e {
                    TryRecvError::Empty => RecvTimeoutError::Timeout,
                    TryRecvError::Disconnected => RecvTimeoutError::Disconnected,
                })
            } else {
                self.incoming.recv_timeout(self.timeout)
            };
            match next {
                Ok(bytes) => self.pending = bytes?,
                Err(RecvTimeoutError::Timeout) => return Err(ErrorKind::TimedOut.into()),
                // The reader ended after passing on the end of the stream or its error.
                Err(RecvTimeoutError::Disconnected) => return Ok(0),
            }
        }
        let n = self.pending.len().min(buf.len());
        buf[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

impl Write for TcpPort {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.stream.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.stream.flush()
    }
}

impl SlcanPort for TcpPort {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.timeout = timeout;
        Ok(())
    }
}

impl Drop for TcpPort {
    fn drop(&mut self) {
        // Ends the reader's blocking read.
        let _ = self.stream.shutdown(Shutdown::Both);
        if let Some(h) = self.reader.take() {
            let _ = h.join();
        }
    }
}

impl SlcanPort for Box<dyn serialport::SerialPort> {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.set_timeout(timeout.max(Duration::from_micros(1)))
            .map_err(std::io::Error::other)
    }
}

/// Splits a byte stream into SLCAN lines (ended by CR, or a BEL error reply).
#[derive(Debug, Default)]
pub struct LineSplitter {
    buf: Vec<u8>,
}

/// One token of the stream: a line or the BEL error reply.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Token {
    /// Text up to a carriage return.
    Line(String),
    /// BEL: the other side refused a command.
    Bell,
}

impl LineSplitter {
    /// Adds received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// The next complete token, if any.
    pub fn next_token(&mut self) -> Option<Token> {
        let end = self.buf.iter().position(|&b| b == b'\r' || b == 0x07)?;
        let bell = self.buf[end] == 0x07;
        let text: Vec<u8> = self.buf.drain(..=end).collect();
        if bell {
            return Some(Token::Bell);
        }
        let s = String::from_utf8_lossy(&text[..text.len() - 1]);
        Some(Token::Line(s.trim_start_matches('\n').to_owned()))
    }
}

/// A [`CanBus`] over an SLCAN adapter.
pub struct SlcanBus {
    port: Box<dyn SlcanPort>,
    name: String,
    lines: LineSplitter,
    filters: Vec<Filter>,
}

impl std::fmt::Debug for SlcanBus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SlcanBus")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl SlcanBus {
    /// Opens the channel on `port` at `bitrate`: close (`C`), set the bit rate (`Sn`), open (`O`).
    pub fn open(port: Box<dyn SlcanPort>, name: String, bitrate: u32) -> Result<Self> {
        let mut bus = Self {
            port,
            name,
            lines: LineSplitter::default(),
            filters: Vec::new(),
        };
        let cmd = format!("C\r{}\rO\r", bitrate_command(bitrate)?);
        bus.write_all(cmd.as_bytes())?;
        Ok(bus)
    }

    /// Connects to an SLCAN adapter served over TCP (`slcan+tcp://HOST:PORT`).
    pub fn connect_tcp(host_port: &str, bitrate: u32) -> Result<Self> {
        let stream = TcpStream::connect(host_port)
            .map_err(|e| HwError::io(format!("connecting to SLCAN server {host_port}"), e))?;
        stream
            .set_nodelay(true)
            .map_err(|e| HwError::io("setting TCP_NODELAY", e))?;
        let port = TcpPort::new(stream)
            .map_err(|e| HwError::io(format!("starting the reader of {host_port}"), e))?;
        Self::open(Box::new(port), format!("slcan+tcp://{host_port}"), bitrate)
    }

    /// Opens an SLCAN adapter on a serial device (`slcan:/dev/ttyACM0`); the serial baud rate
    /// matters only for UART adapters (USB CDC ignores it).
    pub fn open_serial(path: &str, bitrate: u32) -> Result<Self> {
        let port = serialport::new(path, 115_200)
            .timeout(Duration::from_millis(10))
            .open()
            .map_err(|e| {
                HwError::io(
                    format!("opening serial port {path}"),
                    std::io::Error::other(e),
                )
            })?;
        Self::open(Box::new(port), format!("slcan:{path}"), bitrate)
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        self.port
            .write_all(bytes)
            .and_then(|()| self.port.flush())
            .map_err(|e| HwError::io(format!("writing to {}", self.name), e))
    }
}

impl CanBus for SlcanBus {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        let line = encode(frame);
        self.write_all(line.as_bytes())
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        let deadline = Instant::now() + timeout;
        loop {
            while let Some(token) = self.lines.next_token() {
                match token {
                    Token::Bell => return Ok(Some(BusEvent::Error(BusError::Protocol))),
                    Token::Line(line) => {
                        if let Line::Frame(f) = decode(&line)?
                            && passes(&self.filters, &f)
                        {
                            return Ok(Some(BusEvent::Frame(f)));
                        }
                    }
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            self.port
                .set_read_timeout(left)
                .map_err(|e| HwError::io(format!("setting a timeout on {}", self.name), e))?;
            let mut buf = [0u8; 512];
            match self.port.read(&mut buf) {
                Ok(0) => {
                    return Err(HwError::io(
                        format!("reading from {}", self.name),
                        std::io::Error::new(
                            ErrorKind::UnexpectedEof,
                            "the adapter closed the connection",
                        ),
                    ));
                }
                Ok(n) => self.lines.push(&buf[..n]),
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                Err(e) => return Err(HwError::io(format!("reading from {}", self.name), e)),
            }
            if Instant::now() >= deadline && self.lines.buf.iter().all(|&b| b != b'\r' && b != 7) {
                return Ok(None);
            }
        }
    }

    fn set_filters(&mut self, filters: &[Filter]) -> Result<()> {
        // Lawicel acceptance masks (M/m) are SJA1000-specific; filter on the host instead.
        self.filters = filters.to_vec();
        Ok(())
    }

    fn name(&self) -> String {
        self.name.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn known_lines() {
        let f = CanFrame::new(0x123, &[0x11, 0x22]).unwrap();
        assert_eq!(encode(&f), "t123211 22\r".replace(' ', ""));
        let f = CanFrame::new_extended(0x1234_5678, &[]).unwrap();
        assert_eq!(encode(&f), "T123456780\r");
        let f = CanFrame::new_remote(0x701, false, 1).unwrap();
        assert_eq!(encode(&f), "r7011\r");
        let f = CanFrame::new_fd(0x10, false, &[0xAA; 12], true).unwrap();
        assert_eq!(encode(&f), format!("b0109{}\r", "AA".repeat(12)));
        assert!(matches!(decode("t12391122"), Err(HwError::Slcan { .. })));
        assert!(matches!(decode("t1232112"), Err(HwError::Slcan { .. })));
        assert!(matches!(decode("tXYZ0"), Err(HwError::Slcan { .. })));
        assert_eq!(decode("z").unwrap(), Line::Reply("z".into()));
        assert_eq!(decode("S6").unwrap(), Line::Command("S6".into()));
    }

    #[test]
    fn splitter_handles_partial_input_and_bell() {
        let mut s = LineSplitter::default();
        s.push(b"t12");
        assert_eq!(s.next_token(), None);
        s.push(b"30\r\x07t1");
        assert_eq!(s.next_token(), Some(Token::Line("t1230".into())));
        assert_eq!(s.next_token(), Some(Token::Bell));
        assert_eq!(s.next_token(), None);
    }

    fn any_frame() -> impl Strategy<Value = CanFrame> {
        (
            any::<bool>(),
            0u8..4,
            0u32..=0x1FFF_FFFF,
            proptest::collection::vec(any::<u8>(), 0..=64),
            0usize..16,
        )
            .prop_map(|(ext, kind, id, data, fd_len)| {
                let id = if ext { id } else { id & 0x7FF };
                match kind {
                    0 if ext => CanFrame::new_extended(id, &data[..data.len().min(8)]).unwrap(),
                    0 => CanFrame::new(id, &data[..data.len().min(8)]).unwrap(),
                    1 => CanFrame::new_remote(id, ext, data.len() % 9).unwrap(),
                    k => {
                        let n = FD_LENGTHS[fd_len].min(data.len());
                        let n = *FD_LENGTHS.iter().rev().find(|&&l| l <= n).unwrap();
                        CanFrame::new_fd(id, ext, &data[..n], k == 3).unwrap()
                    }
                }
            })
    }

    proptest! {
        #[test]
        fn encode_decode_round_trip(f in any_frame()) {
            let line = encode(&f);
            prop_assert!(line.ends_with('\r'));
            prop_assert_eq!(decode(&line[..line.len() - 1]).unwrap(), Line::Frame(f));
        }

        #[test]
        fn decode_never_panics(s in "[tTrRdDbB][0-9A-Fa-fxz]{0,40}") {
            let _ = decode(&s);
        }
    }
}
