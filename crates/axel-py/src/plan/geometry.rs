//! Python wrappers for the planning geometry (§4.5.3–4.5.4): region, BTM, sleeves, SHP.
//!
//! Entry points: `axel.Region`, `Region.triangulate()`, `Btm.sleeves(anchor, goal)` (a lazy
//! iterator), `Sleeve.shp()`, `Btm.tether_sleeve(polyline)`.
//! May touch: axel-plan, the `ObstacleMap` wrapper (`terrain::detect`), numpy conversion
//! (`arrays`), the exception classes in `errors`.

use std::sync::Arc;

use axel_plan::{
    Btm, Region, RegionFromObstacles, RegionOptions, Shp, Side, Sleeve, SleeveSearch,
    SleeveSearchOptions,
};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array_of, points_of};
use crate::errors::Result;
use crate::terrain::detect::PyObstacleMap;

/// Region (§4.5.1): the tether-demand polygon with the positive obstacles as holes.
#[pyclass(name = "Region", module = "axel._axel", frozen)]
pub struct PyRegion {
    inner: Region,
}

impl PyRegion {
    /// The wrapper of a region built in Rust (e.g. `Planner.region`).
    pub(crate) fn from_region(inner: Region) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PyRegion {
    /// A region from an outer polygon and hole polygons ((n, 2) arrays, metres, any orientation).
    #[new]
    #[pyo3(signature = (outer, holes = Vec::new(), min_hole_area_m2 = 0.0, min_gap_m = 0.0))]
    fn new(
        outer: &Bound<'_, PyAny>,
        holes: Vec<Bound<'_, PyAny>>,
        min_hole_area_m2: f64,
        min_gap_m: f64,
    ) -> Result<Self> {
        let outer = points_of(outer, "outer")?;
        let holes = holes
            .iter()
            .map(|h| points_of(h, "each hole"))
            .collect::<Result<Vec<_>>>()?;
        let opts = RegionOptions {
            min_hole_area_m2,
            min_gap_m,
        };
        let inner = Region::new(&outer, holes, opts)?;
        Ok(Self { inner })
    }

    /// The region between the anchor's and the goal's rows of an obstacle map, traced on
    /// its label grid, with **every positive obstacle of the detection** as a hole
    /// (simplified by `tolerance_m`): the thesis's §4.7 region. It is not the region
    /// `axel sleeves`, `axel plan` and `Planner` search: theirs cut the tether holes out
    /// (positive obstacles at least the snag height high, crater rims that rise as much —
    /// a crater classed negative still has a rim that holds a tether —, no-data cells),
    /// which holds more holes. For their region and sleeves use `Planner(dem).region(anchor, goal)` and
    /// `Planner(dem).sleeves(anchor, goal, k)`.
    #[staticmethod]
    #[pyo3(signature = (obstacles, anchor, goal, tolerance_m = 1.0, min_hole_area_m2 = 0.0, min_gap_m = 0.0))]
    fn from_obstacles(
        obstacles: &PyObstacleMap,
        anchor: [f64; 2],
        goal: [f64; 2],
        tolerance_m: f64,
        min_hole_area_m2: f64,
        min_gap_m: f64,
    ) -> Result<Self> {
        let opts = RegionOptions {
            min_hole_area_m2,
            min_gap_m,
        };
        let inner = Region::from_obstacles(obstacles.map(), tolerance_m, anchor, goal, opts)?;
        Ok(Self { inner })
    }

    /// The outer polygon, (n, 2).
    #[getter]
    fn outer<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_of(py, self.inner.outer())
    }

