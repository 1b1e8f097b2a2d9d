//! Output helpers for the CLI and Python: flat arrays, GeoJSON (map frame) and a picture like Fig. 4.19.
//!
//! Entry points: [`sleeve_mesh`], [`geojson`], [`png_bytes`], [`svg_string`], [`write_png`].
//! May touch: axel-geom (BTM, sleeves, SHPs), [`super::figure`], [`super::chart`], [`super::palette`], [`super::plan_geojson`]'s ring
//! helpers, serde_json, png, the file named by the caller.

use axel_geom::{Btm, Shp, Side, Sleeve};
use axel_terrain::MapFrame;
use serde_json::{Value, json};

use super::chart::{self, Legend, MapView, SMALL_PX};
use super::figure::Figure;
use super::palette::{self, INK};
use super::plan_geojson::{map_line, map_ring, sleeve_polygons};
use crate::error::{PlanError, Result};

/// The triangles of a sleeve as flat arrays: its own vertex list and index triples into it.
pub fn sleeve_mesh(btm: &Btm, sleeve: &Sleeve) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let mut map = std::collections::HashMap::new();
    let mut pts = Vec::new();
    let mut tris = Vec::with_capacity(sleeve.triangles.len());
    for &t in &sleeve.triangles {
        let Some(tri) = btm.triangles().get(t as usize) else {
            continue;
        };
        tris.push(tri.map(|v| {
            *map.entry(v).or_insert_with(|| {
                pts.push(btm.points()[v as usize]);
                (pts.len() - 1) as u32
            })
        }));
    }
    (pts, tris)
}

/// GeoJSON FeatureCollection in the map coordinates of `frame` (the obstacles' and the DEM's
/// frame): the BTM's triangles when `with_btm`, each sleeve (a MultiPolygon of the union of
/// its triangles,
/// with its rank and SHP length) and each SHP (a LineString) with its intermediate anchors
/// (Points) and SHP edges.
pub fn geojson(
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    with_btm: bool,
    frame: &MapFrame,
) -> Result<Value> {
    let mut features = Vec::new();
    let tri_ring = |t: u32| map_ring(frame, &btm.tri_pts(t));
    if with_btm {
        for t in 0..btm.triangles().len() as u32 {
            features.push(
                json!({"type": "Feature", "properties": {"kind": "btm_triangle", "index": t},
                "geometry": {"type": "Polygon", "coordinates": [tri_ring(t)?]}}),
            );
        }
    }
    for (rank, s) in sleeves.iter().enumerate() {
        let tris: Vec<[[f64; 2]; 3]> = s
            .triangles
            .iter()
            .map(|&t| {
                let p = btm.tri_pts(t);
                [p[0], p[1], p[2]]
            })
            .collect();
        let polys = sleeve_polygons(frame, &tris)?;
        features.push(json!({"type": "Feature",
            "properties": {"kind": "sleeve", "rank": rank, "shp_length_m": s.shp_length_m, "triangles": s.triangles},
            "geometry": {"type": "MultiPolygon", "coordinates": polys}}));
    }
    for (rank, shp) in shps.iter().enumerate() {
        features.push(json!({"type": "Feature", "properties": {"kind": "shp", "rank": rank, "length_m": shp.length_m},
            "geometry": {"type": "LineString", "coordinates": map_line(frame, &shp.path)?}}));
        for (j, a) in shp.anchors.iter().enumerate() {
            let side = match a.side {
                Side::Left => "left",
                Side::Right => "right",
            };
            features.push(json!({"type": "Feature",
                "properties": {"kind": "anchor", "rank": rank, "index": j + 1, "hole": a.hole, "obstacle_id": a.obstacle_id, "side": side},
                "geometry": {"type": "Point", "coordinates": frame.dem_to_map(a.point)?}}));
        }
        for e in &shp.shp_edges {
            features.push(json!({"type": "Feature", "properties": {"kind": "shp_edge", "rank": rank, "anchor_index": e.anchor_index},
                "geometry": {"type": "LineString", "coordinates": map_line(frame, &[e.from, e.to])?}}));
        }
    }
    let mut doc = json!({"type": "FeatureCollection"});
    doc["features"] = Value::Array(features);
    Ok(doc)
}

