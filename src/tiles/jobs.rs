//! SPEC §10's tiles as independent jobs, for any engine that can run a
//! command per job (Dask through `scripts/dask_smooth.py`, Slurm arrays, a
//! shell loop): a plan, a job's run and the merge, which the CLI's
//! `tiles plan | run | merge` and the other front-ends call.
//!
//! The plan is JSON: the input, the options, the tile side and halo, and
//! every job with its tile key, bounds and point counts. An input that
//! streams (LAS, LAZ, COPC, binary PLY, binary PCD) is streamed once into a
//! bucket per job (its own and halo points), so a job reads only its
//! bucket and the merge streams the input: no step holds the cloud. Jobs
//! of an ascii or binary_compressed input read the input whole. A job's
//! result (`tile-K.bin`) is `CSTILE3`, its plan's seal, its job index and
//! the count, then per own point its index as u64, r g b and a smoothed
//! flag. The merge writes the bytes the single run (`smooth`, with
//! `--tile-size` for batch) writes.
//!
//! Every step checks what it reads against what made it, since a job
//! folder reused across runs is the common case on a cluster: the plan is
//! sealed (a SHA-256 of everything in it but its paths, so it can move to
//! a cluster but not change), its input fingerprinted (size, time and the
//! first 64 KiB, for every kind of input), each job file bound to its
//! plan's seal and its job, each bucket to its planned point count.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::bucket::{TileColors, bucket_members, smooth_bucket};
use super::budget::{Pass, TiledInput};
use super::grid::{Tile, TileGrid, plan_tiles, tile_halo};
use super::in_memory::{BatchOrder, smooth_tile};
use super::results::Results;
use super::storage::{Folder, Scratch};
use crate::color_space::WideLevels;
use crate::error::{Error, Result};
use crate::io::stream::Decoding;
use crate::io::{CloudFile, Encoding, FileDecisions, Input, Sink};
use crate::options::SmoothOptions;

/// The `format` of a plan this build reads and writes.
pub const PLAN_FORMAT: &str = "colorsmooth tile plan 2";
const TILE_MAGIC: &[u8; 8] = b"CSTILE3\0";
/// A job file's header: the magic, the plan's seal (hex), the job, the count.
const TILE_HEADER: usize = 8 + 64 + 8 + 8;
/// How much of the input its fingerprint digests.
const FINGERPRINTED_BYTES: u64 = 64 << 10;
/// A job file's record: the index (u64), r, g, b and the smoothed flag.
const TILE_RECORD: usize = 12;

/// A plan: what every job and the merge need, as JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// [`PLAN_FORMAT`].
    pub format: String,
    /// The input, an absolute path.
    pub input: PathBuf,
    /// The input's points.
    pub points: u64,
    /// The local origin the tiles are aligned at (SPEC §9).
    pub origin: [f64; 3],
    /// The smoothing options by key ([`crate::SMOOTH_OPTIONS`]).
    pub options: serde_json::Map<String, serde_json::Value>,
    /// The tile side, in the file's unit.
    pub tile_size: f64,
    /// The tiles' halo.
    pub halo: f64,
    /// What the jobs' bounds are relative to.
    pub bounds_are: String,
    /// The buckets' folder, for an input that streams.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub buckets: Option<PathBuf>,
    /// The input's color convention (a bucketed plan's merge keeps it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color_levels: Option<String>,
    /// The input's fingerprint, which the jobs that read it and the merge
    /// check.
    pub input_file: Fingerprint,
    /// The jobs, a tile each, in key order.
    pub jobs: Vec<Job>,
    /// The plan's seal: SHA-256 (hex) of the plan without its paths
    /// ([`Plan::content_digest`]).
    pub digest: String,
    /// Where the plan was read from, for messages.
    #[serde(skip)]
    pub at: String,
}

/// One job: a tile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// Its place in the plan.
    pub job: usize,
    /// The tile, (⌊x/T⌋, ⌊y/T⌋).
    pub key: [i64; 2],
    /// x0, y0, x1, y1 of its square, relative to the origin.
    pub bounds: [f64; 4],
    /// Points it owns.
    pub own: u64,
    /// Points it holds, its halo's included.
    pub members: u64,
    /// Its bucket, for an input that streams.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bucket: Option<PathBuf>,
}

