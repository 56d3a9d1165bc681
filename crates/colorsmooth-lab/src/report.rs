//! The experiment's report: which configurations it reports (so the runner
//! can re-seed and time exactly those), a Table 1 at the paper's own
//! settings with its values and ratios beside ours, per-scene tables, what
//! lies beyond the paper, one verdict per claim, and the plots.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

use colorsmooth::{Filter, Method, Result};

use crate::plot::Series;
use crate::results::{
    Axes, Config, PAPER_SIGMA_C, Row, SWEEP_SEED, Timing, Variant, chart, fmt, io, mean_sd, median,
    write_claim,
};

/// A row of the paper's Table 1 (one synthetic Kinect scene, 640×480).
struct PaperRow {
    family: &'static str,
    method: Method,
    config: &'static str,
    uqi: f64,
    seconds: f64,
}

const fn paper(
    family: &'static str,
    method: Method,
    config: &'static str,
    uqi: f64,
    seconds: f64,
) -> PaperRow {
    PaperRow {
        family,
        method,
        config,
        uqi,
        seconds,
    }
}

const PAPER_TABLE_1: &[PaperRow] = &[
    paper(
        "gaussian",
        Method::Original,
        "Gaussian, r = 0.03",
        0.36,
        3.11,
    ),
    paper(
        "gaussian",
        Method::Discrimination,
        "Gaussian, r = 0.03, t = 4.5",
        0.39,
        3.10,
    ),
    paper(
        "gaussian",
        Method::Variation,
        "Gaussian, r = 0.11, t = 4.5",
        0.56,
        49.9,
    ),
    paper(
        "gaussian",
        Method::Batch,
        "Gaussian, r = 0.11, t = 4",
        0.50,
        17.1,
    ),
    paper(
        "salt-pepper",
        Method::Original,
        "bilateral σc = 1, r = 0.01",
        0.64,
        1.12,
    ),
    paper(
        "salt-pepper",
        Method::Discrimination,
        "bilateral σc = 5, r = 0.01, t = 2",
        0.64,
        2.1,
    ),
    paper(
        "salt-pepper",
        Method::Variation,
        "bilateral σc = 5, r = 0.01, t = 0.25",
        0.69,
        13.11,
    ),
    paper(
        "salt-pepper",
        Method::Batch,
        "bilateral σc = 5, r = 0.01, t = 0.25",
        0.69,
        12.1,
    ),
    paper(
        "vignetting",
        Method::Original,
        "bilateral σc = 1, r = 0.11",
        0.53,
        104.15,
    ),
    paper(
        "vignetting",
        Method::Discrimination,
        "bilateral σc = 5, r = 0.11, t = 1",
        0.54,
        70.1,
    ),
    paper(
        "vignetting",
        Method::Variation,
        "bilateral σc = 5, r = 0.01, t = 0.25",
        0.54,
        10.3,
    ),
    paper(
        "vignetting",
        Method::Batch,
        "bilateral σc = 5, r = 0.11, t = 0.25",
        0.532,
        44.1,
    ),
];

/// The three filters the paper compared; the median is ours.
const PAPER_FILTERS: [Filter; 3] = [Filter::Mean, Filter::Gaussian, Filter::Bilateral];

fn family(noise: &str) -> &str {
    noise.split_whitespace().next().unwrap_or("")
}

/// The filter the paper's Table 1 uses for a noise.
fn paper_filter(noise: &str) -> Filter {
    if family(noise) == "gaussian" {
        Filter::Gaussian
    } else {
        Filter::Bilateral
    }
}

fn paper_row(noise: &str, method: Method) -> Option<&'static PaperRow> {
    PAPER_TABLE_1
        .iter()
        .find(|p| p.family == family(noise) && p.method == method)
}

/// The paper's settings: its three filters, σc = 5.
fn at_paper_settings(c: &Config) -> bool {
    PAPER_FILTERS.contains(&c.filter) && c.sigma_c == PAPER_SIGMA_C
}

