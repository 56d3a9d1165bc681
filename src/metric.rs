//! Quality of a result against a reference: UQI per band, MSE and PSNR (SPEC §8).
//!
//! The universal quality index of Wang and Bovik, as the paper's eq. 3–6:
//! sample (n − 1) statistics over the points valid in both clouds. The
//! windowed form is the index as Wang and Bovik defined it for images: Q over
//! every 8×8 window of an organized cloud, averaged.

use crate::cloud::{GridSize, PointCloud, is_valid_position};
use crate::error::{Error, Result};

/// UQI, its three per-band Q values, MSE and PSNR over `n` points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// Mean of the three band Q values, in [−1, 1].
    pub uqi: f64,
    /// Q of red, green, blue.
    pub bands: [f64; 3],
    /// Mean squared error over the three bands pooled.
    pub mse: f64,
    /// `10·log10(255²/MSE)`; infinite when MSE = 0.
    pub psnr: f64,
    /// Points valid in both clouds.
    pub n: usize,
}

/// Compares `other` with `reference` over the points valid in both.
pub fn quality(reference: &PointCloud, other: &PointCloud) -> Result<Quality> {
    let valid = valid_in_both(reference, other)?;
    quality_of_colors(&reference.colors, &other.colors, |i| valid[i])
}

/// Which points are valid in both clouds (of the same size, else an error).
fn valid_in_both(reference: &PointCloud, other: &PointCloud) -> Result<Vec<bool>> {
    if reference.len() != other.len() {
        return Err(Error::LengthMismatch {
            what: format!(
                "the clouds have {} and {} points",
                reference.len(),
                other.len()
            ),
        });
    }
    Ok(reference
        .positions
        .iter()
        .zip(&other.positions)
        .map(|(p, q)| is_valid_position(p) && is_valid_position(q))
        .collect())
}

/// As [`quality`], on color arrays; `valid(i)` says which points count.
pub fn quality_of_colors(
    reference: &[[u8; 3]],
    other: &[[u8; 3]],
    valid: impl Fn(usize) -> bool,
) -> Result<Quality> {
    if reference.len() != other.len() {
        return Err(Error::LengthMismatch {
            what: format!(
                "the color arrays have {} and {} points",
                reference.len(),
                other.len()
            ),
        });
    }
    let points: Vec<usize> = (0..reference.len()).filter(|&i| valid(i)).collect();
    let n = points.len();
    if n < 2 {
        return Err(Error::TooFewPoints { valid: n });
    }
    let nf = n as f64;
    let mut bands = [0.0; 3];
    let mut squared_error = 0.0;
    for b in 0..3 {
        let (mut sp, mut sq) = (0.0, 0.0);
        for &i in &points {
            sp += reference[i][b] as f64;
            sq += other[i][b] as f64;
        }
        let (mp, mq) = (sp / nf, sq / nf);
        let (mut vp, mut vq, mut cov) = (0.0, 0.0, 0.0);
        let mut identical = true;
        for &i in &points {
            let (p, q) = (reference[i][b] as f64, other[i][b] as f64);
            vp += (p - mp) * (p - mp);
            vq += (q - mq) * (q - mq);
            cov += (p - mp) * (q - mq);
            squared_error += (p - q) * (p - q);
            identical &= p == q;
        }
        let (vp, vq, cov) = (vp / (nf - 1.0), vq / (nf - 1.0), cov / (nf - 1.0));
        let denominator = (vp + vq) * (mp * mp + mq * mq);
        bands[b] = if denominator == 0.0 {
            if identical { 1.0 } else { 0.0 }
        } else {
            4.0 * cov * mp * mq / denominator
        };
    }
    Ok(Quality::of(bands, squared_error, n))
}

impl Quality {
    /// The index of band values `bands`, with MSE and PSNR from the
    /// squared error summed over the three bands of `n` points.
    fn of(bands: [f64; 3], squared_error: f64, n: usize) -> Self {
        let mse = squared_error / (3.0 * n as f64);
        let psnr = if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * libm::log10(255.0 * 255.0 / mse)
        };
        Quality {
            uqi: (bands[0] + bands[1] + bands[2]) / 3.0,
            bands,
            mse,
            psnr,
            n,
        }
    }
}

