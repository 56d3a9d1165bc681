//! `colorsmooth experiment`: the paper's §7 sweep — noise × filter × method ×
//! radius × threshold (× σc for the bilateral) on synthetic scenes with ground
//! truth — with UQI, PSNR, fraction smoothed and time per run in
//! `results.csv` (appended; finished groups are skipped on a rerun), then a
//! Table 1 like the paper's, the claims checked, and SVG plots.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use colorsmooth::{
    Error, Filter, Method, Noise, PointCloud, Result, SmoothOptions, quality, smooth,
    sweep_thresholds,
};
use indicatif::{ProgressBar, ProgressStyle};

use crate::plot::{Series, line_chart};

#[derive(clap::Args)]
pub struct ExperimentArgs {
    /// Output folder (results.csv, report.md, plots/).
    #[arg(long)]
    out: PathBuf,
    /// A reduced sweep on a 160×120 scene (about a minute).
    #[arg(long)]
    quick: bool,
    /// Scenes to use [default: kinect, office, room; --quick: kinect].
    #[arg(long = "scene")]
    scenes: Vec<String>,
    /// Scene size WxH [default: 320x240; --quick: 160x120].
    #[arg(long)]
    size: Option<String>,
    /// Instead of the sweep: the lattice beside the exact rgb and per-band
    /// bilaterals (UQI against the clean scenes and between filters, times,
    /// pictures) into lattice.md.
    #[arg(long)]
    lattice: bool,
    /// Real scans for --lattice, scored against the exact filters.
    #[arg(long = "real", requires = "lattice")]
    real: Vec<PathBuf>,
}

/// The sweep's axes.
struct Plan {
    scenes: Vec<String>,
    width: usize,
    height: usize,
    noises: Vec<(&'static str, Noise)>,
    radii: Vec<f64>,
    thresholds: Vec<f64>,
    sigma_cs: Vec<f64>,
    /// Thresholds at which entropy methods are also timed alone.
    timed_thresholds: Vec<f64>,
}

impl Plan {
    fn new(args: &ExperimentArgs) -> Result<Plan> {
        let noises = vec![
            ("gaussian σ=10", Noise::Gaussian { sigma: 10.0 }),
            ("gaussian σ=20", Noise::Gaussian { sigma: 20.0 }),
            ("salt-pepper ρ=0.05", Noise::SaltPepper { rho: 0.05 }),
            (
                "vignetting a=-0.5",
                Noise::Vignetting {
                    a: -0.5,
                    b: 0.0,
                    c: 0.0,
                },
            ),
        ];
        let (default_size, scenes) = if args.quick {
            ("160x120", vec!["kinect"])
        } else {
            ("320x240", vec!["kinect", "office", "room"])
        };
        let size = args.size.as_deref().unwrap_or(default_size);
        let (w, h) = size
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .ok_or_else(|| Error::InvalidParameter {
                name: "size",
                value: size.into(),
                reason: "expected WxH, e.g. 320x240",
            })?;
        let scenes = if args.scenes.is_empty() {
            scenes.into_iter().map(String::from).collect()
        } else {
            args.scenes.clone()
        };
        Ok(if args.quick {
            Plan {
                scenes,
                width: w,
                height: h,
                noises,
                radii: vec![0.01, 0.03, 0.05],
                thresholds: vec![0.0, 2.0, 4.0, 5.0, 6.0, 8.0],
                sigma_cs: vec![5.0, 20.0],
                timed_thresholds: vec![4.0, 5.0],
            }
        } else {
            Plan {
                scenes,
                width: w,
                height: h,
                noises,
                radii: vec![0.01, 0.03, 0.05, 0.07, 0.09, 0.11],
                thresholds: (0..=16).map(|k| k as f64 * 0.5).collect(),
                sigma_cs: vec![1.0, 5.0, 10.0, 20.0],
                timed_thresholds: vec![4.0, 5.0],
            }
        })
    }

