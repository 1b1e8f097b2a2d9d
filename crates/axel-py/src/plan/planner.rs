//! Python wrappers for the planner (Fig. 4.8): `axel.Planner`, `axel.plan` and the `axel.Plan`
//! result; an infeasible case raises `axel.InfeasiblePlan` with the reasons attached.
//!
//! Entry points: [`PyPlanner`], [`plan`], [`PyPlan`], [`register`]. Thin: parse the options,
//! call `axel_plan::Planner`, convert. May touch: axel-plan, axel-dyn (rover presets),
//! numpy conversion, the exception classes in `errors`.

use std::sync::Arc;

use axel_plan::{ControllabilityChoice, PathCost, Plan, PlanParams, Planner, Stage, Waypoint};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::array_of;
use crate::errors::Result;
use crate::progress;
use crate::terrain::dem::PyDem;

/// The planner's options from keyword arguments.
#[allow(
    clippy::too_many_arguments,
    reason = "one keyword argument per PlanParams field"
)]
fn params_of(
    mu: f64,
    tether_length_m: f64,
    tether_friction: f64,
    controllability: &str,
    rover: &str,
    gravity_m_s2: f64,
    cost: &str,
    safety_weight: f64,
    waypoint_spacing_m: f64,
    max_sleeves: usize,
    tether: TetherOptions,
) -> Result<PlanParams> {
    let controllability = match controllability {
        "coulomb" => ControllabilityChoice::Coulomb { mu },
        "quasi-static" | "quasi_static" => ControllabilityChoice::QuasiStatic { mu },
        other => {
            return Err(PyValueError::new_err(format!(
                "controllability must be \"coulomb\" or \"quasi-static\", got {other:?}"
            ))
            .into());
        }
    };
    let path_cost = match cost {
        "shortest" => PathCost::Shortest,
        "safest" => PathCost::Safest {
            weight: safety_weight,
        },
        other => {
            return Err(PyValueError::new_err(format!(
                "cost must be \"shortest\" or \"safest\", got {other:?}"
            ))
            .into());
        }
    };
    let rover = axel_dyn::Rover::preset(rover)?.with_gravity(gravity_m_s2);
    let params = PlanParams {
        controllability,
        tether_length_m,
        tether_friction,
        rover,
        path_cost,
        waypoint_spacing_m,
        max_sleeves,
        outline_tolerance_m: tether.outline_tolerance_m,
        snag_height_m: tether.snag_height_m,
        all_classes: tether.all_classes,
        min_distinctness_m: tether.min_distinctness_m,
        docking_distance_m: tether.docking_distance_m,
        ..PlanParams::default()
    };
    params.validate()?;
    Ok(params)
}

/// How the tether meets the terrain (the keyword arguments `outline_tolerance_m`,
/// `snag_height_m`, `all_classes`, `min_distinctness_m`) and the anchor (`docking_distance_m`).
#[derive(Clone, Copy)]
struct TetherOptions {
    outline_tolerance_m: f64,
    snag_height_m: f64,
    all_classes: bool,
    min_distinctness_m: f64,
    docking_distance_m: Option<f64>,
}

fn serde_json_string<T: serde::Serialize>(v: &T) -> Result<String, serde_json::Error> {
    serde_json::to_string(v)
}

/// The planner over one DEM (planes, obstacles, controllable angles built once); plan many
/// anchor/goal pairs with `plan`. Pickles as its DEM and options (rebuilt on unpickling), so
/// one built here can be scattered to Dask workers.
#[pyclass(name = "Planner", module = "axel._axel", frozen)]
pub struct PyPlanner {
    pub(crate) inner: Arc<Planner>,
    /// The DEM and the options it was built from (what pickling sends).
    dem: Py<PyDem>,
    params: PlanParams,
}

