//! `colorsmooth real`: the paper's §8 on real scans, which have no ground
//! truth. As the paper's Figure 21 does it, each method is scored by UQI
//! against the input scan; also against the original method's output with
//! the same filter. Times are medians; the pictures carry a colour bar for
//! the entropy; §8's claims get a verdict each.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::{Error, Filter, Method, PointCloud, Result, SmoothOptions, SmoothOutput, smooth};
use plotters::prelude::*;

use crate::results::{Case, fmt, median, uqi, write_claim};

#[derive(clap::Args)]
pub struct RealArgs {
    /// Output folder (real.md, PNG pictures and the entropy colour bar).
    #[arg(long)]
    out: PathBuf,
    /// Real colored scans (any format colorsmooth reads).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Radius in metres (the paper's §8 uses 4 cm).
    #[arg(long, default_value_t = 0.04)]
    radius: f64,
    /// Entropy threshold of the entropy methods.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_THRESHOLD)]
    threshold: f64,
    /// Timed runs per configuration (the table shows the median).
    #[arg(long, default_value_t = 3)]
    runs: usize,
}

const FILTERS: [Filter; 4] = [
    Filter::Gaussian,
    Filter::Mean,
    Filter::Bilateral,
    Filter::Median,
];

/// The entropy pictures' scale, in bits.
const ENTROPY_MAX: f64 = 8.0;

/// One method's result on one scan.
struct Outcome {
    filter: Filter,
    method: Method,
    ms: f64,
    vs_input: f64,
    vs_original: f64,
    smoothed: f64,
}

/// Runs `options` `runs` times; the output and the median time in ms.
fn timed(cloud: &PointCloud, options: &SmoothOptions, runs: usize) -> Result<(SmoothOutput, f64)> {
    let mut times = Vec::new();
    let mut out = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        out = Some(smooth(cloud, options)?);
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((out.expect("at least one run"), median(&times)))
}

pub fn real(args: &RealArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out).map_err(Error::io(&args.out))?;
    let bar = args.out.join("entropy_colorbar.svg");
    std::fs::write(&bar, colour_bar()).map_err(Error::io(&bar))?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Real scans (the paper's §8)\n\nNo ground truth. As in the paper's Figure 21, each method is scored by UQI against the **input** scan (1 = unchanged); also against the original method's output with the same filter. r = {} m, t = {}, σs = r, σc = 5; times are medians of {} runs on {} thread(s), and ratios are method time / original time.\n",
        args.radius,
        args.threshold,
        args.runs,
        rayon::current_num_threads()
    );
    let mut all: Vec<(String, Vec<Outcome>)> = Vec::new();
    for path in &args.inputs {
        let cloud = colorsmooth::read_cloud(path)?;
        let name = path
            .file_stem()
            .map_or("scan".into(), |s| s.to_string_lossy().into_owned());
        let _ = writeln!(
            md,
            "## {name}\n\n{} points ({} valid).\n\n| filter | method | time ms | × original time | smoothed | UQI vs input | UQI vs original |\n|---|---|---|---|---|---|---|",
            cloud.len(),
            cloud.valid_count()
        );
        let mut pictures: Vec<(String, Vec<[u8; 3]>)> =
            vec![("input".into(), cloud.colors.clone())];
        let mut outcomes = Vec::new();
        for filter in FILTERS {
            let mut original: Option<(Vec<[u8; 3]>, f64)> = None;
            for &method in Method::ALL {
                let options = SmoothOptions::new(filter, method)
                    .with_radius(args.radius)
                    .with_threshold(args.threshold);
                let (out, ms) = timed(&cloud, &options, args.runs)?;
                let (reference, base_ms) = original
                    .get_or_insert_with(|| (out.colors.clone(), ms))
                    .clone();
                let outcome = Outcome {
                    filter,
                    method,
                    ms,
                    vs_input: uqi(&cloud, &cloud.colors, &out.colors)?,
                    vs_original: uqi(&cloud, &reference, &out.colors)?,
                    smoothed: out.stats.smoothed as f64 / cloud.valid_count().max(1) as f64,
                };
                let _ = writeln!(
                    md,
                    "| {filter} | {method} | {} | {} | {:.1} % | {} | {} |",
                    fmt(ms, 0),
                    fmt(ms / base_ms, 2),
                    100.0 * outcome.smoothed,
                    fmt(outcome.vs_input, 4),
                    fmt(outcome.vs_original, 4)
                );
                outcomes.push(outcome);
                if filter == Filter::Bilateral {
                    pictures.extend(bilateral_pictures(&cloud, method, &out));
                }
            }
        }
        let _ = writeln!(md);
        for (k, (label, colors)) in pictures.iter().enumerate() {
            let file = format!("{name}_{k}.png");
            let png = crate::image::picture(&cloud, colors).to_png()?;
            let target = args.out.join(&file);
            std::fs::write(&target, png).map_err(Error::io(&target))?;
            let _ = writeln!(md, "![{name}: {label}]({file})\n*{label}*\n");
            if label.starts_with("entropy") {
                let _ = writeln!(
                    md,
                    "![entropy colour bar, 0 to {ENTROPY_MAX} bits](entropy_colorbar.svg)\n"
                );
            }
        }
        all.push((name, outcomes));
    }
    verdicts(&mut md, &all);
    let target = args.out.join("real.md");
    std::fs::write(&target, md).map_err(Error::io(&target))?;
    println!("{} written", target.display());
    Ok(())
}

