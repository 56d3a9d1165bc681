//! The four neighbourhood filters of SPEC §3, applied to one point over its
//! neighbourhood (the lattice of §3.1 is global: `lattice.rs`).
//!
//! Every kernel reads only input colors. Mean and median (a counting sort)
//! are exact integer arithmetic; Gaussian and bilateral weights are f64, the
//! spatial ones for a whole neighbourhood at once through a polynomial `exp`
//! that the compiler vectorizes ([`spatial_weights`]), summed in neighbour
//! order — the same arithmetic on every target, so the native and wasm builds
//! agree bit for bit.

use crate::neighbors::{NeighborIndex, Neighborhood, squared_bound};
use crate::options::{ColorRange, Filter, SmoothOptions, default_sigma_s};

/// A filter with its per-run constants (the bilateral range table).
pub struct Kernel {
    filter: Filter,
    range: ColorRange,
    /// σs when given (else [`default_sigma_s`] of the radius in use).
    sigma_s: Option<f64>,
    /// `2σc²`.
    two_sigma_c2: f64,
    /// `exp(−d²/(2σc²))` for a band difference d = 0..=255.
    band_range: [f64; 256],
}

/// Scratch reused between points by one worker, so the hot loop never allocates.
#[derive(Default)]
pub struct Scratch {
    /// Per band, how many neighbours have each level (the median's counting sort).
    level_counts: Vec<[u32; 256]>,
    weights: Vec<f64>,
}

impl Kernel {
    /// The kernel for these options (assumed validated).
    pub fn new(options: &SmoothOptions) -> Self {
        let two_sigma_c2 = 2.0 * options.sigma_c * options.sigma_c;
        let band_range = std::array::from_fn(|d| libm::exp(-((d * d) as f64) / two_sigma_c2));
        Kernel {
            filter: options.filter,
            range: options.range,
            sigma_s: options.sigma_s,
            two_sigma_c2,
            band_range,
        }
    }

    /// The new color of the point with color `center`, over `neighbors`
    /// (never empty: the point itself is in it), all within `radius`.
    pub fn apply(
        &self,
        center: [u8; 3],
        neighbors: &Neighborhood,
        colors: &[[u8; 3]],
        radius: f64,
        scratch: &mut Scratch,
    ) -> [u8; 3] {
        let spatial = |weights: &mut Vec<f64>| {
            let sigma_s = (self.sigma_s).unwrap_or_else(|| default_sigma_s(self.filter, radius));
            spatial_weights(neighbors.squared_distances(), radius, sigma_s, weights);
        };
        match (self.filter, self.range) {
            (Filter::Mean, _) => mean(neighbors, colors),
            (Filter::Median, _) => median(neighbors, colors, &mut scratch.level_counts),
            // A bilateral without a range term (refused by SmoothOptions::validate)
            // would be the Gaussian; the lattice is sliced by the Smoother, and
            // over one neighbourhood it is what it approximates: the Gaussian
            // (range none) or the exact rgb bilateral.
            (Filter::Gaussian, _)
            | (Filter::Bilateral, ColorRange::None)
            | (Filter::Lattice, ColorRange::None) => {
                spatial(&mut scratch.weights);
                gaussian(neighbors, colors, &scratch.weights)
            }
            (Filter::Bilateral, ColorRange::Band) => {
                spatial(&mut scratch.weights);
                self.bilateral_band(center, neighbors, colors, &scratch.weights)
            }
            (Filter::Bilateral | Filter::Lattice, ColorRange::Rgb)
            | (Filter::Lattice, ColorRange::Band) => {
                spatial(&mut scratch.weights);
                self.bilateral_rgb(center, neighbors, colors, &scratch.weights)
            }
        }
    }

    /// The new color over S(center, radius) folded straight from the index
    /// (`center` a valid point of it) and that set's size, for the filters
    /// whose sums do not depend on the members' order (mean, median); None
    /// for the weighted ones.
    pub fn fold(
        &self,
        index: &NeighborIndex,
        center: usize,
        radius: f64,
        scratch: &mut Scratch,
    ) -> Option<([u8; 3], u32)> {
        match self.filter {
            Filter::Mean => {
                let mut sum = [0; 3];
                let count = index.fold_levels(center, radius, &mut sum, add_levels);
                Some((rounded_mean(sum, count), count))
            }
            Filter::Median => {
                let counts = &mut scratch.level_counts;
                counts.resize(3, [0; 256]);
                let count = index.fold_levels(center, radius, counts, |c, inside, levels| {
                    count_levels(c, inside, levels)
                });
                Some((lower_median(counts, count), count))
            }
            Filter::Gaussian | Filter::Bilateral | Filter::Lattice => None,
        }
    }

