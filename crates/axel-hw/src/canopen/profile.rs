//! Axel's own device profile: the manufacturer-area objects (0x2000–0x5FFF) of its load
//! cell and of the DuAxel anchor node, which the master maps into PDOs and the simulated
//! nodes serve. Load cell 0x2100:01 raw counts (i32); anchor 0x2200:01 displacement along
//! its slope (µm, i32), 0x2200:02 holding capacity (0.1 N, u32).
//!
//! May touch: nothing (addresses only).

/// Raw load-cell counts object (i32).
pub const LOAD_CELL_RAW: (u16, u8) = (0x2100, 1);
/// Anchor displacement object (µm along its slope, down-slope positive, i32).
pub const ANCHOR_DISPLACEMENT: (u16, u8) = (0x2200, 1);
/// Anchor holding-capacity object (0.1 N, u32).
pub const ANCHOR_CAPACITY: (u16, u8) = (0x2200, 2);
