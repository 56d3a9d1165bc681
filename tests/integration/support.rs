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

/// A random cloud in a box of side `side`, from a simple LCG (no test depends on its exact values).
pub fn random_cloud(n: usize, side: f32, seed: u64) -> PointCloud {
    let mut rng = colorsmooth::SplitMix64::new(seed);
    let positions = (0..n)
        .map(|_| {
            if rng.next_f64() < 0.05 {
                [f32::NAN, 0.0, 0.0]
            } else {
                [0, 1, 2].map(|_| rng.next_f64() as f32 * side)
            }
        })
        .collect();
    let colors = (0..n)
        .map(|_| [0, 1, 2].map(|_| (rng.next_u64() % 256) as u8))
        .collect();
    PointCloud::new(positions, colors).unwrap()
}
