//! `colorsmooth tiles plan | run | merge`: SPEC §10's tiles as independent
//! jobs, for any engine that can run a command per job (Dask through
//! `scripts/dask_smooth.py`, Slurm arrays, Spark, a shell loop).
//!
//! `plan` writes the plan as JSON: the input, the options, the tile side and
//! halo, and every job with its tile key, bounds and point counts. For an
//! input that streams (LAS, LAZ, COPC, binary PLY, binary PCD) it also
//! streams the input once into a bucket per job (its own and halo points,
//! `PLAN.buckets/` unless `--buckets DIR`), so a job reads only its bucket
//! and the merge streams the input: no step holds the cloud. Jobs of an
//! ascii or binary_compressed input read the input whole. `run K` smooths
//! job K and writes its own points' new colors to `DIR/tile-K.bin`
//! (`CSTILE2`, the count, then per own point its index as u64, r g b and a
//! smoothed flag). `merge` writes the output from every job's file: the
//! bytes the single run (`smooth`, with `--tile-size` for batch) writes.

use std::path::{Path, PathBuf};

use colorsmooth::io::las::FileDecisions;
use colorsmooth::{
    BatchOrder, CloudFile, Error, Result, Results, SmoothOptions, Tile, TileColors, TileGrid,
    TiledInput, plan_tiles, smooth_bucket, smooth_tile, tile_halo,
};
use indicatif::ProgressBar;
use serde_json::{Value, json};

use crate::cli::{
    OptionArgs, parse_name, pass_progress, progress_bar, write_atomically, write_file_atomically,
};

#[derive(clap::Subcommand)]
pub(crate) enum TilesCommand {
    /// Plan the jobs: the tiles of side T over IN, as JSON.
    Plan(PlanArgs),
    /// Smooth job K of a plan; its points' new colors into DIR/tile-K.bin.
    Run(RunArgs),
    /// Write the output from every job's colors (the single run's bytes).
    Merge(MergeArgs),
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct PlanArgs {
    /// Input cloud: PLY, LAS/LAZ/COPC or PCD.
    input: PathBuf,
    /// The plan to write (JSON).
    plan: PathBuf,
    /// Side of the square tiles in x and y, in the file's unit.
    #[arg(long)]
    tile_size: f64,
    /// Where a streamable input's buckets go (LAS/LAZ/COPC, binary PLY or PCD; one per job, read by
    /// `run`) [default: PLAN.buckets beside the plan]; every machine must
    /// see it at the same path.
    #[arg(long)]
    buckets: Option<PathBuf>,
    #[command(flatten)]
    options: OptionArgs,
}

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// The plan (JSON).
    plan: PathBuf,
    /// The job, 0 ≤ K < the plan's job count.
    job: usize,
    /// Where the job writes tile-K.bin (shared by every job).
    dir: PathBuf,
}

#[derive(clap::Args)]
pub(crate) struct MergeArgs {
    /// The plan (JSON).
    plan: PathBuf,
    /// The jobs' folder.
    dir: PathBuf,
    /// Output cloud, in the input's format.
    output: PathBuf,
    /// Output encoding within the input's format [default: the input's].
    #[arg(long, value_parser = parse_name::<colorsmooth::Encoding>)]
    format: Option<colorsmooth::Encoding>,
}

const PLAN_FORMAT: &str = "colorsmooth tile plan 1";
const TILE_MAGIC: &[u8; 8] = b"CSTILE2\0";
/// A tile file's record: the index (u64), r, g, b and the smoothed flag.
const TILE_RECORD: usize = 12;

pub(crate) fn tiles(command: &TilesCommand) -> Result<()> {
    match command {
        TilesCommand::Plan(a) => plan(a),
        TilesCommand::Run(a) => run(a),
        TilesCommand::Merge(a) => merge(a),
    }
}

