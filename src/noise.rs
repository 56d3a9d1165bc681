//! Color noise models for making test data (SPEC §6): Gaussian, salt and
//! pepper, vignetting. Seeded with SplitMix64 and libm, so one seed gives one
//! result on every target. Invalid points are left unchanged.

use crate::cloud::{PointCloud, is_valid_position};
use crate::error::{Error, Result};
use crate::filter::round_to_level;
use crate::options::named_enum;
use crate::rng::SplitMix64;
use crate::scene::Camera;

named_enum!(
    /// The kind of noise.
    NoiseKind, "noise kind", {
    /// Additive Gaussian per band.
    Gaussian => "gaussian",
    /// Points turned white or black.
    SaltPepper => "salt-pepper",
    /// Radial darkening towards the corners.
    Vignetting => "vignetting",
});

/// A noise model with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// Each band + N(0, σ²).
    Gaussian {
        /// Standard deviation in levels.
        sigma: f64,
    },
    /// White with probability ρ/2, black with probability ρ/2.
    SaltPepper {
        /// Fraction of points hit.
        rho: f64,
    },
    /// Each band × clamp(1 + a·ρ² + b·ρ⁴ + c·ρ⁶, 0, 1).
    Vignetting {
        /// ρ² coefficient.
        a: f64,
        /// ρ⁴ coefficient.
        b: f64,
        /// ρ⁶ coefficient.
        c: f64,
    },
}

/// SPEC §6's defaults for a noise model's parameters and its seed: the one
/// source the CLI, the JS API and the page take them from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseDefaults {
    /// Gaussian standard deviation in levels.
    pub sigma: f64,
    /// Salt & pepper fraction of points hit.
    pub rho: f64,
    /// Vignetting ρ² coefficient.
    pub a: f64,
    /// Vignetting ρ⁴ coefficient.
    pub b: f64,
    /// Vignetting ρ⁶ coefficient.
    pub c: f64,
    /// Noise seed.
    pub seed: u64,
}

/// σ = 10, ρ = 0.05, a = −0.5, b = c = 0, seed 1.
pub const NOISE_DEFAULTS: NoiseDefaults = NoiseDefaults {
    sigma: 10.0,
    rho: 0.05,
    a: -0.5,
    b: 0.0,
    c: 0.0,
    seed: 1,
};

impl Noise {
    /// SPEC §6: σ ≥ 0, ρ in [0, 1], a, b, c finite.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Noise::Gaussian { sigma } if !(sigma.is_finite() && sigma >= 0.0) => Err(
                Error::invalid("sigma", sigma, "must be a finite number ≥ 0"),
            ),
            Noise::SaltPepper { rho } if !(rho.is_finite() && (0.0..=1.0).contains(&rho)) => Err(
                Error::invalid("rho", rho, "must be a probability in [0, 1]"),
            ),
            Noise::Vignetting { a, b, c } => {
                for (name, v) in [("a", a), ("b", b), ("c", c)] {
                    if !v.is_finite() {
                        return Err(Error::invalid(name, v, "must be a finite number"));
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// Returns the cloud's colors with `noise` added; positions are untouched.
pub fn add_noise(cloud: &PointCloud, noise: Noise, seed: u64) -> Result<Vec<[u8; 3]>> {
    noise.validate()?;
    let mut rng = SplitMix64::new(seed);
    let mut colors = cloud.colors.clone();
    let valid = |i: usize| is_valid_position(&cloud.positions[i]);
    match noise {
        Noise::Gaussian { sigma } => {
            for (_, c) in colors.iter_mut().enumerate().filter(|(i, _)| valid(*i)) {
                *c = c.map(|v| round_to_level(v as f64 + sigma * rng.next_normal()));
            }
        }
        Noise::SaltPepper { rho } => {
            for (_, c) in colors.iter_mut().enumerate().filter(|(i, _)| valid(*i)) {
                let u = rng.next_f64();
                if u < rho / 2.0 {
                    *c = [255; 3];
                } else if u < rho {
                    *c = [0; 3];
                }
            }
        }
        Noise::Vignetting { a, b, c: c6 } => {
            let camera = Camera::kinect();
            let (width, height) = match cloud.grid {
                Some(g) => (g.width as f64, g.height as f64),
                None => (camera.width as f64, camera.height as f64),
            };
            let (cu, cv) = ((width - 1.0) / 2.0, (height - 1.0) / 2.0);
            let corner = (cu * cu + cv * cv).sqrt();
            for (i, c) in colors.iter_mut().enumerate().filter(|(i, _)| valid(*i)) {
                let (u, v) = match cloud.grid {
                    Some(g) => ((i % g.width) as f64, (i / g.width) as f64),
                    None => match camera.project(&cloud.positions[i]) {
                        Some(uv) => uv,
                        None => continue,
                    },
                };
                let rho2 = if corner > 0.0 {
                    ((u - cu).powi(2) + (v - cv).powi(2)) / (corner * corner)
                } else {
                    0.0
                };
                let factor =
                    (1.0 + a * rho2 + b * rho2 * rho2 + c6 * rho2 * rho2 * rho2).clamp(0.0, 1.0);
                *c = c.map(|v| round_to_level(v as f64 * factor));
            }
        }
    }
    Ok(colors)
}
