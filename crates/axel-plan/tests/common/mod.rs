pub mod boulder_field;
pub mod geometry;
