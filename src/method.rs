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
use crate::parallel::{map_blocks, map_blocks_of, threads};
use crate::rng::visiting_order;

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

/// Per point of the batch walk: the radius step of its patch and its seed's entropy.
struct BatchPlan {
    step: Vec<u8>,
    entropy: Vec<f64>,
    seeds: usize,
}

/// What the method learns of a point before any threshold applies: its
/// entropy at R (discrimination) or over the 20 radii (variation) from the
/// one query at R, which it leaves in the scratch; nothing for original and
/// batch (whose walk decided already).
enum Evidence {
    None,
    Entropy(f64),
    Profile([f64; STEPS]),
}

/// SPEC §5 for one point under one threshold: the radius step it is
/// smoothed with (`None`: left as it is) and the entropy the method computed.
#[derive(Debug, Clone, Copy)]
struct Decision {
    step: Option<usize>,
    entropy: f64,
}

/// SPEC §5.2's rule: the first step k = 0..=18 whose entropy is below the
/// threshold, else 19.
fn first_step_below(profile: &[f64; STEPS], threshold: f64) -> usize {
    profile[..STEPS - 1]
        .iter()
        .position(|&h| is_below(h, threshold))
        .unwrap_or(STEPS - 1)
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
    /// The lattice filter's colors per step, each made once when first
    /// asked (a worker runs its share in many ranges).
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
        let started = web_time::Instant::now();
        let mut smoother = Self::prepare(positions, colors, options, kind)?;
        if smoother.options.method == Method::Batch {
            smoother.batch = Some(smoother.walk_batch(smoother.options.threshold));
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
        let outcomes = match self.options.filter {
            Filter::Lattice => {
                let threshold = [self.options.threshold];
                let mut per_threshold =
                    self.lattice_outcomes(range.clone(), &threshold, self.batch.as_slice());
                progress(range.len());
                per_threshold.swap_remove(0)
            }
            _ => map_blocks(range.clone(), Scratch::default, |s, block| {
                let done: Vec<PointOutcome> = block.clone().map(|i| self.point(i, s)).collect();
                progress(block.len());
                done
            }),
        };
        let stats = SmoothStats {
            points: range.len(),
            valid: (range.clone())
                .filter(|&i| is_valid_position(&self.index.positions()[i]))
                .count(),
            seeds: self.batch.as_ref().map(|b| b.seeds),
            index_ms: self.index_ms,
            estimated_pairs: self.estimated_pairs,
            filter_ms: started.elapsed().as_secs_f64() * 1e3,
            ..SmoothStats::default()
        };
        assemble(outcomes.iter(), stats)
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
            Some(k) => self.filter_at(i, k, queried > 0, s),
            None => (input, 0),
        };
        self.outcome(input, decision, queried, color, members)
    }

    /// Point i under each threshold (`plans[t]`: the batch walk of
    /// `thresholds[t]`): one evidence, a decision per threshold, the filter
    /// once per distinct step they ask for.
    fn sweep_point(
        &self,
        i: usize,
        thresholds: &[f64],
        plans: &[BatchPlan],
        s: &mut Scratch,
    ) -> Vec<PointOutcome> {
        let input = self.index.colors()[i];
        if !is_valid_position(&self.index.positions()[i]) {
            return vec![PointOutcome::untouched(input); thresholds.len()];
        }
        let (evidence, queried) = self.evidence(i, s);
        s.applied.clear();
        (0..thresholds.len())
            .map(|t| {
                let decision = self.decide(i, &evidence, thresholds[t], plans.get(t));
                let (color, members) = match decision.step {
                    None => (input, 0),
                    Some(k) => match s.applied.iter().find(|a| a.0 == k) {
                        Some(&(_, color, members)) => (color, members),
                        None => {
                            let (color, members) = self.filter_at(i, k, queried > 0, s);
                            s.applied.push((k, color, members));
                            (color, members)
                        }
                    },
                };
                self.outcome(input, decision, queried, color, members)
            })
            .collect()
    }

    /// SPEC §3.1 under each threshold (`plans[t]`: the batch walk of
    /// `thresholds[t]`), per threshold the outcomes of `range`: every
    /// point's decisions as for the other filters, then one lattice per
    /// distinct step decided, built over all the cloud's valid points (so a
    /// range is exactly a slice of the whole run), each point sliced from
    /// its step's lattice.
    fn lattice_outcomes(
        &self,
        range: Range<usize>,
        thresholds: &[f64],
        plans: &[BatchPlan],
    ) -> Vec<Vec<PointOutcome>> {
        // Each valid point's decision under each threshold, with the members
        // its query examined: point i's under threshold t at (i − start)·T + t.
        let per_point = thresholds.len();
        let decided: Vec<Option<(Decision, u32)>> =
            map_blocks(range.clone(), Scratch::default, |s, block| {
                let mut decided = Vec::with_capacity(block.len() * per_point);
                for i in block {
                    if is_valid_position(&self.index.positions()[i]) {
                        let (evidence, queried) = self.evidence(i, s);
                        decided.extend(thresholds.iter().zip(0..).map(|(&threshold, t)| {
                            Some((self.decide(i, &evidence, threshold, plans.get(t)), queried))
                        }));
                    } else {
                        decided.extend(std::iter::repeat_n(None, per_point));
                    }
                }
                decided
            });
        // The lattices first, before the outcomes take their room.
        let mut used = [false; STEPS];
        for (d, _) in decided.iter().flatten() {
            if let Some(k) = d.step {
                used[k] = true;
            }
        }
        for k in (0..STEPS).filter(|&k| used[k]) {
            self.lattices[k].get_or_init(|| self.lattice_at(k));
        }
        let colors = self.index.colors();
        (0..per_point)
            .map(|t| {
                let decisions = decided.iter().skip(t).step_by(per_point.max(1));
                decisions
                    .zip(range.clone())
                    .map(|(d, i)| match d {
                        Some((decision, queried)) => {
                            let color = decision.step.and_then(|k| self.lattices[k].get());
                            let color = color.map_or(colors[i], |sliced| sliced[i]);
                            self.outcome(colors[i], *decision, *queried, color, 0)
                        }
                        None => PointOutcome::untouched(colors[i]),
                    })
                    .collect()
            })
            .collect()
    }

    /// The lattice of step k's radius over every valid point (σs = r/3
    /// unless given, SPEC §3.1): the new color of each point (invalid points
    /// keep theirs).
    ///
    /// On more than one thread the cloud is cut into a slab per thread, each
    /// with the halo the lattice reaches (`crate::slab`), and the slabs'
    /// lattices are built side by side: the same bits as one lattice, with
    /// none of its serial phases.
    fn lattice_at(&self, k: usize) -> Vec<[u8; 3]> {
        let (positions, colors) = (self.index.positions(), self.index.colors());
        let sigma_s = self.options.sigma_s_at(self.radius_of(k));
        let halo = crate::slab::lattice_reach(sigma_s);
        let slabs = crate::slab::slabs_for_workers(positions, threads(), halo);
        let sliced = map_blocks_of(
            1,
            0..slabs.len(),
            || (),
            |_, one| {
                let slab = &slabs[one.start];
                let (valid, own): (Vec<usize>, Vec<bool>) = (slab.members.iter())
                    .map(|&i| i as usize)
                    .zip(slab.owned_mask())
                    .filter(|&(i, _)| is_valid_position(&positions[i]))
                    .unzip();
                let points = LatticePoints {
                    positions,
                    colors,
                    valid: &valid,
                    inv_s: (1.0 / sigma_s) as f32,
                    inv_c: (1.0 / self.options.sigma_c) as f32,
                };
                let filtered = match self.options.range {
                    ColorRange::None => crate::lattice::filter::<3, 4>(&points),
                    _ => crate::lattice::filter::<6, 7>(&points),
                };
                let owned = valid.into_iter().zip(own).zip(filtered);
                vec![
                    owned
                        .filter(|&((_, own), _)| own)
                        .map(|((i, _), v)| (i, v))
                        .collect::<Vec<_>>(),
                ]
            },
        );
        let mut out = colors.to_vec();
        for (i, v) in sliced.into_iter().flatten() {
            out[i] = v.map(|x| round_to_level(x as f64));
        }
        out
    }

    /// What the method learns of valid point i before a threshold applies,
    /// and the members its query examined (|S(i, R)|, then held in
    /// `s.neighbors`, with the shells in `s.shells` for variation; 0 when
    /// it needs no query).
    fn evidence(&self, i: usize, s: &mut Scratch) -> (Evidence, u32) {
        match self.options.method {
            Method::Original | Method::Batch => (Evidence::None, 0),
            method => {
                self.index.within(i, self.options.radius, &mut s.neighbors);
                let evidence = match method {
                    Method::Discrimination => Evidence::Entropy(neighborhood_entropy(
                        &s.neighbors,
                        self.index.colors(),
                        &mut s.histogram,
                    )),
                    _ => Evidence::Profile(self.entropy_profile(s)),
                };
                (evidence, s.neighbors.len() as u32)
            }
        }
    }

    /// SPEC §5: point i's decision under `threshold` from its evidence
    /// (batch: from `plan`, the walk of that threshold).
    fn decide(
        &self,
        i: usize,
        evidence: &Evidence,
        threshold: f64,
        plan: Option<&BatchPlan>,
    ) -> Decision {
        match (evidence, plan) {
            (Evidence::Entropy(h), _) => Decision {
                step: is_below(*h, threshold).then_some(0),
                entropy: *h,
            },
            (Evidence::Profile(profile), _) => {
                let k = first_step_below(profile, threshold);
                Decision {
                    step: Some(k),
                    entropy: profile[k],
                }
            }
            (Evidence::None, Some(plan)) => Decision {
                step: Some(plan.step[i] as usize),
                entropy: plan.entropy[i],
            },
            (Evidence::None, None) => Decision {
                step: Some(0),
                entropy: f64::NAN,
            },
        }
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
    fn filter_at(&self, i: usize, k: usize, queried: bool, s: &mut Scratch) -> ([u8; 3], u32) {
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
            if let Some(folded) = self.kernel.fold(&self.index, i, radius, &mut s.filter) {
                return folded;
            }
            self.index.within(i, radius, &mut s.neighbors);
            &s.neighbors
        };
        let color = self
            .kernel
            .apply(input, members, colors, radius, &mut s.filter);
        (color, members.len() as u32)
    }

    /// Fills `s.shells` (each neighbour's last step k with it inside
    /// S(i, r_k)) and `s.by_shell` (neighbour positions grouped by shell);
    /// returns where each shell starts.
    fn bucket_shells(&self, s: &mut Scratch) -> [u32; STEPS + 1] {
        let mut bucket_len = [0u32; STEPS + 1];
        s.shells.clear();
        for &d2 in s.neighbors.squared_distances() {
            // bounds decrease with k; the neighbour is inside for k < count.
            let shell = self.bounds.partition_point(|&b| d2 <= b) - 1;
            s.shells.push(shell as u8);
            bucket_len[shell + 1] += 1;
        }
        for k in 1..=STEPS {
            bucket_len[k] += bucket_len[k - 1];
        }
        let starts = bucket_len;
        s.by_shell.clear();
        s.by_shell.resize(s.neighbors.len(), 0);
        for (j, &shell) in s.shells.iter().enumerate() {
            s.by_shell[bucket_len[shell as usize] as usize] = j as u32;
            bucket_len[shell as usize] += 1;
        }
        starts
    }

    /// H(S(i, r_k)) for every k = 0..=19 over `s.neighbors` = S(i, R), from
    /// the inside out: the histogram grows by one shell per step (S(i, r_19)
    /// first), so each member is counted once and never uncounted.
    fn entropy_profile(&self, s: &mut Scratch) -> [f64; STEPS] {
        let starts = self.bucket_shells(s);
        let (colors, indices) = (self.index.colors(), s.neighbors.indices());
        let mut profile = [0.0; STEPS];
        for k in (0..STEPS).rev() {
            for &j in &s.by_shell[starts[k] as usize..starts[k + 1] as usize] {
                s.histogram.add(colors[indices[j as usize] as usize]);
            }
            profile[k] = s.histogram.entropy();
        }
        s.histogram
            .clear_after(indices.iter().map(|&j| colors[j as usize]));
        profile
    }

    /// SPEC §5.3 steps 1–4: which radius each point's patch shares.
    ///
    /// The walk is serial by definition, but its costly part — each seed's
    /// query and entropy profile — is not: on several threads, a window of
    /// the next seeds still open is worked out in parallel, then applied in
    /// visiting order, skipping those an earlier seed of the window has
    /// covered meanwhile (the serial walk would have skipped them too). The
    /// window grows while few are wasted and shrinks when many are. Same plan
    /// as the one-by-one walk, on any number of threads.
    fn walk_batch(&self, threshold: f64) -> BatchPlan {
        let n = self.len();
        let positions = self.index.positions();
        let mut plan = BatchPlan {
            step: vec![0; n],
            entropy: vec![f64::NAN; n],
            seeds: 0,
        };
        let mut visited = vec![false; n];
        let order = visiting_order(n, self.options.seed);
        let parallel = threads() > 1;
        let mut width = if parallel { WALK_WINDOW.start } else { 1 };
        let mut serial = Scratch::default();
        let mut next = 0;
        while next < order.len() {
            let mut window = Vec::with_capacity(width);
            while next < order.len() && window.len() < width {
                let seed = order[next] as usize;
                next += 1;
                if !visited[seed] && is_valid_position(&positions[seed]) {
                    window.push(seed);
                }
            }
            let patches = if parallel {
                map_blocks_of(WALK_BLOCK, 0..window.len(), Scratch::default, |s, block| {
                    block.map(|w| self.patch(window[w], threshold, s)).collect()
                })
            } else {
                window
                    .iter()
                    .map(|&seed| self.patch(seed, threshold, &mut serial))
                    .collect()
            };
            let mut wasted = 0;
            for (&seed, patch) in window.iter().zip(patches) {
                if visited[seed] {
                    wasted += 1;
                    continue;
                }
                plan.seeds += 1;
                for &q in &patch.members {
                    let q = q as usize;
                    if !visited[q] {
                        visited[q] = true;
                        plan.step[q] = patch.step as u8;
                        plan.entropy[q] = patch.entropy;
                    }
                }
            }
            if parallel {
                if 4 * wasted < window.len() {
                    width = (2 * width).min(WALK_WINDOW.end);
                } else if 2 * wasted > window.len() {
                    width = (width / 2).max(WALK_WINDOW.start);
                }
            }
        }
        plan
    }

    /// SPEC §5.3 steps 2–3 for one seed: r* and its entropy, and the points
    /// within r_proc that its patch would take.
    fn patch(&self, seed: usize, threshold: f64, s: &mut Scratch) -> Patch {
        let big_r = self.options.radius;
        self.index.within(seed, big_r, &mut s.neighbors);
        let profile = self.entropy_profile(s);
        let k = first_step_below(&profile, threshold);
        let radius = self.radii[k];
        let r_proc = if radius < big_r / 2.0 {
            big_r - radius
        } else {
            big_r / 2.0
        };
        let patch_bound = squared_bound(r_proc);
        let members = s
            .neighbors
            .iter()
            .filter(|nb| nb.d2 <= patch_bound)
            .map(|nb| nb.index)
            .collect();
        Patch {
            step: k,
            entropy: profile[k],
            members,
        }
    }
}

