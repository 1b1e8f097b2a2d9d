//! The CANopen device core every simulated node runs: NMT slave, heartbeat producer, SDO
//! server over its object dictionary, RPDO reception, TPDO transmission (on SYNC or on
//! change), EMCY production, and a "silent" switch for fault injection (a node whose
//! transmitter died).
//!
//! May touch: its node's bus (a virtual endpoint in the simulation, SocketCAN in the
//! real-kernel test), the canopen module.

use std::time::Duration;

use crate::bus::{BusEvent, CanBus, CanFrame};
use crate::canopen::od::{Access, ObjectDictionary};
use crate::canopen::pdo::{Direction, add_pdo_objects, check_mapping_write, mapping_from_od};
use crate::canopen::sdo::{SdoServer, abort_data, expedited_len};
use crate::canopen::{Emcy, NMT_ID, NmtCommand, NmtState, SDO_RX_BASE, SYNC_ID};

/// What happened to a device during one poll.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviceEvent {
    /// An object was written (by SDO or an RPDO).
    Written(u16, u8),
    /// A SYNC arrived.
    Sync,
}

/// The CANopen side of a simulated device.
pub struct DeviceCore {
    /// Node id.
    pub node: u8,
    /// Object dictionary.
    pub od: ObjectDictionary,
    /// NMT state.
    pub nmt: NmtState,
    /// When true the node sends nothing (its transmitter failed); it still receives.
    pub silent: bool,
    sdo: SdoServer,
    endpoint: Box<dyn CanBus>,
    next_heartbeat: Duration,
    last_tpdo: [Vec<u8>; 4],
    booted: bool,
}

impl std::fmt::Debug for DeviceCore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DeviceCore")
            .field("node", &self.node)
            .field("bus", &self.endpoint.name())
            .field("nmt", &self.nmt)
            .field("silent", &self.silent)
            .finish_non_exhaustive()
    }
}

impl DeviceCore {
    /// A device with the CiA 301 communication objects: device type `device_type`, name,
    /// heartbeat producer time `heartbeat_ms` (0x1017), identity, PDO objects.
    pub fn new(
        node: u8,
        endpoint: Box<dyn CanBus>,
        device_type: u32,
        name: &str,
        heartbeat_ms: u16,
    ) -> Self {
        let mut od = ObjectDictionary::new();
        od.insert(0x1000, 0, Access::Ro, &device_type.to_le_bytes());
        od.insert(0x1001, 0, Access::Ro, &[0]);
        od.insert_variable(0x1008, 0, Access::Ro, name.as_bytes());
        od.insert(0x1017, 0, Access::Rw, &heartbeat_ms.to_le_bytes());
        od.insert(0x1018, 0, Access::Ro, &[4]);
        od.insert(0x1018, 1, Access::Ro, &0x0000_0A8Eu32.to_le_bytes());
        od.insert(0x1018, 2, Access::Ro, &device_type.to_le_bytes());
        od.insert(0x1018, 3, Access::Ro, &1u32.to_le_bytes());
        od.insert(0x1018, 4, Access::Ro, &u32::from(node).to_le_bytes());
        add_pdo_objects(&mut od, node);
        Self {
            node,
            od,
            nmt: NmtState::PreOperational,
            silent: false,
            sdo: SdoServer::default(),
            endpoint,
            next_heartbeat: Duration::ZERO,
            last_tpdo: Default::default(),
            booted: false,
        }
    }

    /// Sends a frame unless the node is silent (send errors, e.g. bus-off, are the node's
    /// own problem and lose the frame, as on a real controller).
    pub fn send(&mut self, frame: &CanFrame) {
        if !self.silent {
            let _ = self.endpoint.send(frame);
        }
    }

    /// Sends an EMCY with `code` and sets the error register.
    pub fn emcy(&mut self, code: u16, register: u8) {
        self.od.set(0x1001, 0, &[register]);
        let e = Emcy {
            node: self.node,
            code,
            register,
            manufacturer: [0; 5],
        };
        self.send(&e.frame());
    }

