//! `_error_samples()`: one error of every variant of every crate's enum, raised through the
//! one conversion (`errors`), for the tests of what Python sees (`test_error_fields.py`,
//! which knows the values given here and checks every attribute).
//!
//! May touch: the axel crates' error enums, pyo3.

use std::io::ErrorKind;
use std::path::PathBuf;

use axel_dyn::DynError as D;
use axel_hw::HwError as H;
use axel_hw::canopen::sdo_abort::AbortCode;
use axel_plan::PlanError as P;
use axel_terrain::TerrainError as T;
use pyo3::prelude::*;

use super::Error;

/// A file of the samples.
fn path() -> PathBuf {
    PathBuf::from("/data/dem.tif")
}

/// The axel-terrain samples, in declaration order (`NoBodyRadius` twice: with and without a
/// body name).
fn terrain() -> Vec<T> {
    vec![
        T::InvalidDims {
            width: 3,
            height: 0,
            reason: "no rows",
        },
        T::TooLarge {
            width: 70_000,
            height: 80_000,
            max: 1_000_000,
        },
        T::LengthMismatch {
            width: 4,
            height: 5,
            expected: 20,
            got: 19,
        },
        T::InvalidCellSize {
            cell_x: -0.25,
            cell_y: f64::INFINITY,
        },
        T::NonFiniteHeight {
            col: 7,
            row: 11,
            value: f64::NAN,
        },
        T::WindowOutOfRange {
            col0: 1,
            col1: 12,
            row0: 2,
            row1: 13,
            width: 10,
            height: 9,
        },
        T::WindowOffDem {
            x_min: 5000.0,
            y_min: 0.0,
            x_max: 6000.0,
            y_max: 100.0,
            dem_x_min: -0.5,
            dem_y_min: -1599.5,
            dem_x_max: 299.5,
            dem_y_max: 0.5,
            units: "metres",
        },
        T::CellGivenTwice {
            path: path(),
            cell_x: 2.0,
            cell_y: 2.5,
        },
        T::InvalidParameter {
            name: "band_rows",
            value: 0.5,
            reason: "must be whole",
        },
        T::NoSlopeSample {
            width: 6,
            height: 1,
        },
        T::Io {
            path: path(),
            source: ErrorKind::NotFound.into(),
        },
        T::UnknownFormat { path: path() },
        T::NotFormat {
            path: path(),
            format: "GeoTIFF",
            found: "PK".to_owned(),
        },
        T::Truncated {
            path: path(),
            format: "npy",
            needed: 4096,
            available: 100,
        },
        T::Malformed {
            path: path(),
            format: "PDS3",
            reason: "no LINES".to_owned(),
        },
        T::UnsupportedSample {
            path: path(),
            format: "GeoTIFF",
            sample: "complex int16".to_owned(),
        },
        T::UnsupportedCompression {
            path: path(),
            compression: "JPEG".to_owned(),
            code: 7,
        },
        T::Unsupported {
            path: path(),
            format: "ASCII grid",
            feature: "Fortran order".to_owned(),
        },
        T::DataMismatch {
            path: path(),
            format: "npy",
            width: 3,
            height: 2,
            expected: 6,
            got: 5,
        },
        T::BadDem {
            path: path(),
            source: Box::new(T::InvalidCellSize {
                cell_x: 0.0,
                cell_y: 1.0,
            }),
        },
        T::CannotWrite {
            path: path(),
            format: "ASCII grid",
            reason: "cells not square".to_owned(),
        },
        T::NoBodyRadius {
            body: Some("Vesta".to_owned()),
        },
        T::NoBodyRadius { body: None },
        T::ModelMismatch {
            dem_rows: 30,
            model_rows: 29,
        },
        T::Cancelled { what: "detection" },
    ]
}

/// The axel-dyn samples, in declaration order.
fn dynamics() -> Vec<D> {
    vec![
        D::InvalidParameter {
            name: "mass_kg",
            value: f64::NAN,
            reason: "must be finite",
        },
        D::Parse {
            format: "TOML",
            message: "line 3".to_owned(),
        },
        D::Io {
            path: "/rovers/axel.toml".into(),
            source: ErrorKind::NotFound.into(),
        },
        D::UnknownPreset {
            name: "axel9".to_owned(),
        },
        D::Write {
            source: ErrorKind::PermissionDenied.into(),
        },
        D::NoStaticEquilibrium {
            scenario: "ledge climb",
            reason: "arm too short",
        },
        D::TetherOverload {
            time_s: 1.25,
            tension_n: 812.5,
            rating_n: 800.0,
        },
        D::Solver {
            problem: "contact forces",
            status: "PrimalInfeasible".to_owned(),
        },
        D::Cancelled { time_s: 3.5 },
    ]
}

