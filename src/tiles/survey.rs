//! SPEC §11's set of files as jobs: a survey of LAS-family tiles smoothed
//! as one cloud on many machines, with no pass over its points on the
//! machine that plans it.
//!
//! The plan reads the files' headers only (counts, bounds, coordinate
//! systems), so its work grows with the number of files, not points: one
//! origin for the set (⌊the least header minimum⌋), a grid of tiles over
//! the headers' boxes, and for each tile the files whose boxes come within
//! the halo of it. Every pass over points is a job:
//!
//! 1. **bucket** (one per file): the file's scan for its own color
//!    convention, then its points copied into a bucket part per tile that
//!    holds them (own or halo), and its counts per tile (`file-K.json`);
//! 2. **tile** (one per tile, after the bucket jobs of its files): the
//!    tile's parts read in the files' order — its points in the set's
//!    order, the whole run's summation order — and smoothed, its own
//!    points' colors written (`tile-J.bin`, `CSTILE3`);
//! 3. **write** (one per file, after the tiles that own its points): the
//!    file streamed again and written with those colors — the bytes a
//!    whole-file run writes for it.
//!
//! A point outside its header's bounds would belong to a tile the plan
//! did not give its file: the bucket job refuses it by name, since only
//! the header bounds a file without a pass. Every step checks what it
//! reads against what made it, as the single file's jobs do.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::bucket::{TileColors, bucket_members, bucket_name, smooth_bucket_parts};
use super::budget::{BYTES_PER_TILE_POINT, GroupCounts, OPEN_BUCKETS, Pass, TiledInput};
use super::grid::{TileGrid, tile_halo};
use super::in_memory::BatchOrder;
use super::jobs::{Fingerprint, JobSize, Merged, Sealed, read_tile_range, sealed_digest};
use super::results::Results;
use super::storage::{Folder, Scratch};
use crate::color_space::WideLevels;
use crate::error::{Error, Result};
use crate::io::las::{HeaderExtent, header_extent};
use crate::io::{Input, Sink};
use crate::options::SmoothOptions;

/// The `format` of a survey plan this build reads and writes.
pub const SURVEY_FORMAT: &str = "colorsmooth survey plan 1";

/// A survey's plan, as JSON: what every job needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurveyPlan {
    /// [`SURVEY_FORMAT`].
    pub format: String,
    /// The files, in the order given: the set's points are theirs concatenated.
    pub files: Vec<SurveyFile>,
    /// Files given without colors, left out of the cloud: written out
    /// unchanged beside the others (`skip_colorless`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub without_colors: Vec<PathBuf>,
    /// Every file's points.
    pub points: u64,
    /// The set's local origin.
    pub origin: [f64; 3],
    /// The smoothing options by key ([`crate::SMOOTH_OPTIONS`]).
    pub options: serde_json::Map<String, serde_json::Value>,
    /// The tile side, in the files' unit.
    pub tile_size: f64,
    /// The tiles' halo.
    pub halo: f64,
    /// The tiles over the files' boxes, in key order.
    pub tiles: Vec<SurveyTile>,
    /// The folder of the jobs' buckets, counts and colors (shared by every machine).
    pub work: PathBuf,
    /// SHA-256 (hex) of the plan without its paths and seal.
    pub digest: String,
    /// Where the plan was read from, for messages.
    #[serde(skip)]
    pub at: String,
}

/// One file of a survey.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurveyFile {
    /// An absolute path.
    pub input: PathBuf,
    /// What tells it changed.
    pub fingerprint: Fingerprint,
    /// Its points, as its header declares them.
    pub points: u64,
    /// Its first point's index among the set's.
    pub first: u64,
    /// Its header's minimum.
    pub min: [f64; 3],
    /// Its header's maximum.
    pub max: [f64; 3],
    /// The tiles (their places in the plan) it buckets into: those whose
    /// squares grown by the halo meet its box, in key order.
    pub buckets: Vec<usize>,
    /// The tiles that may own its points: those whose squares meet its box.
    pub owners: Vec<usize>,
}

