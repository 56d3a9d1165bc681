//! The report's SVG plots.

use super::*;

pub(super) fn plots(out: &Path, md: &mut String, data: &Data, selection: &Selection) -> Result<()> {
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
                    let c = Config::paper_original(filter, radius);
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