/// The configuration with the best UQI among `rows` (seed 1), the mean over
/// the scenes they cover.
fn best<'a>(rows: impl Iterator<Item = &'a Row>) -> Option<Config> {
    let mut by: BTreeMap<String, (Config, f64, usize)> = BTreeMap::new();
    for r in rows.filter(|r| r.setting.seed == SWEEP_SEED) {
        let e = by
            .entry(r.config.describe())
            .or_insert((r.config.clone(), 0.0, 0));
        e.1 += r.uqi;
        e.2 += 1;
    }
    by.into_values()
        .max_by(|a, b| (a.1 / a.2 as f64).total_cmp(&(b.1 / b.2 as f64)))
        .map(|e| e.0)
}

/// The configurations the report shows, chosen from the sweep.
pub struct Selection {
    /// Table 1: (noise, method) → best at the paper's settings, pooled over scenes.
    paper: BTreeMap<(String, Method), Config>,
    /// (scene, noise, method) → best at the paper's settings on that scene.
    per_scene: BTreeMap<(String, String, Method), Config>,
    /// (noise, method) → best over everything swept.
    beyond: BTreeMap<(String, Method), Config>,
    radii: Vec<f64>,
    first_noise: String,
}

impl Selection {
    /// Chosen from the rows of `axes`' scenes only (a results file may hold others).
    pub fn of(rows: &[Row], axes: &Axes) -> Selection {
        let rows: Vec<&Row> = rows
            .iter()
            .filter(|r| axes.scenes.contains(&r.setting.scene))
            .collect();
        let mut s = Selection {
            paper: BTreeMap::new(),
            per_scene: BTreeMap::new(),
            beyond: BTreeMap::new(),
            radii: axes.radii.clone(),
            first_noise: axes.noises.first().cloned().unwrap_or_default(),
        };
        for noise in &axes.noises {
            for &method in Method::ALL {
                let of = |r: &&Row| &r.setting.noise == noise && r.config.method == method;
                let paper = |r: &&Row| {
                    of(r) && at_paper_settings(&r.config) && r.config.filter == paper_filter(noise)
                };
                if let Some(c) = best(rows.iter().copied().filter(paper)) {
                    s.paper.insert((noise.clone(), method), c);
                }
                if let Some(c) = best(rows.iter().copied().filter(of)) {
                    s.beyond.insert((noise.clone(), method), c);
                }
                for scene in &axes.scenes {
                    if let Some(c) = best(
                        rows.iter()
                            .copied()
                            .filter(|r| paper(r) && &r.setting.scene == scene),
                    ) {
                        s.per_scene
                            .insert((scene.clone(), noise.clone(), method), c);
                    }
                }
            }
        }
        s
    }

    /// Every configuration reported for a scene and noise (re-run with each seed):
    /// Table 1's, the scene's own best, the best beyond the paper, and the
    /// original method at every radius with each of the paper's filters.
    pub fn configs(&self, scene: &str, noise: &str) -> Vec<Config> {
        let mut all: BTreeMap<String, Config> = BTreeMap::new();
        for &method in Method::ALL {
            let key = (noise.to_string(), method);
            let own = (scene.to_string(), noise.to_string(), method);
            for c in [
                self.paper.get(&key),
                self.beyond.get(&key),
                self.per_scene.get(&own),
            ]
            .into_iter()
            .flatten()
            {
                all.insert(format!("{} {}", c.method, c.describe()), c.clone());
            }
        }
        for filter in PAPER_FILTERS {
            for &radius in &self.radii {
                let c = Config {
                    filter,
                    sigma_c: PAPER_SIGMA_C,
                    method: Method::Original,
                    radius,
                    threshold: None,
                };
                all.insert(format!("{} {}", c.method, c.describe()), c);
            }
        }
        all.into_values().collect()
    }

