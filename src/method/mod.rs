//! The four methods of SPEC §5: original, discrimination, variation, batch.
//!
//! A [`Smoother`] builds the neighbourhood index once (and, for batch, walks
//! the visiting order once) and can then smooth any index range of the cloud;
//! the slices of several ranges are exactly the single-run result, which is
//! what lets workers split a cloud.
//!
//! Each point goes through two steps, the same for a run and for a threshold
//! sweep: the method's decision (smoothed or not, the radius step, the
//! entropy — one query at R at most), then the filter, once per distinct
//! radius the decisions ask for.

use std::borrow::Cow;
use std::ops::Range;
use std::sync::OnceLock;

use crate::cloud::{PointCloud, is_valid_position};
use crate::entropy::{Histogram, is_below, neighborhood_entropy};
use crate::error::{Error, Result};
use crate::filter::round_to_level;
use crate::filter::{Kernel, Scratch as FilterScratch};
use crate::neighbors::{IndexKind, NeighborIndex, Neighborhood, squared_bound};
use crate::options::{ColorRange, Filter, Method, SmoothOptions};
use crate::parallel::{BLOCK, map_blocks, map_blocks_of, map_parts, threads};
use crate::rng::visiting_order;

mod batch;
mod decide;
mod lattice_run;
mod sweep;

pub(crate) use batch::BatchWalk;
use batch::*;
use decide::*;
pub use lattice_run::{LatticeColors, lattice_with_scale};
pub use sweep::{sweep_filters, sweep_thresholds};

/// SPEC §5.2: radii r_k = R·(20 − k)/20, k = 0..=19.
const STEPS: usize = 20;

/// The result of one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointOutcome {
    /// Its new color (the input color when not smoothed).
    pub color: [u8; 3],
    /// Whether the filter was applied.
    pub smoothed: bool,
    /// The radius it was smoothed with (0 when not smoothed).
    pub radius: f64,
    /// The entropy the method computed for it (NaN for original and invalid points).
    pub entropy: f64,
    /// Neighbourhood members examined for it (queries and subsets).
    neighbors: u32,
}

impl PointOutcome {
    /// A point left as it was: its input color, not smoothed.
    fn untouched(color: [u8; 3]) -> Self {
        PointOutcome {
            color,
            smoothed: false,
            radius: 0.0,
            entropy: f64::NAN,
            neighbors: 0,
        }
    }
}

/// Counts and timings of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SmoothStats {
    /// Points in the range processed.
    pub points: usize,
    /// Valid points among them.
    pub valid: usize,
    /// Points smoothed.
    pub smoothed: usize,
    /// Batch only: seed points of the visiting walk (whole cloud).
    pub seeds: Option<usize>,
    /// Sum of the neighbourhood sizes queried.
    pub neighbors_visited: u64,
    /// The whole run's neighbour pairs as estimated before it started (SPEC §9).
    pub estimated_pairs: u64,
    /// Building the index (and the batch walk), milliseconds.
    pub index_ms: f64,
    /// Filtering the range, milliseconds.
    pub filter_ms: f64,
}

/// New colors plus, per point, what the method did.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothOutput {
    /// New colors of the points of the range.
    pub colors: Vec<[u8; 3]>,
    /// Smoothed or not.
    pub smoothed: Vec<bool>,
    /// Radius used (0 when not smoothed).
    pub radius: Vec<f64>,
    /// Entropy where computed, NaN elsewhere.
    pub entropy: Vec<f64>,
    /// Counts and timings.
    pub stats: SmoothStats,
}

/// How the statistics of a run's parts add up to the run's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatsSum {
    /// Disjoint ranges of one run, one after the other: the counts, the
    /// neighbours visited and the filtering time add; the index's time,
    /// the pair estimate and the seeds are the run's (each part carries
    /// them).
    Ranges,
    /// Disjoint ranges of one run at once (workers): as `Ranges`, but the
    /// times are the longest part's.
    Workers,
    /// Tiles of one cloud, halos included: their work adds (neighbours,
    /// estimated pairs, times, seeds); the counts are the whole cloud's,
    /// which the caller keeps.
    Tiles,
}

