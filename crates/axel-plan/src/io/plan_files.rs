//! The pictures of a plan from the planner that made it: the planner's terrain, obstacles and
//! parameters as the [`PlanScene`], as PNG bytes or files (the map and the profile, PNG and
//! SVG, beside each other).
//!
//! Entry points: [`plan_png`], [`write_plan_png`], [`write_plan_figures`]. May touch:
//! [`super::plan_png`], [`super::profile`], [`super::report_html`], [`crate::planner`]'s `Planner` (read only), the
//! files named by the caller.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::chart::MapView;
use super::plan_png::{
    Cells, PlanScene, base_cells, plan_figure_on, plan_view, scene_png, scene_svg,
};
use super::profile::{profile_png, profile_svg};
use super::report_html::{ReportInput, plan_html_with};
use crate::error::{PlanError, Result};
use crate::model::Plan;
use crate::planner::Planner;

/// What [`plan_png`] draws of `planner`; the title names the DEM as "the planner's DEM".
pub fn plan_scene(planner: &Planner) -> PlanScene<'_> {
    plan_scene_named(planner, "the planner's DEM")
}

/// [`plan_scene`] with the DEM's name (`source`) for the title.
pub fn plan_scene_named<'a>(planner: &'a Planner, source: &'a str) -> PlanScene<'a> {
    PlanScene {
        terrain: planner.terrain(),
        obstacles: planner.obstacles(),
        controllability: planner.params().controllability,
        tether_length_m: planner.params().tether_length_m,
        source,
        tether_holes: Some(planner.tether_holes()),
    }
}

/// The picture of `plan` made by `planner`, PNG bytes; `px_per_m` pixels per metre (default:
/// the plot's longer side 1800 px).
pub fn plan_png(planner: &Planner, plan: &Plan, px_per_m: Option<f64>) -> Result<Vec<u8>> {
    scene_png(&plan_scene(planner), plan, px_per_m)
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| PlanError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Writes [`plan_png`] to `path` (SVG where `path` ends in `.svg`).
pub fn write_plan_png(
    path: &Path,
    planner: &Planner,
    plan: &Plan,
    px_per_m: Option<f64>,
) -> Result<()> {
    let scene = plan_scene(planner);
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        write(path, scene_svg(&scene, plan, px_per_m)?.as_bytes())
    } else {
        write(path, &scene_png(&scene, plan, px_per_m)?)
    }
}

/// What a plan's map shows that the plan itself does not change: the view over the band of
/// its anchor and goal, and each pixel's hillshade, obstacle class and tether holes. It needs
/// only the planner and the endpoints, so a caller makes it while the plan is planned and
/// hands it to [`write_plan_figures`].
pub struct PlanFigureBase {
    ends: ([f64; 2], [f64; 2]),
    px_per_m: Option<f64>,
    view: MapView,
    cells: Cells,
}

impl PlanFigureBase {
    /// The base of the map of a plan from `anchor` to `goal` (DEM frame) by `planner`,
    /// `px_per_m` as [`write_plan_figures`]'s.
    ///
    /// # Errors
    /// [`PlanError::InvalidParameter`] for a `px_per_m` that is not positive or makes the
    /// plot wider than 8192 px.
    pub fn new(
        planner: &Planner,
        anchor: [f64; 2],
        goal: [f64; 2],
        px_per_m: Option<f64>,
    ) -> Result<Self> {
        let terrain = planner.terrain();
        let view = plan_view(terrain, (anchor, goal), px_per_m)?;
        let cells = base_cells(terrain, planner.obstacles(), &view).with_holes(
            terrain,
            Some(planner.tether_holes()),
            &view,
        );
        Ok(Self {
            ends: (anchor, goal),
            px_per_m,
            view,
            cells,
        })
    }
}

/// Writes `plan.png`, `plan.svg`, `profile.png` and `profile.svg` into `dir`, the title naming
/// the DEM `source`, and with `report_meta` (the options and provenance it shows) the report
/// `plan.html`, its map's rasters those of the picture (made once, from `base` where it was
/// made for this plan's endpoints and `px_per_m`); returns the paths written with the seconds
/// each took (the shared view and rasters as `"rasters"`, no path).
pub fn write_plan_figures(
    dir: &Path,
    planner: &Planner,
    plan: &Plan,
    source: &str,
    px_per_m: Option<f64>,
    report_meta: Option<serde_json::Value>,
    base: Option<PlanFigureBase>,
) -> Result<FiguresWritten> {
    /// The bytes of a file, made when asked.
    type Bytes<'f> = &'f (dyn Fn() -> Result<Vec<u8>> + Sync);
    // Writes `dir/name`, timed.
    let timed = |name: &str, bytes: Bytes<'_>| {
        let path = dir.join(name);
        let t = Instant::now();
        write(&path, &bytes()?)?;
        Ok::<_, PlanError>((path, (name.to_owned(), t.elapsed().as_secs_f64())))
    };
    // Two files written side by side.
    let pair = |a: (&str, Bytes<'_>), b: (&str, Bytes<'_>)| {
        let (x, y) = rayon::join(|| timed(a.0, a.1), || timed(b.0, b.1));
        [x, y]
    };
    let t = Instant::now();
    let scene = plan_scene_named(planner, source);
    let base = match base {
        Some(b) if b.ends == (plan.anchor, plan.goal) && b.px_per_m == px_per_m => b,
        _ => PlanFigureBase::new(planner, plan.anchor, plan.goal, px_per_m)?,
    };
    let (view, mut cl) = (base.view, base.cells);
    cl.paint_reach(scene.terrain, &plan.reach_raster, &view);
    let fig = plan_figure_on(&scene, plan, &view, &cl);
    let rasters_s = t.elapsed().as_secs_f64();
    // The files are independent: written side by side (each timed on its own).
    let (maps, (profiles, report)) = rayon::join(
        || {
            pair(
                ("plan.png", &|| fig.png()),
                ("plan.svg", &|| Ok(fig.svg()?.into_bytes())),
            )
        },
        || {
            rayon::join(
                || {
                    pair(
                        ("profile.png", &|| profile_png(plan, source)),
                        ("profile.svg", &|| {
                            Ok(profile_svg(plan, source)?.into_bytes())
                        }),
                    )
                },
                || {
                    report_meta.map(|meta| {
                        timed("plan.html", &|| {
                            let html = plan_html_with(
                                &ReportInput {
                                    plan: Some(plan),
                                    infeasibility: None,
                                    terrain: Some((scene.terrain, scene.obstacles)),
                                    tether_holes: Some(planner.tether_holes()),
                                    source,
                                    meta: meta.clone(),
                                    replan: None,
                                    mission: None,
                                },
                                Some((&view, &cl)),
                            )?;
                            Ok(html.into_bytes())
                        })
                    })
                },
            )
        },
    );
    let mut out = FiguresWritten {
        files: Vec::new(),
        seconds: vec![("rasters".to_owned(), rasters_s)],
    };
    for written in maps.into_iter().chain(profiles).chain(report) {
        let (path, seconds) = written?;
        out.files.push(path);
        out.seconds.push(seconds);
    }
    Ok(out)
}

/// What [`write_plan_figures`] wrote: the paths, and the seconds of each step by name.
#[derive(Debug, Clone, Default)]
pub struct FiguresWritten {
    /// The files written, in order.
    pub files: Vec<PathBuf>,
    /// Seconds per step: `"rasters"` (the view and cell rasters shared by the map and the
    /// report), then each file's name.
    pub seconds: Vec<(String, f64)>,
}