    /// The holes after cleaning, each (n, 2).
    #[getter]
    fn holes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        self.inner.holes().iter().map(|h| array_of(py, h)).collect()
    }

    /// Area of the region less its holes, m².
    #[getter]
    fn area(&self) -> f64 {
        self.inner.area()
    }

    /// What cleaning changed: counts of dropped, repaired and merged holes.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let r = self.inner.report();
        let d = PyDict::new(py);
        d.set_item("holes_given", r.holes_given)?;
        d.set_item("dropped_degenerate", r.dropped_degenerate)?;
        d.set_item("dropped_small", r.dropped_small)?;
        d.set_item("dropped_outside", r.dropped_outside)?;
        d.set_item("repaired_self_intersecting", r.repaired_self_intersecting)?;
        d.set_item("merged_groups", r.merged_groups)?;
        d.set_item("holes_merged", r.holes_merged)?;
        d.set_item("merged_into_border", r.merged_into_border)?;
        d.set_item("holes_kept", r.holes_kept)?;
        Ok(d)
    }

    /// The boundary triangulated 2-manifold (§4.5.4).
    fn triangulate(&self, py: Python<'_>) -> Result<PyBtm> {
        let btm = py.detach(|| self.inner.triangulate())?;
        Ok(PyBtm {
            inner: Arc::new(btm),
        })
    }
}

/// Boundary triangulated 2-manifold (§4.5.4) and its dual graph.
#[pyclass(name = "Btm", module = "axel._axel", frozen)]
pub struct PyBtm {
    inner: Arc<Btm>,
}

#[pymethods]
impl PyBtm {
    /// Vertices, (n, 2) metres.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_of(py, self.inner.points())
    }

    /// Triangles as counter-clockwise vertex index triples, (m, 3) uint32.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let flat: Vec<u32> = self.inner.triangles().iter().flatten().copied().collect();
        flat.into_pyarray(py)
            .reshape([self.inner.triangles().len(), 3])
    }

    /// The dual graph: neighbour triangle across each edge (edge k is opposite vertex k), an
    /// (m, 3) uint32 `numpy.ma.MaskedArray`, masked on the boundary where there is none.
    #[getter]
    fn neighbors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<u32> = self.inner.neighbors().iter().flatten().copied().collect();
        let none: Vec<bool> = flat.iter().map(|&t| t == axel_plan::NO_TRIANGLE).collect();
        let rows = self.inner.neighbors().len();
        let data = flat.into_pyarray(py).reshape([rows, 3])?;
        let mask = none.into_pyarray(py).reshape([rows, 3])?;
        let kw = PyDict::new(py);
        kw.set_item("mask", mask)?;
        py.import("numpy.ma")?
            .getattr("MaskedArray")?
            .call((data,), Some(&kw))
    }

    /// Total triangle area, m².
    #[getter]
    fn area(&self) -> f64 {
        self.inner.area()
    }

    /// Number of holes.
    #[getter]
    fn hole_count(&self) -> usize {
        self.inner.hole_count()
    }

    /// Index of the triangle holding `point`, or None outside the region.
    fn locate(&self, point: [f64; 2]) -> Option<u32> {
        self.inner.locate(point)
    }

    /// The sleeves from `anchor` to `goal`, best first by SHP length, as a lazy iterator.
    #[pyo3(signature = (anchor, goal, max_expansions = None))]
    fn sleeves(
        &self,
        anchor: [f64; 2],
        goal: [f64; 2],
        max_expansions: Option<usize>,
    ) -> Result<PySleeveIter> {
        let opts = SleeveSearchOptions {
            max_expansions: max_expansions.unwrap_or(SleeveSearchOptions::default().max_expansions),
            ..SleeveSearchOptions::default()
        };
        let search = SleeveSearch::new(Arc::clone(&self.inner), anchor, goal, opts)?;
        Ok(PySleeveIter { search })
    }

    /// A slack tether polyline ((n, 2) array) pulled taut: its sleeve and its SHP.
    fn tether_sleeve(&self, polyline: &Bound<'_, PyAny>) -> Result<(PySleeve, PyShp)> {
        let points = points_of(polyline, "polyline")?;
        let (sleeve, shp) = self.inner.tether_sleeve(&points)?;
        Ok((
            PySleeve {
                inner: sleeve,
                btm: Arc::clone(&self.inner),
            },
            PyShp { inner: shp },
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Btm({} vertices, {} triangles, {} holes)",
            self.inner.points().len(),
            self.inner.triangles().len(),
            self.inner.hole_count()
        )
    }
}

