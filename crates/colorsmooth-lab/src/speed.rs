//! `colorsmooth speed-figure`: the paper's Fig. 16 at 640×480 — time
//! against the radius for its three filters and four methods, ours and the
//! variation method as the paper describes it (a query per radius), at two
//! thresholds and at the threshold that smooths half of the points — on one
//! thread. Each repeat times the original first and last and every other
//! run between them, so each run's ratio is to the original of its own
//! repeat (the mean of the two beside it); the figure gives the median of
//! those paired ratios with its interquartile range. Resumable by repeat:
//! a repeat's rows are written together once it is complete.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::{Error, Filter, Method, Noise, PointCloud, Result, SmoothOptions, smooth};

use crate::experiment::naive_variation;
use crate::plot::Series;
use crate::results::{
    Appender, Case, chart, fmt, median, parse_size, quantile, read_lines, write_claim,
};

#[derive(clap::Args)]
pub struct SpeedArgs {
    /// Output folder (speed.csv, speed.md, the SVG figures).
    #[arg(long)]
    out: PathBuf,
    /// The synthetic scene (draw 1, Gaussian noise σ = 10, seed 1).
    #[arg(long, default_value = "kinect-natural")]
    scene: String,
    /// Scene size WxH.
    #[arg(long, default_value = "640x480")]
    size: String,
    /// Radii in metres (comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.01,0.03,0.05,0.07,0.09,0.11"
    )]
    radii: Vec<f64>,
    /// Entropy thresholds (comma-separated); the threshold that smooths
    /// half of the points at each radius is timed too.
    #[arg(long, value_delimiter = ',', default_value = "4,5")]
    thresholds: Vec<f64>,
    /// Filters (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "mean,gaussian,bilateral")]
    filters: Vec<String>,
    /// Repeats of every run.
    #[arg(long, default_value_t = 5)]
    runs: usize,
}

const HEADER: &str =
    "scene,size,filter,radius,method,variant,threshold,label,run,time_ms,original_ms,smoothed";

/// One timed run of a repeat.
#[derive(Clone, Debug)]
struct Run {
    filter: Filter,
    radius: f64,
    method: Method,
    /// "ours", or "naive" for the variation as the paper describes it.
    variant: String,
    threshold: f64,
    /// "t = 4", or "half" for the threshold that smooths half of the points.
    label: String,
    run: usize,
    time_ms: f64,
    original_ms: f64,
    smoothed: f64,
}

impl Run {
    fn csv(&self, scene: &str, size: &str) -> String {
        format!(
            "{scene},{size},{},{},{},{},{},{},{},{},{},{}",
            self.filter,
            self.radius,
            self.method,
            self.variant,
            self.threshold,
            self.label,
            self.run,
            self.time_ms,
            self.original_ms,
            self.smoothed
        )
    }

    fn parse(line: &str) -> Option<Run> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 12 {
            return None;
        }
        Some(Run {
            filter: f[2].parse().ok()?,
            radius: f[3].parse().ok()?,
            method: f[4].parse().ok()?,
            variant: f[5].into(),
            threshold: f[6].parse().ok()?,
            label: f[7].into(),
            run: f[8].parse().ok()?,
            time_ms: f[9].parse().ok()?,
            original_ms: f[10].parse().ok()?,
            smoothed: f[11].parse().ok()?,
        })
    }

    /// What the figure draws as one line.
    fn line(&self) -> String {
        match (self.method, self.variant.as_str()) {
            (Method::Original, _) => "original".into(),
            (m, "naive") => format!("{m} as the paper describes it, {}", self.label),
            (m, _) => format!("{m}, {}", self.label),
        }
    }
}

/// The job of a repeat: what to run and how to label it.
struct Job {
    method: Method,
    naive: bool,
    threshold: f64,
    label: String,
}

fn jobs(thresholds: &[f64], half: f64) -> Vec<Job> {
    let mut jobs = Vec::new();
    for &t in thresholds {
        let label = format!("t = {t}");
        for (method, naive) in [
            (Method::Discrimination, false),
            (Method::Variation, false),
            (Method::Variation, true),
            (Method::Batch, false),
        ] {
            jobs.push(Job {
                method,
                naive,
                threshold: t,
                label: label.clone(),
            });
        }
    }
    jobs.push(Job {
        method: Method::Discrimination,
        naive: false,
        threshold: half,
        label: "half".into(),
    });
    jobs
}

