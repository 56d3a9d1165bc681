//! `colorsmooth real`: the paper's §8 on real scans and Kinect frames, which
//! have no ground truth. As the paper's Figure 21 does it, each method is
//! scored by UQI against the input (and by the windowed UQI_w where the
//! cloud is organized); also against the original method's output with the
//! same filter. Times come from rounds on one thread in which every
//! proposed method is bracketed by two runs of the original (original,
//! discrimination, original, variation, original, batch, original): a
//! method's ratio is its time over the mean of the two, the original's own
//! first run over its last gives the timing floor; the raw runs go to
//! real.csv. The pictures carry a colour bar for the entropy; §8's claims
//! get a verdict each, over the paper's three filters.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::{Error, Filter, Method, PointCloud, Result, SmoothOptions, SmoothOutput, smooth};
use plotters::prelude::*;

use crate::results::{Appender, Case, PAPER_FILTERS, fmt, median, quantile, uqi, write_claim};

#[derive(clap::Args)]
pub struct RealArgs {
    /// Output folder (real.md, PNG pictures and the entropy colour bar).
    #[arg(long)]
    out: PathBuf,
    /// Real colored scans or frames (any format colorsmooth reads).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Radius in metres (the paper's §8 uses 4 cm).
    #[arg(long, default_value_t = 0.04)]
    radius: f64,
    /// Entropy threshold of the entropy methods.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_THRESHOLD)]
    threshold: f64,
    /// Timed runs per configuration (the table shows the median).
    #[arg(long, default_value_t = 5)]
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
    /// The median time, and the median and quartiles of the paired ratios.
    ms: f64,
    ratio: (f64, f64, f64),
    vs_input: f64,
    vs_original: f64,
    windowed: Option<(f64, f64)>,
    smoothed: f64,
}

const CSV_HEADER: &str = "scan,points,valid,organized,radius,threshold,filter,method,run,time_ms,original_before_ms,original_after_ms,smoothed,uqi_vs_input,uqi_windowed_vs_input,uqi_vs_original,uqi_windowed_vs_original";

/// One method's runs on a scan: its output and, per round, its time and the
/// original's just before and just after it.
struct Runs {
    method: Method,
    out: SmoothOutput,
    times: Vec<f64>,
    before: Vec<f64>,
    after: Vec<f64>,
}

impl Runs {
    /// Per round, the method's time over the mean of the two originals
    /// bracketing it; for the original, its first run over its last.
    fn ratios(&self) -> Vec<f64> {
        (self.times.iter().zip(&self.before).zip(&self.after))
            .map(|((t, b), a)| match self.method {
                Method::Original => t / a,
                _ => t / ((b + a) / 2.0),
            })
            .collect()
    }
}

/// The four methods with `filter` on one thread, `args.runs` rounds; a round
/// runs the original, then each proposed method followed by the original
/// again (original, discrimination, original, variation, original, batch,
/// original), so every method is bracketed by two runs of the original. The
/// original's own row times its first run of a round against its last: the
/// original against its own re-run, the timing floor.
fn timed(cloud: &PointCloud, filter: Filter, args: &RealArgs) -> Result<Vec<Runs>> {
    let options = |method| {
        SmoothOptions::new(filter, method)
            .with_radius(args.radius)
            .with_threshold(args.threshold)
    };
    let run = |method| -> Result<(SmoothOutput, f64)> {
        let t = Instant::now();
        let out = smooth(cloud, &options(method))?;
        Ok((out, t.elapsed().as_secs_f64() * 1e3))
    };
    colorsmooth::with_threads(Some(1), || {
        let mut all: Vec<Option<Runs>> = Method::ALL.iter().map(|_| None).collect();
        for _ in 0..args.runs.max(1) {
            let (out, first) = run(Method::Original)?;
            let mut previous = first;
            let mut original = out;
            for (k, &method) in Method::ALL.iter().enumerate().skip(1) {
                let (out, time) = run(method)?;
                let (again, after) = run(Method::Original)?;
                let runs = all[k].get_or_insert_with(|| Runs {
                    method,
                    out: out.clone(),
                    times: Vec::new(),
                    before: Vec::new(),
                    after: Vec::new(),
                });
                runs.times.push(time);
                runs.before.push(previous);
                runs.after.push(after);
                (previous, original) = (after, again);
            }
            let runs = all[0].get_or_insert_with(|| Runs {
                method: Method::Original,
                out: original,
                times: Vec::new(),
                before: Vec::new(),
                after: Vec::new(),
            });
            runs.times.push(first);
            runs.before.push(first);
            runs.after.push(previous);
        }
        Ok(all.into_iter().flatten().collect())
    })
}

