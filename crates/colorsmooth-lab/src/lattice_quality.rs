//! `colorsmooth experiment --lattice`: issue 13's quality measurements of
//! SPEC §3.1's lattice beside the exact bilaterals it approximates — on the
//! synthetic scenes against their clean colors, on real scans against the
//! exact filter (no ground truth there), with times and pictures. The
//! lattice is approximate, so its quality is measured, not assumed.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use colorsmooth::{ColorRange, Error, Filter, Method, PointCloud, Result, SmoothOptions, smooth};

use crate::results::{fmt, uqi};

/// Radii and range sigmas of the comparison.
const RADII: [f64; 2] = [0.05, 0.11];
const SIGMA_CS: [f64; 2] = [5.0, 10.0];

/// The three filters compared: the lattice (σs = r/3, its default), the
/// exact `rgb` bilateral it approximates, and the per-band bilateral, both
/// with σs = r/3.
fn contenders(radius: f64, sigma_c: f64) -> [(&'static str, SmoothOptions); 3] {
    let exact = |range| {
        SmoothOptions::new(Filter::Bilateral, Method::Original)
            .with_radius(radius)
            .with_sigma_c(sigma_c)
            .with_sigma_s(radius / 3.0)
            .with_range(range)
    };
    [
        (
            "lattice",
            SmoothOptions::new(Filter::Lattice, Method::Original)
                .with_radius(radius)
                .with_sigma_c(sigma_c),
        ),
        ("exact rgb", exact(ColorRange::Rgb)),
        ("exact band", exact(ColorRange::Band)),
    ]
}

/// Each contender's colors and time (ms, all cores).
fn run_all(cloud: &PointCloud, radius: f64, sigma_c: f64) -> Result<Vec<(Vec<[u8; 3]>, f64)>> {
    contenders(radius, sigma_c)
        .into_iter()
        .map(|(_, options)| {
            let started = Instant::now();
            let out = smooth(cloud, &options)?;
            Ok((out.colors, started.elapsed().as_secs_f64() * 1e3))
        })
        .collect()
}

/// The comparison on `scenes` (w × h, each noise of `noises`) and on the
/// real scans `real`; lattice.md and its pictures into `out`.
pub fn lattice_quality(
    out: &Path,
    scenes: &[String],
    (width, height): (usize, usize),
    noises: &[(&str, colorsmooth::Noise)],
    real: &[std::path::PathBuf],
) -> Result<()> {
    let started = Instant::now();
    std::fs::create_dir_all(out).map_err(Error::io(out))?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# The lattice beside the exact bilaterals\n\n\
         SPEC §3.1's `lattice` (σs = r/3) against the exact `bilateral --range rgb` it \
         approximates and the per-band bilateral, both with σs = r/3; {width}×{height} \
         scenes, noise seed 1; times on all cores, one run each.\n\n\
         ## Synthetic scenes, UQI against the clean colors\n\n\
         | scene | noise | r | σc | noisy | lattice | exact rgb | exact band | lattice − rgb | UQI(lattice, rgb) | ms lattice / rgb / band |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut pictures = Vec::new();
    for scene in scenes {
        let clean = colorsmooth::make_scene(scene, width, height, false, 0)?;
        for &(noise_name, noise) in noises {
            let mut noisy = clean.clone();
            noisy.colors = colorsmooth::add_noise(&clean, noise, 1)?;
            let q_noisy = uqi(&clean, &clean.colors, &noisy.colors)?;
            for radius in RADII {
                for sigma_c in SIGMA_CS {
                    let runs = run_all(&noisy, radius, sigma_c)?;
                    let q: Vec<f64> = runs
                        .iter()
                        .map(|(colors, _)| uqi(&clean, &clean.colors, colors))
                        .collect::<Result<_>>()?;
                    let agreement = uqi(&clean, &runs[1].0, &runs[0].0)?;
                    let _ = writeln!(
                        md,
                        "| {scene} | {noise_name} | {radius} | {sigma_c} | {} | {} | {} | {} | {:+.4} | {} | {} / {} / {} |",
                        fmt(q_noisy, 4),
                        fmt(q[0], 4),
                        fmt(q[1], 4),
                        fmt(q[2], 4),
                        q[0] - q[1],
                        fmt(agreement, 4),
                        fmt(runs[0].1, 0),
                        fmt(runs[1].1, 0),
                        fmt(runs[2].1, 0),
                    );
                    if pictures.is_empty() && radius == RADII[1] && sigma_c == SIGMA_CS[1] {
                        pictures.push((format!("{scene}, {noise_name}"), noisy.clone(), runs));
                    }
                }
            }
        }
    }
    if !real.is_empty() {
        let _ = writeln!(
            md,
            "\n## Real scans, UQI against the exact filters (no ground truth)\n\n\
             | scan | points | r | σc | UQI(lattice, exact rgb) | UQI(lattice, exact band) | UQI(exact band, exact rgb) | ms lattice / rgb / band |\n\
             |---|---|---|---|---|---|---|---|"
        );
    }
    for path in real {
        let cloud = colorsmooth::read_cloud(path)?;
        let name = path
            .file_stem()
            .map_or("scan".into(), |s| s.to_string_lossy().into_owned());
        for radius in [0.02, 0.04] {
            let sigma_c = SIGMA_CS[0];
            let runs = run_all(&cloud, radius, sigma_c)?;
            let _ = writeln!(
                md,
                "| {name} | {} | {radius} | {sigma_c} | {} | {} | {} | {} / {} / {} |",
                cloud.len(),
                fmt(uqi(&cloud, &runs[1].0, &runs[0].0)?, 4),
                fmt(uqi(&cloud, &runs[2].0, &runs[0].0)?, 4),
                fmt(uqi(&cloud, &runs[1].0, &runs[2].0)?, 4),
                fmt(runs[0].1, 0),
                fmt(runs[1].1, 0),
                fmt(runs[2].1, 0),
            );
            if radius == 0.04 {
                pictures.push((name.clone(), cloud.clone(), runs));
            }
        }
    }
    let _ = writeln!(md, "\n## Pictures\n");
    for (k, (label, cloud, runs)) in pictures.iter().enumerate() {
        // The lattice's difference from the exact rgb bilateral, ×8 on grey.
        let difference: Vec<[u8; 3]> = runs[0]
            .0
            .iter()
            .zip(&runs[1].0)
            .map(|(a, b)| {
                std::array::from_fn(|c| (128 + 8 * (a[c] as i32 - b[c] as i32)).clamp(0, 255) as u8)
            })
            .collect();
        let image = crate::image::Image::beside(&[
            crate::image::picture(cloud, &cloud.colors),
            crate::image::picture(cloud, &runs[1].0),
            crate::image::picture(cloud, &runs[0].0),
            crate::image::picture(cloud, &difference),
        ]);
        let file = format!("lattice_{k}.png");
        let target = out.join(&file);
        std::fs::write(&target, image.to_png()?).map_err(Error::io(&target))?;
        let _ = writeln!(
            md,
            "![{label}: input, exact rgb bilateral, lattice, difference]({file})\n\
             *{label}: input, exact `rgb` bilateral (σs = r/3), lattice, their difference ×8 on grey (r = {} m)*\n",
            if k == 0 { RADII[1] } else { 0.04 }
        );
    }
    let _ = writeln!(md, "Run time {:.0} s.", started.elapsed().as_secs_f64());
    let target = out.join("lattice.md");
    std::fs::write(&target, md).map_err(Error::io(&target))?;
    println!("{} written", target.display());
    Ok(())
}