/// A file's size, modification time and a digest of its first bytes (its
/// header and more): what tells a changed input without a pass over its
/// points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fingerprint {
    /// Bytes.
    pub bytes: u64,
    /// Nanoseconds since the epoch, as text.
    pub modified_ns: Option<String>,
    /// SHA-256 (hex) of the first 64 KiB (the whole file when smaller).
    pub head_sha256: String,
}

impl Fingerprint {
    /// The fingerprint of the file at `path`.
    pub fn of(path: &Path) -> Result<Self> {
        let meta = std::fs::metadata(path).map_err(Error::io(path))?;
        let modified = (meta.modified().ok())
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map(|d| d.as_nanos().to_string());
        let mut head = Vec::new();
        let file = std::fs::File::open(path).map_err(Error::io(path))?;
        std::io::Read::read_to_end(
            &mut std::io::Read::take(file, FINGERPRINTED_BYTES),
            &mut head,
        )
        .map_err(Error::io(path))?;
        Ok(Fingerprint {
            bytes: meta.len(),
            modified_ns: modified,
            head_sha256: sha256_hex(&head),
        })
    }
}

/// SHA-256 (hex) of `plan` as JSON without its fields `left_out` and,
/// in each entry of its list `in_list.0`, without the field `in_list.1`:
/// a plan's seal, leaving out what may move (its paths) and the seal.
pub(crate) fn sealed_digest(
    plan: &impl Serialize,
    left_out: &[&str],
    in_list: (&str, &str),
) -> String {
    let mut value = serde_json::to_value(plan).unwrap_or_default();
    if let Some(fields) = value.as_object_mut() {
        for field in left_out {
            fields.remove(*field);
        }
        let (list, field) = in_list;
        for entry in (fields.get_mut(list).and_then(|l| l.as_array_mut()))
            .into_iter()
            .flatten()
        {
            entry.as_object_mut().map(|e| e.remove(field));
        }
    }
    sha256_hex(value.to_string().as_bytes())
}

