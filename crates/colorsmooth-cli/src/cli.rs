//! The commands: argument parsing, progress, files.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use colorsmooth::ply::{Format, PlyFile};
use colorsmooth::{CloudFile, Encoding};
use colorsmooth::{
    ColorRange, Error, Filter, IndexKind, Method, NOISE_DEFAULTS, Noise, NoiseKind, Result, SCENES,
    SmoothOptions, Smoother,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Value, json};

#[derive(Parser)]
#[command(
    name = "colorsmooth",
    version,
    about = "Color smoothing for RGB-D point clouds (PLY, LAS/LAZ and PCD in, the same format out)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Smooth the colors of a cloud (PLY, LAS/LAZ or PCD).
    Smooth(SmoothArgs),
    /// Add color noise to a cloud (for test data).
    Noise(NoiseArgs),
    /// Write a synthetic Kinect-like scene with its clean colors.
    Scene(SceneArgs),
    /// Compare a cloud with a reference: UQI, per-band Q, MSE, PSNR.
    Uqi(UqiArgs),
    /// The distribution of the neighbourhood entropy of a cloud.
    Entropy(EntropyArgs),
    /// Picture clouds side by side as a PNG (organized: as images; else projected).
    Render(RenderArgs),
    /// Time filter × method × radius at 1 thread and all threads (Markdown and JSON).
    Bench(colorsmooth_lab::BenchArgs),
    /// The paper's experiments: the sweep, results.csv, report.md with Table 1, SVG plots.
    Experiment(colorsmooth_lab::ExperimentArgs),
    /// The paper's §8 on real scans and frames: methods against the input and the original, times, pictures.
    Real(colorsmooth_lab::RealArgs),
    /// The paper's Fig. 16: time against the radius, every filter and method, paired with the original.
    SpeedFigure(colorsmooth_lab::SpeedArgs),
    /// The lattice against the exact, uncut joint Gaussian at sampled points (JSON).
    LatticeAccuracy(colorsmooth_lab::LatticeAccuracyArgs),
    /// SPEC §10's tiles as independent jobs: plan, run one, merge (for Dask, Slurm, …).
    #[command(subcommand)]
    Tiles(crate::tiles::TilesCommand),
}

#[derive(clap::Args)]
struct RenderArgs {
    /// Output PNG.
    output: PathBuf,
    /// One or more PLY clouds, drawn left to right.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct SmoothArgs {
    /// Input cloud: PLY, LAS/LAZ or PCD (recognised from its first bytes).
    pub(crate) input: PathBuf,
    /// Output cloud, in the input's format with everything else it held.
    pub(crate) output: PathBuf,
    #[command(flatten)]
    pub(crate) options: OptionArgs,
    #[command(flatten)]
    pub(crate) run: RunArgs,
    /// Output encoding within the input's format [default: the input's]: PLY ascii |
    /// binary_little_endian | binary_big_endian; PCD ascii | binary | binary_compressed; LAS las; LAZ laz.
    #[arg(long, value_parser = parse_name::<Encoding>)]
    pub(crate) format: Option<Encoding>,
    /// Neighbourhood index: grid | kdtree.
    #[arg(long, default_value = "grid", value_parser = parse_index)]
    index: IndexKind,
    /// Smooth tile by tile, square tiles of this side in x and y (the file's
    /// unit) with a halo (SPEC §10): the same output for every method but
    /// batch, whose answer depends on the side.
    #[arg(long)]
    pub(crate) tile_size: Option<f64>,
    /// Stream a LAS/LAZ/COPC, binary PLY or binary PCD file in tiles within
    /// this much memory (e.g. 2GiB, 512MB): four passes over the input,
    /// never holding it (SPEC §10).
    /// With --tile-size, tiles of that side.
    #[arg(long, value_parser = parse_bytes, conflicts_with = "format")]
    pub(crate) memory: Option<u64>,
    /// Where a run within --memory keeps its tile buckets [default: the output's folder].
    #[arg(long, requires = "memory")]
    pub(crate) temp_dir: Option<PathBuf>,
}