impl PyPlanner {
    /// A round trip between two points (what `plan` does once they are read).
    pub(crate) fn plan_points(
        &self,
        py: Python<'_>,
        anchor: [f64; 2],
        goal: [f64; 2],
        progress: Option<&Bound<'_, PyAny>>,
    ) -> Result<PyPlan> {
        let cb = progress::callback(py, progress, "plan")?;
        let planner = Arc::clone(&self.inner);
        let total = self.params.max_sleeves;
        let plan = progress::run(py, cb.as_ref(), progress::On::Pool, move |sink| {
            let result = planner.plan_with_progress(anchor, goal, &mut |stage| match stage {
                Stage::Region => sink.send("region", 0, Some(total)),
                Stage::Sleeve { rank } => sink.send("sleeve", rank + 1, Some(total)),
                Stage::Paths => sink.send("paths", total, Some(total)),
            });
            sink.send("done", total, Some(total));
            result
        })?
        .map_err(|e| crate::errors::noted_map_point(py, e.into(), self.inner.terrain().dem()))?;
        Ok(PyPlan {
            inner: Arc::new(plan),
            planner: Some(Arc::clone(&self.inner)),
        })
    }

    /// The planner of `dem` with every option at its default but μ and the tether's length
    /// (what `axel.mission` builds).
    pub(crate) fn with_defaults(
        py: Python<'_>,
        dem: Bound<'_, PyDem>,
        mu: f64,
        tether_length_m: f64,
    ) -> Result<Self> {
        let params = PlanParams {
            controllability: ControllabilityChoice::Coulomb { mu },
            tether_length_m,
            ..PlanParams::default()
        };
        params.validate()?;
        Self::build(py, dem, params, None)
    }

    /// Builds the planner on its own thread (GIL released, Ctrl-C honoured).
    fn build(
        py: Python<'_>,
        dem: Bound<'_, PyDem>,
        params: PlanParams,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let cb = progress::callback(py, progress, "planner")?;
        let grid = Arc::clone(&dem.get().inner);
        let job_params = params.clone();
        let planner = progress::run(py, cb.as_ref(), progress::On::Pool, move |sink| {
            let built = Planner::new_with(&grid, job_params, Some(&sink.hook("obstacles")));
            sink.send("done", 1, Some(1));
            built
        })??;
        Ok(Self {
            inner: Arc::new(planner),
            dem: dem.unbind(),
            params,
        })
    }
}

// The signatures' defaults are written as literals so that Python shows them (`help(axel.plan)`:
// `tether_length_m=4500.0`, not `Ellipsis`); they are the crates' defaults, checked here.
const _: () = {
    assert!(axel_plan::DEFAULT_TETHER_LENGTH_M == 4500.0);
    assert!(axel_dyn::MOON_GRAVITY == 1.625);
    assert!(axel_plan::DEFAULT_SNAG_HEIGHT_M == 0.1);
    assert!(axel_plan::DEFAULT_MIN_DISTINCTNESS_M == 10.0);
};

