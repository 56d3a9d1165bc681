//! Which configurations the report shows: per noise, method and metric (and
//! per scene) the best of the selection draw, which the runner then re-runs
//! on the other draws (the reported ones, so selection does not flatter)
//! and times. A setting whose output is the noisy input itself (nothing
//! smoothed, or nothing changed) or the original method's output is flagged
//! and never chosen. Settings within the draws' spread of the best are a
//! **tie set**; one rule picks from it: the fastest by measured time (the
//! tie-timing campaign, `TieTimes`), and among the settings whose median
//! time is within the timing floor of the fastest's, the best score on the
//! selection draw (then the smaller radius, then the lower threshold). A tie
//! set that was not timed (`--runs 0`) gets the same rule without its first
//! step: the best score. Less work cannot be read off the radius: batch
//! gets faster as the radius grows, the others slower.
//!
//! `scripts/table1.py` applies the same rule to the CSVs on its own; a
//! test below checks that both pick the same settings.

use super::*;

/// Why a setting cannot be "best": what its output equals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Degenerate {
    /// The noisy input: nothing was smoothed, or nothing changed.
    Identity,
    /// The original method's output at the same filter and radius.
    Original,
}

/// How a tie set was decided by time.
#[derive(Clone, Debug, PartialEq)]
pub struct ByTime {
    /// The chosen setting's median time in the campaign.
    pub ms: f64,
    /// The other settings whose median is within `floor` of the fastest's.
    pub within_floor: usize,
    pub floor: f64,
}

/// A configuration chosen on the selection draw, with how it won.
#[derive(Clone, Debug)]
pub struct Choice {
    pub config: Config,
    /// The other settings within `tolerance` of the best (0: a clear winner).
    pub tied: usize,
    /// Every setting of the tie set, the chosen one included.
    pub tie_set: Vec<Config>,
    /// How the tie set was decided by time (`None`: no tie, or not timed).
    pub by_time: Option<ByTime>,
    pub tolerance: f64,
    /// The grid's edges it sits at ("r = 0.005, the grid's smallest").
    pub edges: Vec<String>,
    /// The best flagged setting, when it scored above the choice.
    pub degenerate_above: Option<(Degenerate, f64)>,
    /// Its score is within the tolerance of the noisy input's on the
    /// selection draw: a tie with the input, whatever it smooths.
    pub ties_input: bool,
}

impl Choice {
    /// The configuration with its flags, for a table cell.
    pub fn describe(&self) -> String {
        let mut s = self.config.describe();
        if self.tied > 0 {
            let _ = write!(
                s,
                " (tie: {} more within {}; ",
                self.tied,
                fmt(self.tolerance, 4)
            );
            let _ = match &self.by_time {
                Some(t) if t.within_floor == 0 => write!(s, "the fastest, {} ms)", fmt(t.ms, 0)),
                Some(t) => write!(
                    s,
                    "{} ms, the best score of the {} within ×{} of the fastest)",
                    fmt(t.ms, 0),
                    t.within_floor + 1,
                    fmt(t.floor, 2)
                ),
                None => write!(s, "not timed: the best score)"),
            };
        }
        if self.ties_input {
            s.push_str(" ≈ the input");
        }
        for e in &self.edges {
            let _ = write!(s, " ⚠ {e}");
        }
        s
    }
}

/// The original method's scores per setting, filter and radius, to tell
/// the settings that equal it.
struct Originals(BTreeMap<String, (u64, Option<u64>)>);

impl Originals {
    fn of(rows: &[&Row]) -> Originals {
        Originals(
            rows.iter()
                .filter(|r| r.config.method == Method::Original)
                .map(|r| (Originals::key(r), bits(r)))
                .collect(),
        )
    }

    fn key(r: &Row) -> String {
        run_key(&r.setting, &r.config.original())
    }

    /// At t = 0 no entropy is below the threshold, so by SPEC §5
    /// discrimination smooths nothing (the input) and variation and batch
    /// give every point r* = R/20 over its own ball (the original method at
    /// R/20): flagged by the setting, whatever the few points with a
    /// neighbour that close do to the score.
    fn degenerate(&self, r: &Row) -> Option<Degenerate> {
        let same_as_input = r.uqi.to_bits() == r.uqi_noisy.to_bits()
            && r.uqi_windowed.map(f64::to_bits) == r.uqi_windowed_noisy.map(f64::to_bits);
        if r.smoothed == 0.0 || same_as_input {
            return Some(Degenerate::Identity);
        }
        if r.config.threshold == Some(0.0) {
            return Some(match r.config.method {
                Method::Discrimination => Degenerate::Identity,
                _ => Degenerate::Original,
            });
        }
        let original = self.0.get(&Originals::key(r));
        (r.config.method != Method::Original && original == Some(&bits(r)))
            .then_some(Degenerate::Original)
    }
}