/// A size in bytes: a number with an optional unit, B, KB/MB/GB/TB
/// (powers of 1000) or KiB/MiB/GiB/TiB (powers of 1024).
fn parse_bytes(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale: f64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024f64.powi(2),
        "gib" => 1024f64.powi(3),
        "tib" => 1024f64.powi(4),
        _ => {
            return Err(format!(
                "{s:?}: unknown unit {unit:?} (B, KB, MB, GB, TB, KiB, MiB, GiB, TiB)"
            ));
        }
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok((v * scale) as u64),
        _ => Err(format!("{s:?} is not a positive size (e.g. 2GiB)")),
    }
}

/// The smoothing options (SPEC §1), shared by `smooth` and `tiles plan`.
#[derive(clap::Args)]
pub(crate) struct OptionArgs {
    /// mean | gaussian | bilateral | median | lattice (approximate, linear in the points: SPEC §3.1).
    #[arg(long, default_value = "bilateral", value_parser = parse_name::<Filter>)]
    filter: Filter,
    /// original | discrimination | variation | batch.
    #[arg(long, default_value = "original", value_parser = parse_name::<Method>)]
    method: Method,
    /// Neighbourhood radius in metres (R_max for variation and batch).
    #[arg(long, default_value_t = colorsmooth::DEFAULT_RADIUS)]
    radius: f64,
    /// Spatial sigma in metres [default: the radius each point is smoothed with; a third of it for the lattice].
    #[arg(long)]
    sigma_s: Option<f64>,
    /// Range sigma of the bilateral filter, in levels of 0..255.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_SIGMA_C)]
    sigma_c: f64,
    /// Color distance: band (per band) | rgb (one weight for all bands) | none (the lattice without colors: a Gaussian) [default: band for the bilateral, rgb for the lattice].
    #[arg(long, value_parser = parse_name::<ColorRange>)]
    range: Option<ColorRange>,
    /// Entropy threshold in bits, 0..=8 (discrimination, variation, batch).
    #[arg(long, default_value_t = colorsmooth::DEFAULT_THRESHOLD)]
    threshold: f64,
    /// Seed of the batch visiting order.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Work budget: refuse a run whose estimated neighbour pairs exceed it (SPEC §9).
    #[arg(long, default_value_t = colorsmooth::DEFAULT_MAX_PAIRS)]
    max_pairs: u64,
}

impl OptionArgs {
    /// The options, with the filter's default range unless one is given.
    pub(crate) fn options(&self) -> SmoothOptions {
        SmoothOptions {
            filter: self.filter,
            method: self.method,
            radius: self.radius,
            sigma_s: self.sigma_s,
            sigma_c: self.sigma_c,
            range: self.range.unwrap_or(ColorRange::default_for(self.filter)),
            threshold: self.threshold,
            seed: self.seed,
            max_pairs: self.max_pairs,
        }
    }
}

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct NoiseArgs {
    /// Input cloud: PLY, LAS/LAZ or PCD.
    input: PathBuf,
    /// Output cloud, in the input's format.
    output: PathBuf,
    /// gaussian | salt-pepper | vignetting.
    #[arg(long, value_parser = parse_name::<NoiseKind>)]
    kind: NoiseKind,
    /// Gaussian standard deviation in levels.
    #[arg(long, default_value_t = NOISE_DEFAULTS.sigma)]
    sigma: f64,
    /// Salt & pepper: fraction of points turned white or black.
    #[arg(long, default_value_t = NOISE_DEFAULTS.rho)]
    rho: f64,
    /// Vignetting ρ² coefficient.
    #[arg(long, default_value_t = NOISE_DEFAULTS.a)]
    a: f64,
    /// Vignetting ρ⁴ coefficient.
    #[arg(long, default_value_t = NOISE_DEFAULTS.b)]
    b: f64,
    /// Vignetting ρ⁶ coefficient.
    #[arg(long, default_value_t = NOISE_DEFAULTS.c)]
    c: f64,
    /// Noise seed.
    #[arg(long, default_value_t = NOISE_DEFAULTS.seed)]
    seed: u64,
    /// Output encoding within the input's format [default: the input's] (see smooth --help).
    #[arg(long, value_parser = parse_name::<Encoding>)]
    format: Option<Encoding>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct SceneArgs {
    /// Output PLY (binary little endian unless --format).
    #[arg(required_unless_present = "list")]
    output: Option<PathBuf>,
    /// Scene name (see --list).
    #[arg(long, default_value = "kinect")]
    name: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    height: usize,
    /// Add Kinect-like axial depth noise.
    #[arg(long)]
    depth_noise: bool,
    /// Seed of the depth noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output format.
    #[arg(long, value_parser = parse_name::<Format>)]
    format: Option<Format>,
    /// List the scenes and exit.
    #[arg(long)]
    list: bool,
}

#[derive(clap::Args)]
struct UqiArgs {
    /// The reference (clean) cloud.
    reference: PathBuf,
    /// The cloud to score.
    other: PathBuf,
    /// Also the windowed UQI (8×8 windows of an organized cloud, SPEC §8).
    #[arg(long)]
    windowed: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct EntropyArgs {
    /// Input PLY.
    input: PathBuf,
    /// Neighbourhood radius in metres.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_RADIUS)]
    radius: f64,
    #[command(flatten)]
    run: RunArgs,
}

pub(crate) fn parse_name<T: std::str::FromStr<Err = Error>>(
    s: &str,
) -> std::result::Result<T, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

fn parse_index(s: &str) -> std::result::Result<IndexKind, String> {
    match s {
        "grid" => Ok(IndexKind::Grid),
        "kdtree" => Ok(IndexKind::KdTree),
        _ => Err(format!("unknown index {s:?}; expected grid or kdtree")),
    }
}

/// The temporary file being written, removed if Ctrl-C stops the tool.
static PARTIAL: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);
/// A run's temporary folder (the buckets of `smooth --memory`), removed on Ctrl-C.
static SCRATCH: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);

