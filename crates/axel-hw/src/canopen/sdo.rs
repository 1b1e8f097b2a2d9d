//! SDO (CiA 301 §7.2.4): the client (expedited and segmented upload and download, aborts
//! decoded, as a frame-driven state machine plus blocking helpers over a [`Transport`]) and
//! the server the simulated devices run over their [`ObjectDictionary`].
//!
//! May touch: the bus trait, the object dictionary, the abort-code table.

use std::time::Duration;

use super::od::ObjectDictionary;
use super::sdo_abort::AbortCode;
use super::{SDO_RX_BASE, SDO_TX_BASE, check_node};
use crate::bus::{BusEvent, CanBus, CanFrame};
use crate::error::{HwError, Result};

/// Default SDO timeout (CiA 301 leaves it to the application; drives answer in ~1 ms).
pub const DEFAULT_TIMEOUT: Duration = Duration::from_millis(500);

fn request(node: u8, data: [u8; 8]) -> CanFrame {
    CanFrame::new(SDO_RX_BASE + u32::from(node), &data).expect("valid")
}

fn response(node: u8, data: [u8; 8]) -> CanFrame {
    CanFrame::new(SDO_TX_BASE + u32::from(node), &data).expect("valid")
}

fn mux(index: u16, sub: u8) -> [u8; 3] {
    let i = index.to_le_bytes();
    [i[0], i[1], sub]
}

/// Bytes of data in an expedited initiate frame with command byte `cmd` (the size
/// indicator `s` and the `n` field, CiA 301 §7.2.4.3.3; no size given = 4 bytes).
pub fn expedited_len(cmd: u8) -> usize {
    if cmd & 0x01 != 0 {
        4 - usize::from((cmd >> 2) & 0x03)
    } else {
        4
    }
}

/// An abort frame (either direction).
pub fn abort_data(index: u16, sub: u8, code: AbortCode) -> [u8; 8] {
    let m = mux(index, sub);
    let c = code.0.to_le_bytes();
    [0x80, m[0], m[1], m[2], c[0], c[1], c[2], c[3]]
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Phase {
    UploadInit,
    UploadSegments { toggle: bool, size: Option<usize> },
    DownloadInit { segmented: bool },
    DownloadSegments { toggle: bool, offset: usize },
    Done,
}

/// What the client does after a frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SdoStep {
    /// The frame was not for this transfer.
    Ignored,
    /// Send this next.
    Send(CanFrame),
    /// The transfer finished (upload: the data; download: empty).
    Done(Vec<u8>),
}

/// One SDO client transfer in progress.
#[derive(Debug, Clone)]
pub struct SdoClient {
    node: u8,
    index: u16,
    sub: u8,
    phase: Phase,
    data: Vec<u8>,
}

impl SdoClient {
    /// Starts an upload (read) of `index:sub` from `node`; returns the first frame to send.
    pub fn upload(node: u8, index: u16, sub: u8) -> Result<(Self, CanFrame)> {
        check_node(node)?;
        let m = mux(index, sub);
        let first = request(node, [0x40, m[0], m[1], m[2], 0, 0, 0, 0]);
        Ok((
            Self {
                node,
                index,
                sub,
                phase: Phase::UploadInit,
                data: Vec::new(),
            },
            first,
        ))
    }

    /// Starts a download (write) of `data` to `index:sub` on `node`: expedited up to 4 bytes,
    /// segmented above.
    pub fn download(node: u8, index: u16, sub: u8, data: &[u8]) -> Result<(Self, CanFrame)> {
        check_node(node)?;
        let m = mux(index, sub);
        let n = data.len();
        let (first, segmented) = if (1..=4).contains(&n) {
            let mut d = [0x23 | (((4 - n) as u8) << 2), m[0], m[1], m[2], 0, 0, 0, 0];
            d[4..4 + n].copy_from_slice(data);
            (d, false)
        } else {
            let s = (n as u32).to_le_bytes();
            ([0x21, m[0], m[1], m[2], s[0], s[1], s[2], s[3]], true)
        };
        Ok((
            Self {
                node,
                index,
                sub,
                phase: Phase::DownloadInit { segmented },
                data: data.to_vec(),
            },
            request(node, first),
        ))
    }