/// The bilateral's pictures: the original's and the variation's output, and
/// for discrimination the entropy map and the mask of smoothed points.
fn bilateral_pictures(
    cloud: &PointCloud,
    method: Method,
    out: &SmoothOutput,
) -> Vec<(String, Vec<[u8; 3]>)> {
    match method {
        Method::Original => vec![("bilateral original".into(), out.colors.clone())],
        Method::Variation => vec![("bilateral variation".into(), out.colors.clone())],
        Method::Discrimination => {
            let entropy = out
                .entropy
                .iter()
                .map(|&h| colorsmooth::viridis(h / ENTROPY_MAX))
                .collect();
            let mask = out
                .smoothed
                .iter()
                .zip(&cloud.colors)
                .map(|(&s, c)| {
                    let g = ((c[0] as u32 + c[1] as u32 + c[2] as u32) / 3) as u8;
                    if s { [g, g, g] } else { [230, 30, 30] }
                })
                .collect();
            vec![
                (
                    format!("entropy at r, 0–{ENTROPY_MAX} bits (colour bar below)"),
                    entropy,
                ),
                (
                    "smoothed mask, discrimination (red: not smoothed)".into(),
                    mask,
                ),
            ]
        }
        Method::Batch => Vec::new(),
    }
}

/// A horizontal viridis colour bar from 0 to [`ENTROPY_MAX`] bits, as SVG.
fn colour_bar() -> String {
    let mut svg = String::new();
    let draw = |svg: &mut String| -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::with_string(svg, (480, 70)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(8)
            .x_label_area_size(28)
            .build_cartesian_2d(0.0..ENTROPY_MAX, 0.0..1.0)?;
        chart
            .configure_mesh()
            .disable_y_axis()
            .disable_mesh()
            .x_desc("entropy (bits)")
            .draw()?;
        let steps = 128;
        chart.draw_series((0..steps).map(|k| {
            let (x0, x1) = (
                ENTROPY_MAX * k as f64 / steps as f64,
                ENTROPY_MAX * (k + 1) as f64 / steps as f64,
            );
            let [r, g, b] = colorsmooth::viridis((k as f64 + 0.5) / steps as f64);
            Rectangle::new([(x0, 0.0), (x1, 1.0)], RGBColor(r, g, b).filled())
        }))?;
        root.present()?;
        Ok(())
    };
    match draw(&mut svg) {
        Ok(()) => svg,
        Err(e) => format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><text x=\"10\" y=\"20\">colour bar failed: {e}</text></svg>"
        ),
    }
}

/// §8's claims against every scan and filter.
fn verdicts(md: &mut String, all: &[(String, Vec<Outcome>)]) {
    let _ = writeln!(md, "## §8's claims, one verdict each\n");
    let find = |o: &[Outcome], f: Filter, m: Method| {
        o.iter()
            .find(|x| x.filter == f && x.method == m)
            .map(|x| (x.ms, x.vs_input, x.vs_original))
    };
    let mut claims: Vec<(&str, Vec<Case>)> = vec![
        (
            "Discrimination stays closest to the input (highest UQI against it), because it leaves many points alone",
            Vec::new(),
        ),
        (
            "With the bilateral filter, variation and batch score about as the original does against the input (within 0.01)",
            Vec::new(),
        ),
        (
            "With the mean and Gaussian filters, variation and batch score better than the original against the input",
            Vec::new(),
        ),
        ("Discrimination is the fastest method", Vec::new()),
        ("Variation is the most expensive method", Vec::new()),
        ("Batch is faster than the original", Vec::new()),
    ];
    for (scan, outcomes) in all {
        for filter in FILTERS {
            let m: Vec<(Method, (f64, f64, f64))> = Method::ALL
                .iter()
                .filter_map(|&m| Some((m, find(outcomes, filter, m)?)))
                .collect();
            let get = |method: Method| m.iter().find(|x| x.0 == method).map(|x| x.1);
            let (Some(o), Some(d), Some(v), Some(b)) = (
                get(Method::Original),
                get(Method::Discrimination),
                get(Method::Variation),
                get(Method::Batch),
            ) else {
                continue;
            };
            let at = format!("{scan}, {filter}");
            claims[0].1.push((
                d.1 >= o.1.max(v.1).max(b.1),
                format!(
                    "{at}: {} vs original {}, variation {}, batch {}",
                    fmt(d.1, 4),
                    fmt(o.1, 4),
                    fmt(v.1, 4),
                    fmt(b.1, 4)
                ),
            ));
            let closer = |x: (f64, f64, f64)| {
                format!("variation {:+.4}, batch {:+.4}", v.1 - x.1, b.1 - x.1)
            };
            if filter == Filter::Bilateral {
                claims[1].1.push((
                    (v.1 - o.1).abs() <= 0.01 && (b.1 - o.1).abs() <= 0.01,
                    format!("{at}: {}", closer(o)),
                ));
            }
            if matches!(filter, Filter::Mean | Filter::Gaussian) {
                claims[2]
                    .1
                    .push((v.1 > o.1 && b.1 > o.1, format!("{at}: {}", closer(o))));
            }
            let times = format!(
                "{at}: × {} / {} / {} of the original's time (discrimination / variation / batch)",
                fmt(d.0 / o.0, 2),
                fmt(v.0 / o.0, 2),
                fmt(b.0 / o.0, 2)
            );
            claims[3]
                .1
                .push((d.0 <= o.0.min(v.0).min(b.0), times.clone()));
            claims[4]
                .1
                .push((v.0 >= o.0.max(d.0).max(b.0), times.clone()));
            claims[5].1.push((b.0 < o.0, times));
        }
    }
    for (claim, cases) in claims {
        write_claim(md, claim, "every scan and filter", &cases);
    }
    let _ = writeln!(md);
}
