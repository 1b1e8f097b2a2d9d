//! The `axel.terrain` side of the module: DEMs (`dem`, their numpy heights `lend`, their
//! georeference `map_frame`, pickling `pickle`, rasterio transforms `transform`, geographic
//! datasets `geographic`), the synthetic wall (`synth`), the terrain planes (`model`),
//! obstacle detection in memory (`detect`) and streamed (`stream`).
//!
//! May touch: its submodules' registration only.

pub mod dem;
pub mod detect;
pub mod geographic;
pub mod lend;
pub mod map_frame;
pub mod model;
pub mod pickle;
pub mod stream;
pub mod synth;
pub mod transform;

use pyo3::prelude::*;

/// Adds the terrain classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> crate::errors::Result<()> {
    m.add_class::<dem::PyDem>()?;
    m.add_class::<model::PyTerrainModel>()?;
    m.add_function(wrap_pyfunction!(synth::synthetic_wall, m)?)?;
    m.add_function(wrap_pyfunction!(pickle::dem_from_pickle, m)?)?;
    m.add_function(wrap_pyfunction!(transform::grid_of_transform, m)?)?;
    geographic::register(m)?;
    detect::register(m)?;
    stream::register(m)?;
    Ok(())
}