impl SmoothStats {
    /// Adds `part`'s statistics to these, the way `how` says.
    pub fn add(&mut self, part: &SmoothStats, how: StatsSum) {
        self.neighbors_visited += part.neighbors_visited;
        match how {
            StatsSum::Ranges | StatsSum::Workers => {
                self.points += part.points;
                self.valid += part.valid;
                self.smoothed += part.smoothed;
                self.seeds = part.seeds;
                self.estimated_pairs = part.estimated_pairs;
                if how == StatsSum::Ranges {
                    self.index_ms = part.index_ms;
                    self.filter_ms += part.filter_ms;
                } else {
                    self.index_ms = self.index_ms.max(part.index_ms);
                    self.filter_ms = self.filter_ms.max(part.filter_ms);
                }
            }
            StatsSum::Tiles => {
                if let Some(seeds) = part.seeds {
                    self.seeds = Some(self.seeds.unwrap_or(0) + seeds);
                }
                self.estimated_pairs += part.estimated_pairs;
                self.index_ms += part.index_ms;
                self.filter_ms += part.filter_ms;
            }
        }
    }
}

/// The means a run reports, gathered part by part: of the radii its
/// smoothed points were smoothed with, and of the finite entropies.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Means {
    radius_sum: f64,
    smoothed: usize,
    entropy_sum: f64,
    entropies: usize,
}

impl Means {
    /// Adds points' outcomes (a run's, a range's or a tile's own points').
    pub fn add(&mut self, smoothed: &[bool], radius: &[f64], entropy: &[f64]) {
        for (k, &s) in smoothed.iter().enumerate() {
            if s {
                self.radius_sum += radius[k];
                self.smoothed += 1;
            }
        }
        for &h in entropy.iter().filter(|h| h.is_finite()) {
            self.entropy_sum += h;
            self.entropies += 1;
        }
    }

    /// The mean radius of the smoothed points (none smoothed: `None`).
    pub fn radius(&self) -> Option<f64> {
        (self.smoothed > 0).then(|| self.radius_sum / self.smoothed as f64)
    }

    /// The mean of the finite entropies (none: `None`).
    pub fn entropy(&self) -> Option<f64> {
        (self.entropies > 0).then(|| self.entropy_sum / self.entropies as f64)
    }
}

impl SmoothOutput {
    /// `part`'s points after these, its statistics added as a range's.
    fn append(&mut self, part: SmoothOutput) {
        self.colors.extend(part.colors);
        self.smoothed.extend(part.smoothed);
        self.radius.extend(part.radius);
        self.entropy.extend(part.entropy);
        self.stats.add(&part.stats, StatsSum::Ranges);
    }
}

/// A cloud prepared for smoothing with one set of options.
pub struct Smoother {
    /// The index, which also keeps the input colors.
    index: NeighborIndex,
    options: SmoothOptions,
    kernel: Kernel,
    radii: [f64; STEPS],
    bounds: [f64; STEPS],
    batch: Option<BatchPlan>,
    /// The lattice filter's colors per step over the whole cloud, each
    /// made once when first asked by a run over part of the cloud (a
    /// worker runs its share in many ranges).
    lattices: [OnceLock<Vec<[u8; 3]>>; STEPS],
    index_ms: f64,
    estimated_pairs: u64,
}

/// Buffers one worker reuses from point to point.
#[derive(Default)]
struct Scratch {
    neighbors: Neighborhood,
    subset: Neighborhood,
    shells: Vec<u8>,
    by_shell: Vec<u32>,
    histogram: Histogram,
    filter: FilterScratch,
    /// The filter's results at the steps already applied to this point:
    /// (step, color, members).
    applied: Vec<(usize, [u8; 3], u32)>,
    /// The point and radius whose ball `neighbors` holds when a filter
    /// queried it (`None` after an evidence query, which shells it).
    queried_at: Option<(usize, u64)>,
}

