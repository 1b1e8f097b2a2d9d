//! The detection picture, in the manner of Fig. 4.16: the whole mapped wall as an overview
//! (obstacle-free light, positive and negative obstacles in the palette's two colours; any
//! obstacle cell in a pixel's footprint shows, so small ones do not vanish at the overview's
//! scale), beside it an inset of its first rows at a readable scale (its place outlined on the
//! overview), axes in metres on both (a georeferenced DEM's easting and northing, its CRS
//! named, as plan.png's; else the DEM frame, named), a scale bar, a legend with each class's
//! count, and a title naming the DEM and the detection's parameters. PNG or SVG.
//!
//! Entry points: [`detection_png`], [`detection_svg`], [`write_detection_figure`]. May touch:
//! [`super::figure`], [`super::chart`], [`super::palette`], [`super::shown_frame`],
//! axel-terrain's obstacle map (read only), the file named by the caller.

use axel_terrain::{ObstacleClass, ObstacleMap};

use super::chart::{self, Legend, MapView};
use super::figure::{Align, Figure};
use super::palette;
use super::shown_frame::ShownFrame;
use crate::error::{PlanError, Result};

/// Overview height and width limits, pixels.
const OVERVIEW_PX: (f64, f64) = (1500.0, 260.0);
/// Inset limits, pixels.
const INSET_PX: (f64, f64) = (1500.0, 700.0);

fn raster(map: &ObstacleMap, view: &MapView) -> (Vec<u8>, [bool; 2]) {
    let [ox, oy] = map.origin_m();
    let [cx, cy] = map.cell_m();
    let free = palette::layer("free").rgb;
    let (pos, neg) = (palette::layer("positive"), palette::layer("negative"));
    let (w, h) = (map.width() as i64, map.height() as i64);
    let mut seen = [false; 2];
    let mut rgb = vec![255u8; 3 * view.pw * view.ph];
    for j in 0..view.ph {
        for i in 0..view.pw {
            // The cells under this pixel: [c0, c1) × [r0, r1).
            let a = view.metres(i, j);
            let half = 0.5 / view.scale;
            let c0 = ((a[0] - half - ox) / cx + 0.5).floor() as i64;
            let c1 = (((a[0] + half - ox) / cx + 0.5).floor() as i64).max(c0 + 1);
            let r0 = ((a[1] - half - oy) / cy + 0.5).floor() as i64;
            let r1 = (((a[1] + half - oy) / cy + 0.5).floor() as i64).max(r0 + 1);
            if c1 <= 0 || r1 <= 0 || c0 >= w || r0 >= h {
                continue;
            }
            let mut class = None;
            'cells: for r in r0.max(0)..r1.min(h) {
                for c in c0.max(0)..c1.min(w) {
                    let id = map.label(c as usize, r as usize).unwrap_or(0);
                    if let Some(o) = map.obstacle(id) {
                        class = Some(o.class);
                        if o.class == ObstacleClass::Positive {
                            break 'cells;
                        }
                    }
                }
            }
            let c = match class {
                Some(ObstacleClass::Positive) => {
                    seen[0] = true;
                    pos.rgb
                }
                Some(ObstacleClass::Negative) => {
                    seen[1] = true;
                    neg.rgb
                }
                None => free,
            };
            let k = 3 * (j * view.pw + i);
            rgb[k..k + 3].copy_from_slice(&c);
        }
    }
    (rgb, seen)
}