/// One tile of a survey: a job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurveyTile {
    /// The tile, (⌊x/T⌋, ⌊y/T⌋) relative to the origin.
    pub key: [i64; 2],
    /// The files that bucket into it, in order.
    pub files: Vec<usize>,
}

/// What a file's bucket job found: its color convention and, per tile it
/// buckets into (in its `buckets` order), the points it gave it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileBucketed {
    /// The plan's seal.
    pub digest: String,
    /// The file, its place in the plan.
    pub file: usize,
    /// Its color convention's name.
    pub color_levels: String,
    /// Its counts per tile and valid points.
    pub counts: GroupCounts,
}

impl SurveyPlan {
    fn wrong(&self, message: impl Into<String>) -> Error {
        Error::Io {
            path: self.at.clone(),
            message: message.into(),
        }
    }

    /// Reads the plan at `path`, checked.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(Error::io(path))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses a plan read from `at` (for messages), checked.
    pub fn parse(text: &str, at: &str) -> Result<Self> {
        let wrong = |message: String| Error::Io {
            path: at.to_string(),
            message,
        };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| wrong(format!("not a plan: {e}")))?;
        if value["format"] != SURVEY_FORMAT {
            return Err(wrong(format!(
                "not a survey plan: `format` is not {SURVEY_FORMAT:?}"
            )));
        }
        let mut plan: SurveyPlan =
            serde_json::from_value(value).map_err(|e| wrong(format!("not a plan: {e}")))?;
        plan.at = at.to_string();
        plan.check()?;
        Ok(plan)
    }

    /// The plan as JSON text.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// SHA-256 of the plan without its paths (the files', the work
    /// folder) and its seal.
    fn content_digest(&self) -> String {
        sealed_digest(
            self,
            &["work", "digest", "without_colors"],
            ("files", "input"),
        )
    }

    /// Checks the seal and every value; gives the options.
    pub fn check(&self) -> Result<SmoothOptions> {
        if self.digest != self.content_digest() {
            return Err(
                self.wrong("edited since it was planned: only its paths may change; plan it again")
            );
        }
        let options = SmoothOptions::from_json(&self.options)?;
        if self.halo != tile_halo(&options) {
            return Err(self.wrong("its halo is not its options'"));
        }
        TileGrid::new(self.tile_size, self.halo).map_err(|e| self.wrong(e.to_string()))?;
        let mut first = 0u64;
        for (k, file) in self.files.iter().enumerate() {
            let in_range = |t: &usize| *t < self.tiles.len();
            if file.first != first
                || !file.buckets.iter().all(in_range)
                || !file.owners.iter().all(in_range)
            {
                return Err(self.wrong(format!("file {k} is not where the plan puts it")));
            }
            first = first.saturating_add(file.points);
        }
        if first != self.points
            || (self.tiles.iter()).any(|t| t.files.iter().any(|&f| f >= self.files.len()))
        {
            return Err(self.wrong("its files and tiles do not agree"));
        }
        Ok(options)
    }

    /// The files' points and `file`'s input, checked unchanged.
    fn open_file(&self, file: usize) -> Result<(&SurveyFile, Input)> {
        let f = (self.files.get(file)).ok_or_else(|| {
            self.wrong(format!(
                "file {file} is not one of its {}",
                self.files.len()
            ))
        })?;
        if Fingerprint::of(&f.input)? != f.fingerprint {
            return Err(self.wrong(format!(
                "{} changed since it was planned (its size, time or first bytes differ): plan it again",
                f.input.display()
            )));
        }
        Ok((f, Input::open(&f.input)?))
    }

    fn grid(&self) -> Result<TileGrid> {
        TileGrid::new(self.tile_size, self.halo)
    }

    fn work(&self) -> Folder {
        Folder(self.work.clone())
    }

    /// File `file`'s bucket part for tile `key`.
    fn part_name(file: usize, key: [i64; 2]) -> String {
        format!("f{file}_{}", bucket_name(key))
    }

    /// The name of file `file`'s counts in the work folder.
    pub fn bucketed_name(file: usize) -> String {
        format!("file-{file}.json")
    }

    /// The name of tile `tile`'s colors in the work folder.
    pub fn tile_name(tile: usize) -> String {
        format!("tile-{tile}.bin")
    }

    /// File `file`'s counts as its bucket job wrote them, checked to be this plan's.
    fn bucketed(&self, file: usize) -> Result<FileBucketed> {
        let path = self.work.join(Self::bucketed_name(file));
        let wrong = |why: String| Error::Io {
            path: path.display().to_string(),
            message: format!("file {file}'s counts: {why}"),
        };
        let text = std::fs::read_to_string(&path)
            .map_err(|e| wrong(format!("{e} (has its bucket job run?)")))?;
        let done: FileBucketed = serde_json::from_str(&text).map_err(|e| wrong(e.to_string()))?;
        if done.digest != self.digest || done.file != file {
            return Err(wrong(format!(
                "written for another plan than {} or another file: run its bucket job again",
                self.at
            )));
        }
        Ok(done)
    }
}

