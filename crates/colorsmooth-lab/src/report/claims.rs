//! One verdict per claim of the paper, with its condition, under each
//! metric: the configurations chosen by it on the selection draw, scored by
//! it over the reported draws.

use super::*;

pub(super) fn claims(md: &mut String, data: &Data, selection: &Selection) {
    for metric in Metric::ALL {
        let _ = writeln!(md, "### Selected and scored by {}\n", metric.label());
        claims_by(md, data, selection, metric);
    }
}

fn claims_by(md: &mut String, data: &Data, selection: &Selection, metric: Metric) {
    let axes = data.axes;
    let edge = |r: f64| {
        if Some(&r) == axes.radii.first() {
            " ⚠ the grid's smallest radius"
        } else if Some(&r) == axes.radii.last() {
            " ⚠ the grid's largest radius"
        } else {
            ""
        }
    };
    // 1–3: the best filter per noise, per scene and noise level.
    for (fam, want, claim) in [
        (
            "gaussian",
            Filter::Gaussian,
            "The Gaussian filter is the best for Gaussian noise",
        ),
        (
            "salt-pepper",
            Filter::Bilateral,
            "The bilateral filter is the best for salt-and-pepper noise",
        ),
        (
            "vignetting",
            Filter::Bilateral,
            "The bilateral filter is the best for vignetting",
        ),
    ] {
        let mut cases = Vec::new();
        for noise in axes.noises.iter().filter(|n| family(n) == fam) {
            for scene in &axes.scenes {
                let peaks = filter_peaks(data, scene, noise, metric);
                let input = data
                    .score(
                        std::slice::from_ref(scene),
                        noise,
                        &Config::paper_original(want, axes.radii[0]),
                    )
                    .and_then(|s| s.noisy(metric));
                if let Some(top) = peaks.iter().max_by(|a, b| a.2.total_cmp(&b.2)) {
                    let list: Vec<String> = peaks
                        .iter()
                        .map(|(f, r, u)| format!("{f} {} (r = {r}{})", fmt(*u, 4), edge(*r)))
                        .collect();
                    // A filter that lowers the score below the input's helps
                    // nothing; a lead within the tolerance is a tie.
                    let helps = input.is_none_or(|i| top.2 > i);
                    let tolerance = selection
                        .paper
                        .get(&(noise.clone(), Method::Original, metric))
                        .map_or(0.0, |c| c.tolerance);
                    let runner_up = (peaks.iter())
                        .filter(|p| p.0 != top.0)
                        .map(|p| p.2)
                        .max_by(f64::total_cmp);
                    let clear = runner_up.is_none_or(|r| top.2 - r > tolerance);
                    cases.push((
                        top.0 == want && helps && clear,
                        format!(
                            "{scene}, {noise}: {}; the noisy input {}{}",
                            list.join(", "),
                            opt4(input),
                            if clear {
                                ""
                            } else {
                                " (a tie within the tolerance)"
                            }
                        ),
                    ));
                }
            }
        }
        write_claim(
            md,
            claim,
            &format!(
                "original method, σc = {PAPER_SIGMA_C}, each filter at its best radius, mean over the reported draws; holds when that filter is best by more than the tolerance and scores above the noisy input"
            ),
            &cases,
        );
    }
    // 4: the score against the radius.
    let mut cases = Vec::new();
    for noise in &axes.noises {
        for scene in &axes.scenes {
            let want = if family(noise) == "gaussian" {
                0.03
            } else {
                axes.radii[0]
            };
            for (f, r, _) in filter_peaks(data, scene, noise, metric) {
                cases.push((
                    r == want,
                    format!("{scene}, {noise}, {f}: best r = {r}{}", edge(r)),
                ));
            }
        }
    }
    write_claim(
        md,
        &format!(
            "{} peaks at r = 0.03 for Gaussian noise and falls with the radius for salt-and-pepper noise and vignetting",
            metric.label()
        ),
        "original method, each filter's best radius, mean over the reported draws",
        &cases,
    );
    // 5: discrimination at t = 5.
    let noise = &selection.first_noise;
    let mut cases = Vec::new();
    for c in selection.timed(noise).iter().filter(|c| {
        c.method == Method::Discrimination
            && c.threshold == Some(5.0)
            && c.filter == Filter::Gaussian
    }) {
        let (Some(t), Some(s)) = (
            data.time(noise, c, Variant::Ours),
            data.score(&axes.scenes[..1.min(axes.scenes.len())], noise, c),
        ) else {
            continue;
        };
        cases.push((
            (0.33..=0.67).contains(&t.ratio) && (0.25..=0.75).contains(&s.smoothed),
            format!(
                "r = {}: × {} of the original's time, {:.0} % smoothed",
                c.radius,
                t.show_ratio(),
                100.0 * s.smoothed
            ),
        ));
    }
    if metric == Metric::Global {
        write_claim(
            md,
            "Discrimination at t = 5 takes about half the original's time and smooths about half of the points",
            &format!(
                "Gaussian filter, {noise}, {}; holds when the median paired time ratio is 0.33–0.67 and 25–75 % are smoothed",
                axes.scenes.first().map_or("", String::as_str)
            ),
            &cases,
        );
    }
    // 6: variation has the best score; 7: at 3–4× the time; 8: batch close
    // at less time; 9: batch below the original's time; 10: the entropy
    // methods beat the original.
    let (mut best_v, mut slow, mut batch, mut fast, mut beat) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for noise in &axes.noises {
        let chosen = |m: Method| {
            let c = selection.paper.get(&(noise.clone(), m, metric))?;
            let s = data.score(&axes.scenes, noise, &c.config)?;
            Some((c, s.get(metric)?))
        };
        let scores: Vec<(Method, &Choice, (f64, f64))> = Method::ALL
            .iter()
            .filter_map(|&m| chosen(m).map(|(c, s)| (m, c, s)))
            .collect();
        let tolerance = scores.first().map_or(0.0, |s| s.1.tolerance);
        if let Some(top) = scores.iter().max_by(|a, b| a.2.0.total_cmp(&b.2.0)) {
            let list: Vec<String> = scores
                .iter()
                .map(|(m, _, u)| format!("{m} {}", pm(*u, 2)))
                .collect();
            let runner_up = scores
                .iter()
                .filter(|s| s.0 != top.0)
                .map(|s| s.2.0)
                .max_by(f64::total_cmp);
            let clear = runner_up.is_none_or(|r| top.2.0 - r > tolerance);
            best_v.push((
                top.0 == Method::Variation && clear,
                format!(
                    "{noise}: {}{}",
                    list.join(", "),
                    if clear {
                        ""
                    } else {
                        " (a tie within the tolerance)"
                    }
                ),
            ));
            if let Some(o) = scores.iter().find(|s| s.0 == Method::Original) {
                for (m, _, u) in scores.iter().filter(|s| s.0 != Method::Original) {
                    beat.push((
                        u.0 - o.2.0 > tolerance,
                        format!("{noise}, {m}: {:+.4}", u.0 - o.2.0),
                    ));
                }
            }
        }
        let (Some((vc, vs)), Some((bc, bs))) = (chosen(Method::Variation), chosen(Method::Batch))
        else {
            continue;
        };
        let ours = data.time(noise, &vc.config, Variant::Ours);
        if let (Some(o), Some(n)) = (&ours, data.time(noise, &vc.config, Variant::Naive)) {
            slow.push((
                (2.5..=5.0).contains(&n.ratio),
                format!(
                    "{noise} ({}): as the paper describes it × {}, ours × {}",
                    vc.config.describe(),
                    n.show_ratio(),
                    o.show_ratio()
                ),
            ));
        }
        if let (Some(b), Some(v)) = (data.time(noise, &bc.config, Variant::Ours), &ours) {
            batch.push((
                (vs.0 - bs.0).abs() <= 0.005 && b.ratio < v.ratio,
                format!(
                    "{noise}: batch {} vs variation {}, time × {} vs × {}",
                    fmt(bs.0, 4),
                    fmt(vs.0, 4),
                    b.show_ratio(),
                    v.show_ratio()
                ),
            ));
            fast.push((
                b.ratio_iqr.1 < 1.0,
                format!("{noise} ({}): × {}", bc.config.describe(), b.show_ratio()),
            ));
        }
    }
    let label = metric.label();
    write_claim(
        md,
        &format!("Variation gives the best {label} of the four methods"),
        "Table 1's configurations, pooled over scenes, mean ± sd over the reported draws; holds when variation leads by more than the tolerance",
        &best_v,
    );
    write_claim(
        md,
        "Variation is 3–4× slower than the original",
        "Table 1's variation configuration, median paired ratio to the original at the same filter and radius; holds when the paper's algorithm (a query per radius) is 2.5–5× the original (the speed figure judges it over the radii)",
        &slow,
    );
    write_claim(
        md,
        "Batch comes close to variation's score in less time",
        "Table 1's configurations; holds when the scores are within 0.005 and batch's median paired ratio is below variation's",
        &batch,
    );
    write_claim(
        md,
        "Batch is faster than the original (§7.4)",
        "Table 1's batch configuration; holds when the upper quartile of its paired ratios is below 1",
        &fast,
    );
    write_claim(
        md,
        "The entropy methods improve on the original method",
        "Table 1's configurations; holds when the method's score exceeds the original's by more than the tolerance",
        &beat,
    );
    let _ = writeln!(md);
}