fn bits(r: &Row) -> (u64, Option<u64>) {
    (r.uqi.to_bits(), r.uqi_windowed.map(f64::to_bits))
}

/// The tie-timing campaign's results: per noise and setting the median of
/// its runs, and the **timing floor** — the largest ratio, over the noises,
/// between the median times of the same original run first and last in
/// every round (the original against its own re-run). Two settings whose
/// medians are within the floor are as fast as each other.
#[derive(Default)]
pub struct TieTimes {
    medians: BTreeMap<(String, String), f64>,
    pub floor: f64,
}

impl TieTimes {
    pub fn of(timings: &[TieTiming]) -> TieTimes {
        let mut runs: BTreeMap<(String, String, TieRole), Vec<f64>> = BTreeMap::new();
        for t in timings {
            let key = (t.setting.noise.clone(), t.config.fields(), t.role);
            runs.entry(key).or_default().push(t.time_ms);
        }
        let mut floor: f64 = 1.0;
        let mut medians = BTreeMap::new();
        for ((noise, fields, role), times) in &runs {
            match role {
                TieRole::Member => {
                    medians.insert((noise.clone(), fields.clone()), median(times));
                }
                TieRole::ReferenceFirst => {
                    let last = runs.get(&(noise.clone(), fields.clone(), TieRole::ReferenceLast));
                    if let Some(last) = last {
                        let (a, b) = (median(times), median(last));
                        floor = floor.max(a / b).max(b / a);
                    }
                }
                TieRole::ReferenceLast => {}
            }
        }
        TieTimes { medians, floor }
    }

    fn median(&self, noise: &str, config: &Config) -> Option<f64> {
        self.medians
            .get(&(noise.to_string(), config.fields()))
            .copied()
    }
}

/// The draws a table reports: every draw but the selection draw, when
/// there are others.
pub fn reported_draw(seed: u64) -> bool {
    seed != SWEEP_SEED
}

/// The spread a difference between two settings must exceed to count:
/// over the reported draws, the sd of the difference between the original
/// method at neighbouring radii (of the mean over `scenes`), the median over
/// the paper's filters and the radius pairs. A paired spread: the scenes'
/// own level varies from draw to draw far more than a difference does.
/// Never below `TOLERANCE_FLOOR` (without two reported draws, or for a
/// noise without randomness, whose draws do not differ).
fn tolerance(rows: &[&Row], scenes: &[String], noise: &str, metric: Metric) -> f64 {
    // filter → draw → radius → the scenes' scores.
    type Runs = BTreeMap<String, BTreeMap<u64, BTreeMap<u64, Vec<f64>>>>;
    let mut runs: Runs = BTreeMap::new();
    for r in rows.iter().filter(|r| {
        r.setting.noise == noise
            && reported_draw(r.setting.seed)
            && scenes.contains(&r.setting.scene)
            && r.config.method == Method::Original
            && at_paper_settings(&r.config)
    }) {
        if let Some(v) = metric.of(r) {
            let by_draw = runs.entry(r.config.filter.to_string()).or_default();
            let by_radius = by_draw.entry(r.setting.seed).or_default();
            by_radius
                .entry(r.config.radius.to_bits())
                .or_default()
                .push(v);
        }
    }
    // (filter, radius pair) → the difference on each draw.
    let mut differences: BTreeMap<(String, u64), Vec<f64>> = BTreeMap::new();
    for (filter, draws) in runs {
        for by_radius in draws.into_values() {
            let means: Vec<(u64, f64)> = by_radius
                .into_iter()
                .filter(|(_, v)| v.len() == scenes.len())
                .map(|(r, v)| (r, v.iter().sum::<f64>() / v.len() as f64))
                .collect();
            for pair in means.windows(2) {
                let key = (filter.clone(), pair[0].0);
                differences
                    .entry(key)
                    .or_default()
                    .push(pair[1].1 - pair[0].1);
            }
        }
    }
    let sds: Vec<f64> = differences
        .into_values()
        .filter(|d| d.len() >= 2)
        .map(|d| mean_sd(&d).1)
        .collect();
    if sds.is_empty() {
        TOLERANCE_FLOOR
    } else {
        median(&sds).max(TOLERANCE_FLOOR)
    }
}

/// The tables' precision, four digits: a difference they cannot show is no
/// difference (vignetting is deterministic, so its draws do not spread).
const TOLERANCE_FLOOR: f64 = 1e-4;