fn detection_figure(
    map: &ObstacleMap,
    shown: &ShownFrame,
    title: &str,
    subtitle: &str,
) -> Result<Figure> {
    let [ox, oy] = map.origin_m();
    let [cx, cy] = map.cell_m();
    let (x0, y0) = (ox - 0.5 * cx, oy - 0.5 * cy);
    let (wm, hm) = (map.width() as f64 * cx, map.height() as f64 * cy);
    if !(wm > 0.0 && hm > 0.0) {
        return Err(PlanError::InvalidParameter {
            name: "obstacle map",
            value: wm * hm,
            reason: "must have cells to draw",
        });
    }
    let to_map = |p: [f64; 2]| shown.shown(p);
    let axis_map = shown.axis_map(&to_map);
    let s_over = (OVERVIEW_PX.0 / hm).min(OVERVIEW_PX.1 / wm);
    let mut over = MapView {
        left: 90.0,
        top: 90.0,
        x0,
        y0,
        scale: s_over,
        pw: ((wm * s_over).ceil() as usize).max(1),
        ph: ((hm * s_over).ceil() as usize).max(1),
    };
    // The inset: the first rows, as tall as 1.4 widths (the whole map when it is short).
    over.left = over.left_for_labels(axis_map.as_ref(), 90.0);
    let inset_h = hm.min(1.4 * wm);
    let s_in = (INSET_PX.0 / inset_h).min(INSET_PX.1 / wm);
    let mut inset = MapView {
        left: 0.0,
        top: 90.0,
        x0,
        y0,
        scale: s_in,
        pw: ((wm * s_in).ceil() as usize).max(1),
        ph: ((inset_h * s_in).ceil() as usize).max(1),
    };
    // Room for the inset's tick labels (the overview's bottom axis name too).
    inset.left = over.right() + 20.0 + inset.left_for_labels(axis_map.as_ref(), 90.0);
    let w = inset.right() + 340.0;
    let h = over.bottom().max(inset.bottom()) + 70.0;
    let mut fig = Figure::new(w as usize, h.max(600.0) as usize, palette::BACKGROUND);
    let mut seen = [false; 2];
    for v in [&over, &inset] {
        let (rgb, s) = raster(map, v);
        seen = [seen[0] || s[0], seen[1] || s[1]];
        fig.layer(Some("free"));
        fig.raster(v.left, v.top, v.pw, v.ph, rgb);
    }
    for (key, s) in ["positive", "negative"].into_iter().zip(seen) {
        if s {
            fig.mark_drawn(key);
        }
    }
    // The inset's place on the overview.
    fig.layer(None);
    let (a, b) = (over.px([x0, y0]), over.px([x0 + wm, y0 + inset_h]));
    fig.stroke(
        vec![
            [a[0], a[1]],
            [b[0], a[1]],
            [b[0], b[1]],
            [a[0], b[1]],
            [a[0], a[1]],
        ],
        [200, 0, 0],
        2.0,
        None,
    );
    if let Some(m) = &axis_map {
        over.axes_map(&mut fig, m);
        inset.axes_map_named(&mut fig, m, false);
    } else {
        over.axes(&mut fig, "x (m)", "y down the slope (m)");
        inset.axes(&mut fig, "x across the slope (m)", "");
    }
    // The inset's rows: by northing on a north-up map, else by the DEM frame's y.
    let (y_first, y_last) = (oy, oy + inset_h - cy);
    let rows = match shown.map() {
        Some(f) if f.is_north_up() => format!(
            "N {:.0} to {:.0} m",
            to_map([ox, y_first])[1],
            to_map([ox, y_last])[1]
        ),
        Some(_) => format!("y = {y_first:.0} to {y_last:.0} m (DEM frame)"),
        None => format!("y = {y_first:.0} to {y_last:.0} m"),
    };
    fig.text_bold(
        [inset.left, inset.top - 10.0],
        &format!("inset: rows {rows}"),
        chart::TEXT_PX,
        [200, 0, 0],
        Align::Start,
    );
    chart::title(&mut fig, 12.0, title, subtitle);
    let mut lg = Legend {
        x: inset.right() + 24.0,
        y: inset.top,
    };
    lg.heading(&mut fig, "legend");
    lg.area(&mut fig, "free", Some("obstacle-free"));
    let count = |c| map.obstacles().iter().filter(|o| o.class == c).count();
    lg.area(
        &mut fig,
        "positive",
        Some(&format!(
            "positive obstacle ({})",
            count(ObstacleClass::Positive)
        )),
    );
    lg.area(
        &mut fig,
        "negative",
        Some(&format!(
            "negative obstacle ({})",
            count(ObstacleClass::Negative)
        )),
    );
    lg.gap(8.0);
    lg.note(&mut fig, "red frame: the inset's rows", chart::SMALL_PX);
    lg.gap(8.0);
    inset.scale_bar(&mut fig, lg.x, lg.y);
    Ok(fig)
}

