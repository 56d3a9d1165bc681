//! `colorsmooth bench`: the timing matrix of filter × method × radius at
//! 1 thread and all threads — median of N runs of index build + filtering
//! (no I/O), neighbours visited per second, peak memory — as Markdown and JSON.
//! With `--sizes`, the same kernels over generated frames of 10³ … 10⁶
//! points instead, each radius scaled with the sampling density so that the
//! neighbourhoods keep their size: time per point should stay flat.

use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::{Error, Filter, Method, Noise, PointCloud, Result, SmoothOptions, Smoother};
use serde_json::{Value, json};

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Input PLY [default: the 640×480 `kinect` scene with Gaussian noise σ = 10, seed 1].
    #[arg(long)]
    input: Option<PathBuf>,
    /// Filters to time (comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "mean,gaussian,bilateral,median"
    )]
    filters: Vec<String>,
    /// Methods to time (comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "original,discrimination,variation,batch"
    )]
    methods: Vec<String>,
    /// Radii in metres (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "0.01,0.03,0.05,0.11")]
    radii: Vec<f64>,
    /// Thread counts (comma-separated) [default: 1 and all cores].
    #[arg(long, value_delimiter = ',')]
    threads: Vec<usize>,
    /// Runs per configuration; the median is reported.
    #[arg(long, default_value_t = 5)]
    reps: usize,
    /// Entropy threshold of the entropy methods.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_THRESHOLD)]
    threshold: f64,
    /// Range sigma of the bilateral and the lattice, in levels.
    #[arg(long, default_value_t = 5.0)]
    sigma_c: f64,
    /// Write the JSON rows here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Point counts of generated `kinect` frames (comma-separated, e.g.
    /// 1000,10000,100000,1000000) to time instead of one input; each radius
    /// is the one at 640×480, scaled by √(307200 / points).
    #[arg(long, value_delimiter = ',', conflicts_with = "input")]
    sizes: Vec<usize>,
}

/// The 640×480 frame the radii refer to in `--sizes`.
const REFERENCE_POINTS: f64 = 640.0 * 480.0;

/// A `kinect` frame of about `points` pixels (4:3) with Gaussian noise σ = 10.
fn noisy_frame(width: usize, height: usize) -> Result<PointCloud> {
    let mut cloud = colorsmooth::make_scene("kinect", width, height, false, 0)?;
    cloud.colors = colorsmooth::add_noise(&cloud, Noise::Gaussian { sigma: 10.0 }, 1)?;
    Ok(cloud)
}

/// Peak resident memory (VmHWM) in MB, reset before each configuration
/// through /proc/self/clear_refs; None where the kernel does not offer it.
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn peak_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn input(args: &BenchArgs) -> Result<(PointCloud, String)> {
    match &args.input {
        Some(path) => Ok((colorsmooth::read_cloud(path)?, path.display().to_string())),
        None => Ok((
            noisy_frame(640, 480)?,
            "kinect 640×480, gaussian noise σ = 10 (seed 1)".into(),
        )),
    }
}

/// One configuration timed: the median and every run, the last run's
/// counts, and the peak memory.
struct Timing {
    median: f64,
    times: Vec<f64>,
    stats: colorsmooth::SmoothStats,
    peak: Option<f64>,
}

fn time(
    cloud: &PointCloud,
    options: &SmoothOptions,
    threads: usize,
    reps: usize,
) -> Result<Timing> {
    reset_peak();
    let mut times = Vec::new();
    let mut stats = colorsmooth::SmoothStats::default();
    colorsmooth::with_threads(Some(threads), || {
        for _ in 0..reps {
            let started = Instant::now();
            let s = Smoother::new(&cloud.positions, &cloud.colors, options.clone())?;
            let out = s.run(0..cloud.len(), &|_| {});
            times.push(started.elapsed().as_secs_f64() * 1e3);
            stats = out.stats;
        }
        Ok(())
    })?;
    times.sort_by(f64::total_cmp);
    Ok(Timing {
        median: times[times.len() / 2],
        times,
        stats,
        peak: peak_mb(),
    })
}