    fn bilateral_band(
        &self,
        center: [u8; 3],
        neighbors: &Neighborhood,
        colors: &[[u8; 3]],
        spatial: &[f64],
    ) -> [u8; 3] {
        let mut num = [0.0f64; 3];
        let mut den = [0.0f64; 3];
        for (&j, &ws) in neighbors.indices().iter().zip(spatial) {
            let c = colors[j as usize];
            for b in 0..3 {
                let w = ws * self.band_range[center[b].abs_diff(c[b]) as usize];
                num[b] += w * c[b] as f64;
                den[b] += w;
            }
        }
        std::array::from_fn(|b| round_to_level(num[b] / den[b]))
    }

    fn bilateral_rgb(
        &self,
        center: [u8; 3],
        neighbors: &Neighborhood,
        colors: &[[u8; 3]],
        spatial: &[f64],
    ) -> [u8; 3] {
        shared_weight_mean(neighbors, colors, spatial, |c, ws| {
            let dc2: u32 = (0..3)
                .map(|b| (center[b].abs_diff(c[b]) as u32).pow(2))
                .sum();
            ws * libm::exp(-(dc2 as f64) / self.two_sigma_c2)
        })
    }
}

/// `e^−t` for t in [0, 1/2], as `e^−1/4 · e^−u` with u = t − 1/4 and the
/// Taylor polynomial of degree 10 in u (relative error below 1e-14);
/// branch-free so a loop of it vectorizes.
#[inline]
fn exp_neg_small(t: f64) -> f64 {
    const INV_FACTORIALS: [f64; 10] = [
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        1.0 / 2.0,
        1.0,
    ];
    /// e^−1/4.
    const E_QUARTER: f64 = 0.778_800_783_071_404_9;
    let x = 0.25 - t;
    let mut p = INV_FACTORIALS[0];
    for c in &INV_FACTORIALS[1..] {
        p = p * x + c;
    }
    (p * x + 1.0) * E_QUARTER
}

/// `exp(−d²/(2σs²))` for every squared distance (all within `radius`), into
/// `out`. With the default σs = r every exponent is at most 1/2 and one
/// polynomial serves; larger
/// ones are scaled by 2^−m and squared back m times (m ≤ 8, relative error
/// below 1e-11), and only beyond e^−128 does libm's `exp` take over.
pub fn spatial_weights(d2: &[f64], radius: f64, sigma_s: f64, out: &mut Vec<f64>) {
    let inverse = 1.0 / (2.0 * sigma_s * sigma_s);
    // Every d² is within the radius's bound, so that bounds the exponents
    // (with a hair of slack: the polynomial is good a little past 1/2).
    let t_max = squared_bound(radius) * inverse / (1.0 + 1e-6);
    let mut m = 0;
    while m <= 8 && t_max * 0.5f64.powi(m) > 0.5 {
        m += 1;
    }
    out.clear();
    match m {
        0 => out.extend(d2.iter().map(|d2| exp_neg_small(d2 * inverse))),
        1..=8 => {
            let scale = inverse * 0.5f64.powi(m);
            out.extend(d2.iter().map(|d2| {
                let mut e = exp_neg_small(d2 * scale);
                for _ in 0..m {
                    e *= e;
                }
                e
            }));
        }
        _ => out.extend(d2.iter().map(|d2| libm::exp(-d2 * inverse))),
    }
}

/// Round half away from zero, clamp to 0..=255 (SPEC §3); NaN gives 0.
/// Clamped first, so that the value is a non-negative f64 whose fraction
/// `c − trunc(c)` is exact: the same levels as `v.round().clamp(0, 255)`
/// without the library call `round` is on baseline x86-64 and in wasm, in
/// the read-out of every smoothed point (docs/performance.md).
#[inline]
pub fn round_to_level(v: f64) -> u8 {
    let clamped = v.clamp(0.0, 255.0);
    let whole = clamped as u8;
    whole + u8::from(clamped - f64::from(whole) >= 0.5)
}

/// Adds a candidate's levels to per-band sums, weighted by `inside` (0 or 1).
#[inline(always)]
fn add_levels(sum: &mut [u64; 3], inside: u32, c: [u8; 3]) {
    for b in 0..3 {
        sum[b] += (inside * c[b] as u32) as u64;
    }
}

/// The rounded mean of `count` levels summing to `sum`, per band.
fn rounded_mean(sum: [u64; 3], count: u32) -> [u8; 3] {
    let count = count as u64;
    // floor(sum/n + 1/2) exactly: the values are non-negative, so half goes up.
    sum.map(|s| ((2 * s + count) / (2 * count)).min(255) as u8)
}