/// What the selection needs to know of the grid.
struct Grid {
    radii: (f64, f64),
    thresholds: (f64, f64),
}

impl Grid {
    fn edges(&self, c: &Config) -> Vec<String> {
        let mut edges = Vec::new();
        if self.radii.0 < self.radii.1 {
            if c.radius == self.radii.0 {
                edges.push(format!("r = {}, the grid's smallest", c.radius));
            } else if c.radius == self.radii.1 {
                edges.push(format!("r = {}, the grid's largest", c.radius));
            }
        }
        if let Some(t) = c.threshold {
            if t == self.thresholds.0 {
                edges.push(format!("t = {t}, the grid's lowest"));
            } else if t == self.thresholds.1 {
                edges.push(format!("t = {t}, the grid's highest"));
            }
        }
        edges
    }
}

/// The best configuration among `rows` on the selection draw, pooled over
/// `scenes` (a configuration counts when every scene has it), by `metric`.
/// One call of [`best`]: what it chooses from and by.
struct Pick<'a> {
    noise: &'a str,
    scenes: usize,
    metric: Metric,
    tolerance: f64,
    originals: &'a Originals,
    grid: &'a Grid,
    times: &'a TieTimes,
}

/// The rule's last keys: the higher score, then the smaller radius, then the
/// lower threshold.
fn by_score(a: (&Config, f64), b: (&Config, f64)) -> std::cmp::Ordering {
    (b.1.total_cmp(&a.1))
        .then(a.0.radius.total_cmp(&b.0.radius))
        .then(
            a.0.threshold
                .unwrap_or(0.0)
                .total_cmp(&b.0.threshold.unwrap_or(0.0)),
        )
}

fn best<'a>(rows: impl Iterator<Item = &'a Row>, pick: &Pick) -> Option<Choice> {
    let Pick {
        noise,
        scenes,
        metric,
        tolerance,
        originals,
        grid,
        times,
    } = *pick;
    struct Pool {
        config: Config,
        sum: f64,
        /// The noisy input's scores, summed alike.
        input: f64,
        count: usize,
        degenerate: Vec<Option<Degenerate>>,
    }
    let mut by: BTreeMap<String, Pool> = BTreeMap::new();
    for r in rows.filter(|r| r.setting.seed == SWEEP_SEED) {
        let Some(v) = metric.of(r) else { continue };
        let e = by.entry(r.config.fields()).or_insert(Pool {
            config: r.config.clone(),
            sum: 0.0,
            input: 0.0,
            count: 0,
            degenerate: Vec::new(),
        });
        e.sum += v;
        e.input += metric.of_input(r).unwrap_or(f64::NAN);
        e.count += 1;
        e.degenerate.push(originals.degenerate(r));
    }
    let pools: Vec<(Pool, f64, Option<Degenerate>)> = by
        .into_values()
        .filter(|p| p.count == scenes)
        .map(|p| {
            let score = p.sum / p.count as f64;
            // Flagged when it is degenerate in every scene.
            let degenerate = match p.degenerate.iter().all(Option::is_some) {
                true => p.degenerate[0],
                false => None,
            };
            (p, score, degenerate)
        })
        .collect();
    let (valid, flagged): (Vec<_>, Vec<_>) = pools.iter().partition(|p| p.2.is_none());
    let top = valid.iter().map(|p| p.1).max_by(f64::total_cmp)?;
    // (configuration, score) of every setting within the tolerance of the best.
    let tied: Vec<(&Config, f64)> = (valid.iter())
        .filter(|p| p.1 >= top - tolerance)
        .map(|p| (&p.0.config, p.1))
        .collect();
    let timed: Option<Vec<f64>> = (tied.len() > 1)
        .then(|| tied.iter().map(|p| times.median(noise, p.0)).collect())
        .flatten();
    let (chosen, by_time) = match timed {
        Some(ms) => {
            let fastest = ms.iter().copied().fold(f64::INFINITY, f64::min);
            let within: Vec<((&Config, f64), f64)> = (tied.iter().copied())
                .zip(ms)
                .filter(|(_, ms)| *ms <= fastest * times.floor)
                .collect();
            let (chosen, ms) = *within.iter().min_by(|a, b| by_score(a.0, b.0))?;
            let by_time = ByTime {
                ms,
                within_floor: within.len() - 1,
                floor: times.floor,
            };
            (chosen, Some(by_time))
        }
        None => (*tied.iter().min_by(|a, b| by_score(**a, **b))?, None),
    };
    let degenerate_above = flagged
        .iter()
        .filter(|p| p.1 > chosen.1)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .and_then(|p| Some((p.2?, p.1)));
    let input = (pools.iter())
        .find(|p| &p.0.config == chosen.0)
        .map(|p| p.0.input / p.0.count as f64);
    Some(Choice {
        ties_input: input.is_some_and(|i| (chosen.1 - i).abs() <= tolerance),
        config: chosen.0.clone(),
        tied: tied.len() - 1,
        tie_set: tied.iter().map(|p| p.0.clone()).collect(),
        by_time,
        tolerance,
        edges: grid.edges(chosen.0),
        degenerate_above,
    })
}

