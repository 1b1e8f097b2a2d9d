//! The tiled writer: uncompressed f32 tiles in a classic TIFF written by hand (the `tiff`
//! crate writes strips only), so that windows of wide mosaics read only their tiles.
//!
//! May touch: the file it is given.

use std::path::Path;

use super::FORMAT;
use super::write::check_tiff_dims;
use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::formats::{map_centre0, pick_nodata};
use crate::georef::MapFrame;

/// Writes `dem` as an uncompressed, tiled single-band f32 `GeoTIFF` (classic TIFF, so at
/// most 4 GiB) with tiles of `tile` × `tile` cells (a multiple of 16), north-up
/// georeference as [`super::write_geotiff`]. The `tiff` crate writes only strips; tiles let a
/// window of a wide mosaic be read without its full rows.
///
/// Long (about 140 lines) on purpose: it writes one classic TIFF by hand — the tile data, then
/// the IFD's entries in tag order with their out-of-line values placed behind it — and each
/// entry's offset depends on the ones written before it.
pub fn write_geotiff_tiled(dem: &Dem, path: &Path, tile: usize) -> Result<()> {
    use std::io::Write;
    let cannot = |reason: String| TerrainError::CannotWrite {
        path: path.to_path_buf(),
        format: FORMAT,
        reason,
    };
    if tile == 0 || !tile.is_multiple_of(16) {
        return Err(cannot(format!(
            "tile size {tile} is not a positive multiple of 16"
        )));
    }
    if !matches!(dem.map_frame(), MapFrame::Affine(f) if f.is_north_up()) {
        return Err(cannot("tiled writing keeps north-up grids only".to_owned()));
    }
    check_tiff_dims(dem, path)?;
    let (w, h) = (dem.width(), dem.height());
    let (across, down) = (w.div_ceil(tile), h.div_ceil(tile));
    let n = across * down;
    let tile_bytes = tile * tile * 4;
    let data_bytes = (n as u64) * tile_bytes as u64;
    if data_bytes + 4096 + 8 * n as u64 > u64::from(u32::MAX) {
        return Err(cannot(
            "larger than 4 GiB: classic TIFF offsets overflow".to_owned(),
        ));
    }
    let nodata = pick_nodata(dem);
    let file = std::fs::File::create(path).map_err(|source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    // Header; the IFD follows the tile data.
    let ifd_at = 8 + data_bytes;
    out.write_all(b"II*\0").map_err(io)?;
    out.write_all(&(ifd_at as u32).to_le_bytes()).map_err(io)?;
    let mut buf = vec![0u8; tile_bytes];
    let mask = dem.nodata_mask();
    for tr in 0..down {
        for tc in 0..across {
            buf.fill(0);
            for r in tr * tile..((tr + 1) * tile).min(h) {
                for c in tc * tile..((tc + 1) * tile).min(w) {
                    let i = r * w + c;
                    let v = match (nodata, mask) {
                        (Some(nd), Some(m)) if m[i] => nd,
                        _ => dem.heights()[i],
                    };
                    let k = ((r - tr * tile) * tile + (c - tc * tile)) * 4;
                    buf[k..k + 4].copy_from_slice(&v.to_le_bytes());
                }
            }
            out.write_all(&buf).map_err(io)?;
        }
    }
    // Out-of-line values after the IFD.
    let (sx, sy) = (dem.cell_x_m(), dem.cell_y_m());
    let (easting, northing) = map_centre0(dem);
    let scale = [sx, sy, 0.0];
    let tie = [0.0, 0.0, 0.0, easting - 0.5 * sx, northing + 0.5 * sy, 0.0];
    // The same GeoKeys as the strip writer (the EPSG code and the CRS's name included).
    let tags = super::write::geo_keys(dem);
    let ascii_text = (!tags.ascii.is_empty()).then(|| format!("{}\0", tags.ascii));
    let nd_text = nodata.map(|v| format!("{}\0", f64::from(v)));
    let entries = 15
        + usize::from(!tags.doubles.is_empty())
        + usize::from(ascii_text.is_some())
        + usize::from(nd_text.is_some());
    let mut extra_at = ifd_at + 2 + 12 * entries as u64 + 4;
    let mut extra: Vec<u8> = Vec::new();
    let mut ifd: Vec<u8> = Vec::new();
    ifd.extend_from_slice(&(entries as u16).to_le_bytes());
    let mut entry = |tag: u16, ty: u16, count: u32, inline: Option<u32>, bytes: &[u8]| {
        ifd.extend_from_slice(&tag.to_le_bytes());
        ifd.extend_from_slice(&ty.to_le_bytes());
        ifd.extend_from_slice(&count.to_le_bytes());
        if let Some(v) = inline {
            ifd.extend_from_slice(&v.to_le_bytes());
        } else {
            ifd.extend_from_slice(&(extra_at as u32).to_le_bytes());
            extra.extend_from_slice(bytes);
            extra_at += bytes.len() as u64;
            if extra.len() % 2 == 1 {
                extra.push(0);
                extra_at += 1;
            }
        }
    };
    let (short, long, double, ascii) = (3u16, 4u16, 12u16, 2u16);
    let offsets: Vec<u8> = (0..n)
        .flat_map(|i| ((8 + i * tile_bytes) as u32).to_le_bytes())
        .collect();
    let counts: Vec<u8> = (0..n)
        .flat_map(|_| (tile_bytes as u32).to_le_bytes())
        .collect();
    let f64s = |v: &[f64]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    let u16s: Vec<u8> = tags.keys.iter().flat_map(|x| x.to_le_bytes()).collect();
    entry(256, long, 1, Some(w as u32), &[]);
    entry(257, long, 1, Some(h as u32), &[]);
    entry(258, short, 1, Some(32), &[]);
    entry(259, short, 1, Some(1), &[]);
    entry(262, short, 1, Some(1), &[]);
    entry(277, short, 1, Some(1), &[]);
    entry(284, short, 1, Some(1), &[]);
    entry(322, long, 1, Some(tile as u32), &[]);
    entry(323, long, 1, Some(tile as u32), &[]);
    if n == 1 {
        entry(324, long, 1, Some(8), &[]);
        entry(325, long, 1, Some(tile_bytes as u32), &[]);
    } else {
        entry(324, long, n as u32, None, &offsets);
        entry(325, long, n as u32, None, &counts);
    }
    entry(339, short, 1, Some(3), &[]);
    entry(33550, double, 3, None, &f64s(&scale));
    entry(33922, double, 6, None, &f64s(&tie));
    entry(34735, short, tags.keys.len() as u32, None, &u16s);
    if !tags.doubles.is_empty() {
        entry(
            34736,
            double,
            tags.doubles.len() as u32,
            None,
            &f64s(&tags.doubles),
        );
    }
    if let Some(t) = &ascii_text {
        entry(34737, ascii, t.len() as u32, None, t.as_bytes());
    }
    if let Some(t) = &nd_text {
        entry(42113, ascii, t.len() as u32, None, t.as_bytes());
    }
    ifd.extend_from_slice(&0u32.to_le_bytes());
    out.write_all(&ifd).map_err(io)?;
    out.write_all(&extra).map_err(io)?;
    out.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::Raster;
    use crate::formats::geotiff::read::{read, read_window_file};
    use crate::formats::geotiff::test_support::same;

    #[test]
    fn tiled_writer_round_trips_and_windows_read_few_tiles() {
        let mut heights: Vec<f32> = (0..300 * 200).map(|i| (i % 977) as f32 * 0.5).collect();
        heights[5] = f32::NAN;
        let mut mask = vec![false; heights.len()];
        mask[5] = true;
        let dem = Dem::with_nodata(300, 200, 2.0, 2.0, heights, Some(mask))
            .unwrap()
            .with_origin([1000.0, -9000.0]);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("tiled.tif");
        write_geotiff_tiled(&dem, &p, 32).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let Raster::Metric(back) = read(&bytes, &p).unwrap() else {
            panic!("metric")
        };
        assert!(same(&back, &dem));
        // A 40 x 30 window inside one or four tiles reads a small share of the file.
        let (win, n) = read_window_file(&p, &|_| Ok(Some([100, 70, 40, 30]))).unwrap();
        let Raster::Metric(win) = win else { panic!() };
        assert!(same(&win, &dem.window(100, 70, 40, 30).unwrap()));
        let tile = 32 * 32 * 4;
        assert!(
            n <= 4 * tile as u64 + 8192,
            "read {n} of {} bytes",
            bytes.len()
        );
        let (_, whole) = read_window_file(&p, &|_| Ok(None)).unwrap();
        // Uncompressed edge tiles are read without their padding.
        assert!(
            whole >= 300 * 200 * 4,
            "whole read {whole}, window {n}, file {}",
            bytes.len()
        );
    }
}
