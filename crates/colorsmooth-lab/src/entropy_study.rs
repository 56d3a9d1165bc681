//! `colorsmooth entropy`: how a cloud's neighbourhood entropy is spread —
//! quantiles, a histogram in half-bit bins, and how many points fall below
//! the thresholds the methods use (SPEC §4, §5).

use std::path::PathBuf;
use std::time::Instant;

use colorsmooth::Result;
use serde_json::{Value, json};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct EntropyArgs {
    /// Input cloud: PLY, LAS/LAZ/COPC or PCD.
    input: PathBuf,
    /// Neighbourhood radius in metres.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_RADIUS)]
    radius: f64,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// The mean, or None for no values.
fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().fold(0.0, |a, b| a + b) / values.len() as f64)
}

/// A finite value, or JSON's null.
fn finite(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// Thresholds reported by `entropy`: how many points each method would treat as uniform.
const ENTROPY_THRESHOLDS: [f64; 8] = [1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 5.5, 6.0];

/// `colorsmooth entropy`: the distribution of H(S(i, r)) over a cloud.
pub fn entropy(a: &EntropyArgs) -> Result<()> {
    let cloud = colorsmooth::read_cloud(&a.input)?;
    let started = Instant::now();
    let map = colorsmooth::entropy_map(&cloud.positions, &cloud.colors, a.radius)?;
    let elapsed = started.elapsed().as_secs_f64() * 1e3;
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
    if a.json {
        println!(
            "{}",
            json!({
                "radius": a.radius, "points": cloud.len(), "valid": h.len(), "time_ms": elapsed,
                "mean": mean, "min": finite(quantile(0.0)), "p10": finite(quantile(0.1)),
                "median": finite(quantile(0.5)), "p90": finite(quantile(0.9)), "max": finite(quantile(1.0)),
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
