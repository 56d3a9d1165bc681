//! Tiles (SPEC §10): a cloud processed in square pieces, each over its own
//! points and a halo of every valid point near its square, with the whole
//! run's answer — the unit of a run within a memory budget or spread over
//! machines.
//!
//! Every method but batch is local: a point's neighbourhoods, entropies,
//! radii and lattice values depend only on points within the halo h of it
//! (R for the exact filters, the larger of R and the lattice's reach along
//! x and y for the lattice), so a tile's own points come out bit for bit as
//! in the whole run, whatever the side. Batch's patches chain across space,
//! so each tile walks its own points in the global visiting order; its
//! answer depends on the side, which is stated with it.
//!
//! ```
//! use colorsmooth::{Filter, Method, SmoothOptions, make_scene, smooth, smooth_in_tiles};
//!
//! let cloud = make_scene("kinect", 64, 48, false, 0)?;
//! let options = SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(0.05);
//! // Tiles of 30 cm give the whole run's colors.
//! assert_eq!(smooth_in_tiles(&cloud, &options, 0.3, &|_| {})?.colors, smooth(&cloud, &options)?.colors);
//! # Ok::<(), colorsmooth::Error>(())
//! ```

//!
//! Everything a tiled run needs lives here, from the grid to the jobs:
//! `grid` (the tiles and their halo), `in_memory` (tiles of a cloud held
//! whole), `density` (the first pass's count), `sample` (what a viewer
//! draws of a streamed cloud), `reference` (a streamed run's score
//! against a file of the same points), `bucket` and `results` (the two on-disk
//! formats), `storage` (where they live), `budget` (a file larger than
//! memory on one machine), `jobs` (a plan's jobs on many) and `region`
//! (one box of a file, SPEC §11: a tile whose square is the box) and
//! `survey` (a set of files as jobs, SPEC §11).

mod bucket;
mod budget;
mod density;
mod grid;
mod in_memory;
mod jobs;
mod reference;
mod region;
mod results;
mod sample;
mod storage;
mod survey;

pub use bucket::{Bucket, TileColors, bucket_members, smooth_bucket};
pub use budget::{
    BYTES_PER_TILE_POINT, BucketingJob, BudgetReport, BudgetRun, GroupCounts, MemoryBudget,
    OPEN_BUCKETS, Pass, TiledInput, bucket_part, part_names, smooth_set_within_budget,
    smooth_within_budget,
};
pub use grid::{Tile, TileGrid, plan_tiles, tile_halo, tile_of};
pub use in_memory::{BatchOrder, smooth_in_tiles, smooth_tile};
pub use jobs::{
    Fingerprint, Job, JobSize, Merged, PLAN_FORMAT, Plan, job_file_bytes, job_file_name,
    merge_jobs, plan_jobs, run_job,
};
pub use reference::AgainstReference;
pub use region::{NodePoints, Region, RegionFile, RegionPoints, local_positions, smooth_own};
pub use results::Results;
pub use sample::Sample;
pub use storage::{Folder, Scratch, ScratchFile};
pub use survey::{
    FileBucketed, SURVEY_FORMAT, SurveyFile, SurveyPlan, SurveyTile, bucket_survey_file,
    plan_survey, run_survey_tile, survey_tile_bytes, write_survey_file,
};
