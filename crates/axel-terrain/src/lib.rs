//! Terrain for tethered rovers: DEMs, the synthetic crater wall, terrain planes and
//! sloped-terrain obstacle detection (thesis §4.3, §4.4, §4.7).
//!
//! Entry points:
//! - [`Dem`]: a digital elevation model (row-major heights, cell size, origin, no-data mask,
//!   georeference); [`read_dem`] / [`write_dem`] choose a file format by extension and
//!   magic bytes; [`load_dem`] reads a window (map or lon/lat coordinates) and resamples
//!   geographic grids ([`GeoGrid`]) to a local azimuthal-equidistant grid;
//!   [`Dem::map_to_dem`] / [`Dem::dem_to_map`] convert map coordinates (as QGIS shows them)
//!   to the DEM frame and back; [`strip()`] cuts a strip along any direction.
//! - [`synthetic_wall`]: the seeded stand-in for the LOLA strip of Shackleton's north wall;
//!   [`planted_features`]: the craters and boulders it planted (ground truth).
//! - [`TerrainModel`]: one plane per DEM row, classed tether-free or tether-demand (§4.3).
//! - [`LocalPlanes`]: a least-squares plane at every cell over a rover's footprint (the
//!   true slope and fall line under the rover).
//! - [`detect_obstacles`]: obstacles by sloped-terrain compatibility (Definition 4.4).
//!
//! May depend on: rayon, tiff, serde, serde_json, png, thiserror — no other axel crate.

mod dem;
mod detect;
mod error;
mod formats;
mod geographic;
mod georef;
mod heights;
mod local_plane;
mod planes;
mod progress;
mod strip;
mod synth;

pub use dem::Dem;
pub use detect::{
    CellBox, DemRows, DetectionParams, DetectionStats, LabelSink, MemoryFit, NoLabels, Obstacle,
    ObstacleClass, ObstacleMap, Outline, RowSource, StreamOptions, StreamedObstacles,
    detect_obstacles, detect_obstacles_streaming, detect_obstacles_streaming_to,
    detect_obstacles_streaming_to_with, detect_obstacles_streaming_with, detect_obstacles_with,
    obstacles_geojson, obstacles_geojson_in_rows, obstacles_geojson_value, obstacles_png,
    sloped_compatible, write_labels, write_obstacles_geojson, write_obstacles_png,
};
pub use error::{FieldValue, Result, TerrainError};
pub use formats::{
    CellSource, DemFileRows, DemFormat, LoadOptions, LoadedDem, LoadedStrip, Raster,
    TiffCompression, cell_source, load_dem, load_strip, map_window_cells, read_dem, read_dem_bytes,
    read_geotiff_window_bytes, read_npy_with_cell, read_raster, read_raster_bytes,
    read_text_or_npy_window_bytes, write_dem, write_geotiff, write_geotiff_tiled,
    write_label_geotiff,
};
pub use geographic::{Body, GeoGeometry, GeoGrid, LocalGrid, ResampleReport};
pub use georef::{
    Aeqd, AffineFrame, MapFrame, PixelAnchor, PixelGrid, body_radius_m, great_circle_m,
    wkt_crs_name,
};
pub use heights::SharedHeights;
pub use local_plane::{LocalPlanes, footprint_half_cells};
pub use planes::{PlaneClass, PlaneParams, PlaneRun, TerrainModel, TerrainPlane};
pub use progress::ProgressHook;
pub use strip::{aeqd_name, strip, strip_window};
pub use synth::{
    FeatureKind, PlantedFeature, WallParams, planted_features, synthetic_wall, synthetic_wall_with,
};
