//! GeoTIFF: the whole-file reader, and the windowed reader (only some strips/tiles) on a
//! window chosen by the input's first bytes. Any input: an error or a DEM, never a panic.
#![no_main]

use std::path::Path;

use axel_terrain::{DemFormat, read_geotiff_window_bytes, read_raster_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.tif");
    let _ = read_raster_bytes(data, DemFormat::GeoTiff, path);
    if data.len() > 4 {
        let w = [
            usize::from(data[0] & 7),
            usize::from(data[1] & 7),
            usize::from(data[2] & 15) + 1,
            usize::from(data[3] & 15) + 1,
        ];
        let _ = read_geotiff_window_bytes(&data[4..], w, path);
    }
});
