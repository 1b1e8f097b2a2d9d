//! Typed values for the SDO tools: text ↔ little-endian bytes for the CANopen basic types
//! (`u8 u16 u32 u64 i8 i16 i32 i64 f32 str hex`), and `INDEX[:SUB]` object addresses.
//!
//! May touch: nothing outside this module.

use crate::error::{HwError, Result};

/// A CANopen basic data type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// UNSIGNED8 … UNSIGNED64.
    U8,
    /// UNSIGNED16.
    U16,
    /// UNSIGNED32.
    U32,
    /// UNSIGNED64.
    U64,
    /// INTEGER8.
    I8,
    /// INTEGER16.
    I16,
    /// INTEGER32.
    I32,
    /// INTEGER64.
    I64,
    /// REAL32.
    F32,
    /// VISIBLE_STRING.
    Str,
    /// OCTET_STRING / DOMAIN as hex.
    Hex,
}

impl std::str::FromStr for DataType {
    type Err = HwError;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "u8" => Self::U8,
            "u16" => Self::U16,
            "u32" => Self::U32,
            "u64" => Self::U64,
            "i8" => Self::I8,
            "i16" => Self::I16,
            "i32" => Self::I32,
            "i64" => Self::I64,
            "f32" => Self::F32,
            "str" => Self::Str,
            "hex" => Self::Hex,
            _ => {
                return Err(HwError::Parse {
                    what: format!("data type {s:?}"),
                    message: "expected u8, u16, u32, u64, i8, i16, i32, i64, f32, str or hex"
                        .into(),
                });
            }
        })
    }
}

fn parse_int(s: &str) -> Option<i128> {
    let (neg, body) = s.strip_prefix('-').map_or((false, s), |b| (true, b));
    let v = if let Some(h) = body.strip_prefix("0x").or_else(|| body.strip_prefix("0X")) {
        i128::from_str_radix(h, 16).ok()?
    } else {
        body.parse::<i128>().ok()?
    };
    Some(if neg { -v } else { v })
}

/// Encodes `text` as `ty`.
pub fn encode(ty: DataType, text: &str) -> Result<Vec<u8>> {
    let bad = |reason: &str| HwError::Parse {
        what: format!("value {text:?} as {ty:?}"),
        message: reason.to_owned(),
    };
    let int = |lo: i128, hi: i128| -> Result<i128> {
        let v = parse_int(text).ok_or_else(|| bad("not an integer (decimal or 0x hex)"))?;
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(bad("out of range for the type"))
        }
    };
    Ok(match ty {
        DataType::U8 => vec![int(0, 0xFF)? as u8],
        DataType::U16 => (int(0, 0xFFFF)? as u16).to_le_bytes().to_vec(),
        DataType::U32 => (int(0, 0xFFFF_FFFF)? as u32).to_le_bytes().to_vec(),
        DataType::U64 => (int(0, i128::from(u64::MAX))? as u64)
            .to_le_bytes()
            .to_vec(),
        DataType::I8 => (int(-128, 127)? as i8).to_le_bytes().to_vec(),
        DataType::I16 => (int(-32768, 32767)? as i16).to_le_bytes().to_vec(),
        DataType::I32 => (int(i128::from(i32::MIN), i128::from(i32::MAX))? as i32)
            .to_le_bytes()
            .to_vec(),
        DataType::I64 => (int(i128::from(i64::MIN), i128::from(i64::MAX))? as i64)
            .to_le_bytes()
            .to_vec(),
        DataType::F32 => text
            .parse::<f32>()
            .map_err(|_| bad("not a number"))?
            .to_le_bytes()
            .to_vec(),
        DataType::Str => text.as_bytes().to_vec(),
        DataType::Hex => {
            let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
            if !t.len().is_multiple_of(2) {
                return Err(bad("odd number of hex digits"));
            }
            (0..t.len() / 2)
                .map(|i| u8::from_str_radix(&t[2 * i..2 * i + 2], 16).map_err(|_| bad("not hex")))
                .collect::<Result<_>>()?
        }
    })
}

