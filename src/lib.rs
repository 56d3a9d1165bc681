//! colorsmooth: color smoothing for RGB-D point clouds (the README follows).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod option_table;
mod options;

mod cloud;
mod color_space;
mod colormap;
mod entropy;
mod error;
mod filter;
pub mod fuzzing;
mod halo;
pub mod io;
mod lattice;
mod method;
mod metric;
mod neighbors;
mod noise;
mod parallel;
mod queries;
mod rng;
mod scene;
mod slab;
mod tiles;

pub use cloud::{
    GridSize, PointCloud, check_same_length, is_valid_position, radius_for_neighbours,
};
pub use color_space::{
    AttributeLayout, ClientColors, ColorSpace, ColorValues, WideLevels, WideLevelsScan,
    level_of_unit, linear_to_srgb, srgb_to_linear, unit_of_level,
};
pub use colormap::viridis;
pub use entropy::is_below;
pub use error::{Error, Result};
pub use halo::halo_along;
pub use io::{CloudFile, Encoding, ply, read_cloud};
pub use lattice::LatticeScale;
pub use method::{
    LatticeColors, Means, PointOutcome, SmoothOutput, SmoothStats, Smoother, StatsSum, entropy_map,
    lattice_with_scale, smooth, sweep_filters, sweep_thresholds,
};
pub use metric::{
    Quality, QualitySums, UQI_WINDOW, WindowedQuality, quality, quality_of_colors,
    windowed_quality, windowed_quality_of_colors,
};
pub use neighbors::IndexKind;
pub use noise::{NOISE_DEFAULTS, Noise, NoiseDefaults, NoiseKind, add_noise};
pub use option_table::{OptionKind, OptionSpec, SMOOTH_OPTIONS, Setting};
pub use options::{
    ColorRange, DEFAULT_MAX_PAIRS, DEFAULT_RADIUS, DEFAULT_SIGMA_C, DEFAULT_THRESHOLD, Filter,
    Method, SmoothOptions, default_sigma_s,
};
pub use parallel::with_threads;
pub use queries::{NeighborhoodQueries, QueryCursor};
pub use rng::{SplitMix64, visiting_order};
pub use scene::{Camera, SCENES, make_scene, make_scene_drawn};
pub use slab::{Slab, lattice_halo, slabs_for_workers};
pub use tiles::{
    AgainstReference, BYTES_PER_TILE_POINT, BatchOrder, Bucket, BucketingJob, BudgetReport,
    BudgetRun, Fingerprint, Folder, GroupCounts, Job, JobSize, MemoryBudget, Merged, NodePoints,
    OPEN_BUCKETS, PLAN_FORMAT, Pass, Plan, Region, RegionFile, RegionPoints, Results, Sample,
    Scratch, ScratchFile, Tile, TileColors, TileGrid, TiledInput, bucket_members, bucket_part,
    job_file_bytes, job_file_name, local_positions, merge_jobs, part_names, plan_jobs, plan_tiles,
    run_job, smooth_bucket, smooth_in_tiles, smooth_own, smooth_set_within_budget, smooth_tile,
    smooth_within_budget, tile_halo, tile_of,
};
pub use tiles::{
    FileBucketed, SURVEY_FORMAT, SurveyFile, SurveyPlan, SurveyTile, bucket_survey_file,
    plan_survey, run_survey_tile, survey_tile_bytes, write_survey_file,
};
