//! The report's tables: Table 1 at the paper's settings, per scene,
//! beyond the paper, and the windowed UQI against the paper's values.

use super::*;

pub(super) fn table_1(md: &mut String, data: &Data, selection: &Selection) {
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

pub(super) fn per_scene(md: &mut String, data: &Data, selection: &Selection) {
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

pub(super) fn beyond(md: &mut String, data: &Data, selection: &Selection) {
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
pub(super) fn filter_peaks(data: &Data, scene: &str, noise: &str) -> Vec<(Filter, f64, f64)> {
    PAPER_FILTERS
        .iter()
        .filter_map(|&filter| {
            data.axes
                .radii
                .iter()
                .filter_map(|&radius| {
                    let c = Config::paper_original(filter, radius);
                    let s = data.score(&[scene.to_string()], noise, &c)?;
                    Some((filter, radius, s.uqi.0))
                })
                .max_by(|a, b| a.2.total_cmp(&b.2))
        })
        .collect()
}