/// The windowed UQI of `other` against `reference` colors, for organized
/// clouds (`valid`: the points with a position).
fn windowed_uqi(
    cloud: &PointCloud,
    valid: &[bool],
    reference: &[[u8; 3]],
    other: &[[u8; 3]],
) -> Result<Option<f64>> {
    let Some(grid) = cloud.grid else {
        return Ok(None);
    };
    let q = colorsmooth::windowed_quality_of_colors(reference, other, valid, grid)?;
    Ok(Some(q.uqi))
}

pub fn real(args: &RealArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out).map_err(Error::io(&args.out))?;
    let bar = args.out.join("entropy_colorbar.svg");
    std::fs::write(&bar, colour_bar()).map_err(Error::io(&bar))?;
    let csv_path = args.out.join("real.csv");
    let _ = std::fs::remove_file(&csv_path);
    let mut csv = Appender::open(&csv_path, CSV_HEADER)?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Real scans and frames (the paper's §8)\n\nNo ground truth. As in the paper's Figure 21, each method is scored by UQI against the **input** (1 = unchanged), and by the windowed UQI_w (8×8 windows) where the cloud is organized; also against the original method's output with the same filter. r = {} m, t = {}, σs = r, σc = 5. Each of {} rounds runs, on one thread, the original, then each proposed method followed by the original again (original, discrimination, original, variation, original, batch, original): a method's ratio is its time over the mean of the two original runs bracketing it, the table gives the median time and the **median of those ratios** with its interquartile range; the original's own row gives its first run of a round over its last (the original against its own re-run), and the largest of those medians (or of their inverses) over the scans and filters is the **timing floor**: times within it of each other count as equal. Every run is in [real.csv](real.csv).\n",
        args.radius,
        args.threshold,
        args.runs.max(1),
    );
    let mut all: Vec<(String, Vec<Outcome>)> = Vec::new();
    for path in &args.inputs {
        let cloud = colorsmooth::read_cloud(path)?;
        let name = path
            .file_stem()
            .map_or("scan".into(), |s| s.to_string_lossy().into_owned());
        let organized = cloud.grid.map(|g| format!("{}×{}", g.width, g.height));
        let valid: Vec<bool> = (cloud.positions.iter())
            .map(colorsmooth::is_valid_position)
            .collect();
        let _ = writeln!(
            md,
            "## {name}\n\n{} points ({} valid){}.\n\n| filter | method | time ms | × original time (IQR) | smoothed | UQI vs input | UQI_w vs input | UQI vs original | UQI_w vs original |\n|---|---|---|---|---|---|---|---|---|",
            cloud.len(),
            cloud.valid_count(),
            organized
                .as_ref()
                .map_or(String::new(), |g| format!(", organized {g}"))
        );
        let mut pictures: Vec<(String, Vec<[u8; 3]>)> =
            vec![("input".into(), cloud.colors.clone())];
        let mut outcomes = Vec::new();
        for filter in FILTERS {
            let runs = timed(&cloud, filter, args)?;
            let original = &runs[0].out.colors;
            for r in &runs {
                let ratios = r.ratios();
                let Runs {
                    method,
                    out,
                    times,
                    before,
                    after,
                } = r;
                let vs_input = uqi(&cloud, &cloud.colors, &out.colors)?;
                let vs_original = uqi(&cloud, original, &out.colors)?;
                let windowed = windowed_uqi(&cloud, &valid, &cloud.colors, &out.colors)?
                    .zip(windowed_uqi(&cloud, &valid, original, &out.colors)?);
                let smoothed = out.stats.smoothed as f64 / cloud.valid_count().max(1) as f64;
                for (run, ((t, b), a)) in times.iter().zip(before).zip(after).enumerate() {
                    csv.append([format!(
                        "{name},{},{},{},{},{},{filter},{method},{run},{t},{b},{a},{smoothed},{vs_input},{},{vs_original},{}",
                        cloud.len(),
                        cloud.valid_count(),
                        organized.is_some(),
                        args.radius,
                        args.threshold,
                        windowed.map_or(String::new(), |w| w.0.to_string()),
                        windowed.map_or(String::new(), |w| w.1.to_string()),
                    )])?;
                }
                let outcome = Outcome {
                    filter,
                    method: *method,
                    ms: median(times),
                    ratio: (
                        median(&ratios),
                        quantile(&ratios, 0.25),
                        quantile(&ratios, 0.75),
                    ),
                    vs_input,
                    vs_original,
                    windowed,
                    smoothed,
                };
                let w = |v: Option<f64>| v.map_or("–".into(), |v| fmt(v, 4));
                let _ = writeln!(
                    md,
                    "| {filter} | {method} | {} | {} ({}–{}) | {:.1} % | {} | {} | {} | {} |",
                    fmt(outcome.ms, 0),
                    fmt(outcome.ratio.0, 2),
                    fmt(outcome.ratio.1, 2),
                    fmt(outcome.ratio.2, 2),
                    100.0 * outcome.smoothed,
                    fmt(outcome.vs_input, 4),
                    w(windowed.map(|w| w.0)),
                    fmt(outcome.vs_original, 4),
                    w(windowed.map(|w| w.1)),
                );
                outcomes.push(outcome);
                if filter == Filter::Bilateral {
                    pictures.extend(bilateral_pictures(&cloud, *method, out));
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
    // The original against its own re-run, over every scan and filter.
    let floor = (all.iter().flat_map(|(_, o)| o))
        .filter(|o| o.method == Method::Original)
        .map(|o| o.ratio.0.max(1.0 / o.ratio.0))
        .fold(1.0, f64::max);
    verdicts(&mut md, &all, floor);
    let target = args.out.join("real.md");
    std::fs::write(&target, md).map_err(Error::io(&target))?;
    println!("{} and {} written", target.display(), csv_path.display());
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

/// §8's claims against every scan and each of the paper's filters.
fn verdicts(md: &mut String, all: &[(String, Vec<Outcome>)], floor: f64) {
    let _ = writeln!(
        md,
        "## §8's claims, one verdict each\n\nOver every scan and frame and the paper's three filters (the median is in the tables, not in the verdicts); times are the medians of the bracketed ratios to the original. The timing floor is ×{}: a method is faster or slower than another only by more than it. Without ground truth or draws there is no score tolerance here; \"about as the original\" is read as within 0.01, the paper's \"about\".\n",
        fmt(floor, 2)
    );
    let mut claims: Vec<(&str, Vec<Case>)> = vec![
        (
            "Discrimination stays closest to the input (highest UQI against it), because it leaves many points alone",
            Vec::new(),
        ),
        (
            "Discrimination stays closest to the input by UQI_w too (organized frames)",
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
        (
            "Discrimination is the fastest of the three proposed methods",
            Vec::new(),
        ),
        ("Variation is the most expensive method", Vec::new()),
        ("Batch is faster than the original", Vec::new()),
    ];
    for (scan, outcomes) in all {
        for filter in PAPER_FILTERS {
            let get = |method: Method| {
                outcomes
                    .iter()
                    .find(|x| x.filter == filter && x.method == method)
            };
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
                d.vs_input >= o.vs_input.max(v.vs_input).max(b.vs_input),
                format!(
                    "{at}: {} vs original {}, variation {}, batch {}",
                    fmt(d.vs_input, 4),
                    fmt(o.vs_input, 4),
                    fmt(v.vs_input, 4),
                    fmt(b.vs_input, 4)
                ),
            ));
            if let (Some(dw), Some(ow), Some(vw), Some(bw)) =
                (d.windowed, o.windowed, v.windowed, b.windowed)
            {
                claims[1].1.push((
                    dw.0 >= ow.0.max(vw.0).max(bw.0),
                    format!(
                        "{at}: {} vs original {}, variation {}, batch {}",
                        fmt(dw.0, 4),
                        fmt(ow.0, 4),
                        fmt(vw.0, 4),
                        fmt(bw.0, 4)
                    ),
                ));
            }
            let closer = format!(
                "{at}: variation {:+.4}, batch {:+.4}",
                v.vs_input - o.vs_input,
                b.vs_input - o.vs_input
            );
            if filter == Filter::Bilateral {
                claims[2].1.push((
                    (v.vs_input - o.vs_input).abs() <= 0.01
                        && (b.vs_input - o.vs_input).abs() <= 0.01,
                    closer,
                ));
            } else {
                claims[3]
                    .1
                    .push((v.vs_input > o.vs_input && b.vs_input > o.vs_input, closer));
            }
            let (rd, rv, rb) = (d.ratio.0, v.ratio.0, b.ratio.0);
            let times = format!(
                "{at}: × {} / {} / {} of the original's time (discrimination / variation / batch)",
                fmt(rd, 2),
                fmt(rv, 2),
                fmt(rb, 2)
            );
            claims[4]
                .1
                .push((rd * floor < 1f64.min(rv).min(rb), times.clone()));
            claims[5].1.push((rd * floor < rv.min(rb), times.clone()));
            claims[6]
                .1
                .push((rv > floor * 1f64.max(rd).max(rb), times.clone()));
            claims[7].1.push((rb * floor < 1.0, times));
        }
    }
    for (claim, cases) in claims {
        write_claim(md, claim, "every scan and paper filter", &cases);
    }
    let _ = writeln!(md);
}