    /// Receives everything due; answers NMT and SDO itself; applies RPDOs to the dictionary.
    pub fn poll(&mut self, now: Duration) -> Vec<DeviceEvent> {
        let mut events = Vec::new();
        if !self.booted {
            self.booted = true;
            self.send(&NmtState::BootUp.heartbeat(self.node));
            self.next_heartbeat = now;
        }
        while let Ok(Some(ev)) = self.endpoint.receive(Duration::ZERO) {
            let BusEvent::Frame(f) = ev else { continue };
            if f.is_extended() {
                continue;
            }
            let id = f.id();
            let d = f.data();
            if id == NMT_ID && d.len() == 2 && (d[1] == 0 || d[1] == self.node) {
                match NmtCommand::from_byte(d[0]) {
                    Some(NmtCommand::Start) => self.nmt = NmtState::Operational,
                    Some(NmtCommand::Stop) => self.nmt = NmtState::Stopped,
                    Some(NmtCommand::PreOperational) => self.nmt = NmtState::PreOperational,
                    Some(NmtCommand::ResetNode | NmtCommand::ResetCommunication) => {
                        self.nmt = NmtState::PreOperational;
                        self.send(&NmtState::BootUp.heartbeat(self.node));
                    }
                    None => {}
                }
            } else if id == SYNC_ID {
                if self.nmt == NmtState::Operational {
                    events.push(DeviceEvent::Sync);
                }
            } else if id == SDO_RX_BASE + u32::from(self.node) && self.nmt != NmtState::Stopped {
                events.extend(self.handle_sdo(d));
            } else if self.nmt == NmtState::Operational {
                for n in 0..4 {
                    if let Some((cob, m)) = mapping_from_od(&self.od, Direction::Receive, n)
                        && cob == id
                        && let Some(values) = m.unpack(d)
                    {
                        for (index, sub, v) in values {
                            self.od.set(index, sub, v);
                            events.push(DeviceEvent::Written(index, sub));
                        }
                    }
                }
            }
        }
        let period =
            Duration::from_millis(u64::from(self.od.get_u32(0x1017, 0).unwrap_or(0) as u16));
        if !period.is_zero() && now >= self.next_heartbeat {
            self.send(&self.nmt.heartbeat(self.node));
            self.next_heartbeat = now + period;
        }
        events
    }

    fn handle_sdo(&mut self, d: &[u8]) -> Option<DeviceEvent> {
        // Mapping objects have rules of their own (CiA 301): check before the write lands.
        if d.len() == 8 && d[0] >> 5 == 1 && d[0] & 0x02 != 0 {
            let index = u16::from_le_bytes([d[1], d[2]]);
            let n = expedited_len(d[0]);
            if let Some(code) = check_mapping_write(&self.od, index, d[3], &d[4..4 + n]) {
                let f = CanFrame::new(0x580 + u32::from(self.node), &abort_data(index, d[3], code))
                    .expect("valid");
                self.send(&f);
                return None;
            }
        }
        let (resp, written) = self.sdo.handle(self.node, &mut self.od, d);
        if d.first().map(|b| b >> 5) != Some(4) {
            self.send(&resp);
        }
        written.map(|(i, s)| DeviceEvent::Written(i, s))
    }

    /// Sends the TPDOs due: synchronous ones (transmission type 1..=240) on SYNC, event-driven
    /// ones (254, 255) when their content changed.
    pub fn send_tpdos(&mut self, on_sync: bool) {
        if self.nmt != NmtState::Operational {
            return;
        }
        for n in 0..4u8 {
            let Some((cob, m)) = mapping_from_od(&self.od, Direction::Transmit, n) else {
                continue;
            };
            let data = m.pack(&self.od);
            let due = match m.transmission {
                1..=240 => on_sync,
                254 | 255 => data != self.last_tpdo[usize::from(n)],
                _ => false,
            };
            if due {
                if let Ok(f) = CanFrame::new(cob, &data) {
                    self.send(&f);
                }
                self.last_tpdo[usize::from(n)] = data;
            }
        }
    }
}
