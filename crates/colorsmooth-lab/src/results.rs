//! The experiment's records and their CSV files, shared by the runner that
//! writes them and the report that reads them (so neither depends on the
//! other): `results.csv` (one line per scored run), `timings.csv` (one line
//! per timed run), `tie-timings.csv` (one line per run of the tie-timing
//! campaign), plus the small formatting and statistics helpers both use.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use colorsmooth::{Error, Filter, Method, PointCloud, Result};

use crate::plot::{Series, line_chart};

/// The paper's σc, the one its Table 1 fixes for the entropy methods.
pub const PAPER_SIGMA_C: f64 = 5.0;
/// The three filters the paper compared; the median is ours.
pub const PAPER_FILTERS: [Filter; 3] = [Filter::Mean, Filter::Gaussian, Filter::Bilateral];
/// The seed of the sweep; other seeds re-run only the reported configurations.
pub const SWEEP_SEED: u64 = 1;

/// The `size` of a real scan's rows (a synthetic scene's is its image size).
pub const SCAN_SIZE: &str = "scan";

/// What an experiment covered, as the report needs to know it.
pub struct Axes {
    /// Scene names; the first is the one timed.
    pub scenes: Vec<String>,
    pub noises: Vec<String>,
    pub radii: Vec<f64>,
    /// Image size of the synthetic scenes ("640x480").
    pub size: String,
    pub runs: usize,
    pub quick: bool,
}

/// A configuration of one run: filter, σc (the bilateral's), method, radius
/// and, for the entropy methods, the threshold.
#[derive(Clone, Debug, PartialEq, PartialOrd)]
pub struct Config {
    pub filter: Filter,
    pub sigma_c: f64,
    pub method: Method,
    pub radius: f64,
    /// None for original.
    pub threshold: Option<f64>,
}

impl Config {
    /// "bilateral σc = 5, r = 0.03, t = 4".
    pub fn describe(&self) -> String {
        let mut s = self.filter.to_string();
        if self.filter == Filter::Bilateral {
            let _ = write!(s, " σc = {}", self.sigma_c);
        }
        let _ = write!(s, ", r = {}", self.radius);
        if let Some(t) = self.threshold {
            let _ = write!(s, ", t = {t}");
        }
        s
    }

    /// The original method with `filter` at `radius` and the paper's σc.
    pub fn paper_original(filter: Filter, radius: f64) -> Config {
        Config {
            filter,
            sigma_c: PAPER_SIGMA_C,
            method: Method::Original,
            radius,
            threshold: None,
        }
    }

    /// The same filter and radius with the original method.
    pub fn original(&self) -> Config {
        Config {
            method: Method::Original,
            threshold: None,
            ..self.clone()
        }
    }

    /// The CSV fields, also a key that tells configurations apart.
    pub fn fields(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.filter,
            self.sigma_c,
            self.method,
            self.radius,
            opt(self.threshold)
        )
    }

    fn parse(f: &[&str]) -> Option<Config> {
        Some(Config {
            filter: f[0].parse().ok()?,
            sigma_c: f[1].parse().ok()?,
            method: f[2].parse().ok()?,
            radius: f[3].parse().ok()?,
            threshold: parse_opt(f[4])?,
        })
    }
}

/// Where a run happened: scene (or real scan used as ground truth), image
/// size, seed (depth and color noise) and noise.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Setting {
    pub scene: String,
    pub size: String,
    pub seed: u64,
    pub noise: String,
}

impl Setting {
    fn fields(&self) -> String {
        format!("{},{},{},{}", self.scene, self.size, self.seed, self.noise)
    }

    fn parse(f: &[&str]) -> Option<Setting> {
        Some(Setting {
            scene: f[0].into(),
            size: f[1].into(),
            seed: f[2].parse().ok()?,
            noise: f[3].into(),
        })
    }
}

/// The index a selection maximises and a table reports: SPEC §8's global
/// UQI, or the windowed UQI_w (organized clouds only).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Metric {
    Global,
    Windowed,
}

impl Metric {
    pub const ALL: [Metric; 2] = [Metric::Global, Metric::Windowed];