    fn protocol(&self, reason: impl Into<String>) -> HwError {
        HwError::Protocol {
            node: self.node,
            reason: reason.into(),
        }
    }

    /// The abort frame to send when giving up (timeout).
    pub fn abort_frame(&self, code: AbortCode) -> CanFrame {
        request(self.node, abort_data(self.index, self.sub, code))
    }

    fn next_download_segment(&mut self, toggle: bool, offset: usize) -> CanFrame {
        let rest = &self.data[offset..];
        let n = rest.len().min(7);
        let last = offset + n == self.data.len();
        let mut d = [0u8; 8];
        d[0] = (u8::from(toggle) << 4) | (((7 - n) as u8) << 1) | u8::from(last);
        d[1..=n].copy_from_slice(&rest[..n]);
        self.phase = Phase::DownloadSegments {
            toggle,
            offset: offset + n,
        };
        request(self.node, d)
    }

    /// Feeds one received frame.
    pub fn on_frame(&mut self, frame: &CanFrame) -> Result<SdoStep> {
        if frame.id() != SDO_TX_BASE + u32::from(self.node) || frame.is_extended() {
            return Ok(SdoStep::Ignored);
        }
        let d = frame.data();
        if d.len() != 8 {
            return Err(self.protocol(format!("SDO response of {} bytes (must be 8)", d.len())));
        }
        if d[0] == 0x80 {
            self.phase = Phase::Done;
            return Err(HwError::SdoAbort {
                node: self.node,
                index: self.index,
                subindex: self.sub,
                code: AbortCode(u32::from_le_bytes([d[4], d[5], d[6], d[7]])),
            });
        }
        let check_mux = |this: &Self| {
            if u16::from_le_bytes([d[1], d[2]]) == this.index && d[3] == this.sub {
                Ok(())
            } else {
                Err(this.protocol("response names another object"))
            }
        };
        let scs = d[0] >> 5;
        match self.phase.clone() {
            Phase::UploadInit => {
                if scs != 2 {
                    return Err(self.protocol(format!(
                        "expected upload response, got command {:#04x}",
                        d[0]
                    )));
                }
                check_mux(self)?;
                let expedited = d[0] & 0x02 != 0;
                let size_given = d[0] & 0x01 != 0;
                if expedited {
                    let n = expedited_len(d[0]);
                    self.phase = Phase::Done;
                    return Ok(SdoStep::Done(d[4..4 + n].to_vec()));
                }
                let size =
                    size_given.then(|| u32::from_le_bytes([d[4], d[5], d[6], d[7]]) as usize);
                self.phase = Phase::UploadSegments {
                    toggle: false,
                    size,
                };
                Ok(SdoStep::Send(request(
                    self.node,
                    [0x60, 0, 0, 0, 0, 0, 0, 0],
                )))
            }
            Phase::UploadSegments { toggle, size } => {
                if scs != 0 {
                    return Err(self.protocol(format!(
                        "expected upload segment, got command {:#04x}",
                        d[0]
                    )));
                }
                if (d[0] & 0x10 != 0) != toggle {
                    return Err(self.protocol("toggle bit not alternated"));
                }
                let n = 7 - usize::from((d[0] >> 1) & 0x07);
                self.data.extend_from_slice(&d[1..=n]);
                if d[0] & 0x01 != 0 {
                    self.phase = Phase::Done;
                    if let Some(size) = size
                        && size != self.data.len()
                    {
                        return Err(self.protocol(format!(
                            "announced {size} bytes, received {}",
                            self.data.len()
                        )));
                    }
                    return Ok(SdoStep::Done(std::mem::take(&mut self.data)));
                }
                let t = !toggle;
                self.phase = Phase::UploadSegments { toggle: t, size };
                Ok(SdoStep::Send(request(
                    self.node,
                    [0x60 | (u8::from(t) << 4), 0, 0, 0, 0, 0, 0, 0],
                )))
            }
            Phase::DownloadInit { segmented } => {
                if d[0] != 0x60 {
                    return Err(self.protocol(format!(
                        "expected download response, got command {:#04x}",
                        d[0]
                    )));
                }
                check_mux(self)?;
                if segmented {
                    Ok(SdoStep::Send(self.next_download_segment(false, 0)))
                } else {
                    self.phase = Phase::Done;
                    Ok(SdoStep::Done(Vec::new()))
                }
            }
            Phase::DownloadSegments { toggle, offset } => {
                if d[0] & 0xEF != 0x20 {
                    return Err(self.protocol(format!(
                        "expected segment response, got command {:#04x}",
                        d[0]
                    )));
                }
                if (d[0] & 0x10 != 0) != toggle {
                    return Err(self.protocol("toggle bit not alternated"));
                }
                if offset == self.data.len() {
                    self.phase = Phase::Done;
                    return Ok(SdoStep::Done(Vec::new()));
                }
                Ok(SdoStep::Send(self.next_download_segment(!toggle, offset)))
            }
            Phase::Done => Ok(SdoStep::Ignored),
        }
    }
}

