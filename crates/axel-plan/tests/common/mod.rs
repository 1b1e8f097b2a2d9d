pub mod boulder_field;
#[path = "../../../axel-geom/tests/common/geometry.rs"]
pub mod geometry;
