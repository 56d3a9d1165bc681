//! `colorsmooth tiles plan | run | merge`: SPEC §10's tiles as independent
//! jobs, for any engine that can run a command per job (Dask through
//! `scripts/dask_smooth.py`, Slurm arrays, Spark, a shell loop).
//!
//! `plan` writes the plan as JSON: the input, the options, the tile side and
//! halo, and every job with its tile key, bounds and point counts. `run K`
//! smooths job K and writes its own points' new colors to `DIR/tile-K.bin`
//! (`CSTILE1`, then per own point its index as u32, r g b and a smoothed
//! flag). `merge` writes the output from every job's file: the bytes the
//! single run (`smooth`, with `--tile-size` for batch) writes.

use std::path::{Path, PathBuf};

use colorsmooth::{
    BatchOrder, CloudFile, Error, Result, SmoothOptions, Tile, plan_tiles, smooth_tile, tile_halo,
};
use serde_json::{Value, json};

use crate::cli::{OptionArgs, parse_name, write_atomically};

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
const TILE_MAGIC: &[u8; 8] = b"CSTILE1\0";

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
    options: SmoothOptions,
    side: f64,
    jobs: Vec<Value>,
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
        options: options_of(path, &v["options"])?,
        side: v["tile_size"]
            .as_f64()
            .ok_or_else(|| bad_plan(path, "no `tile_size`"))?,
        jobs: v["jobs"]
            .as_array()
            .cloned()
            .ok_or_else(|| bad_plan(path, "no `jobs`"))?,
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
    let (file, tiles) = replan(&a.plan, &plan)?;
    let tile = &tiles[a.job];
    let order = BatchOrder::of(file.cloud(), &plan.options);
    let out = smooth_tile(file.cloud(), &plan.options, tile, order.as_ref())?;
    let mut bytes = TILE_MAGIC.to_vec();
    let own: Vec<usize> = (0..tile.members.len()).filter(|&k| tile.own[k]).collect();
    bytes.extend_from_slice(&(own.len() as u64).to_le_bytes());
    for k in own {
        bytes.extend_from_slice(&tile.members[k].to_le_bytes());
        bytes.extend_from_slice(&out.colors[k]);
        bytes.push(u8::from(out.smoothed[k]));
    }
    std::fs::create_dir_all(&a.dir).map_err(|e| bad_plan(&a.dir, e.to_string()))?;
    write_atomically(&tile_file(&a.dir, a.job), &bytes)?;
    println!(
        "job {} of {}: tile {:?}, {} points ({} with the halo), {} smoothed",
        a.job,
        tiles.len(),
        tile.key,
        tile.own.iter().filter(|&&o| o).count(),
        tile.members.len(),
        out.stats.smoothed
    );
    Ok(())
}

fn merge(a: &MergeArgs) -> Result<()> {
    let plan = read_plan(&a.plan)?;
    let (mut file, tiles) = replan(&a.plan, &plan)?;
    let n = file.cloud().len();
    let (mut colors, mut smoothed) = (file.cloud().colors.clone(), vec![false; n]);
    for (job, tile) in tiles.iter().enumerate() {
        let path = tile_file(&a.dir, job);
        let bytes = std::fs::read(&path)
            .map_err(|e| bad_plan(&path, format!("job {job}'s colors: {e}")))?;
        let own = tile.own.iter().filter(|&&o| o).count();
        let wrong = |why: &str| bad_plan(&path, format!("job {job}'s colors: {why}"));
        if bytes.len() != 16 + 8 * own || &bytes[..8] != TILE_MAGIC {
            return Err(wrong(&format!("not {own} points of a tile file")));
        }
        for record in bytes[16..].chunks_exact(8) {
            let i = u32::from_le_bytes([record[0], record[1], record[2], record[3]]) as usize;
            if i >= n {
                return Err(wrong(&format!("point {i} of {n}")));
            }
            colors[i] = [record[4], record[5], record[6]];
            smoothed[i] = record[7] != 0;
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