/// How blocking CANopen services reach the bus and the clock: on hardware, the bus and the
/// wall clock; in the simulation, the master's endpoint with the simulated devices run while
/// it waits.
pub trait Transport {
    /// Sends a frame.
    fn send(&mut self, frame: &CanFrame) -> Result<()>;
    /// The next event within `timeout` (in the transport's time).
    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>>;
    /// The transport's clock.
    fn now(&self) -> Duration;
}

/// A [`Transport`] over a hardware bus and the wall clock.
#[derive(Debug)]
pub struct RealTime<B> {
    /// The bus.
    pub bus: B,
    start: std::time::Instant,
}

impl<B: CanBus> RealTime<B> {
    /// Wraps a bus.
    pub fn new(bus: B) -> Self {
        Self {
            bus,
            start: std::time::Instant::now(),
        }
    }
}

impl<B: CanBus> Transport for RealTime<B> {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        self.bus.send(frame)
    }
    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        self.bus.receive(timeout)
    }
    fn now(&self) -> Duration {
        self.start.elapsed()
    }
}

/// A [`Transport`] whose bus the master also talks to directly (its cycle sends frames and
/// handles events itself): [`RealTime`] on the wall clock, or the simulated devices in
/// simulated time (`sim::rover::SimulatedBus`).
pub trait BusTransport: Transport {
    /// The bus.
    type Bus: CanBus;

    /// The bus, to send and to handle events on.
    fn bus_mut(&mut self) -> &mut Self::Bus;
}

impl<B: CanBus> BusTransport for RealTime<B> {
    type Bus = B;

    fn bus_mut(&mut self) -> &mut B {
        &mut self.bus
    }
}

/// Runs one transfer to completion (other frames arriving meanwhile are dropped).
pub fn run(
    t: &mut dyn Transport,
    mut client: SdoClient,
    first: CanFrame,
    timeout: Duration,
) -> Result<Vec<u8>> {
    t.send(&first)?;
    let mut deadline = t.now() + timeout;
    loop {
        let now = t.now();
        if now >= deadline {
            let _ = t.send(&client.abort_frame(AbortCode::TIMEOUT));
            return Err(HwError::Timeout {
                what: format!(
                    "SDO response from node {} for {:#06x}:{}",
                    client.node, client.index, client.sub
                ),
                timeout_ms: timeout.as_millis() as u64,
            });
        }
        let Some(BusEvent::Frame(f)) = t.receive(deadline.saturating_sub(now))? else {
            continue;
        };
        match client.on_frame(&f)? {
            SdoStep::Ignored => {}
            SdoStep::Send(next) => {
                t.send(&next)?;
                deadline = t.now() + timeout;
            }
            SdoStep::Done(data) => return Ok(data),
        }
    }
}