/// The output file being written, removed if the run is interrupted.
pub(crate) fn set_partial(path: Option<PathBuf>) {
    if let Ok(mut slot) = PARTIAL.lock() {
        *slot = path;
    }
}

/// The temporary folder in use, removed if the run is interrupted.
pub(crate) fn set_scratch(path: Option<PathBuf>) {
    if let Ok(mut slot) = SCRATCH.lock() {
        *slot = path;
    }
}

pub fn main() -> ExitCode {
    // Ctrl-C stops at once and leaves no partial output: the run itself
    // writes nothing until it is done, and a write under way is removed.
    let _ = ctrlc::set_handler(|| {
        if let Some(path) = PARTIAL.lock().ok().and_then(|mut p| p.take()) {
            let _ = std::fs::remove_file(path);
        }
        if let Some(path) = SCRATCH.lock().ok().and_then(|mut p| p.take()) {
            let _ = std::fs::remove_dir_all(path);
        }
        eprintln!("colorsmooth: interrupted; no output written");
        std::process::exit(130);
    });
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Smooth(a) => colorsmooth::with_threads(a.run.threads, || smooth(&a)),
        Command::Noise(a) => noise(&a),
        Command::Scene(a) => scene(&a),
        Command::Uqi(a) => uqi(&a),
        Command::Entropy(a) => colorsmooth::with_threads(a.run.threads, || entropy(&a)),
        Command::Render(a) => render(&a),
        Command::Bench(a) => colorsmooth_lab::bench(&a),
        Command::Experiment(a) => colorsmooth_lab::experiment(&a),
        Command::Real(a) => colorsmooth_lab::real(&a),
        Command::SpeedFigure(a) => colorsmooth_lab::speed_figure(&a),
        Command::LatticeAccuracy(a) => colorsmooth_lab::lattice_accuracy_command(&a),
        Command::Tiles(a) => crate::tiles::tiles(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("colorsmooth: error: {e}");
            ExitCode::from(2)
        }
    }
}

pub(crate) fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_file_atomically(path, |file| {
        std::io::Write::write_all(file, bytes).map_err(Error::io(path))
    })
}

