//! `colorsmooth lattice-accuracy`: the lattice (SPEC §3.1) against what it
//! approximates — the exact joint Gaussian over every valid point, uncut by
//! any radius, computed in f64 — for a sample of points: the mean, 99th
//! percentile and largest absolute error in levels (each band of each
//! sampled point one value). The measure by which a lattice's scale and
//! stencil are chosen (issue 24); the exact filters need no such measure.

use std::path::PathBuf;

use colorsmooth::{
    ColorRange, Filter, Method, PointCloud, Result, SmoothOptions, SplitMix64, is_valid_position,
    read_cloud, smooth,
};
use rayon::prelude::*;
use serde_json::json;

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct LatticeAccuracyArgs {
    /// The cloud (any format colorsmooth reads).
    input: PathBuf,
    /// Radius in metres: σs = r/3 unless --sigma-s.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_RADIUS)]
    radius: f64,
    /// Spatial sigma in metres [default: a third of the radius].
    #[arg(long)]
    sigma_s: Option<f64>,
    /// Range sigma in levels.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_SIGMA_C)]
    sigma_c: f64,
    /// rgb (the joint Gaussian) or none (positions only).
    #[arg(long, default_value = "rgb")]
    range: ColorRange,
    /// Points sampled (uniformly among the valid ones).
    #[arg(long, default_value_t = 1000)]
    samples: usize,
    /// Seed of the sample.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// The lattice's error against the exact joint Gaussian, in levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Accuracy {
    /// Points sampled.
    pub samples: usize,
    /// Mean absolute error over every band of every sampled point.
    pub mean: f64,
    /// Its 99th percentile (nearest rank).
    pub p99: f64,
    /// The largest.
    pub max: f64,
}

/// The exact joint Gaussian at point `i`: Σ w c / Σ w over every valid
/// point j (i itself included), w = exp(−|pᵢ − pⱼ|²/(2σs²) − |cᵢ − cⱼ|²/(2σc²))
/// with the color term only for `ColorRange::Rgb`, in f64.
pub fn exact_joint_gaussian(
    cloud: &PointCloud,
    i: usize,
    sigma_s: f64,
    sigma_c: f64,
    range: ColorRange,
) -> [f64; 3] {
    let (p, c) = (cloud.positions[i], cloud.colors[i]);
    let (mut sum, mut weight) = ([0.0f64; 3], 0.0f64);
    for (q, d) in cloud.positions.iter().zip(&cloud.colors) {
        if !is_valid_position(q) {
            continue;
        }
        let spatial: f64 = (0..3).map(|k| (p[k] as f64 - q[k] as f64).powi(2)).sum();
        let color: f64 = match range {
            ColorRange::Rgb => (0..3).map(|k| (c[k] as f64 - d[k] as f64).powi(2)).sum(),
            _ => 0.0,
        };
        let w = (-spatial / (2.0 * sigma_s * sigma_s) - color / (2.0 * sigma_c * sigma_c)).exp();
        for k in 0..3 {
            sum[k] += w * d[k] as f64;
        }
        weight += w;
    }
    sum.map(|s| s / weight)
}

