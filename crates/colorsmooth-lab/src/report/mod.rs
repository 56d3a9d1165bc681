//! The experiment's report: which configurations it reports (so the runner
//! can re-seed and time exactly those), a Table 1 at the paper's own
//! settings with its values and ratios beside ours, per-scene tables, what
//! lies beyond the paper, one verdict per claim, and the plots.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

use colorsmooth::{Error, Filter, Method, Result};

use crate::plot::Series;
use crate::results::{
    Axes, Case, Config, Metric, PAPER_FILTERS, PAPER_SIGMA_C, Row, SCAN_SIZE, SWEEP_SEED, TieRole,
    TieTiming, Timing, Variant, chart, fmt, holds, mean_sd, median, quantile, run_key, verdict,
    write_claim,
};

mod claims;
mod paper;
mod plots;
mod selection;
mod tables;

use claims::*;
pub(crate) use paper::paper_filter;
use paper::*;
use plots::*;
pub use selection::{Choice, Degenerate, Selection, TieTimes, reported_draw};
use tables::*;

/// The rows' view the tables read.
pub(super) struct Data<'a> {
    pub(super) rows: &'a [Row],
    pub(super) timings: &'a [Timing],
    pub(super) axes: &'a Axes,
    /// The tie-timing campaign's floor (1 without one): two times within it
    /// of each other are as fast.
    pub(super) timing_floor: f64,
}

/// A configuration's scores over the reported draws (the selection draw
/// only when no other ran: `selection_only`).
pub(super) struct Score {
    /// Per metric: mean and sd over the draws of the mean over the scenes.
    values: [Option<(f64, f64)>; 2],
    /// Per metric: the lowest and highest scene (each its mean over the draws).
    scene_range: [Option<(f64, f64)>; 2],
    noisy: [Option<f64>; 2],
    pub(super) smoothed: f64,
    pub(super) draws: usize,
    pub(super) selection_only: bool,
}

impl Score {
    pub(super) fn get(&self, metric: Metric) -> Option<(f64, f64)> {
        self.values[metric as usize]
    }

    pub(super) fn mean(&self, metric: Metric) -> Option<f64> {
        self.get(metric).map(|v| v.0)
    }

    pub(super) fn noisy(&self, metric: Metric) -> Option<f64> {
        self.noisy[metric as usize]
    }

    /// "0.9884 ± 0.0001" (sd over the draws), "†" when only the selection draw ran.
    pub(super) fn show(&self, metric: Metric) -> String {
        match self.get(metric) {
            None => "–".into(),
            Some(v) => {
                let mark = if self.selection_only { " †" } else { "" };
                format!("{}{mark}", pm(v, self.draws))
            }
        }
    }

    /// The scenes' range, "0.9805–0.9941", when several scenes are pooled.
    pub(super) fn scenes(&self, metric: Metric) -> String {
        self.scene_range[metric as usize].map_or("–".into(), |(lo, hi)| {
            format!("{}–{}", fmt(lo, 4), fmt(hi, 4))
        })
    }
}

/// A timed configuration: the median time, and the median and quartiles of
/// its runs' ratios to the original run beside each.
pub(super) struct Timed {
    pub(super) ms: f64,
    pub(super) ratio: f64,
    pub(super) ratio_iqr: (f64, f64),
}

impl Timed {
    /// "2.06 (1.98–2.11)": the median of the paired ratios and its IQR.
    pub(super) fn show_ratio(&self) -> String {
        format!(
            "{} ({}–{})",
            fmt(self.ratio, 2),
            fmt(self.ratio_iqr.0, 2),
            fmt(self.ratio_iqr.1, 2)
        )
    }
}

