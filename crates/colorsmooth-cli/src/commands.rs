//! The smaller commands: noise, scenes, scores, entropy and pictures.

use std::path::PathBuf;

use colorsmooth::ply::{Format, PlyFile};
use colorsmooth::{CloudFile, Encoding, NOISE_DEFAULTS, Noise, NoiseKind, Result, SCENES};
use serde_json::{Value, json};

use crate::args::parse_name;
use crate::files::write_atomically;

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

pub(crate) fn finite_or_null(v: f64) -> Value {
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

#[derive(clap::Args)]
pub(crate) struct CopcArgs {
    /// Input cloud: LAS/LAZ/COPC, PLY or PCD (recognised from its first bytes).
    pub(crate) input: PathBuf,
    /// Output COPC (`.copc.laz`).
    pub(crate) output: PathBuf,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub(crate) json: bool,
}

/// `colorsmooth copc IN OUT`: the input as a COPC, written atomically.
pub(crate) fn copc(a: &CopcArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let bar = crate::progress::progress_bar(0, "reading");
    let progress = |pass: &str, done: u64, total: u64| {
        bar.set_length(total);
        bar.set_position(done);
        bar.set_message(if pass == "reading" {
            "reading"
        } else {
            "writing"
        });
    };
    let mut built = None;
    crate::files::write_file_atomically(&a.output, |out| {
        let input = colorsmooth::io::Input::open(&a.input)?;
        built = Some(colorsmooth::io::las::write_copc(input, out, &progress)?);
        Ok(())
    })?;
    bar.finish_and_clear();
    let Some(b) = built else { return Ok(()) };
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "input": a.input.display().to_string(),
                "output": a.output.display().to_string(),
                "points": b.points,
                "nodes": b.nodes,
                "depth": b.depth,
                "largest_node_points": b.largest_node,
                "point_format": b.point_format,
                "left_out": b.left_out,
                "total_ms": crate::report::ms(started),
            })
        );
    } else {
        println!(
            "{}: {} points in {} nodes (depth {}, at most {} points a node), point format {} -> {}{}",
            a.input.display(),
            b.points,
            b.nodes,
            b.depth,
            b.largest_node,
            b.point_format,
            a.output.display(),
            match b.left_out {
                0 => String::new(),
                n => format!(" ({n} points without a finite position left out)"),
            }
        );
    }
    Ok(())
}
