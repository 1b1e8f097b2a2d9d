//! Windows of ESRI ASCII and `.npy` files read without the whole file, against the whole
//! read cut with [`Dem::window`] (the independent truth), and the bytes they read.

use proptest::prelude::*;

use super::*;

/// Whole read, then cut.
fn truth(path: &Path, win: [usize; 4]) -> Dem {
    let Raster::Metric(d) = read_raster(path).unwrap() else {
        panic!("metric")
    };
    d.window(win[0], win[1], win[2], win[3]).unwrap()
}

/// Same cells, holes, heights (bit for bit where valid), origin, cell and frame.
fn assert_same_dem(a: &Dem, b: &Dem) {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    assert_eq!(
        a.origin_m().map(f64::to_bits),
        b.origin_m().map(f64::to_bits)
    );
    assert_eq!((a.cell_x_m(), a.cell_y_m()), (b.cell_x_m(), b.cell_y_m()));
    assert_eq!(a.map_frame(), b.map_frame());
    for r in 0..a.height() {
        for c in 0..a.width() {
            assert_eq!(a.is_valid(c, r), b.is_valid(c, r), "hole at ({c}, {r})");
            if a.is_valid(c, r) {
                let i = r * a.width() + c;
                assert_eq!(a.heights()[i].to_bits(), b.heights()[i].to_bits());
            }
        }
    }
}

fn sample_dem(w: usize, h: usize, seed: u64) -> Dem {
    let heights: Vec<f32> = (0..w * h)
        .map(|i| ((i as u64).wrapping_mul(seed | 1) % 1000) as f32 * 0.37 - 100.0)
        .collect();
    let mask: Vec<bool> = (0..w * h)
        .map(|i| (i as u64).wrapping_add(seed).is_multiple_of(13))
        .collect();
    Dem::with_nodata(w, h, 2.0, 2.0, heights, Some(mask))
        .unwrap()
        .with_origin([500.0, -9000.0])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn asc_and_npy_windows_equal_the_whole_read_cut(
        w in 1usize..30,
        h in 1usize..30,
        seed in any::<u64>(),
        a in any::<prop::sample::Index>(),
        b in any::<prop::sample::Index>(),
        c in any::<prop::sample::Index>(),
        d in any::<prop::sample::Index>(),
    ) {
        let dem = sample_dem(w, h, seed);
        let dir = tempfile::tempdir().unwrap();
        let (c0, r0) = (a.index(w), b.index(h));
        let win = [c0, r0, 1 + c.index(w - c0), 1 + d.index(h - r0)];
        for name in ["g.asc", "g.npy"] {
            let path = dir.path().join(name);
            write_dem(&dem, &path).unwrap();
            let (r, n) = if name.ends_with("asc") {
                asc::read_window_path(&path, &|_| Ok(Some(win))).unwrap()
            } else {
                npy::read_window_path(&path, &|_| Ok(Some(win))).unwrap()
            };
            let Raster::Metric(got) = r else { panic!("metric") };
            assert_same_dem(&got, &truth(&path, win));
            let file = std::fs::metadata(&path).unwrap().len();
            prop_assert!(n <= file);
            if win[1] + win[3] < h {
                prop_assert!(n < file, "{name}: read {n} of {file} bytes");
            }
        }
    }
}

#[test]
fn a_window_of_a_big_text_grid_reads_only_up_to_its_rows() {
    let dem = sample_dem(200, 400, 7);
    let dir = tempfile::tempdir().unwrap();
    for name in ["big.asc", "big.npy"] {
        let path = dir.path().join(name);
        write_dem(&dem, &path).unwrap();
        // A map window over the top 10 % of the rows (northings near the top edge), in the
        // file's own placement (a .npy has none: origin 0, cells of 1 m).
        let file_dem = read_dem(&path).unwrap();
        let [x0, y0] = file_dem.origin_m();
        let cell = file_dem.cell_y_m();
        let window = [x0, -(y0 + 39.0 * cell), x0 + 50.0 * cell, -y0];
        let dem = &file_dem;
        let loaded = load_dem(
            &path,
            &LoadOptions {
                window: Some(window),
                ..LoadOptions::default()
            },
        )
        .unwrap();
        let cells = map_window_cells(dem, window).unwrap();
        assert_same_dem(&loaded.dem, &truth(&path, cells));
        assert!(
            loaded.bytes_read * 5 < loaded.file_bytes,
            "{name}: read {} of {} bytes",
            loaded.bytes_read,
            loaded.file_bytes
        );
    }
}

#[test]
fn bad_values_in_and_before_a_window_name_the_cell_or_the_count() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.asc");
    std::fs::write(
        &path,
        "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 x 6\n7 8\n",
    )
    .unwrap();
    let e = asc::read_window_path(&path, &|_| Ok(Some([0, 1, 3, 1])))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.asc"), "{e}");
    let e = format!(
        "{:?}",
        asc::read_window_path(&path, &|_| Ok(Some([0, 1, 3, 1]))).unwrap_err()
    );
    assert!(e.contains("row 1, column 1"), "{e}");
    // The window's last row runs past the data: the count it found is named.
    let e = asc::read_window_path(&path, &|_| Ok(Some([2, 2, 1, 1])))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.asc") && e.contains("holds 8"), "{e}");
    // The row above the window is never parsed.
    let (r, _) = asc::read_window_path(&path, &|_| Ok(Some([0, 0, 3, 1]))).unwrap();
    let Raster::Metric(d) = r else { panic!() };
    assert_eq!(d.heights(), &[1.0, 2.0, 3.0]);
    // Out of range and truncated .npy.
    assert!(asc::read_window_path(&path, &|_| Ok(Some([1, 0, 3, 1]))).is_err());
    let npy = dir.path().join("t.npy");
    write_dem(&sample_dem(4, 4, 1), &npy).unwrap();
    let bytes = std::fs::read(&npy).unwrap();
    std::fs::write(&npy, &bytes[..bytes.len() - 3]).unwrap();
    let e = npy::read_window_path(&npy, &|_| Ok(Some([0, 0, 1, 1])))
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.npy"), "{e}");
}
