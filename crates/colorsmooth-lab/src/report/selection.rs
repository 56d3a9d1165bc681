//! Which configurations the report shows: the best per scene, noise,
//! filter and method, which the runner then re-seeds and times.

use super::*;

/// The configuration with the best UQI among `rows` (seed 1), the mean over
/// the scenes they cover.
pub(super) fn best<'a>(rows: impl Iterator<Item = &'a Row>) -> Option<Config> {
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
    pub(super) paper: BTreeMap<(String, Method), Config>,
    /// (scene, noise, method) → best at the paper's settings on that scene.
    pub(super) per_scene: BTreeMap<(String, String, Method), Config>,
    /// (noise, method) → best over everything swept.
    pub(super) beyond: BTreeMap<(String, Method), Config>,
    pub(super) radii: Vec<f64>,
    pub(super) first_noise: String,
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
                let c = Config::paper_original(filter, radius);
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