/// Lazy best-first enumeration of sleeves; `status` says whether the search cap was hit.
#[pyclass(name = "SleeveIter", module = "axel._axel")]
pub struct PySleeveIter {
    search: SleeveSearch<Arc<Btm>>,
}

#[pymethods]
impl PySleeveIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__(&mut self) -> Option<PySleeve> {
        let sleeve = self.search.next()?;
        Some(PySleeve {
            inner: sleeve,
            btm: Arc::clone(self.search.btm()),
        })
    }

    /// Where the search stands: expansions, nodes, capped, exhausted.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let s = self.search.status();
        let d = PyDict::new(py);
        d.set_item("expansions", s.expansions)?;
        d.set_item("nodes", s.nodes)?;
        d.set_item("capped", s.capped)?;
        d.set_item("exhausted", s.exhausted)?;
        Ok(d)
    }
}

/// Sleeve (Definition 4.10): the chain of triangles of a simple dual path, anchor to goal.
#[pyclass(name = "Sleeve", module = "axel._axel", frozen)]
pub struct PySleeve {
    inner: Sleeve,
    btm: Arc<Btm>,
}

#[pymethods]
impl PySleeve {
    /// Triangle indices, anchor's first, goal's last.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.inner.triangles.clone().into_pyarray(py)
    }

    /// Length of the shortest path inside the sleeve, metres.
    #[getter]
    fn shp_length_m(&self) -> f64 {
        self.inner.shp_length_m
    }

    /// The shortest homotopic path (the taut tether) with its intermediate anchors.
    fn shp(&self) -> Result<PyShp> {
        let shp = self.inner.shp(&self.btm)?;
        Ok(PyShp { inner: shp })
    }

    fn __len__(&self) -> usize {
        self.inner.triangles.len()
    }
}

/// Shortest homotopic path (§4.5.3): the taut tether inside a sleeve.
#[pyclass(name = "Shp", module = "axel._axel", frozen)]
pub struct PyShp {
    inner: Shp,
}

#[pymethods]
impl PyShp {
    /// The polyline from the anchor to the goal, (n, 2) metres.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_of(py, &self.inner.path)
    }

    /// Length, metres.
    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.length_m
    }

    /// Intermediate anchors (Definition 4.6) in order: dicts with point, vertex, hole,
    /// obstacle_id and side ("left" = the tether turns counter-clockwise round it).
    #[getter]
    fn anchors<'py>(&self, py: Python<'py>) -> Result<Vec<Bound<'py, PyDict>>> {
        self.inner
            .anchors
            .iter()
            .map(|a| {
                let d = PyDict::new(py);
                d.set_item("point", a.point)?;
                d.set_item("vertex", a.vertex)?;
                d.set_item("hole", a.hole)?;
                d.set_item("obstacle_id", a.obstacle_id)?;
                let side = match a.side {
                    Side::Left => "left",
                    Side::Right => "right",
                };
                d.set_item("side", side)?;
                Ok(d)
            })
            .collect()
    }

    /// SHP edges of the anchor reachable sets (§4.5.5): (anchor_index, from, to) each.
    #[getter]
    fn shp_edges(&self) -> Vec<(usize, [f64; 2], [f64; 2])> {
        self.inner
            .shp_edges
            .iter()
            .map(|e| (e.anchor_index, e.from, e.to))
            .collect()
    }
}

/// Adds the planning classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyRegion>()?;
    m.add_class::<PyBtm>()?;
    m.add_class::<PySleeveIter>()?;
    m.add_class::<PySleeve>()?;
    m.add_class::<PyShp>()?;
    Ok(())
}