    /// (filter, σc) pairs: σc matters to the bilateral only.
    fn filters(&self) -> Vec<(Filter, f64)> {
        let mut v = vec![
            (Filter::Mean, 5.0),
            (Filter::Gaussian, 5.0),
            (Filter::Median, 5.0),
        ];
        v.extend(self.sigma_cs.iter().map(|&c| (Filter::Bilateral, c)));
        v
    }
}

/// One line of results.csv.
#[derive(Clone, Debug)]
pub struct Row {
    pub scene: String,
    pub size: String,
    pub noise: String,
    pub filter: String,
    pub sigma_c: f64,
    pub method: String,
    pub radius: f64,
    /// None for original.
    pub threshold: Option<f64>,
    pub uqi: f64,
    pub psnr: f64,
    pub smoothed: f64,
    /// Set for runs timed alone.
    pub time_ms: Option<f64>,
    pub uqi_noisy: f64,
}

const HEADER: &str = "scene,size,noise,filter,sigma_c,method,radius,threshold,uqi,psnr,fraction_smoothed,time_ms,uqi_noisy";

impl Row {
    fn group(&self) -> String {
        format!(
            "{}|{}|{}|{}|{}|{}|{}",
            self.scene, self.size, self.noise, self.filter, self.sigma_c, self.method, self.radius
        )
    }

    fn csv(&self) -> String {
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.scene,
            self.size,
            self.noise,
            self.filter,
            self.sigma_c,
            self.method,
            self.radius,
            opt(self.threshold),
            self.uqi,
            self.psnr,
            self.smoothed,
            opt(self.time_ms),
            self.uqi_noisy
        )
    }

    fn parse(line: &str) -> Option<Row> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 13 {
            return None;
        }
        let opt = |s: &str| {
            if s.is_empty() {
                Some(None)
            } else {
                s.parse().ok().map(Some)
            }
        };
        Some(Row {
            scene: f[0].into(),
            size: f[1].into(),
            noise: f[2].into(),
            filter: f[3].into(),
            sigma_c: f[4].parse().ok()?,
            method: f[5].into(),
            radius: f[6].parse().ok()?,
            threshold: opt(f[7])?,
            uqi: f[8].parse().ok()?,
            psnr: f[9].parse().ok()?,
            smoothed: f[10].parse().ok()?,
            time_ms: opt(f[11])?,
            uqi_noisy: f[12].parse().ok()?,
        })
    }
}

pub fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

pub fn read_rows(path: &Path) -> Result<Vec<Row>> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(text.lines().skip(1).filter_map(Row::parse).collect()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(io(path)(e)),
    }
}

