pub mod cdt;
pub mod geometry;
