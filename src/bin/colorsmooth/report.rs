//! The experiment's report: a Table 1 like the paper's with its values beside
//! ours, each claim of the paper checked against our numbers, and the plots.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use colorsmooth::{Error, Result};

use crate::experiment::{Row, chart, fmt, mean_by};
use crate::plot::Series;

/// The paper's Table 1 (one synthetic Kinect scene, its own noise levels).
const PAPER_TABLE_1: &[(&str, &str, &str)] = &[
    (
        "gaussian",
        "original",
        "Gaussian, r = 0.03, UQI 0.36, 3.11 s",
    ),
    (
        "gaussian",
        "discrimination",
        "Gaussian, r = 0.03, t = 4.5, UQI 0.39, 3.10 s",
    ),
    (
        "gaussian",
        "variation",
        "Gaussian, r = 0.11, t = 4.5, UQI 0.56, 49.9 s",
    ),
    (
        "gaussian",
        "batch",
        "Gaussian, r = 0.11, t = 4, UQI 0.50, 17.1 s",
    ),
    (
        "salt-pepper",
        "original",
        "bilateral σc = 1, r = 0.01, UQI 0.64, 1.12 s",
    ),
    (
        "salt-pepper",
        "discrimination",
        "bilateral σc = 5, r = 0.01, t = 2, UQI 0.64, 2.1 s",
    ),
    (
        "salt-pepper",
        "variation",
        "bilateral σc = 5, r = 0.01, t = 0.25, UQI 0.69, 13.11 s",
    ),
    (
        "salt-pepper",
        "batch",
        "bilateral σc = 5, r = 0.01, t = 0.25, UQI 0.69, 12.1 s",
    ),
    (
        "vignetting",
        "original",
        "bilateral σc = 1, r = 0.11, UQI 0.53, 104.15 s",
    ),
    (
        "vignetting",
        "discrimination",
        "bilateral σc = 5, r = 0.11, t = 1, UQI 0.54, 70.1 s",
    ),
    (
        "vignetting",
        "variation",
        "bilateral σc = 5, r = 0.01, t = 0.25, UQI 0.54, 10.3 s",
    ),
    (
        "vignetting",
        "batch",
        "bilateral σc = 5, r = 0.11, t = 0.25, UQI 0.532, 44.1 s",
    ),
];

const METHODS: [&str; 4] = ["original", "discrimination", "variation", "batch"];

/// A configuration, scenes averaged out.
#[derive(Clone, Debug, PartialEq, PartialOrd)]
struct Config {
    filter: String,
    sigma_c: f64,
    radius: f64,
    threshold: Option<f64>,
}

impl Config {
    fn of(r: &Row) -> Config {
        Config {
            filter: r.filter.clone(),
            sigma_c: r.sigma_c,
            radius: r.radius,
            threshold: r.threshold,
        }
    }

    fn describe(&self) -> String {
        let mut s = self.filter.clone();
        if self.filter == "bilateral" {
            let _ = write!(s, " σc = {}", self.sigma_c);
        }
        let _ = write!(s, ", r = {}", self.radius);
        if let Some(t) = self.threshold {
            let _ = write!(s, ", t = {t}");
        }
        s
    }
}

fn key(r: &Row) -> String {
    format!(
        "{}|{}|{}|{}",
        r.filter,
        r.sigma_c,
        r.radius,
        r.threshold.map_or(-1.0, |t| t)
    )
}

/// A file-name form of a label: "gaussian σ=10" -> "gaussian_10".
fn slug(s: &str) -> String {
    let mapped: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                ' '
            }
        })
        .collect();
    mapped.split_whitespace().collect::<Vec<_>>().join("_")
}

/// Scene-averaged UQI, PSNR, fraction smoothed and time of every config of one (noise, method).
struct Summary {
    config: Config,
    uqi: f64,
    psnr: f64,
    smoothed: f64,
    time_ms: Option<f64>,
}

