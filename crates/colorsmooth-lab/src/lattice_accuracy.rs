//! `colorsmooth lattice-accuracy`: the lattice (SPEC §3.1) against what it
//! approximates — the exact joint Gaussian over every valid point, uncut by
//! any radius, computed in f64 — for a sample of points: the mean, 99th
//! percentile and largest absolute error in levels (each band of each
//! sampled point one value), and the lattice's vertices. The measure by
//! which the lattice's scale α and stencil a are chosen (SPEC §3.1,
//! revision 3): `--features` and `--sides` give a grid of them, scored
//! against one exact computation.

use std::path::PathBuf;

use colorsmooth::{
    ColorRange, Filter, LatticeScale, Method, PointCloud, Result, SmoothOptions, SplitMix64,
    is_valid_position, lattice_with_scale, read_cloud,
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
    /// Scales α of the features to try, comma-separated [default: the
    /// lattice's own].
    #[arg(long, value_delimiter = ',')]
    features: Vec<f64>,
    /// Stencil weights a to try ([a, 1 − 2a, a]), comma-separated
    /// [default: the lattice's own].
    #[arg(long, value_delimiter = ',')]
    sides: Vec<f32>,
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

/// The exact joint Gaussian at a sample of valid points: what every
/// lattice of a grid is scored against.
pub struct ExactSample {
    /// The sampled points (uniformly among the valid ones, with repeats).
    pub points: Vec<usize>,
    /// The exact value at each.
    pub exact: Vec<[f64; 3]>,
}

impl ExactSample {
    /// [`exact_joint_gaussian`] at `samples` valid points of `cloud` drawn
    /// with `seed`.
    pub fn draw(
        cloud: &PointCloud,
        [sigma_s, sigma_c]: [f64; 2],
        range: ColorRange,
        samples: usize,
        seed: u64,
    ) -> Self {
        let valid: Vec<usize> = (0..cloud.len())
            .filter(|&i| is_valid_position(&cloud.positions[i]))
            .collect();
        let mut rng = SplitMix64::new(seed);
        let points: Vec<usize> = (0..samples.min(valid.len()))
            .map(|_| valid[(rng.next_f64() * valid.len() as f64) as usize % valid.len()])
            .collect();
        let exact = (points.par_iter())
            .map(|&i| exact_joint_gaussian(cloud, i, sigma_s, sigma_c, range))
            .collect();
        ExactSample { points, exact }
    }

    /// The errors of `colors` (a whole cloud's) at the sample.
    pub fn score(&self, colors: &[[u8; 3]]) -> Accuracy {
        let mut errors: Vec<f64> = (self.points.iter().zip(&self.exact))
            .flat_map(|(&i, exact)| (0..3).map(move |k| (colors[i][k] as f64 - exact[k]).abs()))
            .collect();
        errors.sort_by(f64::total_cmp);
        let n = errors.len();
        let rank = |q: f64| errors[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Accuracy {
            samples: self.points.len(),
            mean: errors.iter().sum::<f64>() / n.max(1) as f64,
            p99: if n > 0 { rank(0.99) } else { 0.0 },
            max: errors.last().copied().unwrap_or(0.0),
        }
    }
}

/// The subcommand: a JSON line per (α, a) of the grid.
pub fn lattice_accuracy_command(a: &LatticeAccuracyArgs) -> Result<()> {
    let options = SmoothOptions {
        sigma_s: a.sigma_s,
        range: a.range,
        ..SmoothOptions::new(Filter::Lattice, Method::Original)
            .with_radius(a.radius)
            .with_sigma_c(a.sigma_c)
    };
    options.validate()?;
    let sigma_s = options.sigma_s_at(a.radius);
    let cloud = read_cloud(&a.input)?;
    let chosen = LatticeScale::CHOSEN;
    let features = if a.features.is_empty() {
        vec![chosen.features]
    } else {
        a.features.clone()
    };
    let sides = if a.sides.is_empty() {
        vec![chosen.side]
    } else {
        a.sides.clone()
    };
    let sample = ExactSample::draw(&cloud, [sigma_s, a.sigma_c], a.range, a.samples, a.seed);
    for &alpha in &features {
        for &side in &sides {
            if !(alpha > 0.0 && alpha.is_finite() && side > 0.0 && side < 0.5) {
                return Err(colorsmooth::Error::InvalidParameter {
                    name: "features/sides",
                    value: format!("α = {alpha}, a = {side}"),
                    reason: "α must be > 0 and a within (0, 0.5)",
                });
            }
            let scale = LatticeScale {
                features: alpha,
                side,
            };
            let lattice = lattice_with_scale(&cloud, sigma_s, a.sigma_c, a.range, scale);
            let accuracy = sample.score(&lattice.colors);
            println!(
                "{}",
                json!({
                    "input": a.input.display().to_string(), "radius": a.radius,
                    "sigma_s": sigma_s, "sigma_c": a.sigma_c, "range": a.range.name(),
                    "features": alpha, "side": side, "vertices": lattice.vertices,
                    "samples": accuracy.samples, "seed": a.seed,
                    "mean_abs_error": accuracy.mean, "p99_abs_error": accuracy.p99, "max_abs_error": accuracy.max,
                })
            );
        }
    }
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
        let sample = ExactSample::draw(&cloud, [0.08 / 3.0, 10.0], ColorRange::Rgb, 300, 2);
        let lattice = lattice_with_scale(
            &cloud,
            0.08 / 3.0,
            10.0,
            ColorRange::Rgb,
            LatticeScale::CHOSEN,
        );
        let a = sample.score(&lattice.colors);
        assert_eq!(a.samples, 300);
        assert!(a.mean > 0.0 && a.mean < 1.5, "{a:?}");
        assert!(a.mean <= a.p99 && a.p99 <= a.max, "{a:?}");
    }

    /// SPEC §3.1 (revision 3): the chosen scale and stencil are no less
    /// accurate than the paper's lattice, with fewer vertices, on clouds
    /// they were not chosen on — a noisy 160×120 frame and a real scan
    /// (the Potree lion's LAZ tile) — at r = 0.05 and 0.11.
    #[test]
    fn the_chosen_lattice_is_as_accurate_as_the_paper_s_with_fewer_vertices() {
        let mut frame = colorsmooth::make_scene("kinect", 160, 120, true, 0).unwrap();
        frame.colors =
            colorsmooth::add_noise(&frame, colorsmooth::Noise::Gaussian { sigma: 10.0 }, 1)
                .unwrap();
        let lion = colorsmooth::read_cloud(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../tests/fixtures/potree/lion_r25.laz"),
        )
        .unwrap();
        for (name, cloud) in [("frame", &frame), ("lion", &lion)] {
            for r in [0.05, 0.11] {
                let sigmas = [r / 3.0, 10.0];
                let sample = ExactSample::draw(cloud, sigmas, ColorRange::Rgb, 1000, 1);
                let run = |scale| lattice_with_scale(cloud, r / 3.0, 10.0, ColorRange::Rgb, scale);
                let (paper, chosen) = (run(LatticeScale::PAPER), run(LatticeScale::CHOSEN));
                let (e_paper, e_chosen) =
                    (sample.score(&paper.colors), sample.score(&chosen.colors));
                assert!(
                    e_chosen.mean <= e_paper.mean,
                    "{name} r = {r}: {e_chosen:?} against the paper's {e_paper:?}"
                );
                assert!(chosen.vertices < paper.vertices, "{name} r = {r}");
            }
        }
    }
}