/// The threshold, on a 0.01-bit grid, whose share of the valid points with
/// an entropy at R below it (which discrimination smooths, SPEC §5.1) is
/// closest to half: entropies pile up at a few values (a ball of one colour
/// has 0), so the median itself may smooth far more or fewer.
fn half_threshold(cloud: &PointCloud, radius: f64) -> Result<f64> {
    let mut entropies: Vec<f64> =
        colorsmooth::entropy_map(&cloud.positions, &cloud.colors, radius)?
            .into_iter()
            .filter(|h| h.is_finite())
            .collect();
    entropies.sort_by(f64::total_cmp);
    let n = entropies.len().max(1) as f64;
    let share = |t: f64| entropies.partition_point(|&h| colorsmooth::is_below(h, t)) as f64 / n;
    Ok((0..=800)
        .map(|k| k as f64 / 100.0)
        .min_by(|&a, &b| (share(a) - 0.5).abs().total_cmp(&(share(b) - 0.5).abs()))
        .unwrap_or(4.0))
}

/// One run's time in ms, the fraction smoothed.
fn time_one(cloud: &PointCloud, options: &SmoothOptions, naive: bool) -> Result<(f64, f64)> {
    let valid = cloud.valid_count().max(1) as f64;
    let started = Instant::now();
    let smoothed = if naive {
        naive_variation(cloud, options)?;
        1.0
    } else {
        smooth(cloud, options)?.stats.smoothed as f64 / valid
    };
    Ok((started.elapsed().as_secs_f64() * 1e3, smoothed))
}

pub fn speed_figure(args: &SpeedArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let filters: Vec<Filter> = (args.filters.iter())
        .map(|f| f.parse())
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(&args.out).map_err(Error::io(&args.out))?;
    let mut cloud = colorsmooth::make_scene_drawn(&args.scene, width, height, true, 1, 0)?;
    cloud.colors = colorsmooth::add_noise(&cloud, Noise::Gaussian { sigma: 10.0 }, 1)?;
    let path = args.out.join("speed.csv");
    let mut runs = read_lines(&path, Run::parse)?;
    let mut csv = Appender::open(&path, HEADER)?;
    let started = Instant::now();
    for &radius in &args.radii {
        let half = half_threshold(&cloud, radius)?;
        let jobs = jobs(&args.thresholds, half);
        for &filter in &filters {
            for run in 0..args.runs {
                let done = runs
                    .iter()
                    .any(|r| r.filter == filter && r.radius == radius && r.run == run);
                if done {
                    continue;
                }
                eprintln!(
                    "{filter}, r = {radius}, repeat {} of {} ({:.0} s)",
                    run + 1,
                    args.runs,
                    started.elapsed().as_secs_f64()
                );
                let options = |method, threshold| {
                    SmoothOptions::new(filter, method)
                        .with_radius(radius)
                        .with_threshold(threshold)
                };
                let repeat = colorsmooth::with_threads(Some(1), || -> Result<Vec<Run>> {
                    let original = options(Method::Original, 4.0);
                    let first = time_one(&cloud, &original, false)?.0;
                    let mut timed = Vec::new();
                    for job in &jobs {
                        let o = options(job.method, job.threshold);
                        timed.push((job, time_one(&cloud, &o, job.naive)?));
                    }
                    let last = time_one(&cloud, &original, false)?.0;
                    let original_ms = (first + last) / 2.0;
                    let run_of =
                        |method, variant: &str, threshold, label: &str, t: (f64, f64)| Run {
                            filter,
                            radius,
                            method,
                            variant: variant.into(),
                            threshold,
                            label: label.into(),
                            run,
                            time_ms: t.0,
                            original_ms,
                            smoothed: t.1,
                        };
                    let mut rows = vec![run_of(Method::Original, "ours", 4.0, "", (first, 1.0))];
                    for (job, t) in timed {
                        let variant = if job.naive { "naive" } else { "ours" };
                        rows.push(run_of(job.method, variant, job.threshold, &job.label, t));
                    }
                    Ok(rows)
                })?;
                csv.append(repeat.iter().map(|r| r.csv(&args.scene, &args.size)))?;
                runs.extend(repeat);
            }
        }
    }
    report(args, &filters, &runs)
}

/// One line at one radius: the median time, the median and quartiles of
/// the paired ratios, the median share smoothed.
#[derive(Clone, Copy)]
struct Point {
    ms: f64,
    ratio: f64,
    q1: f64,
    q3: f64,
    smoothed: f64,
}

/// Per (filter, line, radius).
type Summary = BTreeMap<(String, String, u64), Point>;

fn summarize(runs: &[Run]) -> Summary {
    let mut groups: BTreeMap<(String, String, u64), Vec<&Run>> = BTreeMap::new();
    for r in runs {
        let key = (r.filter.to_string(), r.line(), r.radius.to_bits());
        groups.entry(key).or_default().push(r);
    }
    groups
        .into_iter()
        .map(|(key, v)| {
            let times: Vec<f64> = v.iter().map(|r| r.time_ms).collect();
            let ratios: Vec<f64> = v.iter().map(|r| r.time_ms / r.original_ms).collect();
            let smoothed: Vec<f64> = v.iter().map(|r| r.smoothed).collect();
            let stats = Point {
                ms: median(&times),
                ratio: median(&ratios),
                q1: quantile(&ratios, 0.25),
                q3: quantile(&ratios, 0.75),
                smoothed: median(&smoothed),
            };
            (key, stats)
        })
        .collect()
}