    /// The run's score (`None`: no windowed UQI for an unorganized cloud).
    pub fn of(self, row: &Row) -> Option<f64> {
        match self {
            Metric::Global => Some(row.uqi),
            Metric::Windowed => row.uqi_windowed,
        }
    }

    /// The noisy input's score.
    pub fn of_input(self, row: &Row) -> Option<f64> {
        match self {
            Metric::Global => Some(row.uqi_noisy),
            Metric::Windowed => row.uqi_windowed_noisy,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Metric::Global => "UQI",
            Metric::Windowed => "UQI_w",
        }
    }
}

/// One line of results.csv: a run scored against the clean colors.
#[derive(Clone, Debug)]
pub struct Row {
    pub setting: Setting,
    pub config: Config,
    pub uqi: f64,
    /// The windowed UQI, for organized clouds.
    pub uqi_windowed: Option<f64>,
    pub psnr: f64,
    pub smoothed: f64,
    pub uqi_noisy: f64,
    pub uqi_windowed_noisy: Option<f64>,
}

pub const ROW_HEADER: &str = "scene,size,seed,noise,filter,sigma_c,method,radius,threshold,uqi,uqi_windowed,psnr,fraction_smoothed,uqi_noisy,uqi_windowed_noisy";

impl Row {
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{}",
            self.setting.fields(),
            self.config.fields(),
            self.uqi,
            opt(self.uqi_windowed),
            self.psnr,
            self.smoothed,
            self.uqi_noisy,
            opt(self.uqi_windowed_noisy)
        )
    }

    fn parse(line: &str) -> Option<Row> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 15 {
            return None;
        }
        Some(Row {
            setting: Setting::parse(&f[0..4])?,
            config: Config::parse(&f[4..9])?,
            uqi: f[9].parse().ok()?,
            uqi_windowed: parse_opt(f[10])?,
            psnr: f[11].parse().ok()?,
            smoothed: f[12].parse().ok()?,
            uqi_noisy: f[13].parse().ok()?,
            uqi_windowed_noisy: parse_opt(f[14])?,
        })
    }
}

/// One run: its setting and configuration as the CSV writes them (what a
/// resumed phase skips).
pub fn run_key(setting: &Setting, config: &Config) -> String {
    format!("{}|{}", setting.fields(), config.fields())
}

/// Which implementation a timing is of: ours, or the variation method as
/// the paper describes it (a query per radius).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Variant {
    Ours,
    Naive,
}

/// One line of timings.csv: a configuration and the original method at the
/// same filter and radius, timed one after the other on one thread.
#[derive(Clone, Debug)]
pub struct Timing {
    pub setting: Setting,
    pub config: Config,
    pub variant: Variant,
    pub run: usize,
    pub time_ms: f64,
    pub original_ms: f64,
}

pub const TIMING_HEADER: &str =
    "scene,size,seed,noise,filter,sigma_c,method,radius,threshold,variant,run,time_ms,original_ms";

impl Timing {
    /// Everything but the run and its times.
    pub fn key(&self) -> String {
        timing_key(&self.setting, &self.config, self.variant)
    }

    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{}",
            self.setting.fields(),
            self.config.fields(),
            match self.variant {
                Variant::Ours => "ours",
                Variant::Naive => "naive",
            },
            self.run,
            self.time_ms,
            self.original_ms
        )
    }

    fn parse(line: &str) -> Option<Timing> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 13 {
            return None;
        }
        Some(Timing {
            setting: Setting::parse(&f[0..4])?,
            config: Config::parse(&f[4..9])?,
            variant: match f[9] {
                "ours" => Variant::Ours,
                "naive" => Variant::Naive,
                _ => return None,
            },
            run: f[10].parse().ok()?,
            time_ms: f[11].parse().ok()?,
            original_ms: f[12].parse().ok()?,
        })
    }
}

pub fn timing_key(setting: &Setting, config: &Config, variant: Variant) -> String {
    format!(
        "{}|{}|{variant:?}",
        setting.fields(),
        config.fields().replace(',', "|")
    )
}

