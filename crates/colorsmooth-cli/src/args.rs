//! Arguments several commands share: the smoothing options, the run's
//! threads and report, and the parsers of names and sizes.

use colorsmooth::{ColorRange, Error, Filter, IndexKind, Method, SmoothOptions};

/// The smoothing options (SPEC §1), shared by `smooth` and `tiles plan`.
#[derive(clap::Args)]
pub(crate) struct OptionArgs {
    /// mean | gaussian | bilateral | median | lattice (approximate, linear in the points: SPEC §3.1).
    #[arg(long, default_value = "bilateral", value_parser = parse_name::<Filter>)]
    filter: Filter,
    /// original | discrimination | variation | batch.
    #[arg(long, default_value = "original", value_parser = parse_name::<Method>)]
    method: Method,
    /// Neighbourhood radius in metres (R_max for variation and batch).
    #[arg(long, default_value_t = colorsmooth::DEFAULT_RADIUS)]
    radius: f64,
    /// Spatial sigma in metres [default: the radius each point is smoothed with; a third of it for the lattice].
    #[arg(long)]
    sigma_s: Option<f64>,
    /// Range sigma of the bilateral filter, in levels of 0..255.
    #[arg(long, default_value_t = colorsmooth::DEFAULT_SIGMA_C)]
    sigma_c: f64,
    /// Color distance: band (per band) | rgb (one weight for all bands) | none (the lattice without colors: a Gaussian) [default: band for the bilateral, rgb for the lattice].
    #[arg(long, value_parser = parse_name::<ColorRange>)]
    range: Option<ColorRange>,
    /// Entropy threshold in bits, 0..=8 (discrimination, variation, batch).
    #[arg(long, default_value_t = colorsmooth::DEFAULT_THRESHOLD)]
    threshold: f64,
    /// Seed of the batch visiting order.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Work budget: refuse a run whose estimated neighbour pairs exceed it (SPEC §9).
    #[arg(long, default_value_t = colorsmooth::DEFAULT_MAX_PAIRS)]
    max_pairs: u64,
}

impl OptionArgs {
    /// The options, with the filter's default range unless one is given.
    pub(crate) fn options(&self) -> SmoothOptions {
        SmoothOptions {
            filter: self.filter,
            method: self.method,
            radius: self.radius,
            sigma_s: self.sigma_s,
            sigma_c: self.sigma_c,
            range: self.range.unwrap_or(ColorRange::default_for(self.filter)),
            threshold: self.threshold,
            seed: self.seed,
            max_pairs: self.max_pairs,
        }
    }
}

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn parse_name<T: std::str::FromStr<Err = Error>>(
    s: &str,
) -> std::result::Result<T, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

pub(crate) fn parse_index(s: &str) -> std::result::Result<IndexKind, String> {
    match s {
        "grid" => Ok(IndexKind::Grid),
        "kdtree" => Ok(IndexKind::KdTree),
        _ => Err(format!("unknown index {s:?}; expected grid or kdtree")),
    }
}

/// A size in bytes: a number with an optional unit, B, KB/MB/GB/TB
/// (powers of 1000) or KiB/MiB/GiB/TiB (powers of 1024).
pub(crate) fn parse_bytes(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale: f64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024f64.powi(2),
        "gib" => 1024f64.powi(3),
        "tib" => 1024f64.powi(4),
        _ => {
            return Err(format!(
                "{s:?}: unknown unit {unit:?} (B, KB, MB, GB, TB, KiB, MiB, GiB, TiB)"
            ));
        }
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok((v * scale) as u64),
        _ => Err(format!("{s:?} is not a positive size (e.g. 2GiB)")),
    }
}
