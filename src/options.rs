//! What to run: the filter, the method and their parameters (SPEC §1, §3, §5).
//!
//! Plain structs with `Default` (the SPEC's defaults) and `with_*` builders;
//! names arrive as strings only at the edges (CLI, JS) and are parsed here so
//! that every front end gives the same message for the same mistake.

use crate::error::{Error, Result};

macro_rules! named_enum {
    ($(#[$doc:meta])* $name:ident, $what:literal, { $($(#[$vdoc:meta])* $variant:ident => $text:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name { $($(#[$vdoc])* $variant),+ }

        impl $name {
            /// Every value, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// Every value's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// The name used on the command line, in JS and in JSON.
            pub const fn name(self) -> &'static str {
                match self { $($name::$variant => $text),+ }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::Error;
            fn from_str(s: &str) -> $crate::Result<Self> {
                $name::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| $crate::Error::UnknownName {
                    what: $what,
                    name: s.to_string(),
                    expected: $name::ALL.iter().map(|v| v.name()).collect::<Vec<_>>().join(", "),
                })
            }
        }
    };
}

pub(crate) use named_enum;

named_enum!(
    /// The smoothing filter (SPEC §3).
    Filter, "filter", {
    /// Unweighted mean of the neighbourhood.
    Mean => "mean",
    /// Spatial Gaussian weights.
    Gaussian => "gaussian",
    /// Spatial Gaussian times a color-range Gaussian.
    Bilateral => "bilateral",
    /// Per-band lower median.
    Median => "median",
    /// The joint position–color Gaussian on the permutohedral lattice
    /// (SPEC §3.1): approximate, linear in the points whatever the radius.
    Lattice => "lattice",
});

named_enum!(
    /// How the filter is applied (SPEC §5).
    Method, "method", {
    /// Every valid point, fixed radius.
    Original => "original",
    /// Only points whose neighbourhood entropy is below the threshold.
    Discrimination => "discrimination",
    /// Per-point radius shrunk until the entropy is below the threshold.
    Variation => "variation",
    /// One radius per patch, found at a random seed point.
    Batch => "batch",
});

named_enum!(
    /// The bilateral filter's color distance (SPEC §3).
    ColorRange, "range", {
    /// Each band weighted by its own difference (the paper's Algorithm 1).
    Band => "band",
    /// One weight from the squared RGB distance, shared by the three bands.
    Rgb => "rgb",
    /// No color term (the lattice only: an approximate Gaussian).
    None => "none",
});

impl ColorRange {
    /// The range a filter uses unless told otherwise: rgb for the lattice
    /// (SPEC §3.1), band for the rest (SPEC §3).
    pub fn default_for(filter: Filter) -> Self {
        match filter {
            Filter::Lattice => ColorRange::Rgb,
            _ => ColorRange::Band,
        }
    }

    /// The ranges `filter` takes: band or rgb for the bilateral, rgb or
    /// none for the lattice; the other filters have no color term and
    /// take (and ignore) any.
    pub fn taken_by(filter: Filter) -> &'static [ColorRange] {
        match filter {
            Filter::Bilateral => &[ColorRange::Band, ColorRange::Rgb],
            Filter::Lattice => &[ColorRange::Rgb, ColorRange::None],
            _ => ColorRange::ALL,
        }
    }
}

/// The spatial sigma when none is given (SPEC §3, §3.1): the radius a point
/// is smoothed with, and a third of it for the lattice, whose Gaussian has
/// no cut at the radius.
pub fn default_sigma_s(filter: Filter, radius: f64) -> f64 {
    match filter {
        Filter::Lattice => radius / 3.0,
        _ => radius,
    }
}

/// Everything a smoothing run needs besides the cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothOptions {
    /// The filter.
    pub filter: Filter,
    /// The method.
    pub method: Method,
    /// Neighbourhood radius r (metres); R_max for variation and batch.
    pub radius: f64,
    /// Spatial sigma (metres); `None` = [`default_sigma_s`] of the radius each
    /// point is smoothed with (the radius; a third of it for the lattice).
    pub sigma_s: Option<f64>,
    /// Range sigma on the 0..255 scale (bilateral only).
    pub sigma_c: f64,
    /// Bilateral color distance.
    pub range: ColorRange,
    /// Entropy threshold t in bits (0..=8).
    pub threshold: f64,
    /// Seed of the batch visiting order.
    pub seed: u64,
    /// The work budget (SPEC §9): a run whose estimated neighbour pairs
    /// exceed it is refused before it starts.
    pub max_pairs: u64,
}