/// The timing floor: per filter and radius, the original's first run of a
/// repeat against its last (the original against its own re-run; the CSV
/// keeps the first and the two's mean), the ratio of their medians; the
/// largest over the filters and radii, or of its inverse.
fn timing_floor(runs: &[Run]) -> f64 {
    let mut pairs: BTreeMap<(String, u64), (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for r in runs.iter().filter(|r| r.method == Method::Original) {
        let e = pairs
            .entry((r.filter.to_string(), r.radius.to_bits()))
            .or_default();
        e.0.push(r.time_ms);
        e.1.push(2.0 * r.original_ms - r.time_ms);
    }
    (pairs.values())
        .map(|(first, last)| median(first) / median(last))
        .fold(1.0, |floor, ratio| floor.max(ratio).max(1.0 / ratio))
}

fn report(args: &SpeedArgs, filters: &[Filter], runs: &[Run]) -> Result<()> {
    let summary = summarize(runs);
    let lines: Vec<String> = {
        let mut seen: Vec<String> = Vec::new();
        for r in runs {
            if !seen.contains(&r.line()) {
                seen.push(r.line());
            }
        }
        seen
    };
    let mut md = String::new();
    let repeats = runs.iter().map(|r| r.run + 1).max().unwrap_or(0);
    let _ = writeln!(
        md,
        "# Time against the radius (the paper's Fig. 16)\n\n`{}` at {}, draw 1, Gaussian noise σ = 10; one thread; {} repeats. Each repeat times the original method first and last and every other run between them: a run's ratio is its time over the mean of its repeat's two originals, and the tables give the **median of those paired ratios** with the interquartile range. \"as the paper describes it\": the variation method with a query per radius (`naive_variation`); \"half\": discrimination at the threshold that smooths about half of the points at that radius (on a 0.01-bit grid, the share smoothed closest to half; the threshold and the share smoothed in brackets).\n",
        args.scene, args.size, repeats
    );
    let radii = |f: &str, line: &str| -> Vec<(f64, Point)> {
        args.radii
            .iter()
            .filter_map(|&r| {
                let s = summary.get(&(f.to_string(), line.to_string(), r.to_bits()))?;
                Some((r, *s))
            })
            .collect()
    };
    for filter in filters {
        let f = filter.to_string();
        let _ = writeln!(
            md,
            "## {f}\n\n| method | {} |\n|---|{}",
            args.radii
                .iter()
                .map(|r| format!("r = {r}"))
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(args.radii.len())
        );
        for line in &lines {
            let cells: Vec<String> = args
                .radii
                .iter()
                .map(|&r| {
                    summary
                        .get(&(f.clone(), line.clone(), r.to_bits()))
                        .map_or("–".into(), |s| {
                            let mut cell = if line == "original" {
                                format!("{} ms", fmt(s.ms, 0))
                            } else {
                                format!("× {} ({}–{})", fmt(s.ratio, 2), fmt(s.q1, 2), fmt(s.q3, 2))
                            };
                            if line.ends_with("half") {
                                let t = runs
                                    .iter()
                                    .find(|x| x.radius == r && x.label == "half")
                                    .map_or(f64::NAN, |x| x.threshold);
                                let _ = write!(cell, " [t = {t}, {:.0} %]", 100.0 * s.smoothed);
                            }
                            cell
                        })
                })
                .collect();
            let _ = writeln!(md, "| {line} | {} |", cells.join(" | "));
        }
        let _ = writeln!(md);
        let series = lines
            .iter()
            .map(|line| {
                let points = radii(&f, line);
                Series::new(
                    line.clone(),
                    points.iter().map(|(r, s)| (*r, s.ms / 1e3)).collect(),
                )
            })
            .collect();
        let name = format!("time_{f}.svg");
        chart(
            &args.out.join(&name),
            &format!("Time vs radius, {f}, one thread (median of {repeats})"),
            "radius (m)",
            "time (s)",
            series,
        )?;
        let _ = writeln!(md, "![time against the radius, {f}]({name})\n");
        let series = lines
            .iter()
            .filter(|l| *l != "original")
            .map(|line| {
                let points = radii(&f, line);
                Series {
                    name: line.clone(),
                    points: points.iter().map(|(r, s)| (*r, s.ratio)).collect(),
                    errors: points
                        .iter()
                        .map(|(_, s)| (s.ratio - s.q1, s.q3 - s.ratio))
                        .collect(),
                }
            })
            .collect();
        let name = format!("ratio_{f}.svg");
        chart(
            &args.out.join(&name),
            &format!("Time / the original's, {f} (median of paired ratios, IQR)"),
            "radius (m)",
            "× original",
            series,
        )?;
        let _ = writeln!(md, "![time over the original's, {f}]({name})\n");
    }
    verdicts(&mut md, args, filters, &summary, &lines, timing_floor(runs));
    let target = args.out.join("speed.md");
    std::fs::write(&target, md).map_err(Error::io(&target))?;
    println!("{} written", target.display());
    Ok(())
}

/// The paper's speed claims, judged over every filter, radius and threshold.
fn verdicts(
    md: &mut String,
    args: &SpeedArgs,
    filters: &[Filter],
    summary: &Summary,
    lines: &[String],
    floor: f64,
) {
    let _ = writeln!(
        md,
        "## The paper's speed claims, one verdict each\n\nThe timing floor is ×{}: the original's first run of a repeat against its last, the ratio of their medians, the largest over the filters and radii. A method is faster than another only by more than it.\n",
        fmt(floor, 2)
    );
    let get = |f: &Filter, line: &str, r: f64| {
        summary.get(&(f.to_string(), line.to_string(), r.to_bits()))
    };
    let (mut slow, mut ours_slow, mut batch_fast, mut batch_below, mut half) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for f in filters {
        for &r in &args.radii {
            for &t in &args.thresholds {
                let label = format!("t = {t}");
                let at = format!("{f}, r = {r}, {label}");
                let line = |m: &str| format!("{m}, {label}");
                let naive = get(
                    f,
                    &format!("variation as the paper describes it, {label}"),
                    r,
                );
                let (var, batch, disc) = (
                    get(f, &line("variation"), r),
                    get(f, &line("batch"), r),
                    get(f, &line("discrimination"), r),
                );
                if let Some(n) = naive {
                    slow.push((
                        (2.5..=5.0).contains(&n.ratio),
                        format!("{at}: × {}", fmt(n.ratio, 2)),
                    ));
                }
                if let Some(v) = var {
                    ours_slow.push((
                        (2.5..=5.0).contains(&v.ratio),
                        format!("{at}: × {}", fmt(v.ratio, 2)),
                    ));
                }
                if let (Some(b), Some(v), Some(d)) = (batch, var, disc) {
                    batch_fast.push((
                        b.ratio * floor < v.ratio.min(d.ratio),
                        format!(
                            "{at}: batch × {}, discrimination × {}, variation × {}",
                            fmt(b.ratio, 2),
                            fmt(d.ratio, 2),
                            fmt(v.ratio, 2)
                        ),
                    ));
                    batch_below.push((
                        b.ratio * floor < 1.0,
                        format!(
                            "{at}: × {} ({}–{})",
                            fmt(b.ratio, 2),
                            fmt(b.q1, 2),
                            fmt(b.q3, 2)
                        ),
                    ));
                }
            }
            if let Some(h) = get(f, "discrimination, half", r) {
                half.push((
                    (0.33..=0.67).contains(&h.ratio),
                    format!(
                        "{f}, r = {r}: × {} with {:.0} % smoothed",
                        fmt(h.ratio, 2),
                        100.0 * h.smoothed
                    ),
                ));
            }
        }
    }
    let cases: [(&str, &str, Vec<Case>); 5] = [
        (
            "Variation is 3–4× slower than the original (§7.4)",
            "the paper's algorithm (a query per radius), every filter, radius and threshold; holds when the median paired ratio is 2.5–5",
            slow,
        ),
        (
            "Variation is 3–4× slower than the original, ours (one query at R, the histograms shrunk shell by shell)",
            "every filter, radius and threshold; holds when the median paired ratio is 2.5–5",
            ours_slow,
        ),
        (
            "Batch is the fastest of the proposed methods (§7.4)",
            "every filter, radius and threshold; holds when batch's median ratio is below discrimination's and variation's by more than the timing floor",
            batch_fast,
        ),
        (
            "Batch runs below the original's time (§7.4)",
            "every filter, radius and threshold; holds when batch's median paired ratio is below 1 by more than the timing floor",
            batch_below,
        ),
        (
            "Discrimination smoothing about half of the points takes about half the original's time (§7.1)",
            "at each radius the threshold that smooths half of the points; holds when the median paired ratio is 0.33–0.67",
            half,
        ),
    ];
    for (claim, condition, cases) in cases {
        write_claim(md, claim, condition, &cases);
    }
    let _ = writeln!(
        md,
        "\nLines timed: {}. A time figure is only as good as the machine was idle: see the run's notes.\n",
        lines.join("; ")
    );
}