/// What a line of tie-timings.csv times: a member of a tie set, or the
/// timing floor's reference (the original method, timed first and last in
/// every round: its two medians differ by what timing noise alone gives).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum TieRole {
    Member,
    ReferenceFirst,
    ReferenceLast,
}

impl TieRole {
    fn label(self) -> &'static str {
        match self {
            TieRole::Member => "member",
            TieRole::ReferenceFirst => "reference-first",
            TieRole::ReferenceLast => "reference-last",
        }
    }
}

/// One line of tie-timings.csv: one run of a setting, on one thread, in one
/// round of the tie-timing campaign (a round times every setting of every
/// tie set once, in turns).
#[derive(Clone, Debug)]
pub struct TieTiming {
    pub setting: Setting,
    pub config: Config,
    pub role: TieRole,
    pub round: usize,
    pub time_ms: f64,
}

pub const TIE_TIMING_HEADER: &str =
    "scene,size,seed,noise,filter,sigma_c,method,radius,threshold,role,round,time_ms";

impl TieTiming {
    /// Everything but the time: what a resumed campaign skips.
    pub fn key(&self) -> String {
        tie_timing_key(&self.setting, &self.config, self.role, self.round)
    }

    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.setting.fields(),
            self.config.fields(),
            self.role.label(),
            self.round,
            self.time_ms
        )
    }

    fn parse(line: &str) -> Option<TieTiming> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 12 {
            return None;
        }
        let role = [
            TieRole::Member,
            TieRole::ReferenceFirst,
            TieRole::ReferenceLast,
        ]
        .into_iter()
        .find(|r| r.label() == f[9])?;
        Some(TieTiming {
            setting: Setting::parse(&f[0..4])?,
            config: Config::parse(&f[4..9])?,
            role,
            round: f[10].parse().ok()?,
            time_ms: f[11].parse().ok()?,
        })
    }
}

pub fn tie_timing_key(setting: &Setting, config: &Config, role: TieRole, round: usize) -> String {
    format!(
        "{}|{}|{}|{round}",
        setting.fields(),
        config.fields(),
        role.label()
    )
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

fn parse_opt(s: &str) -> Option<Option<f64>> {
    if s.is_empty() {
        Some(None)
    } else {
        s.parse().ok().map(Some)
    }
}

/// The parsed lines of a CSV file (none when it does not exist yet).
pub fn read_lines<T>(path: &Path, parse: impl Fn(&str) -> Option<T>) -> Result<Vec<T>> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(text.lines().skip(1).filter_map(parse).collect()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(Error::io(path)(e)),
    }
}

pub fn read_rows(path: &Path) -> Result<Vec<Row>> {
    read_lines(path, Row::parse)
}

pub fn read_timings(path: &Path) -> Result<Vec<Timing>> {
    read_lines(path, Timing::parse)
}

pub fn read_tie_timings(path: &Path) -> Result<Vec<TieTiming>> {
    read_lines(path, TieTiming::parse)
}

/// A CSV file opened for appending, its header written when it is new.
pub struct Appender<'a> {
    path: &'a Path,
    file: std::fs::File,
}

impl<'a> Appender<'a> {
    pub fn open(path: &'a Path, header: &str) -> Result<Self> {
        let fresh = !path.exists();
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(Error::io(path))?;
        if fresh {
            writeln!(file, "{header}").map_err(Error::io(path))?;
        }
        Ok(Appender { path, file })
    }

    /// Appends lines and flushes them, so an interrupted run keeps them.
    pub fn append(&mut self, lines: impl IntoIterator<Item = String>) -> Result<()> {
        for line in lines {
            writeln!(self.file, "{line}").map_err(Error::io(self.path))?;
        }
        self.file.flush().map_err(Error::io(self.path))
    }
}

/// Mean and sample standard deviation (0 for one value).
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The median (the mean of the middle two for an even count).
pub fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

/// The q-quantile, interpolated linearly between order statistics (NaN when empty).
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let at = q * (v.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (at - lo as f64)
}

/// One case of a claim: whether it holds there, and what was measured.
pub type Case = (bool, String);