/// The radius used when none is given: 3 cm, the paper's best for Kinect noise.
pub const DEFAULT_RADIUS: f64 = 0.03;
/// SPEC §3: σc defaults to 5 levels.
pub const DEFAULT_SIGMA_C: f64 = 5.0;
/// SPEC §5: the entropy threshold defaults to 4 bits.
pub const DEFAULT_THRESHOLD: f64 = 4.0;
/// SPEC §9: the work budget, ten times the paper's largest case (r = 0.11 on
/// a 640×480 frame, about 4·10⁸ pairs).
pub const DEFAULT_MAX_PAIRS: u64 = 4_000_000_000;

impl Default for SmoothOptions {
    fn default() -> Self {
        SmoothOptions {
            filter: Filter::Bilateral,
            method: Method::Original,
            radius: DEFAULT_RADIUS,
            sigma_s: None,
            sigma_c: DEFAULT_SIGMA_C,
            range: ColorRange::Band,
            threshold: DEFAULT_THRESHOLD,
            seed: 0,
            max_pairs: DEFAULT_MAX_PAIRS,
        }
    }
}

impl SmoothOptions {
    /// Default options with this filter and method (and the filter's
    /// default range).
    pub fn new(filter: Filter, method: Method) -> Self {
        SmoothOptions {
            filter,
            method,
            range: ColorRange::default_for(filter),
            ..Self::default()
        }
    }
    /// With this radius.
    pub fn with_radius(mut self, radius: f64) -> Self {
        self.radius = radius;
        self
    }
    /// With this spatial sigma (instead of the radius used).
    /// The spatial sigma of a point smoothed with `radius`: the given one,
    /// else [`default_sigma_s`].
    pub fn sigma_s_at(&self, radius: f64) -> f64 {
        self.sigma_s
            .unwrap_or_else(|| default_sigma_s(self.filter, radius))
    }

    /// With spatial sigma `sigma_s` (metres).
    pub fn with_sigma_s(mut self, sigma_s: f64) -> Self {
        self.sigma_s = Some(sigma_s);
        self
    }
    /// With this range sigma.
    pub fn with_sigma_c(mut self, sigma_c: f64) -> Self {
        self.sigma_c = sigma_c;
        self
    }
    /// With this bilateral color distance.
    pub fn with_range(mut self, range: ColorRange) -> Self {
        self.range = range;
        self
    }
    /// With this entropy threshold.
    pub fn with_threshold(mut self, threshold: f64) -> Self {
        self.threshold = threshold;
        self
    }
    /// With this batch seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// With this work budget (neighbour pairs).
    pub fn with_max_pairs(mut self, max_pairs: u64) -> Self {
        self.max_pairs = max_pairs;
        self
    }

    /// SPEC §1: every parameter is checked, whether or not the method uses it.
    pub fn validate(&self) -> Result<()> {
        positive("radius", self.radius)?;
        if let Some(s) = self.sigma_s {
            positive("sigma_s", s)?;
        }
        positive("sigma_c", self.sigma_c)?;
        if !ColorRange::taken_by(self.filter).contains(&self.range) {
            let reason = match self.filter {
                Filter::Lattice => "the lattice takes rgb or none (band is the exact bilateral's)",
                _ => "the bilateral takes band or rgb (none is the lattice's Gaussian)",
            };
            return Err(Error::invalid("range", self.range, reason));
        }
        if !(self.threshold.is_finite() && (0.0..=8.0).contains(&self.threshold)) {
            return Err(Error::invalid(
                "threshold",
                self.threshold,
                "must be a number of bits in 0..=8",
            ));
        }
        Ok(())
    }
}

fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(name, value, "must be a finite number > 0"))
    }
}