/// A picture like Fig. 4.19 (y down the page), PNG bytes: the region's free triangles light,
/// its holes (obstacles) dark, the BTM's edges thin (when `draw_edges`), each sleeve filled in
/// its own colour (rank 0 on top) with its SHP in the same colour, the anchor and the goal as
/// markers, axes in metres, a scale bar, and a legend giving each sleeve's rank and SHP length;
/// `px_per_m` pixels per metre (plot ≤ 16384 px a side).
pub fn png_bytes(
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    px_per_m: f64,
    draw_edges: bool,
) -> Result<Vec<u8>> {
    sleeves_figure(btm, sleeves, shps, px_per_m, draw_edges)?.png()
}

/// The same picture as SVG.
pub fn svg_string(
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    px_per_m: f64,
    draw_edges: bool,
) -> Result<String> {
    sleeves_figure(btm, sleeves, shps, px_per_m, draw_edges)?.svg()
}

fn sleeves_figure(
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    px_per_m: f64,
    draw_edges: bool,
) -> Result<Figure> {
    if !(px_per_m.is_finite() && px_per_m > 0.0) {
        return Err(PlanError::InvalidParameter {
            name: "px_per_m",
            value: px_per_m,
            reason: "must be finite and > 0",
        });
    }
    let pts = btm.points();
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let pw = ((x1 - x0) * px_per_m).ceil() as usize + 1;
    let ph = ((y1 - y0) * px_per_m).ceil() as usize + 1;
    if pts.is_empty() || pw > 16384 || ph > 16384 {
        return Err(PlanError::InvalidParameter {
            name: "px_per_m",
            value: px_per_m,
            reason: "image larger than 16384 px a side",
        });
    }
    let view = MapView {
        left: 90.0,
        top: 90.0,
        x0,
        y0,
        scale: px_per_m,
        pw,
        ph,
    };
    let mut fig = Figure::new(pw + 90 + 400, (ph + 160).max(520), palette::BACKGROUND);
    let obstacle = palette::layer("obstacle");
    fig.layer(Some("obstacle"));
    fig.rect(
        view.left,
        view.top,
        view.right(),
        view.bottom(),
        obstacle.rgb,
    );
    let free = palette::layer("free");
    fig.layer(Some("free"));
    let tri = |t: u32| {
        btm.tri_pts(t)
            .iter()
            .map(|&p| view.px(p))
            .collect::<Vec<_>>()
    };
    fig.fill_many(
        (0..btm.triangles().len() as u32).map(tri).collect(),
        free.rgb,
        1.0,
    );
    let ramp_colours: Vec<_> = (0..sleeves.len()).map(palette::corridor_colour).collect();
    fig.layer(Some("sleeve"));
    for (rank, s) in sleeves.iter().enumerate().rev() {
        fig.fill_many(
            s.triangles.iter().map(|&t| tri(t)).collect(),
            ramp_colours[rank],
            if rank == 0 { 0.45 } else { 0.25 },
        );
    }
    if draw_edges {
        fig.layer(Some("btm_edges"));
        for t in 0..btm.triangles().len() as u32 {
            let mut ring = tri(t);
            ring.push(ring[0]);
            fig.stroke(ring, [150, 150, 170], 0.6, None);
        }
    }
    fig.layer(Some("shp"));
    for (rank, shp) in shps.iter().enumerate().rev() {
        let c = palette::corridor_colour(rank);
        let line: Vec<_> = shp.path.iter().map(|&p| view.px(p)).collect();
        fig.stroke(line.clone(), INK, if rank == 0 { 5.0 } else { 3.5 }, None);
        fig.stroke(line, c, if rank == 0 { 3.0 } else { 2.0 }, None);
        for a in &shp.anchors {
            fig.circle(view.px(a.point), 3.5, [255, 255, 255], INK);
        }
    }
    let ends = shps
        .first()
        .and_then(|s| Some((*s.path.first()?, *s.path.last()?)));
    if let Some((a, g)) = ends {
        fig.layer(Some("anchor"));
        fig.diamond(view.px(a), 9.0, palette::layer("anchor").rgb, INK);
        fig.layer(Some("goal"));
        fig.diamond(view.px(g), 9.0, palette::layer("goal").rgb, INK);
    }
    view.axes(
        &mut fig,
        "x across the slope (m, DEM frame)",
        "y down the slope (m)",
    );
    let subtitle = match ends {
        Some((a, g)) => format!(
            "anchor ({:.0}, {:.0}) m → goal ({:.0}, {:.0}) m · {} sleeve(s) best first",
            a[0],
            a[1],
            g[0],
            g[1],
            sleeves.len()
        ),
        None => format!("{} sleeve(s)", sleeves.len()),
    };
    chart::title(&mut fig, 12.0, "axel sleeves (Fig. 4.19)", &subtitle);
    let mut lg = Legend {
        x: view.right() + 24.0,
        y: view.top,
    };
    lg.heading(&mut fig, "legend");
    lg.area(&mut fig, "free", Some("free region (BTM triangles)"));
    lg.area(&mut fig, "obstacle", None);
    if draw_edges {
        lg.line(&mut fig, "btm_edges", Some([150, 150, 170]), "BTM edges");
    }
    for (rank, s) in sleeves.iter().enumerate().take(24) {
        lg.area_rgb(
            &mut fig,
            "sleeve",
            palette::corridor_colour(rank),
            0.45,
            &format!("sleeve rank {rank}: SHP {:.1} m", s.shp_length_m),
        );
    }
    if sleeves.len() > 24 {
        lg.note(&mut fig, "...", SMALL_PX);
    }
    if !shps.is_empty() {
        lg.line_styled(
            &mut fig,
            "shp",
            INK,
            3.0,
            None,
            "its SHP (taut tether), in its colour",
        );
    }
    if !shps.is_empty() {
        lg.marker(&mut fig, "intermediate", false, "intermediate anchor");
    }
    if ends.is_some() {
        lg.marker(&mut fig, "anchor", true, "anchor");
        lg.marker(&mut fig, "goal", true, "goal");
    }
    lg.gap(8.0);
    view.scale_bar(&mut fig, lg.x, lg.y);
    Ok(fig)
}

