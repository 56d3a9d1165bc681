//! The point cloud: positions, colors and, for an organized cloud, its size.
//!
//! Columns rather than structs of points, because the filters read positions
//! and colors separately and the JS boundary hands them over as typed arrays.

use crate::error::{Error, Result};

/// Width × height of an organized cloud (row-major, `width · height = N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridSize {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// N points with f32 positions (metres) and 8-bit RGB colors.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCloud {
    /// `x, y, z` per point; a NaN or infinite coordinate marks an invalid point.
    pub positions: Vec<[f32; 3]>,
    /// `r, g, b` per point.
    pub colors: Vec<[u8; 3]>,
    /// Set when the cloud is organized (an image of points).
    pub grid: Option<GridSize>,
}

/// True when every coordinate is finite (SPEC §1).
#[inline]
pub fn is_valid_position(p: &[f32; 3]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[2].is_finite()
}

impl PointCloud {
    /// A cloud from positions and colors of the same length.
    pub fn new(positions: Vec<[f32; 3]>, colors: Vec<[u8; 3]>) -> Result<Self> {
        check_same_length(positions.len(), colors.len())?;
        Ok(PointCloud {
            positions,
            colors,
            grid: None,
        })
    }

    /// Marks the cloud as organized; `width · height` must equal the point count.
    pub fn with_grid(mut self, width: usize, height: usize) -> Result<Self> {
        if width.checked_mul(height) != Some(self.len()) {
            return Err(Error::LengthMismatch {
                what: format!(
                    "organized size {width}×{height} does not match {} points",
                    self.len()
                ),
            });
        }
        self.grid = Some(GridSize { width, height });
        Ok(self)
    }

    /// Number of points, valid or not.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Which points `colors` gives a different color than the cloud's own:
    /// what a writer rewrites when the caller does not say.
    pub fn changed_points(&self, colors: &[[u8; 3]]) -> Result<Vec<bool>> {
        check_same_length(self.len(), colors.len())?;
        Ok(colors
            .iter()
            .zip(&self.colors)
            .map(|(a, b)| a != b)
            .collect())
    }

    /// Number of points with finite coordinates.
    pub fn valid_count(&self) -> usize {
        self.positions
            .iter()
            .filter(|p| is_valid_position(p))
            .count()
    }
}

/// Positions and colors must describe the same points.
pub fn check_same_length(positions: usize, colors: usize) -> Result<()> {
    if positions != colors {
        return Err(Error::LengthMismatch {
            what: format!("{positions} positions but {colors} colors"),
        });
    }
    Ok(())
}