/// Has `write` fill a temporary file beside `path` (open for reading too),
/// then renames it over `path`; on an error or Ctrl-C the temporary file
/// is removed.
pub(crate) fn write_file_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> Result<()>,
) -> Result<()> {
    let io = Error::io(path);
    let name = path
        .file_name()
        .ok_or_else(|| io(std::io::Error::other("not a file name")))?;
    let tmp = path.with_file_name(format!(
        ".{}.partial-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    set_partial(Some(tmp.clone()));
    let options = std::fs::File::options()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .clone();
    let written = options.open(&tmp).map_err(&io).and_then(|mut file| {
        write(&mut file)?;
        hold_before_rename();
        std::fs::rename(&tmp, path).map_err(&io)
    });
    set_partial(None);
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// With `COLORSMOOTH_HOLD_OUTPUT_MS` set, waits that long between writing
/// the temporary file and renaming it: how the tests interrupt a write under
/// way, which is otherwise over in milliseconds.
pub(crate) fn hold_before_rename() {
    let hold = std::env::var("COLORSMOOTH_HOLD_OUTPUT_MS").ok();
    if let Some(ms) = hold.and_then(|v| v.parse().ok()) {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

pub(crate) fn progress_bar(total: usize, message: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64).with_message(message);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} points, {elapsed_precise} (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// A streamed run's progress on `bar`: the pass as its message, its
/// points done out of its total.
pub(crate) fn pass_progress(bar: &ProgressBar) -> impl Fn(colorsmooth::Pass, u64, u64) + Sync + '_ {
    move |pass, done, total| {
        bar.set_message(match pass {
            colorsmooth::Pass::Scanning => "scanning",
            colorsmooth::Pass::Bucketing => "bucketing",
            colorsmooth::Pass::Smoothing => "smoothing tiles",
            colorsmooth::Pass::Writing => "writing",
        });
        bar.set_length(total.max(done));
        bar.set_position(done);
    }
}

/// The mean, or None for no values.
fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().fold(0.0, |a, b| a + b) / values.len() as f64)
}

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn smooth(a: &SmoothArgs) -> Result<()> {
    let started = Instant::now();
    let options = a.options.options();
    options.validate()?; // before reading: bad parameters never wait on I/O
    if let Some(budget) = a.memory {
        return crate::budget::smooth_within(a, &options, budget, started);
    }
    let mut file = CloudFile::read(&a.input)?;
    let read_ms = ms(started);
    let cloud = file.cloud();
    let bar = progress_bar(cloud.len(), "smoothing");
    let done = |n: usize| bar.inc(n as u64);
    let out = match a.tile_size {
        Some(side) => colorsmooth::smooth_in_tiles(cloud, &options, side, &done)?,
        None => {
            let smoother =
                Smoother::with_index(&cloud.positions, &cloud.colors, options.clone(), a.index)?;
            smoother.run(0..cloud.len(), &done)
        }
    };
    bar.finish_and_clear();
    let write_started = Instant::now();
    file.set_colors(&out.colors, &out.smoothed)?;
    let format = a.format.unwrap_or(file.encoding());
    write_atomically(&a.output, &file.to_bytes(Some(format))?)?;
    let used: Vec<f64> = (0..out.smoothed.len())
        .filter(|&i| out.smoothed[i])
        .map(|i| out.radius[i])
        .collect();
    let entropies: Vec<f64> = out
        .entropy
        .iter()
        .copied()
        .filter(|h| h.is_finite())
        .collect();
    report_smoothing(
        a,
        &options,
        &Finished {
            stats: &out.stats,
            mean_radius: mean(&used),
            mean_entropy: mean(&entropies),
            read_ms: Some(read_ms),
            write_ms: Some(ms(write_started)),
            format,
            started,
            budget: None,
        },
    );
    Ok(())
}

/// What a smoothing run reports, whichever way it ran.
pub(crate) struct Finished<'a> {
    pub(crate) stats: &'a colorsmooth::SmoothStats,
    pub(crate) mean_radius: Option<f64>,
    pub(crate) mean_entropy: Option<f64>,
    /// Reading and writing, when they are passes of their own (not within
    /// a run within a memory budget, which streams them with the tiles).
    pub(crate) read_ms: Option<f64>,
    pub(crate) write_ms: Option<f64>,
    pub(crate) format: Encoding,
    pub(crate) started: Instant,
    /// A run within a memory budget: its tiles, memory and disk.
    pub(crate) budget: Option<Value>,
}

/// Prints the run's line, or with --json its JSON object.
pub(crate) fn report_smoothing(a: &SmoothArgs, options: &SmoothOptions, f: &Finished) {
    let s = f.stats;
    if a.run.json {
        let mut report = json!({
            "command": "smooth",
            "input": a.input.display().to_string(),
            "output": a.output.display().to_string(),
            "parameters": {
                "filter": options.filter.name(), "method": options.method.name(), "radius": options.radius,
                "sigma_s": options.sigma_s,
                "sigma_s_default_per_radius": colorsmooth::default_sigma_s(options.filter, 1.0),
                "sigma_c": options.sigma_c, "range": options.range.name(), "tile_size": a.tile_size, "threshold": options.threshold, "seed": options.seed, "max_pairs": options.max_pairs,
                "threads": rayon::current_num_threads(), "format": f.format.name(),
                "index": match a.index { IndexKind::Grid => "grid", IndexKind::KdTree => "kdtree" },
            },
            "counts": {
                "points": s.points, "valid": s.valid, "smoothed": s.smoothed,
                "not_smoothed": s.valid - s.smoothed, "invalid": s.points - s.valid, "seeds": s.seeds,
            },
            "timings_ms": {
                "read": f.read_ms, "index": s.index_ms, "filter": s.filter_ms, "write": f.write_ms, "total": ms(f.started),
            },
            "metrics": {
                "fraction_smoothed": s.smoothed as f64 / s.valid.max(1) as f64,
                "mean_radius": f.mean_radius,
                "mean_entropy": f.mean_entropy,
                "neighbors_visited": s.neighbors_visited, "estimated_pairs": s.estimated_pairs,
                "mean_neighbors": s.neighbors_visited as f64 / s.valid.max(1) as f64,
            },
        });
        if let Some(budget) = &f.budget {
            report["memory"] = budget.clone();
        }
        println!("{report}");
    } else {
        println!(
            "{}: {} {} r={}: smoothed {} of {} valid points ({} in all) in {:.1} ms (index {:.1} ms) -> {}",
            a.input.display(),
            options.filter,
            options.method,
            options.radius,
            s.smoothed,
            s.valid,
            s.points,
            s.filter_ms,
            s.index_ms,
            a.output.display()
        );
    }
}

fn noise(a: &NoiseArgs) -> Result<()> {
    let noise = match a.kind {
        NoiseKind::Gaussian => Noise::Gaussian { sigma: a.sigma },
        NoiseKind::SaltPepper => Noise::SaltPepper { rho: a.rho },
        NoiseKind::Vignetting => Noise::Vignetting {
            a: a.a,
            b: a.b,
            c: a.c,
        },
    };
    noise.validate()?;
    let mut file = CloudFile::read(&a.input)?;
    let colors = colorsmooth::add_noise(file.cloud(), noise, a.seed)?;
    let changed = file.cloud().changed_points(&colors)?;
    let count = changed.iter().filter(|&&c| c).count();
    file.set_colors(&colors, &changed)?;
    let format = a.format.unwrap_or(file.encoding());
    write_atomically(&a.output, &file.to_bytes(Some(format))?)?;
    if a.json {
        println!(
            "{}",
            json!({"command": "noise", "kind": a.kind.name(), "noise": format!("{noise:?}"), "seed": a.seed,
                   "points": colors.len(), "changed": count, "format": format.name(),
                   "output": a.output.display().to_string()})
        );
    } else {
        println!(
            "{}: {noise:?} changed {count} of {} points -> {}",
            a.input.display(),
            colors.len(),
            a.output.display()
        );
    }
    Ok(())
}

fn scene(a: &SceneArgs) -> Result<()> {
    if a.list {
        for (name, description) in SCENES {
            println!("{name:8} {description}");
        }
        return Ok(());
    }
    let Some(output) = &a.output else {
        return Ok(());
    };
    let cloud = colorsmooth::make_scene(&a.name, a.width, a.height, a.depth_noise, a.seed)?;
    let comment = format!(
        "colorsmooth synthetic scene {} {}x{}{} (clean colors, row-major)",
        a.name,
        a.width,
        a.height,
        if a.depth_noise {
            format!(", depth noise seed {}", a.seed)
        } else {
            String::new()
        }
    );
    let ply = PlyFile::from_cloud(&cloud, &comment);
    write_atomically(
        output,
        &ply.to_bytes(a.format.unwrap_or(Format::BinaryLittleEndian)),
    )?;
    println!(
        "{}: {} points ({} valid) -> {}",
        a.name,
        cloud.len(),
        cloud.valid_count(),
        output.display()
    );
    Ok(())
}

fn uqi(a: &UqiArgs) -> Result<()> {
    let (reference, other) = (
        colorsmooth::read_cloud(&a.reference)?,
        colorsmooth::read_cloud(&a.other)?,
    );
    let q = colorsmooth::quality(&reference, &other)?;
    let windowed = a
        .windowed
        .then(|| colorsmooth::windowed_quality(&reference, &other))
        .transpose()?;
    if a.json {
        let mut o = json!({"uqi": q.uqi, "bands": q.bands, "mse": q.mse, "psnr": finite_or_null(q.psnr), "n": q.n});
        if let Some(w) = windowed {
            o["uqi_windowed"] = json!(w.uqi);
            o["bands_windowed"] = json!(w.bands);
            o["windows"] = json!(w.windows);
        }
        println!("{o}");
    } else {
        println!(
            "UQI {:.6} (R {:.6}, G {:.6}, B {:.6})  MSE {:.4}  PSNR {:.3} dB  over {} points",
            q.uqi, q.bands[0], q.bands[1], q.bands[2], q.mse, q.psnr, q.n
        );
        if let Some(w) = windowed {
            println!(
                "windowed UQI {:.6} (R {:.6}, G {:.6}, B {:.6})  over {} windows of {}×{}",
                w.uqi,
                w.bands[0],
                w.bands[1],
                w.bands[2],
                w.windows,
                colorsmooth::UQI_WINDOW,
                colorsmooth::UQI_WINDOW
            );
        }
    }
    Ok(())
}

/// Thresholds reported by `entropy`: how many points each method would treat as uniform.
const ENTROPY_THRESHOLDS: [f64; 8] = [1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 5.5, 6.0];

fn entropy(a: &EntropyArgs) -> Result<()> {
    let cloud = colorsmooth::read_cloud(&a.input)?;
    let started = Instant::now();
    let map = colorsmooth::entropy_map(&cloud.positions, &cloud.colors, a.radius)?;
    let elapsed = ms(started);
    let mut h: Vec<f64> = map.into_iter().filter(|h| h.is_finite()).collect();
    h.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        if h.is_empty() {
            f64::NAN
        } else {
            h[((h.len() - 1) as f64 * q).round() as usize]
        }
    };
    let mean = mean(&h);
    let mut histogram = [0usize; 16];
    for &v in &h {
        histogram[((v * 2.0) as usize).min(15)] += 1;
    }
    let below: Vec<(f64, usize)> = ENTROPY_THRESHOLDS
        .iter()
        .map(|&t| {
            (
                t,
                h.iter().filter(|&&v| colorsmooth::is_below(v, t)).count(),
            )
        })
        .collect();
    if a.run.json {
        println!(
            "{}",
            json!({
                "radius": a.radius, "points": cloud.len(), "valid": h.len(), "time_ms": elapsed,
                "mean": mean, "min": finite_or_null(quantile(0.0)), "p10": finite_or_null(quantile(0.1)),
                "median": finite_or_null(quantile(0.5)), "p90": finite_or_null(quantile(0.9)), "max": finite_or_null(quantile(1.0)),
                "histogram": { "bin_width": 0.5, "counts": histogram },
                "below": below.iter().map(|&(t, n)| json!({"threshold": t, "points": n, "fraction": n as f64 / h.len().max(1) as f64})).collect::<Vec<_>>(),
            })
        );
    } else {
        println!(
            "entropy at r = {} over {} valid points ({:.1} ms)",
            a.radius,
            h.len(),
            elapsed
        );
        println!(
            "  mean {:.3}  min {:.3}  p10 {:.3}  median {:.3}  p90 {:.3}  max {:.3} bits",
            mean.unwrap_or(f64::NAN),
            quantile(0.0),
            quantile(0.1),
            quantile(0.5),
            quantile(0.9),
            quantile(1.0)
        );
        for (k, &n) in histogram.iter().enumerate() {
            let bar = "#".repeat((n * 50).div_ceil(h.len().max(1)));
            println!(
                "  {:>4.1}–{:<4.1} {n:>8} {bar}",
                k as f64 * 0.5,
                k as f64 * 0.5 + 0.5
            );
        }
        for (t, n) in below {
            println!(
                "  below {t}: {n} ({:.1} %)",
                100.0 * n as f64 / h.len().max(1) as f64
            );
        }
    }
    Ok(())
}

fn render(a: &RenderArgs) -> Result<()> {
    let images = a
        .inputs
        .iter()
        .map(|path| colorsmooth::read_cloud(path).map(|c| colorsmooth_lab::picture(&c, &c.colors)))
        .collect::<Result<Vec<_>>>()?;
    let image = colorsmooth_lab::Image::beside(&images);
    write_atomically(&a.output, &image.to_png()?)?;
    println!("{}×{} -> {}", image.width, image.height, a.output.display());
    Ok(())
}