/// "confirmed" when every case holds, "not confirmed" when none does, else "partly".
pub fn verdict(cases: &[Case]) -> &'static str {
    match holds(cases) {
        _ if cases.is_empty() => "**not tested** (no data)",
        h if h == cases.len() => "**confirmed**",
        0 => "**not confirmed**",
        _ => "**partly**",
    }
}

/// How many of a claim's cases hold.
pub fn holds(cases: &[Case]) -> usize {
    cases.iter().filter(|c| c.0).count()
}

/// A claim's line in a report: its verdict, under what condition, and every case.
pub fn write_claim(md: &mut String, claim: &str, condition: &str, cases: &[Case]) {
    let listed: Vec<String> = cases
        .iter()
        .map(|c| format!("{}{}", if c.0 { "✓ " } else { "✗ " }, c.1))
        .collect();
    let _ = writeln!(
        md,
        "- *{claim}* ({condition}): {} — holds in {} of {}. {}",
        verdict(cases),
        holds(cases),
        cases.len(),
        listed.join("; ")
    );
}

/// Writes a line chart of `series` to `path`.
pub fn chart(path: &Path, title: &str, x: &str, y: &str, series: Vec<Series>) -> Result<()> {
    let svg = line_chart(title, x, y, &series);
    std::fs::write(path, svg).map_err(Error::io(path))
}

/// The UQI of `other` against `reference` over the cloud's valid points.
pub fn uqi(cloud: &PointCloud, reference: &[[u8; 3]], other: &[[u8; 3]]) -> Result<f64> {
    let valid = |i| colorsmooth::is_valid_position(&cloud.positions[i]);
    Ok(colorsmooth::quality_of_colors(reference, other, valid)?.uqi)
}

/// A synthetic scene's size, "WxH".
pub fn parse_size(size: &str) -> Result<(usize, usize)> {
    size.split_once('x')
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        .ok_or_else(|| Error::InvalidParameter {
            name: "size",
            value: size.into(),
            reason: "expected WxH, e.g. 640x480",
        })
}

/// Formats an f64 compactly for tables.
pub fn fmt(v: f64, digits: usize) -> String {
    format!("{v:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_timings_survive_their_csv() {
        let setting = Setting {
            scene: "kinect-natural".into(),
            size: "64x48".into(),
            seed: 2,
            noise: "gaussian σ=10".into(),
        };
        let config = Config {
            filter: Filter::Bilateral,
            sigma_c: 5.0,
            method: Method::Variation,
            radius: 0.03,
            threshold: Some(4.5),
        };
        let row = Row {
            setting: setting.clone(),
            config: config.clone(),
            uqi: 0.93,
            uqi_windowed: None,
            psnr: 30.5,
            smoothed: 0.5,
            uqi_noisy: 0.9,
            uqi_windowed_noisy: Some(0.4),
        };
        let back = Row::parse(&row.csv()).unwrap();
        assert_eq!(back.csv(), row.csv());
        assert_eq!(back.config, config);
        assert_eq!(ROW_HEADER.split(',').count(), 15);
        let timing = Timing {
            setting,
            config,
            variant: Variant::Naive,
            run: 1,
            time_ms: 12.5,
            original_ms: 3.0,
        };
        let back = Timing::parse(&timing.csv()).unwrap();
        assert_eq!((back.key(), back.csv()), (timing.key(), timing.csv()));
        assert_eq!(TIMING_HEADER.split(',').count(), 13);
        let tie = TieTiming {
            setting: timing.setting.clone(),
            config: timing.config.clone(),
            role: TieRole::ReferenceLast,
            round: 3,
            time_ms: 41.25,
        };
        let back = TieTiming::parse(&tie.csv()).unwrap();
        assert_eq!((back.key(), back.csv()), (tie.key(), tie.csv()));
        assert_eq!(TIE_TIMING_HEADER.split(',').count(), 12);
    }

    #[test]
    fn statistics() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        let v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!((quantile(&v, 0.25), quantile(&v, 0.75)), (2.0, 4.0));
        assert_eq!(quantile(&[1.0, 2.0], 0.25), 1.25);
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0]);
        assert_eq!((m, sd), (2.0, 1.0));
    }
}
