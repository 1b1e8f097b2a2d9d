//! DEM files read a band of rows at a time ([`DemFileRows`], a [`RowSource`] for streaming
//! detection): a `GeoTIFF` decodes only the strips or tiles that hold the band, a PDS3 image
//! reads only the band's lines, a `.npy` seeks to them; an ESRI ASCII grid skips the text
//! before the band (no parsing, but every band scans the file from its start, so big text
//! grids are better converted). Each band is read exactly as a window of the file is, so
//! its heights and holes are those of the whole read.
//!
//! May touch: the file it was opened on (read only).

use std::cell::Cell;
use std::path::{Path, PathBuf};

use super::{DemFormat, Geometry, Raster, asc, geotiff, npy, pds3, read_head};
use crate::Dem;
use crate::detect::RowSource;
use crate::error::{Result, TerrainError};

/// A metric DEM file read band by band.
#[derive(Debug, Clone)]
pub struct DemFileRows {
    path: PathBuf,
    format: DemFormat,
    dims: (usize, usize),
    bytes_read: u64,
}

impl DemFileRows {
    /// Opens `path` and reads its header. Errors on geographic grids (they are resampled to
    /// a metric window first, in memory).
    pub fn open(path: &Path) -> Result<Self> {
        let head = read_head(path)?;
        let format = DemFormat::from_extension(path)
            .or_else(|| DemFormat::sniff(&head))
            .ok_or_else(|| TerrainError::UnknownFormat {
                path: path.to_path_buf(),
            })?;
        let unsupported = |feature: String| TerrainError::Unsupported {
            path: path.to_path_buf(),
            format: format.name(),
            feature,
        };
        let seen: Cell<Option<Geometry>> = Cell::new(None);
        let mut me = Self {
            path: path.to_path_buf(),
            format,
            dims: (0, 0),
            bytes_read: 0,
        };
        // Read one row to learn the geometry (and check that rows can be read).
        me.read_with(&|g| {
            seen.set(Some(*g));
            Ok(Some([0, 0, 1, 1]))
        })?;
        match seen.get() {
            Some(Geometry::Metric { dims, .. }) => {
                me.dims = (dims[0], dims[1]);
                Ok(me)
            }
            _ => Err(unsupported(
                "streaming a geographic grid (resample a --window of it instead)".to_owned(),
            )),
        }
    }

    /// Bytes read from the file so far.
    pub fn bytes_read(&self) -> u64 {
        self.bytes_read
    }

    /// The window `pick` chooses, read as the format reads windows.
    fn read_with(&mut self, pick: &dyn Fn(&Geometry) -> Result<Option<[usize; 4]>>) -> Result<Dem> {
        let (raster, n) = match self.format {
            DemFormat::GeoTiff => geotiff::read_window_file(&self.path, pick)?,
            DemFormat::Pds3 => pds3::read_path(&self.path, pick)?,
            DemFormat::Npy => npy::read_window_path(&self.path, pick)?,
            DemFormat::EsriAscii => asc::read_window_path(&self.path, pick)?,
        };
        self.bytes_read += n;
        match raster {
            Raster::Metric(d) => Ok(d),
            Raster::Geographic(_) => Err(TerrainError::Unsupported {
                path: self.path.clone(),
                format: self.format.name(),
                feature: "streaming a geographic grid".to_owned(),
            }),
        }
    }
}

impl RowSource for DemFileRows {
    fn dims(&self) -> (usize, usize) {
        self.dims
    }

    fn read_rows(&mut self, row0: usize, rows: usize) -> Result<Dem> {
        let w = self.dims.0;
        self.read_with(&|_| Ok(Some([0, row0, w, rows])))
    }
}
