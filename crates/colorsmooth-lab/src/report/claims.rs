//! One verdict per claim of the paper, with its condition, under each
//! metric: the configurations chosen by it on the selection draw, scored by
//! it over the reported draws.

use super::*;

pub(super) fn claims(md: &mut String, data: &Data, selection: &Selection) {
    let mut ledger = Ledger::default();
    let mut cases = String::new();
    for metric in Metric::ALL {
        let _ = writeln!(cases, "### Selected and scored by {}\n", metric.label());
        claims_by(&mut cases, &mut ledger, data, selection, metric);
    }
    let _ = writeln!(
        md,
        "| claim | by UQI | by UQI_w |\n|---|---|---|\n{}\n",
        ledger.rows()
    );
    md.push_str(&cases);
}

/// Every claim's verdict under each metric, in the order judged: the
/// summary table above the cases.
#[derive(Default)]
struct Ledger(Vec<(String, [Option<String>; 2])>);

impl Ledger {
    /// Writes the claim's line and records its verdict under `metric`.
    fn write(
        &mut self,
        md: &mut String,
        metric: Metric,
        claim: &str,
        condition: &str,
        cases: &[Case],
    ) {
        write_claim(md, claim, condition, cases);
        let cell = match cases {
            [] => verdict(cases).to_string(),
            _ => format!("{}, {} of {}", verdict(cases), holds(cases), cases.len()),
        };
        let at = match self.0.iter().position(|(c, _)| c == claim) {
            Some(at) => at,
            None => {
                self.0.push((claim.to_string(), [None, None]));
                self.0.len() - 1
            }
        };
        self.0[at].1[metric as usize] = Some(cell);
    }