/// The sums UQI, MSE and PSNR need, added a point at a time: a run that
/// streams its points (one within a memory budget) scores every point
/// without holding any. Exact integer sums, so the order of the points
/// does not matter; Q per band is the windowed index's exact formula over
/// them, which equals [`quality_of_colors`]' two-pass value up to its
/// rounding, and MSE is the same.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QualitySums {
    n: u64,
    /// Per band `[Σp, Σq, Σp², Σq², Σpq]`.
    bands: [[u64; 5]; 3],
    squared_error: u64,
}

impl QualitySums {
    /// Adds a point whose reference color is `p` and other color `q`.
    pub fn add(&mut self, p: [u8; 3], q: [u8; 3]) {
        self.n += 1;
        for b in 0..3 {
            let (p, q) = (u64::from(p[b]), u64::from(q[b]));
            let s = &mut self.bands[b];
            s[0] += p;
            s[1] += q;
            s[2] += p * p;
            s[3] += q * q;
            s[4] += p * q;
            self.squared_error += p.abs_diff(q) * p.abs_diff(q);
        }
    }

    /// UQI, its bands, MSE and PSNR over the points added.
    pub fn quality(&self) -> Result<Quality> {
        let n = usize::try_from(self.n).unwrap_or(usize::MAX);
        if self.n < 2 {
            return Err(Error::TooFewPoints { valid: n });
        }
        let bands = self.bands.map(|sums| window_q(self.n, sums));
        Ok(Quality::of(bands, self.squared_error as f64, n))
    }
}

/// Side of the windowed UQI's square window, in pixels.
pub const UQI_WINDOW: usize = 8;

/// The windowed UQI (SPEC §8): the mean of the per-band Q over the windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowedQuality {
    /// Mean of the three band values.
    pub uqi: f64,
    /// Mean Q of red, green, blue over the windows.
    pub bands: [f64; 3],
    /// Windows whose 64 points are valid in both clouds.
    pub windows: usize,
}

/// The windowed UQI of `other` against `reference`, on the grid of the
/// reference (or of `other` when only it is organized).
pub fn windowed_quality(reference: &PointCloud, other: &PointCloud) -> Result<WindowedQuality> {
    let valid = valid_in_both(reference, other)?;
    let grid = reference
        .grid
        .or(other.grid)
        .ok_or_else(|| Error::NoWindows {
            needs: "an organized cloud (width × height); neither cloud is organized".into(),
        })?;
    windowed_quality_of_colors(&reference.colors, &other.colors, &valid, grid)
}

/// As [`windowed_quality`], on row-major color arrays of a `grid`, with
/// `valid[i]` saying which points count.
pub fn windowed_quality_of_colors(
    reference: &[[u8; 3]],
    other: &[[u8; 3]],
    valid: &[bool],
    grid: GridSize,
) -> Result<WindowedQuality> {
    let GridSize { width, height } = grid;
    let n = width.checked_mul(height);
    if n != Some(reference.len()) || reference.len() != other.len() || valid.len() != other.len() {
        return Err(Error::LengthMismatch {
            what: format!(
                "a {width}×{height} grid with {} reference colors, {} colors and {} validity flags",
                reference.len(),
                other.len(),
                valid.len()
            ),
        });
    }
    let complete = SummedArea::new(grid, |i| u64::from(valid[i]));
    let full = (UQI_WINDOW * UQI_WINDOW) as u64;
    let corners: Vec<(usize, usize)> = (0..(height + 1).saturating_sub(UQI_WINDOW))
        .flat_map(|y| (0..(width + 1).saturating_sub(UQI_WINDOW)).map(move |x| (x, y)))
        .filter(|&(x, y)| complete.window(x, y) == full)
        .collect();
    if corners.is_empty() {
        return Err(Error::NoWindows {
            needs: format!(
                "at least one {UQI_WINDOW}×{UQI_WINDOW} window of points valid in both clouds; the {width}×{height} grid has none"
            ),
        });
    }
    let mut bands = [0.0; 3];
    for (b, band) in bands.iter_mut().enumerate() {
        let level = |colors: &[[u8; 3]], i: usize| u64::from(colors[i][b]) * u64::from(valid[i]);
        let sums = [
            SummedArea::new(grid, |i| level(reference, i)),
            SummedArea::new(grid, |i| level(other, i)),
            SummedArea::new(grid, |i| level(reference, i).pow(2)),
            SummedArea::new(grid, |i| level(other, i).pow(2)),
            SummedArea::new(grid, |i| level(reference, i) * level(other, i)),
        ];
        let total: f64 = corners
            .iter()
            .map(|&(x, y)| window_q(full, sums.each_ref().map(|s| s.window(x, y))))
            .sum();
        *band = total / corners.len() as f64;
    }
    Ok(WindowedQuality {
        uqi: (bands[0] + bands[1] + bands[2]) / 3.0,
        bands,
        windows: corners.len(),
    })
}

