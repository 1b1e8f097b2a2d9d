//! PDO mapping (CiA 301 §7.2.2): the mapping of objects into a PDO, the SDO writes that
//! configure it on a device (0x1400/0x1600 receive, 0x1800/0x1A00 transmit), and packing and
//! unpacking a PDO's bytes against an object dictionary.
//!
//! May touch: the object dictionary, the SDO transport.

use super::od::ObjectDictionary;
use super::sdo::{self, Transport};
use super::{RPDO_BASE, TPDO_BASE};
use crate::error::{HwError, Result};

/// Direction of a PDO as seen from the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Receive PDO (master → device).
    Receive,
    /// Transmit PDO (device → master).
    Transmit,
}

/// One PDO's configuration.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PdoMapping {
    /// Receive or transmit.
    pub direction: Direction,
    /// PDO number 0..=3 (PDO1..PDO4).
    pub number: u8,
    /// Transmission type: 1 = on every SYNC, 254/255 = event-driven (asynchronous).
    pub transmission: u8,
    /// Mapped objects: (index, sub-index, bits).
    pub entries: Vec<(u16, u8, u8)>,
}

impl PdoMapping {
    /// The default COB-ID of this PDO for `node`.
    pub fn cob_id(&self, node: u8) -> u32 {
        let base = match self.direction {
            Direction::Receive => RPDO_BASE,
            Direction::Transmit => TPDO_BASE,
        };
        base[usize::from(self.number)] + u32::from(node)
    }

    fn comm_index(&self) -> u16 {
        let base: u16 = match self.direction {
            Direction::Receive => 0x1400,
            Direction::Transmit => 0x1800,
        };
        base + u16::from(self.number)
    }

    fn map_index(&self) -> u16 {
        self.comm_index() + 0x200
    }

    /// Checks the mapping fits in 8 bytes and uses whole bytes.
    pub fn validate(&self) -> Result<()> {
        let bits: u32 = self.entries.iter().map(|e| u32::from(e.2)).sum();
        if self.number > 3 || bits > 64 || self.entries.iter().any(|e| e.2 % 8 != 0) {
            return Err(HwError::InvalidParameter {
                name: "PDO mapping",
                value: format!("{self:?}"),
                reason: "PDO 1–4, whole bytes, at most 64 bits",
            });
        }
        Ok(())
    }

    /// The SDO writes that configure this PDO on a device, in the CiA 301 order: disable
    /// (COB-ID bit 31), clear the mapping, write the entries, set the count, set the
    /// transmission type, enable.
    pub fn configuration(&self, node: u8) -> Result<Vec<(u16, u8, Vec<u8>)>> {
        self.validate()?;
        let cob = self.cob_id(node);
        let (c, m) = (self.comm_index(), self.map_index());
        let mut w = vec![
            (c, 1, (cob | 0x8000_0000).to_le_bytes().to_vec()),
            (m, 0, vec![0]),
        ];
        for (k, &(index, sub, bits)) in self.entries.iter().enumerate() {
            let v = (u32::from(index) << 16) | (u32::from(sub) << 8) | u32::from(bits);
            w.push((m, k as u8 + 1, v.to_le_bytes().to_vec()));
        }
        w.push((m, 0, vec![self.entries.len() as u8]));
        w.push((c, 2, vec![self.transmission]));
        w.push((c, 1, cob.to_le_bytes().to_vec()));
        Ok(w)
    }

    /// Configures this PDO on `node` by SDO.
    pub fn configure(&self, t: &mut dyn Transport, node: u8) -> Result<()> {
        for (index, sub, data) in self.configuration(node)? {
            sdo::write(t, node, index, sub, &data)?;
        }
        Ok(())
    }

    /// Packs the mapped objects' values into PDO bytes (device side of a TPDO).
    pub fn pack(&self, od: &ObjectDictionary) -> Vec<u8> {
        let mut out = Vec::with_capacity(8);
        for &(index, sub, bits) in &self.entries {
            let n = usize::from(bits / 8);
            let v = od.get(index, sub).unwrap_or(&[]);
            out.extend((0..n).map(|i| v.get(i).copied().unwrap_or(0)));
        }
        out
    }

    /// Splits PDO bytes into the mapped objects' values; `None` if the length is wrong.
    pub fn unpack<'a>(&self, data: &'a [u8]) -> Option<Vec<(u16, u8, &'a [u8])>> {
        let total: usize = self.entries.iter().map(|e| usize::from(e.2 / 8)).sum();
        if data.len() != total {
            return None;
        }
        let mut off = 0;
        Some(
            self.entries
                .iter()
                .map(|&(index, sub, bits)| {
                    let n = usize::from(bits / 8);
                    let v = &data[off..off + n];
                    off += n;
                    (index, sub, v)
                })
                .collect(),
        )
    }
}

