//! One verdict per claim of the paper, with its condition.

use super::*;

pub(super) fn claims(md: &mut String, data: &Data, selection: &Selection) {
    let axes = data.axes;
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
                let peaks = filter_peaks(data, scene, noise);
                if let Some(top) = peaks.iter().max_by(|a, b| a.2.total_cmp(&b.2)) {
                    let list: Vec<String> = peaks
                        .iter()
                        .map(|(f, r, u)| format!("{f} {} (r = {r})", fmt(*u, 4)))
                        .collect();
                    cases.push((
                        top.0 == want,
                        format!("{scene}, {noise}: {}", list.join(", ")),
                    ));
                }
            }
        }
        write_claim(
            md,
            claim,
            &format!(
                "original method, σc = {PAPER_SIGMA_C}, each filter at its best radius, mean over seeds"
            ),
            &cases,
        );
    }
    // 4: UQI against the radius.
    let mut cases = Vec::new();
    for noise in &axes.noises {
        for scene in &axes.scenes {
            let peaks = filter_peaks(data, scene, noise);
            let want = if family(noise) == "gaussian" {
                0.03
            } else {
                axes.radii[0]
            };
            for (f, r, _) in peaks {
                cases.push((r == want, format!("{scene}, {noise}, {f}: best r = {r}")));
            }
        }
    }
    write_claim(
        md,
        "UQI peaks at r = 0.03 for Gaussian noise and falls with the radius for salt-and-pepper noise and vignetting",
        "original method, each filter's best radius, mean over seeds",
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
        let ratio = t.0 / t.1;
        cases.push((
            (0.33..=0.67).contains(&ratio) && (0.25..=0.75).contains(&s.smoothed),
            format!(
                "r = {}: × {} of the original's time, {:.0} % smoothed",
                c.radius,
                fmt(ratio, 2),
                100.0 * s.smoothed
            ),
        ));
    }
    write_claim(
        md,
        "Discrimination at t = 5 takes about half the original's time and smooths about half of the points",
        &format!(
            "Gaussian filter, {noise}, {}; holds when the time ratio is 0.33–0.67 and 25–75 % are smoothed",
            axes.scenes.first().map_or("", String::as_str)
        ),
        &cases,
    );
    // 6: variation has the best UQI; 7: at 3–4× the time; 8: batch close at less time; 9: entropy methods beat the original.
    let (mut best_v, mut slow, mut batch, mut beat) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for noise in &axes.noises {
        let score = |m: Method| {
            let c = selection.paper.get(&(noise.clone(), m))?;
            Some((c, data.score(&axes.scenes, noise, c)?))
        };
        let scores: Vec<(Method, f64)> = Method::ALL
            .iter()
            .filter_map(|&m| Some((m, score(m)?.1.uqi.0)))
            .collect();
        if let Some(top) = scores.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
            let list: Vec<String> = scores
                .iter()
                .map(|(m, u)| format!("{m} {}", fmt(*u, 4)))
                .collect();
            best_v.push((
                top.0 == Method::Variation,
                format!("{noise}: {}", list.join(", ")),
            ));
            let original = scores.iter().find(|s| s.0 == Method::Original).map(|s| s.1);
            if let Some(o) = original {
                for (m, u) in scores.iter().filter(|s| s.0 != Method::Original) {
                    beat.push((*u > o + 1e-4, format!("{noise}, {m}: {:+.4}", u - o)));
                }
            }
        }
        if let (Some((vc, vs)), Some((bc, bs))) = (score(Method::Variation), score(Method::Batch)) {
            let ours = data.time(noise, vc, Variant::Ours);
            let naive = data.time(noise, vc, Variant::Naive);
            if let (Some(o), Some(n)) = (ours, naive) {
                let (ro, rn) = (o.0 / o.1, n.0 / n.1);
                slow.push((
                    (2.5..=5.0).contains(&rn),
                    format!(
                        "{noise} ({}): as the paper describes it × {}, ours × {}",
                        vc.describe(),
                        fmt(rn, 2),
                        fmt(ro, 2)
                    ),
                ));
            }
            let bt = data.time(noise, bc, Variant::Ours);
            if let (Some(b), Some(v)) = (bt, ours) {
                let (rb, rv) = (b.0 / b.1, v.0 / v.1);
                batch.push((
                    (vs.uqi.0 - bs.uqi.0).abs() <= 0.005 && rb < rv,
                    format!(
                        "{noise}: UQI batch {} vs variation {}, time × {} vs × {}",
                        fmt(bs.uqi.0, 4),
                        fmt(vs.uqi.0, 4),
                        fmt(rb, 2),
                        fmt(rv, 2)
                    ),
                ));
            }
        }
    }
    write_claim(
        md,
        "Variation gives the best UQI of the four methods",
        "Table 1's configurations, pooled over scenes, mean over seeds",
        &best_v,
    );
    write_claim(
        md,
        "Variation is 3–4× slower than the original",
        "Table 1's variation configuration, time over the original's at the same filter and radius; holds when the paper's algorithm (a query per radius) is 2.5–5× the original",
        &slow,
    );
    write_claim(
        md,
        "Batch comes close to variation's UQI in less time",
        "Table 1's configurations; holds when the UQI is within 0.005 and batch's time ratio is below variation's",
        &batch,
    );
    write_claim(
        md,
        "The entropy methods improve on the original method",
        "Table 1's configurations; holds when the method's UQI exceeds the original's by more than 0.0001",
        &beat,
    );
    let _ = writeln!(md);
}