fn mean(neighbors: &Neighborhood, colors: &[[u8; 3]]) -> [u8; 3] {
    let mut sum = [0; 3];
    for &j in neighbors.indices() {
        add_levels(&mut sum, 1, colors[j as usize]);
    }
    rounded_mean(sum, neighbors.len() as u32)
}

fn gaussian(neighbors: &Neighborhood, colors: &[[u8; 3]], spatial: &[f64]) -> [u8; 3] {
    shared_weight_mean(neighbors, colors, spatial, |_, ws| ws)
}

/// Σ w·c / Σ w per band with one weight per neighbour for all three bands
/// (Gaussian; bilateral `rgb`), from the neighbour's color and spatial weight.
fn shared_weight_mean(
    neighbors: &Neighborhood,
    colors: &[[u8; 3]],
    spatial: &[f64],
    weight: impl Fn([u8; 3], f64) -> f64,
) -> [u8; 3] {
    let mut num = [0.0f64; 3];
    let mut den = 0.0f64;
    for (&j, &ws) in neighbors.indices().iter().zip(spatial) {
        let c = colors[j as usize];
        let w = weight(c, ws);
        for b in 0..3 {
            num[b] += w * c[b] as f64;
        }
        den += w;
    }
    std::array::from_fn(|b| round_to_level(num[b] / den))
}

/// Counts a candidate's levels per band, weighted by `inside` (0 or 1).
#[inline(always)]
fn count_levels(counts: &mut [[u32; 256]], inside: u32, c: [u8; 3]) {
    for (band, &v) in counts.iter_mut().zip(&c) {
        band[v as usize] += inside;
    }
}

/// The lower median per band by counting: levels are 0..=255, so a count
/// per level and a walk up to the ⌊(|S| − 1)/2⌋-th value beats selecting
/// among the values. The counts are zeroed for the next point.
fn lower_median(counts: &mut [[u32; 256]], count: u32) -> [u8; 3] {
    let k = (count - 1) / 2;
    let mut median = [255; 3];
    for (level, band) in median.iter_mut().zip(counts.iter_mut()) {
        let mut below = 0;
        if let Some(v) = band.iter().position(|&c| {
            below += c;
            below > k
        }) {
            *level = v as u8;
        }
        band.fill(0);
    }
    median
}

fn median(neighbors: &Neighborhood, colors: &[[u8; 3]], counts: &mut Vec<[u32; 256]>) -> [u8; 3] {
    counts.resize(3, [0; 256]);
    for &j in neighbors.indices() {
        count_levels(counts, 1, colors[j as usize]);
    }
    lower_median(counts, neighbors.len() as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_round_half_away_from_zero_and_clamp() {
        let reference = |v: f64| v.round().clamp(0.0, 255.0) as u8;
        let mut rng = crate::rng::SplitMix64::new(3);
        let special = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            0.5,
            -0.5,
            0.49999999999999994,
            254.5,
            254.49999999999997,
            255.0,
            255.5,
            256.0,
            -1e300,
            1e300,
            f64::MIN_POSITIVE,
        ];
        let halves = (0..=512).map(|k| k as f64 / 2.0 - 0.5);
        let near = halves.clone().flat_map(|h| [h.next_down(), h.next_up()]);
        let random = (0..100_000).map(|_| rng.next_f64() * 300.0 - 20.0);
        for v in special.into_iter().chain(halves).chain(near).chain(random) {
            assert_eq!(round_to_level(v), reference(v), "{v:e}");
        }
        assert_eq!(
            (
                round_to_level(2.5),
                round_to_level(253.5),
                round_to_level(f64::NAN)
            ),
            (3, 254, 0)
        );
    }

    #[test]
    fn spatial_weights_agree_with_libm_exp() {
        // Distances up to r = 0.1 and σs from r (exponents ≤ 1/2) down to r/40
        // (exponents up to 800, past the squaring range into libm's).
        let d2: Vec<f64> = (0..=1000).map(|k| (k as f64 * 1e-4).powi(2)).collect();
        let mut weights = Vec::new();
        for sigma_s in [0.1, 0.07, 0.05, 0.02, 0.01, 0.005, 0.0025] {
            spatial_weights(&d2, 0.1, sigma_s, &mut weights);
            for (&d2, &w) in d2.iter().zip(&weights) {
                let exact = libm::exp(-d2 / (2.0 * sigma_s * sigma_s));
                assert!(
                    (w - exact).abs() <= 1e-11 * exact,
                    "σs {sigma_s}, d² {d2}: {w} vs {exact}"
                );
            }
        }
    }
}