    /// The configurations timed for a noise: Table 1's, and for the first
    /// noise the discrimination at t = 5 with the Gaussian filter at r ≥ 0.05
    /// (the paper's "2× faster" claim).
    pub fn timed(&self, noise: &str) -> Vec<Config> {
        let mut all: Vec<Config> = Method::ALL
            .iter()
            .filter_map(|&m| self.paper.get(&(noise.to_string(), m)).cloned())
            .collect();
        if noise == self.first_noise {
            for &radius in self.radii.iter().filter(|&&r| r >= 0.05) {
                let c = Config {
                    filter: Filter::Gaussian,
                    sigma_c: PAPER_SIGMA_C,
                    method: Method::Discrimination,
                    radius,
                    threshold: Some(5.0),
                };
                if !all.contains(&c) {
                    all.push(c);
                }
            }
        }
        all
    }
}

/// The rows' view the tables read.
struct Data<'a> {
    rows: &'a [Row],
    timings: &'a [Timing],
    axes: &'a Axes,
}

/// UQI of a configuration: mean and sd over seeds, of the mean over `scenes`.
struct Score {
    uqi: (f64, f64),
    windowed: Option<f64>,
    noisy: f64,
    noisy_windowed: Option<f64>,
    smoothed: f64,
    seeds: usize,
}

impl Data<'_> {
    fn score(&self, scenes: &[String], noise: &str, config: &Config) -> Option<Score> {
        let rows: Vec<&Row> = self
            .rows
            .iter()
            .filter(|r| {
                r.setting.noise == noise && scenes.contains(&r.setting.scene) && &r.config == config
            })
            .collect();
        let mut per_seed: BTreeMap<u64, Vec<&Row>> = BTreeMap::new();
        for r in &rows {
            per_seed.entry(r.setting.seed).or_default().push(r);
        }
        // A seed counts when every scene has it.
        let complete: Vec<Vec<&Row>> = per_seed
            .into_values()
            .filter(|v| v.len() == scenes.len())
            .collect();
        if complete.is_empty() {
            return None;
        }
        let mean = |v: &Vec<&Row>, f: &dyn Fn(&Row) -> f64| {
            v.iter().map(|r| f(r)).sum::<f64>() / v.len() as f64
        };
        let uqis: Vec<f64> = complete.iter().map(|v| mean(v, &|r| r.uqi)).collect();
        let all: Vec<&Row> = complete.iter().flatten().copied().collect();
        let optional = |f: &dyn Fn(&Row) -> Option<f64>| {
            let v: Vec<f64> = all.iter().filter_map(|r| f(r)).collect();
            (v.len() == all.len()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        Some(Score {
            uqi: mean_sd(&uqis),
            windowed: optional(&|r| r.uqi_windowed),
            noisy: all.iter().map(|r| r.uqi_noisy).sum::<f64>() / all.len() as f64,
            noisy_windowed: optional(&|r| r.uqi_windowed_noisy),
            smoothed: all.iter().map(|r| r.smoothed).sum::<f64>() / all.len() as f64,
            seeds: uqis.len(),
        })
    }

    /// Median time, median original time at the same filter and radius, runs.
    fn time(&self, noise: &str, config: &Config, variant: Variant) -> Option<(f64, f64, usize)> {
        let t: Vec<&Timing> = self
            .timings
            .iter()
            .filter(|t| t.setting.noise == noise && &t.config == config && t.variant == variant)
            .collect();
        if t.is_empty() {
            return None;
        }
        let times: Vec<f64> = t.iter().map(|t| t.time_ms).collect();
        let originals: Vec<f64> = t.iter().map(|t| t.original_ms).collect();
        Some((median(&times), median(&originals), t.len()))
    }
}

fn pm((mean, sd): (f64, f64), seeds: usize) -> String {
    if seeds > 1 {
        format!("{} ± {}", fmt(mean, 4), fmt(sd, 4))
    } else {
        fmt(mean, 4)
    }
}

fn opt4(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| fmt(v, 4))
}