/// Formats bytes read from a device: as `ty` if given (length checked), else as an unsigned
/// number for 1, 2, 4 or 8 bytes, text if printable, hex otherwise.
pub fn format(ty: Option<DataType>, data: &[u8]) -> Result<String> {
    let mismatch = |n: usize| HwError::Parse {
        what: format!("{} bytes as {ty:?}", data.len()),
        message: format!("the type has {n} bytes"),
    };
    let fixed = |n: usize| -> Result<[u8; 8]> {
        if data.len() != n {
            return Err(mismatch(n));
        }
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(data);
        Ok(b)
    };
    Ok(match ty {
        Some(DataType::U8) => fixed(1)?[0].to_string(),
        Some(DataType::U16) => {
            u16::from_le_bytes(fixed(2)?[..2].try_into().unwrap_or_default()).to_string()
        }
        Some(DataType::U32) => {
            u32::from_le_bytes(fixed(4)?[..4].try_into().unwrap_or_default()).to_string()
        }
        Some(DataType::U64) => u64::from_le_bytes(fixed(8)?).to_string(),
        Some(DataType::I8) => (fixed(1)?[0] as i8).to_string(),
        Some(DataType::I16) => {
            i16::from_le_bytes(fixed(2)?[..2].try_into().unwrap_or_default()).to_string()
        }
        Some(DataType::I32) => {
            i32::from_le_bytes(fixed(4)?[..4].try_into().unwrap_or_default()).to_string()
        }
        Some(DataType::I64) => i64::from_le_bytes(fixed(8)?).to_string(),
        Some(DataType::F32) => {
            f32::from_le_bytes(fixed(4)?[..4].try_into().unwrap_or_default()).to_string()
        }
        Some(DataType::Str) => String::from_utf8_lossy(data).into_owned(),
        Some(DataType::Hex) => to_hex(data),
        None => match data.len() {
            1 | 2 | 4 | 8 => {
                let mut b = [0u8; 8];
                b[..data.len()].copy_from_slice(data);
                let v = u64::from_le_bytes(b);
                format!("{v} (0x{v:0w$X})", w = 2 * data.len())
            }
            _ if !data.is_empty() && data.iter().all(|b| b.is_ascii_graphic() || *b == b' ') => {
                String::from_utf8_lossy(data).into_owned()
            }
            _ => to_hex(data),
        },
    })
}

/// Bytes as upper-case hex, no separators.
pub fn to_hex(data: &[u8]) -> String {
    use std::fmt::Write as _;
    data.iter()
        .fold(String::with_capacity(2 * data.len()), |mut s, b| {
            let _ = write!(s, "{b:02X}");
            s
        })
}

/// Parses `0x1018:1`, `0x6040`, `4096:0` into (index, sub).
pub fn parse_object(s: &str) -> Result<(u16, u8)> {
    let bad = || HwError::Parse {
        what: format!("object {s:?}"),
        message: "expected INDEX[:SUB], e.g. 0x1018:1".into(),
    };
    let (i, sub) = s.split_once(':').map_or((s, "0"), |(a, b)| (a, b));
    let index = parse_int(i)
        .and_then(|v| u16::try_from(v).ok())
        .ok_or_else(bad)?;
    let sub = parse_int(sub)
        .and_then(|v| u8::try_from(v).ok())
        .ok_or_else(bad)?;
    Ok((index, sub))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn known_encodings() {
        assert_eq!(encode(DataType::U16, "0x1234").unwrap(), vec![0x34, 0x12]);
        assert_eq!(encode(DataType::I16, "-2").unwrap(), vec![0xFE, 0xFF]);
        assert!(encode(DataType::U8, "256").is_err());
        assert!(
            encode(DataType::I8, "x")
                .unwrap_err()
                .to_string()
                .contains("\"x\"")
        );
        assert_eq!(encode(DataType::Hex, "de ad").unwrap(), vec![0xDE, 0xAD]);
        assert_eq!(
            format(None, &[0x92, 0x01, 0x02, 0x00]).unwrap(),
            "131474 (0x00020192)"
        );
        assert_eq!(format(None, b"caster").unwrap(), "caster");
        assert!(format(Some(DataType::U32), &[1]).is_err());
        assert_eq!(parse_object("0x1018:1").unwrap(), (0x1018, 1));
        assert_eq!(parse_object("0x6040").unwrap(), (0x6040, 0));
        assert!(parse_object("0x10000").is_err());
        assert!(parse_object("0x1018:256").is_err());
    }

    proptest! {
        #[test]
        fn integers_round_trip(v in any::<i32>(), u in any::<u32>()) {
            let b = encode(DataType::I32, &v.to_string()).unwrap();
            prop_assert_eq!(format(Some(DataType::I32), &b).unwrap(), v.to_string());
            let b = encode(DataType::U32, &format!("{u:#x}")).unwrap();
            prop_assert_eq!(format(Some(DataType::U32), &b).unwrap(), u.to_string());
        }
    }
}
