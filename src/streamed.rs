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

use std::collections::{BTreeSet, HashMap};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::cloud::is_valid_position;
use crate::error::{Error, Result};
use crate::io::Encoding;
use crate::io::las::FileDecisions;
use crate::io::stream::PointStream;
use crate::method::{SmoothOutput, SmoothStats};
use crate::options::SmoothOptions;
use crate::tiles::{BatchOrder, TileGrid, add_tile_work, smooth_members, tile_halo};

/// What one point in a tile's run costs at its peak, in bytes: its position
/// and color, its index, the neighbourhood index, the method's per-point
/// results and the filter's scratch (measured: docs/scale.md).
pub const BYTES_PER_TILE_POINT: u64 = 160;

/// How many bucket files are open at once; more tiles take more passes.
pub const OPEN_BUCKETS: usize = 200;

/// Cells the density grid of the first pass may hold before it coarsens.
const MOST_DENSITY_CELLS: usize = 1 << 20;

/// A bucket record: the point's index (the top bit set for an own point),
/// its position and its color.
const BUCKET_RECORD: usize = 8 + 12 + 3;
const OWN_BIT: u64 = 1 << 63;

/// What a run within a budget needs beyond the smoothing options.
#[derive(Debug, Clone)]
pub struct MemoryBudget {
    /// Bytes the run may hold at once.
    pub bytes: u64,
    /// The tile side; `None` chooses the largest whose tiles fit.
    pub tile_size: Option<f64>,
    /// A folder for the buckets and the results (created and emptied by
    /// the caller).
    pub temp_dir: PathBuf,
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
    /// The mean radius the smoothed points were smoothed with.
    pub mean_radius: Option<f64>,
    /// The mean of the finite entropies of the points.
    pub mean_entropy: Option<f64>,
    /// The output's encoding: the input's.
    pub encoding: Encoding,
}

/// Points counted on a square grid of absolute coordinates that coarsens
/// (doubling its cell) whenever it would hold too many cells.
struct Density {
    cell: f64,
    /// The most cells before the grid coarsens.
    most_cells: usize,
    counts: HashMap<[i64; 2], u64>,
}

impl Density {
    fn new(cell: f64) -> Self {
        Self::with_most_cells(cell, MOST_DENSITY_CELLS)
    }

    fn with_most_cells(cell: f64, most_cells: usize) -> Self {
        Density {
            cell,
            most_cells,
            counts: HashMap::new(),
        }
    }

    fn add(&mut self, c: [f64; 3]) {
        if !(c[0].is_finite() && c[1].is_finite()) {
            return;
        }
        let key = [
            (c[0] / self.cell).floor() as i64,
            (c[1] / self.cell).floor() as i64,
        ];
        *self.counts.entry(key).or_insert(0) += 1;
        if self.counts.len() > self.most_cells {
            self.cell *= 2.0;
            let mut coarse = HashMap::new();
            for (k, n) in self.counts.drain() {
                *coarse.entry(k.map(|v| v.div_euclid(2))).or_insert(0) += n;
            }
            self.counts = coarse;
        }
    }

    /// For each tile of `grid` that may hold points, at most how many
    /// points (own and halo) it holds: each cell's count goes to every tile
    /// whose grown square its square meets. `origin` is the local origin.
    fn tiles(&self, grid: &TileGrid, origin: [f64; 3]) -> HashMap<[i64; 2], u64> {
        let mut tiles = HashMap::new();
        self.cells_in_tiles(grid.side(), grid.halo(), origin, |tile, n| {
            *tiles.entry(tile).or_insert(0) += n
        });
        tiles
    }

    /// The tiles whose own squares may hold points.
    fn own_tiles(&self, side: f64, origin: [f64; 3]) -> BTreeSet<[i64; 2]> {
        let mut tiles = BTreeSet::new();
        self.cells_in_tiles(side, 0.0, origin, |tile, _| {
            tiles.insert(tile);
        });
        tiles
    }

    /// Calls `meet(tile, count)` for each cell and every tile of side
    /// `side` whose square grown by `margin` meets the cell's square
    /// (relative to `origin`, a rounding wider).
    fn cells_in_tiles(
        &self,
        side: f64,
        margin: f64,
        origin: [f64; 3],
        mut meet: impl FnMut([i64; 2], u64),
    ) {
        let cell = self.cell;
        for (key, &n) in &self.counts {
            let low = [0, 1].map(|k| key[k] as f64 * cell - origin[k] - 1e-6 * cell);
            let high = [0, 1].map(|k| (key[k] + 1) as f64 * cell - origin[k] + 1e-6 * cell);
            let first = low.map(|v| ((v - margin) / side).floor() as i64);
            let last = high.map(|v| ((v + margin) / side).floor() as i64);
            for tx in first[0]..=last[0] {
                for ty in first[1]..=last[1] {
                    meet([tx, ty], n);
                }
            }
        }
    }

