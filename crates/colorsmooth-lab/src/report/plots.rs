//! The report's SVG plots: the paper's figures at our settings, each under
//! both metrics where it scores — UQI against the radius per filter (its
//! Fig. 5, with the σc sweep of Fig. 4 when the run has it), per method and
//! filter (Figs. 7–15), against the threshold (with the original's and the
//! noisy input's levels), and the points smoothed (Fig. 6).

use super::*;

/// A flat line at `level` across `xs`: a reference (the noisy input, the original).
fn level(name: String, xs: &[f64], level: f64) -> Series {
    Series::new(name, xs.iter().map(|&x| (x, level)).collect())
}

/// The series of `configs` against `x`, scored by `metric` over the reported draws.
fn scored(
    data: &Data,
    noise: &str,
    metric: Metric,
    name: String,
    configs: impl Iterator<Item = (f64, Config)>,
) -> Series {
    let mut s = Series::new(name, Vec::new());
    for (x, c) in configs {
        if let Some(v) = data
            .score(&data.axes.scenes, noise, &c)
            .and_then(|s| s.get(metric))
        {
            s.points.push((x, v.0));
            s.errors.push((v.1, v.1));
        }
    }
    s
}

pub(super) fn plots(out: &Path, md: &mut String, data: &Data, selection: &Selection) -> Result<()> {
    let axes = data.axes;
    let mut figure =
        |name: String, title: &str, x: &str, y: &str, series: Vec<Series>| -> Result<()> {
            if series.iter().all(|s| s.points.len() < 2) {
                return Ok(());
            }
            chart(&out.join("plots").join(&name), title, x, y, series)?;
            let _ = writeln!(md, "![{title}](plots/{name})\n");
            Ok(())
        };
    let thresholds: Vec<f64> = {
        let t: BTreeSet<u64> = (data.rows.iter())
            .filter_map(|r| r.config.threshold.map(f64::to_bits))
            .collect();
        let mut t: Vec<f64> = t.into_iter().map(f64::from_bits).collect();
        t.sort_by(f64::total_cmp);
        t
    };
    let noisy = |noise: &str, metric: Metric| {
        let c = Config::paper_original(Filter::Gaussian, axes.radii[0]);
        data.score(&axes.scenes, noise, &c)
            .and_then(|s| s.noisy(metric))
    };
    for metric in Metric::ALL {
        let label = metric.label();
        for (k, noise) in axes.noises.iter().enumerate() {
            let Some(input) = noisy(noise, metric) else {
                continue;
            };
            // Fig. 5: the original method against the radius, per filter.
            let mut series: Vec<Series> = PAPER_FILTERS
                .iter()
                .map(|&f| {
                    let configs = axes
                        .radii
                        .iter()
                        .map(|&r| (r, Config::paper_original(f, r)));
                    scored(data, noise, metric, f.to_string(), configs)
                })
                .collect();
            series.push(level("noisy input".into(), &axes.radii, input));
            figure(
                format!("{label}_radius_{k}.svg"),
                &format!(
                    "{label} vs radius, original method, σc = 5, {noise} (mean ± sd over the reported draws)"
                ),
                "radius (m)",
                label,
                series,
            )?;
            // Fig. 4: the bilateral's σc, when the run swept it.
            let sigmas: BTreeSet<u64> = (data.rows.iter())
                .filter(|r| r.config.filter == Filter::Bilateral)
                .map(|r| r.config.sigma_c.to_bits())
                .collect();
            if sigmas.len() > 1 {
                let series = sigmas
                    .iter()
                    .map(|&bits| {
                        let sigma_c = f64::from_bits(bits);
                        let configs = axes.radii.iter().map(|&r| {
                            let c = Config {
                                sigma_c,
                                ..Config::paper_original(Filter::Bilateral, r)
                            };
                            (r, c)
                        });
                        scored(data, noise, metric, format!("σc = {sigma_c}"), configs)
                    })
                    .collect();
                figure(
                    format!("{label}_sigma_c_{k}.svg"),
                    &format!("{label} vs radius, bilateral original, per σc, {noise}"),
                    "radius (m)",
                    label,
                    series,
                )?;
            }
            // Figs. 7–15: each method, per filter, its best threshold at each radius.
            for method in [Method::Discrimination, Method::Variation, Method::Batch] {
                let series = PAPER_FILTERS
                    .iter()
                    .map(|&filter| {
                        let points = axes
                            .radii
                            .iter()
                            .filter_map(|&radius| {
                                data.rows
                                    .iter()
                                    .filter(|r| {
                                        r.setting.noise == *noise
                                            && r.setting.seed == SWEEP_SEED
                                            && r.setting.scene == axes.scenes[0]
                                            && r.config.method == method
                                            && r.config.filter == filter
                                            && r.config.sigma_c == PAPER_SIGMA_C
                                            && r.config.radius == radius
                                    })
                                    .filter_map(|r| metric.of(r))
                                    .max_by(f64::total_cmp)
                                    .map(|v| (radius, v))
                            })
                            .collect();
                        Series::new(format!("{filter}, best t"), points)
                    })
                    .chain([level("noisy input".into(), &axes.radii, input)])
                    .collect();
                figure(
                    format!("{label}_{method}_{k}.svg"),
                    &format!(
                        "{label} vs radius, {method}, the best threshold per radius, {noise}, {} (selection draw)",
                        axes.scenes[0]
                    ),
                    "radius (m)",
                    label,
                    series,
                )?;
            }
            // Against the threshold at Table 1's filter and radius, with
            // the original's level there and the input's.
            let mut series = Vec::new();
            for method in [Method::Discrimination, Method::Variation, Method::Batch] {
                let Some(best) = selection.paper.get(&(noise.clone(), method, metric)) else {
                    continue;
                };
                let configs = thresholds.iter().map(|&t| {
                    let c = Config {
                        threshold: Some(t),
                        ..best.config.clone()
                    };
                    (t, c)
                });
                let name = format!("{method}, {}", best.config.original().describe());
                series.push(scored(data, noise, metric, name, configs));
            }
            if let Some(original) = selection
                .paper
                .get(&(noise.clone(), Method::Original, metric))
                .and_then(|c| {
                    let s = data.score(&axes.scenes, noise, &c.config)?;
                    Some((c, s.mean(metric)?))
                })
            {
                let name = format!("original, {}", original.0.config.describe());
                series.push(level(name, &thresholds, original.1));
            }
            series.push(level("noisy input".into(), &thresholds, input));
            figure(
                format!("{label}_threshold_{k}.svg"),
                &format!(
                    "{label} vs threshold at Table 1's filter and radius, {noise} (mean ± sd over the reported draws)"
                ),
                "entropy threshold (bits)",
                label,
                series,
            )?;
        }
    }
    // Fig. 6: the points smoothed against the threshold, per noise and radius.
    for (k, noise) in axes.noises.iter().enumerate() {
        let filter = paper_filter(noise);
        let series = axes
            .radii
            .iter()
            .map(|&radius| {
                let mut s = Series::new(format!("r = {radius}"), Vec::new());
                for &t in &thresholds {
                    let c = Config {
                        filter,
                        sigma_c: PAPER_SIGMA_C,
                        method: Method::Discrimination,
                        radius,
                        threshold: Some(t),
                    };
                    if let Some(score) = data.score(&axes.scenes, noise, &c) {
                        s.points.push((t, 100.0 * score.smoothed));
                    }
                }
                s
            })
            .collect();
        figure(
            format!("smoothed_threshold_{k}.svg"),
            &format!(
                "Points smoothed vs threshold, discrimination, {noise}, pooled over the scenes"
            ),
            "entropy threshold (bits)",
            "% smoothed",
            series,
        )?;
    }
    Ok(())
}