/// The valid points as a lattice reads them: positions / σs, and colors /
/// σc for the 6-D lattice (SPEC §3.1), straight from the cloud.
struct LatticePoints<'a> {
    positions: &'a [[f32; 3]],
    colors: &'a [[u8; 3]],
    valid: &'a [usize],
    inv_s: f32,
    inv_c: f32,
}

impl crate::lattice::Points<3> for LatticePoints<'_> {
    fn len(&self) -> usize {
        self.valid.len()
    }
    fn feature(&self, i: usize) -> [f32; 3] {
        self.positions[self.valid[i]].map(|x| x * self.inv_s)
    }
    fn value(&self, i: usize) -> [f32; 3] {
        self.colors[self.valid[i]].map(f32::from)
    }
}

impl crate::lattice::Points<6> for LatticePoints<'_> {
    fn len(&self) -> usize {
        self.valid.len()
    }
    fn feature(&self, i: usize) -> [f32; 6] {
        let (p, c) = (self.positions[self.valid[i]], self.colors[self.valid[i]]);
        [
            p[0] * self.inv_s,
            p[1] * self.inv_s,
            p[2] * self.inv_s,
            c[0] as f32 * self.inv_c,
            c[1] as f32 * self.inv_c,
            c[2] as f32 * self.inv_c,
        ]
    }
    fn value(&self, i: usize) -> [f32; 3] {
        self.colors[self.valid[i]].map(f32::from)
    }
}

