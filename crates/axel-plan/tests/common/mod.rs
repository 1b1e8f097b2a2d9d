pub mod boulder_field;
