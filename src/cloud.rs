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

/// The radius that would give a point about `neighbours` others, were the
/// valid points spread evenly over their x–y extent (a surface seen from
/// above or in front, as lidar tiles and depth frames are): √(k·A / (π·n)).
/// A hint for a radius that finds nothing, not a rule; `None` for fewer
/// than two valid points or a flat extent.
pub fn radius_for_neighbours(positions: &[[f32; 3]], neighbours: f64) -> Option<f64> {
    let (mut lo, mut hi, mut n) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2], 0usize);
    for p in positions.iter().filter(|p| is_valid_position(p)) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k] as f64);
            hi[k] = hi[k].max(p[k] as f64);
        }
        n += 1;
    }
    let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    (n >= 2 && area > 0.0).then(|| (neighbours * area / (std::f64::consts::PI * n as f64)).sqrt())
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

#[cfg(test)]
mod radius_hint_tests {
    use super::*;

    #[test]
    fn a_grid_s_radius_for_ten_neighbours_is_its_spacing_times_sqrt_10_over_pi() {
        // 100 × 100 points 2 apart: extent 198 × 198, so √(10 · 198² / (π · 10⁴)).
        let grid: Vec<[f32; 3]> = (0..10_000)
            .map(|i| [(i % 100) as f32 * 2.0, (i / 100) as f32 * 2.0, 0.0])
            .collect();
        let r = radius_for_neighbours(&grid, 10.0).unwrap();
        assert!(
            (r - (10.0 * 198.0f64.powi(2) / (std::f64::consts::PI * 1e4)).sqrt()).abs() < 1e-9,
            "{r}"
        );
        assert!((r - 3.5328).abs() < 1e-3, "about 1.77 spacings: {r}");
        assert_eq!(radius_for_neighbours(&grid[..1], 10.0), None);
        assert_eq!(
            radius_for_neighbours(&[[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]], 10.0),
            None
        );
    }
}