/// Reads `index:sub` of `node`.
pub fn read(t: &mut dyn Transport, node: u8, index: u16, sub: u8) -> Result<Vec<u8>> {
    let (c, f) = SdoClient::upload(node, index, sub)?;
    run(t, c, f, DEFAULT_TIMEOUT)
}

/// Writes `data` to `index:sub` of `node`.
pub fn write(t: &mut dyn Transport, node: u8, index: u16, sub: u8, data: &[u8]) -> Result<()> {
    let (c, f) = SdoClient::download(node, index, sub, data)?;
    run(t, c, f, DEFAULT_TIMEOUT).map(|_| ())
}

#[derive(Debug, Clone, Default)]
enum ServerPhase {
    #[default]
    Idle,
    Upload {
        index: u16,
        sub: u8,
        data: Vec<u8>,
        offset: usize,
        toggle: bool,
    },
    Download {
        index: u16,
        sub: u8,
        size: Option<usize>,
        data: Vec<u8>,
        toggle: bool,
    },
}

/// The SDO server of a simulated device.
#[derive(Debug, Clone, Default)]
pub struct SdoServer {
    phase: ServerPhase,
}

impl SdoServer {
    /// Handles one request frame's data; returns the response frame and, when a download
    /// completed, the object written (so the device can react).
    pub fn handle(
        &mut self,
        node: u8,
        od: &mut ObjectDictionary,
        d: &[u8],
    ) -> (CanFrame, Option<(u16, u8)>) {
        let (data, written) = self.handle_data(od, d);
        (response(node, data), written)
    }

