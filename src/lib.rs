//! colorsmooth: color smoothing for RGB-D point clouds.
//!
//! Neighbours are found in 3D (a sphere of radius r around each point), so a
//! foreground object never bleeds into the wall behind it. Mean, Gaussian,
//! bilateral and median filters, applied by the paper's four methods:
//! `original` (every point), `discrimination` (only low-entropy
//! neighbourhoods), `variation` (per-point radius shrunk until the entropy is
//! low) and `batch` (one radius per patch). `SPEC.md` fixes every formula.
//!
//! ```
//! use colorsmooth::{Filter, Method, SmoothOptions, make_scene, smooth, quality};
//! let clean = make_scene("office", 160, 120, false, 0)?;
//! let mut noisy = clean.clone();
//! noisy.colors = colorsmooth::add_noise(&clean, colorsmooth::Noise::Gaussian { sigma: 10.0 }, 1)?;
//! let options = SmoothOptions::new(Filter::Gaussian, Method::Original).with_radius(0.03);
//! let out = smooth(&noisy, &options)?;
//! let mut result = noisy.clone();
//! result.colors = out.colors;
//! assert!(quality(&clean, &result)?.uqi > quality(&clean, &noisy)?.uqi);
//! # Ok::<(), colorsmooth::Error>(())
//! ```
#![warn(missing_docs)]

mod options;

mod cloud;
mod entropy;
mod error;
mod filter;
mod method;
mod metric;
mod neighbors;
mod noise;
mod parallel;
pub mod ply;
mod rng;
mod scene;

pub use cloud::{GridSize, PointCloud, is_valid_position};
pub use entropy::{Histogram, is_below, neighborhood_entropy};
pub use error::{Error, Result};
pub use filter::round_to_level;
pub use method::{PointOutcome, SmoothOutput, SmoothStats, Smoother, entropy_map, smooth};
pub use metric::{Quality, quality, quality_of_colors};
pub use neighbors::{
    IndexKind, Neighbor, NeighborIndex, brute_force_within, squared_bound, squared_distance,
};
pub use noise::{Noise, NoiseKind, add_noise};
pub use options::{
    ColorRange, DEFAULT_RADIUS, DEFAULT_SIGMA_C, DEFAULT_THRESHOLD, Filter, Method, SmoothOptions,
};
pub use rng::{SplitMix64, visiting_order};
pub use scene::{Camera, SCENES, make_scene};