#[pymethods]
impl PyPlanner {
    /// The planner for `dem` (see `axel.plan.plan` for the options); `progress` is a callable
    /// `(stage, done, total)` or `True` for a text bar.
    #[new]
    #[pyo3(signature = (dem, *, mu = 0.3, tether_length_m = 4500.0, tether_friction = 0.0,
        controllability = "coulomb", rover = "axel2", gravity_m_s2 = 1.625,
        cost = "shortest", safety_weight = 10.0, waypoint_spacing_m = 5.0, max_sleeves = 25,
        outline_tolerance_m = 1.0, snag_height_m = 0.1,
        all_classes = false, min_distinctness_m = 10.0, docking_distance_m = None,
        progress = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "keyword arguments of the Python API"
    )]
    fn new(
        py: Python<'_>,
        dem: Bound<'_, PyDem>,
        mu: f64,
        tether_length_m: f64,
        tether_friction: f64,
        controllability: &str,
        rover: &str,
        gravity_m_s2: f64,
        cost: &str,
        safety_weight: f64,
        waypoint_spacing_m: f64,
        max_sleeves: usize,
        outline_tolerance_m: f64,
        snag_height_m: f64,
        all_classes: bool,
        min_distinctness_m: f64,
        docking_distance_m: Option<f64>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let params = params_of(
            mu,
            tether_length_m,
            tether_friction,
            controllability,
            rover,
            gravity_m_s2,
            cost,
            safety_weight,
            waypoint_spacing_m,
            max_sleeves,
            TetherOptions {
                outline_tolerance_m,
                snag_height_m,
                all_classes,
                min_distinctness_m,
                docking_distance_m,
            },
        )?;
        Self::build(py, dem, params, progress)
    }

    /// A planner from a DEM and its options as JSON (`PlanParams`; what unpickling calls).
    #[staticmethod]
    fn from_params_json(py: Python<'_>, dem: Bound<'_, PyDem>, params_json: &str) -> Result<Self> {
        let params: PlanParams = serde_json::from_str(params_json).map_err(|e| {
            PyValueError::new_err(format!("planner options are not valid JSON: {e}"))
        })?;
        params.validate()?;
        Self::build(py, dem, params, None)
    }

    /// The planner with friction coefficient `mu` in place of this one's (the same
    /// controllability test and other options), sharing this planner's terrain and obstacles:
    /// only the controllable angles are recomputed, a fraction of building anew. What a μ
    /// sweep (Fig. 4.21) calls for each μ.
    fn with_mu(&self, py: Python<'_>, mu: f64) -> Result<Self> {
        let mut params = self.params.clone();
        params.controllability = params.controllability.with_mu(mu);
        let base = Arc::clone(&self.inner);
        let job_params = params.clone();
        let planner = py.detach(move || base.with_params(job_params))?;
        Ok(Self {
            inner: Arc::new(planner),
            dem: self.dem.clone_ref(py),
            params,
        })
    }

    /// The options as JSON (`PlanParams`, SI units).
    fn params_json(&self) -> PyResult<String> {
        serde_json_string(&self.params).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<crate::Reduce<'py, (Py<PyDem>, String)>> {
        let this = slf.get();
        let rebuild = slf.get_type().getattr("from_params_json")?;
        Ok((rebuild, (this.dem.clone_ref(slf.py()), this.params_json()?)))
    }

    /// A round trip from `anchor` to `goal` ((x, y) metres, DEM frame: x across, y down the
    /// rows). Raises `InfeasiblePlan` when no sleeve admits one. `progress`: a callable
    /// `(stage, done, total)` called at the region, at each sleeve examined (of at most
    /// `max_sleeves`) and at the paths; or `True` for a text bar.
    #[pyo3(signature = (anchor, goal, *, progress = None))]
    fn plan(
        &self,
        py: Python<'_>,
        anchor: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> Result<PyPlan> {
        let anchor = crate::arrays::point_of(anchor, "anchor")?;
        let goal = crate::arrays::point_of(goal, "goal")?;
        self.plan_points(py, anchor, goal, progress)
    }

    /// One rappel from `anchor` visiting `goals` ((n, 2) metres, DEM frame) and back (see
    /// `axel.mission` for the options).
    #[pyo3(signature = (anchor, goals, *, order = "best", cost = "length", speed_m_s = 0.1,
        dwell_s = 600.0, retreat = "when_stuck", max_exact = 8, names = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "keyword arguments of the Python API"
    )]
    fn mission(
        &self,
        py: Python<'_>,
        anchor: [f64; 2],
        goals: Bound<'_, PyAny>,
        order: &str,
        cost: &str,
        speed_m_s: f64,
        dwell_s: f64,
        retreat: &str,
        max_exact: usize,
        names: Option<Vec<String>>,
    ) -> Result<crate::plan::mission::PyMission> {
        crate::plan::mission::run(
            py,
            &self.inner,
            anchor,
            &goals,
            order,
            cost,
            speed_m_s,
            dwell_s,
            retreat,
            max_exact,
            names,
        )
    }

    /// The region this planner searches for `anchor` and `goal` — the one `axel sleeves` and
    /// `axel plan` build: the band of rows holding both, traced on the grid, with the
    /// **tether holes** cut out (positive obstacles at least `snag_height_m` high, crater
    /// rims that rise as much, no-data cells). `Region.from_obstacles(found, ...)` is another
    /// region: the positive obstacles of a detection only (no crater rims, no snag height).
    fn region(
        &self,
        py: Python<'_>,
        anchor: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
    ) -> Result<crate::plan::geometry::PyRegion> {
        let anchor = crate::arrays::point_of(anchor, "anchor")?;
        let goal = crate::arrays::point_of(goal, "goal")?;
        let region = py.detach(|| self.inner.region(anchor, goal))?;
        Ok(crate::plan::geometry::PyRegion::from_region(region))
    }

    /// The `k` best corridors from `anchor` to `goal`, as `axel sleeves --json` reports them
    /// (the same keys, the same numbers): `region` (what cleaning the traced region changed,
    /// `holes_kept` its holes), `tether_holes`, `btm_vertices`, `btm_triangles`, `sleeves`
    /// (each with `rank`, `triangles`, `shp_length_m`, `distinctness_m`, `shp` and the SHP's
    /// `anchors`: its intermediate anchors, planar, before the planner's 3-D tether) and
    /// `search`.
    #[pyo3(signature = (anchor, goal, k = 5))]
    fn sleeves<'py>(
        &self,
        py: Python<'py>,
        anchor: &Bound<'py, PyAny>,
        goal: &Bound<'py, PyAny>,
        k: usize,
    ) -> Result<Bound<'py, PyAny>> {
        let anchor = crate::arrays::point_of(anchor, "anchor")?;
        let goal = crate::arrays::point_of(goal, "goal")?;
        let set = py.detach(|| self.inner.sleeves(anchor, goal, k))?;
        let sleeves: Vec<serde_json::Value> = set
            .sleeves
            .iter()
            .zip(&set.shps)
            .enumerate()
            .map(|(rank, (s, shp))| {
                serde_json::json!({
                    "rank": rank,
                    "triangles": s.triangles.len(),
                    "shp_length_m": shp.length_m,
                    "distinctness_m": set.distinctness_m[rank],
                    "shp": shp.path,
                    "anchors": shp.anchors,
                })
            })
            .collect();
        let report = serde_json::json!({
            "anchor": anchor,
            "goal": goal,
            "region": set.region,
            "tether_holes": set.tether_holes,
            "btm_vertices": set.btm.points().len(),
            "btm_triangles": set.btm.triangles().len(),
            "sleeves": sleeves,
            "search": set.search,
        });
        let json = py.import("json")?;
        Ok(json.call_method1("loads", (report.to_string(),))?)
    }

    /// The campaign serving `goals` ((n, 2) metres, DEM frame) from the candidate `anchors`
    /// ((k, 2)): see `axel.campaign` for the options.
    #[pyo3(signature = (anchors, goals, *, order = "best", cost = "length", speed_m_s = 0.1,
        dwell_s = 600.0, retreat = "when_stuck", max_exact = 8, max_rappels = 0, names = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "keyword arguments of the Python API"
    )]
    fn campaign(
        &self,
        py: Python<'_>,
        anchors: Bound<'_, PyAny>,
        goals: Bound<'_, PyAny>,
        order: &str,
        cost: &str,
        speed_m_s: f64,
        dwell_s: f64,
        retreat: &str,
        max_exact: usize,
        max_rappels: usize,
        names: Option<Vec<String>>,
    ) -> Result<crate::plan::mission::PyCampaign> {
        crate::plan::mission::run_campaign(
            py,
            &self.inner,
            &anchors,
            &goals,
            order,
            cost,
            speed_m_s,
            dwell_s,
            retreat,
            max_exact,
            max_rappels,
            names,
        )
    }

    /// Obstacles detected (groups of Definition 4.3, merged), positive, negative.
    #[getter]
    fn obstacle_counts(&self) -> (usize, usize, usize) {
        let m = self.inner.obstacles();
        (m.len(), m.positive_count(), m.negative_count())
    }

    /// The friction coefficient μ of the controllability test.
    #[getter]
    fn mu(&self) -> f64 {
        self.params.controllability.mu()
    }

    /// The controllability test: "coulomb" or "quasi-static".
    #[getter]
    fn controllability(&self) -> &'static str {
        match self.params.controllability {
            axel_plan::ControllabilityChoice::Coulomb { .. } => "coulomb",
            axel_plan::ControllabilityChoice::QuasiStatic { .. } => "quasi-static",
        }
    }

    /// Length of the tether, metres.
    #[getter]
    fn tether_length_m(&self) -> f64 {
        self.params.tether_length_m
    }

    /// Tether–rock friction at the wraps.
    #[getter]
    fn tether_friction(&self) -> f64 {
        self.params.tether_friction
    }

    /// The rover's name.
    #[getter]
    fn rover(&self) -> String {
        self.params.rover.name.clone()
    }

    /// Gravity, m/s².
    #[getter]
    fn gravity_m_s2(&self) -> f64 {
        self.params.rover.gravity
    }

    /// The path cost: "shortest" or "safest".
    #[getter]
    fn cost(&self) -> &'static str {
        match self.params.path_cost {
            axel_plan::PathCost::Shortest => "shortest",
            axel_plan::PathCost::Safest { .. } => "safest",
        }
    }

    /// Spacing of the waypoints, metres.
    #[getter]
    fn waypoint_spacing_m(&self) -> f64 {
        self.params.waypoint_spacing_m
    }

    /// Sleeves examined at most.
    #[getter]
    fn max_sleeves(&self) -> usize {
        self.params.max_sleeves
    }

    /// Snag height, metres.
    #[getter]
    fn snag_height_m(&self) -> f64 {
        self.params.snag_height_m
    }

    /// Whether every homotopy class is examined (not corridors).
    #[getter]
    fn all_classes(&self) -> bool {
        self.params.all_classes
    }

    fn __repr__(&self) -> String {
        let dem = self.dem.get();
        let g = &dem.inner;
        format!(
            "Planner(dem={}x{} cells of {} m, mu={}, controllability={:?}, tether_length_m={}, tether_friction={}, rover={:?}, gravity_m_s2={}, cost={:?}, snag_height_m={}, obstacles={})",
            g.width(),
            g.height(),
            g.cell_x_m(),
            self.mu(),
            self.controllability(),
            self.params.tether_length_m,
            self.params.tether_friction,
            self.params.rover.name,
            self.params.rover.gravity,
            self.cost(),
            self.params.snag_height_m,
            self.inner.obstacles().len()
        )
    }
}

