//! `colorsmooth experiment`: the paper's §7 experiments, reproduced fairly.
//!
//! Four phases, each resumable (what is already in the CSV files is skipped):
//! 1. the sweep — noise × filter × method × radius × threshold on scenes with
//!    ground truth (natural-textured synthetic scenes with depth noise, and
//!    real scans whose colors are taken as clean) on draw 1, the selection
//!    draw, into results.csv;
//! 2. draws — the original method at every radius, then the configurations
//!    chosen on draw 1, re-run on draws 2..N (a draw: the scene's texture and
//!    its depth and color noise together), which the tables report;
//! 3. tie timings — every setting of every tie set (the settings within the
//!    tolerance of a choice's best score) timed on one thread in rounds, in
//!    turns, into tie-timings.csv: the selection takes the fastest;
//! 4. timings — the chosen configurations timed again (separate runs) on one
//!    thread, each run beside the original method at the same filter and
//!    radius, and the variation method also as the paper describes it (a
//!    query per radius), into timings.csv;
//! 5. the report (report.rs): Table 1 at the paper's settings, per-scene
//!    tables, results beyond the paper, verdicts and plots.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use colorsmooth::{
    Error, Filter, Method, NeighborhoodQueries, Noise, PointCloud, Result, SmoothOptions, is_below,
    is_valid_position, quality, smooth, sweep_filters, windowed_quality,
};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::report::{self, Records, Selection, TieTimes, paper_filter};
use crate::results::{
    Appender, Axes, Config, PAPER_SIGMA_C, ROW_HEADER, Row, SCAN_SIZE, SWEEP_SEED, Setting,
    TIE_TIMING_HEADER, TIMING_HEADER, TieRole, TieTiming, Timing, Variant, parse_size, read_rows,
    read_tie_timings, read_timings, run_key, tie_timing_key, timing_key,
};

#[derive(clap::Args)]
pub struct ExperimentArgs {
    /// Output folder (results.csv, timings.csv, report.md, plots/).
    #[arg(long)]
    out: PathBuf,
    /// A reduced run on a 160×120 scene (about a minute).
    #[arg(long)]
    quick: bool,
    /// Synthetic scenes [default: kinect-natural, office-natural; --quick: kinect-natural].
    #[arg(long = "scene")]
    scenes: Vec<String>,
    /// Real scans whose colors serve as the clean ground truth (noise is added on top).
    #[arg(long = "truth")]
    truths: Vec<PathBuf>,
    /// Scene size WxH [default: 640x480, the paper's; --quick: 160x120].
    #[arg(long)]
    size: Option<String>,
    /// Radii in metres, comma-separated [default: 0.01 to 0.11 by 0.02, the
    /// paper's; --quick: 0.01, 0.03, 0.05].
    #[arg(long, value_delimiter = ',')]
    radii: Vec<f64>,
    /// Scene draws (texture, depth and color noise drawn together): draw 1
    /// chooses the configurations, draws 2..N report them [default: 5; --quick: 3].
    #[arg(long)]
    draws: Option<u64>,
    /// Timed runs per configuration, and rounds of the tie-timing campaign
    /// (the tables show the median; 0: no timings, ties go to the best score).
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Beyond the paper: the median filter and σc = 1, 10, 20 too.
    #[arg(long)]
    beyond: bool,
    /// Instead of the sweep: the lattice beside the exact rgb and per-band
    /// bilaterals (UQI against the clean scenes and between filters, times,
    /// pictures) into lattice.md.
    #[arg(long)]
    lattice: bool,
    /// Real scans for --lattice, scored against the exact filters.
    #[arg(long = "real", requires = "lattice")]
    real: Vec<PathBuf>,
}

/// A scene with ground truth.
enum Scene {
    /// Rendered by `make_scene`, with depth noise seeded like the color noise.
    Synthetic(String),
    /// A real scan, its colors taken as clean.
    Truth { name: String, cloud: PointCloud },
}