/// Q of one band of one window from its exact integer sums
/// `[Σp, Σq, Σp², Σq², Σpq]` over `n` points. The 1/n and 1/(n − 1) factors
/// of the means, variances and covariance cancel in Q, so what is left is
/// `4·(nΣpq − ΣpΣq)·Σp·Σq / ((nΣp² − (Σp)² + nΣq² − (Σq)²)·((Σp)² + (Σq)²))`.
fn window_q(n: u64, [sp, sq, spp, sqq, spq]: [u64; 5]) -> f64 {
    let n = i128::from(n);
    let (sp, sq) = (i128::from(sp), i128::from(sq));
    let covariance = n * i128::from(spq) - sp * sq;
    let variances = (n * i128::from(spp) - sp * sp) + (n * i128::from(sqq) - sq * sq);
    let means = sp * sp + sq * sq;
    if variances == 0 || means == 0 {
        // Both bands constant (or both zero): identical exactly when the means agree.
        return if sp == sq { 1.0 } else { 0.0 };
    }
    4.0 * covariance as f64 * sp as f64 * sq as f64 / (variances as f64 * means as f64)
}

/// A summed-area table: the sum over any rectangle of a grid in four lookups.
struct SummedArea {
    stride: usize,
    sums: Vec<u64>,
}

impl SummedArea {
    fn new(grid: GridSize, value: impl Fn(usize) -> u64) -> Self {
        let stride = grid.width + 1;
        let mut sums = vec![0u64; stride * (grid.height + 1)];
        for y in 0..grid.height {
            let mut row = 0;
            for x in 0..grid.width {
                row += value(y * grid.width + x);
                sums[(y + 1) * stride + x + 1] = sums[y * stride + x + 1] + row;
            }
        }
        SummedArea { stride, sums }
    }