/// Writes [`png_bytes`] to `path`, or [`svg_string`] where `path` ends in `.svg`.
pub fn write_png(
    path: &std::path::Path,
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    px_per_m: f64,
    draw_edges: bool,
) -> Result<()> {
    let bytes = if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        svg_string(btm, sleeves, shps, px_per_m, draw_edges)?.into_bytes()
    } else {
        png_bytes(btm, sleeves, shps, px_per_m, draw_edges)?
    };
    std::fs::write(path, bytes).map_err(|source| PlanError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use crate::{Region, RegionOptions};

    #[test]
    fn outputs_of_a_small_case() {
        let sq = |x: f64, y: f64, s: f64| vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]];
        let region = Region::new(
            &sq(0., 0., 20.),
            vec![sq(8., 8., 4.)],
            RegionOptions::default(),
        )
        .unwrap();
        let btm = region.triangulate().unwrap();
        let sleeves: Vec<_> = btm.sleeves([10., 1.], [10., 19.]).unwrap().collect();
        let shps: Vec<_> = sleeves.iter().map(|s| s.shp(&btm).unwrap()).collect();
        let (pts, tris) = super::sleeve_mesh(&btm, &sleeves[0]);
        assert_eq!(tris.len(), sleeves[0].triangles.len());
        assert!(tris.iter().flatten().all(|&i| (i as usize) < pts.len()));
        let gj = super::geojson(
            &btm,
            &sleeves,
            &shps,
            true,
            &axel_terrain::MapFrame::default(),
        )
        .unwrap();
        let feats = gj["features"].as_array().unwrap();
        assert_eq!(
            feats
                .iter()
                .filter(|f| f["properties"]["kind"] == "sleeve")
                .count(),
            2
        );
        assert_eq!(
            feats
                .iter()
                .filter(|f| f["properties"]["kind"] == "anchor")
                .count(),
            4
        );
        let png = super::png_bytes(&btm, &sleeves, &shps, 4.0, true).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let fig = super::sleeves_figure(&btm, &sleeves, &shps, 4.0, true).unwrap();
        for l in fig.layers_drawn() {
            assert!(fig.legend().contains(&l), "{l} drawn, not in the legend");
        }
        let svg = super::svg_string(&btm, &sleeves, &shps, 4.0, false).unwrap();
        for rank in 0..sleeves.len() {
            assert!(svg.contains(&format!("sleeve rank {rank}: SHP")), "{svg}");
        }
    }
}