fn summaries(rows: &[Row], noise: &str, method: &str) -> Vec<Summary> {
    let sel: Vec<&Row> = rows
        .iter()
        .filter(|r| r.noise == noise && r.method == method)
        .collect();
    let uqi = mean_by(&sel, key, |r| Some(r.uqi));
    let psnr = mean_by(&sel, key, |r| Some(r.psnr).filter(|p| p.is_finite()));
    let smoothed = mean_by(&sel, key, |r| Some(r.smoothed));
    let time = mean_by(&sel, key, |r| r.time_ms);
    let mut configs: BTreeMap<String, Config> = BTreeMap::new();
    for r in &sel {
        configs.entry(key(r)).or_insert_with(|| Config::of(r));
    }
    configs
        .into_iter()
        .map(|(k, config)| Summary {
            config,
            uqi: uqi[&k],
            psnr: psnr.get(&k).copied().unwrap_or(f64::INFINITY),
            smoothed: smoothed[&k],
            time_ms: time.get(&k).copied(),
        })
        .collect()
}

fn best(s: &[Summary]) -> Option<&Summary> {
    s.iter().max_by(|a, b| a.uqi.total_cmp(&b.uqi))
}

/// Time of the entropy method at (filter, σc, r) timed at threshold t.
fn time_at(s: &[Summary], c: &Config, t: f64) -> Option<f64> {
    s.iter()
        .find(|x| {
            x.config.filter == c.filter
                && x.config.sigma_c == c.sigma_c
                && x.config.radius == c.radius
                && x.config.threshold == Some(t)
        })
        .and_then(|x| x.time_ms)
}