/// The configurations the report shows, chosen on the selection draw.
pub struct Selection {
    /// Table 1: (noise, method, metric) → best at the paper's settings, pooled over scenes.
    pub(super) paper: BTreeMap<(String, Method, Metric), Choice>,
    /// (scene, noise, method, metric) → best at the paper's settings on that scene.
    pub(super) per_scene: BTreeMap<(String, String, Method, Metric), Choice>,
    /// (noise, method, metric) → best over everything swept.
    pub(super) beyond: BTreeMap<(String, Method, Metric), Choice>,
    /// (scene, noise, metric, filter) → the original method's best radius
    /// with each of the paper's filters on that scene, for the filter and
    /// radius claims.
    pub(super) peaks: BTreeMap<(String, String, Metric, Filter), Choice>,
    /// (noise, method, metric, filter) → the original's and variation's
    /// best with each of the paper's filters, pooled over the scenes, for
    /// §7.2's filter claim.
    pub(super) by_filter: BTreeMap<(String, Method, Metric, Filter), Choice>,
    /// (noise, metric, filter, radius bits) → variation's best threshold at
    /// each radius, pooled over the scenes, for §7.2's radius claim
    /// (Gaussian noise, where the paper makes it).
    pub(super) variation_by_radius: BTreeMap<(String, Metric, Filter, u64), Choice>,
    pub(super) radii: Vec<f64>,
    /// The thresholds swept.
    thresholds: Vec<f64>,
    pub(super) first_noise: String,
}