/// The tile keys whose squares, grown by `grow`, meet the box `min..max`
/// (relative to `origin`, a rounding wider: positions are f32).
fn tiles_meeting(
    min: [f64; 3],
    max: [f64; 3],
    origin: [f64; 3],
    side: f64,
    grow: f64,
) -> Vec<[i64; 2]> {
    let range = |k: usize| {
        let (lo, hi) = (min[k] - origin[k], max[k] - origin[k]);
        let slack = lo.abs().max(hi.abs()) * 2.4e-7 + 1e-6;
        let first = ((lo - grow - slack) / side).floor() as i64;
        let last = ((hi + grow + slack) / side).floor() as i64;
        first..=last
    };
    let (xs, ys) = (range(0), range(1));
    ys.flat_map(|y| xs.clone().map(move |x| [x, y])).collect()
}

/// The most points a tile of `side` holds with its halo, estimated from
/// the files' counts and boxes (each file's points spread evenly over its box).
fn estimated_largest(extents: &[HeaderExtent], origin: [f64; 3], side: f64, halo: f64) -> f64 {
    let mut by_tile: std::collections::BTreeMap<[i64; 2], f64> = Default::default();
    for e in extents {
        let area = (e.max[0] - e.min[0]).max(0.0) * (e.max[1] - e.min[1]).max(0.0);
        for key in tiles_meeting(e.min, e.max, origin, side, halo) {
            let square = |k: usize| {
                let lo = key[k] as f64 * side + origin[k] - halo;
                let overlap = (e.max[k].min(lo + side + 2.0 * halo) - e.min[k].max(lo)).max(0.0);
                (overlap, e.max[k] - e.min[k])
            };
            let ((ox, wx), (oy, wy)) = (square(0), square(1));
            let share = match area > 0.0 {
                true => ox * oy / area,
                false => {
                    (if wx > 0.0 { ox / wx } else { 1.0 }) * (if wy > 0.0 { oy / wy } else { 1.0 })
                }
            };
            *by_tile.entry(key).or_default() += e.points as f64 * share.min(1.0);
        }
    }
    by_tile.into_values().fold(0.0, f64::max)
}