/// Smooths a whole cloud: the one-call form of [`Smoother`].
pub fn smooth(cloud: &PointCloud, options: &SmoothOptions) -> Result<SmoothOutput> {
    let smoother = Smoother::new(&cloud.positions, &cloud.colors, options.clone())?;
    Ok(smoother.run(0..cloud.len(), &|_| {}))
}

impl Smoother {
    /// Validates the options, builds the index with the default structure.
    pub fn new<'a>(
        positions: impl Into<Cow<'a, [[f32; 3]]>>,
        colors: impl Into<Cow<'a, [[u8; 3]]>>,
        options: SmoothOptions,
    ) -> Result<Self> {
        Self::with_index(positions, colors, options, IndexKind::default())
    }

    /// As [`Smoother::new`], with a chosen index structure.
    pub fn with_index<'a>(
        positions: impl Into<Cow<'a, [[f32; 3]]>>,
        colors: impl Into<Cow<'a, [[u8; 3]]>>,
        options: SmoothOptions,
        kind: IndexKind,
    ) -> Result<Self> {
        let positions = positions.into();
        let walk = (options.method == Method::Batch)
            .then(|| BatchWalk::whole(positions.len(), options.seed));
        Self::walking(positions, colors, options, kind, walk)
    }

    /// A tile of a cloud (SPEC §10): its own points and its halo, and for
    /// batch the tile's walk (its own points in the global visiting order).
    pub(crate) fn for_tile(
        positions: Vec<[f32; 3]>,
        colors: Vec<[u8; 3]>,
        options: SmoothOptions,
        walk: Option<BatchWalk>,
    ) -> Result<Self> {
        Self::walking(positions, colors, options, IndexKind::default(), walk)
    }

    fn walking<'a>(
        positions: impl Into<Cow<'a, [[f32; 3]]>>,
        colors: impl Into<Cow<'a, [[u8; 3]]>>,
        options: SmoothOptions,
        kind: IndexKind,
        walk: Option<BatchWalk>,
    ) -> Result<Self> {
        let started = web_time::Instant::now();
        let mut smoother = Self::prepare(positions, colors, options, kind)?;
        if let Some(walk) = walk.filter(|_| smoother.options.method == Method::Batch) {
            smoother.batch = Some(smoother.walk_batch(smoother.options.threshold, &walk));
        }
        smoother.index_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(smoother)
    }

    /// The smoother without its batch walk (a sweep walks once per
    /// threshold): options checked, index built, work budget applied.
    fn prepare<'a>(
        positions: impl Into<Cow<'a, [[f32; 3]]>>,
        colors: impl Into<Cow<'a, [[u8; 3]]>>,
        options: SmoothOptions,
        kind: IndexKind,
    ) -> Result<Self> {
        options.validate()?;
        let (positions, colors) = (positions.into(), colors.into());
        if positions.len() > u32::MAX as usize {
            return Err(Error::LengthMismatch {
                what: format!("{} points exceed the limit of 2^32 − 1", positions.len()),
            });
        }
        let started = web_time::Instant::now();
        let r = options.radius;
        let radii: [f64; STEPS] = std::array::from_fn(|k| r * (STEPS - k) as f64 / STEPS as f64);
        // The lattice over every point asks no neighbours (and its work
        // does not grow with r); its entropy methods' queries at R do.
        let queries = !(options.filter == Filter::Lattice && options.method == Method::Original);
        let index = match queries {
            true => NeighborIndex::build(positions, colors, kind, r)?,
            false => NeighborIndex::unindexed(positions, colors)?,
        };
        // SPEC §9: refuse what would run for hours before starting it.
        let estimate = if queries { index.estimated_pairs(r) } else { 0 };
        if estimate > options.max_pairs {
            return Err(Error::TooMuchWork {
                estimate: estimate as f64,
                max_pairs: options.max_pairs as f64,
                radius: r,
                points: index
                    .positions()
                    .iter()
                    .filter(|p| is_valid_position(p))
                    .count(),
            });
        }
        Ok(Smoother {
            index,
            kernel: Kernel::new(&options),
            bounds: radii.map(squared_bound),
            radii,
            options,
            batch: None,
            lattices: Default::default(),
            index_ms: started.elapsed().as_secs_f64() * 1e3,
            estimated_pairs: estimate,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.index.colors().len()
    }

    /// True for an empty cloud.
    pub fn is_empty(&self) -> bool {
        self.index.colors().is_empty()
    }

    /// The options in force.
    pub fn options(&self) -> &SmoothOptions {
        &self.options
    }

    /// Smooths the points of `range`; `progress` is told how many more points are done.
    pub fn run(&self, range: Range<usize>, progress: &(dyn Fn(usize) + Sync)) -> SmoothOutput {
        let started = web_time::Instant::now();
        let range = range.start.min(self.len())..range.end.min(self.len());
        let stats = SmoothStats {
            points: range.len(),
            valid: (range.clone())
                .filter(|&i| is_valid_position(&self.index.positions()[i]))
                .count(),
            seeds: self.batch.as_ref().map(|b| b.seeds),
            index_ms: self.index_ms,
            estimated_pairs: self.estimated_pairs,
            ..SmoothStats::default()
        };
        let mut out = match self.options.filter {
            Filter::Lattice => {
                let threshold = [self.options.threshold];
                let outcome =
                    self.lattice_outcomes(range.clone(), &threshold, self.batch.as_slice());
                assemble(range.clone(), || (), |_, i| outcome(i, 0), progress, stats)
            }
            _ => assemble(
                range.clone(),
                Scratch::default,
                |s, i| self.point(i, s),
                progress,
                stats,
            ),
        };
        out.stats.filter_ms = started.elapsed().as_secs_f64() * 1e3;
        out
    }

    /// Smooths the points of each of `ranges` in turn, their outputs one
    /// after another and their counts and times added: a lattice slab's own
    /// points come as hundreds of short runs (one per scan line), which one
    /// call then serves, where a call each cost a worker more than the
    /// reading out.
    pub fn run_ranges(
        &self,
        ranges: &[Range<usize>],
        progress: &(dyn Fn(usize) + Sync),
    ) -> SmoothOutput {
        // An empty run carries the whole run's counts (seeds, index time,
        // estimate); each range's output follows it.
        let mut all = self.run(0..0, progress);
        for range in ranges {
            all.append(self.run(range.clone(), progress));
        }
        all
    }

    /// Point i of a run: its evidence, its decision under the run's
    /// threshold, the filter at the step decided.
    fn point(&self, i: usize, s: &mut Scratch) -> PointOutcome {
        let input = self.index.colors()[i];
        if !is_valid_position(&self.index.positions()[i]) {
            return PointOutcome::untouched(input);
        }
        let (evidence, queried) = self.evidence(i, s);
        let decision = self.decide(i, &evidence, self.options.threshold, self.batch.as_ref());
        let (color, members) = match decision.step {
            Some(k) => self.filter_at(&self.kernel, i, k, queried > 0, s),
            None => (input, 0),
        };
        self.outcome(input, decision, queried, color, members)
    }

    /// The outcome of a decision: the filtered color and the members
    /// examined (the evidence's query and the filter's) when smoothed.
    fn outcome(
        &self,
        input: [u8; 3],
        decision: Decision,
        queried: u32,
        color: [u8; 3],
        members: u32,
    ) -> PointOutcome {
        let smoothed = decision.step.is_some();
        PointOutcome {
            color: if smoothed { color } else { input },
            smoothed,
            radius: decision.step.map_or(0.0, |k| self.radius_of(k)),
            entropy: decision.entropy,
            neighbors: queried + members,
        }
    }

    /// The radius of step k: R itself for original and discrimination,
    /// r_k = R·(20 − k)/20 for variation and batch.
    fn radius_of(&self, k: usize) -> f64 {
        match self.options.method {
            Method::Original | Method::Discrimination => self.options.radius,
            Method::Variation | Method::Batch => self.radii[k],
        }
    }

    /// The filter on point i at step k, and the members it used: over
    /// S(i, R) held in `s.neighbors` when the decision `queried` it (all of
    /// it at step 0, the members of shells ≥ k otherwise), else from the
    /// index at the step's radius (folded straight from it when the filter
    /// can be).
    fn filter_at(
        &self,
        kernel: &Kernel,
        i: usize,
        k: usize,
        queried: bool,
        s: &mut Scratch,
    ) -> ([u8; 3], u32) {
        let (input, colors, radius) = (
            self.index.colors()[i],
            self.index.colors(),
            self.radius_of(k),
        );
        let members = if queried {
            if k > 0 {
                s.subset.clear();
                s.subset.extend(
                    s.neighbors
                        .iter()
                        .zip(&s.shells)
                        .filter(|&(_, &shell)| shell as usize >= k)
                        .map(|(n, _)| n),
                );
                &s.subset
            } else {
                &s.neighbors
            }
        } else {
            if let Some(folded) = kernel.fold(&self.index, i, radius, &mut s.filter) {
                return folded;
            }
            // Another kernel of a sweep may have asked the same already.
            let asked = Some((i, radius.to_bits()));
            if s.queried_at != asked {
                self.index.within(i, radius, &mut s.neighbors);
                s.queried_at = asked;
            }
            &s.neighbors
        };
        let color = kernel.apply(input, members, colors, radius, &mut s.filter);
        (color, members.len() as u32)
    }
}

/// H(S(i, r)) for every point (NaN for invalid points): the entropy view.
pub fn entropy_map(positions: &[[f32; 3]], colors: &[[u8; 3]], radius: f64) -> Result<Vec<f64>> {
    SmoothOptions::default().with_radius(radius).validate()?;
    let index = NeighborIndex::build(positions, colors, IndexKind::default(), radius)?;
    Ok(map_blocks(
        0..positions.len(),
        Scratch::default,
        |s, block| {
            block
                .map(|i| {
                    if !is_valid_position(&positions[i]) {
                        return f64::NAN;
                    }
                    index.within(i, radius, &mut s.neighbors);
                    neighborhood_entropy(&s.neighbors, colors, &mut s.histogram)
                })
                .collect()
        },
    ))
}

/// The outcomes of `range`, `outcome(scratch, i)` each, as the output:
/// made block by block side by side (`init` makes a worker's scratch),
/// each block written straight into the output's arrays and reported to
/// `progress`, with the smoothed points and the neighbours visited counted
/// into `stats`.
fn assemble<S>(
    range: Range<usize>,
    init: impl Fn() -> S + Sync + Send,
    outcome: impl Fn(&mut S, usize) -> PointOutcome + Sync + Send,
    progress: &(dyn Fn(usize) + Sync),
    mut stats: SmoothStats,
) -> SmoothOutput {
    let n = range.len();
    let mut out = SmoothOutput {
        colors: vec![[0; 3]; n],
        smoothed: vec![false; n],
        radius: vec![0.0; n],
        entropy: vec![0.0; n],
        stats: SmoothStats::default(),
    };
    let blocks: Vec<_> = (out.colors.chunks_mut(BLOCK))
        .zip(out.smoothed.chunks_mut(BLOCK))
        .zip(out.radius.chunks_mut(BLOCK))
        .zip(out.entropy.chunks_mut(BLOCK))
        .enumerate()
        .collect();
    let counts = map_parts(
        blocks,
        init,
        |s, (b, (((colors, smoothed), radius), entropy))| {
            let first = range.start + b * BLOCK;
            let (mut smoothed_points, mut visited) = (0, 0);
            for k in 0..colors.len() {
                let o = outcome(s, first + k);
                smoothed_points += o.smoothed as usize;
                visited += o.neighbors as u64;
                (colors[k], smoothed[k], radius[k], entropy[k]) =
                    (o.color, o.smoothed, o.radius, o.entropy);
            }
            progress(colors.len());
            (smoothed_points, visited)
        },
    );
    for (smoothed_points, visited) in counts {
        stats.smoothed += smoothed_points;
        stats.neighbors_visited += visited;
    }
    out.stats = stats;
    out
}