/// The detection picture as PNG bytes, its axes in `shown` ([`ShownFrame::of`] the DEM).
pub fn detection_png(
    map: &ObstacleMap,
    shown: &ShownFrame,
    title: &str,
    subtitle: &str,
) -> Result<Vec<u8>> {
    detection_figure(map, shown, title, subtitle)?.png()
}

/// The detection picture as SVG, its axes in `shown`.
pub fn detection_svg(
    map: &ObstacleMap,
    shown: &ShownFrame,
    title: &str,
    subtitle: &str,
) -> Result<String> {
    detection_figure(map, shown, title, subtitle)?.svg()
}

/// Writes the detection picture to `path`: SVG where it ends in `.svg`, else PNG; its axes
/// in `shown`.
pub fn write_detection_figure(
    map: &ObstacleMap,
    shown: &ShownFrame,
    title: &str,
    subtitle: &str,
    path: &std::path::Path,
) -> Result<()> {
    let bytes = if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        detection_svg(map, shown, title, subtitle)?.into_bytes()
    } else {
        detection_png(map, shown, title, subtitle)?
    };
    std::fs::write(path, bytes).map_err(|source| PlanError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use axel_terrain::{Dem, DetectionParams, PlaneParams, TerrainModel, detect_obstacles};

    #[test]
    fn both_classes_are_drawn_and_named_with_their_counts() {
        let t = 30f64.to_radians().tan();
        let dem = Dem::from_fn(100, 300, 1.0, 1.0, |x, y| {
            let rock = (20.0..=26.0).contains(&x) && (40.0..=46.0).contains(&y);
            let pit = (x - 70.0).hypot(y - 150.0) < 6.0;
            -y * t
                + if rock { 2.0 } else { 0.0 }
                + if pit {
                    -(6.0 - (x - 70.0).hypot(y - 150.0))
                } else {
                    0.0
                }
        })
        .unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let map = detect_obstacles(&dem, &model, &DetectionParams::default()).unwrap();
        let fig = super::detection_figure(&map, &super::ShownFrame::of(&dem), "t", "s").unwrap();
        for key in fig.layers_drawn() {
            assert!(fig.legend().contains(&key), "{key} not in the legend");
        }
        let svg = fig.svg().unwrap();
        let pos = map
            .obstacles()
            .iter()
            .filter(|o| o.class == axel_terrain::ObstacleClass::Positive)
            .count();
        assert!(pos > 0, "the rock is found");
        assert!(svg.contains(&format!("positive obstacle ({pos})")));
        // Without a map, the DEM frame's y names the inset's rows.
        assert!(svg.contains("inset: rows y = 0 to 139 m"), "{svg:.300}");

        // The same wall on a UTM map (first cell's centre at E 400000.5, N 4999999): the
        // axes in easting and northing with the CRS, the inset's rows by northing, no DEM-frame
        // y (minus the northing) anywhere.
        let on_map = dem
            .clone()
            .with_origin([400_000.5, -4_999_999.0])
            .with_crs_epsg(Some(32618));
        let fig =
            super::detection_figure(&map_on(&on_map), &super::ShownFrame::of(&on_map), "t", "s")
                .unwrap();
        let svg = fig.svg().unwrap();
        assert!(svg.contains("northing (m)"), "no northing axis");
        assert!(svg.contains("EPSG:32618"), "the CRS is not named");
        assert!(
            svg.contains("inset: rows N 4999999 to 4999860 m"),
            "inset label in {}",
            &svg[svg.find("inset:").unwrap_or(0)..][..60]
        );
        assert!(!svg.contains(">-4999"), "a DEM-frame y is shown");
    }

    fn map_on(dem: &Dem) -> axel_terrain::ObstacleMap {
        let model = TerrainModel::new(dem, &PlaneParams::default()).unwrap();
        detect_obstacles(dem, &model, &DetectionParams::default()).unwrap()
    }
}
