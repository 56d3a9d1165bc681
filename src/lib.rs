//! colorsmooth: color smoothing for RGB-D point clouds (the README follows).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod options;

mod cloud;
mod color_space;
mod entropy;
mod error;
mod filter;
#[doc(hidden)]
pub mod fuzzing;
mod image;
pub mod io;
mod lattice;
mod method;
mod metric;
mod neighbors;
mod noise;
mod option_object;
mod parallel;
mod rng;
mod scene;
mod slab;
#[cfg(target_arch = "wasm32")]
mod wasm;

pub use cloud::{GridSize, PointCloud, is_valid_position};
pub use color_space::{
    ClientColors, ColorSpace, ColorValues, level_of_unit, linear_to_srgb, srgb_to_linear,
    unit_of_level,
};
pub use entropy::{Histogram, is_below, neighborhood_entropy};
pub use error::{Error, Result};
pub use filter::{Kernel, Scratch, round_to_level, spatial_weights};
pub use image::{Image, viridis};
pub use io::{CloudFile, Encoding, ply};
pub use method::{
    PointOutcome, SmoothOutput, SmoothStats, Smoother, entropy_map, smooth, sweep_thresholds,
};
pub use metric::{
    Quality, UQI_WINDOW, WindowedQuality, quality, quality_of_colors, windowed_quality,
    windowed_quality_of_colors,
};
pub use neighbors::{
    IndexKind, Neighbor, NeighborIndex, Neighborhood, brute_force_within, squared_bound,
    squared_distance,
};
pub use noise::{Noise, NoiseKind, add_noise};
pub use option_object::{NOISE_KEYS, OptionObject, OptionValue, SMOOTH_KEYS};
pub use options::{
    ColorRange, DEFAULT_MAX_PAIRS, DEFAULT_RADIUS, DEFAULT_SIGMA_C, DEFAULT_THRESHOLD, Filter,
    Method, SmoothOptions,
};
pub use rng::{SplitMix64, visiting_order};
pub use scene::{Camera, SCENES, make_scene};
pub use slab::{Slab, lattice_halo, split as split_into_slabs};