    /// The side of the square that holds every point.
    fn extent(&self) -> f64 {
        let span = |k: usize| {
            let (lo, hi) = (self.counts.keys()).fold((i64::MAX, i64::MIN), |(lo, hi), c| {
                (lo.min(c[k]), hi.max(c[k]))
            });
            (hi - lo + 1).max(1) as f64 * self.cell
        };
        span(0).max(span(1))
    }
}

/// The budget is too small for the run, and by how much.
fn over_budget(message: String) -> Error {
    Error::OverBudget { message }
}

/// A cloud file opened for tiles (any [`PointStream`] reads): its
/// whole-file decisions made and its points counted on a density grid, in
/// one pass.
pub struct TiledInput {
    stream: PointStream,
    density: Density,
    halo: f64,
}

impl TiledInput {
    /// Opens `input` for tiles of a run with `options` (of side `side`, if
    /// known: the density grid starts no coarser). Ascii bodies and PCD's
    /// binary_compressed are refused ([`Error::NotStreamable`]).
    pub fn open(
        input: &Path,
        options: &SmoothOptions,
        side: Option<f64>,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<Self> {
        options.validate()?;
        let halo = tile_halo(options);
        let mut density = Density::new(side.unwrap_or(halo).min(halo).max(1e-3));
        let mut scanned = 0u64;
        let stream = PointStream::open(input, &mut |c| {
            density.add(c);
            scanned += 1;
            if scanned.is_multiple_of(1 << 20) {
                progress(Pass::Scanning, scanned, 0);
            }
        })?;
        Ok(TiledInput {
            stream,
            density,
            halo,
        })
    }

    /// The number of points.
    pub fn points(&self) -> u64 {
        self.stream.points()
    }

    /// Opens `input` with the whole-file decisions a plan made when it
    /// opened it: no scan, for the merge (no tiles to plan).
    pub fn open_decided(
        input: &Path,
        options: &SmoothOptions,
        decisions: FileDecisions,
    ) -> Result<Self> {
        options.validate()?;
        Ok(TiledInput {
            stream: PointStream::open_decided(input, decisions)?,
            density: Density::new(1.0),
            halo: tile_halo(options),
        })
    }

    /// The whole-file decisions (SPEC §10): the local origin the tiles
    /// are aligned at, and the color convention.
    pub fn decisions(&self) -> FileDecisions {
        self.stream.decisions()
    }

    /// The local origin (SPEC §9) the tiles are aligned at.
    pub fn origin(&self) -> [f64; 3] {
        self.decisions().origin
    }

    /// The halo of the run's tiles.
    pub fn halo(&self) -> f64 {
        self.halo
    }

    /// The input's encoding (the output's).
    pub fn encoding(&self) -> Encoding {
        self.stream.encoding()
    }

    /// Bytes the density grid and a few batches of records hold.
    fn held_bytes(&self) -> u64 {
        (self.density.counts.len() as u64) * 48
            + 3 * (self.stream.batch_records() as u64).min(self.points())
                * self.stream.record_length() as u64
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
                    "the densest tile of side {side} holds about {largest} points with its halo, more than the budget can smooth ({members_allowed}); smaller tiles would be mostly halo: raise --memory"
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

    /// The tiles of `grid` that may own points, in key order.
    pub fn tiles(&self, grid: &TileGrid) -> Vec<[i64; 2]> {
        (self.density.own_tiles(grid.side(), self.origin()))
            .into_iter()
            .collect()
    }

    /// Buckets every tile of `grid` that owns points into `dir`
    /// (`bucket_X_Y.bin`, what [`smooth_bucket`] reads): one pass over the
    /// input per group of at most [`OPEN_BUCKETS`] tiles. `each_group` gets
    /// a group's buckets (a tile holding only halo points has none) and the
    /// file's valid points before the next group's pass, so a caller can
    /// smooth and delete them first. Returns the number of passes.
    pub fn bucket_groups(
        &self,
        grid: &TileGrid,
        dir: &Path,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
        mut each_group: impl FnMut(Vec<Bucket>, u64) -> Result<()>,
    ) -> Result<usize> {
        let tiles = self.tiles(grid);
        for group in tiles.chunks(OPEN_BUCKETS) {
            let paths: Vec<PathBuf> = (group.iter())
                .map(|k| dir.join(format!("bucket_{}_{}.bin", k[0], k[1])))
                .collect();
            let counts = self.fill_group(grid, group, &paths, progress)?;
            let mut buckets = Vec::new();
            for (k, path) in paths.into_iter().enumerate() {
                if counts.own[k] == 0 {
                    std::fs::remove_file(&path).map_err(Error::io(&path))?;
                    continue;
                }
                buckets.push(Bucket {
                    key: group[k],
                    path,
                    members: counts.members[k],
                    own: counts.own[k],
                });
            }
            each_group(buckets, counts.valid)?;
        }
        Ok(tiles.len().div_ceil(OPEN_BUCKETS))
    }

    /// Copies every valid point into the bucket of each of the tiles
    /// `keys` that holds it (own or halo), bucket k at `paths[k]`, in one
    /// pass over the input.
    fn fill_group(
        &self,
        grid: &TileGrid,
        keys: &[[i64; 2]],
        paths: &[PathBuf],
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<GroupCounts> {
        let stream = &self.stream;
        let mut writers: HashMap<[i64; 2], (usize, BufWriter<File>)> = HashMap::new();
        for (k, (key, path)) in keys.iter().zip(paths).enumerate() {
            let file = File::create(path).map_err(Error::io(path))?;
            writers.insert(*key, (k, BufWriter::with_capacity(BUCKET_BUFFER, file)));
        }
        let mut counts = GroupCounts {
            members: vec![0; keys.len()],
            own: vec![0; keys.len()],
            valid: 0,
        };
        let length = stream.record_length();
        let mut failed = None;
        stream.for_each_batch(&mut |first, records| {
            for (i, record) in records.chunks_exact(length).enumerate() {
                let p = stream.position(record);
                if !is_valid_position(&p) {
                    continue;
                }
                counts.valid += 1;
                let index = first + i as u64;
                let color = stream.color(record, index)?;
                grid.holders(&p, |key, own| {
                    let Some((k, writer)) = writers.get_mut(&key) else {
                        return;
                    };
                    let mut entry = [0u8; BUCKET_RECORD];
                    let tagged = index | if own { OWN_BIT } else { 0 };
                    entry[..8].copy_from_slice(&tagged.to_le_bytes());
                    for (axis, v) in p.iter().enumerate() {
                        entry[8 + 4 * axis..12 + 4 * axis].copy_from_slice(&v.to_le_bytes());
                    }
                    entry[20..].copy_from_slice(&color);
                    counts.members[*k] += 1;
                    counts.own[*k] += own as u64;
                    if let Err(e) = writer.write_all(&entry) {
                        failed.get_or_insert_with(|| Error::io(&paths[*k])(e));
                    }
                });
            }
            progress(
                Pass::Bucketing,
                first + (records.len() / length) as u64,
                self.points(),
            );
            failed.take().map_or(Ok(()), Err)
        })?;
        for (_, (k, writer)) in writers {
            (writer.into_inner()).map_err(|e| Error::io(&paths[k])(e.into_error()))?;
        }
        Ok(counts)
    }

    /// Writes the output to `out` (opened for reading too: a COPC's
    /// hierarchy is fixed from what was written), reading the input again
    /// and the new colors from `results`: the whole run's bytes.
    pub fn write(
        &self,
        out: &mut File,
        results: &Results,
        progress: &(dyn Fn(Pass, u64, u64) + Sync),
    ) -> Result<()> {
        let (stream, n) = (&self.stream, self.points());
        let mut colors = results.reader()?;
        let length = stream.record_length();
        let mut patch = Vec::new();
        stream.write(out, &mut |first, records| {
            let count = records.len() / length;
            patch.resize(4 * count, 0);
            let patch = &mut patch[..];
            (colors.read_exact(patch)).map_err(Error::io(&results.path))?;
            for (record, c) in records.chunks_exact_mut(length).zip(patch.chunks_exact(4)) {
                if c[3] == 1 {
                    stream.set_color(record, [c[0], c[1], c[2]]);
                }
            }
            progress(Pass::Writing, first + count as u64, n);
            Ok(())
        })
    }
}

/// What one bucketing pass wrote, per tile of the group, and the valid
/// points of the whole file.
struct GroupCounts {
    members: Vec<u64>,
    own: Vec<u64>,
    valid: u64,
}

/// A tile's bucket on disk.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bucket {
    /// The tile, (⌊x/T⌋, ⌊y/T⌋).
    pub key: [i64; 2],
    /// Where the bucket is.
    pub path: PathBuf,
    /// Points (own and halo) in it.
    pub members: u64,
    /// Own points in it.
    pub own: u64,
}

/// Points (own and halo) in the bucket at `path`.
pub fn bucket_members(path: &Path) -> Result<u64> {
    let len = std::fs::metadata(path).map_err(Error::io(path))?.len();
    Ok(len / BUCKET_RECORD as u64)
}

/// A tile's own points after its run: their indices (ascending), new
/// colors and what the method did, and the tile's work.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TileColors {
    /// The own points' indices in the file, ascending.
    pub indices: Vec<u64>,
    /// Their new colors.
    pub colors: Vec<[u8; 3]>,
    /// Smoothed or not.
    pub smoothed: Vec<bool>,
    /// The radius each was smoothed with.
    pub radius: Vec<f64>,
    /// Each one's entropy (NaN where the method computes none).
    pub entropy: Vec<f64>,
    /// The tile's work, its halo included.
    pub stats: SmoothStats,
}

/// Smooths the tile whose bucket is at `path` (SPEC §10): its own points'
/// results are the whole run's. `order` is batch's walk over the file's
/// points ([`BatchOrder::for_points`]).
pub fn smooth_bucket(
    path: &Path,
    options: &SmoothOptions,
    order: Option<&BatchOrder>,
) -> Result<TileColors> {
    let tile = read_bucket(path, bucket_members(path)?)?;
    let ranks = order.map(|o| tile.indices.iter().map(|&i| o.rank(i as usize)).collect());
    let part = smooth_members(tile.positions, tile.colors, &tile.own, ranks, options)?;
    Ok(TileColors::of_own(part, &tile.own, |k| tile.indices[k]))
}

impl TileColors {
    /// The own members' part of a tile's run: member k is own when
    /// `own[k]`, and point `index(k)` of the file.
    pub fn of_own(part: SmoothOutput, own: &[bool], index: impl Fn(usize) -> u64) -> Self {
        let own: Vec<usize> = (0..own.len()).filter(|&k| own[k]).collect();
        TileColors {
            indices: own.iter().map(|&k| index(k)).collect(),
            colors: own.iter().map(|&k| part.colors[k]).collect(),
            smoothed: own.iter().map(|&k| part.smoothed[k]).collect(),
            radius: own.iter().map(|&k| part.radius[k]).collect(),
            entropy: own.iter().map(|&k| part.entropy[k]).collect(),
            stats: part.stats,
        }
    }
}

/// Smooths the cloud file `input` (LAS, LAZ, COPC, binary PLY or binary
/// PCD) into `output` (opened for
/// reading too: a COPC's hierarchy is fixed from what was written) within
/// `budget`: the bytes the whole run (`smooth` and `CloudFile::to_bytes`)
/// gives, for batch those of the run in tiles of the same side (SPEC §10).
/// `progress` is told each pass's points done out of its total.
pub fn smooth_within_budget(
    input: &Path,
    output: &mut File,
    options: &SmoothOptions,
    budget: &MemoryBudget,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<BudgetReport> {
    let tiled = TiledInput::open(input, options, budget.tile_size, progress)?;
    let n = tiled.points();
    let points = usize::try_from(n).map_err(|_| over_budget(format!("{n} points")))?;
    let order = BatchOrder::for_points(points, options);
    // Held for the whole run: the batch walk's ranks, the density grid,
    // the open buckets' buffers and a few batches of records.
    let fixed = order.as_ref().map_or(0, |_| 4 * n)
        + tiled.held_bytes()
        + OPEN_BUCKETS as u64 * BUCKET_BUFFER as u64
        + (16 << 20);
    let members_allowed = budget.bytes.saturating_sub(fixed) / BYTES_PER_TILE_POINT;
    if members_allowed == 0 {
        return Err(over_budget(format!(
            "{} bytes cannot hold the run's fixed parts ({fixed} bytes{})",
            budget.bytes,
            if order.is_some() {
                ", batch's walk order among them"
            } else {
                ""
            }
        )));
    }
    let grid = match budget.tile_size {
        Some(side) => TileGrid::new(side, tiled.halo())?,
        None => tiled.grid_within(members_allowed)?,
    };
    let mut results = Results::create(&budget.temp_dir.join("colors.bin"), n)?;
    let mut report = BudgetReport {
        stats: SmoothStats {
            points,
            ..SmoothStats::default()
        },
        tile_size: grid.side(),
        tiles: 0,
        groups: 0,
        largest_tile: 0,
        planned_bytes: fixed + tiled.largest_tile(&grid) * BYTES_PER_TILE_POINT,
        temp_bytes: 4 * n,
        mean_radius: None,
        mean_entropy: None,
        encoding: tiled.encoding(),
    };
    let (mut radius_sum, mut entropy_sum, mut entropies) = (0.0, 0.0, 0usize);
    let mut seeds = 0;
    let mut own_done = 0u64;
    report.groups = tiled.bucket_groups(&grid, &budget.temp_dir, progress, |buckets, valid| {
        report.stats.valid = valid as usize;
        let held: u64 = buckets.iter().map(|b| b.members).sum();
        report.temp_bytes = report.temp_bytes.max(4 * n + held * BUCKET_RECORD as u64);
        for bucket in buckets {
            let path = &bucket.path;
            if bucket.members > members_allowed {
                return Err(over_budget(format!(
                    "tile {:?} of side {} holds {} points with its halo, more than the {} bytes left after the fixed parts can smooth ({members_allowed} points); raise --memory or give a smaller --tile-size",
                    bucket.key,
                    grid.side(),
                    bucket.members,
                    budget.bytes.saturating_sub(fixed)
                )));
            }
            let tile = smooth_bucket(path, options, order.as_ref())?;
            std::fs::remove_file(path).map_err(Error::io(path))?;
            report.tiles += 1;
            report.largest_tile = report.largest_tile.max(bucket.members);
            results.write(&tile)?;
            for k in 0..tile.indices.len() {
                if tile.smoothed[k] {
                    report.stats.smoothed += 1;
                    radius_sum += tile.radius[k];
                }
                if tile.entropy[k].is_finite() {
                    entropy_sum += tile.entropy[k];
                    entropies += 1;
                }
            }
            own_done += tile.indices.len() as u64;
            add_tile_work(&mut report.stats, &mut seeds, &tile.stats);
            progress(Pass::Smoothing, own_done, valid);
        }
        Ok(())
    })?;
    let mean = |sum: f64, n: usize| (n > 0).then(|| sum / n as f64);
    report.mean_radius = mean(radius_sum, report.stats.smoothed);
    report.mean_entropy = mean(entropy_sum, entropies);
    report.stats.seeds = order.map(|_| seeds);
    tiled.write(output, &results, progress)?;
    results.remove()?;
    Ok(report)
}

/// Each bucket's write buffer.
const BUCKET_BUFFER: usize = 64 << 10;

/// A tile read back from its bucket.
struct BucketTile {
    indices: Vec<u64>,
    positions: Vec<[f32; 3]>,
    colors: Vec<[u8; 3]>,
    own: Vec<bool>,
}

fn read_bucket(path: &Path, members: u64) -> Result<BucketTile> {
    let members = members as usize;
    let mut tile = BucketTile {
        indices: Vec::new(),
        positions: Vec::new(),
        colors: Vec::new(),
        own: Vec::new(),
    };
    crate::io::reserve(&mut tile.indices, members)?;
    crate::io::reserve(&mut tile.positions, members)?;
    crate::io::reserve(&mut tile.colors, members)?;
    crate::io::reserve(&mut tile.own, members)?;
    let file = File::open(path).map_err(Error::io(path))?;
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut entry = [0u8; BUCKET_RECORD];
    for _ in 0..members {
        reader.read_exact(&mut entry).map_err(Error::io(path))?;
        let tagged = u64::from_le_bytes(crate::io::array(&entry));
        tile.indices.push(tagged & !OWN_BIT);
        tile.own.push(tagged & OWN_BIT != 0);
        tile.positions
            .push([0, 1, 2].map(|k| f32::from_le_bytes(crate::io::array(&entry[8 + 4 * k..]))));
        tile.colors.push([entry[20], entry[21], entry[22]]);
    }
    Ok(tile)
}

/// The new colors of a tiled run on disk: four bytes a point (r, g, b,
/// smoothed) at the point's place; zero (not smoothed) until a tile writes.
pub struct Results {
    path: PathBuf,
    file: File,
}

impl Results {
    /// An empty results file at `path` for `points` points.
    pub fn create(path: &Path, points: u64) -> Result<Self> {
        let file = (File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true))
        .open(path)
        .map_err(Error::io(path))?;
        file.set_len(4 * points).map_err(Error::io(path))?;
        Ok(Results {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Writes a tile's own points' colors.
    pub fn write(&mut self, tile: &TileColors) -> Result<()> {
        self.write_entries((0..tile.indices.len()).map(|k| {
            let c = tile.colors[k];
            (tile.indices[k], [c[0], c[1], c[2], tile.smoothed[k] as u8])
        }))
    }

    /// Writes entries given in ascending point order, a run of consecutive
    /// points at a time.
    fn write_entries(&mut self, entries: impl Iterator<Item = (u64, [u8; 4])>) -> Result<()> {
        let io = Error::io(&self.path);
        let mut run: Vec<u8> = Vec::new();
        let mut run_start = 0u64;
        let flush = |file: &mut File, start: u64, run: &mut Vec<u8>| -> Result<()> {
            if !run.is_empty() {
                file.seek(SeekFrom::Start(4 * start))
                    .and_then(|_| file.write_all(run))
                    .map_err(&io)?;
                run.clear();
            }
            Ok(())
        };
        for (index, entry) in entries {
            if index != run_start + (run.len() / 4) as u64 {
                flush(&mut self.file, run_start, &mut run)?;
                run_start = index;
            }
            run.extend_from_slice(&entry);
        }
        flush(&mut self.file, run_start, &mut run)
    }

    fn reader(&self) -> Result<BufReader<File>> {
        let file = File::open(&self.path).map_err(Error::io(&self.path))?;
        Ok(BufReader::with_capacity(1 << 20, file))
    }

    /// Deletes the file.
    pub fn remove(self) -> Result<()> {
        std::fs::remove_file(&self.path).map_err(Error::io(&self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::tiles::plan_tiles;

    /// What the budget rests on: for every tile, the density grid's bound
    /// is at least the points (own and halo) the plan gives it, whether the
    /// grid stayed fine or coarsened, and however the cells and tiles align.
    #[test]
    fn the_density_bound_holds_every_tile_s_points() {
        let mut rng = SplitMix64::new(7);
        for case in 0..24 {
            let origin_hint = [512_345.6 + case as f64, 4_100_000.2, 10.0];
            let clusters: Vec<[f64; 2]> = (0..4)
                .map(|_| [rng.next_f64() * 40.0, rng.next_f64() * 40.0])
                .collect();
            let points: Vec<[f64; 3]> = (0..3000)
                .map(|i| {
                    let c = clusters[i % 4];
                    let spread = 1.0 + 9.0 * rng.next_f64();
                    [0, 1, 2].map(|k| match k {
                        2 => origin_hint[2] + rng.next_f64(),
                        _ => origin_hint[k] + c[k] + spread * (rng.next_f64() - 0.5),
                    })
                })
                .collect();
            let (halo, side) = (0.3 + rng.next_f64(), 2.0 + 20.0 * rng.next_f64());
            let most_cells = if case % 2 == 0 { 64 } else { 1 << 20 };
            let mut density = Density::with_most_cells(0.5, most_cells);
            let mut origin = crate::io::LocalOrigin::default();
            for &p in &points {
                density.add(p);
                origin.add(p);
            }
            let origin = origin.origin();
            assert_eq!(density.counts.values().sum::<u64>(), 3000);
            assert!(most_cells > 64 || density.counts.len() <= 64, "coarsened");
            let positions: Vec<[f32; 3]> = (points.iter())
                .map(|p| [0, 1, 2].map(|k| (p[k] - origin[k]) as f32))
                .collect();
            let grid = TileGrid::new(side, halo).unwrap();
            let bound = density.tiles(&grid, origin);
            let owners = density.own_tiles(side, origin);
            for tile in plan_tiles(&positions, side, halo).unwrap() {
                let held = tile.members.len() as u64;
                assert!(
                    bound.get(&tile.key).copied().unwrap_or(0) >= held,
                    "case {case}: tile {:?} holds {held}, bound {:?}",
                    tile.key,
                    bound.get(&tile.key)
                );
                assert!(owners.contains(&tile.key), "case {case}: {:?}", tile.key);
            }
        }
    }
}