/// The axel-plan samples, in declaration order (`PointBlocked` twice: an obstacle and no
/// data), `Infeasible` excepted (it needs a planner's verdicts; the planner's tests raise
/// it for real).
fn plan() -> Vec<P> {
    vec![
        P::InvalidParameter {
            name: "mu",
            value: -0.5,
            reason: "must be >= 0",
        },
        P::InvalidPolygon {
            which: "obstacle 4".to_owned(),
            reason: "self-intersecting",
        },
        P::InvalidGeometry {
            what: "touching rings",
        },
        P::PointOutsideRegion {
            what: "goal",
            x: 12.5,
            y: -3.25,
        },
        P::TetherLeavesRegion { segment: 6 },
        P::TetherWindsAround { triangle: 77 },
        P::ObstacleSplitsRegion { hole: 2 },
        P::HoleTouches {
            hole: 1,
            by: "obstacle 12".to_owned(),
        },
        P::RoverOffTether {
            x: 4.0,
            y: 9.5,
            distance_m: 2.75,
            tolerance_m: 0.5,
        },
        P::ObstacleOnLaidTether { obstacle_id: 31 },
        P::Serialise {
            what: "plan",
            message: "key must be a string".to_owned(),
        },
        P::GeoJson {
            what: "no features".to_owned(),
        },
        P::PointOffDem {
            what: "anchor",
            x: -1.0,
            y: 2.0,
            extent: [0.0, 10.0, 0.5, 20.5],
        },
        P::PointBlocked {
            what: "goal",
            x: 3.0,
            y: 4.0,
            by: "obstacle 9".to_owned(),
            obstacle_id: Some(9),
        },
        P::PointBlocked {
            what: "anchor",
            x: 3.0,
            y: 4.0,
            by: "no data".to_owned(),
            obstacle_id: None,
        },
        P::RegionSeparated {
            obstacles: vec![3, 8, 21],
            nodata: true,
        },
        P::Dyn(D::UnknownPreset {
            name: "axel7".to_owned(),
        }),
        P::Terrain(T::Cancelled { what: "outlines" }),
        P::Io {
            path: "/out/plan.png".to_owned(),
            source: ErrorKind::PermissionDenied.into(),
        },
    ]
}

/// The axel-hw samples, in declaration order.
fn hardware() -> Vec<H> {
    vec![
        H::BadAddress {
            address: "tcp:can0".to_owned(),
            reason: "unknown scheme".to_owned(),
        },
        H::io("opening can0", ErrorKind::NotFound.into()),
        H::InvalidFrame("9 data bytes".to_owned()),
        H::BusOff {
            bus: "can1".to_owned(),
        },
        H::Slcan {
            line: "t12".to_owned(),
            reason: "too short",
        },
        H::SdoAbort {
            node: 3,
            index: 0x6040,
            subindex: 2,
            code: AbortCode::TOGGLE,
        },
        H::Timeout {
            what: "SDO upload".to_owned(),
            timeout_ms: 250,
        },
        H::Protocol {
            node: 7,
            reason: "toggle bit".to_owned(),
        },
        H::InvalidParameter {
            name: "node_id",
            value: "200".to_owned(),
            reason: "1..=127",
        },
        H::Parse {
            what: "fault spec".to_owned(),
            message: "unknown leg".to_owned(),
        },
        H::SupervisorStop {
            what: "the start-up".to_owned(),
            reason: "operator stop at 0.050 s".to_owned(),
        },
        H::Plant(D::Cancelled { time_s: 2.5 }),
        H::Mcap {
            path: "/logs/run.mcap".to_owned(),
            message: "bad magic".to_owned(),
        },
        H::Unsupported("socketcan"),
    ]
}

/// One exception of every error variant, as the bindings raise them: axel-terrain's, then
/// axel-dyn's, axel-plan's and axel-hw's, each in declaration order.
#[pyfunction]
#[pyo3(name = "_error_samples")]
pub fn error_samples(py: Python<'_>) -> Vec<Py<PyAny>> {
    let errors = (terrain().into_iter().map(Error::Terrain))
        .chain(dynamics().into_iter().map(Error::Dyn))
        .chain(plan().into_iter().map(Error::Plan))
        .chain(hardware().into_iter().map(Error::Hw));
    errors
        .map(|e| PyErr::from(e).into_value(py).into_any())
        .collect()
}