pub fn experiment(args: &ExperimentArgs) -> Result<()> {
    let started = Instant::now();
    let plan = Plan::new(args)?;
    if args.lattice {
        return crate::lattice_quality::lattice_quality(
            &args.out,
            &plan.scenes,
            (plan.width, plan.height),
            &plan.noises,
            &args.real,
        );
    }
    std::fs::create_dir_all(args.out.join("plots")).map_err(io(&args.out))?;
    let csv_path = args.out.join("results.csv");
    let done: BTreeSet<String> = read_rows(&csv_path)?.iter().map(Row::group).collect();
    let mut csv = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&csv_path)
        .map_err(io(&csv_path))?;
    if done.is_empty() {
        writeln!(csv, "{HEADER}").map_err(io(&csv_path))?;
    }
    let size = format!("{}x{}", plan.width, plan.height);
    let groups = plan.scenes.len()
        * plan.noises.len()
        * plan.filters().len()
        * plan.radii.len()
        * Method::ALL.len();
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::new(groups as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs groups, {elapsed_precise} (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut skipped = 0;
    for scene in &plan.scenes {
        let clean = colorsmooth::make_scene(scene, plan.width, plan.height, false, 0)?;
        for &(noise_name, noise) in &plan.noises {
            let mut noisy = clean.clone();
            noisy.colors = colorsmooth::add_noise(&clean, noise, 1)?;
            let uqi_noisy = quality(&clean, &noisy)?.uqi;
            bar.set_message(format!("{scene} {noise_name}"));
            for (filter, sigma_c) in plan.filters() {
                for &radius in &plan.radii {
                    for &method in Method::ALL {
                        let base = Row {
                            scene: scene.clone(),
                            size: size.clone(),
                            noise: noise_name.into(),
                            filter: filter.name().into(),
                            sigma_c,
                            method: method.name().into(),
                            radius,
                            threshold: None,
                            uqi: 0.0,
                            psnr: 0.0,
                            smoothed: 0.0,
                            time_ms: None,
                            uqi_noisy,
                        };
                        bar.inc(1);
                        if done.contains(&base.group()) {
                            skipped += 1;
                            continue;
                        }
                        let options = SmoothOptions::new(filter, method)
                            .with_radius(radius)
                            .with_sigma_c(sigma_c);
                        let rows = run_group(&clean, &noisy, &options, &plan, base)?;
                        for row in rows {
                            writeln!(csv, "{}", row.csv()).map_err(io(&csv_path))?;
                        }
                        csv.flush().map_err(io(&csv_path))?;
                    }
                }
            }
        }
    }
    bar.finish_and_clear();
    let rows: Vec<Row> = read_rows(&csv_path)?
        .into_iter()
        .filter(|r| r.size == size && plan.scenes.contains(&r.scene))
        .collect();
    crate::report::write_report(
        &args.out,
        &rows,
        &plan.noise_names(),
        started.elapsed().as_secs_f64(),
        skipped,
        args.quick,
    )?;
    println!(
        "{} rows in {} ({} groups resumed), report and plots in {} ({:.0} s)",
        rows.len(),
        csv_path.display(),
        skipped,
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

impl Plan {
    fn noise_names(&self) -> Vec<String> {
        self.noises.iter().map(|n| n.0.to_string()).collect()
    }
}

fn score(clean: &PointCloud, noisy: &PointCloud, colors: Vec<[u8; 3]>) -> Result<(f64, f64)> {
    let mut result = noisy.clone();
    result.colors = colors;
    let q = quality(clean, &result)?;
    Ok((q.uqi, q.psnr))
}

/// One (filter, σc, method, radius): every threshold of the plan for the entropy methods.
fn run_group(
    clean: &PointCloud,
    noisy: &PointCloud,
    options: &SmoothOptions,
    plan: &Plan,
    base: Row,
) -> Result<Vec<Row>> {
    let valid = noisy.valid_count().max(1) as f64;
    if options.method == Method::Original {
        let t = Instant::now();
        let out = smooth(noisy, options)?;
        let time_ms = t.elapsed().as_secs_f64() * 1e3;
        let smoothed = out.stats.smoothed as f64 / valid;
        let (uqi, psnr) = score(clean, noisy, out.colors)?;
        return Ok(vec![Row {
            uqi,
            psnr,
            smoothed,
            time_ms: Some(time_ms),
            ..base
        }]);
    }
    let outs = sweep_thresholds(&noisy.positions, &noisy.colors, options, &plan.thresholds)?;
    let mut rows = Vec::new();
    for (&threshold, out) in plan.thresholds.iter().zip(outs) {
        let time_ms = if plan.timed_thresholds.contains(&threshold) {
            let t = Instant::now();
            smooth(noisy, &options.clone().with_threshold(threshold))?;
            Some(t.elapsed().as_secs_f64() * 1e3)
        } else {
            None
        };
        let smoothed = out.stats.smoothed as f64 / valid;
        let (uqi, psnr) = score(clean, noisy, out.colors)?;
        rows.push(Row {
            threshold: Some(threshold),
            uqi,
            psnr,
            smoothed,
            time_ms,
            ..base.clone()
        });
    }
    Ok(rows)
}

/// Mean of `f` over rows grouped by `key`, in key order.
pub fn mean_by<K: Ord + Clone>(
    rows: &[&Row],
    key: impl Fn(&Row) -> K,
    f: impl Fn(&Row) -> Option<f64>,
) -> BTreeMap<K, f64> {
    let mut acc: BTreeMap<K, (f64, usize)> = BTreeMap::new();
    for r in rows {
        if let Some(v) = f(r) {
            let e = acc.entry(key(r)).or_insert((0.0, 0));
            e.0 += v;
            e.1 += 1;
        }
    }
    acc.into_iter()
        .map(|(k, (s, n))| (k, s / n as f64))
        .collect()
}

/// Writes a line chart of `series` to `path`.
pub fn chart(path: &Path, title: &str, x: &str, y: &str, series: Vec<Series>) -> Result<()> {
    let svg = line_chart(title, x, y, &series);
    std::fs::write(path, svg).map_err(io(path))
}

/// Formats an f64 compactly for tables.
pub fn fmt(v: f64, digits: usize) -> String {
    let mut s = String::new();
    let _ = write!(s, "{v:.digits$}");
    s
}

#[derive(clap::Args)]
pub struct RealArgs {
    /// Output folder (real.md and PNG pictures).
    #[arg(long)]
    out: PathBuf,
    /// Real colored scans (PLY).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Radius in metres (the paper's §8 uses 4 cm).
    #[arg(long, default_value_t = 0.04)]
    radius: f64,
    /// Entropy threshold of the entropy methods.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_THRESHOLD)]
    threshold: f64,
}

/// The paper's §8 on real scans, without ground truth: every method against the
/// original method's output for the same filter (UQI), time, fraction
/// smoothed, and pictures of input, output, entropy and smoothed mask.
pub fn real(args: &RealArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out).map_err(io(&args.out))?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Real scans\n\nNo ground truth: as in the paper's §8, each method is scored by UQI against the original method's output with the same filter. r = {} m, t = {}, σs = r, σc = 5; times on all cores.\n",
        args.radius, args.threshold
    );
    for path in &args.inputs {
        let cloud = crate::read_cloud(path)?;
        let name = path
            .file_stem()
            .map_or("scan".into(), |s| s.to_string_lossy().into_owned());
        let _ = writeln!(
            md,
            "## {name}\n\n{} points ({} valid).\n",
            cloud.len(),
            cloud.valid_count()
        );
        let _ = writeln!(
            md,
            "| filter | method | time ms | × original time | smoothed | UQI vs original |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        let mut pictures: Vec<(String, Vec<[u8; 3]>)> =
            vec![("input".into(), cloud.colors.clone())];
        for filter in [
            Filter::Gaussian,
            Filter::Mean,
            Filter::Bilateral,
            Filter::Median,
        ] {
            let mut original: Option<(Vec<[u8; 3]>, f64)> = None;
            for &method in Method::ALL {
                let options = SmoothOptions::new(filter, method)
                    .with_radius(args.radius)
                    .with_threshold(args.threshold);
                let t = Instant::now();
                let out = smooth(&cloud, &options)?;
                let ms = t.elapsed().as_secs_f64() * 1e3;
                let (reference, base_ms) = original
                    .get_or_insert_with(|| (out.colors.clone(), ms))
                    .clone();
                let q = colorsmooth::quality_of_colors(&reference, &out.colors, |i| {
                    colorsmooth::is_valid_position(&cloud.positions[i])
                })?;
                let _ = writeln!(
                    md,
                    "| {filter} | {method} | {} | {} | {:.1} % | {} |",
                    fmt(ms, 0),
                    fmt(ms / base_ms, 2),
                    100.0 * out.stats.smoothed as f64 / cloud.valid_count().max(1) as f64,
                    fmt(q.uqi, 4)
                );
                if filter == Filter::Bilateral {
                    match method {
                        Method::Original => {
                            pictures.push(("bilateral original".into(), out.colors.clone()))
                        }
                        Method::Discrimination => {
                            let entropy = out
                                .entropy
                                .iter()
                                .map(|&h| colorsmooth::viridis(h / 8.0))
                                .collect();
                            pictures.push(("entropy (0–8 bits)".into(), entropy));
                            let mask = out
                                .smoothed
                                .iter()
                                .zip(&cloud.colors)
                                .map(|(&s, c)| {
                                    let g = ((c[0] as u32 + c[1] as u32 + c[2] as u32) / 3) as u8;
                                    if s { [g, g, g] } else { [230, 30, 30] }
                                })
                                .collect();
                            pictures.push((
                                "smoothed mask, discrimination (red: not smoothed)".into(),
                                mask,
                            ));
                        }
                        Method::Variation => {
                            pictures.push(("bilateral variation".into(), out.colors.clone()))
                        }
                        Method::Batch => {}
                    }
                }
            }
        }
        let _ = writeln!(md);
        for (k, (label, colors)) in pictures.iter().enumerate() {
            let file = format!("{name}_{k}.png");
            let png = crate::picture(&cloud, colors).to_png()?;
            let target = args.out.join(&file);
            std::fs::write(&target, png).map_err(io(&target))?;
            let _ = writeln!(md, "![{name}: {label}]({file})\n*{label}*\n");
        }
    }
    let target = args.out.join("real.md");
    std::fs::write(&target, md).map_err(io(&target))?;
    println!("{} written", target.display());
    Ok(())
}
