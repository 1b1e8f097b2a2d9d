//! ESRI ASCII grid: the whole read, and a window read (what `--window` does)
//! checked against the whole read cut to the same window.
#![no_main]

use std::path::Path;

use axel_terrain::{DemFormat, Raster, read_raster_bytes, read_text_or_npy_window_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.asc");
    let whole = read_raster_bytes(data, DemFormat::EsriAscii, path);
    // A window chosen by the input's last bytes.
    let k = |i: usize| usize::from(data.len().checked_sub(i + 1).map_or(0, |j| data[j]));
    let Ok(Raster::Metric(dem)) = whole else {
        let _ =
            read_text_or_npy_window_bytes(data, DemFormat::EsriAscii, [0, k(0), 1, 1 + k(1)], path);
        return;
    };
    let (w, h) = (dem.width(), dem.height());
    let (c0, r0) = (k(0) % w, k(1) % h);
    let win = [c0, r0, 1 + k(2) % (w - c0), 1 + k(3) % (h - r0)];
    let Ok((Raster::Metric(got), _)) =
        read_text_or_npy_window_bytes(data, DemFormat::EsriAscii, win, path)
    else {
        panic!("the whole file reads but its window {win:?} does not");
    };
    let cut = dem.window(win[0], win[1], win[2], win[3]).unwrap();
    assert_eq!((got.width(), got.height()), (cut.width(), cut.height()));
    assert_eq!(
        got.origin_m().map(f64::to_bits),
        cut.origin_m().map(f64::to_bits)
    );
    for r in 0..cut.height() {
        for c in 0..cut.width() {
            assert_eq!(got.is_valid(c, r), cut.is_valid(c, r));
            if cut.is_valid(c, r) {
                let i = r * cut.width() + c;
                assert_eq!(got.heights()[i].to_bits(), cut.heights()[i].to_bits());
            }
        }
    }
});