    /// The answer to one client request `d`, and the object written when a download
    /// completed. Long (about 145 lines) on purpose: one arm per client command specifier of
    /// CiA 301's SDO (abort, initiate upload, upload segment, initiate download, download
    /// segment), each a dozen lines on the same phase and dictionary: the match is the
    /// protocol's table.
    fn handle_data(&mut self, od: &mut ObjectDictionary, d: &[u8]) -> ([u8; 8], Option<(u16, u8)>) {
        if d.len() != 8 {
            self.phase = ServerPhase::Idle;
            return (abort_data(0, 0, AbortCode::COMMAND), None);
        }
        let index = u16::from_le_bytes([d[1], d[2]]);
        let sub = d[3];
        let m = mux(index, sub);
        let abort = |code| (abort_data(index, sub, code), None);
        match d[0] >> 5 {
            4 => {
                // Abort from the client.
                self.phase = ServerPhase::Idle;
                ([0; 8], None)
            }
            2 => {
                // Initiate upload.
                self.phase = ServerPhase::Idle;
                match od.read(index, sub) {
                    Err(code) => abort(code),
                    Ok(v) if (1..=4).contains(&v.len()) => {
                        let mut r = [
                            0x43 | (((4 - v.len()) as u8) << 2),
                            m[0],
                            m[1],
                            m[2],
                            0,
                            0,
                            0,
                            0,
                        ];
                        r[4..4 + v.len()].copy_from_slice(v);
                        (r, None)
                    }
                    Ok(v) => {
                        let s = (v.len() as u32).to_le_bytes();
                        self.phase = ServerPhase::Upload {
                            index,
                            sub,
                            data: v.to_vec(),
                            offset: 0,
                            toggle: false,
                        };
                        ([0x41, m[0], m[1], m[2], s[0], s[1], s[2], s[3]], None)
                    }
                }
            }
            3 => {
                // Upload segment.
                let ServerPhase::Upload {
                    index,
                    sub,
                    data,
                    offset,
                    toggle,
                } = &mut self.phase
                else {
                    return abort(AbortCode::COMMAND);
                };
                if (d[0] & 0x10 != 0) != *toggle {
                    let r = abort_data(*index, *sub, AbortCode::TOGGLE);
                    self.phase = ServerPhase::Idle;
                    return (r, None);
                }
                let rest = &data[*offset..];
                let n = rest.len().min(7);
                let last = *offset + n == data.len();
                let mut r = [0u8; 8];
                r[0] = (u8::from(*toggle) << 4) | (((7 - n) as u8) << 1) | u8::from(last);
                r[1..=n].copy_from_slice(&rest[..n]);
                *offset += n;
                *toggle = !*toggle;
                if last {
                    self.phase = ServerPhase::Idle;
                }
                (r, None)
            }
            1 => {
                // Initiate download.
                self.phase = ServerPhase::Idle;
                if !od.writable(index, sub) {
                    return match od.read(index, sub) {
                        Err(code) => abort(code),
                        Ok(_) => abort(AbortCode::READ_ONLY),
                    };
                }
                let expedited = d[0] & 0x02 != 0;
                let size_given = d[0] & 0x01 != 0;
                if expedited {
                    let n = expedited_len(d[0]);
                    match od.write(index, sub, &d[4..4 + n]) {
                        Ok(()) => ([0x60, m[0], m[1], m[2], 0, 0, 0, 0], Some((index, sub))),
                        Err(code) => abort(code),
                    }
                } else {
                    let size =
                        size_given.then(|| u32::from_le_bytes([d[4], d[5], d[6], d[7]]) as usize);
                    self.phase = ServerPhase::Download {
                        index,
                        sub,
                        size,
                        data: Vec::new(),
                        toggle: false,
                    };
                    ([0x60, m[0], m[1], m[2], 0, 0, 0, 0], None)
                }
            }
            0 => {
                // Download segment.
                let ServerPhase::Download {
                    index,
                    sub,
                    size,
                    data,
                    toggle,
                } = &mut self.phase
                else {
                    return abort(AbortCode::COMMAND);
                };
                let (index, sub) = (*index, *sub);
                if (d[0] & 0x10 != 0) != *toggle {
                    self.phase = ServerPhase::Idle;
                    return (abort_data(index, sub, AbortCode::TOGGLE), None);
                }
                let n = 7 - usize::from((d[0] >> 1) & 0x07);
                data.extend_from_slice(&d[1..=n]);
                let r = [0x20 | (u8::from(*toggle) << 4), 0, 0, 0, 0, 0, 0, 0];
                *toggle = !*toggle;
                if d[0] & 0x01 == 0 {
                    return (r, None);
                }
                let data = std::mem::take(data);
                let size = *size;
                self.phase = ServerPhase::Idle;
                if size.is_some_and(|s| s != data.len()) {
                    return (abort_data(index, sub, AbortCode::LENGTH_MISMATCH), None);
                }
                match od.write(index, sub, &data) {
                    Ok(()) => (r, Some((index, sub))),
                    Err(code) => (abort_data(index, sub, code), None),
                }
            }
            _ => abort(AbortCode::COMMAND),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canopen::od::Access;
    use proptest::prelude::*;

    /// Runs a client transfer against a server directly, frame by frame.
    fn exchange(
        od: &mut ObjectDictionary,
        (mut c, first): (SdoClient, CanFrame),
    ) -> Result<Vec<u8>> {
        let mut server = SdoServer::default();
        let mut req = first;
        loop {
            assert_eq!(req.id(), 0x605);
            let (resp, _) = server.handle(5, od, req.data());
            match c.on_frame(&resp)? {
                SdoStep::Send(next) => req = next,
                SdoStep::Done(d) => return Ok(d),
                SdoStep::Ignored => panic!("ignored"),
            }
        }
    }

    fn dict() -> ObjectDictionary {
        let mut od = ObjectDictionary::new();
        od.insert(0x1000, 0, Access::Ro, &0x0002_0192u32.to_le_bytes());
        od.insert(0x6040, 0, Access::Rw, &[0, 0]);
        od.insert_variable(0x1008, 0, Access::Ro, b"axel simulated drive");
        od.insert_variable(0x2000, 0, Access::Rw, b"");
        od.insert(0x2001, 1, Access::Wo, &[0]);
        od
    }

    #[test]
    fn known_bytes_of_an_expedited_read() {
        let (_, f) = SdoClient::upload(5, 0x1018, 1).unwrap();
        assert_eq!(f.to_string(), "605#4018100100000000");
        let (_, f) = SdoClient::download(5, 0x6040, 0, &[0x06, 0x00]).unwrap();
        assert_eq!(f.to_string(), "605#2B40600006000000");
    }

    #[test]
    fn expedited_and_segmented_transfers() {
        let mut od = dict();
        assert_eq!(
            exchange(&mut od, SdoClient::upload(5, 0x1000, 0).unwrap()).unwrap(),
            0x0002_0192u32.to_le_bytes()
        );
        assert_eq!(
            exchange(&mut od, SdoClient::upload(5, 0x1008, 0).unwrap()).unwrap(),
            b"axel simulated drive"
        );
        exchange(
            &mut od,
            SdoClient::download(5, 0x6040, 0, &[0x0F, 0]).unwrap(),
        )
        .unwrap();
        assert_eq!(od.get(0x6040, 0).unwrap(), &[0x0F, 0]);
    }

    #[test]
    fn aborts_are_decoded() {
        let mut od = dict();
        let code = |r: Result<Vec<u8>>| match r {
            Err(HwError::SdoAbort { code, .. }) => code,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            code(exchange(&mut od, SdoClient::upload(5, 0x1234, 0).unwrap())),
            AbortCode::NO_OBJECT
        );
        assert_eq!(
            code(exchange(&mut od, SdoClient::upload(5, 0x1000, 3).unwrap())),
            AbortCode::NO_SUBINDEX
        );
        assert_eq!(
            code(exchange(
                &mut od,
                SdoClient::download(5, 0x1000, 0, &[1, 2, 3, 4]).unwrap()
            )),
            AbortCode::READ_ONLY
        );
        assert_eq!(
            code(exchange(
                &mut od,
                SdoClient::download(5, 0x6040, 0, &[1, 2, 3, 4]).unwrap()
            )),
            AbortCode::LENGTH_MISMATCH
        );
        assert_eq!(
            code(exchange(&mut od, SdoClient::upload(5, 0x2001, 1).unwrap())),
            AbortCode::WRITE_ONLY
        );
        let err = exchange(&mut od, SdoClient::upload(5, 0x1234, 0).unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("object does not exist in the object dictionary"),
            "{err}"
        );
    }

    #[test]
    fn toggle_error_is_caught_by_the_client() {
        let (mut c, _) = SdoClient::upload(5, 0x1008, 0).unwrap();
        let init = response(5, [0x41, 0x08, 0x10, 0, 20, 0, 0, 0]);
        assert!(matches!(c.on_frame(&init).unwrap(), SdoStep::Send(_)));
        let wrong_toggle = response(5, [0x10, 1, 2, 3, 4, 5, 6, 7]);
        assert!(matches!(
            c.on_frame(&wrong_toggle),
            Err(HwError::Protocol { .. })
        ));
    }

    proptest! {
        #[test]
        fn any_length_round_trips(data in proptest::collection::vec(any::<u8>(), 0..300)) {
            let mut od = dict();
            exchange(&mut od, SdoClient::download(5, 0x2000, 0, &data).unwrap()).unwrap();
            prop_assert_eq!(od.get(0x2000, 0).unwrap(), data.as_slice());
            let back = exchange(&mut od, SdoClient::upload(5, 0x2000, 0).unwrap()).unwrap();
            prop_assert_eq!(back, data);
        }
    }
}
