//! Small clouds the tests share.

use colorsmooth::PointCloud;

/// Points on the x axis with gray colors.
pub fn line(xs: &[f32], grays: &[u8]) -> PointCloud {
    PointCloud::new(
        xs.iter().map(|&x| [x, 0.0, 0.0]).collect(),
        grays.iter().map(|&g| [g; 3]).collect(),
    )
    .unwrap()
}
