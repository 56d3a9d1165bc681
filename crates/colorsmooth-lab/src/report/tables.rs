//! The report's tables: Table 1 at the paper's settings, per scene,
//! beyond the paper, and the windowed UQI against the paper's values; each
//! selected by both metrics.

use super::*;

/// The cell of a choice: its configuration with its flags, and the flagged
/// setting above it when there is one.
fn choice_cell(c: &Choice) -> String {
    let mut s = c.describe();
    if let Some((what, score)) = c.degenerate_above {
        let what = match what {
            Degenerate::Identity => "the input itself",
            Degenerate::Original => "a setting equal to the original",
        };
        let _ = write!(
            s,
            " ({what} scores {} on the selection draw)",
            fmt(score, 4)
        );
    }
    s
}

pub(super) fn table_1(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    let _ = writeln!(
        md,
        "## Table 1 at the paper's settings\n\nPer noise the paper's filter (Gaussian for Gaussian noise, bilateral for the others) at σc = {PAPER_SIGMA_C}; per method and metric the radius and threshold with the best score on the selection draw, pooled over the scenes (mean), then reported over the other draws. \"× original\" is the median of the paired ratios to the original method at the same filter and radius (IQR in brackets); \"× original row\" is a ratio of medians, the median time over the original row's of the same noise and metric, which is how the paper's own ratio must be read (its rows use different radii). \"ours / paper\" divides our score in the selecting index (UQI in UQI rows, UQI_w in UQI_w rows) by the paper's UQI.\n"
    );
    let _ = writeln!(
        md,
        "| noise | method | selected by | configuration | UQI | UQI_w | scenes | noisy UQI / UQI_w | the paper | ours / paper (the selecting index) | time ms | × original | × original row | paper: s, × original row |"
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for noise in &axes.noises {
        for metric in Metric::ALL {
            let original_row = selection
                .paper
                .get(&(noise.clone(), Method::Original, metric))
                .and_then(|c| data.time(noise, &c.config, Variant::Ours))
                .map(|t| t.ms);
            for &method in Method::ALL {
                let Some(choice) = selection.paper.get(&(noise.clone(), method, metric)) else {
                    continue;
                };
                let Some(score) = data.score(&axes.scenes, noise, &choice.config) else {
                    continue;
                };
                let paper = paper_row(noise, method);
                let time = data.time(noise, &choice.config, Variant::Ours);
                let paper_original = paper_row(noise, Method::Original).map(|p| p.seconds);
                let _ = writeln!(
                    md,
                    "| {noise} | {method} | {} | {} | {} | {} | {} | {} / {} | {} | {} | {} | {} | {} | {} |",
                    metric.label(),
                    choice_cell(choice),
                    score.show(Metric::Global),
                    score.show(Metric::Windowed),
                    score.scenes(metric),
                    opt4(score.noisy(Metric::Global)),
                    opt4(score.noisy(Metric::Windowed)),
                    paper.map_or("–".into(), |p| format!("{}, UQI {}", p.config, p.uqi)),
                    paper
                        .zip(score.mean(metric))
                        .map_or("–".into(), |(p, u)| fmt(u / p.uqi, 2)),
                    time.as_ref().map_or("–".into(), |t| fmt(t.ms, 0)),
                    time.as_ref().map_or("–".into(), Timed::show_ratio),
                    time.as_ref()
                        .zip(original_row)
                        .map_or("–".into(), |(t, o)| fmt(t.ms / o, 2)),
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
    }
    let _ = writeln!(md);
}

pub(super) fn per_scene(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    let _ = writeln!(
        md,
        "## Per scene, at the paper's settings\n\nEach scene's own best configuration per method and metric (chosen on the selection draw); scores mean ± sd over the reported draws.\n"
    );
    for scene in &axes.scenes {
        let _ = writeln!(
            md,
            "### {scene}\n\n| noise | method | selected by | configuration | UQI | UQI_w | noisy UQI / UQI_w | smoothed |\n|---|---|---|---|---|---|---|---|"
        );
        for noise in &axes.noises {
            for metric in Metric::ALL {
                for &method in Method::ALL {
                    let key = (scene.clone(), noise.clone(), method, metric);
                    let Some(choice) = selection.per_scene.get(&key) else {
                        continue;
                    };
                    let scenes = std::slice::from_ref(scene);
                    let Some(score) = data.score(scenes, noise, &choice.config) else {
                        continue;
                    };
                    let _ = writeln!(
                        md,
                        "| {noise} | {method} | {} | {} | {} | {} | {} / {} | {:.0} % |",
                        metric.label(),
                        choice_cell(choice),
                        score.show(Metric::Global),
                        score.show(Metric::Windowed),
                        opt4(score.noisy(Metric::Global)),
                        opt4(score.noisy(Metric::Windowed)),
                        100.0 * score.smoothed
                    );
                }
            }
        }
        let _ = writeln!(md);
    }
}

pub(super) fn beyond(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
    if data.rows.iter().all(|r| at_paper_settings(&r.config)) {
        return;
    }
    let _ = writeln!(
        md,
        "## Beyond the paper: the best over everything swept\n\nAll filters (the median included) and σc ∈ {{1, 5, 10, 20}}, pooled over the scenes. Not the paper's settings: this is what colorsmooth offers.\n\n| noise | method | selected by | best configuration | UQI | UQI_w | gain over Table 1 |\n|---|---|---|---|---|---|---|"
    );
    for noise in &axes.noises {
        for metric in Metric::ALL {
            for &method in Method::ALL {
                let key = (noise.clone(), method, metric);
                let (Some(choice), Some(paper)) =
                    (selection.beyond.get(&key), selection.paper.get(&key))
                else {
                    continue;
                };
                let (Some(score), Some(base)) = (
                    data.score(&axes.scenes, noise, &choice.config),
                    data.score(&axes.scenes, noise, &paper.config),
                ) else {
                    continue;
                };
                let gain = score.mean(metric).zip(base.mean(metric));
                let _ = writeln!(
                    md,
                    "| {noise} | {method} | {} | {} | {} | {} | {} |",
                    metric.label(),
                    choice_cell(choice),
                    score.show(Metric::Global),
                    score.show(Metric::Windowed),
                    gain.map_or("–".into(), |(a, b)| format!("{:+.4}", a - b))
                );
            }
        }
    }
    let _ = writeln!(md);
}

/// Does the windowed UQI explain the paper's low values? Per noise, the
/// paper's four values beside our global UQI of Table 1's rows chosen by
/// UQI, and our UQI_w of those chosen by UQI_w.
pub(super) fn windowed_range(md: &mut String, data: &Data, selection: &Selection) {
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
            for metric in Metric::ALL {
                let Some(choice) = selection.paper.get(&(noise.clone(), method, metric)) else {
                    continue;
                };
                if let Some(s) = data.score(&axes.scenes, noise, &choice.config) {
                    match metric {
                        Metric::Global => global.extend(s.mean(metric)),
                        Metric::Windowed => windowed.extend(s.mean(metric)),
                    }
                    input.extend(s.noisy(Metric::Windowed));
                }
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
        "## Does the windowed UQI explain the paper's values?\n\nThe paper's Table 1 reports UQI 0.36–0.69. Per noise, its four methods' values beside ours for Table 1's rows (the four methods, pooled over the scenes; UQI of the rows chosen by UQI, UQI_w of those chosen by UQI_w):\n\n| noise | the paper | our UQI | our UQI_w | UQI_w of the noisy input |\n|---|---|---|---|---|\n{}\n\nA window on a uniform surface has a clean variance near 0, so its Q is near 0 whatever the filter does (the covariance with a near-constant is near 0): the windowed index scores mostly how much of the scene is textured, and rewards the filter only on textured windows. The paper does not say which form it used.\n",
        lines.join("\n")
    );
}

/// Per paper filter, the original method's radius chosen on the selection
/// draw by `metric` (the selection's rule) and its score over the reported
/// draws.
pub(super) fn filter_peaks(
    data: &Data,
    selection: &Selection,
    scene: &str,
    noise: &str,
    metric: Metric,
) -> Vec<(Filter, f64, f64)> {
    PAPER_FILTERS
        .iter()
        .filter_map(|&filter| {
            let key = (scene.to_string(), noise.to_string(), metric, filter);
            let c = &selection.peaks.get(&key)?.config;
            let s = data.score(&[scene.to_string()], noise, c)?;
            Some((filter, c.radius, s.mean(metric)?))
        })
        .collect()
}