impl Selection {
    /// Chosen from the rows of `axes`' scenes only (a results file may hold others).
    pub fn of(rows: &[Row], axes: &Axes, times: &TieTimes) -> Selection {
        let rows: Vec<&Row> = rows
            .iter()
            .filter(|r| axes.scenes.contains(&r.setting.scene))
            .collect();
        let originals = Originals::of(&rows);
        let mut thresholds: Vec<f64> = Vec::new();
        for t in rows.iter().filter_map(|r| r.config.threshold) {
            if !thresholds.contains(&t) {
                thresholds.push(t);
            }
        }
        thresholds.sort_by(f64::total_cmp);
        let grid = Grid {
            radii: (
                axes.radii.iter().copied().fold(f64::INFINITY, f64::min),
                axes.radii.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
            thresholds: (
                thresholds.first().copied().unwrap_or(0.0),
                thresholds.last().copied().unwrap_or(0.0),
            ),
        };
        let mut s = Selection {
            paper: BTreeMap::new(),
            per_scene: BTreeMap::new(),
            beyond: BTreeMap::new(),
            peaks: BTreeMap::new(),
            by_filter: BTreeMap::new(),
            variation_by_radius: BTreeMap::new(),
            radii: axes.radii.clone(),
            thresholds,
            first_noise: axes.noises.first().cloned().unwrap_or_default(),
        };
        for noise in &axes.noises {
            for metric in Metric::ALL {
                let pooled = tolerance(&rows, &axes.scenes, noise, metric);
                let own: Vec<f64> = (axes.scenes.iter())
                    .map(|scene| tolerance(&rows, std::slice::from_ref(scene), noise, metric))
                    .collect();
                for &method in Method::ALL {
                    let of = |r: &&Row| &r.setting.noise == noise && r.config.method == method;
                    let paper = |r: &&Row| {
                        of(r)
                            && at_paper_settings(&r.config)
                            && r.config.filter == paper_filter(noise)
                    };
                    let n = axes.scenes.len();
                    let choose = |keep: &dyn Fn(&&Row) -> bool, scenes, tolerance| {
                        let rows = rows.iter().copied().filter(|r| keep(r));
                        let pick = Pick {
                            noise,
                            scenes,
                            metric,
                            tolerance,
                            originals: &originals,
                            grid: &grid,
                            times,
                        };
                        best(rows, &pick)
                    };
                    let key = (noise.clone(), method, metric);
                    if let Some(c) = choose(&paper, n, pooled) {
                        s.paper.insert(key.clone(), c);
                    }
                    if let Some(c) = choose(&of, n, pooled) {
                        s.beyond.insert(key, c);
                    }
                    let studied = [Method::Original, Method::Variation].contains(&method);
                    for filter in PAPER_FILTERS.into_iter().filter(|_| studied) {
                        let with = |r: &&Row| {
                            of(r) && at_paper_settings(&r.config) && r.config.filter == filter
                        };
                        if let Some(c) = choose(&with, n, pooled) {
                            s.by_filter
                                .insert((noise.clone(), method, metric, filter), c);
                        }
                        if method != Method::Variation || !noise.starts_with("gaussian") {
                            continue;
                        }
                        for &radius in &axes.radii {
                            let at = |r: &&Row| with(r) && r.config.radius == radius;
                            if let Some(c) = choose(&at, n, pooled) {
                                let key = (noise.clone(), metric, filter, radius.to_bits());
                                s.variation_by_radius.insert(key, c);
                            }
                        }
                    }
                    for (scene, &own) in axes.scenes.iter().zip(&own) {
                        let keep = |r: &&Row| paper(r) && &r.setting.scene == scene;
                        if let Some(c) = choose(&keep, 1, own) {
                            s.per_scene
                                .insert((scene.clone(), noise.clone(), method, metric), c);
                        }
                        if method != Method::Original {
                            continue;
                        }
                        for filter in PAPER_FILTERS {
                            let keep = |r: &&Row| {
                                of(r)
                                    && at_paper_settings(&r.config)
                                    && r.config.filter == filter
                                    && &r.setting.scene == scene
                            };
                            if let Some(c) = choose(&keep, 1, own) {
                                let key = (scene.clone(), noise.clone(), metric, filter);
                                s.peaks.insert(key, c);
                            }
                        }
                    }
                }
            }
        }
        s
    }

    /// The original method at every radius with each of the paper's
    /// filters: re-run on every draw before the selection, whose tolerance
    /// they give, and for the filter-and-radius claims.
    pub fn originals(&self) -> Vec<Config> {
        PAPER_FILTERS
            .iter()
            .flat_map(|&f| {
                self.radii
                    .iter()
                    .map(move |&r| Config::paper_original(f, r))
            })
            .collect()
    }

    /// Every configuration reported for a scene and noise (re-run on each
    /// draw): Table 1's (at every threshold of its filter and radius, for
    /// the threshold figures), the scene's own best and the best beyond the
    /// paper by both metrics, the filter study's (`by_filter`,
    /// `variation_by_radius`), and [`Selection::originals`].
    pub fn configs(&self, scene: &str, noise: &str) -> Vec<Config> {
        let mut all: BTreeMap<String, Config> = BTreeMap::new();
        for &method in Method::ALL {
            for metric in Metric::ALL {
                let key = (noise.to_string(), method, metric);
                let own = (scene.to_string(), noise.to_string(), method, metric);
                if let Some(c) = self
                    .paper
                    .get(&key)
                    .filter(|c| c.config.threshold.is_some())
                {
                    for &t in &self.thresholds {
                        let c = Config {
                            threshold: Some(t),
                            ..c.config.clone()
                        };
                        all.insert(c.fields(), c);
                    }
                }
                for c in [
                    self.paper.get(&key),
                    self.beyond.get(&key),
                    self.per_scene.get(&own),
                ]
                .into_iter()
                .flatten()
                {
                    all.insert(c.config.fields(), c.config.clone());
                }
                for filter in PAPER_FILTERS {
                    if let Some(c) =
                        self.by_filter
                            .get(&(noise.to_string(), method, metric, filter))
                    {
                        all.insert(c.config.fields(), c.config.clone());
                    }
                }
            }
        }
        let of_noise = (self.variation_by_radius.iter()).filter(|((n, ..), _)| n == noise);
        for (_, c) in of_noise {
            all.insert(c.config.fields(), c.config.clone());
        }
        for c in self.originals() {
            all.insert(c.fields(), c);
        }
        all.into_values().collect()
    }

    /// Every setting of a noise's tie sets (more than one setting each), for
    /// the tie-timing campaign, in a stable order.
    pub fn tie_sets(&self, noise: &str) -> Vec<Config> {
        let mut all: BTreeMap<String, Config> = BTreeMap::new();
        let choices = (self.paper.iter().chain(&self.beyond))
            .filter(|((n, ..), _)| n == noise)
            .map(|(_, c)| c)
            .chain(
                (self.per_scene.iter())
                    .filter(|((_, n, ..), _)| n == noise)
                    .map(|(_, c)| c),
            );
        for c in choices.filter(|c| c.tie_set.len() > 1) {
            for member in &c.tie_set {
                all.insert(member.fields(), member.clone());
            }
        }
        all.into_values().collect()
    }

    /// The configurations timed for a noise: Table 1's by both metrics, and
    /// for the first noise the discrimination at t = 5 with the Gaussian
    /// filter at r ≥ 0.05 (the paper's "2× faster" claim).
    pub fn timed(&self, noise: &str) -> Vec<Config> {
        let mut all: Vec<Config> = Vec::new();
        for &m in Method::ALL {
            for metric in Metric::ALL {
                if let Some(c) = self.paper.get(&(noise.to_string(), m, metric))
                    && !all.contains(&c.config)
                {
                    all.push(c.config.clone());
                }
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::{ROW_HEADER, Setting, TIE_TIMING_HEADER, TieRole, TieTiming};

    fn row(scene: &str, seed: u64, config: Config, uqi: f64, smoothed: f64) -> Row {
        Row {
            setting: Setting {
                scene: scene.into(),
                size: "64x48".into(),
                seed,
                noise: "gaussian σ=10".into(),
            },
            config,
            uqi,
            uqi_windowed: Some(uqi - 0.5),
            psnr: 30.0,
            smoothed,
            uqi_noisy: 0.9,
            uqi_windowed_noisy: Some(0.4),
        }
    }

    fn config(method: Method, radius: f64, threshold: Option<f64>) -> Config {
        Config {
            filter: Filter::Gaussian,
            sigma_c: PAPER_SIGMA_C,
            method,
            radius,
            threshold,
        }
    }

    fn choose(rows: &[Row], tolerance: f64, times: &TieTimes) -> Option<Choice> {
        let refs: Vec<&Row> = rows.iter().collect();
        let grid = Grid {
            radii: (0.01, 0.05),
            thresholds: (0.0, 8.0),
        };
        let method = |m| rows.iter().filter(move |r: &&Row| r.config.method == m);
        let pick = Pick {
            noise: "gaussian σ=10",
            scenes: 1,
            metric: Metric::Global,
            tolerance,
            originals: &Originals::of(&refs),
            grid: &grid,
            times,
        };
        best(method(Method::Discrimination), &pick)
    }

    #[test]
    fn the_identity_and_the_original_are_never_best() {
        let d = |r, t| config(Method::Discrimination, r, Some(t));
        let rows = vec![
            row("a", 1, config(Method::Original, 0.03, None), 0.97, 1.0),
            // Nothing smoothed: the input, whatever its score.
            row("a", 1, d(0.03, 0.0), 0.99, 0.0),
            // Everything smoothed: the original's very score.
            row("a", 1, d(0.03, 8.0), 0.97, 1.0),
            row("a", 1, d(0.03, 4.0), 0.95, 0.5),
            row("a", 1, d(0.03, 5.0), 0.96, 0.7),
        ];
        let c = choose(&rows, 0.0, &TieTimes::default()).unwrap();
        assert_eq!(c.config, d(0.03, 5.0));
        assert_eq!(c.tied, 0);
        assert_eq!(c.degenerate_above, Some((Degenerate::Identity, 0.99)));
        assert!(c.edges.is_empty());
        // t = 0 is flagged by the setting: variation smooths every point at
        // R/20 (a few of them with a neighbour that close), the original
        // method at R/20, whatever it scores.
        let v = config(Method::Variation, 0.03, Some(0.0));
        let originals = Originals::of(&[]);
        let tiny_ball = row("a", 1, v.clone(), 0.9000004, 0.001);
        assert_eq!(originals.degenerate(&tiny_ball), Some(Degenerate::Original));
        let smoothing = row(
            "a",
            1,
            Config {
                threshold: Some(0.25),
                ..v
            },
            0.9000004,
            0.001,
        );
        assert_eq!(originals.degenerate(&smoothing), None);
    }

    /// Tie timings: each (configuration, its runs' times), and the
    /// reference's medians first and last in the rounds.
    fn timings(members: &[(Config, &[f64])], reference: (f64, f64)) -> TieTimes {
        let setting = row("a", 1, config(Method::Original, 0.03, None), 0.0, 1.0).setting;
        let run = |config: &Config, role, round, time_ms| TieTiming {
            setting: setting.clone(),
            config: config.clone(),
            role,
            round,
            time_ms,
        };
        let o = config(Method::Original, 0.03, None);
        let mut all = vec![
            run(&o, TieRole::ReferenceFirst, 0, reference.0),
            run(&o, TieRole::ReferenceLast, 0, reference.1),
        ];
        for (c, times) in members {
            for (round, &t) in times.iter().enumerate() {
                all.push(run(c, TieRole::Member, round, t));
            }
        }
        TieTimes::of(&all)
    }

    #[test]
    fn ties_go_to_the_fastest_then_the_best_score_and_edges_are_flagged() {
        let d = |r, t| config(Method::Discrimination, r, Some(t));
        let rows = vec![
            row("a", 1, d(0.05, 4.0), 0.9600, 0.5),
            row("a", 1, d(0.03, 4.0), 0.9597, 0.6),
            row("a", 1, d(0.03, 3.0), 0.9596, 0.4),
            row("a", 1, d(0.01, 2.0), 0.9500, 0.1),
            // Another draw does not choose.
            row("a", 2, d(0.01, 2.0), 0.9900, 0.1),
        ];
        let untimed = TieTimes::default();
        let clear = choose(&rows, 0.0, &untimed).unwrap();
        assert_eq!(clear.config, d(0.05, 4.0));
        assert_eq!(
            clear.edges,
            vec!["r = 0.05, the grid's largest".to_string()]
        );
        // Within 0.0005 three settings tie; untimed, the best score.
        let tie = choose(&rows, 0.0005, &untimed).unwrap();
        assert_eq!(
            (&tie.config, tie.tied, &tie.by_time),
            (&d(0.05, 4.0), 2, &None)
        );
        assert!(tie.describe().ends_with("(tie: 2 more within 0.0005; not timed: the best score) ⚠ r = 0.05, the grid's largest"), "{}", tie.describe());
        // Timed: the fastest median, whatever its radius (the floor is 1.05 here).
        let times = timings(
            &[
                (d(0.05, 4.0), &[400.0, 420.0, 390.0]),
                (d(0.03, 4.0), &[500.0, 480.0, 510.0]),
                (d(0.03, 3.0), &[300.0, 290.0, 330.0]),
            ],
            (100.0, 105.0),
        );
        assert_eq!(times.floor, 1.05);
        let fastest = choose(&rows, 0.0005, &times).unwrap();
        let by_time = ByTime {
            ms: 300.0,
            within_floor: 0,
            floor: 1.05,
        };
        assert_eq!(
            (&fastest.config, &fastest.by_time),
            (&d(0.03, 3.0), &Some(by_time))
        );
        // Within the floor of the fastest, the best score of them.
        let times = timings(
            &[
                (d(0.05, 4.0), &[312.0, 314.0, 316.0]),
                (d(0.03, 4.0), &[500.0]),
                (d(0.03, 3.0), &[300.0, 290.0, 330.0]),
            ],
            (105.0, 100.0),
        );
        let close = choose(&rows, 0.0005, &times).unwrap();
        let by_time = ByTime {
            ms: 314.0,
            within_floor: 1,
            floor: 1.05,
        };
        assert_eq!(
            (&close.config, &close.by_time),
            (&d(0.05, 4.0), &Some(by_time))
        );
        // A tie set half timed is decided by score.
        let times = timings(&[(d(0.03, 3.0), &[300.0])], (100.0, 100.0));
        assert_eq!(choose(&rows, 0.0005, &times).unwrap().config, d(0.05, 4.0));
    }

    #[test]
    fn the_tolerance_is_the_spread_of_a_difference_over_the_reported_draws() {
        let o = |r| config(Method::Original, r, None);
        let mut rows = Vec::new();
        // The level moves a lot from draw to draw, the difference little.
        for (draw, level, step) in [
            (1, 0.5, 0.0),
            (2, 0.90, 0.010),
            (3, 0.80, 0.012),
            (4, 0.95, 0.014),
        ] {
            rows.push(row("a", draw, o(0.01), level, 1.0));
            rows.push(row("a", draw, o(0.03), level + step, 1.0));
        }
        let refs: Vec<&Row> = rows.iter().collect();
        let t = tolerance(&refs, &["a".into()], "gaussian σ=10", Metric::Global);
        assert!((t - 0.002).abs() < 1e-9, "{t}");
    }

    /// Random scores on a coarse grid (so that many settings tie) and random
    /// tie timings, written as the experiment writes them: the lab's
    /// selection and `scripts/table1.py` must pick the same Table 1.
    #[test]
    fn table1_py_picks_what_the_lab_picks() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut random = move |n: u64| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) % n
        };
        let scenes = ["kinect-natural", "office-natural"];
        let noises = ["gaussian σ=10", "salt-pepper ρ=0.05"];
        let radii = [0.01, 0.03, 0.05];
        let thresholds = [0.0, 2.0, 4.0, 6.0, 8.0];
        let mut rows = Vec::new();
        for noise in noises {
            for scene in scenes {
                for seed in 1..=3 {
                    let setting = Setting {
                        scene: scene.into(),
                        size: "64x48".into(),
                        seed,
                        noise: noise.into(),
                    };
                    let mut configs = Vec::new();
                    for filter in PAPER_FILTERS {
                        for radius in radii {
                            configs.push(Config::paper_original(filter, radius));
                            for method in [Method::Discrimination, Method::Variation, Method::Batch]
                            {
                                if seed > 1 && method != Method::Batch {
                                    continue;
                                }
                                for t in thresholds {
                                    configs.push(Config {
                                        method,
                                        threshold: Some(t),
                                        ..Config::paper_original(filter, radius)
                                    });
                                }
                            }
                        }
                    }
                    for config in configs {
                        let uqi = 0.95 + random(12) as f64 * 0.0004;
                        let smoothed = match config.threshold {
                            Some(0.0) => 0.0,
                            _ => 0.1 + random(9) as f64 * 0.1,
                        };
                        rows.push(Row {
                            setting: setting.clone(),
                            config,
                            uqi,
                            uqi_windowed: Some(uqi - 0.4 - random(5) as f64 * 0.0007),
                            psnr: 30.0,
                            smoothed,
                            uqi_noisy: 0.9,
                            uqi_windowed_noisy: Some(0.4),
                        });
                    }
                }
            }
        }
        // Tie timings for every non-original setting of the first noise, and
        // for half of the second's (those tie sets are decided by score).
        let mut ties = Vec::new();
        for (n, noise) in noises.into_iter().enumerate() {
            let setting = rows
                .iter()
                .find(|r| r.setting.noise == noise)
                .unwrap()
                .setting
                .clone();
            let reference = Config::paper_original(paper_filter(noise), 0.03);
            for round in 0..3 {
                for (role, ms) in [
                    (TieRole::ReferenceFirst, 100.0),
                    (TieRole::ReferenceLast, 104.0 + n as f64),
                ] {
                    ties.push(TieTiming {
                        setting: setting.clone(),
                        config: reference.clone(),
                        role,
                        round,
                        time_ms: ms + random(3) as f64,
                    });
                }
                for r in rows
                    .iter()
                    .filter(|r| r.setting == setting && r.config.method != Method::Original)
                {
                    if n == 1 && random(2) == 0 {
                        continue;
                    }
                    let time_ms = 200.0 + random(40) as f64 * 5.0;
                    ties.push(TieTiming {
                        setting: setting.clone(),
                        config: r.config.clone(),
                        role: TieRole::Member,
                        round,
                        time_ms,
                    });
                }
            }
        }
        let folder =
            std::env::temp_dir().join(format!("colorsmooth-table1-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let results = folder.join("results.csv");
        let lines: Vec<String> = std::iter::once(ROW_HEADER.to_string())
            .chain(rows.iter().map(Row::csv))
            .collect();
        std::fs::write(&results, lines.join("\n") + "\n").unwrap();
        let lines: Vec<String> = std::iter::once(TIE_TIMING_HEADER.to_string())
            .chain(ties.iter().map(TieTiming::csv))
            .collect();
        std::fs::write(folder.join("tie-timings.csv"), lines.join("\n") + "\n").unwrap();
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/table1.py");
        let out = std::process::Command::new("python3")
            .arg(&script)
            .arg(&results)
            .output()
            .unwrap();
        std::fs::remove_dir_all(&folder).unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let python: BTreeSet<String> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| l.split(" | ").take(4).collect::<Vec<_>>().join(" | "))
            .collect();
        let axes = Axes {
            scenes: scenes.map(String::from).to_vec(),
            noises: noises.map(String::from).to_vec(),
            radii: radii.to_vec(),
            size: "64x48".into(),
            runs: 3,
            quick: false,
        };
        let selection = Selection::of(&rows, &axes, &TieTimes::of(&ties));
        let lab: BTreeSet<String> = (selection.paper.iter())
            .map(|((noise, method, metric), c)| {
                let t = c
                    .config
                    .threshold
                    .map_or(String::new(), |t| format!(", t = {t}"));
                format!(
                    "{noise} | {method} | by {} | {}, r = {}{t}",
                    metric.label(),
                    c.config.filter,
                    c.config.radius
                )
            })
            .collect();
        assert_eq!(lab.len(), 16);
        assert_eq!(lab, python);
        // The rule was exercised: ties decided by time and by score.
        let decided = |timed: bool| {
            selection
                .paper
                .values()
                .filter(|c| c.tied > 0 && c.by_time.is_some() == timed)
                .count()
        };
        assert!(
            decided(true) > 0 && decided(false) > 0,
            "{} {}",
            decided(true),
            decided(false)
        );
    }
}
