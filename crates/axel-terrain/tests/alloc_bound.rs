//! Allocation stays bounded by the file: headers that claim 10^12 cells (above the point
//! limit), or 1.6 × 10^9 cells (under it, but far beyond the bytes the file holds), fail
//! before anything the size of the grid is allocated. A counting global allocator measures
//! the peak of live heap bytes during each read; one test function, so no other test's
//! allocations run beside it.
#![allow(
    unsafe_code,
    reason = "a global allocator that counts is unsafe by signature"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use axel_terrain::{DemFormat, TerrainError, read_dem_bytes};

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to `System`, only adding atomic counters.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is passed on unchanged.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A classic little-endian TIFF header whose one strip claims a `w` × `h` f32 image.
fn tiff(w: u32, h: u32) -> Vec<u8> {
    let entries: [(u16, u16, u32, u32); 9] = [
        (256, 4, 1, w),
        (257, 4, 1, h),
        (258, 3, 1, 32),
        (259, 3, 1, 1),
        (262, 3, 1, 1),
        (273, 4, 1, 8),
        (277, 3, 1, 1),
        (278, 4, 1, h),
        (279, 4, 1, 16),
    ];
    let mut b = b"II*\0".to_vec();
    b.extend_from_slice(&24u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 16]); // the "strip"
    b.extend_from_slice(&(entries.len() as u16 + 1).to_le_bytes());
    for (tag, ty, n, v) in entries {
        b.extend_from_slice(&tag.to_le_bytes());
        b.extend_from_slice(&ty.to_le_bytes());
        b.extend_from_slice(&n.to_le_bytes());
        b.extend_from_slice(&v.to_le_bytes());
    }
    // SampleFormat = IEEE float.
    b.extend_from_slice(&339u16.to_le_bytes());
    b.extend_from_slice(&3u16.to_le_bytes());
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&3u32.to_le_bytes());
    b.extend_from_slice(&0u32.to_le_bytes());
    b
}

fn npy(w: u64, h: u64) -> Vec<u8> {
    let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({h}, {w}), }}");
    let mut header = dict.into_bytes();
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(b' ');
    }
    header.push(b'\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(header.len() as u16).to_le_bytes());
    b.extend_from_slice(&header);
    b.extend_from_slice(&[0u8; 64]);
    b
}

fn asc(w: u64, h: u64) -> Vec<u8> {
    format!("ncols {w}\nnrows {h}\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3 4\n").into_bytes()
}

fn pds3(w: u64, h: u64) -> Vec<u8> {
    let mut b = format!(
        "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 512\r\n\
         LABEL_RECORDS = 1\r\n^IMAGE = 2\r\nOBJECT = IMAGE\r\n LINES = {h}\r\n\
         LINE_SAMPLES = {w}\r\n SAMPLE_TYPE = PC_REAL\r\n SAMPLE_BITS = 32\r\n\
         END_OBJECT = IMAGE\r\nEND\r\n"
    )
    .into_bytes();
    b.resize(512 + 64, b' ');
    b
}

#[test]
fn absurd_headers_fail_before_allocating_the_grid() {
    // (10^6)^2 = 10^12 cells: above Dem::MAX_POINTS. 40000^2 = 1.6e9 cells (6.4 GB of f32):
    // under it, so only the file's length can refuse it.
    for (w, h) in [(1_000_000u64, 1_000_000u64), (40_000, 40_000)] {
        let files: [(&str, DemFormat, Vec<u8>); 4] = [
            ("claims.tif", DemFormat::GeoTiff, tiff(w as u32, h as u32)),
            ("claims.npy", DemFormat::Npy, npy(w, h)),
            ("claims.asc", DemFormat::EsriAscii, asc(w, h)),
            ("claims.img", DemFormat::Pds3, pds3(w, h)),
        ];
        for (name, format, bytes) in files {
            let before = LIVE.load(Ordering::Relaxed);
            PEAK.store(before, Ordering::Relaxed);
            let result = read_dem_bytes(&bytes, format, Path::new(name));
            let peak = PEAK.load(Ordering::Relaxed) - before;
            let err: TerrainError = match result {
                Ok(dem) => panic!(
                    "{name} ({w} x {h}) read as {} x {}",
                    dem.width(),
                    dem.height()
                ),
                Err(e) => e,
            };
            assert!(err.to_string().contains(name), "{name}: {err}");
            // A few kB of parsing, never a grid: 1 MiB is 4e-6 of the smallest claim.
            assert!(
                peak < 1 << 20,
                "{name} ({w} x {h}): {peak} bytes allocated ({err})"
            );
        }
    }
}