pub fn write_report(
    out: &Path,
    rows: &[Row],
    timings: &[Timing],
    axes: &Axes,
    elapsed_s: f64,
    resumed: usize,
) -> Result<()> {
    let selection = Selection::of(rows, axes);
    let data = Data {
        rows,
        timings,
        axes,
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# colorsmooth experiment{}\n",
        if axes.quick { " (quick)" } else { "" }
    );
    let seeds: BTreeSet<u64> = rows.iter().map(|r| r.setting.seed).collect();
    let _ = writeln!(
        md,
        "Scenes {} (synthetic ones at {}, with depth noise), {} runs in `results.csv` (the sweep at noise seed {SWEEP_SEED}; the reported configurations also at seeds {:?}), {} timed runs in `timings.csv`. This invocation took {elapsed_s:.0} s ({resumed} sweep groups resumed from an earlier run).\n",
        axes.scenes.join(", "),
        axes.size,
        rows.len(),
        seeds,
        timings.len(),
    );
    let timing = if axes.runs == 0 {
        "No timings in this run (`--runs 0`).".to_string()
    } else {
        format!(
            "Times are medians of {} runs on one thread on the {} scene; each run of a method is followed by a run of the original method at the same filter and radius, and **every ratio is method time / original time**.",
            axes.runs,
            axes.scenes.first().map_or("", String::as_str)
        )
    };
    let _ = writeln!(
        md,
        "UQI is the global index of SPEC §8 (the paper's eq. 3–6), UQI_w the windowed one (8×8 windows, Wang & Bovik 2002; organized clouds only). ± is the sample standard deviation over the noise seeds. {timing}\n"
    );
    table_1(&mut md, &data, &selection);
    per_scene(&mut md, &data, &selection);
    beyond(&mut md, &data, &selection);
    windowed_range(&mut md, &data, &selection);
    let _ = writeln!(md, "## The paper's claims, one verdict each\n");
    claims(&mut md, &data, &selection);
    let _ = writeln!(md, "## Figures\n");
    plots(out, &mut md, &data, &selection)?;
    let path = out.join("report.md");
    std::fs::write(&path, md).map_err(io(&path))
}

fn table_1(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    let _ = writeln!(
        md,
        "## Table 1 at the paper's settings\n\nPer noise the paper's filter (Gaussian for Gaussian noise, bilateral for the others) at σc = {PAPER_SIGMA_C}; per method the radius and threshold with the best UQI, pooled over the scenes (mean). \"× original\" is the time over the original method's at the same filter and radius; \"× original row\" over the original row of the same noise, which is how the paper's own ratio must be read (its rows use different radii).\n"
    );
    let _ = writeln!(
        md,
        "| noise | method | configuration | UQI | UQI_w | noisy UQI / UQI_w | the paper | UQI ours / paper | time ms | × original | × original row | paper: s, × original row |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for noise in &axes.noises {
        let original_row = selection
            .paper
            .get(&(noise.clone(), Method::Original))
            .and_then(|c| data.time(noise, c, Variant::Ours))
            .map(|t| t.0);
        for &method in Method::ALL {
            let Some(config) = selection.paper.get(&(noise.clone(), method)) else {
                continue;
            };
            let Some(score) = data.score(&axes.scenes, noise, config) else {
                continue;
            };
            let paper = paper_row(noise, method);
            let time = data.time(noise, config, Variant::Ours);
            let paper_original = paper_row(noise, Method::Original).map(|p| p.seconds);
            let _ = writeln!(
                md,
                "| {noise} | {method} | {} | {} | {} | {} / {} | {} | {} | {} | {} | {} | {} |",
                config.describe(),
                pm(score.uqi, score.seeds),
                opt4(score.windowed),
                fmt(score.noisy, 4),
                opt4(score.noisy_windowed),
                paper.map_or("–".into(), |p| format!("{}, UQI {}", p.config, p.uqi)),
                paper.map_or("–".into(), |p| fmt(score.uqi.0 / p.uqi, 2)),
                time.map_or("–".into(), |t| fmt(t.0, 0)),
                time.map_or("–".into(), |t| fmt(t.0 / t.1, 2)),
                time.zip(original_row)
                    .map_or("–".into(), |(t, o)| fmt(t.0 / o, 2)),
                paper
                    .zip(paper_original)
                    .map_or("–".into(), |(p, o)| format!(
                        "{} s, {}",
                        p.seconds,
                        fmt(p.seconds / o, 2)
                    )),
            );
        }
    }
    let _ = writeln!(
        md,
        "\nA threshold of 8 bits is above every entropy, so the discrimination and variation methods there equal the original (flagged \"= original\").\n"
    );
}