fn bad_plan(path: &Path, message: impl Into<String>) -> Error {
    Error::Io {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// The options as the plan stores them, and back.
fn options_json(o: &SmoothOptions) -> Value {
    json!({
        "filter": o.filter.name(), "method": o.method.name(), "radius": o.radius, "sigma_s": o.sigma_s,
        "sigma_c": o.sigma_c, "range": o.range.name(), "threshold": o.threshold, "seed": o.seed,
        "max_pairs": o.max_pairs,
    })
}

fn options_of(path: &Path, v: &Value) -> Result<SmoothOptions> {
    let missing = |key: &str| bad_plan(path, format!("the plan's options have no valid `{key}`"));
    let text = |key: &str| v[key].as_str().ok_or_else(|| missing(key));
    let number = |key: &str| v[key].as_f64().ok_or_else(|| missing(key));
    let integer = |key: &str| v[key].as_u64().ok_or_else(|| missing(key));
    let options = SmoothOptions {
        filter: text("filter")?.parse()?,
        method: text("method")?.parse()?,
        radius: number("radius")?,
        sigma_s: v["sigma_s"].as_f64(),
        sigma_c: number("sigma_c")?,
        range: text("range")?.parse()?,
        threshold: number("threshold")?,
        seed: integer("seed")?,
        max_pairs: integer("max_pairs")?,
    };
    options.validate()?;
    Ok(options)
}

/// A plan read back: the input, its options and side, the jobs' tiles.
struct Plan {
    input: PathBuf,
    points: u64,
    options: SmoothOptions,
    side: f64,
    jobs: Vec<Value>,
    /// A LAS input's jobs read buckets, and its merge streams the input.
    bucketed: bool,
    /// The plan as read.
    json: Value,
}

fn read_plan(path: &Path) -> Result<Plan> {
    let text = std::fs::read_to_string(path).map_err(|e| bad_plan(path, e.to_string()))?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| bad_plan(path, format!("not a plan: {e}")))?;
    if v["format"] != PLAN_FORMAT {
        return Err(bad_plan(
            path,
            format!("not a plan: `format` is not {PLAN_FORMAT:?}"),
        ));
    }
    Ok(Plan {
        input: PathBuf::from(
            v["input"]
                .as_str()
                .ok_or_else(|| bad_plan(path, "no `input`"))?,
        ),
        points: v["points"]
            .as_u64()
            .ok_or_else(|| bad_plan(path, "no `points`"))?,
        bucketed: v["buckets"].is_string(),
        options: options_of(path, &v["options"])?,
        side: v["tile_size"]
            .as_f64()
            .ok_or_else(|| bad_plan(path, "no `tile_size`"))?,
        jobs: v["jobs"]
            .as_array()
            .cloned()
            .ok_or_else(|| bad_plan(path, "no `jobs`"))?,
        json: v,
    })
}

/// The input and its tiles, planned again (the plan is a function of both)
/// and checked against the plan's jobs: a changed input is refused.
fn replan(path: &Path, plan: &Plan) -> Result<(CloudFile, Vec<Tile>)> {
    let file = CloudFile::read(&plan.input)?;
    let tiles = plan_tiles(&file.cloud().positions, plan.side, tile_halo(&plan.options))?;
    let keys: Vec<Value> = tiles.iter().map(|t| json!(t.key)).collect();
    let planned: Vec<&Value> = plan.jobs.iter().map(|j| &j["key"]).collect();
    if keys.iter().ne(planned.iter().copied()) {
        return Err(bad_plan(
            path,
            format!(
                "{} no longer has the plan's tiles: plan it again",
                plan.input.display()
            ),
        ));
    }
    Ok((file, tiles))
}

fn plan(a: &PlanArgs) -> Result<()> {
    let options = a.options.options();
    options.validate()?;
    let input = std::path::absolute(&a.input).map_err(|e| bad_plan(&a.input, e.to_string()))?;
    let bar = progress_bar(0, "scanning");
    let progress = pass_progress(&bar);
    match TiledInput::open(&input, &options, Some(a.tile_size), &progress) {
        Ok(tiled) => return plan_buckets(a, &options, &input, tiled, &bar),
        Err(Error::NotStreamable { .. }) => bar.finish_and_clear(),
        Err(e) => return Err(e),
    }
    let file = CloudFile::read(&input)?;
    let halo = tile_halo(&options);
    let tiles = plan_tiles(&file.cloud().positions, a.tile_size, halo)?;
    let side = a.tile_size;
    let jobs: Vec<Value> = (tiles.iter().enumerate())
        .map(|(k, t)| {
            let (x0, y0) = (t.key[0] as f64 * side, t.key[1] as f64 * side);
            json!({
                "job": k, "key": t.key, "bounds": [x0, y0, x0 + side, y0 + side],
                "own": t.own.iter().filter(|&&o| o).count(), "members": t.members.len(),
            })
        })
        .collect();
    let plan = json!({
        "format": PLAN_FORMAT,
        "input": input.display().to_string(),
        "points": file.cloud().len(),
        "origin": file.origin(),
        "options": options_json(&options),
        "tile_size": side,
        "halo": halo,
        "bounds_are": "relative to origin, in the file's unit; z unbounded",
        "jobs": jobs,
    });
    write_atomically(&a.plan, format!("{plan:#}\n").as_bytes())?;
    println!(
        "{}: {} jobs of side {side} (halo {halo}) -> {}",
        a.input.display(),
        tiles.len(),
        a.plan.display()
    );
    Ok(())
}

/// The input's size and modification time, which the merge checks: a
/// bucketed plan's merge trusts the plan's whole-file decisions.
fn fingerprint(path: &Path) -> Result<Value> {
    let meta = std::fs::metadata(path).map_err(|e| bad_plan(path, e.to_string()))?;
    let modified = (meta.modified().ok())
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map(|d| d.as_nanos().to_string());
    Ok(json!({ "bytes": meta.len(), "modified_ns": modified }))
}

/// A plan whose jobs read buckets: the input streamed once into a bucket
/// per tile that owns points.
fn plan_buckets(
    a: &PlanArgs,
    options: &SmoothOptions,
    input: &Path,
    tiled: TiledInput,
    bar: &ProgressBar,
) -> Result<()> {
    let progress = pass_progress(bar);
    let grid = TileGrid::new(a.tile_size, tiled.halo())?;
    let folder = match &a.buckets {
        Some(dir) => dir.clone(),
        None => a.plan.with_extension("buckets"),
    };
    std::fs::create_dir_all(&folder).map_err(|e| bad_plan(&folder, e.to_string()))?;
    let folder = std::path::absolute(&folder).map_err(|e| bad_plan(&folder, e.to_string()))?;
    let side = a.tile_size;
    let mut jobs = Vec::new();
    tiled.bucket_groups(&grid, &folder, &progress, |buckets, _| {
        for b in buckets {
            let (x0, y0) = (b.key[0] as f64 * side, b.key[1] as f64 * side);
            jobs.push(json!({
                "job": jobs.len(), "key": b.key, "bounds": [x0, y0, x0 + side, y0 + side],
                "own": b.own, "members": b.members, "bucket": b.path.display().to_string(),
            }));
        }
        Ok(())
    })?;
    let plan = json!({
        "format": PLAN_FORMAT,
        "input": input.display().to_string(),
        "points": tiled.points(),
        "origin": tiled.origin(),
        "options": options_json(options),
        "tile_size": side,
        "halo": tiled.halo(),
        "bounds_are": "relative to origin, in the file's unit; z unbounded",
        "buckets": folder.display().to_string(),
        "color_levels": tiled.decisions().color_levels.name(),
        "input_file": fingerprint(input)?,
        "jobs": jobs,
    });
    bar.finish_and_clear();
    write_atomically(&a.plan, format!("{plan:#}\n").as_bytes())?;
    println!(
        "{}: {} jobs of side {side} (halo {}), buckets in {} -> {}",
        a.input.display(),
        jobs.len(),
        tiled.halo(),
        folder.display(),
        a.plan.display()
    );
    Ok(())
}

fn tile_file(dir: &Path, job: usize) -> PathBuf {
    dir.join(format!("tile-{job}.bin"))
}

fn run(a: &RunArgs) -> Result<()> {
    let plan = read_plan(&a.plan)?;
    if a.job >= plan.jobs.len() {
        return Err(bad_plan(
            &a.plan,
            format!("job {} is not one of its {} jobs", a.job, plan.jobs.len()),
        ));
    }
    let job = &plan.jobs[a.job];
    let tile = if plan.bucketed {
        let bucket = (job["bucket"].as_str())
            .ok_or_else(|| bad_plan(&a.plan, format!("job {} has no bucket", a.job)))?;
        let points = usize::try_from(plan.points)
            .map_err(|_| bad_plan(&a.plan, "more points than this machine addresses"))?;
        let order = BatchOrder::for_points(points, &plan.options);
        smooth_bucket(Path::new(bucket), &plan.options, order.as_ref())?
    } else {
        let (file, tiles) = replan(&a.plan, &plan)?;
        let tile = &tiles[a.job];
        let order = BatchOrder::of(file.cloud(), &plan.options);
        let out = smooth_tile(file.cloud(), &plan.options, tile, order.as_ref())?;
        TileColors::of_own(out, &tile.own, |k| tile.members[k] as u64)
    };
    let mut bytes = TILE_MAGIC.to_vec();
    bytes.extend_from_slice(&(tile.indices.len() as u64).to_le_bytes());
    for k in 0..tile.indices.len() {
        bytes.extend_from_slice(&tile.indices[k].to_le_bytes());
        bytes.extend_from_slice(&tile.colors[k]);
        bytes.push(u8::from(tile.smoothed[k]));
    }
    std::fs::create_dir_all(&a.dir).map_err(|e| bad_plan(&a.dir, e.to_string()))?;
    write_atomically(&tile_file(&a.dir, a.job), &bytes)?;
    println!(
        "job {} of {}: tile {}, {} points ({} with the halo), {} smoothed",
        a.job,
        plan.jobs.len(),
        job["key"],
        tile.indices.len(),
        job["members"],
        tile.smoothed.iter().filter(|&&s| s).count()
    );
    Ok(())
}

/// Job `job`'s own points' colors, read back from its tile file.
fn read_tile_file(dir: &Path, job: usize, own: u64, points: u64) -> Result<TileColors> {
    let path = tile_file(dir, job);
    let bytes =
        std::fs::read(&path).map_err(|e| bad_plan(&path, format!("job {job}'s colors: {e}")))?;
    let wrong = |why: &str| bad_plan(&path, format!("job {job}'s colors: {why}"));
    if bytes.len() as u64 != 16 + TILE_RECORD as u64 * own || &bytes[..8] != TILE_MAGIC {
        return Err(wrong(&format!("not {own} points of a tile file")));
    }
    // A tile file holds colors and flags; the radii and entropies stay empty.
    let mut tile = TileColors::default();
    for record in bytes[16..].chunks_exact(TILE_RECORD) {
        let i = u64::from_le_bytes(record[..8].try_into().unwrap_or_default());
        if i >= points || tile.indices.last().is_some_and(|&last| last >= i) {
            return Err(wrong(&format!(
                "point {i} of {points}, out of order or of range"
            )));
        }
        tile.indices.push(i);
        tile.colors.push([record[8], record[9], record[10]]);
        tile.smoothed.push(record[11] != 0);
    }
    Ok(tile)
}

fn merge(a: &MergeArgs) -> Result<()> {
    let plan = read_plan(&a.plan)?;
    if plan.bucketed {
        return merge_streamed(a, &plan);
    }
    let (mut file, tiles) = replan(&a.plan, &plan)?;
    let n = file.cloud().len();
    let (mut colors, mut smoothed) = (file.cloud().colors.clone(), vec![false; n]);
    for (job, tile) in tiles.iter().enumerate() {
        let own = tile.own.iter().filter(|&&o| o).count() as u64;
        let part = read_tile_file(&a.dir, job, own, n as u64)?;
        for (k, &i) in part.indices.iter().enumerate() {
            colors[i as usize] = part.colors[k];
            smoothed[i as usize] = part.smoothed[k];
        }
    }
    file.set_colors(&colors, &smoothed)?;
    let format = a.format.unwrap_or(file.encoding());
    write_atomically(&a.output, &file.to_bytes(Some(format))?)?;
    println!(
        "{} jobs merged: {} of {n} points smoothed -> {}",
        tiles.len(),
        smoothed.iter().filter(|&&s| s).count(),
        a.output.display()
    );
    Ok(())
}

/// The merge of a bucketed plan: the jobs' colors into a results file,
/// then the input streamed into the output with them.
fn merge_streamed(a: &MergeArgs, plan: &Plan) -> Result<()> {
    let bar = progress_bar(0, "writing");
    let progress = pass_progress(&bar);
    let planned = &plan.json;
    if fingerprint(&plan.input)? != planned["input_file"] {
        return Err(bad_plan(
            &a.plan,
            format!(
                "{} changed since it was planned: plan it again",
                plan.input.display()
            ),
        ));
    }
    let origin = (planned["origin"].as_array())
        .and_then(|o| o.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
        .and_then(|o| <[f64; 3]>::try_from(o).ok())
        .ok_or_else(|| bad_plan(&a.plan, "no `origin`"))?;
    let color_levels = (planned["color_levels"].as_str())
        .ok_or_else(|| bad_plan(&a.plan, "no `color_levels`"))?
        .parse()?;
    let decisions = FileDecisions {
        origin,
        color_levels,
    };
    let tiled = TiledInput::open_decided(&plan.input, &plan.options, decisions)?;
    if tiled.points() != plan.points {
        return Err(bad_plan(
            &a.plan,
            format!(
                "{} has {} points, the plan {}: plan it again",
                plan.input.display(),
                tiled.points(),
                plan.points
            ),
        ));
    }
    if a.format.is_some_and(|f| f != tiled.encoding()) {
        return Err(bad_plan(
            &a.plan,
            "a LAS/LAZ plan's output is in the input's encoding",
        ));
    }
    let scratch = a.output.with_file_name(format!(
        ".{}.colors-{}",
        a.output.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    let mut results = Results::create(&scratch, plan.points)?;
    let mut smoothed = 0;
    let merged = plan.jobs.iter().enumerate().try_for_each(|(job, j)| {
        let own = j["own"].as_u64().unwrap_or(0);
        let part = read_tile_file(&a.dir, job, own, plan.points)?;
        smoothed += part.smoothed.iter().filter(|&&s| s).count();
        results.write(&part)
    });
    let written = merged.and_then(|()| {
        write_file_atomically(&a.output, |out| tiled.write(out, &results, &progress))
    });
    bar.finish_and_clear();
    results.remove()?;
    written?;
    println!(
        "{} jobs merged: {smoothed} of {} points smoothed -> {}",
        plan.jobs.len(),
        plan.points,
        a.output.display()
    );
    Ok(())
}