/// A device's view of its PDO configuration objects: reads 0x1400.., 0x1600.. etc. back from
/// its dictionary after the master configured them. Disabled PDOs (COB-ID bit 31) are `None`.
pub fn mapping_from_od(
    od: &ObjectDictionary,
    direction: Direction,
    number: u8,
) -> Option<(u32, PdoMapping)> {
    let base: u16 = match direction {
        Direction::Receive => 0x1400,
        Direction::Transmit => 0x1800,
    };
    let comm = base + u16::from(number);
    let cob = od.get_u32(comm, 1)?;
    if cob & 0x8000_0000 != 0 {
        return None;
    }
    let transmission = od.get_u32(comm, 2)? as u8;
    let count = od.get_u32(comm + 0x200, 0)? as u8;
    let entries = (1..=count)
        .filter_map(|k| od.get_u32(comm + 0x200, k))
        .map(|v| ((v >> 16) as u16, (v >> 8) as u8, v as u8))
        .collect();
    Some((
        cob & 0x1FFF_FFFF,
        PdoMapping {
            direction,
            number,
            transmission,
            entries,
        },
    ))
}

/// Adds the communication and mapping objects of PDOs 1–4 (both directions) to a device's
/// dictionary, all disabled, with write checks left to [`check_mapping_write`].
pub fn add_pdo_objects(od: &mut ObjectDictionary, node: u8) {
    use super::od::Access;
    for n in 0..4u8 {
        for (comm, base) in [(0x1400u16, RPDO_BASE), (0x1800, TPDO_BASE)] {
            let c = comm + u16::from(n);
            let cob = (base[usize::from(n)] + u32::from(node)) | 0x8000_0000;
            od.insert(c, 0, Access::Ro, &[if comm == 0x1800 { 5 } else { 2 }]);
            od.insert(c, 1, Access::Rw, &cob.to_le_bytes());
            od.insert(c, 2, Access::Rw, &[255]);
            if comm == 0x1800 {
                od.insert(c, 3, Access::Rw, &[0, 0]);
                od.insert(c, 5, Access::Rw, &[0, 0]);
            }
            od.insert(c + 0x200, 0, Access::Rw, &[0]);
            for k in 1..=8 {
                od.insert(c + 0x200, k, Access::Rw, &[0; 4]);
            }
        }
    }
}

/// The device-side check of a write to a mapping object (CiA 301: mapping entries only
/// while the count is 0, each entry must name an existing mappable object, the total at most
/// 64 bits). Returns the abort code to answer with, if any.
pub fn check_mapping_write(
    od: &ObjectDictionary,
    index: u16,
    sub: u8,
    value: &[u8],
) -> Option<super::sdo_abort::AbortCode> {
    use super::sdo_abort::AbortCode;
    if !((0x1600..=0x1603).contains(&index) || (0x1A00..=0x1A03).contains(&index)) {
        return None;
    }
    let count = od.get_u32(index, 0).unwrap_or(0);
    if sub == 0 {
        let n = u32::from(*value.first().unwrap_or(&0));
        if n > 8 {
            return Some(AbortCode::VALUE_TOO_HIGH);
        }
        let bits: u32 = (1..=n as u8)
            .filter_map(|k| od.get_u32(index, k))
            .map(|v| v & 0xFF)
            .sum();
        return (bits > 64).then_some(AbortCode::PDO_TOO_LONG);
    }
    if count != 0 {
        return Some(AbortCode::DEVICE_STATE);
    }
    let mut b = [0u8; 4];
    b[..value.len().min(4)].copy_from_slice(&value[..value.len().min(4)]);
    let v = u32::from_le_bytes(b);
    let (i, s, bits) = ((v >> 16) as u16, (v >> 8) as u8, v & 0xFF);
    match od.bits(i, s) {
        Some(b) if b == bits => None,
        Some(_) => Some(AbortCode::LENGTH_MISMATCH),
        None => Some(AbortCode::NOT_MAPPABLE),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configuration_order_and_values() {
        let m = PdoMapping {
            direction: Direction::Transmit,
            number: 0,
            transmission: 1,
            entries: vec![(0x6041, 0, 16), (0x606C, 0, 32)],
        };
        let w = m.configuration(3).unwrap();
        assert_eq!(w[0], (0x1800, 1, 0x8000_0183u32.to_le_bytes().to_vec()));
        assert_eq!(w[1], (0x1A00, 0, vec![0]));
        assert_eq!(w[2], (0x1A00, 1, 0x6041_0010u32.to_le_bytes().to_vec()));
        assert_eq!(w[3], (0x1A00, 2, 0x606C_0020u32.to_le_bytes().to_vec()));
        assert_eq!(w[4], (0x1A00, 0, vec![2]));
        assert_eq!(w[5], (0x1800, 2, vec![1]));
        assert_eq!(w[6], (0x1800, 1, 0x183u32.to_le_bytes().to_vec()));
        let too_long = PdoMapping {
            entries: vec![(0x606C, 0, 32); 3],
            ..m
        };
        assert!(too_long.validate().is_err());
    }
}