pub fn write_report(
    out: &Path,
    rows: &[Row],
    noises: &[String],
    elapsed_s: f64,
    resumed: usize,
    quick: bool,
) -> Result<()> {
    let mut md = String::new();
    let scenes: Vec<&str> = {
        let mut v: Vec<&str> = rows.iter().map(|r| r.scene.as_str()).collect();
        v.sort();
        v.dedup();
        v
    };
    let size = rows.first().map_or("", |r| r.size.as_str());
    let _ = writeln!(
        md,
        "# colorsmooth experiment{}\n",
        if quick { " (quick)" } else { "" }
    );
    let _ = writeln!(
        md,
        "Scenes {} at {size}, {} runs in `results.csv`; this invocation took {elapsed_s:.0} s ({resumed} groups resumed from an earlier run). UQI, PSNR and the fraction smoothed are means over the scenes; times are one thread of this machine's rayon pool (all cores), entropy methods timed alone at t = 4 and 5.\n",
        scenes.join(", "),
        rows.len()
    );
    // Table 1.
    let _ = writeln!(
        md,
        "## Table 1: the best configuration of each method, by UQI\n"
    );
    let _ = writeln!(
        md,
        "| noise | method | ours: best configuration | UQI | PSNR dB | UQI of the noisy input | time ms | smoothed | the paper |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    let mut all: BTreeMap<(String, String), Vec<Summary>> = BTreeMap::new();
    for noise in noises {
        let noisy_uqi = mean_by(
            &rows
                .iter()
                .filter(|r| &r.noise == noise)
                .collect::<Vec<_>>(),
            |_| 0,
            |r| Some(r.uqi_noisy),
        );
        for method in METHODS {
            let s = summaries(rows, noise, method);
            if let Some(b) = best(&s) {
                let time = b.time_ms.or_else(|| {
                    time_at(
                        &s,
                        &Config {
                            threshold: Some(4.0),
                            ..b.config.clone()
                        },
                        4.0,
                    )
                });
                let family = noise.split_whitespace().next().unwrap_or("");
                let paper = PAPER_TABLE_1
                    .iter()
                    .find(|p| p.0 == family && p.1 == method)
                    .map_or("", |p| p.2);
                let _ = writeln!(
                    md,
                    "| {noise} | {method} | {} | {} | {} | {} | {}{} | {:.0} % | {paper} |",
                    b.config.describe(),
                    fmt(b.uqi, 4),
                    fmt(b.psnr, 2),
                    fmt(noisy_uqi.get(&0).copied().unwrap_or(f64::NAN), 4),
                    time.map_or("–".into(), |t| fmt(t, 1)),
                    if b.time_ms.is_none() && time.is_some() {
                        " (t = 4)"
                    } else {
                        ""
                    },
                    100.0 * b.smoothed
                );
            }
            all.insert((noise.clone(), method.to_string()), s);
        }
    }
    let _ = writeln!(
        md,
        "\nThe paper's UQI values (0.36–0.69) are far below ours (0.9+): its Table 1 does not give its noise levels, and UQI depends strongly on them and on the scene's contrast; compare the rankings, not the values.\n"
    );
    // Claims.
    let _ = writeln!(md, "## The paper's claims against our numbers\n");
    claims(&mut md, noises, &all);
    // Plots.
    let _ = writeln!(md, "## Figures\n");
    plots(out, &mut md, noises, &all)?;
    let path = out.join("report.md");
    std::fs::write(&path, md).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The paper compared these three; the median is ours.
const PAPER_FILTERS: [&str; 3] = ["mean", "gaussian", "bilateral"];

/// The best of the paper's filters (original method) for a noise: filter, radius, UQI.
fn best_filter(
    all: &BTreeMap<(String, String), Vec<Summary>>,
    noise: &str,
) -> Option<(String, f64, f64)> {
    let s = all.get(&(noise.to_string(), "original".to_string()))?;
    let b = s
        .iter()
        .filter(|x| PAPER_FILTERS.contains(&x.config.filter.as_str()))
        .max_by(|a, b| a.uqi.total_cmp(&b.uqi))?;
    Some((b.config.filter.clone(), b.config.radius, b.uqi))
}

fn claims(md: &mut String, noises: &[String], all: &BTreeMap<(String, String), Vec<Summary>>) {
    let verdict = |ok: bool| {
        if ok {
            "**confirmed**"
        } else {
            "**not confirmed**"
        }
    };
    // 1, 2: best filters.
    for (family, want) in [
        ("gaussian", "gaussian"),
        ("salt-pepper", "bilateral"),
        ("vignetting", "bilateral"),
    ] {
        for noise in noises.iter().filter(|n| n.starts_with(family)) {
            if let Some((filter, r, uqi)) = best_filter(all, noise) {
                let others: Vec<String> = ["mean", "gaussian", "bilateral", "median"]
                    .iter()
                    .filter_map(|f| {
                        let s = all.get(&(noise.clone(), "original".into()))?;
                        let b = s
                            .iter()
                            .filter(|x| x.config.filter == *f)
                            .max_by(|a, b| a.uqi.total_cmp(&b.uqi))?;
                        Some(format!("{f} {}", fmt(b.uqi, 4)))
                    })
                    .collect();
                let _ = writeln!(
                    md,
                    "- *The {want} filter is best for {family} noise* ({noise}, original method): of the paper's three filters the best is {filter} at r = {r} (UQI {}); best per filter (the median is ours, not the paper's): {}. {}",
                    fmt(uqi, 4),
                    others.join(", "),
                    verdict(filter == want)
                );
            }
        }
    }
    // 3: discrimination at t = 5.
    if let Some(noise) = noises.first() {
        let (o, d) = (
            &all[&(noise.clone(), "original".into())],
            &all[&(noise.clone(), "discrimination".into())],
        );
        let mut lines = Vec::new();
        for x in o
            .iter()
            .filter(|x| x.config.radius >= 0.05 && x.config.filter == "gaussian")
        {
            let c5 = Config {
                threshold: Some(5.0),
                ..x.config.clone()
            };
            if let (Some(t0), Some(t5), Some(s5)) = (
                x.time_ms,
                time_at(d, &c5, 5.0),
                d.iter().find(|y| y.config == c5).map(|y| y.smoothed),
            ) {
                lines.push((x.config.radius, t0 / t5, s5));
            }
        }
        if !lines.is_empty() {
            let text: Vec<String> = lines
                .iter()
                .map(|(r, speed, s)| {
                    format!(
                        "r = {r}: {}× faster, {:.0} % smoothed",
                        fmt(*speed, 2),
                        100.0 * s
                    )
                })
                .collect();
            let ok = lines
                .iter()
                .all(|(_, speed, s)| *speed > 1.5 && (0.25..0.75).contains(s));
            let _ = writeln!(
                md,
                "- *Discrimination is about 2× faster at threshold 5, smoothing about half the points* ({noise}, Gaussian filter): {}. {}",
                text.join("; "),
                verdict(ok)
            );
        }
    }
    // 4, 5: variation and batch.
    for noise in noises {
        let get = |m: &str| all.get(&(noise.clone(), m.to_string()));
        let (Some(o), Some(v), Some(b)) = (get("original"), get("variation"), get("batch")) else {
            continue;
        };
        let (Some(bo), Some(bv), Some(bb)) = (best(o), best(v), best(b)) else {
            continue;
        };
        let ratio = |s: &[Summary], m: &Summary| -> Option<f64> {
            let t = m.time_ms.or_else(|| {
                time_at(
                    s,
                    &Config {
                        threshold: Some(4.0),
                        ..m.config.clone()
                    },
                    4.0,
                )
            })?;
            let base = o
                .iter()
                .find(|x| {
                    x.config.filter == m.config.filter
                        && x.config.sigma_c == m.config.sigma_c
                        && x.config.radius == m.config.radius
                })?
                .time_ms?;
            Some(t / base)
        };
        let best_overall = [("original", bo), ("variation", bv), ("batch", bb)]
            .into_iter()
            .chain(
                get("discrimination")
                    .and_then(|d| best(d))
                    .map(|d| ("discrimination", d)),
            )
            .max_by(|a, b| a.1.uqi.total_cmp(&b.1.uqi))
            .map(|x| x.0)
            .unwrap_or("");
        let rv = ratio(v, bv);
        let _ = writeln!(
            md,
            "- *Variation is 3–4× slower than the original, with the best UQI* ({noise}): its best UQI {} vs original {} (best method overall: {best_overall}); time {}× the original's at the same filter and radius. {}",
            fmt(bv.uqi, 4),
            fmt(bo.uqi, 4),
            rv.map_or("–".into(), |r| fmt(r, 2)),
            verdict(best_overall == "variation" && rv.is_some_and(|r| (2.5..=5.0).contains(&r)))
        );
        let rb = ratio(b, bb);
        let _ = writeln!(
            md,
            "- *Batch is close to variation's UQI at much less time* ({noise}): batch {} vs variation {}; batch time {}× the original's. {}",
            fmt(bb.uqi, 4),
            fmt(bv.uqi, 4),
            rb.map_or("–".into(), |r| fmt(r, 2)),
            verdict(
                (bv.uqi - bb.uqi).abs() < 0.01 && rb.is_some_and(|r| rv.is_some_and(|v| r < v))
            )
        );
    }
    // 6: UQI against radius.
    for noise in noises {
        let Some(o) = all.get(&(noise.clone(), "original".into())) else {
            continue;
        };
        let mut peaks = Vec::new();
        for f in PAPER_FILTERS {
            if let Some(b) = o
                .iter()
                .filter(|x| x.config.filter == f)
                .max_by(|a, b| a.uqi.total_cmp(&b.uqi))
            {
                peaks.push(format!("{f} {}", b.config.radius));
            }
        }
        let expect = if noise.starts_with("gaussian") {
            "peaks at r = 0.03"
        } else {
            "falls with the radius (best at the smallest)"
        };
        let ok = peaks.iter().all(|p| {
            if noise.starts_with("gaussian") {
                p.ends_with(" 0.03")
            } else {
                p.ends_with(" 0.01")
            }
        });
        let _ = writeln!(
            md,
            "- *UQI {expect}* ({noise}, original): best radius per filter: {}. {}",
            peaks.join(", "),
            verdict(ok)
        );
    }
    let _ = writeln!(md);
}

fn plots(
    out: &Path,
    md: &mut String,
    noises: &[String],
    all: &BTreeMap<(String, String), Vec<Summary>>,
) -> Result<()> {
    let mut figure =
        |name: String, title: &str, x: &str, y: &str, series: Vec<Series>| -> Result<()> {
            if series.iter().all(|s| s.points.is_empty()) {
                return Ok(());
            }
            chart(&out.join("plots").join(&name), title, x, y, series)?;
            let _ = writeln!(md, "![{title}](plots/{name})\n");
            Ok(())
        };
    let by_filter = |s: &[Summary], value: &dyn Fn(&Summary) -> Option<f64>| -> Vec<Series> {
        let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for x in s {
            let name = if x.config.filter == "bilateral" {
                format!("bilateral σc={}", x.config.sigma_c)
            } else {
                x.config.filter.clone()
            };
            if let Some(v) = value(x) {
                lines.entry(name).or_default().push((x.config.radius, v));
            }
        }
        lines
            .into_iter()
            .map(|(name, points)| Series { name, points })
            .collect()
    };
    for noise in noises {
        let o = &all[&(noise.clone(), "original".into())];
        figure(
            format!("uqi_radius_{}.svg", slug(noise)),
            &format!("UQI vs radius, original method, {noise}"),
            "radius (m)",
            "UQI",
            by_filter(o, &|x| Some(x.uqi)),
        )?;
        let Some((filter, _, _)) = best_filter(all, noise) else {
            continue;
        };
        let sigma_c = best(o).map_or(5.0, |b| b.config.sigma_c);
        for method in ["discrimination", "variation", "batch"] {
            let s = &all[&(noise.clone(), method.to_string())];
            let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
            for x in s
                .iter()
                .filter(|x| x.config.filter == filter && x.config.sigma_c == sigma_c)
            {
                lines
                    .entry(format!("r = {}", x.config.radius))
                    .or_default()
                    .push((x.config.threshold.unwrap_or(0.0), x.uqi));
            }
            let series = lines
                .into_iter()
                .map(|(name, points)| Series { name, points })
                .collect();
            figure(
                format!("uqi_threshold_{}_{method}.svg", slug(noise)),
                &format!("UQI vs threshold, {method}, {filter}, {noise}"),
                "entropy threshold (bits)",
                "UQI",
                series,
            )?;
        }
    }
    if let Some(noise) = noises.first() {
        for method in ["discrimination", "variation", "batch"] {
            let s = &all[&(noise.clone(), method.to_string())];
            let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
            for x in s.iter().filter(|x| x.config.filter == "gaussian") {
                lines
                    .entry(format!("r = {}", x.config.radius))
                    .or_default()
                    .push((x.config.threshold.unwrap_or(0.0), 100.0 * x.smoothed));
            }
            let series = lines
                .into_iter()
                .map(|(name, points)| Series { name, points })
                .collect();
            figure(
                format!("smoothed_threshold_{method}.svg"),
                &format!("Points smoothed vs threshold, {method}, Gaussian filter, {noise}"),
                "entropy threshold (bits)",
                "% smoothed",
                series,
            )?;
        }
        for filter in ["mean", "gaussian", "bilateral", "median"] {
            let mut series = Vec::new();
            for method in METHODS {
                let s = &all[&(noise.clone(), method.to_string())];
                let points = s
                    .iter()
                    .filter(|x| {
                        x.config.filter == filter
                            && (filter != "bilateral" || x.config.sigma_c == 5.0)
                    })
                    .filter(|x| x.config.threshold.is_none() || x.config.threshold == Some(4.0))
                    .filter_map(|x| Some((x.config.radius, x.time_ms?)))
                    .collect();
                series.push(Series {
                    name: method.to_string(),
                    points,
                });
            }
            figure(
                format!("time_radius_{filter}.svg"),
                &format!("Time vs radius, {filter} filter (t = 4), {noise}"),
                "radius (m)",
                "time (ms)",
                series,
            )?;
        }
    }
    Ok(())
}
