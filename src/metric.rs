//! Quality of a result against a reference: UQI per band, MSE and PSNR (SPEC §8).
//!
//! The universal quality index of Wang and Bovik, as the paper's eq. 3–6:
//! sample (n − 1) statistics over the points valid in both clouds.

use crate::cloud::{PointCloud, is_valid_position};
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
    if reference.len() != other.len() {
        return Err(Error::LengthMismatch {
            what: format!(
                "the clouds have {} and {} points",
                reference.len(),
                other.len()
            ),
        });
    }
    let both = |i: usize| {
        is_valid_position(&reference.positions[i]) && is_valid_position(&other.positions[i])
    };
    quality_of_colors(&reference.colors, &other.colors, both)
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
    let mse = squared_error / (3.0 * nf);
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * libm::log10(255.0 * 255.0 / mse)
    };
    Ok(Quality {
        uqi: (bands[0] + bands[1] + bands[2]) / 3.0,
        bands,
        mse,
        psnr,
        n,
    })
}