    fn rows(&self) -> String {
        let cell = |c: &Option<String>| c.clone().unwrap_or_else(|| "—".into());
        (self.0.iter())
            .map(|(claim, v)| format!("| {claim} | {} | {} |", cell(&v[0]), cell(&v[1])))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

fn claims_by(
    md: &mut String,
    ledger: &mut Ledger,
    data: &Data,
    selection: &Selection,
    metric: Metric,
) {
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
                let peaks = filter_peaks(data, selection, scene, noise, metric);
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
                    // A filter that does not lift the score above the input's
                    // by more than the tolerance helps nothing; a lead within
                    // the tolerance is a tie.
                    let tolerance = selection
                        .paper
                        .get(&(noise.clone(), Method::Original, metric))
                        .map_or(0.0, |c| c.tolerance);
                    let helps = input.is_none_or(|i| top.2 - i > tolerance);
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
        ledger.write(
            md,
            metric,
            claim,
            &format!(
                "original method, σc = {PAPER_SIGMA_C}, each filter at its radius chosen on the selection draw, scored over the reported draws; holds when that filter is best by more than the tolerance and scores above the noisy input by more than the tolerance"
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
            for (f, r, _) in filter_peaks(data, selection, scene, noise, metric) {
                cases.push((
                    r == want,
                    format!("{scene}, {noise}, {f}: best r = {r}{}", edge(r)),
                ));
            }
        }
    }
    ledger.write(
        md,
        metric,
        "The score peaks at r = 0.03 for Gaussian noise and falls with the radius for salt-and-pepper noise and vignetting",
        "original method, each filter's radius chosen on the selection draw (ties by the selection's rule)",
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
        ledger.write(
            md,
            metric,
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
    let mut idle: Vec<&str> = Vec::new();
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
        let noisy = scores
            .first()
            .and_then(|s| data.score(&axes.scenes, noise, &s.1.config))
            .and_then(|s| s.noisy(metric));
        if let Some(top) = scores.iter().max_by(|a, b| a.2.0.total_cmp(&b.2.0)) {
            let list: Vec<String> = scores
                .iter()
                .map(|(m, _, u)| format!("{m} {}", pm(*u, 2)))
                .collect();
            let runner_up = scores
                .iter()
                .filter(|s| s.0 != top.0)
                .max_by(|a, b| a.2.0.total_cmp(&b.2.0));
            let clear = runner_up.is_none_or(|r| top.2.0 - r.2.0 > tolerance);
            let directions = match (scores.iter().find(|s| s.0 == Method::Variation), runner_up) {
                (Some(v), Some(r)) if top.0 == Method::Variation => scene_directions(
                    data,
                    noise,
                    metric,
                    &v.1.config,
                    &r.1.config,
                    "variation − the next best",
                ),
                (Some(v), _) => scene_directions(
                    data,
                    noise,
                    metric,
                    &v.1.config,
                    &top.1.config,
                    "variation − the best",
                ),
                _ => String::new(),
            };
            best_v.push((
                top.0 == Method::Variation && clear,
                format!(
                    "{noise}: {}{}{directions}",
                    list.join(", "),
                    if clear {
                        ""
                    } else {
                        " (a tie within the tolerance)"
                    }
                ),
            ));
            if let Some(o) = scores.iter().find(|s| s.0 == Method::Original) {
                for (m, c, u) in scores.iter().filter(|s| s.0 != Method::Original) {
                    // A method that only ties the noisy input improves nothing.
                    let input_tie = noisy.is_some_and(|n| (u.0 - n).abs() <= tolerance);
                    beat.push((
                        u.0 - o.2.0 > tolerance && !input_tie,
                        format!(
                            "{noise}, {m}: {:+.4}{}{}",
                            u.0 - o.2.0,
                            if input_tie {
                                " (a tie with the noisy input)"
                            } else {
                                ""
                            },
                            scene_directions(
                                data,
                                noise,
                                metric,
                                &c.config,
                                &o.1.config,
                                "method − original"
                            )
                        ),
                    ));
                }
            }
        }
        let (Some((vc, vs)), Some((bc, bs))) = (chosen(Method::Variation), chosen(Method::Batch))
        else {
            continue;
        };
        // Settings that only tie the input do nothing: their times say
        // nothing of what smoothing costs.
        if vc.ties_input || bc.ties_input {
            idle.push(noise.as_str());
            continue;
        }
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
                (vs.0 - bs.0).abs() <= tolerance && b.ratio * data.timing_floor < v.ratio,
                format!(
                    "{noise}: batch {} vs variation {}, time × {} vs × {}{}",
                    fmt(bs.0, 4),
                    fmt(vs.0, 4),
                    b.show_ratio(),
                    v.show_ratio(),
                    scene_directions(
                        data,
                        noise,
                        metric,
                        &bc.config,
                        &vc.config,
                        "batch − variation"
                    )
                ),
            ));
            fast.push((
                b.ratio * data.timing_floor < 1.0,
                format!("{noise} ({}): × {}", bc.config.describe(), b.show_ratio()),
            ));
        }
    }
    ledger.write(
        md,
        metric,
        "Variation gives the best score of the four methods",
        "Table 1's configurations, pooled over scenes, mean ± sd over the reported draws; holds when variation leads by more than the tolerance; the direction per scene beside",
        &best_v,
    );
    ledger.write(
        md,
        metric,
        "Variation is 3–4× slower than the original",
        &format!("Table 1's variation configuration, median paired ratio to the original at the same filter and radius; holds when the paper's algorithm (a query per radius) is 2.5–5× the original (the speed figure judges it over the radii){}", not_judged(&idle)),
        &slow,
    );
    ledger.write(
        md,
        metric,
        "Batch comes close to variation's score in less time",
        &format!(
            "Table 1's configurations; holds when the scores are within the tolerance and batch's median paired ratio is below variation's by more than the timing floor (×{}){}",
            fmt(data.timing_floor, 2),
            not_judged(&idle)
        ),
        &batch,
    );
    ledger.write(
        md,
        metric,
        "Batch is faster than the original (§7.4)",
        &format!(
            "Table 1's batch configuration; holds when its median paired ratio is below 1 by more than the timing floor (× {} < 1){}",
            fmt(data.timing_floor, 2),
            not_judged(&idle)
        ),
        &fast,
    );
    // §7.2, Gaussian noise: with variation the Gaussian and mean filters
    // beat their original and the bilateral does not; larger radii score better.
    let (mut filters, mut radii) = (Vec::new(), Vec::new());
    for noise in axes.noises.iter().filter(|n| family(n) == "gaussian") {
        let tolerance = selection
            .paper
            .get(&(noise.clone(), Method::Original, metric))
            .map_or(0.0, |c| c.tolerance);
        for filter in PAPER_FILTERS {
            let pooled = |m| {
                let c = selection
                    .by_filter
                    .get(&(noise.clone(), m, metric, filter))?;
                Some((c, data.score(&axes.scenes, noise, &c.config)?.mean(metric)?))
            };
            if let (Some((v, vs)), Some((o, os))) =
                (pooled(Method::Variation), pooled(Method::Original))
            {
                let gain = vs - os;
                filters.push((
                    (gain > tolerance) == (filter != Filter::Bilateral),
                    format!(
                        "{noise}, {filter}: variation {} ({}) − original {} ({}) = {gain:+.4}{}",
                        fmt(vs, 4),
                        v.config.describe(),
                        fmt(os, 4),
                        o.config.describe(),
                        scene_directions(
                            data,
                            noise,
                            metric,
                            &v.config,
                            &o.config,
                            "variation − original"
                        )
                    ),
                ));
            }
            let series: Vec<(f64, f64)> = (axes.radii.iter())
                .filter_map(|&r| {
                    let key = (noise.clone(), metric, filter, r.to_bits());
                    let c = selection.variation_by_radius.get(&key)?;
                    Some((r, data.score(&axes.scenes, noise, &c.config)?.mean(metric)?))
                })
                .collect();
            let best = series.iter().max_by(|a, b| a.1.total_cmp(&b.1));
            if let (Some(best), Some(last)) = (best, series.last()) {
                let listed: Vec<String> = (series.iter())
                    .map(|(r, u)| format!("r = {r} {}", fmt(*u, 4)))
                    .collect();
                radii.push((
                    best.1 - last.1 <= tolerance,
                    format!(
                        "{noise}, {filter}: {}; best r = {}",
                        listed.join(", "),
                        best.0
                    ),
                ));
            }
        }
    }
    ledger.write(
        md,
        metric,
        "With variation the Gaussian and mean filters score above their original, the bilateral does not (§7.2, Gaussian noise)",
        "each filter's best variation setting against its best original, chosen on the selection draw, pooled over the scenes; holds for the Gaussian and mean filters when variation leads by more than the tolerance, for the bilateral when it does not",
        &filters,
    );
    ledger.write(
        md,
        metric,
        "With variation larger radii give better scores, for every filter (§7.2, Gaussian noise)",
        "variation's best threshold at each radius, chosen on the selection draw, pooled over the scenes; holds when the grid's largest radius scores within the tolerance of the best radius",
        &radii,
    );
    ledger.write(
        md,
        metric,
        "The entropy methods improve on the original method",
        "Table 1's configurations; holds when the method's score exceeds the original's by more than the tolerance and is not within the tolerance of the noisy input's",
        &beat,
    );
    let _ = writeln!(md);
}

/// " (per scene, a − b: kinect-natural +0.0012, office-natural −0.0004)":
/// the direction of a pooled difference on each scene (mean over the
/// reported draws).
fn scene_directions(
    data: &Data,
    noise: &str,
    metric: Metric,
    a: &Config,
    b: &Config,
    what: &str,
) -> String {
    if data.axes.scenes.len() < 2 {
        return String::new();
    }
    let diffs: Vec<String> = (data.axes.scenes.iter())
        .filter_map(|scene| {
            let on = |c| {
                data.score(std::slice::from_ref(scene), noise, c)?
                    .mean(metric)
            };
            Some(format!("{scene} {:+.4}", on(a)? - on(b)?))
        })
        .collect();
    format!(" (per scene, {what}: {})", diffs.join(", "))
}

/// "; not judged: …, where the chosen settings only tie the noisy input".
fn not_judged(idle: &[&str]) -> String {
    if idle.is_empty() {
        return String::new();
    }
    format!(
        "; not judged: {}, where variation's or batch's setting only ties the noisy input (≈ the input)",
        idle.join(", ")
    )
}