fn per_scene(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    let _ = writeln!(
        md,
        "## Per scene, at the paper's settings\n\nEach scene's own best configuration per method; UQI mean ± sd over the noise seeds.\n"
    );
    for scene in &axes.scenes {
        let _ = writeln!(
            md,
            "### {scene}\n\n| noise | method | configuration | UQI | UQI_w | noisy UQI | smoothed |\n|---|---|---|---|---|---|---|"
        );
        for noise in &axes.noises {
            for &method in Method::ALL {
                let key = (scene.clone(), noise.clone(), method);
                let Some(config) = selection.per_scene.get(&key) else {
                    continue;
                };
                let Some(score) = data.score(std::slice::from_ref(scene), noise, config) else {
                    continue;
                };
                let _ = writeln!(
                    md,
                    "| {noise} | {method} | {} | {} | {} | {} | {:.0} % |",
                    config.describe(),
                    pm(score.uqi, score.seeds),
                    opt4(score.windowed),
                    fmt(score.noisy, 4),
                    100.0 * score.smoothed
                );
            }
        }
        let _ = writeln!(md);
    }
}

fn beyond(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    if data.rows.iter().all(|r| at_paper_settings(&r.config)) {
        return;
    }
    let _ = writeln!(
        md,
        "## Beyond the paper: the best over everything swept\n\nAll filters (the median included) and σc ∈ {{1, 5, 10, 20}}, pooled over the scenes. Not the paper's settings: this is what colorsmooth offers.\n\n| noise | method | best configuration | UQI | UQI_w | gain over Table 1 |\n|---|---|---|---|---|---|"
    );
    for noise in &axes.noises {
        for &method in Method::ALL {
            let key = (noise.clone(), method);
            let (Some(config), Some(paper)) =
                (selection.beyond.get(&key), selection.paper.get(&key))
            else {
                continue;
            };
            let (Some(score), Some(base)) = (
                data.score(&axes.scenes, noise, config),
                data.score(&axes.scenes, noise, paper),
            ) else {
                continue;
            };
            let _ = writeln!(
                md,
                "| {noise} | {method} | {} | {} | {} | {:+.4} |",
                config.describe(),
                pm(score.uqi, score.seeds),
                opt4(score.windowed),
                score.uqi.0 - base.uqi.0
            );
        }
    }
    let _ = writeln!(md);
}

/// Does the windowed UQI explain the paper's low values? Per noise, the
/// paper's four values beside our global and windowed UQI of Table 1's rows.
fn windowed_range(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    let range = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if v.is_empty() {
            "–".to_string()
        } else if fmt(lo, 2) == fmt(hi, 2) {
            fmt(lo, 2)
        } else {
            format!("{}–{}", fmt(lo, 2), fmt(hi, 2))
        }
    };
    let mut lines = Vec::new();
    for noise in &axes.noises {
        let (mut global, mut windowed, mut input) = (Vec::new(), Vec::new(), Vec::new());
        for &method in Method::ALL {
            let Some(config) = selection.paper.get(&(noise.clone(), method)) else {
                continue;
            };
            if let Some(s) = data.score(&axes.scenes, noise, config) {
                global.push(s.uqi.0);
                windowed.extend(s.windowed);
                input.extend(s.noisy_windowed);
            }
        }
        let paper: Vec<f64> = PAPER_TABLE_1
            .iter()
            .filter(|p| p.family == family(noise))
            .map(|p| p.uqi)
            .collect();
        lines.push(format!(
            "| {noise} | {} | {} | {} | {} |",
            range(&paper),
            range(&global),
            range(&windowed),
            range(&input)
        ));
    }
    let _ = writeln!(
        md,
        "## Does the windowed UQI explain the paper's values?\n\nThe paper's Table 1 reports UQI 0.36–0.69. Per noise, its four methods' values beside ours for Table 1's rows (the four methods, pooled over the scenes):\n\n| noise | the paper | our UQI | our UQI_w | UQI_w of the noisy input |\n|---|---|---|---|---|\n{}\n\nA window on a uniform surface has a clean variance near 0, so its Q is near 0 whatever the filter does (the covariance with a near-constant is near 0): the windowed index scores mostly how much of the scene is textured, and rewards the filter only on textured windows. The paper does not say which form it used.\n",
        lines.join("\n")
    );
}