impl Scene {
    fn name(&self) -> &str {
        match self {
            Scene::Synthetic(name) | Scene::Truth { name, .. } => name,
        }
    }

    /// The clean cloud of `draw`: its texture draw `draw − 1` (draw 1 has
    /// `make_scene`'s texture), its depth noise seeded by `draw`.
    fn clean(&self, (width, height): (usize, usize), draw: u64) -> Result<PointCloud> {
        match self {
            Scene::Synthetic(name) => {
                colorsmooth::make_scene_drawn(name, width, height, true, draw, draw - 1)
            }
            Scene::Truth { cloud, .. } => Ok(cloud.clone()),
        }
    }

    fn size(&self, (width, height): (usize, usize)) -> String {
        match self {
            Scene::Synthetic(_) => format!("{width}x{height}"),
            Scene::Truth { .. } => SCAN_SIZE.into(),
        }
    }
}

/// The experiment's axes.
struct Plan {
    scenes: Vec<Scene>,
    size: (usize, usize),
    noises: Vec<(&'static str, Noise)>,
    radii: Vec<f64>,
    thresholds: Vec<f64>,
    /// (filter, σc): σc matters to the bilateral only.
    filters: Vec<(Filter, f64)>,
    draws: u64,
    runs: usize,
    quick: bool,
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
        let (default_size, default_scenes) = if args.quick {
            ("160x120", vec!["kinect-natural"])
        } else {
            ("640x480", vec!["kinect-natural", "office-natural"])
        };
        let size = args.size.as_deref().unwrap_or(default_size);
        let parsed = parse_size(size)?;
        let names: Vec<String> = if args.scenes.is_empty() && args.truths.is_empty() {
            default_scenes.into_iter().map(String::from).collect()
        } else {
            args.scenes.clone()
        };
        let mut scenes: Vec<Scene> = names.into_iter().map(Scene::Synthetic).collect();
        for path in &args.truths {
            let name = path
                .file_stem()
                .map_or("scan".into(), |s| s.to_string_lossy().into_owned());
            scenes.push(Scene::Truth {
                name,
                cloud: colorsmooth::read_cloud(path)?,
            });
        }
        let mut filters = vec![
            (Filter::Mean, PAPER_SIGMA_C),
            (Filter::Gaussian, PAPER_SIGMA_C),
            (Filter::Bilateral, PAPER_SIGMA_C),
        ];
        if args.beyond || args.quick {
            filters.push((Filter::Median, PAPER_SIGMA_C));
            filters.extend([1.0, 10.0, 20.0].map(|c| (Filter::Bilateral, c)));
        }
        let (default_radii, thresholds) = if args.quick {
            (vec![0.01, 0.03, 0.05], vec![0.0, 2.0, 4.0, 5.0, 6.0, 8.0])
        } else {
            (
                vec![0.005, 0.01, 0.02, 0.03, 0.05, 0.07, 0.09, 0.11],
                (0..=32).map(|k| k as f64 * 0.25).collect(),
            )
        };
        let radii = if args.radii.is_empty() {
            default_radii
        } else {
            args.radii.clone()
        };
        if let Some(&bad) = radii.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
            return Err(Error::InvalidParameter {
                name: "radii",
                value: bad.to_string(),
                reason: "every radius must be finite and > 0",
            });
        }
        Ok(Plan {
            scenes,
            size: parsed,
            noises,
            radii,
            thresholds,
            filters,
            draws: args.draws.unwrap_or(if args.quick { 3 } else { 5 }).max(1),
            runs: args.runs,
            quick: args.quick,
        })
    }

    fn setting(&self, scene: &Scene, seed: u64, noise: &str) -> Setting {
        Setting {
            scene: scene.name().into(),
            size: scene.size(self.size),
            seed,
            noise: noise.into(),
        }
    }

    fn scene_names(&self) -> Vec<String> {
        self.scenes.iter().map(|s| s.name().to_string()).collect()
    }

    fn axes(&self) -> Axes {
        Axes {
            scenes: self.scene_names(),
            noises: self.noises.iter().map(|n| n.0.to_string()).collect(),
            radii: self.radii.clone(),
            size: format!("{}x{}", self.size.0, self.size.1),
            runs: self.runs,
            quick: self.quick,
        }
    }
}

