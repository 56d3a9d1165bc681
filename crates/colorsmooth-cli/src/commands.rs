//! The smaller commands: noise, scenes, scores, entropy and pictures.

use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::ply::{Format, PlyFile};
use colorsmooth::{CloudFile, Encoding, NOISE_DEFAULTS, Noise, NoiseKind, Result, SCENES};
use serde_json::{Value, json};

use crate::args::{RunArgs, parse_name};
use crate::files::write_atomically;
use crate::report::ms;

#[derive(clap::Args)]
pub(crate) struct RenderArgs {
    /// Output PNG.
    output: PathBuf,
    /// One or more clouds (PLY, LAS/LAZ/COPC or PCD), drawn left to right.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct NoiseArgs {
    /// Input cloud: PLY, LAS/LAZ or PCD.
    input: PathBuf,
    /// Output cloud, in the input's format.
    output: PathBuf,
    /// gaussian | salt-pepper | vignetting.
    #[arg(long, value_parser = parse_name::<NoiseKind>)]
    kind: NoiseKind,
    /// Gaussian standard deviation in levels.
    #[arg(long, default_value_t = NOISE_DEFAULTS.sigma)]
    sigma: f64,
    /// Salt & pepper: fraction of points turned white or black.
    #[arg(long, default_value_t = NOISE_DEFAULTS.rho)]
    rho: f64,
    /// Vignetting ρ² coefficient.
    #[arg(long, default_value_t = NOISE_DEFAULTS.a)]
    a: f64,
    /// Vignetting ρ⁴ coefficient.
    #[arg(long, default_value_t = NOISE_DEFAULTS.b)]
    b: f64,
    /// Vignetting ρ⁶ coefficient.
    #[arg(long, default_value_t = NOISE_DEFAULTS.c)]
    c: f64,
    /// Noise seed.
    #[arg(long, default_value_t = NOISE_DEFAULTS.seed)]
    seed: u64,
    /// Output encoding within the input's format [default: the input's] (see smooth --help).
    #[arg(long, value_parser = parse_name::<Encoding>)]
    format: Option<Encoding>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub(crate) struct SceneArgs {
    /// Output PLY (binary little endian unless --format).
    #[arg(required_unless_present = "list")]
    output: Option<PathBuf>,
    /// Scene name (see --list).
    #[arg(long, default_value = "kinect")]
    name: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    height: usize,
    /// Add Kinect-like axial depth noise.
    #[arg(long)]
    depth_noise: bool,
    /// Seed of the depth noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output format.
    #[arg(long, value_parser = parse_name::<Format>)]
    format: Option<Format>,
    /// List the scenes and exit.
    #[arg(long)]
    list: bool,
}

#[derive(clap::Args)]
pub(crate) struct UqiArgs {
    /// The reference (clean) cloud.
    reference: PathBuf,
    /// The cloud to score.
    other: PathBuf,
    /// Also the windowed UQI (8×8 windows of an organized cloud, SPEC §8).
    #[arg(long)]
    windowed: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct EntropyArgs {
    /// Input cloud: PLY, LAS/LAZ/COPC or PCD.
    input: PathBuf,
    /// Neighbourhood radius in metres.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_RADIUS)]
    radius: f64,
    #[command(flatten)]
    pub(crate) run: RunArgs,
}

/// The mean, or None for no values.
fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().fold(0.0, |a, b| a + b) / values.len() as f64)
}

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

pub(crate) fn noise(a: &NoiseArgs) -> Result<()> {
    let noise = match a.kind {
        NoiseKind::Gaussian => Noise::Gaussian { sigma: a.sigma },
        NoiseKind::SaltPepper => Noise::SaltPepper { rho: a.rho },
        NoiseKind::Vignetting => Noise::Vignetting {
            a: a.a,
            b: a.b,
            c: a.c,
        },
    };
    noise.validate()?;
    let mut file = CloudFile::read(&a.input)?;
    let colors = colorsmooth::add_noise(file.cloud(), noise, a.seed)?;
    let changed = file.cloud().changed_points(&colors)?;
    let count = changed.iter().filter(|&&c| c).count();
    file.set_colors(&colors, &changed)?;
    let format = a.format.unwrap_or(file.encoding());
    write_atomically(&a.output, &file.to_bytes(Some(format))?)?;
    if a.json {
        println!(
            "{}",
            json!({"command": "noise", "kind": a.kind.name(), "noise": format!("{noise:?}"), "seed": a.seed,
                   "points": colors.len(), "changed": count, "format": format.name(),
                   "output": a.output.display().to_string()})
        );
    } else {
        println!(
            "{}: {noise:?} changed {count} of {} points -> {}",
            a.input.display(),
            colors.len(),
            a.output.display()
        );
    }
    Ok(())
}

pub(crate) fn scene(a: &SceneArgs) -> Result<()> {
    if a.list {
        for (name, description) in SCENES {
            println!("{name:8} {description}");
        }
        return Ok(());
    }
    let Some(output) = &a.output else {
        return Ok(());
    };
    let cloud = colorsmooth::make_scene(&a.name, a.width, a.height, a.depth_noise, a.seed)?;
    let comment = format!(
        "colorsmooth synthetic scene {} {}x{}{} (clean colors, row-major)",
        a.name,
        a.width,
        a.height,
        if a.depth_noise {
            format!(", depth noise seed {}", a.seed)
        } else {
            String::new()
        }
    );
    let ply = PlyFile::from_cloud(&cloud, &comment);
    write_atomically(
        output,
        &ply.to_bytes(a.format.unwrap_or(Format::BinaryLittleEndian)),
    )?;
    println!(
        "{}: {} points ({} valid) -> {}",
        a.name,
        cloud.len(),
        cloud.valid_count(),
        output.display()
    );
    Ok(())
}

