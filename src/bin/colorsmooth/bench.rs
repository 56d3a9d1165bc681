//! `colorsmooth bench`: the timing matrix of filter × method × radius at
//! 1 thread and all threads — median of N runs of index build + filtering
//! (no I/O), neighbours visited per second, peak memory — as Markdown and JSON.

use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::ply::PlyFile;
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
    /// Write the JSON rows here.
    #[arg(long)]
    json: Option<PathBuf>,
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
        Some(path) => Ok((
            PlyFile::read(path)?.cloud().clone(),
            path.display().to_string(),
        )),
        None => {
            let mut cloud = colorsmooth::make_scene("kinect", 640, 480, false, 0)?;
            cloud.colors = colorsmooth::add_noise(&cloud, Noise::Gaussian { sigma: 10.0 }, 1)?;
            Ok((
                cloud,
                "kinect 640×480, gaussian noise σ = 10 (seed 1)".into(),
            ))
        }
    }
}

pub fn bench(args: &BenchArgs) -> Result<()> {
    let (cloud, name) = input(args)?;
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
                    .with_threshold(args.threshold);
                for &k in &threads {
                    let pool = crate::thread_pool(k)?;
                    reset_peak();
                    let mut times = Vec::new();
                    let mut last = None;
                    for _ in 0..args.reps {
                        let started = Instant::now();
                        let out = pool.install(|| -> Result<_> {
                            let s =
                                Smoother::new(&cloud.positions, &cloud.colors, options.clone())?;
                            Ok(s.run(0..cloud.len(), &|_| {}))
                        })?;
                        times.push(started.elapsed().as_secs_f64() * 1e3);
                        last = Some(out.stats);
                    }
                    times.sort_by(f64::total_cmp);
                    let median = times[times.len() / 2];
                    let stats = last.unwrap_or_default();
                    let peak = peak_mb();
                    let per_second = stats.neighbors_visited as f64 / (median / 1e3);
                    println!(
                        "| {filter} | {method} | {radius} | {k} | {median:.1} | {:.1} | {:.0} | {:.3e} | {} |",
                        stats.index_ms,
                        stats.neighbors_visited as f64 / stats.valid.max(1) as f64,
                        per_second,
                        peak.map_or("–".into(), |p| format!("{p:.0}"))
                    );
                    rows.push(json!({
                        "filter": filter.name(), "method": method.name(), "radius": radius, "threads": k,
                        "median_ms": median, "times_ms": times, "index_ms": stats.index_ms,
                        "neighbors_visited": stats.neighbors_visited, "neighbors_per_second": per_second,
                        "smoothed": stats.smoothed, "valid": stats.valid, "peak_mb": peak,
                    }));
                }
            }
        }
    }
    if let Some(path) = &args.json {
        let report: Value =
            json!({ "input": name, "points": cloud.len(), "reps": args.reps, "rows": rows });
        std::fs::write(
            path,
            serde_json::to_string_pretty(&report).unwrap_or_default(),
        )
        .map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok(())
}