/// A round trip from `anchor` to `goal` on `dem` (Fig. 4.8, §4.7).
///
/// Options: `mu` (Eq. 4.41's friction), `tether_length_m`, `tether_friction` (μ_t at the
/// wraps, capstan), `controllability` ("coulomb" or
/// "quasi-static"), `rover` (a preset name), `gravity_m_s2` (default the Moon's), `cost`
/// ("shortest" or "safest") with `safety_weight`, `waypoint_spacing_m`, `max_sleeves`,
/// `outline_tolerance_m` (the traced region's simplification), `snag_height_m` (what holds the
/// tether), `all_classes` (every homotopy class instead of corridors), `min_distinctness_m`
/// (corridors closer than this are near-duplicates), `docking_distance_m` (the rover has
/// reached an anchor within this distance of it; default the rover's length; below half a
/// cell's diagonal refused); `progress` (a callable `(stage, done, total)` or `True`: the
/// planner's build, then the plan's stages). Raises `InfeasiblePlan` (a `PlanError`) when no
/// sleeve admits one.
#[pyfunction]
#[pyo3(signature = (dem, anchor, goal, *, mu = 0.3, tether_length_m = 4500.0, tether_friction = 0.0,
    controllability = "coulomb", rover = "axel2", gravity_m_s2 = 1.625,
    cost = "shortest", safety_weight = 10.0, waypoint_spacing_m = 5.0, max_sleeves = 25,
    outline_tolerance_m = 1.0, snag_height_m = 0.1, all_classes = false,
    min_distinctness_m = 10.0, docking_distance_m = None, progress = None))]
