//! An object dictionary for the simulated CANopen devices: entries by (index, sub-index)
//! with access rights and fixed or variable sizes, read and written by the SDO server and
//! the PDOs.
//!
//! May touch: nothing outside canopen.

use std::collections::BTreeMap;

use super::sdo_abort::AbortCode;

/// Access rights of an entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Read only.
    Ro,
    /// Write only.
    Wo,
    /// Read and write.
    Rw,
}

#[derive(Debug, Clone, PartialEq)]
struct Entry {
    value: Vec<u8>,
    access: Access,
    /// Variable-length (visible string, domain) rather than fixed-size.
    variable: bool,
}

/// The object dictionary of one node.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjectDictionary {
    entries: BTreeMap<(u16, u8), Entry>,
}

impl ObjectDictionary {
    /// An empty dictionary.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a fixed-size entry with its initial value.
    pub fn insert(&mut self, index: u16, sub: u8, access: Access, value: &[u8]) {
        self.entries.insert(
            (index, sub),
            Entry {
                value: value.to_vec(),
                access,
                variable: false,
            },
        );
    }

    /// Adds a variable-length entry (string or domain).
    pub fn insert_variable(&mut self, index: u16, sub: u8, access: Access, value: &[u8]) {
        self.entries.insert(
            (index, sub),
            Entry {
                value: value.to_vec(),
                access,
                variable: true,
            },
        );
    }

    fn entry(&self, index: u16, sub: u8) -> Result<&Entry, AbortCode> {
        self.entries.get(&(index, sub)).ok_or_else(|| {
            if self
                .entries
                .range((index, 0)..=(index, 255))
                .next()
                .is_some()
            {
                AbortCode::NO_SUBINDEX
            } else {
                AbortCode::NO_OBJECT
            }
        })
    }

    /// Reads an entry as the SDO server would (access checked).
    pub fn read(&self, index: u16, sub: u8) -> Result<&[u8], AbortCode> {
        let e = self.entry(index, sub)?;
        if e.access == Access::Wo {
            return Err(AbortCode::WRITE_ONLY);
        }
        Ok(&e.value)
    }

    /// Writes an entry as the SDO server would (access and length checked).
    pub fn write(&mut self, index: u16, sub: u8, value: &[u8]) -> Result<(), AbortCode> {
        let e = self.entry(index, sub)?;
        if e.access == Access::Ro {
            return Err(AbortCode::READ_ONLY);
        }
        if !e.variable && e.value.len() != value.len() {
            return Err(AbortCode::LENGTH_MISMATCH);
        }
        self.set(index, sub, value);
        Ok(())
    }

    /// Sets a value from the device's own side (no access check; the entry must exist).
    pub fn set(&mut self, index: u16, sub: u8, value: &[u8]) {
        if let Some(e) = self.entries.get_mut(&(index, sub)) {
            e.value.clear();
            e.value.extend_from_slice(value);
        }
    }

    /// The raw value, from the device's side.
    pub fn get(&self, index: u16, sub: u8) -> Option<&[u8]> {
        self.entries.get(&(index, sub)).map(|e| e.value.as_slice())
    }

    /// A little-endian integer value (up to 4 bytes, zero-extended), from the device's side.
    pub fn get_u32(&self, index: u16, sub: u8) -> Option<u32> {
        let v = self.get(index, sub)?;
        let mut b = [0u8; 4];
        b[..v.len().min(4)].copy_from_slice(&v[..v.len().min(4)]);
        Some(u32::from_le_bytes(b))
    }

    /// Sets a value of the entry's own size from the low bytes of `v` (device side).
    pub fn set_u32(&mut self, index: u16, sub: u8, v: u32) {
        if let Some(e) = self.entries.get_mut(&(index, sub)) {
            let n = e.value.len().min(4);
            e.value[..n].copy_from_slice(&v.to_le_bytes()[..n]);
        }
    }

    /// Size in bits of a fixed-size entry (for PDO mapping).
    pub fn bits(&self, index: u16, sub: u8) -> Option<u32> {
        self.entries
            .get(&(index, sub))
            .filter(|e| !e.variable)
            .map(|e| 8 * e.value.len() as u32)
    }

    /// Whether the entry may be written from outside.
    pub fn writable(&self, index: u16, sub: u8) -> bool {
        self.entries
            .get(&(index, sub))
            .is_some_and(|e| e.access != Access::Ro)
    }

    /// All entries in index order: `(index, sub, value)`.
    pub fn iter(&self) -> impl Iterator<Item = (u16, u8, &[u8])> {
        self.entries
            .iter()
            .map(|(&(i, s), e)| (i, s, e.value.as_slice()))
    }
}