/// Best radius and its UQI (mean over seeds) per paper filter, original method.
fn filter_peaks(data: &Data, scene: &str, noise: &str) -> Vec<(Filter, f64, f64)> {
    PAPER_FILTERS
        .iter()
        .filter_map(|&filter| {
            data.axes
                .radii
                .iter()
                .filter_map(|&radius| {
                    let c = Config {
                        filter,
                        sigma_c: PAPER_SIGMA_C,
                        method: Method::Original,
                        radius,
                        threshold: None,
                    };
                    let s = data.score(&[scene.to_string()], noise, &c)?;
                    Some((filter, radius, s.uqi.0))
                })
                .max_by(|a, b| a.2.total_cmp(&b.2))
        })
        .collect()
}

fn claims(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    // 1–3: the best filter per noise, per scene and noise level.
    for (fam, want, claim) in [
        (
            "gaussian",
            Filter::Gaussian,
            "The Gaussian filter is the best for Gaussian noise",
        ),
        (
            "salt-pepper",
            Filter::Bilateral,
            "The bilateral filter is the best for salt-and-pepper noise",
        ),
        (
            "vignetting",
            Filter::Bilateral,
            "The bilateral filter is the best for vignetting",
        ),
    ] {
        let mut cases = Vec::new();
        for noise in axes.noises.iter().filter(|n| family(n) == fam) {
            for scene in &axes.scenes {
                let peaks = filter_peaks(data, scene, noise);
                if let Some(top) = peaks.iter().max_by(|a, b| a.2.total_cmp(&b.2)) {
                    let list: Vec<String> = peaks
                        .iter()
                        .map(|(f, r, u)| format!("{f} {} (r = {r})", fmt(*u, 4)))
                        .collect();
                    cases.push((
                        top.0 == want,
                        format!("{scene}, {noise}: {}", list.join(", ")),
                    ));
                }
            }
        }
        write_claim(
            md,
            claim,
            &format!(
                "original method, σc = {PAPER_SIGMA_C}, each filter at its best radius, mean over seeds"
            ),
            &cases,
        );
    }
    // 4: UQI against the radius.
    let mut cases = Vec::new();
    for noise in &axes.noises {
        for scene in &axes.scenes {
            let peaks = filter_peaks(data, scene, noise);
            let want = if family(noise) == "gaussian" {
                0.03
            } else {
                axes.radii[0]
            };
            for (f, r, _) in peaks {
                cases.push((r == want, format!("{scene}, {noise}, {f}: best r = {r}")));
            }
        }
    }
    write_claim(
        md,
        "UQI peaks at r = 0.03 for Gaussian noise and falls with the radius for salt-and-pepper noise and vignetting",
        "original method, each filter's best radius, mean over seeds",
        &cases,
    );
    // 5: discrimination at t = 5.
    let noise = &selection.first_noise;
    let mut cases = Vec::new();
    for c in selection.timed(noise).iter().filter(|c| {
        c.method == Method::Discrimination
            && c.threshold == Some(5.0)
            && c.filter == Filter::Gaussian
    }) {
        let (Some(t), Some(s)) = (
            data.time(noise, c, Variant::Ours),
            data.score(&axes.scenes[..1.min(axes.scenes.len())], noise, c),
        ) else {
            continue;
        };
        let ratio = t.0 / t.1;
        cases.push((
            (0.33..=0.67).contains(&ratio) && (0.25..=0.75).contains(&s.smoothed),
            format!(
                "r = {}: × {} of the original's time, {:.0} % smoothed",
                c.radius,
                fmt(ratio, 2),
                100.0 * s.smoothed
            ),
        ));
    }
    write_claim(
        md,
        "Discrimination at t = 5 takes about half the original's time and smooths about half of the points",
        &format!(
            "Gaussian filter, {noise}, {}; holds when the time ratio is 0.33–0.67 and 25–75 % are smoothed",
            axes.scenes.first().map_or("", String::as_str)
        ),
        &cases,
    );
    // 6: variation has the best UQI; 7: at 3–4× the time; 8: batch close at less time; 9: entropy methods beat the original.
    let (mut best_v, mut slow, mut batch, mut beat) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for noise in &axes.noises {
        let score = |m: Method| {
            let c = selection.paper.get(&(noise.clone(), m))?;
            Some((c, data.score(&axes.scenes, noise, c)?))
        };
        let scores: Vec<(Method, f64)> = Method::ALL
            .iter()
            .filter_map(|&m| Some((m, score(m)?.1.uqi.0)))
            .collect();
        if let Some(top) = scores.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
            let list: Vec<String> = scores
                .iter()
                .map(|(m, u)| format!("{m} {}", fmt(*u, 4)))
                .collect();
            best_v.push((
                top.0 == Method::Variation,
                format!("{noise}: {}", list.join(", ")),
            ));
            let original = scores.iter().find(|s| s.0 == Method::Original).map(|s| s.1);
            if let Some(o) = original {
                for (m, u) in scores.iter().filter(|s| s.0 != Method::Original) {
                    beat.push((*u > o + 1e-4, format!("{noise}, {m}: {:+.4}", u - o)));
                }
            }
        }
        if let (Some((vc, vs)), Some((bc, bs))) = (score(Method::Variation), score(Method::Batch)) {
            let ours = data.time(noise, vc, Variant::Ours);
            let naive = data.time(noise, vc, Variant::Naive);
            if let (Some(o), Some(n)) = (ours, naive) {
                let (ro, rn) = (o.0 / o.1, n.0 / n.1);
                slow.push((
                    (2.5..=5.0).contains(&rn),
                    format!(
                        "{noise} ({}): as the paper describes it × {}, ours × {}",
                        vc.describe(),
                        fmt(rn, 2),
                        fmt(ro, 2)
                    ),
                ));
            }
            let bt = data.time(noise, bc, Variant::Ours);
            if let (Some(b), Some(v)) = (bt, ours) {
                let (rb, rv) = (b.0 / b.1, v.0 / v.1);
                batch.push((
                    (vs.uqi.0 - bs.uqi.0).abs() <= 0.005 && rb < rv,
                    format!(
                        "{noise}: UQI batch {} vs variation {}, time × {} vs × {}",
                        fmt(bs.uqi.0, 4),
                        fmt(vs.uqi.0, 4),
                        fmt(rb, 2),
                        fmt(rv, 2)
                    ),
                ));
            }
        }
    }
    write_claim(
        md,
        "Variation gives the best UQI of the four methods",
        "Table 1's configurations, pooled over scenes, mean over seeds",
        &best_v,
    );
    write_claim(
        md,
        "Variation is 3–4× slower than the original",
        "Table 1's variation configuration, time over the original's at the same filter and radius; holds when the paper's algorithm (a query per radius) is 2.5–5× the original",
        &slow,
    );
    write_claim(
        md,
        "Batch comes close to variation's UQI in less time",
        "Table 1's configurations; holds when the UQI is within 0.005 and batch's time ratio is below variation's",
        &batch,
    );
    write_claim(
        md,
        "The entropy methods improve on the original method",
        "Table 1's configurations; holds when the method's UQI exceeds the original's by more than 0.0001",
        &beat,
    );
    let _ = writeln!(md);
}