/// SHA-256 of `bytes`, as lower-case hex.
fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Plan {
    /// A plan wrong in what `message` says.
    fn wrong(&self, message: impl Into<String>) -> Error {
        Error::Io {
            path: self.at.clone(),
            message: message.into(),
        }
    }

    /// Reads the plan at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(Error::io(path))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses a plan read from `at` (for messages), [checked](Self::check).
    pub fn parse(text: &str, at: &str) -> Result<Self> {
        let wrong = |message: String| Error::Io {
            path: at.to_string(),
            message,
        };
        let format: serde_json::Value =
            serde_json::from_str(text).map_err(|e| wrong(format!("not a plan: {e}")))?;
        if format["format"] != PLAN_FORMAT {
            return Err(wrong(format!(
                "not a plan: `format` is not {PLAN_FORMAT:?}"
            )));
        }
        let mut plan: Plan =
            serde_json::from_value(format).map_err(|e| wrong(format!("not a plan: {e}")))?;
        plan.at = at.to_string();
        plan.check()?;
        Ok(plan)
    }

    /// SHA-256 (hex) of the plan without its paths (the input, the
    /// buckets' folder and each bucket) and its seal: what may not change
    /// between planning and the last job's merge.
    pub fn content_digest(&self) -> String {
        sealed_digest(self, &["input", "buckets", "digest"], ("jobs", "bucket"))
    }

    /// Checks every field of the plan: its seal first (a plan whose
    /// options, tiles or fingerprint were edited is refused), then each
    /// value it holds; gives the options.
    pub fn check(&self) -> Result<SmoothOptions> {
        if self.digest != self.content_digest() {
            return Err(self.wrong(
                "edited since it was planned: its options, tiles or input's fingerprint are not what was planned (only its paths may change); plan it again",
            ));
        }
        let options = self.smooth_options()?;
        let halo = tile_halo(&options);
        if self.halo != halo {
            return Err(self.wrong(format!(
                "its halo is {}, its options need {halo}",
                self.halo
            )));
        }
        let grid = TileGrid::new(self.tile_size, halo).map_err(|e| self.wrong(e.to_string()))?;
        if !self.origin.iter().all(|v| v.is_finite()) {
            return Err(self.wrong(format!("its origin {:?} is not finite", self.origin)));
        }
        let bucketed = self.is_bucketed();
        for (k, job) in self.jobs.iter().enumerate() {
            let planned = job_of(k, job.key, grid.side(), job.own, job.members);
            if job.job != k || job.bounds != planned.bounds || job.own > job.members {
                return Err(self.wrong(format!(
                    "job {k} is not the tile its key {:?} makes",
                    job.key
                )));
            }
            if job.bucket.is_some() != bucketed {
                return Err(self.wrong(format!("job {k}'s bucket does not match the plan's")));
            }
        }
        let owned = self
            .jobs
            .iter()
            .try_fold(0u64, |sum, j| sum.checked_add(j.own));
        if owned.is_none_or(|owned| owned > self.points) {
            return Err(self.wrong(format!("its jobs own more than its {} points", self.points)));
        }
        if bucketed {
            self.color_levels()?;
        }
        Ok(options)
    }

    /// The input's color convention a bucketed plan recorded.
    fn color_levels(&self) -> Result<WideLevels> {
        (self.color_levels.as_deref())
            .ok_or_else(|| self.wrong("no `color_levels`"))?
            .parse()
            .map_err(|e: Error| self.wrong(e.to_string()))
    }

    /// Refuses an input that is not the one planned.
    fn check_input(&self) -> Result<()> {
        if Fingerprint::of(&self.input)? != self.input_file {
            return Err(self.wrong(format!(
                "{} changed since it was planned (its size, time or first bytes differ): plan it again",
                self.input.display()
            )));
        }
        Ok(())
    }

    /// The plan as JSON text.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// True when the jobs read buckets (the input streams).
    pub fn is_bucketed(&self) -> bool {
        self.buckets.is_some()
    }

    /// Moves the plan's buckets (paths only, which the seal leaves out) to
    /// the folder `buckets`, each under its own name.
    pub fn move_buckets(&mut self, buckets: &Path) {
        if self.buckets.is_none() {
            return;
        }
        self.buckets = Some(buckets.to_path_buf());
        for job in &mut self.jobs {
            if let Some(name) = job.bucket.as_ref().and_then(|b| b.file_name()) {
                job.bucket = Some(buckets.join(name));
            }
        }
    }

    /// The options, checked.
    pub fn smooth_options(&self) -> Result<SmoothOptions> {
        SmoothOptions::from_json(&self.options)
    }

    /// The plan of `jobs` over `input` (fingerprinted now), unsealed.
    fn new(
        input: &Path,
        points: u64,
        origin: [f64; 3],
        options: &SmoothOptions,
        side: f64,
        jobs: Vec<Job>,
    ) -> Result<Self> {
        Ok(Plan {
            format: PLAN_FORMAT.into(),
            input: input.to_path_buf(),
            points,
            origin,
            options: options.to_json(),
            tile_size: side,
            halo: tile_halo(options),
            bounds_are: "relative to origin, in the file's unit; z unbounded".into(),
            buckets: None,
            color_levels: None,
            input_file: Fingerprint::of(input)?,
            jobs,
            digest: String::new(),
            at: String::new(),
        })
    }

    /// The plan with its seal.
    fn sealed(mut self) -> Self {
        self.digest = self.content_digest();
        self
    }
}

/// The job of tile `key` of side `side`.
fn job_of(job: usize, key: [i64; 2], side: f64, own: u64, members: u64) -> Job {
    let (x0, y0) = (key[0] as f64 * side, key[1] as f64 * side);
    Job {
        job,
        key,
        bounds: [x0, y0, x0 + side, y0 + side],
        own,
        members,
        bucket: None,
    }
}

/// How a plan's tiles are sized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JobSize {
    /// Tiles of this side, in the file's unit.
    Side(f64),
    /// The largest side whose tiles a job smooths within this many bytes
    /// (as a run within a memory budget chooses it).
    Memory(u64),
}