/// Plans the jobs of a survey: the LAS-family files `inputs` (absolute
/// paths) smoothed as one cloud with `options`, tiles sized by `size` (a
/// side, or the largest whose tiles the files' headers estimate to fit a
/// job's memory), the jobs' files in `work`. Reads headers only. Files in
/// other coordinate systems are refused unless `any_coordinate_system`,
/// files without colors unless `skip_colorless` (then left out, listed to
/// be copied unchanged).
pub fn plan_survey(
    inputs: &[PathBuf],
    options: &SmoothOptions,
    size: JobSize,
    work: &Path,
    any_coordinate_system: bool,
    skip_colorless: bool,
) -> Result<SurveyPlan> {
    options.validate()?;
    let (mut colored, mut without_colors) = (Vec::new(), Vec::new());
    for path in inputs {
        match crate::io::stream::PointStream::has_colors(&Input::open(path)?)? {
            true => colored.push(path.clone()),
            false if skip_colorless => without_colors.push(path.clone()),
            false => {
                return Err(Error::NotOneSet {
                    message: format!(
                        "{} has no colors to smooth: leave it out, or copy it unchanged beside the others (--skip-colorless)",
                        path.display()
                    ),
                });
            }
        }
    }
    let inputs = &colored[..];
    let opened = (inputs.iter())
        .map(|p| Input::open(p))
        .collect::<Result<Vec<_>>>()?;
    if opened.is_empty() {
        return Err(Error::NotOneSet {
            message: "no files were given".into(),
        });
    }
    let mut extents = Vec::new();
    for input in &opened {
        let extent = header_extent(input).map_err(|e| Error::InFile {
            file: input.name().to_string(),
            error: Box::new(match e {
                Error::BadMagic { .. } | Error::UnknownFileFormat { .. } => Error::NotOneSet {
                    message: "a survey's jobs take LAS, LAZ and COPC files, whose headers give their bounds (smooth other sets with `smooth … --out-dir`)".into(),
                },
                other => other,
            }),
        })?;
        extents.push(extent);
    }
    if !any_coordinate_system {
        super::budget::same_coordinate_system(&opened)?;
    }
    let origin = (extents.iter()).fold([f64::INFINITY; 3], |o, e| {
        [0, 1, 2].map(|k| o[k].min(e.origin[k]))
    });
    let halo = tile_halo(options);
    let side = match size {
        JobSize::Side(side) => side,
        JobSize::Memory(bytes) => side_within(&extents, origin, halo, bytes)?,
    };
    TileGrid::new(side, halo)?;
    let mut keys = BTreeSet::new();
    for e in &extents {
        keys.extend(tiles_meeting(e.min, e.max, origin, side, 0.0));
    }
    let keys: Vec<[i64; 2]> = keys.into_iter().collect();
    let place = |key: &[i64; 2]| keys.binary_search(key).ok();
    let mut tiles: Vec<SurveyTile> = (keys.iter())
        .map(|&key| SurveyTile {
            key,
            files: Vec::new(),
        })
        .collect();
    let mut files = Vec::new();
    let mut first = 0u64;
    for (k, (path, e)) in inputs.iter().zip(&extents).enumerate() {
        let buckets: Vec<usize> = (tiles_meeting(e.min, e.max, origin, side, halo).iter())
            .filter_map(place)
            .collect();
        let owners: Vec<usize> = (tiles_meeting(e.min, e.max, origin, side, 0.0).iter())
            .filter_map(place)
            .collect();
        for &t in &buckets {
            tiles[t].files.push(k);
        }
        files.push(SurveyFile {
            input: path.clone(),
            fingerprint: Fingerprint::of(path)?,
            points: e.points,
            first,
            min: e.min,
            max: e.max,
            buckets,
            owners,
        });
        first = first
            .checked_add(e.points)
            .ok_or_else(|| Error::NotOneSet {
                message: "more than 2^64 points".into(),
            })?;
    }
    let mut plan = SurveyPlan {
        format: SURVEY_FORMAT.into(),
        files,
        without_colors,
        points: first,
        origin,
        options: options.to_json(),
        tile_size: side,
        halo,
        tiles,
        work: std::path::absolute(work).map_err(Error::io(work))?,
        digest: String::new(),
        at: String::new(),
    };
    plan.digest = plan.content_digest();
    Ok(plan)
}

/// The largest side (halving from the set's extent) whose tiles the
/// headers estimate to hold no more points than `bytes` smooths.
fn side_within(extents: &[HeaderExtent], origin: [f64; 3], halo: f64, bytes: u64) -> Result<f64> {
    let allowed = (bytes.saturating_sub(64 << 20) / BYTES_PER_TILE_POINT) as f64;
    let extent = (0..2)
        .map(|k| {
            let lo = extents
                .iter()
                .map(|e| e.min[k])
                .fold(f64::INFINITY, f64::min);
            let hi = extents
                .iter()
                .map(|e| e.max[k])
                .fold(f64::NEG_INFINITY, f64::max);
            hi - lo
        })
        .fold(0.0, f64::max);
    let mut side = extent.max(halo) * 1.01 + 2.0 * halo;
    loop {
        let largest = estimated_largest(extents, origin, side, halo);
        if largest <= allowed {
            return Ok(side);
        }
        if side / 2.0 < 2.0 * halo {
            return Err(Error::OverBudget {
                message: format!(
                    "tiles of side {side} hold about {largest:.0} points with their halos by the files' headers, more than a job's memory ({bytes} bytes) smooths: give more memory"
                ),
            });
        }
        side /= 2.0;
    }
}