fn plots(out: &Path, md: &mut String, data: &Data, selection: &Selection) -> Result<()> {
    let axes = data.axes;
    let mut figure =
        |name: String, title: &str, x: &str, y: &str, series: Vec<Series>| -> Result<()> {
            if series.iter().all(|s| s.points.is_empty()) {
                return Ok(());
            }
            chart(&out.join("plots").join(&name), title, x, y, series)?;
            let _ = writeln!(md, "![{title}](plots/{name})\n");
            Ok(())
        };
    for (k, noise) in axes.noises.iter().enumerate() {
        // UQI against the radius, per filter, with the seeds' spread.
        let series = PAPER_FILTERS
            .iter()
            .map(|&filter| {
                let mut s = Series::new(filter.to_string(), Vec::new());
                for &radius in &axes.radii {
                    let c = Config {
                        filter,
                        sigma_c: PAPER_SIGMA_C,
                        method: Method::Original,
                        radius,
                        threshold: None,
                    };
                    if let Some(score) = data.score(&axes.scenes, noise, &c) {
                        s.points.push((radius, score.uqi.0));
                        s.errors.push(score.uqi.1);
                    }
                }
                s
            })
            .collect();
        figure(
            format!("uqi_radius_{k}.svg"),
            &format!("UQI vs radius, original method, σc = 5, {noise} (mean ± sd over seeds)"),
            "radius (m)",
            "UQI",
            series,
        )?;
        // UQI against the threshold at Table 1's filter and radius per method.
        let series = [Method::Discrimination, Method::Variation, Method::Batch]
            .iter()
            .filter_map(|&method| {
                let best = selection.paper.get(&(noise.clone(), method))?;
                let mut by_t: BTreeMap<String, (f64, Vec<f64>)> = BTreeMap::new();
                for r in data.rows.iter().filter(|r| {
                    r.setting.noise == *noise
                        && r.setting.seed == SWEEP_SEED
                        && r.config.method == method
                        && r.config.filter == best.filter
                        && r.config.sigma_c == best.sigma_c
                        && r.config.radius == best.radius
                }) {
                    let t = r.config.threshold.unwrap_or(0.0);
                    by_t.entry(format!("{t:08.3}"))
                        .or_insert((t, Vec::new()))
                        .1
                        .push(r.uqi);
                }
                let points = by_t
                    .into_values()
                    .map(|(t, v)| (t, v.iter().sum::<f64>() / v.len() as f64))
                    .collect();
                Some(Series::new(
                    format!("{method}, r = {}", best.radius),
                    points,
                ))
            })
            .collect();
        figure(
            format!("uqi_threshold_{k}.svg"),
            &format!("UQI vs threshold at Table 1's filter and radius, {noise}"),
            "entropy threshold (bits)",
            "UQI",
            series,
        )?;
    }
    // Fraction smoothed against the threshold (discrimination, Gaussian filter).
    let noise = &selection.first_noise;
    let series = axes
        .radii
        .iter()
        .map(|&radius| {
            let points = data
                .rows
                .iter()
                .filter(|r| {
                    r.setting.noise == *noise
                        && r.setting.seed == SWEEP_SEED
                        && r.setting.scene == axes.scenes[0]
                        && r.config.method == Method::Discrimination
                        && r.config.filter == Filter::Gaussian
                        && r.config.radius == radius
                })
                .map(|r| (r.config.threshold.unwrap_or(0.0), 100.0 * r.smoothed))
                .collect();
            Series::new(format!("r = {radius}"), points)
        })
        .collect();
    figure(
        "smoothed_threshold.svg".into(),
        &format!(
            "Points smoothed vs threshold, discrimination, Gaussian filter, {noise}, {}",
            axes.scenes[0]
        ),
        "entropy threshold (bits)",
        "% smoothed",
        series,
    )
}