#[allow(
    clippy::too_many_arguments,
    reason = "keyword arguments of the Python API"
)]
fn plan(
    py: Python<'_>,
    dem: Bound<'_, PyDem>,
    anchor: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    mu: f64,
    tether_length_m: f64,
    tether_friction: f64,
    controllability: &str,
    rover: &str,
    gravity_m_s2: f64,
    cost: &str,
    safety_weight: f64,
    waypoint_spacing_m: f64,
    max_sleeves: usize,
    outline_tolerance_m: f64,
    snag_height_m: f64,
    all_classes: bool,
    min_distinctness_m: f64,
    docking_distance_m: Option<f64>,
    progress: Option<&Bound<'_, PyAny>>,
) -> Result<PyPlan> {
    let planner = PyPlanner::new(
        py,
        dem,
        mu,
        tether_length_m,
        tether_friction,
        controllability,
        rover,
        gravity_m_s2,
        cost,
        safety_weight,
        waypoint_spacing_m,
        max_sleeves,
        outline_tolerance_m,
        snag_height_m,
        all_classes,
        min_distinctness_m,
        docking_distance_m,
        progress,
    )?;
    planner.plan(py, anchor, goal, progress)
}

/// A feasible round trip: the sleeve, the intermediate anchors, the descent and the ascent
/// with the predicted tether tension at every waypoint.
#[pyclass(name = "Plan", module = "axel._axel", frozen)]
pub struct PyPlan {
    pub(crate) inner: Arc<Plan>,
    /// The planner that made it (for the picture); `None` for a plan read from JSON.
    pub(crate) planner: Option<Arc<Planner>>,
}