    /// Sum over the window whose top-left pixel is (x, y).
    fn window(&self, x: usize, y: usize) -> u64 {
        let (top, bottom) = (y * self.stride, (y + UQI_WINDOW) * self.stride);
        let (left, right) = (x, x + UQI_WINDOW);
        self.sums[bottom + right] + self.sums[top + left]
            - self.sums[top + right]
            - self.sums[bottom + left]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn grid(width: usize, height: usize) -> GridSize {
        GridSize { width, height }
    }

    fn random_colors(n: usize, seed: u64) -> Vec<[u8; 3]> {
        let mut rng = SplitMix64::new(seed);
        (0..n)
            .map(|_| [0; 3].map(|_: u8| (rng.next_u64() % 256) as u8))
            .collect()
    }

    #[test]
    fn one_window_is_the_global_index_of_its_points() {
        let (p, q) = (random_colors(64, 1), random_colors(64, 2));
        let w = windowed_quality_of_colors(&p, &q, &[true; 64], grid(8, 8)).unwrap();
        let g = quality_of_colors(&p, &q, |_| true).unwrap();
        assert_eq!(w.windows, 1);
        for (windowed, global) in w.bands.iter().zip(g.bands) {
            assert!((windowed - global).abs() < 1e-12, "{w:?} {g:?}");
        }
    }

    #[test]
    fn a_shifted_band_scores_by_hand() {
        // p alternates 10/30 (mean 20), q = p + 20 (mean 40): σpq = σp² = σq², so
        // Q = 2·20·40 / (20² + 40²) = 0.8 in every window.
        let p: Vec<[u8; 3]> = (0..90).map(|i| [[10, 30][i % 2]; 3]).collect();
        let q: Vec<[u8; 3]> = p.iter().map(|c| c.map(|v| v + 20)).collect();
        let w = windowed_quality_of_colors(&p, &q, &[true; 90], grid(10, 9)).unwrap();
        assert_eq!(w.windows, 3 * 2);
        assert!((w.uqi - 0.8).abs() < 1e-15, "{w:?}");
    }

    #[test]
    fn sums_added_a_point_at_a_time_score_as_the_two_pass_index() {
        let n = 5000;
        let p = random_colors(n, 7);
        // A smoothed-like other: the reference moved a little, some points kept.
        let q: Vec<[u8; 3]> = (p.iter().enumerate())
            .map(|(i, c)| {
                if i % 3 == 0 {
                    *c
                } else {
                    c.map(|v| v / 2 + 60)
                }
            })
            .collect();
        let whole = quality_of_colors(&p, &q, |i| i % 10 != 0).unwrap();
        let mut sums = QualitySums::default();
        // In another order: the sums do not care.
        for i in (0..n).rev().filter(|i| i % 10 != 0) {
            sums.add(p[i], q[i]);
        }
        let streamed = sums.quality().unwrap();
        assert_eq!(
            (streamed.n, streamed.mse, streamed.psnr),
            (whole.n, whole.mse, whole.psnr)
        );
        for b in 0..3 {
            assert!(
                (streamed.bands[b] - whole.bands[b]).abs() < 1e-12,
                "{streamed:?} {whole:?}"
            );
        }
        let mut one = QualitySums::default();
        one.add([1, 2, 3], [1, 2, 3]);
        assert!(matches!(
            one.quality(),
            Err(Error::TooFewPoints { valid: 1 })
        ));
        one.add([1, 2, 3], [1, 2, 3]);
        assert_eq!(one.quality().unwrap().bands, [1.0; 3], "constant and equal");
    }

    #[test]
    fn constant_windows_are_one_when_equal_and_zero_otherwise() {
        let p = vec![[50, 0, 7]; 64];
        let q = vec![[50, 0, 8]; 64];
        let w = windowed_quality_of_colors(&p, &q, &[true; 64], grid(8, 8)).unwrap();
        assert_eq!(w.bands, [1.0, 1.0, 0.0]);
    }

    #[test]
    fn equals_the_mean_of_the_global_index_over_complete_windows() {
        let (width, height) = (19, 13);
        let n = width * height;
        let (p, q) = (random_colors(n, 3), random_colors(n, 4));
        let mut rng = SplitMix64::new(5);
        let valid: Vec<bool> = (0..n).map(|_| rng.next_f64() > 0.01).collect();
        let (mut sums, mut windows) = ([0.0; 3], 0);
        for y in 0..=height - 8 {
            for x in 0..=width - 8 {
                let inside: Vec<usize> = (0..64).map(|k| (y + k / 8) * width + x + k % 8).collect();
                if inside.iter().all(|&i| valid[i]) {
                    let window = |c: &[[u8; 3]]| inside.iter().map(|&i| c[i]).collect::<Vec<_>>();
                    let g = quality_of_colors(&window(&p), &window(&q), |_| true).unwrap();
                    (0..3).for_each(|b| sums[b] += g.bands[b]);
                    windows += 1;
                }
            }
        }
        let w = windowed_quality_of_colors(&p, &q, &valid, grid(width, height)).unwrap();
        assert!(windows > 10 && windows < (width - 7) * (height - 7));
        assert_eq!(w.windows, windows);
        for (band, sum) in w.bands.iter().zip(sums) {
            assert!((band - sum / windows as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn unorganized_or_windowless_clouds_are_errors() {
        let positions = vec![[0.0f32, 0.0, 1.0]; 64];
        let cloud = PointCloud::new(positions, random_colors(64, 6)).unwrap();
        let err = windowed_quality(&cloud, &cloud).unwrap_err().to_string();
        assert!(err.contains("organized"), "{err}");
        let small = random_colors(49, 7);
        let err = windowed_quality_of_colors(&small, &small, &[true; 49], grid(7, 7))
            .unwrap_err()
            .to_string();
        assert!(err.contains("7×7 grid has none"), "{err}");
        let mut valid = vec![true; 64];
        valid[27] = false;
        let full = random_colors(64, 8);
        assert!(matches!(
            windowed_quality_of_colors(&full, &full, &valid, grid(8, 8)),
            Err(Error::NoWindows { .. })
        ));
    }
}
