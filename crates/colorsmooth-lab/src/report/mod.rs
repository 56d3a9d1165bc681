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
    Axes, Config, PAPER_SIGMA_C, Row, SWEEP_SEED, Timing, Variant, chart, fmt, mean_sd, median,
    write_claim,
};

mod claims;
mod paper;
mod plots;
mod selection;
mod tables;

use claims::*;
use paper::*;
use plots::*;
pub use selection::Selection;
use tables::*;

/// The rows' view the tables read.
pub(super) struct Data<'a> {
    pub(super) rows: &'a [Row],
    pub(super) timings: &'a [Timing],
    pub(super) axes: &'a Axes,
}

/// UQI of a configuration: mean and sd over seeds, of the mean over `scenes`.
pub(super) struct Score {
    pub(super) uqi: (f64, f64),
    pub(super) windowed: Option<f64>,
    pub(super) noisy: f64,
    pub(super) noisy_windowed: Option<f64>,
    pub(super) smoothed: f64,
    pub(super) seeds: usize,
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
    pub(super) fn time(
        &self,
        noise: &str,
        config: &Config,
        variant: Variant,
    ) -> Option<(f64, f64, usize)> {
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
    std::fs::write(&path, md).map_err(Error::io(&path))
}