/// Plans the jobs of tiles over the file `input` (an absolute path) for
/// `options`, sized by `size`. An input that streams is streamed once into
/// a bucket per job in the folder `buckets` (which the caller makes, and
/// removes on failure: only it knows when a signal stops the run); another
/// input is read whole and its jobs read it whole too (its tiles need a
/// side).
pub fn plan_jobs(
    input: &Path,
    options: &SmoothOptions,
    size: JobSize,
    buckets: &Path,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<Plan> {
    options.validate()?;
    let side = match size {
        JobSize::Side(side) => Some(side),
        JobSize::Memory(_) => None,
    };
    let tiled = match TiledInput::open(
        Input::open(input)?,
        options,
        side,
        Decoding::EachPass,
        0,
        progress,
    ) {
        Ok(tiled) => tiled,
        Err(Error::NotStreamable { container, .. }) => {
            let side = side.ok_or_else(|| Error::OverBudget {
                message: format!(
                    "the input is {container}, which every job reads whole, so its tiles need a side: give a tile size"
                ),
            })?;
            return plan_in_memory(input, options, side);
        }
        Err(e) => return Err(e),
    };
    let grid = match size {
        JobSize::Side(side) => TileGrid::new(side, tiled.halo())?,
        JobSize::Memory(bytes) => {
            let batch = options.method == crate::options::Method::Batch;
            tiled.grid_within(tiled.members_within(bytes, batch, 0)?)?
        }
    };
    let side = grid.side();
    let folder = Folder(std::path::absolute(buckets).map_err(Error::io(buckets))?);
    let mut jobs = Vec::new();
    let bucketed = (0..tiled.groups(&grid)).try_for_each(|group| {
        let (buckets, _) = tiled.bucket_group(&grid, group, &folder, progress)?;
        for b in buckets {
            let mut job = job_of(jobs.len(), b.key, side, b.own, b.members);
            job.bucket = Some(folder.path(&b.name));
            jobs.push(job);
        }
        Ok(())
    });
    if let Err(e) = bucketed {
        tiled.remove_buckets(&grid, &folder);
        return Err(e);
    }
    let mut plan = Plan::new(input, tiled.points(), tiled.origin(), options, side, jobs)?;
    plan.buckets = Some(folder.0.clone());
    plan.color_levels = Some(tiled.decisions().color_levels.name().into());
    Ok(plan.sealed())
}

fn plan_in_memory(input: &Path, options: &SmoothOptions, side: f64) -> Result<Plan> {
    let file = CloudFile::read(input)?;
    let tiles = plan_tiles(&file.cloud().positions, side, tile_halo(options))?;
    let jobs = (tiles.iter().enumerate())
        .map(|(k, t)| {
            let own = t.own.iter().filter(|&&o| o).count() as u64;
            job_of(k, t.key, side, own, t.members.len() as u64)
        })
        .collect();
    let points = file.cloud().len() as u64;
    Ok(Plan::new(input, points, file.origin(), options, side, jobs)?.sealed())
}

/// The input and its tiles, planned again (the plan is a function of both)
/// and checked against the plan's jobs: a changed input is refused.
fn replan(plan: &Plan, options: &SmoothOptions) -> Result<(CloudFile, Vec<Tile>)> {
    plan.check_input()?;
    let file = CloudFile::read(&plan.input)?;
    let tiles = plan_tiles(&file.cloud().positions, plan.tile_size, tile_halo(options))?;
    let counts = |t: &Tile| {
        (
            t.key,
            t.own.iter().filter(|&&o| o).count() as u64,
            t.members.len() as u64,
        )
    };
    if tiles
        .iter()
        .map(counts)
        .ne(plan.jobs.iter().map(|j| (j.key, j.own, j.members)))
    {
        return Err(plan.wrong(format!(
            "{} no longer has the plan's tiles: plan it again",
            plan.input.display()
        )));
    }
    Ok((file, tiles))
}

/// Smooths job `job` of `plan`: its own points' new colors.
pub fn run_job(plan: &Plan, job: usize) -> Result<TileColors> {
    let options = plan.check()?;
    let Some(planned) = plan.jobs.get(job) else {
        return Err(plan.wrong(format!(
            "job {job} is not one of its {} jobs",
            plan.jobs.len()
        )));
    };
    if plan.is_bucketed() {
        let bucket = (planned.bucket.as_ref())
            .ok_or_else(|| plan.wrong(format!("job {job} has no bucket")))?;
        let order = BatchOrder::for_points(plan.points, &options)?;
        let folder = Folder(bucket.parent().unwrap_or(Path::new(".")).to_path_buf());
        let name = bucket.file_name().unwrap_or_default().to_string_lossy();
        let members = bucket_members(&folder, &name)?;
        if members != planned.members {
            return Err(plan.wrong(format!(
                "job {job}'s bucket {} holds {members} points, the plan {}: another plan's buckets? plan it again",
                bucket.display(),
                planned.members
            )));
        }
        smooth_bucket(&folder, &name, &options, order.as_ref())
    } else {
        let (file, tiles) = replan(plan, &options)?;
        let tile = &tiles[job];
        let order = BatchOrder::of(file.cloud(), &options);
        let out = smooth_tile(file.cloud(), &options, tile, order.as_ref())?;
        Ok(TileColors::of_own(out, &tile.own, |k| {
            tile.members[k] as u64
        }))
    }
}

/// The name of job `job`'s result file in the jobs' folder.
pub fn job_file_name(job: usize) -> String {
    format!("tile-{job}.bin")
}

/// Job `job` of `plan`'s result as its file holds it (`CSTILE3`).
pub fn job_file_bytes(plan: &Plan, job: usize, tile: &TileColors) -> Vec<u8> {
    tile_file_bytes(&plan.digest, job, tile)
}

/// Job `job`'s result of the plan sealed `digest`, as its file holds it:
/// the magic, the seal, the job, the count, then per own point its index
/// as u64, r g b and the smoothed flag.
pub(crate) fn tile_file_bytes(digest: &str, job: usize, tile: &TileColors) -> Vec<u8> {
    let mut bytes = TILE_MAGIC.to_vec();
    bytes.extend_from_slice(digest.as_bytes());
    bytes.extend_from_slice(&(job as u64).to_le_bytes());
    bytes.extend_from_slice(&(tile.indices.len() as u64).to_le_bytes());
    for k in 0..tile.indices.len() {
        bytes.extend_from_slice(&tile.indices[k].to_le_bytes());
        bytes.extend_from_slice(&tile.colors[k]);
        bytes.push(u8::from(tile.smoothed[k]));
    }
    bytes
}

/// Job `job` of `plan`'s own points' colors, read back from its file in
/// `dir`: a file of another plan (a reused folder) or of another job (a
/// copy) is refused.
fn read_job_file(plan: &Plan, dir: &Path, job: usize) -> Result<TileColors> {
    let path = dir.join(job_file_name(job));
    let sealed = Sealed {
        digest: &plan.digest,
        at: &plan.at,
    };
    read_tile_file(&path, sealed, job, plan.jobs[job].own, plan.points)
}

/// The plan a job file must have been written for.
#[derive(Clone, Copy)]
pub(crate) struct Sealed<'a> {
    /// Its seal.
    pub(crate) digest: &'a str,
    /// Where it was read from, for messages.
    pub(crate) at: &'a str,
}