impl Data<'_> {
    pub(super) fn score(&self, scenes: &[String], noise: &str, config: &Config) -> Option<Score> {
        let rows: Vec<&Row> = self
            .rows
            .iter()
            .filter(|r| {
                r.setting.noise == noise && scenes.contains(&r.setting.scene) && &r.config == config
            })
            .collect();
        let mut per_draw: BTreeMap<u64, Vec<&Row>> = BTreeMap::new();
        for r in &rows {
            per_draw.entry(r.setting.seed).or_default().push(r);
        }
        // A draw counts when every scene has it; the selection draw only
        // when no other does.
        let complete: Vec<(u64, Vec<&Row>)> = per_draw
            .into_iter()
            .filter(|(_, v)| v.len() == scenes.len())
            .collect();
        let reported: Vec<&Vec<&Row>> = complete
            .iter()
            .filter(|(d, _)| reported_draw(*d))
            .map(|(_, v)| v)
            .collect();
        let selection_only = reported.is_empty();
        let used: Vec<&Vec<&Row>> = if selection_only {
            complete.iter().map(|(_, v)| v).collect()
        } else {
            reported
        };
        if used.is_empty() {
            return None;
        }
        let all: Vec<&Row> = used.iter().flat_map(|v| v.iter().copied()).collect();
        let over = |f: &dyn Fn(&Row) -> Option<f64>| -> Option<Vec<f64>> {
            used.iter()
                .map(|v| {
                    let x: Option<Vec<f64>> = v.iter().map(|r| f(r)).collect();
                    x.map(|x| x.iter().sum::<f64>() / x.len() as f64)
                })
                .collect()
        };
        let range = |m: Metric| -> Option<(f64, f64)> {
            if scenes.len() < 2 {
                return None;
            }
            let per_scene: Option<Vec<f64>> = scenes
                .iter()
                .map(|scene| {
                    let v: Option<Vec<f64>> = all
                        .iter()
                        .filter(|r| &r.setting.scene == scene)
                        .map(|r| m.of(r))
                        .collect();
                    v.map(|v| v.iter().sum::<f64>() / v.len() as f64)
                })
                .collect();
            let v = per_scene?;
            Some((
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ))
        };
        let values = Metric::ALL.map(|m| over(&|r| m.of(r)).map(|v| mean_sd(&v)));
        let noisy = Metric::ALL.map(|m| {
            let v: Option<Vec<f64>> = all.iter().map(|r| m.of_input(r)).collect();
            v.map(|v| v.iter().sum::<f64>() / v.len() as f64)
        });
        Some(Score {
            values,
            scene_range: Metric::ALL.map(range),
            noisy,
            smoothed: all.iter().map(|r| r.smoothed).sum::<f64>() / all.len() as f64,
            draws: used.len(),
            selection_only,
        })
    }

    /// The timing of a configuration: median time, and the median and IQR
    /// of the ratios of each run to the original run beside it.
    pub(super) fn time(&self, noise: &str, config: &Config, variant: Variant) -> Option<Timed> {
        let t: Vec<&Timing> = self
            .timings
            .iter()
            .filter(|t| t.setting.noise == noise && &t.config == config && t.variant == variant)
            .collect();
        if t.is_empty() {
            return None;
        }
        let times: Vec<f64> = t.iter().map(|t| t.time_ms).collect();
        let ratios: Vec<f64> = t.iter().map(|t| t.time_ms / t.original_ms).collect();
        Some(Timed {
            ms: median(&times),
            ratio: median(&ratios),
            ratio_iqr: (quantile(&ratios, 0.25), quantile(&ratios, 0.75)),
        })
    }
}

pub(super) fn pm((mean, sd): (f64, f64), seeds: usize) -> String {
    if seeds > 1 {
        format!("{} ± {}", fmt(mean, 4), fmt(sd, 4))
    } else {
        fmt(mean, 4)
    }
}

pub(super) fn opt4(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| fmt(v, 4))
}

/// What an experiment's report is made of: its rows, timings and the
/// tie-timing campaign's runs.
pub struct Records<'a> {
    pub rows: &'a [Row],
    pub timings: &'a [Timing],
    pub tie_timings: &'a [TieTiming],
}

