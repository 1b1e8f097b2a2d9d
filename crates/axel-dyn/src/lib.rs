//! Dynamics of the tethered Axel rover: parameters, the multiple-model Euler–Lagrange system
//! with no-slip constraints and power-dissipation slip, the unilateral tether, the
//! quasi-static model, controllability tests, tension prediction and wheel–terrain models
//! (thesis §4.2, §4.5.5, §4.6, chapter 5, chapter 3).
//!
//! May depend on: nalgebra, clarabel, serde, num-dual, thiserror — no other axel crate.

mod error;

pub use error::{DynError, Result};

// --- dynamics: rover description, Lagrangian model, constraints, slip, tether, integrator ---

// --- statics: tension prediction, ledge climb, wheels, quasi-static model, controllability ---