pub(crate) fn uqi(a: &UqiArgs) -> Result<()> {
    let (reference, other) = (
        colorsmooth::read_cloud(&a.reference)?,
        colorsmooth::read_cloud(&a.other)?,
    );
    let q = colorsmooth::quality(&reference, &other)?;
    let windowed = a
        .windowed
        .then(|| colorsmooth::windowed_quality(&reference, &other))
        .transpose()?;
    if a.json {
        let mut o = json!({"uqi": q.uqi, "bands": q.bands, "mse": q.mse, "psnr": finite_or_null(q.psnr), "n": q.n});
        if let Some(w) = windowed {
            o["uqi_windowed"] = json!(w.uqi);
            o["bands_windowed"] = json!(w.bands);
            o["windows"] = json!(w.windows);
        }
        println!("{o}");
    } else {
        println!(
            "UQI {:.6} (R {:.6}, G {:.6}, B {:.6})  MSE {:.4}  PSNR {:.3} dB  over {} points",
            q.uqi, q.bands[0], q.bands[1], q.bands[2], q.mse, q.psnr, q.n
        );
        if let Some(w) = windowed {
            println!(
                "windowed UQI {:.6} (R {:.6}, G {:.6}, B {:.6})  over {} windows of {}×{}",
                w.uqi,
                w.bands[0],
                w.bands[1],
                w.bands[2],
                w.windows,
                colorsmooth::UQI_WINDOW,
                colorsmooth::UQI_WINDOW
            );
        }
    }
    Ok(())
}

/// Thresholds reported by `entropy`: how many points each method would treat as uniform.
const ENTROPY_THRESHOLDS: [f64; 8] = [1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 5.5, 6.0];

pub(crate) fn entropy(a: &EntropyArgs) -> Result<()> {
    let cloud = colorsmooth::read_cloud(&a.input)?;
    let started = Instant::now();
    let map = colorsmooth::entropy_map(&cloud.positions, &cloud.colors, a.radius)?;
    let elapsed = ms(started);
    let mut h: Vec<f64> = map.into_iter().filter(|h| h.is_finite()).collect();
    h.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        if h.is_empty() {
            f64::NAN
        } else {
            h[((h.len() - 1) as f64 * q).round() as usize]
        }
    };
    let mean = mean(&h);
    let mut histogram = [0usize; 16];
    for &v in &h {
        histogram[((v * 2.0) as usize).min(15)] += 1;
    }
    let below: Vec<(f64, usize)> = ENTROPY_THRESHOLDS
        .iter()
        .map(|&t| {
            (
                t,
                h.iter().filter(|&&v| colorsmooth::is_below(v, t)).count(),
            )
        })
        .collect();
    if a.run.json {
        println!(
            "{}",
            json!({
                "radius": a.radius, "points": cloud.len(), "valid": h.len(), "time_ms": elapsed,
                "mean": mean, "min": finite_or_null(quantile(0.0)), "p10": finite_or_null(quantile(0.1)),
                "median": finite_or_null(quantile(0.5)), "p90": finite_or_null(quantile(0.9)), "max": finite_or_null(quantile(1.0)),
                "histogram": { "bin_width": 0.5, "counts": histogram },
                "below": below.iter().map(|&(t, n)| json!({"threshold": t, "points": n, "fraction": n as f64 / h.len().max(1) as f64})).collect::<Vec<_>>(),
            })
        );
    } else {
        println!(
            "entropy at r = {} over {} valid points ({:.1} ms)",
            a.radius,
            h.len(),
            elapsed
        );
        println!(
            "  mean {:.3}  min {:.3}  p10 {:.3}  median {:.3}  p90 {:.3}  max {:.3} bits",
            mean.unwrap_or(f64::NAN),
            quantile(0.0),
            quantile(0.1),
            quantile(0.5),
            quantile(0.9),
            quantile(1.0)
        );
        for (k, &n) in histogram.iter().enumerate() {
            let bar = "#".repeat((n * 50).div_ceil(h.len().max(1)));
            println!(
                "  {:>4.1}–{:<4.1} {n:>8} {bar}",
                k as f64 * 0.5,
                k as f64 * 0.5 + 0.5
            );
        }
        for (t, n) in below {
            println!(
                "  below {t}: {n} ({:.1} %)",
                100.0 * n as f64 / h.len().max(1) as f64
            );
        }
    }
    Ok(())
}

pub(crate) fn render(a: &RenderArgs) -> Result<()> {
    let images = a
        .inputs
        .iter()
        .map(|path| colorsmooth::read_cloud(path).map(|c| colorsmooth_lab::picture(&c, &c.colors)))
        .collect::<Result<Vec<_>>>()?;
    let image = colorsmooth_lab::Image::beside(&images);
    write_atomically(&a.output, &image.to_png()?)?;
    println!("{}×{} -> {}", image.width, image.height, a.output.display());
    Ok(())
}