pub fn write_report(
    out: &Path,
    records: &Records,
    axes: &Axes,
    elapsed_s: f64,
    resumed: usize,
) -> Result<()> {
    let Records {
        rows,
        timings,
        tie_timings,
    } = *records;
    let times = TieTimes::of(tie_timings);
    let selection = Selection::of(rows, axes, &times);
    let data = Data {
        rows,
        timings,
        axes,
        timing_floor: times.floor,
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# colorsmooth experiment{}\n",
        if axes.quick { " (quick)" } else { "" }
    );
    let draws: BTreeSet<u64> = rows.iter().map(|r| r.setting.seed).collect();
    let scans_only = !rows.is_empty() && rows.iter().all(|r| r.setting.size == SCAN_SIZE);
    let _ = writeln!(
        md,
        "Scenes {} ({}), {} runs in `results.csv`, {} timed runs in `timings.csv`. This invocation took {elapsed_s:.0} s ({resumed} sweep groups resumed from an earlier run).\n",
        axes.scenes.join(", "),
        if scans_only {
            "real scans, their own colors the clean truth".to_string()
        } else {
            format!("synthetic ones at {}, with depth noise", axes.size)
        },
        rows.len(),
        timings.len(),
    );
    let _ = writeln!(
        md,
        "**Draws.** A draw is one scene: its texture and its depth and color noise drawn together (the `seed` column; real scans keep their own colors and draw the noise only). The sweep runs on draw {SWEEP_SEED}, which **chooses** every configuration; the tables **report** the chosen configurations over the other draws ({:?}): mean ± sd over those draws, so the choice does not flatter what is reported (a † marks a value from the selection draw alone). Beside the draws' spread, \"scenes\" gives the range between the scenes.\n",
        draws
            .iter()
            .filter(|&&d| reported_draw(d))
            .collect::<Vec<_>>(),
    );
    let _ = writeln!(
        md,
        "**Selection.** Every table and verdict is given twice: selected and scored by the global UQI (SPEC §8, the paper's eq. 3–6) and by the windowed UQI_w (8×8 windows, Wang & Bovik 2002; organized clouds only). A setting whose output is the noisy input (nothing smoothed or nothing changed) or the original method's output is never chosen; settings within the tolerance of the best (the spread of a difference over the reported draws: the sd of the original method's difference between neighbouring radii, the median over the paper's filters and radii) are a **tie set**. From a tie set the **fastest by measured time** is chosen (the tie-timing campaign: {} runs in `tie-timings.csv`, every setting of every tie set timed on one thread on the timed scene in rounds, in turns; a setting more than twice the fastest's time in the first round is timed once); the settings whose median is within the **timing floor** (×{}: the original timed first and last in every round, the ratio of its two medians, the largest over the noises) of the fastest's stay tied, and the best score of them on the selection draw is chosen (then the smaller radius, then the lower threshold). A tie set not timed gets the best score. \"≈ the input\" marks a choice whose score on the selection draw is within the tolerance of the noisy input's: a tie with the input, however many points it smooths. ⚠ marks a choice at the edge of the grid (radii {}–{}, thresholds 0–8 by 0.25).\n",
        tie_timings.len(),
        fmt(times.floor, 2),
        axes.radii.first().copied().unwrap_or(0.0),
        axes.radii.last().copied().unwrap_or(0.0),
    );
    let timing = if axes.runs == 0 {
        "No timings in this run (`--runs 0`).".to_string()
    } else {
        format!(
            "**Times** are medians of {} runs on one thread on the {} scene; each run of a method is followed by a run of the original method at the same filter and radius, and every ratio is the **median of the paired ratios** (method time / original time of the run beside it), with its interquartile range.",
            axes.runs,
            axes.scenes.first().map_or("", String::as_str)
        )
    };
    let _ = writeln!(md, "{timing}\n");
    table_1(&mut md, &data, &selection);
    per_scene(&mut md, &data, &selection);
    beyond(&mut md, &data, &selection);
    windowed_range(&mut md, &data, &selection);
    let _ = writeln!(md, "## The paper's claims, one verdict each\n");
    claims(&mut md, &data, &selection);
    let _ = writeln!(md, "## Figures\n");
    plots(out, &mut md, &data, &selection)?;
    let path = out.join("report.md");
    std::fs::write(&path, md).map_err(Error::io(&path))
}