/// A clean scene, its noisy version and the setting they make.
struct Input {
    setting: Setting,
    clean: PointCloud,
    noisy: PointCloud,
    uqi_noisy: f64,
    uqi_windowed_noisy: Option<f64>,
}

fn input(plan: &Plan, scene: &Scene, seed: u64, noise: (&str, Noise)) -> Result<Input> {
    let clean = scene.clean(plan.size, seed)?;
    let mut noisy = clean.clone();
    noisy.colors = colorsmooth::add_noise(&clean, noise.1, seed)?;
    Ok(Input {
        setting: plan.setting(scene, seed, noise.0),
        uqi_noisy: quality(&clean, &noisy)?.uqi,
        uqi_windowed_noisy: windowed(&clean, &noisy)?,
        clean,
        noisy,
    })
}

/// The windowed UQI, for organized clouds with complete windows.
fn windowed(clean: &PointCloud, other: &PointCloud) -> Result<Option<f64>> {
    match windowed_quality(clean, other) {
        Ok(q) => Ok(Some(q.uqi)),
        Err(Error::NoWindows { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

impl Input {
    fn row(&self, config: Config, colors: Vec<[u8; 3]>, smoothed: usize) -> Result<Row> {
        let mut result = self.noisy.clone();
        result.colors = colors;
        let q = quality(&self.clean, &result)?;
        Ok(Row {
            setting: self.setting.clone(),
            config,
            uqi: q.uqi,
            uqi_windowed: windowed(&self.clean, &result)?,
            psnr: q.psnr,
            smoothed: smoothed as f64 / self.noisy.valid_count().max(1) as f64,
            uqi_noisy: self.uqi_noisy,
            uqi_windowed_noisy: self.uqi_windowed_noisy,
        })
    }
}

fn options(config: &Config) -> SmoothOptions {
    let o = SmoothOptions::new(config.filter, config.method)
        .with_radius(config.radius)
        .with_sigma_c(config.sigma_c);
    match config.threshold {
        Some(t) => o.with_threshold(t),
        None => o,
    }
}

fn progress(len: usize, what: &str) -> ProgressBar {
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::new(len as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {what}, {{elapsed_precise}} (eta {{eta}})"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

pub fn experiment(args: &ExperimentArgs) -> Result<()> {
    let started = Instant::now();
    let plan = Plan::new(args)?;
    if args.lattice {
        let names = plan.scene_names();
        return crate::lattice_quality::lattice_quality(
            &args.out,
            &names,
            plan.size,
            &plan.noises,
            &args.real,
        );
    }
    std::fs::create_dir_all(args.out.join("plots")).map_err(Error::io(&args.out))?;
    let results = args.out.join("results.csv");
    let timings = args.out.join("timings.csv");
    let tie_timings = args.out.join("tie-timings.csv");
    let resumed = sweep(&plan, &results)?;
    let axes = plan.axes();
    // The originals first: their spread over the draws is the selection's tolerance.
    let untimed = TieTimes::default();
    let originals = Selection::of(&read_rows(&results)?, &axes, &untimed).originals();
    reseed(&plan, &results, &|_, _| originals.clone())?;
    // The tie sets do not depend on times: timed, they decide the choice.
    time_ties(
        &plan,
        &tie_timings,
        &Selection::of(&read_rows(&results)?, &axes, &untimed),
    )?;
    let tie_runs = read_tie_timings(&tie_timings)?;
    let selection = Selection::of(&read_rows(&results)?, &axes, &TieTimes::of(&tie_runs));
    reseed(&plan, &results, &|scene, noise| {
        selection.configs(scene, noise)
    })?;
    time(&plan, &timings, &selection)?;
    let rows: Vec<Row> = read_rows(&results)?
        .into_iter()
        .filter(|r| plan.scene_names().contains(&r.setting.scene))
        .collect();
    let records = Records {
        rows: &rows,
        timings: &read_timings(&timings)?,
        tie_timings: &tie_runs,
    };
    report::write_report(
        &args.out,
        &records,
        &axes,
        started.elapsed().as_secs_f64(),
        resumed,
    )?;
    println!(
        "{} rows in {}, timings in {} ({resumed} sweep groups resumed), report and plots in {} ({:.0} s)",
        rows.len(),
        results.display(),
        timings.display(),
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Phase 1: every configuration at the sweep seed. Resumes run by run, so a
/// finer grid computes only the runs not yet in the file. Returns the
/// (filter, method, radius) groups resumed whole.
fn sweep(plan: &Plan, path: &Path) -> Result<usize> {
    let done: BTreeSet<String> = read_rows(path)?
        .iter()
        .map(|r| run_key(&r.setting, &r.config))
        .collect();
    let mut csv = Appender::open(path, ROW_HEADER)?;
    let bar = progress(plan.scenes.len() * plan.noises.len(), "noisy inputs");
    let mut resumed = 0;
    for scene in &plan.scenes {
        for &noise in &plan.noises {
            let setting = plan.setting(scene, SWEEP_SEED, noise.0);
            let mut todo = Vec::new();
            for &(filter, sigma_c) in &plan.filters {
                for &radius in &plan.radii {
                    for &method in Method::ALL {
                        let thresholds: Vec<Option<f64>> = match method {
                            Method::Original => vec![None],
                            _ => plan.thresholds.iter().map(|&t| Some(t)).collect(),
                        };
                        let missing: Vec<Config> = thresholds
                            .into_iter()
                            .map(|threshold| Config {
                                filter,
                                sigma_c,
                                method,
                                radius,
                                threshold,
                            })
                            .filter(|c| !done.contains(&run_key(&setting, c)))
                            .collect();
                        resumed += missing.is_empty() as usize;
                        todo.extend(missing);
                    }
                }
            }
            bar.inc(1);
            if todo.is_empty() {
                continue;
            }
            let input = self::input(plan, scene, SWEEP_SEED, noise)?;
            for group in shared_groups(&todo) {
                let c = &group[0];
                bar.set_message(format!(
                    "{} {}, {} r = {}",
                    scene.name(),
                    noise.0,
                    c.method,
                    c.radius
                ));
                csv.append(run_group(&input, &group)?.iter().map(Row::csv))?;
            }
        }
    }
    bar.finish_and_clear();
    Ok(resumed)
}

/// Configurations that can share one sweep: the same method and radius
/// (every filter and threshold of them in one pass over the points).
fn shared_groups(configs: &[Config]) -> Vec<Vec<Config>> {
    let mut groups: Vec<Vec<Config>> = Vec::new();
    for c in configs {
        match groups
            .iter_mut()
            .find(|g| g[0].method == c.method && g[0].radius == c.radius)
        {
            Some(g) => g.push(c.clone()),
            None => groups.push(vec![c.clone()]),
        }
    }
    groups
}

/// The rows of `configs` (one method and radius): one sweep over their
/// filters and thresholds, each row scored against the clean colors.
fn run_group(input: &Input, configs: &[Config]) -> Result<Vec<Row>> {
    let Some(first) = configs.first() else {
        return Ok(Vec::new());
    };
    let mut filters: Vec<(Filter, f64)> = Vec::new();
    let mut thresholds: Vec<f64> = Vec::new();
    for c in configs {
        if !filters.contains(&(c.filter, c.sigma_c)) {
            filters.push((c.filter, c.sigma_c));
        }
        let t = c.threshold.unwrap_or(colorsmooth::DEFAULT_THRESHOLD);
        if !thresholds.contains(&t) {
            thresholds.push(t);
        }
    }
    let options: Vec<SmoothOptions> = (filters.iter())
        .map(|&(filter, sigma_c)| {
            options(&Config {
                filter,
                sigma_c,
                ..first.clone()
            })
        })
        .collect();
    let outs = sweep_filters(
        &input.noisy.positions,
        &input.noisy.colors,
        &options,
        &thresholds,
    )?;
    configs
        .par_iter()
        .map(|c| {
            let f = filters.iter().position(|&f| f == (c.filter, c.sigma_c));
            let t = (thresholds.iter())
                .position(|&t| t == c.threshold.unwrap_or(colorsmooth::DEFAULT_THRESHOLD));
            let out = &outs[f.expect("listed above")][t.expect("listed above")];
            input.row(c.clone(), out.colors.clone(), out.stats.smoothed)
        })
        .collect()
}

/// Phase 2: `configs` of each scene and noise on the reported draws.
fn reseed(plan: &Plan, path: &Path, configs: &dyn Fn(&str, &str) -> Vec<Config>) -> Result<()> {
    let done: BTreeSet<String> = read_rows(path)?
        .iter()
        .map(|r| run_key(&r.setting, &r.config))
        .collect();
    let mut csv = Appender::open(path, ROW_HEADER)?;
    let draws = SWEEP_SEED + 1..=plan.draws;
    let bar = progress(
        plan.scenes.len() * plan.noises.len() * draws.clone().count(),
        "drawn inputs",
    );
    for scene in &plan.scenes {
        for &noise in &plan.noises {
            for draw in draws.clone() {
                bar.inc(1);
                let setting = plan.setting(scene, draw, noise.0);
                let todo: Vec<Config> = configs(scene.name(), noise.0)
                    .into_iter()
                    .filter(|c| !done.contains(&run_key(&setting, c)))
                    .collect();
                if todo.is_empty() {
                    continue;
                }
                bar.set_message(format!("{} {} draw {draw}", scene.name(), noise.0));
                let input = input(plan, scene, draw, noise)?;
                for group in shared_groups(&todo) {
                    csv.append(run_group(&input, &group)?.iter().map(Row::csv))?;
                }
            }
        }
    }
    bar.finish_and_clear();
    Ok(())
}

/// A setting timed in the first round at more than this many times the
/// fastest of its noise's tie sets is not timed again: no timing noise
/// brings it near the fastest.
const OUT_OF_THE_RACE: f64 = 2.0;

/// Phase 3: every setting of every tie set timed on one thread on the timing
/// scene, `plan.runs` rounds; a round times, per noise, the reference (the
/// original at the paper's filter and the radius nearest 0.03) first, then
/// every member in turn (each round starting one further along), then the
/// reference again. Resumes run by run.
fn time_ties(plan: &Plan, path: &Path, selection: &Selection) -> Result<()> {
    let Some(scene) = plan.scenes.first() else {
        return Ok(());
    };
    let mut done: BTreeMap<String, f64> = read_tie_timings(path)?
        .into_iter()
        .map(|t| (t.key(), t.time_ms))
        .collect();
    let Some(&reference_radius) = plan
        .radii
        .iter()
        .min_by(|a, b| (*a - 0.03).abs().total_cmp(&(*b - 0.03).abs()))
    else {
        return Ok(());
    };
    let sets: Vec<((&str, Noise), Vec<Config>)> = (plan.noises.iter())
        .map(|&noise| (noise, selection.tie_sets(noise.0)))
        .filter(|(_, members)| !members.is_empty())
        .collect();
    let members: usize = sets.iter().map(|s| s.1.len()).sum();
    if plan.runs == 0 || members == 0 {
        return Ok(());
    }
    eprintln!(
        "tie timings: {members} settings in the tie sets of {} noises, {} rounds",
        sets.len(),
        plan.runs
    );
    let mut csv = Appender::open(path, TIE_TIMING_HEADER)?;
    let bar = progress(plan.runs * sets.len(), "noise rounds");
    let mut inputs: BTreeMap<&str, Input> = BTreeMap::new();
    for round in 0..plan.runs {
        for (noise, members) in &sets {
            bar.inc(1);
            let setting = plan.setting(scene, SWEEP_SEED, noise.0);
            let first_round = |c: &Config| {
                done.get(&tie_timing_key(&setting, c, TieRole::Member, 0))
                    .copied()
            };
            let fastest = (members.iter())
                .filter_map(first_round)
                .fold(f64::INFINITY, f64::min);
            let mut racing: Vec<&Config> = members
                .iter()
                .filter(|c| {
                    round == 0 || first_round(c).is_some_and(|t| t <= OUT_OF_THE_RACE * fastest)
                })
                .collect();
            let turn = round % racing.len().max(1);
            racing.rotate_left(turn);
            let reference = Config::paper_original(paper_filter(noise.0), reference_radius);
            let mut jobs: Vec<(&Config, TieRole)> = vec![(&reference, TieRole::ReferenceFirst)];
            jobs.extend(racing.into_iter().map(|c| (c, TieRole::Member)));
            jobs.push((&reference, TieRole::ReferenceLast));
            jobs.retain(|(c, role)| !done.contains_key(&tie_timing_key(&setting, c, *role, round)));
            if jobs.is_empty() {
                continue;
            }
            bar.set_message(format!("{} round {}", noise.0, round + 1));
            let input = match inputs.entry(noise.0) {
                std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::btree_map::Entry::Vacant(e) => {
                    e.insert(self::input(plan, scene, SWEEP_SEED, *noise)?)
                }
            };
            for (config, role) in jobs {
                let time_ms = colorsmooth::with_threads(Some(1), || -> Result<f64> {
                    let t = Instant::now();
                    drop(smooth(&input.noisy, &options(config))?);
                    Ok(t.elapsed().as_secs_f64() * 1e3)
                })?;
                let timing = TieTiming {
                    setting: setting.clone(),
                    config: config.clone(),
                    role,
                    round,
                    time_ms,
                };
                done.insert(timing.key(), time_ms);
                csv.append([timing.csv()])?;
            }
        }
    }
    bar.finish_and_clear();
    Ok(())
}

/// Phase 4: the reported configurations timed on one thread on the timing
/// scene, each run beside the original at the same filter and radius.
fn time(plan: &Plan, path: &Path, selection: &Selection) -> Result<()> {
    let existing = read_timings(path)?;
    let runs_of = |key: &str| existing.iter().filter(|t| t.key() == key).count();
    let mut csv = Appender::open(path, TIMING_HEADER)?;
    let Some(scene) = plan.scenes.first() else {
        return Ok(());
    };
    let bar = progress(plan.noises.len(), "noises timed");
    for &noise in &plan.noises {
        bar.inc(1);
        let mut jobs: Vec<(Config, Variant)> = Vec::new();
        for config in selection.timed(noise.0) {
            if config.method == Method::Variation {
                jobs.push((config.clone(), Variant::Naive));
            }
            jobs.push((config, Variant::Ours));
        }
        let setting = plan.setting(scene, SWEEP_SEED, noise.0);
        let jobs: Vec<(Config, Variant, usize)> = jobs
            .into_iter()
            .map(|(c, v)| {
                let done = runs_of(&timing_key(&setting, &c, v));
                (c, v, done)
            })
            .filter(|j| j.2 < plan.runs)
            .collect();
        if jobs.is_empty() {
            continue;
        }
        bar.set_message(format!("{} {}", scene.name(), noise.0));
        let input = input(plan, scene, SWEEP_SEED, noise)?;
        for (config, variant, done) in jobs {
            for run in done..plan.runs {
                let (time_ms, original_ms) =
                    colorsmooth::with_threads(Some(1), || -> Result<(f64, f64)> {
                        let t = Instant::now();
                        match variant {
                            Variant::Ours => drop(smooth(&input.noisy, &options(&config))?),
                            Variant::Naive => {
                                drop(naive_variation(&input.noisy, &options(&config))?)
                            }
                        }
                        let time_ms = t.elapsed().as_secs_f64() * 1e3;
                        let t = Instant::now();
                        smooth(&input.noisy, &options(&config.original()))?;
                        Ok((time_ms, t.elapsed().as_secs_f64() * 1e3))
                    })?;
                let timing = Timing {
                    setting: input.setting.clone(),
                    config: config.clone(),
                    variant,
                    run,
                    time_ms,
                    original_ms,
                };
                csv.append([timing.csv()])?;
            }
        }
    }
    bar.finish_and_clear();
    Ok(())
}

/// The variation method as the paper describes it (SPEC §5.2 read
/// literally): for each point a query and an entropy per radius, from R down,
/// until one is below t; then the filter over that neighbourhood. The same
/// colors as the library's variation, which queries once at R and shrinks
/// its histograms instead; this is what "variation is 3–4× slower" is about.
pub fn naive_variation(cloud: &PointCloud, options: &SmoothOptions) -> Result<Vec<[u8; 3]>> {
    const STEPS: usize = 20;
    let queries = NeighborhoodQueries::new(cloud, options)?;
    let colors = &cloud.colors;
    Ok((0..cloud.len())
        .into_par_iter()
        .map_init(
            || queries.cursor(),
            |cursor, i| {
                if !is_valid_position(&cloud.positions[i]) {
                    return colors[i];
                }
                for k in 0..STEPS {
                    let radius = options.radius * (STEPS - k) as f64 / STEPS as f64;
                    let entropy = cursor.entropy_within(i, radius);
                    if k == STEPS - 1 || is_below(entropy, options.threshold) {
                        break;
                    }
                }
                cursor.filtered().unwrap_or(colors[i])
            },
        )
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shared_group_scores_each_configuration_as_its_own_run() {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            args: ExperimentArgs,
        }
        let args = <Cli as clap::Parser>::parse_from(["experiment", "--out", "unused", "--quick"]);
        let plan = Plan::new(&args.args).unwrap();
        let scene = Scene::Synthetic("kinect-natural".into());
        let noise = ("gaussian σ=10", Noise::Gaussian { sigma: 10.0 });
        let input = input(&plan, &scene, 2, noise).unwrap();
        let config = |filter, sigma_c, method, threshold| Config {
            filter,
            sigma_c,
            method,
            radius: 0.03,
            threshold,
        };
        for configs in [
            vec![
                config(Filter::Mean, 5.0, Method::Variation, Some(4.0)),
                config(Filter::Bilateral, 20.0, Method::Variation, Some(0.25)),
                config(Filter::Gaussian, 5.0, Method::Variation, Some(8.0)),
                config(Filter::Mean, 5.0, Method::Variation, Some(0.25)),
            ],
            vec![
                config(Filter::Median, 5.0, Method::Original, None),
                config(Filter::Gaussian, 5.0, Method::Original, None),
            ],
        ] {
            let rows = run_group(&input, &configs).unwrap();
            assert_eq!(rows.len(), configs.len());
            for (row, c) in rows.iter().zip(&configs) {
                let out = smooth(&input.noisy, &options(c)).unwrap();
                let want = input
                    .row(c.clone(), out.colors, out.stats.smoothed)
                    .unwrap();
                assert_eq!(row.csv(), want.csv());
            }
        }
    }

    #[test]
    fn the_naive_variation_gives_the_library_s_colors() {
        let clean = colorsmooth::make_scene("kinect-natural", 64, 48, true, 2).unwrap();
        let mut noisy = clean.clone();
        noisy.colors = colorsmooth::add_noise(&clean, Noise::Gaussian { sigma: 15.0 }, 3).unwrap();
        for filter in [Filter::Mean, Filter::Gaussian, Filter::Bilateral] {
            for threshold in [2.0, 4.5, 6.0] {
                let o = SmoothOptions::new(filter, Method::Variation)
                    .with_radius(0.09)
                    .with_threshold(threshold);
                let ours = smooth(&noisy, &o).unwrap().colors;
                let naive = naive_variation(&noisy, &o).unwrap();
                assert_eq!(ours, naive, "{filter} t = {threshold}");
            }
        }
    }
}