/// Job `job`'s colors of `own` points (of `points`) from the file at
/// `path`, written for the plan `sealed`.
pub(crate) fn read_tile_file(
    path: &Path,
    sealed: Sealed,
    job: usize,
    own: u64,
    points: u64,
) -> Result<TileColors> {
    read_tile_range(path, sealed, job, own, points, 0..points)
}

/// [`read_tile_file`]'s points whose indices lie in `range` only: found
/// by bisection over the file's records (in index order) and read alone,
/// so that a file's write reads its own points of a tile shared with other
/// files, not the whole tile.
pub(crate) fn read_tile_range(
    path: &Path,
    sealed: Sealed,
    job: usize,
    own: u64,
    points: u64,
    range: std::ops::Range<u64>,
) -> Result<TileColors> {
    use std::io::{Read, Seek, SeekFrom};
    let wrong = |why: String| Error::Io {
        path: path.display().to_string(),
        message: format!("job {job}'s colors: {why}"),
    };
    let mut file = std::fs::File::open(path).map_err(|e| wrong(e.to_string()))?;
    let mut header = [0u8; TILE_HEADER];
    let length = file.metadata().map_err(|e| wrong(e.to_string()))?.len();
    if length < TILE_HEADER as u64
        || file.read_exact(&mut header).is_err()
        || &header[..8] != TILE_MAGIC
    {
        return Err(wrong("not a job file of this colorsmooth (CSTILE3)".into()));
    }
    if &header[8..72] != sealed.digest.as_bytes() {
        return Err(wrong(format!(
            "written for another plan than {} (a folder reused across runs?): run the job again",
            sealed.at
        )));
    }
    let written_for = u64::from_le_bytes(crate::io::bytes::array(&header[72..]));
    if written_for != job as u64 {
        return Err(wrong(format!(
            "it holds job {written_for}'s colors (a copied file?)"
        )));
    }
    if length != TILE_HEADER as u64 + TILE_RECORD as u64 * own {
        return Err(wrong(format!("not {own} points of a job file")));
    }
    let mut record = [0u8; TILE_RECORD];
    let mut index_at = |k: u64| -> Result<u64> {
        (file.seek(SeekFrom::Start(TILE_HEADER as u64 + k * TILE_RECORD as u64)))
            .and_then(|_| file.read_exact(&mut record[..8]))
            .map_err(|e| wrong(e.to_string()))?;
        Ok(u64::from_le_bytes(crate::io::bytes::array(&record)))
    };
    // The first record at or past the range's start.
    let (mut low, mut high) = (0u64, own);
    while low < high {
        let middle = low + (high - low) / 2;
        match index_at(middle)? < range.start {
            true => low = middle + 1,
            false => high = middle,
        }
    }
    (file.seek(SeekFrom::Start(
        TILE_HEADER as u64 + low * TILE_RECORD as u64,
    )))
    .map_err(|e| wrong(e.to_string()))?;
    let mut reader = std::io::BufReader::with_capacity(1 << 20, file);
    // A job file holds colors and flags; the radii and entropies stay empty.
    let mut tile = TileColors::default();
    for _ in low..own {
        reader
            .read_exact(&mut record)
            .map_err(|e| wrong(e.to_string()))?;
        let i = u64::from_le_bytes(crate::io::bytes::array(&record));
        if i >= range.end {
            break;
        }
        if i >= points || tile.indices.last().is_some_and(|&last| last >= i) {
            return Err(wrong(format!(
                "point {i} of {points}, out of order or of range"
            )));
        }
        tile.indices.push(i);
        tile.colors.push([record[8], record[9], record[10]]);
        tile.smoothed.push(record[11] != 0);
    }
    Ok(tile)
}