fn column<'py>(
    py: Python<'py>,
    wps: &[Waypoint],
    f: impl Fn(&Waypoint) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    wps.iter().map(f).collect::<Vec<_>>().into_pyarray(py)
}

#[pymethods]
impl PyPlan {
    /// Always True (an infeasible case raises instead).
    #[getter]
    fn feasible(&self) -> bool {
        self.inner.feasible
    }
    /// Anchor a₀, (x, y) metres.
    #[getter]
    fn anchor(&self) -> (f64, f64) {
        (self.inner.anchor[0], self.inner.anchor[1])
    }
    /// Goal, (x, y) metres.
    #[getter]
    fn goal(&self) -> (f64, f64) {
        (self.inner.goal[0], self.inner.goal[1])
    }
    /// The sleeve's rank in best-first order.
    #[getter]
    fn sleeve_rank(&self) -> usize {
        self.inner.sleeve_rank
    }
    /// Sleeves examined.
    #[getter]
    fn sleeves_considered(&self) -> usize {
        self.inner.sleeves_considered
    }
    /// Intermediate anchors a₁ … a_k, an (k, 2) array of metres.
    #[getter]
    fn intermediate_anchors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts: Vec<[f64; 2]> = self
            .inner
            .intermediate_anchors
            .iter()
            .map(|a| a.point)
            .collect();
        array_of(py, &pts)
    }
    /// The taut tether to the goal (SHP), an (n, 2) array.
    #[getter]
    fn shp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_of(py, &self.inner.shp)
    }
    /// Descent waypoints, an (n, 2) array from the anchor to the goal.
    #[getter]
    fn descent<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts: Vec<[f64; 2]> = self.inner.descent.iter().map(|w| w.point).collect();
        array_of(py, &pts)
    }
    /// Ascent waypoints, an (n, 2) array from the goal to the anchor.
    #[getter]
    fn ascent<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts: Vec<[f64; 2]> = self.inner.ascent.iter().map(|w| w.point).collect();
        array_of(py, &pts)
    }
    /// Predicted tension at each descent waypoint, newtons (NaN where the static model has no
    /// equilibrium; see `warnings`).
    #[getter]
    fn descent_tension_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.inner.descent, |w| w.tension_n.unwrap_or(f64::NAN))
    }
    /// Predicted tension at each ascent waypoint, newtons.
    #[getter]
    fn ascent_tension_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.inner.ascent, |w| w.tension_n.unwrap_or(f64::NAN))
    }
    /// Taut tether length at each descent waypoint, metres.
    #[getter]
    fn descent_tether_length_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.inner.descent, |w| w.tether_length_m)
    }
    /// Length of the descent, metres.
    #[getter]
    fn descent_length_m(&self) -> f64 {
        self.inner.descent_length_m
    }
    /// Length of the ascent, metres.
    #[getter]
    fn ascent_length_m(&self) -> f64 {
        self.inner.ascent_length_m
    }
    /// Largest predicted tension, newtons.
    #[getter]
    fn max_tension_n(&self) -> f64 {
        self.inner.max_tension_n
    }
    /// Largest predicted tension at the anchor (capstan friction at the wraps), newtons.
    #[getter]
    fn max_anchor_tension_n(&self) -> f64 {
        self.inner.max_anchor_tension_n
    }
    /// Predicted tension at the anchor at each descent waypoint, newtons.
    #[getter]
    fn descent_anchor_tension_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.inner.descent, |w| {
            w.anchor_tension_n.unwrap_or(f64::NAN)
        })
    }
    /// Longest taut tether along the paths, metres.
    #[getter]
    fn max_tether_length_m(&self) -> f64 {
        self.inner.max_tether_length_m
    }
    /// Warnings of the planner.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }
    /// A plan read back from its JSON (`to_json`, or the `plan.json` of `axel plan`). It has
    /// no terrain: give `write_png` (and `to_geojson`, for the DEM's georeference) the
    /// `planner=` it was made with (a `Planner` on the same DEM with the same options).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let plan: Plan = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("not a plan's JSON: {e}")))?;
        Ok(Self {
            inner: Arc::new(plan),
            planner: None,
        })
    }

    /// Pickles as its JSON (the terrain it was planned on is not sent).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let rebuild = slf.get_type().getattr("from_json")?;
        Ok((rebuild, (slf.get().to_json()?,)))
    }

    /// The plan as JSON (the `plan.json` of `axel plan`).
    fn to_json(&self) -> PyResult<String> {
        serde_json_string(&*self.inner).map_err(|e| PyValueError::new_err(e.to_string()))
    }
    /// The plan as a GeoJSON string in the DEM's map coordinates (for a north-up grid,
    /// easting = x and northing = −y). A plan read from JSON uses `planner`'s DEM's
    /// georeference when given, else north-up (a planned one its own planner's).
    #[pyo3(signature = (*, planner = None))]
    fn to_geojson(&self, planner: Option<&Bound<'_, PyPlanner>>) -> Result<String> {
        let given = planner.map(|p| Arc::clone(&p.get().inner));
        let frame = self
            .planner
            .as_ref()
            .or(given.as_ref())
            .map_or_else(axel_terrain::MapFrame::default, |p| *p.map_frame());
        axel_plan::plan_geojson(&self.inner, &frame)
            .map(|v| v.to_string())
            .map_err(Into::into)
    }
    /// Writes the picture of the plan (like Fig. 4.20) to `path` as PNG, on the terrain of
    /// the planner that made it (`planner` is then not used). A plan read from JSON needs that planner as `planner` (a
    /// `Planner` on the same DEM with the same options): its JSON does not carry the
    /// reachable sets the picture shades, so the plan is made again with `planner` (one
    /// planning run) and drawn if that reproduces it, the same picture as the original's.
    /// Raises ValueError without `planner`, or when `planner` makes another plan.
    #[pyo3(signature = (path, px_per_m = None, *, planner = None))]
    fn write_png(
        &self,
        py: Python<'_>,
        path: std::path::PathBuf,
        px_per_m: Option<f64>,
        planner: Option<&Bound<'_, PyPlanner>>,
    ) -> Result<()> {
        if let Some(own) = &self.planner {
            return axel_plan::write_plan_png(&path, own, &self.inner, px_per_m)
                .map_err(Into::into);
        }
        let Some(given) = planner else {
            return Err(PyValueError::new_err(
                "Plan.write_png: this plan was read from JSON and has no terrain to draw; \
                 pass planner=axel.Planner(dem, ...), the planner it was made with",
            )
            .into());
        };
        let again = given
            .get()
            .plan_points(py, self.inner.anchor, self.inner.goal, None)?;
        if let Some(key) = self.inner.first_difference(&again.inner)? {
            return Err(PyValueError::new_err(format!(
                "Plan.write_png: the planner given makes another plan from this anchor and goal \
                 (its {key:?} differs): pass the planner this plan was made with (same DEM, \
                 same options)"
            ))
            .into());
        }
        axel_plan::write_plan_png(&path, &given.get().inner, &again.inner, px_per_m)
            .map_err(Into::into)
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(sleeve_rank={}, anchors={}, descent_length_m={:.1}, ascent_length_m={:.1}, max_tension_n={:.1})",
            self.inner.sleeve_rank,
            self.inner.intermediate_anchors.len(),
            self.inner.descent_length_m,
            self.inner.ascent_length_m,
            self.inner.max_tension_n
        )
    }
}

/// Adds the planner's classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyPlanner>()?;
    m.add_class::<PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    Ok(())
}