pub fn bench(args: &BenchArgs) -> Result<()> {
    let filters: Vec<Filter> = args
        .filters
        .iter()
        .map(|f| f.parse())
        .collect::<Result<_>>()?;
    let methods: Vec<Method> = args
        .methods
        .iter()
        .map(|m| m.parse())
        .collect::<Result<_>>()?;
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = if args.threads.is_empty() {
        if all > 1 { vec![1, all] } else { vec![1] }
    } else {
        args.threads.clone()
    };
    if args.reps == 0 {
        return Err(Error::InvalidParameter {
            name: "reps",
            value: "0".into(),
            reason: "must be at least 1",
        });
    }
    if !args.sizes.is_empty() {
        return scaling(args, &filters, &methods, &threads);
    }
    let (cloud, name) = input(args)?;
    let mut rows = Vec::new();
    println!(
        "input: {name}, {} points ({} valid); median of {} runs\n",
        cloud.len(),
        cloud.valid_count(),
        args.reps
    );
    println!(
        "| filter | method | r | threads | ms | index ms | mean \\|S\\| | neighbours/s | peak MB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for &filter in &filters {
        for &method in &methods {
            for &radius in &args.radii {
                let options = SmoothOptions::new(filter, method)
                    .with_radius(radius)
                    .with_threshold(args.threshold)
                    .with_sigma_c(args.sigma_c);
                for &k in &threads {
                    let t = time(&cloud, &options, k, args.reps)?;
                    let stats = &t.stats;
                    let per_second = stats.neighbors_visited as f64 / (t.median / 1e3);
                    println!(
                        "| {filter} | {method} | {radius} | {k} | {:.1} | {:.1} | {:.0} | {:.3e} | {} |",
                        t.median,
                        stats.index_ms,
                        stats.neighbors_visited as f64 / stats.valid.max(1) as f64,
                        per_second,
                        t.peak.map_or("–".into(), |p| format!("{p:.0}"))
                    );
                    rows.push(json!({
                        "filter": filter.name(), "method": method.name(), "radius": radius, "threads": k,
                        "median_ms": t.median, "times_ms": t.times, "index_ms": stats.index_ms,
                        "neighbors_visited": stats.neighbors_visited, "neighbors_per_second": per_second,
                        "smoothed": stats.smoothed, "valid": stats.valid, "peak_mb": t.peak,
                    }));
                }
            }
        }
    }
    let report = json!({ "input": name, "points": cloud.len(), "reps": args.reps, "sigma_c": args.sigma_c, "rows": rows });
    write_json(args, &report)
}

fn write_json(args: &BenchArgs, report: &Value) -> Result<()> {
    let Some(path) = &args.json else {
        return Ok(());
    };
    std::fs::write(
        path,
        serde_json::to_string_pretty(report).unwrap_or_default(),
    )
    .map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// `--sizes`: each filter × method over frames of the given point counts,
/// radii scaled to keep the neighbourhood sizes of the 640×480 frame.
fn scaling(
    args: &BenchArgs,
    filters: &[Filter],
    methods: &[Method],
    threads: &[usize],
) -> Result<()> {
    println!(
        "kinect frames with gaussian noise σ = 10; median of {} runs\n",
        args.reps
    );
    println!(
        "| filter | method | points | r | threads | ms | ns / point | mean \\|S\\| | ns / neighbour | peak MB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for &points in &args.sizes {
        let width = ((points as f64 * 4.0 / 3.0).sqrt().round() as usize).max(1);
        let height = (points as f64 / width as f64).round().max(1.0) as usize;
        let cloud = noisy_frame(width, height)?;
        let scale = (REFERENCE_POINTS / (width * height) as f64).sqrt();
        for &filter in filters {
            for &method in methods {
                for &reference in &args.radii {
                    let radius = reference * scale;
                    let options = SmoothOptions::new(filter, method)
                        .with_radius(radius)
                        .with_threshold(args.threshold)
                        .with_sigma_c(args.sigma_c);
                    for &k in threads {
                        let t = time(&cloud, &options, k, args.reps)?;
                        let valid = t.stats.valid.max(1) as f64;
                        let visited = t.stats.neighbors_visited as f64;
                        let per_point = t.median * 1e6 / valid;
                        // The lattice visits no neighbourhoods.
                        let per_neighbor = (visited > 0.0).then(|| t.median * 1e6 / visited);
                        println!(
                            "| {filter} | {method} | {} | {radius:.4} | {k} | {:.2} | {per_point:.0} | {:.0} | {} | {} |",
                            cloud.len(),
                            t.median,
                            visited / valid,
                            per_neighbor.map_or("–".into(), |n| format!("{n:.2}")),
                            t.peak.map_or("–".into(), |p| format!("{p:.0}"))
                        );
                        rows.push(json!({
                            "filter": filter.name(), "method": method.name(), "points": cloud.len(),
                            "radius": radius, "reference_radius": reference, "threads": k,
                            "median_ms": t.median, "times_ms": t.times, "ns_per_point": per_point,
                            "ns_per_neighbor": per_neighbor, "neighbors_visited": t.stats.neighbors_visited,
                            "valid": t.stats.valid, "peak_mb": t.peak,
                        }));
                    }
                }
            }
        }
    }
    write_json(
        args,
        &json!({ "sizes": args.sizes, "reps": args.reps, "sigma_c": args.sigma_c, "rows": rows }),
    )
}
