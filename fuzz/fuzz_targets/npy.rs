//! NumPy .npy.
#![no_main]

use std::path::Path;

use axel_terrain::{DemFormat, read_raster_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = read_raster_bytes(data, DemFormat::Npy, Path::new("fuzz.npy"));
});
