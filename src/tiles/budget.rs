//! Runs within a memory budget (SPEC §10 on one machine): a file larger
//! than memory is smoothed in tiles without ever being held whole.
//!
//! Four passes over the input, none holding it: the first makes the
//! whole-file decisions (the local origin, the color convention) and counts
//! the points on a coarse grid, from which the largest tile side whose
//! tiles fit the budget is chosen; the second copies each valid point, as
//! the whole-file reader would give it, into a bucket file per tile (own
//! and halo; at most [`OPEN_BUCKETS`] at a time, else one pass per group of
//! tiles); then each tile is smoothed from its bucket alone and its own
//! points' colors written at their place in a results file; the last pass
//! reads the input again and writes the output with those colors — the
//! bytes the whole run writes. Peak memory is one tile's run plus a few
//! batches; the temporary disk is one group's buckets plus four bytes a
//! point.

use std::io::{BufWriter, Read, Write};

use super::bucket::{
    BUCKET_RECORD, Bucket, TILE_COLORS_RECORD, TileColors, bucket_name, bucket_record,
    smooth_bucket,
};
use super::density::Density;
use super::grid::{KeyMap, TileGrid, tile_halo};
use super::in_memory::BatchOrder;
use super::reference::{
    AgainstReference, REFERENCE_COLORS, REFERENCE_ENTRY, ReferenceScore, keep_reference,
};
use super::results::{RESULT_BYTES, Results};
use super::sample::{Reservoir, Sample};
use super::storage::{Scratch, ScratchFile};
use crate::cloud::is_valid_position;
use crate::error::{Error, Result};
use crate::io::Encoding;
use crate::io::FileDecisions;
use crate::io::las::CoordinateSystem;
use crate::io::las::DECODED_RECORDS;
use crate::io::stream::{Decoding, PointStream};
use crate::io::{Input, Sink};
use crate::method::{Means, SmoothStats, StatsSum};
use crate::metric::{Quality, QualitySums};
use crate::options::SmoothOptions;

/// What one point in a tile's run costs at its peak, in bytes: its position
/// and color, its index, the neighbourhood index, the method's per-point
/// results and the filter's scratch (measured: docs/scale.md).
pub const BYTES_PER_TILE_POINT: u64 = 160;

/// What a tile's point costs beyond [`BYTES_PER_TILE_POINT`] when tiles are
/// smoothed by other instances (the browser's tile workers): its bucket
/// record moved to the instance, and its colors moved back and read (two
/// copies of a tile-colors record).
pub const BYTES_PER_MOVED_POINT: u64 = BUCKET_RECORD as u64 + 2 * TILE_COLORS_RECORD as u64;

/// What each instance that smooths tiles elsewhere holds whatever its
/// tile: its worker, the wasm module and its heap's start.
pub const BYTES_PER_TILE_WORKER: u64 = 16 << 20;

/// What a point of a tile costs when tiles are smoothed here
/// (`tile_workers` 0) or by `tile_workers` other instances.
pub fn tile_point_bytes(tile_workers: u64) -> u64 {
    BYTES_PER_TILE_POINT
        + if tile_workers > 0 {
            BYTES_PER_MOVED_POINT
        } else {
            0
        }
}

/// How many bucket files are open at once; more tiles take more passes.
pub const OPEN_BUCKETS: usize = 200;

/// What a run within a budget needs beyond the smoothing options.
#[derive(Debug, Clone)]
pub struct MemoryBudget {
    /// Bytes the run may hold at once.
    pub bytes: u64,
    /// The tile side; `None` chooses the largest whose tiles fit.
    pub tile_size: Option<f64>,
    /// Tiles are smoothed here one at a time (0: natively over all the
    /// threads), or by this many other instances at once (the browser's
    /// tile workers), each tile's points moved to them and their colors
    /// back: the budget is shared among them and counts what moves.
    pub tile_workers: usize,
    /// Keep a compressed input's records, decoded by the scan, in the
    /// scratch space, so that the later passes read them instead of
    /// decoding twice more: for a decoder with one thread (wasm), where
    /// decoding is most of a pass; the temporary space grows by the
    /// records' size. Natively a LAZ decodes a chunk per thread.
    pub decode_once: bool,
    /// Points to keep for a viewer: a uniform random sample of the valid
    /// points, before and after ([`BudgetReport::sample`]); 0 keeps none.
    pub sample: usize,
}

impl MemoryBudget {
    /// `bytes`, one tile at a time, of side `tile_size` if given.
    pub fn new(bytes: u64, tile_size: Option<f64>) -> Self {
        MemoryBudget {
            bytes,
            tile_size,
            tile_workers: 0,
            decode_once: false,
            sample: 0,
        }
    }
}

/// The passes of a run within a budget, for progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Reading every point for the whole-file decisions.
    Scanning,
    /// Copying points into the tiles' buckets.
    Bucketing,
    /// Smoothing tile by tile.
    Smoothing,
    /// Writing the output.
    Writing,
    /// Copying a reference file's colors, to score against it.
    ReadingReference,
}

/// What a run within a budget did.
#[derive(Debug, Clone, PartialEq)]
pub struct BudgetReport {
    /// The whole cloud's counts and the tiles' work added up.
    pub stats: SmoothStats,
    /// The tile side used.
    pub tile_size: f64,
    /// Tiles smoothed.
    pub tiles: usize,
    /// Bucketing passes (groups of at most [`OPEN_BUCKETS`] tiles).
    pub groups: usize,
    /// The most points (own and halo) one tile held.
    pub largest_tile: u64,
    /// The memory planned for the largest tile and the fixed parts, bytes.
    pub planned_bytes: u64,
    /// The most temporary disk held at once, bytes.
    pub temp_bytes: u64,
    /// The temporary disk planned before the buckets are written, bytes:
    /// the results and the largest group's buckets as the density grid
    /// bounds them (at least [`BudgetReport::temp_bytes`]).
    pub planned_temp_bytes: u64,
    /// About how many points a point has within the run's radius (itself
    /// included), estimated from the scan's density grid before any tile
    /// is smoothed (none for the lattice, which has no neighbourhoods).
    pub estimated_neighbours: Option<f64>,
    /// A radius that would give about ten, by the same estimate.
    pub proposed_radius: Option<f64>,
    /// The output scored against the input over every valid point (UQI,
    /// MSE, PSNR from sums taken in the write pass); none for fewer than 2.
    pub quality: Option<Quality>,
    /// The input and the output scored against a reference file over
    /// every point valid in both ([`BudgetRun::compare_with`]), if one was
    /// given (and 2 points or more are valid in both).
    pub against_reference: Option<AgainstReference>,
    /// The mean radius the smoothed points were smoothed with.
    pub mean_radius: Option<f64>,
    /// The mean of the finite entropies of the points.
    pub mean_entropy: Option<f64>,
    /// The output's encoding: the input's (a set's first file's).
    pub encoding: Encoding,
    /// Each file's color convention, in order (one for a single file).
    pub color_conventions: Vec<crate::color_space::WideLevels>,
    /// The sample kept for a viewer ([`MemoryBudget::sample`]), its new
    /// colors in once the output is written.
    pub sample: Option<Sample>,
}