/// File `file`'s bucket job: its scan for its color convention, then its
/// points into the bucket parts of its tiles in the work folder (at most
/// [`OPEN_BUCKETS`] per pass) — what the CLI writes as `file-K.json`.
pub fn bucket_survey_file(
    plan: &SurveyPlan,
    file: usize,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<FileBucketed> {
    let options = plan.check()?;
    let (f, input) = plan.open_file(file)?;
    let name = input.name().to_string();
    let in_file = |e: Error| Error::InFile {
        file: name.clone(),
        error: Box::new(e),
    };
    // Only the header bounds a file for the plan: a point outside it could
    // be in the halo of a tile the plan did not give this file.
    let (mut outside, mut example) = (0u64, None);
    let mut inside = |c: [f64; 3]| {
        let slack = |k: usize| (f.max[k] - f.min[k]).abs().max(f.min[k].abs()) * 1e-9;
        let out = (0..3).any(|k| c[k] < f.min[k] - slack(k) || c[k] > f.max[k] + slack(k));
        if out && c.iter().all(|v| v.is_finite()) {
            outside += 1;
            example.get_or_insert(c);
        }
    };
    let tiled = TiledInput::open_member(input, &options, plan.origin, f.first, None, &mut inside)
        .map_err(in_file)?;
    if let Some(c) = example {
        return Err(in_file(Error::NotOneSet {
            message: format!(
                "{outside} of its points lie outside its header's bounds {:?} to {:?} (one at {c:?}), which a survey's plan reads instead of its points: fix the header (e.g. rewrite the file with its bounds) or smooth the set with `smooth … --out-dir`",
                f.min, f.max
            ),
        }));
    }
    if tiled.points() != f.points {
        return Err(in_file(plan.wrong(format!(
            "holds {} points, the plan {}: plan it again",
            tiled.points(),
            f.points
        ))));
    }
    let grid = plan.grid()?;
    let keys: Vec<[i64; 2]> = f.buckets.iter().map(|&t| plan.tiles[t].key).collect();
    let work = plan.work();
    let mut counts = Vec::new();
    for group in keys.chunks(OPEN_BUCKETS) {
        let names: Vec<String> = group
            .iter()
            .map(|&k| SurveyPlan::part_name(file, k))
            .collect();
        let filled = tiled.bucket_into(&grid, group, &names, &work, progress);
        match filled {
            Ok(c) => counts.push(c),
            Err(e) => {
                for key in &keys {
                    let _ = work.remove(&SurveyPlan::part_name(file, *key));
                }
                return Err(in_file(e));
            }
        }
    }
    let counts = GroupCounts::joined(counts);
    let owned: u64 = (0..keys.len())
        .filter_map(|k| counts.of_tile(k))
        .map(|(_, own, _)| own)
        .sum();
    let valid = if keys.is_empty() { 0 } else { counts.valid() };
    if owned != valid {
        return Err(in_file(plan.wrong(format!(
            "its tiles own {owned} of its {valid} valid points: plan it again"
        ))));
    }
    Ok(FileBucketed {
        digest: plan.digest.clone(),
        file,
        color_levels: tiled.decisions().color_levels.name().into(),
        counts,
    })
}

/// Tile `tile`'s own points and the parts of its bucket (their files'
/// counts checked), in the files' order.
fn tile_parts(
    plan: &SurveyPlan,
    tile: usize,
    bucketed: &mut dyn FnMut(usize) -> Result<FileBucketed>,
) -> Result<(u64, Vec<String>)> {
    let t = (plan.tiles.get(tile)).ok_or_else(|| {
        plan.wrong(format!(
            "tile {tile} is not one of its {}",
            plan.tiles.len()
        ))
    })?;
    let (mut own, mut names) = (0u64, Vec::new());
    for &file in &t.files {
        let done = bucketed(file)?;
        let place = (plan.files[file].buckets.iter()).position(|&b| b == tile);
        let (members, owned, _) = place
            .and_then(|k| done.counts.of_tile(k))
            .ok_or_else(|| plan.wrong(format!("file {file}'s counts do not hold tile {tile}")))?;
        own += owned;
        names.push((SurveyPlan::part_name(file, t.key), members));
    }
    let work = plan.work();
    for (name, members) in &names {
        let held = bucket_members(&work, name)?;
        if held != *members {
            return Err(plan.wrong(format!(
                "{} holds {held} points, its file's counts {members}: run that file's bucket job again",
                work.locate(name)
            )));
        }
    }
    Ok((own, names.into_iter().map(|(n, _)| n).collect()))
}

/// Tile `tile`'s job: its bucket's parts smoothed, its own points' colors
/// (what the CLI writes as `tile-J.bin`).
pub fn run_survey_tile(plan: &SurveyPlan, tile: usize) -> Result<TileColors> {
    let options = plan.check()?;
    let (own, names) = tile_parts(plan, tile, &mut |f| plan.bucketed(f))?;
    let order = BatchOrder::for_points(plan.points, &options)?;
    let colors = smooth_bucket_parts(&plan.work(), &names, &options, order.as_ref())?;
    if colors.indices.len() as u64 != own {
        return Err(plan.wrong(format!(
            "tile {tile} smoothed {} own points, its files' counts {own}",
            colors.indices.len()
        )));
    }
    Ok(colors)
}

/// Tile `tile`'s colors as its file in the work folder holds them (`CSTILE3`).
pub fn survey_tile_bytes(plan: &SurveyPlan, tile: usize, colors: &TileColors) -> Vec<u8> {
    super::jobs::tile_file_bytes(&plan.digest, tile, colors)
}

/// File `file`'s write job: the file streamed into `out` with the colors
/// of the tiles that own its points (in the work folder), gathered in
/// `scratch` first: the bytes a whole-file run writes for it.
pub fn write_survey_file(
    plan: &SurveyPlan,
    file: usize,
    out: &mut dyn Sink,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<Merged> {
    let options = plan.check()?;
    let done = plan.bucketed(file)?;
    let (f, input) = plan.open_file(file)?;
    let levels: WideLevels = done.color_levels.parse()?;
    let mut tiled =
        TiledInput::open_member(input, &options, plan.origin, 0, Some(levels), &mut |_| {})?;
    let (first, end) = (f.first, f.first + f.points);
    let results = Results::create(scratch, "colors.bin", f.points)?;
    let mut cache: std::collections::BTreeMap<usize, FileBucketed> = Default::default();
    let (mut found, mut smoothed) = (0u64, 0usize);
    let gathered = (f.owners.iter()).try_for_each(|&tile| {
        let (own, _) = tile_parts(plan, tile, &mut |k| match cache.get(&k) {
            Some(done) => Ok(done.clone()),
            None => {
                let done = plan.bucketed(k)?;
                cache.insert(k, done.clone());
                Ok(done)
            }
        })?;
        let sealed = Sealed {
            digest: &plan.digest,
            at: &plan.at,
        };
        let path = plan.work.join(SurveyPlan::tile_name(tile));
        // The file's own points of the tile: its range of the set's indices.
        let mut local = read_tile_range(&path, sealed, tile, own, plan.points, first..end)?;
        local.indices.iter_mut().for_each(|i| *i -= first);
        found += local.indices.len() as u64;
        smoothed += local.smoothed.iter().filter(|&&s| s).count();
        results.write(scratch, &local)
    });
    let written = gathered.and_then(|()| {
        if found != done.counts.valid() && !f.buckets.is_empty() {
            return Err(plan.wrong(format!(
                "the tiles gave {found} of file {file}'s {} valid points",
                done.counts.valid()
            )));
        }
        tiled
            .write(&mut [out], &results, scratch, None, progress)
            .map(drop)
    });
    results.remove(scratch)?;
    written?;
    Ok(Merged {
        smoothed,
        encoding: tiled.encoding(),
    })
}