/// The lattice run `options` gives, scored at `samples` valid points drawn
/// with `seed` against [`exact_joint_gaussian`].
pub fn lattice_accuracy(
    cloud: &PointCloud,
    options: &SmoothOptions,
    samples: usize,
    seed: u64,
) -> Result<Accuracy> {
    let lattice = smooth(cloud, options)?;
    let valid: Vec<usize> = (0..cloud.len())
        .filter(|&i| is_valid_position(&cloud.positions[i]))
        .collect();
    let mut rng = SplitMix64::new(seed);
    let picked: Vec<usize> = (0..samples.min(valid.len()))
        .map(|_| valid[(rng.next_f64() * valid.len() as f64) as usize % valid.len()])
        .collect();
    let sigma_s = options.sigma_s_at(options.radius);
    let colors = &lattice.colors;
    let mut errors: Vec<f64> = picked
        .par_iter()
        .flat_map_iter(|&i| {
            let exact = exact_joint_gaussian(cloud, i, sigma_s, options.sigma_c, options.range);
            (0..3).map(move |k| (colors[i][k] as f64 - exact[k]).abs())
        })
        .collect();
    errors.sort_by(f64::total_cmp);
    let n = errors.len();
    let rank = |q: f64| errors[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
    Ok(Accuracy {
        samples: picked.len(),
        mean: errors.iter().sum::<f64>() / n.max(1) as f64,
        p99: if n > 0 { rank(0.99) } else { 0.0 },
        max: errors.last().copied().unwrap_or(0.0),
    })
}

/// The subcommand: one JSON object on stdout.
pub fn lattice_accuracy_command(a: &LatticeAccuracyArgs) -> Result<()> {
    let cloud = read_cloud(&a.input)?;
    let options = SmoothOptions {
        sigma_s: a.sigma_s,
        range: a.range,
        ..SmoothOptions::new(Filter::Lattice, Method::Original)
            .with_radius(a.radius)
            .with_sigma_c(a.sigma_c)
    };
    let accuracy = lattice_accuracy(&cloud, &options, a.samples, a.seed)?;
    println!(
        "{}",
        json!({
            "input": a.input.display().to_string(), "radius": a.radius,
            "sigma_s": options.sigma_s_at(a.radius), "sigma_c": a.sigma_c, "range": options.range.name(),
            "samples": accuracy.samples, "seed": a.seed,
            "mean_abs_error": accuracy.mean, "p99_abs_error": accuracy.p99, "max_abs_error": accuracy.max,
        })
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three points by hand: 0 and 1 a σs apart, 2 far away; colors 0,
    /// 10 and 200 levels in every band, σc = 10.
    #[test]
    fn the_exact_joint_gaussian_by_hand() {
        let cloud = PointCloud::new(
            vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [50.0, 0.0, 0.0]],
            vec![[0, 0, 0], [10, 10, 10], [200, 200, 200]],
        )
        .unwrap();
        // w01 = exp(−1/2 − 3·100/200) = exp(−2) (0.1 m as f32: within 1e-6); w02 ≈ 0.
        let w = (-2.0f64).exp();
        let at0 = exact_joint_gaussian(&cloud, 0, 0.1, 10.0, ColorRange::Rgb);
        assert!((at0[0] - 10.0 * w / (1.0 + w)).abs() < 1e-6, "{at0:?}");
        // Without the color term: w01 = exp(−1/2).
        let w = (-0.5f64).exp();
        let at1 = exact_joint_gaussian(&cloud, 1, 0.1, 10.0, ColorRange::None);
        assert!((at1[2] - 10.0 / (1.0 + w)).abs() < 1e-6, "{at1:?}");
        let far = exact_joint_gaussian(&cloud, 2, 0.1, 10.0, ColorRange::Rgb);
        assert_eq!(far, [200.0; 3]);
    }

    /// On a noisy frame the lattice stays within a level or two of the
    /// joint Gaussian on average (about 0.6–0.9 on the 640×480 frame).
    #[test]
    fn the_lattice_is_close_to_the_joint_gaussian_on_a_noisy_frame() {
        let mut cloud = colorsmooth::make_scene("kinect", 96, 72, false, 0).unwrap();
        cloud.colors =
            colorsmooth::add_noise(&cloud, colorsmooth::Noise::Gaussian { sigma: 10.0 }, 1)
                .unwrap();
        let options = SmoothOptions::new(Filter::Lattice, Method::Original)
            .with_radius(0.08)
            .with_sigma_c(10.0);
        let a = lattice_accuracy(&cloud, &options, 300, 2).unwrap();
        assert_eq!(a.samples, 300);
        assert!(a.mean > 0.0 && a.mean < 1.5, "{a:?}");
        assert!(a.mean <= a.p99 && a.p99 <= a.max, "{a:?}");
    }
}