/// What a merge did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Merged {
    /// Points smoothed.
    pub smoothed: usize,
    /// The output's encoding.
    pub encoding: Encoding,
}

/// Writes `plan`'s output to `out` (opened for reading too: a COPC's
/// hierarchy is fixed from what was written) from every job's file in
/// `dir`, in `format` (default: the input's): the single run's bytes. A
/// bucketed plan's merge streams the input, its colors gathered in
/// `scratch` first.
pub fn merge_jobs(
    plan: &Plan,
    dir: &Path,
    out: &mut dyn Sink,
    format: Option<Encoding>,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<Merged> {
    let options = plan.check()?;
    if plan.is_bucketed() {
        return merge_streamed(plan, &options, dir, out, format, scratch, progress);
    }
    let (mut file, _) = replan(plan, &options)?;
    let n = file.cloud().len();
    let (mut colors, mut smoothed) = (file.cloud().colors.clone(), vec![false; n]);
    for job in 0..plan.jobs.len() {
        let part = read_job_file(plan, dir, job)?;
        for (k, &i) in part.indices.iter().enumerate() {
            colors[i as usize] = part.colors[k];
            smoothed[i as usize] = part.smoothed[k];
        }
    }
    file.set_colors(&colors, &smoothed)?;
    let encoding = format.unwrap_or(file.encoding());
    let bytes = file.to_bytes(Some(encoding))?;
    std::io::Write::write_all(out, &bytes).map_err(|e| Error::Io {
        path: "the output".into(),
        message: e.to_string(),
    })?;
    Ok(Merged {
        smoothed: smoothed.iter().filter(|&&s| s).count(),
        encoding,
    })
}

/// The merge of a bucketed plan: the jobs' colors into a results file,
/// then the input streamed into the output with them.
fn merge_streamed(
    plan: &Plan,
    options: &SmoothOptions,
    dir: &Path,
    out: &mut dyn Sink,
    format: Option<Encoding>,
    scratch: &dyn Scratch,
    progress: &(dyn Fn(Pass, u64, u64) + Sync),
) -> Result<Merged> {
    plan.check_input()?;
    let decisions = FileDecisions {
        origin: plan.origin,
        color_levels: plan.color_levels()?,
    };
    let mut tiled = TiledInput::open_decided(Input::open(&plan.input)?, options, decisions)?;
    if tiled.points() != plan.points {
        return Err(plan.wrong(format!(
            "{} has {} points, the plan {}: plan it again",
            plan.input.display(),
            tiled.points(),
            plan.points
        )));
    }
    if format.is_some_and(|f| f != tiled.encoding()) {
        return Err(plan.wrong("a streamed plan's output is in the input's encoding"));
    }
    let results = Results::create(scratch, "colors.bin", plan.points)?;
    let mut smoothed = 0;
    let merged = (0..plan.jobs.len()).try_for_each(|job| {
        let part = read_job_file(plan, dir, job)?;
        smoothed += part.smoothed.iter().filter(|&&s| s).count();
        results.write(scratch, &part)
    });
    let written = merged.and_then(|()| {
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