/// Open seeds of the batch walk worked out together (the window's least and
/// largest width), and per worker block.
const WALK_WINDOW: Range<usize> = 64..8192;
const WALK_BLOCK: usize = 32;

/// What one seed of the batch walk would assign.
struct Patch {
    step: usize,
    entropy: f64,
    members: Vec<u32>,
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

/// The results of several thresholds at once — each equal to a separate run
/// with that threshold — for parameter sweeps: every point is queried once at
/// R, its entropy profile computed once, and the filter evaluated once per
/// distinct radius the thresholds ask of it. `stats.filter_ms` is the shared
/// time of the whole sweep.
pub fn sweep_thresholds(
    positions: &[[f32; 3]],
    colors: &[[u8; 3]],
    options: &SmoothOptions,
    thresholds: &[f64],
) -> Result<Vec<SmoothOutput>> {
    for &t in thresholds {
        options.clone().with_threshold(t).validate()?;
    }
    let started = web_time::Instant::now();
    // Batch walks once per threshold below.
    let smoother = Smoother::prepare(positions, colors, options.clone(), IndexKind::default())?;
    let plans: Vec<BatchPlan> = match options.method {
        Method::Batch => thresholds.iter().map(|&t| smoother.walk_batch(t)).collect(),
        _ => Vec::new(),
    };
    let n = colors.len();
    let per_threshold: Vec<Vec<PointOutcome>> = match options.filter {
        Filter::Lattice => smoother.lattice_outcomes(0..n, thresholds, &plans),
        _ => {
            let per_point: Vec<Vec<PointOutcome>> =
                map_blocks(0..n, Scratch::default, |s, block| {
                    block
                        .map(|i| smoother.sweep_point(i, thresholds, &plans, s))
                        .collect()
                });
            (0..thresholds.len())
                .map(|t| per_point.iter().map(|p| p[t]).collect())
                .collect()
        }
    };
    let filter_ms = started.elapsed().as_secs_f64() * 1e3;
    let valid = positions.iter().filter(|p| is_valid_position(p)).count();
    Ok((0..thresholds.len())
        .map(|t| {
            let stats = SmoothStats {
                points: n,
                valid,
                seeds: plans.get(t).map(|p| p.seeds),
                index_ms: smoother.index_ms,
                estimated_pairs: smoother.estimated_pairs,
                filter_ms,
                ..SmoothStats::default()
            };
            assemble(per_threshold[t].iter(), stats)
        })
        .collect())
}

/// The outcomes of a range as the output, counting the smoothed points and
/// the neighbours visited into `stats`.
fn assemble<'a>(
    outcomes: impl ExactSizeIterator<Item = &'a PointOutcome>,
    mut stats: SmoothStats,
) -> SmoothOutput {
    let n = outcomes.len();
    let mut out = SmoothOutput {
        colors: Vec::with_capacity(n),
        smoothed: Vec::with_capacity(n),
        radius: Vec::with_capacity(n),
        entropy: Vec::with_capacity(n),
        stats: SmoothStats::default(),
    };
    for o in outcomes {
        stats.smoothed += o.smoothed as usize;
        stats.neighbors_visited += o.neighbors as u64;
        out.colors.push(o.color);
        out.smoothed.push(o.smoothed);
        out.radius.push(o.radius);
        out.entropy.push(o.entropy);
    }
    out.stats = stats;
    out
}