/// The budget is too small for the run, and by how much.
fn over_budget(message: String) -> Error {
    Error::OverBudget { message }
}

/// A cloud file, or a set of files taken as one cloud (SPEC §11), opened
/// for tiles (any [`PointStream`] reads): the whole-file decisions made
/// and the points counted on a density grid, in one pass over each file.
pub struct TiledInput {
    /// The files, in the order given: a set's points are theirs
    /// concatenated.
    files: Vec<SetFile>,
    density: Density,
    halo: f64,
    sample: Option<Sample>,
}

/// One file of a [`TiledInput`], and where its points start among the set's.
struct SetFile {
    stream: PointStream,
    first: u64,
}

impl SetFile {
    fn one(stream: PointStream) -> Vec<SetFile> {
        vec![SetFile { stream, first: 0 }]
    }
}

impl TiledInput {
    /// Opens `input` for tiles of a run with `options` (of side `side`, if
    /// known: the density grid starts no coarser), a compressed input's
    /// records decoded as `decoding` says, and a uniform sample of `sample`
    /// points kept for a viewer. Ascii bodies and PCD's binary_compressed
    /// are refused ([`Error::NotStreamable`]).
    pub fn open(
        input: Input,
        options: &SmoothOptions,
        side: Option<f64>,
        decoding: Decoding,
        sample: usize,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<Self> {
        options.validate()?;
        let halo = tile_halo(options);
        let mut density = Density::counting(side.unwrap_or(halo).min(halo).max(1e-3));
        let mut reservoir = Reservoir::new(sample);
        let mut scanned = 0u64;
        let stream = PointStream::open(
            input,
            &mut |c, record| {
                density.add(c);
                reservoir.offer(record);
                scanned += 1;
                if scanned.is_multiple_of(1 << 20) {
                    progress(Pass::Scanning, scanned, 0);
                }
            },
            decoding,
        )?;
        let density = density.finish();
        let sample = (sample > 0)
            .then(|| reservoir.resolve(&stream))
            .transpose()?;
        Ok(TiledInput {
            files: SetFile::one(stream),
            density,
            halo,
            sample,
        })
    }

    /// Opens the files `inputs` as one cloud (SPEC §11): each scanned for
    /// its own color convention, one origin for them all (the least of
    /// their origins: ⌊the least header minimum⌋ of LAS-family files, §9's
    /// over every file's points for PLY and PCD), one density grid. Files
    /// that take an origin on different axes (a LAS beside a float PLY) are
    /// refused, and so are files whose coordinate systems differ unless
    /// `any_coordinate_system`; an error in a file names it.
    pub fn open_set(
        inputs: Vec<Input>,
        options: &SmoothOptions,
        side: Option<f64>,
        any_coordinate_system: bool,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<Self> {
        options.validate()?;
        if inputs.is_empty() {
            return Err(Error::NotOneSet {
                message: "no files were given".into(),
            });
        }
        if !any_coordinate_system {
            same_coordinate_system(&inputs)?;
        }
        let halo = tile_halo(options);
        let mut density = Density::counting(side.unwrap_or(halo).min(halo).max(1e-3));
        let (mut files, mut scanned, mut first) = (Vec::new(), 0u64, 0u64);
        let mut names = Vec::new();
        for input in inputs {
            let name = input.name().to_string();
            let stream = PointStream::open(
                input,
                &mut |c, _| {
                    density.add(c);
                    scanned += 1;
                    if scanned.is_multiple_of(1 << 20) {
                        progress(Pass::Scanning, scanned, 0);
                    }
                },
                Decoding::EachPass,
            )
            .map_err(|e| in_file(&name, e))?;
            let points = stream.points();
            files.push(SetFile { stream, first });
            first = first.checked_add(points).ok_or_else(|| Error::NotOneSet {
                message: "more than 2^64 points".into(),
            })?;
            names.push(name);
        }
        let axes = files[0].stream.origin_axes();
        if let Some(k) = files.iter().position(|f| f.stream.origin_axes() != axes) {
            return Err(Error::NotOneSet {
                message: format!(
                    "{} and {} take their origins on different axes (coordinates stored as doubles or scaled integers in one, as floats in the other): convert them to one kind",
                    names[0], names[k]
                ),
            });
        }
        let origin = (files.iter()).fold([f64::INFINITY; 3], |o, f| {
            let own = f.stream.decisions().origin;
            [0, 1, 2].map(|k| o[k].min(own[k]))
        });
        for file in &mut files {
            file.stream.set_origin(origin);
        }
        Ok(TiledInput {
            files,
            density: density.finish(),
            halo,
            sample: None,
        })
    }

    /// File `input` of a set as its jobs open it (SPEC §11): positions
    /// from the set's `origin`, its points from `first` among the set's,
    /// and its own color convention, decided now in a pass over it that
    /// shows `each` every record's coordinates, or `decided` (by that
    /// pass, in an earlier job).
    pub(crate) fn open_member(
        input: Input,
        options: &SmoothOptions,
        origin: [f64; 3],
        first: u64,
        decided: Option<crate::color_space::WideLevels>,
        each: &mut dyn FnMut([f64; 3]),
    ) -> Result<Self> {
        options.validate()?;
        let mut stream = match decided {
            Some(color_levels) => PointStream::open_decided(
                input,
                FileDecisions {
                    origin,
                    color_levels,
                },
            )?,
            None => PointStream::open(input, &mut |c, _| each(c), Decoding::EachPass)?,
        };
        stream.set_origin(origin);
        Ok(TiledInput {
            files: vec![SetFile { stream, first }],
            density: Density::counting(1.0).finish(),
            halo: tile_halo(options),
            sample: None,
        })
    }

    /// Copies every valid point into the bucket `names[k]` of each tile
    /// `keys[k]` of `grid` that holds it, in one pass: [`GroupCounts`].
    pub(crate) fn bucket_into(
        &self,
        grid: &TileGrid,
        keys: &[[i64; 2]],
        names: &[String],
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<GroupCounts> {
        self.fill_group(grid, keys, names, scratch, None, progress)
    }

    /// The number of points (of every file of a set).
    pub fn points(&self) -> u64 {
        self.files.iter().map(|f| f.stream.points()).sum()
    }

    /// The number of files: one, or a set's.
    pub fn files(&self) -> usize {
        self.files.len()
    }

    /// The first file's stream: a single file's.
    fn first(&self) -> &PointStream {
        &self.files[0].stream
    }

    /// Bytes of decoded records the passes read (kept in the scratch
    /// space, or decoded elsewhere).
    fn decoded_bytes(&self) -> u64 {
        self.files.iter().map(|f| f.stream.decoded_bytes()).sum()
    }

    /// Opens `input` with the whole-file decisions a plan made when it
    /// opened it: no scan, for the merge (no tiles to plan).
    pub fn open_decided(
        input: Input,
        options: &SmoothOptions,
        decisions: FileDecisions,
    ) -> Result<Self> {
        options.validate()?;
        Ok(TiledInput {
            files: SetFile::one(PointStream::open_decided(input, decisions)?),
            density: Density::counting(1.0).finish(),
            halo: tile_halo(options),
            sample: None,
        })
    }

    /// The whole-file decisions (SPEC §10): the local origin the tiles
    /// are aligned at (a set's), and the color convention (of the first
    /// file: a single file's).
    pub fn decisions(&self) -> FileDecisions {
        self.first().decisions()
    }

    /// Each file's color convention, in order.
    pub fn color_conventions(&self) -> Vec<crate::color_space::WideLevels> {
        (self.files.iter())
            .map(|f| f.stream.decisions().color_levels)
            .collect()
    }

    /// The local origin (SPEC §9) the tiles are aligned at.
    pub fn origin(&self) -> [f64; 3] {
        self.decisions().origin
    }

    /// The halo of the run's tiles.
    pub fn halo(&self) -> f64 {
        self.halo
    }

    /// The input's encoding (the output's; a set's first file's).
    pub fn encoding(&self) -> Encoding {
        self.first().encoding()
    }

    /// The sample kept for a viewer, if one was asked for.
    pub fn sample(&self) -> Option<&Sample> {
        self.sample.as_ref()
    }

    /// Bytes the density grid, the sample and a few batches of records hold.
    fn held_bytes(&self) -> u64 {
        let sample = (self.sample.as_ref()).map_or(0, |s| {
            Sample::bytes_for(s.indices.len(), self.first().record_length())
        });
        // One file is read at a time.
        let batches = (self.files.iter())
            .map(|f| {
                let s = &f.stream;
                (s.batch_records() as u64).min(s.points()) * s.record_length() as u64
            })
            .max()
            .unwrap_or(0);
        (self.density.counts.len() as u64) * 48 + sample + 3 * batches
    }

    /// What a run over this input holds whatever its tiles, bytes: the
    /// batch walk's ranks (`batch`; a copy in each instance that smooths
    /// tiles), the tile workers' own (`tile_workers`: 0 when tiles are
    /// smoothed here), the density grid, the open buckets' buffers (in one
    /// instance, or shared among those that bucket ranges of records:
    /// [`BudgetRun::bucketing_jobs`]) and a few batches of records.
    pub fn fixed_bytes(&self, batch: bool, tile_workers: u64) -> u64 {
        (if batch {
            4 * self.points() * tile_workers.max(1)
        } else {
            0
        }) + tile_workers * BYTES_PER_TILE_WORKER
            + self.held_bytes()
            + OPEN_BUCKETS as u64 * BUCKET_BUFFER as u64
            + (16 << 20)
    }

    /// How many points (own and halo) a tile may hold within `bytes` beside
    /// the fixed parts, smoothed here (`tile_workers` 0) or by
    /// `tile_workers` instances at once.
    pub fn members_within(&self, bytes: u64, batch: bool, tile_workers: u64) -> Result<u64> {
        let fixed = self.fixed_bytes(batch, tile_workers);
        let each = tile_point_bytes(tile_workers) * tile_workers.max(1);
        match bytes.saturating_sub(fixed) / each {
            0 => Err(over_budget(format!(
                "{bytes} bytes cannot hold the run's fixed parts ({fixed} bytes{}){}",
                if batch {
                    ", batch's walk order among them"
                } else {
                    ""
                },
                if tile_workers > 0 {
                    format!(" and a tile in each of {tile_workers} tile workers")
                } else {
                    String::new()
                }
            ))),
            members => Ok(members),
        }
    }

    /// The largest side (halving from one tile over the whole cloud) whose
    /// tiles each hold at most `members_allowed` points with their halos, as
    /// the density grid bounds them.
    pub fn grid_within(&self, members_allowed: u64) -> Result<TileGrid> {
        let density = &self.density;
        let mut side = density.extent() + 2.0 * density.cell;
        loop {
            let grid = TileGrid::new(side, self.halo)?;
            let largest = self.largest_tile(&grid);
            if largest <= members_allowed {
                return Ok(grid);
            }
            // Below a few halos (or the grid's cell) tiles are mostly halo.
            if side / 2.0 < 2.0 * self.halo.max(density.cell) {
                return Err(over_budget(format!(
                    "the densest tile of side {side} holds about {largest} points with its halo, more than the budget can smooth ({members_allowed}); smaller tiles would be mostly halo: raise the memory budget"
                )));
            }
            side /= 2.0;
        }
    }

    /// At most how many points (own and halo) a tile of `grid` holds.
    pub fn largest_tile(&self, grid: &TileGrid) -> u64 {
        (self.density.tiles(grid, self.origin()).into_values())
            .max()
            .unwrap_or(0)
    }

    /// The most bucket bytes one group of `grid`'s tiles may hold, as the
    /// density grid bounds their points.
    pub fn planned_bucket_bytes(&self, grid: &TileGrid) -> u64 {
        let bounds = self.density.tiles(grid, self.origin());
        (self.tiles(grid).chunks(OPEN_BUCKETS))
            .map(|group| {
                group
                    .iter()
                    .map(|key| bounds.get(key).copied().unwrap_or(0))
                    .sum::<u64>()
            })
            .max()
            .unwrap_or(0)
            * BUCKET_RECORD as u64
    }

    /// The tiles of `grid` that may own points, in key order.
    pub fn tiles(&self, grid: &TileGrid) -> Vec<[i64; 2]> {
        (self.density.own_tiles(grid.side(), self.origin()))
            .into_iter()
            .collect()
    }

    /// How many bucketing passes the tiles of `grid` take: one per group
    /// of at most [`OPEN_BUCKETS`] tiles.
    pub fn groups(&self, grid: &TileGrid) -> usize {
        self.tiles(grid).len().div_ceil(OPEN_BUCKETS)
    }

    /// Buckets group `group` of the tiles of `grid` that own points into
    /// `scratch` (what [`smooth_bucket`] reads), in one pass over the input:
    /// the group's buckets (a tile holding only halo points has none) and
    /// the file's valid points.
    pub fn bucket_group(
        &self,
        grid: &TileGrid,
        group: usize,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<(Vec<Bucket>, u64)> {
        let tiles = self.tiles(grid);
        let keys = tiles.chunks(OPEN_BUCKETS).nth(group).unwrap_or_default();
        let names: Vec<String> = keys.iter().map(|&k| bucket_name(k)).collect();
        let counts = self.fill_group(grid, keys, &names, scratch, None, progress)?;
        let buckets = held_buckets(keys, names, &counts, scratch, 1)?;
        Ok((buckets, counts.valid))
    }

    /// Removes every bucket of `grid`'s tiles that `scratch` holds (what a
    /// failed run leaves; a missing one is no error).
    pub fn remove_buckets(&self, grid: &TileGrid, scratch: &dyn Scratch) {
        for key in self.tiles(grid) {
            let _ = scratch.remove(&bucket_name(key));
        }
    }

    /// Copies every valid point into the bucket of each of the tiles
    /// `keys` that holds it (own or halo), bucket k named `names[k]`, in one
    /// pass over the input, or over the records of `part`, one of the
    /// pass's parts.
    fn fill_group(
        &self,
        grid: &TileGrid,
        keys: &[[i64; 2]],
        names: &[String],
        scratch: &dyn Scratch,
        part: Option<&BucketingJob>,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<GroupCounts> {
        let parts = part.map_or(1, |job| job.parts);
        let mut writers: KeyMap<(usize, BucketWriter)> = KeyMap::default();
        // The parts of one pass share one pass's buffers.
        let buffer = (bucket_buffer(keys.len()) / parts.max(1)).max(4 << 10);
        for (k, (key, name)) in keys.iter().zip(names).enumerate() {
            let file = scratch.create(name)?;
            writers.insert(*key, (k, BufWriter::with_capacity(buffer, file)));
        }
        let mut counts = GroupCounts {
            members: vec![0; keys.len()],
            own: vec![0; keys.len()],
            own_sum: vec![0; keys.len()],
            valid: 0,
        };
        let total = self.points();
        let mut failed = None;
        for file in &self.files {
            let (stream, offset) = (&file.stream, file.first);
            let range = part.map_or(0..stream.points(), |job| {
                job.first..job.first.saturating_add(job.count)
            });
            let length = stream.record_length();
            stream.for_each_batch_in(range, &mut |first, records| {
                for (i, record) in records.chunks_exact(length).enumerate() {
                    let p = stream.position(record);
                    if !is_valid_position(&p) {
                        continue;
                    }
                    counts.valid += 1;
                    let own_index = first + i as u64;
                    let color = stream.color(record, own_index)?;
                    let index = offset + own_index;
                    grid.holders(&p, |key, own| {
                        let Some((k, writer)) = writers.get_mut(&key) else {
                            return;
                        };
                        counts.members[*k] += 1;
                        counts.own[*k] += own as u64;
                        if own {
                            counts.own_sum[*k] = counts.own_sum[*k].wrapping_add(index);
                        }
                        if let Err(e) = writer.write_all(&bucket_record(index, own, &p, color)) {
                            failed.get_or_insert_with(|| scratch.error(&names[*k], e));
                        }
                    });
                }
                progress(
                    Pass::Bucketing,
                    offset + first + (records.len() / length) as u64,
                    total,
                );
                failed.take().map_or(Ok(()), Err)
            })?;
        }
        for (_, (k, writer)) in writers {
            // Flushed before it closes: a storage may hold writes until then.
            let mut file =
                (writer.into_inner()).map_err(|e| scratch.error(&names[k], e.into_error()))?;
            file.flush().map_err(|e| scratch.error(&names[k], e))?;
        }
        Ok(counts)
    }

    /// Writes each file to its output in `outs` (opened for reading too: a
    /// COPC's hierarchy is fixed from what was written), reading it again
    /// and the new colors from `results` in `scratch`: the whole run's
    /// bytes. Gives the sums that score the output against the input over
    /// every valid point (UQI, MSE, PSNR), adds the sample's new colors,
    /// and scores against `reference` if given.
    pub(crate) fn write(
        &mut self,
        outs: &mut [&mut dyn Sink],
        results: &Results,
        scratch: &dyn Scratch,
        mut reference: Option<&mut ReferenceScore>,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<QualitySums> {
        if outs.len() != self.files.len() {
            return Err(Error::LengthMismatch {
                what: format!("{} outputs for {} files", outs.len(), self.files.len()),
            });
        }
        let n = self.points();
        let mut sample = self.sample.as_mut();
        let mut next = 0;
        let place = results.locate(scratch);
        // The files are written in order: their results follow each other.
        let mut colors = results.reader(scratch)?;
        let mut patch = Vec::new();
        let mut sums = QualitySums::default();
        for (file, out) in self.files.iter().zip(outs.iter_mut()) {
            let (stream, offset) = (&file.stream, file.first);
            let length = stream.record_length();
            stream.write(&mut **out, &mut |first, records| {
                let count = records.len() / length;
                patch.resize(RESULT_BYTES as usize * count, 0);
                let patch = &mut patch[..];
                (colors.read_exact(patch)).map_err(|e| Error::Io {
                    path: place.clone(),
                    message: e.to_string(),
                })?;
                if let Some(reference) = reference.as_deref_mut() {
                    reference.next_batch(count)?;
                }
                let entries = patch.chunks_exact(RESULT_BYTES as usize);
                for (i, (record, c)) in records.chunks_exact_mut(length).zip(entries).enumerate() {
                    if !is_valid_position(&stream.position(record)) {
                        continue;
                    }
                    let own_index = first + i as u64;
                    let before = stream.color(record, own_index)?;
                    let after = if c[3] == 1 {
                        stream.set_color(record, [c[0], c[1], c[2]]);
                        [c[0], c[1], c[2]]
                    } else {
                        before
                    };
                    sums.add(before, after);
                    if let Some(reference) = reference.as_deref_mut() {
                        reference.add(i, before, after);
                    }
                    if let Some(s) = sample.as_deref_mut()
                        && s.indices.get(next) == Some(&(offset + own_index))
                    {
                        s.after.push(after);
                        next += 1;
                    }
                }
                progress(Pass::Writing, offset + first + count as u64, n);
                Ok(())
            })?;
        }
        Ok(sums)
    }
}

/// `error` in the file `name` of a set, naming it.
fn in_file(name: &str, error: Error) -> Error {
    Error::InFile {
        file: name.to_string(),
        error: Box::new(error),
    }
}

/// Refuses files whose coordinate systems differ ([`CoordinateSystem::same_as`]),
/// naming the first two that do; read from their headers only.
pub(crate) fn same_coordinate_system(inputs: &[Input]) -> Result<()> {
    let systems = (inputs.iter())
        .map(|input| PointStream::coordinate_system(input).map_err(|e| in_file(input.name(), e)))
        .collect::<Result<Vec<CoordinateSystem>>>()?;
    match systems.iter().position(|s| !s.same_as(&systems[0])) {
        None => Ok(()),
        Some(k) => Err(Error::NotOneSet {
            message: format!(
                "{} is in {} but {} in {}: reproject them to one system, or take them as they are (--any-crs)",
                inputs[0].name(),
                systems[0].describe(),
                inputs[k].name(),
                systems[k].describe()
            ),
        }),
    }
}

/// What one bucketing pass wrote, per tile of the group, and the valid
/// points it read (the whole file's, or a part's: [`bucket_part`]).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GroupCounts {
    members: Vec<u64>,
    own: Vec<u64>,
    /// The wrapping sum of each tile's own points' indices.
    own_sum: Vec<u64>,
    valid: u64,
}

impl GroupCounts {
    /// Tile `k`'s points with its halo, its own points and their indices' wrapping sum.
    pub(crate) fn of_tile(&self, k: usize) -> Option<(u64, u64, u64)> {
        Some((
            *self.members.get(k)?,
            *self.own.get(k)?,
            *self.own_sum.get(k)?,
        ))
    }

    /// The valid points the pass read.
    pub fn valid(&self) -> u64 {
        self.valid
    }

    /// The counts of several passes over other tiles, one after the other.
    pub(crate) fn joined(parts: Vec<GroupCounts>) -> GroupCounts {
        let mut all = GroupCounts {
            members: Vec::new(),
            own: Vec::new(),
            own_sum: Vec::new(),
            valid: parts.first().map_or(0, |p| p.valid),
        };
        for part in parts {
            all.members.extend(part.members);
            all.own.extend(part.own);
            all.own_sum.extend(part.own_sum);
        }
        all
    }

    /// The counts of parts of one pass added up.
    fn added(parts: &[GroupCounts], tiles: usize) -> Result<GroupCounts> {
        let mut sum = GroupCounts {
            members: vec![0; tiles],
            own: vec![0; tiles],
            own_sum: vec![0; tiles],
            valid: 0,
        };
        for part in parts {
            if [&part.members, &part.own, &part.own_sum]
                .iter()
                .any(|v| v.len() != tiles)
            {
                return Err(Error::LengthMismatch {
                    what: format!(
                        "a bucketing part counted {} tiles, not the group's {tiles}",
                        part.members.len()
                    ),
                });
            }
            for k in 0..tiles {
                sum.members[k] += part.members[k];
                sum.own[k] += part.own[k];
                sum.own_sum[k] = sum.own_sum[k].wrapping_add(part.own_sum[k]);
            }
            sum.valid += part.valid;
        }
        Ok(sum)
    }
}

/// The buckets of the group's tiles `keys` (files `names`, or their
/// `parts` files each) that own points; the others' files removed.
fn held_buckets(
    keys: &[[i64; 2]],
    names: Vec<String>,
    counts: &GroupCounts,
    scratch: &dyn Scratch,
    parts: usize,
) -> Result<Vec<Bucket>> {
    let mut buckets = Vec::new();
    for (k, name) in names.into_iter().enumerate() {
        if counts.own[k] == 0 {
            for file in part_names(&name, parts) {
                scratch.remove(&file)?;
            }
            continue;
        }
        buckets.push(Bucket {
            key: keys[k],
            name,
            members: counts.members[k],
            own: counts.own[k],
            own_sum: counts.own_sum[k],
        });
    }
    Ok(buckets)
}

/// The files bucket `name` is in when `parts` instances bucketed apart
/// ([`bucket_part`]): their bytes in this order are the bucket's; one part
/// is the bucket's own file.
pub fn part_names(name: &str, parts: usize) -> Vec<String> {
    match parts {
        1 => vec![name.to_string()],
        _ => (0..parts).map(|k| format!("{name}#{k}")).collect(),
    }
}

/// What another instance needs to bucket a range of a group's records
/// ([`bucket_part`]): the whole-file decisions, the grid, the group's
/// tiles and the range.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BucketingJob {
    /// The local origin.
    pub origin: [f64; 3],
    /// The color convention's name.
    pub color_levels: String,
    /// The tile side.
    pub side: f64,
    /// The run's halo.
    pub halo: f64,
    /// The group's tiles, in order.
    pub keys: Vec<[i64; 2]>,
    /// This part, of `parts`.
    pub part: usize,
    /// The parts the group is bucketed in.
    pub parts: usize,
    /// Its first record.
    pub first: u64,
    /// Its records.
    pub count: u64,
}

/// Buckets the records of `job` of `input` (binary PLY or PCD) into the
/// part files of the group's buckets in `scratch` ([`part_names`]): what
/// [`BudgetRun::add_bucketed`] takes, with the other parts' counts.
pub fn bucket_part(
    input: Input,
    job: &BucketingJob,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<GroupCounts> {
    let decisions = FileDecisions {
        origin: job.origin,
        color_levels: job.color_levels.parse()?,
    };
    let tiled = TiledInput {
        files: SetFile::one(PointStream::open_decided(input, decisions)?),
        density: Density::counting(1.0).finish(),
        halo: job.halo,
        sample: None,
    };
    let grid = TileGrid::new(job.side, job.halo)?;
    let names: Vec<String> = (job.keys.iter())
        .map(|&key| part_names(&bucket_name(key), job.parts).swap_remove(job.part))
        .collect();
    let filled = tiled.fill_group(&grid, &job.keys, &names, scratch, Some(job), progress);
    if filled.is_err() {
        for name in &names {
            let _ = scratch.remove(name);
        }
    }
    filled
}

/// A bucket being filled, buffered.
type BucketWriter<'a> = BufWriter<Box<dyn ScratchFile + 'a>>;

/// Each bucket's write buffer when [`OPEN_BUCKETS`] are open.
const BUCKET_BUFFER: usize = 64 << 10;

/// Each bucket's write buffer when `open` are open: the memory of
/// [`OPEN_BUCKETS`] buffers shared among them, up to a megabyte each
/// (fewer, larger writes: a write to the browser's private file system
/// costs a call into JS and one of its own).
fn bucket_buffer(open: usize) -> usize {
    (OPEN_BUCKETS * BUCKET_BUFFER / open.max(1)).clamp(BUCKET_BUFFER, 1 << 20)
}

/// A run within a budget taken a step at a time, for a caller that
/// smooths its tiles elsewhere (the browser's workers, several at once):
/// [`BudgetRun::open`] scans the input and plans the tiles;
/// [`BudgetRun::bucket_group`] buckets each group of tiles; each bucket is
/// smoothed by [`smooth_bucket`] (here, or in another instance with the
/// bucket's bytes) and given back, in the group's order, to
/// [`BudgetRun::add_tile`]; [`BudgetRun::finish`] writes the output. The
/// steps are [`smooth_within_budget`]'s, so the bytes are its.
pub struct BudgetRun {
    tiled: TiledInput,
    grid: TileGrid,
    members_allowed: u64,
    /// The memory left for tiles beside the fixed parts, bytes.
    tile_bytes: u64,
    /// The scan keeps the decoded records in the scratch space.
    keeps_decoded: bool,
    results: Results,
    report: BudgetReport,
    means: Means,
    own_done: u64,
    /// A reference's colors are kept in the scratch space.
    reference_kept: bool,
}

impl BudgetRun {
    /// Scans `input` and plans its tiles for `options` within `budget`,
    /// its results file created in `scratch`. A compressed input's records
    /// come from `decoded` if given (all of them, in order, decoded
    /// elsewhere: [`LasStream::decode_range`](crate::io::las::LasStream::decode_range)).
    pub fn open(
        input: Input,
        decoded: Option<Input>,
        options: &SmoothOptions,
        budget: &MemoryBudget,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<Self> {
        let decoding = match decoded {
            Some(records) => Decoding::Done(records),
            None if budget.decode_once => Decoding::Once(scratch),
            None => Decoding::EachPass,
        };
        let keeps_decoded = matches!(decoding, Decoding::Once(_));
        let tiled = TiledInput::open(
            input,
            options,
            budget.tile_size,
            decoding,
            budget.sample,
            progress,
        )?;
        Self::planned(tiled, keeps_decoded, options, budget, scratch)
    }

    /// Scans the files `inputs` as one cloud (SPEC §11:
    /// [`TiledInput::open_set`]) and plans their tiles for `options`
    /// within `budget`, its results file created in `scratch`; each file
    /// is written to its own output ([`BudgetRun::finish_each`]). Each pass
    /// decodes a compressed file again (`budget.decode_once` and
    /// `budget.sample` are a single file's).
    pub fn open_set(
        inputs: Vec<Input>,
        any_coordinate_system: bool,
        options: &SmoothOptions,
        budget: &MemoryBudget,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<Self> {
        let tiled = TiledInput::open_set(
            inputs,
            options,
            budget.tile_size,
            any_coordinate_system,
            progress,
        )?;
        Self::planned(tiled, false, options, budget, scratch)
    }

    /// The run over `tiled`, its tiles planned within `budget`.
    fn planned(
        tiled: TiledInput,
        keeps_decoded: bool,
        options: &SmoothOptions,
        budget: &MemoryBudget,
        scratch: &dyn Scratch,
    ) -> Result<Self> {
        let n = tiled.points();
        let points = usize::try_from(n).map_err(|_| over_budget(format!("{n} points")))?;
        let batch = options.method == crate::options::Method::Batch;
        let workers = budget.tile_workers as u64;
        let fixed = tiled.fixed_bytes(batch, workers);
        let members_allowed = tiled.members_within(budget.bytes, batch, workers)?;
        let grid = match budget.tile_size {
            Some(side) => TileGrid::new(side, tiled.halo())?,
            None => tiled.grid_within(members_allowed)?,
        };
        let results = Results::create(scratch, RESULTS_NAME, n)?;
        let report = BudgetReport {
            stats: SmoothStats {
                points,
                seeds: batch.then_some(0),
                ..SmoothStats::default()
            },
            tile_size: grid.side(),
            tiles: 0,
            groups: tiled.groups(&grid),
            largest_tile: 0,
            planned_bytes: fixed
                + workers.max(1) * tiled.largest_tile(&grid) * tile_point_bytes(workers),
            temp_bytes: RESULT_BYTES * n + tiled.decoded_bytes(),
            planned_temp_bytes: RESULT_BYTES * n
                + tiled.decoded_bytes()
                + tiled.planned_bucket_bytes(&grid),
            estimated_neighbours: (options.filter != crate::options::Filter::Lattice)
                .then(|| tiled.density.mean_neighbours(options.radius))
                .flatten(),
            proposed_radius: tiled.density.radius_for(10.0),
            quality: None,
            against_reference: None,
            mean_radius: None,
            mean_entropy: None,
            encoding: tiled.encoding(),
            color_conventions: tiled.color_conventions(),
            sample: None,
        };
        Ok(BudgetRun {
            tile_bytes: budget.bytes.saturating_sub(fixed),
            keeps_decoded: keeps_decoded && tiled.decoded_bytes() > 0,
            tiled,
            grid,
            members_allowed,
            results,
            report,
            means: Means::default(),
            own_done: 0,
            reference_kept: false,
        })
    }

    /// Bytes the run keeps in the scratch space whatever its tiles: the
    /// results, a LAZ's decoded records and a reference's colors.
    fn kept_bytes(&self) -> u64 {
        let n = self.tiled.points();
        RESULT_BYTES * n
            + self.tiled.decoded_bytes()
            + if self.reference_kept {
                REFERENCE_ENTRY * n
            } else {
                0
            }
    }

    /// Scores the input and the output against `reference`, a file of the
    /// same points (in any format the run streams), over every point valid
    /// in both ([`BudgetReport::against_reference`]): its colors are copied
    /// into `scratch` now (four bytes a point) and read beside the write
    /// pass. Call it before [`BudgetRun::finish`].
    pub fn compare_with(
        &mut self,
        reference: Input,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<()> {
        let points = self.tiled.points();
        if let Err(e) = keep_reference(reference, points, scratch, progress) {
            let _ = scratch.remove(REFERENCE_COLORS);
            return Err(e);
        }
        self.reference_kept = true;
        let added = REFERENCE_ENTRY * points;
        self.report.temp_bytes += added;
        self.report.planned_temp_bytes += added;
        Ok(())
    }

    /// What the run has done so far; its memory plan, tiles and temporary
    /// space are known once it is open.
    pub fn report(&self) -> &BudgetReport {
        &self.report
    }

    /// The sample kept for a viewer (its colors before the run), if one
    /// was asked for.
    pub fn sample(&self) -> Option<&Sample> {
        self.tiled.sample()
    }

    /// Buckets group `group` (of [`BudgetReport::groups`]) into `scratch`:
    /// its tiles' buckets, each checked against the budget, largest first
    /// (ties in key order) — the order their tiles are smoothed and added
    /// in, so that tiles smoothed by several instances at once end
    /// together rather than one instance taking the largest last.
    pub fn bucket_group(
        &mut self,
        group: usize,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<Vec<Bucket>> {
        let (buckets, valid) = self
            .tiled
            .bucket_group(&self.grid, group, scratch, progress)?;
        self.checked(buckets, valid)
    }

    /// The jobs that bucket group `group` over `parts` other instances at
    /// once, a range of records each ([`bucket_part`]); none when the
    /// input's records do not read by ranges (a LAS-family file) or
    /// `parts` is below 2.
    pub fn bucketing_jobs(&self, group: usize, parts: usize) -> Option<Vec<BucketingJob>> {
        let tiled = &self.tiled;
        if parts < 2 || tiled.files() > 1 || !tiled.first().reads_ranges() {
            return None;
        }
        let tiles = tiled.tiles(&self.grid);
        let keys = tiles.chunks(OPEN_BUCKETS).nth(group)?.to_vec();
        let (n, decisions) = (tiled.points(), tiled.decisions());
        let share = n.div_ceil(parts as u64);
        Some(
            (0..parts)
                .map(|part| BucketingJob {
                    origin: decisions.origin,
                    color_levels: decisions.color_levels.name().into(),
                    side: self.grid.side(),
                    halo: tiled.halo(),
                    keys: keys.clone(),
                    part,
                    parts,
                    first: (part as u64 * share).min(n),
                    count: share.min(n - (part as u64 * share).min(n)),
                })
                .collect(),
        )
    }

    /// Takes in group `group` bucketed apart: the counts of each of its
    /// [`BudgetRun::bucketing_jobs`], in order, whose part files are in
    /// `scratch`. The group's buckets, as [`BudgetRun::bucket_group`]
    /// gives them; each one's bytes are its [`part_names`] files', in order.
    pub fn add_bucketed(
        &mut self,
        group: usize,
        parts: &[GroupCounts],
        scratch: &dyn Scratch,
    ) -> Result<Vec<Bucket>> {
        let tiles = self.tiled.tiles(&self.grid);
        let keys = tiles.chunks(OPEN_BUCKETS).nth(group).unwrap_or_default();
        let names: Vec<String> = keys.iter().map(|&k| bucket_name(k)).collect();
        let counts = GroupCounts::added(parts, keys.len())?;
        if counts.valid > self.tiled.points() {
            return Err(Error::LengthMismatch {
                what: format!(
                    "the bucketing parts counted {} valid points of {}",
                    counts.valid,
                    self.tiled.points()
                ),
            });
        }
        let buckets = held_buckets(keys, names, &counts, scratch, parts.len())?;
        self.checked(buckets, counts.valid)
    }

    /// A group's `buckets` (of `valid` points read) checked against the
    /// budget and put largest first.
    fn checked(&mut self, mut buckets: Vec<Bucket>, valid: u64) -> Result<Vec<Bucket>> {
        buckets.sort_by_key(|b| std::cmp::Reverse(b.members));
        self.report.stats.valid = valid as usize;
        let held: u64 = buckets.iter().map(|b| b.members).sum();
        let disk = self.kept_bytes() + held * BUCKET_RECORD as u64;
        self.report.temp_bytes = self.report.temp_bytes.max(disk);
        if let Some(bucket) = buckets.iter().find(|b| b.members > self.members_allowed) {
            return Err(over_budget(format!(
                "tile {:?} of side {} holds {} points with its halo, more than the {} bytes left after the fixed parts can smooth ({} points); raise the memory budget or give a smaller tile size",
                bucket.key,
                self.grid.side(),
                bucket.members,
                self.tile_bytes,
                self.members_allowed
            )));
        }
        Ok(buckets)
    }

    /// Takes in the smoothed `tile` of `bucket` (its bucket already
    /// removed from `scratch`): its colors into the results, its work into
    /// the report. Tiles come in their groups' order.
    pub fn add_tile(
        &mut self,
        bucket: &Bucket,
        tile: &TileColors,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<()> {
        // Colors from elsewhere are checked to be this tile's: its own
        // points, ascending (another tile's, or a stale worker's, would
        // write over points it does not own).
        let n = self.tiled.points();
        let ascending = tile.indices.windows(2).all(|w| w[0] < w[1]);
        let sum = (tile.indices.iter()).fold(0u64, |s, &i| s.wrapping_add(i));
        if tile.indices.len() as u64 != bucket.own
            || !ascending
            || tile.indices.last().is_some_and(|&i| i >= n)
            || sum != bucket.own_sum
        {
            return Err(Error::LengthMismatch {
                what: format!(
                    "tile {:?} came back with {} points that are not its {} own points",
                    bucket.key,
                    tile.indices.len(),
                    bucket.own
                ),
            });
        }
        let report = &mut self.report;
        report.tiles += 1;
        report.largest_tile = report.largest_tile.max(bucket.members);
        self.results.write(scratch, tile)?;
        self.means.add(&tile.smoothed, &tile.radius, &tile.entropy);
        report.stats.smoothed += tile.smoothed.iter().filter(|&&s| s).count();
        report.stats.add(&tile.stats, StatsSum::Tiles);
        self.own_done += tile.indices.len() as u64;
        progress(Pass::Smoothing, self.own_done, report.stats.valid as u64);
        Ok(())
    }

    /// Writes the output to `out` (read too: a COPC's hierarchy is fixed
    /// from what was written) once every tile is in, and removes the
    /// results: the run's report.
    pub fn finish(
        self,
        out: &mut dyn Sink,
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<BudgetReport> {
        self.finish_each(&mut [out], scratch, progress)
    }

    /// [`BudgetRun::finish`] for a set of files: each written to its
    /// output in `outs`, in the files' order.
    pub fn finish_each(
        self,
        outs: &mut [&mut dyn Sink],
        scratch: &dyn Scratch,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<BudgetReport> {
        let BudgetRun {
            mut tiled,
            results,
            mut report,
            means,
            reference_kept,
            keeps_decoded,
            ..
        } = self;
        let mut reference = reference_kept
            .then(|| ReferenceScore::open(scratch))
            .transpose()?;
        let sums = tiled.write(outs, &results, scratch, reference.as_mut(), progress)?;
        report.quality = sums.quality().ok();
        if let Some(reference) = reference {
            report.against_reference = reference.scores();
            drop(reference);
            scratch.remove(REFERENCE_COLORS)?;
        }
        report.sample = tiled.sample.take();
        results.remove(scratch)?;
        // The decoded records are closed before they are removed.
        drop(tiled);
        if keeps_decoded {
            scratch.remove(DECODED_RECORDS)?;
        }
        report.mean_radius = means.radius();
        report.mean_entropy = means.entropy();
        Ok(report)
    }

    /// Removes what the run keeps in `scratch` (after a failure; a file
    /// already gone is no error).
    pub fn abandon(self, scratch: &dyn Scratch) {
        self.tiled.remove_buckets(&self.grid, scratch);
        drop(self);
        remove_run_files(scratch);
    }
}

/// Smooths the cloud file `input` (LAS, LAZ, COPC, binary PLY or binary
/// PCD) into `output` (read too: a COPC's hierarchy is fixed from what was
/// written) within `budget`, keeping its buckets and results in `scratch`:
/// the bytes the whole run (`smooth` and `CloudFile::to_bytes`) gives, for
/// batch those of the run in tiles of the same side (SPEC §10). The input
/// and the output are scored against `reference` if given (a file of the
/// same points). `progress` is told each pass's points done out of its
/// total.
pub fn smooth_within_budget(
    input: Input,
    output: &mut dyn Sink,
    options: &SmoothOptions,
    budget: &MemoryBudget,
    scratch: &dyn Scratch,
    reference: Option<Input>,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<BudgetReport> {
    let mut run = BudgetRun::open(input, None, options, budget, scratch, progress)?;
    if let Some(reference) = reference
        && let Err(e) = run.compare_with(reference, scratch, progress)
    {
        run.abandon(scratch);
        return Err(e);
    }
    run_tiles(run, &mut [output], options, scratch, progress)
}

/// Smooths the files `inputs` as one cloud (SPEC §11), each into its own
/// output in `outputs` (in order; read too), within `budget`: every
/// point's colors those of one run over all the files' points, each file
/// written with the bytes a whole-file run writes for it given those
/// colors (for batch, its visiting order over the files' points in the
/// given order, in tiles of one side). Files whose coordinate systems
/// differ are refused unless `any_coordinate_system`.
pub fn smooth_set_within_budget(
    inputs: Vec<Input>,
    outputs: &mut [&mut dyn Sink],
    any_coordinate_system: bool,
    options: &SmoothOptions,
    budget: &MemoryBudget,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<BudgetReport> {
    if outputs.len() != inputs.len() {
        return Err(Error::LengthMismatch {
            what: format!("{} outputs for {} files", outputs.len(), inputs.len()),
        });
    }
    let run = BudgetRun::open_set(
        inputs,
        any_coordinate_system,
        options,
        budget,
        scratch,
        progress,
    )?;
    run_tiles(run, outputs, options, scratch, progress)
}

/// Buckets, smooths and writes `run`'s tiles, group by group.
fn run_tiles(
    mut run: BudgetRun,
    outputs: &mut [&mut dyn Sink],
    options: &SmoothOptions,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<BudgetReport> {
    let order = BatchOrder::for_points(run.tiled.points(), options)?;
    // The passes, whose failure (a full disk, a bad record) leaves nothing
    // in `scratch`: every file is closed before the removal.
    let mut tiles = || -> Result<()> {
        for group in 0..run.report.groups {
            for bucket in run.bucket_group(group, scratch, progress)? {
                let tile = smooth_bucket(scratch, &bucket.name, options, order.as_ref())?;
                scratch.remove(&bucket.name)?;
                run.add_tile(&bucket, &tile, scratch, progress)?;
            }
        }
        Ok(())
    };
    if let Err(e) = tiles() {
        run.abandon(scratch);
        return Err(e);
    }
    // A failed write leaves only the results and decoded records.
    (run.finish_each(outputs, scratch, progress)).inspect_err(|_| remove_run_files(scratch))
}

/// Removes the results and decoded records a run keeps in `scratch` (a
/// file already gone is no error).
fn remove_run_files(scratch: &dyn Scratch) {
    let _ = scratch.remove(RESULTS_NAME);
    let _ = scratch.remove(DECODED_RECORDS);
    let _ = scratch.remove(REFERENCE_COLORS);
}

/// The results file of a run within a budget, in its scratch space.
const RESULTS_NAME: &str = "colors.bin";
