//! The lattice filter as a method runs it (SPEC §3.1): one lattice per
//! radius step over every valid point, cut into slabs with the lattice's
//! halo when threads can share it.

use super::*;
use crate::lattice::{BufferPool, LatticeScale};

impl Smoother {
    /// SPEC §3.1 under each threshold (`plans[t]`: the batch walk of
    /// `thresholds[t]`): every point's decisions in `range` as for the other
    /// filters, then one lattice per distinct step decided, built over all
    /// the cloud's valid points (so a range is exactly a slice of the whole
    /// run). Gives point i's outcome under threshold t, sliced from its
    /// step's lattice, for i in `range`.
    pub(super) fn lattice_outcomes<'s>(
        &'s self,
        range: Range<usize>,
        thresholds: &'s [f64],
        plans: &'s [BatchPlan],
    ) -> impl Fn(usize, usize) -> PointOutcome + Sync + Send + 's {
        // Each valid point's decision under each threshold, with the members
        // its query examined. Those that asked neighbours are held, 16 bytes
        // each, written in place (point i's under threshold t at
        // (i − start)·T + t); the others cost less to make again than to
        // hold.
        let per_point = thresholds.len();
        let valid = |i: usize| is_valid_position(&self.index.positions()[i]);
        let decision = |i: usize, t: usize, (evidence, queried): &(Evidence, u32)| {
            (
                self.decide(i, evidence, thresholds[t], plans.get(t)),
                *queried,
            )
        };
        let asks = asks_neighbours(self.options.method);
        let mut held: Vec<Option<HeldDecision>> = Vec::new();
        if asks {
            held.resize(range.len() * per_point, None);
            let blocks: Vec<_> = held.chunks_mut(BLOCK * per_point).enumerate().collect();
            map_parts(blocks, Scratch::default, |s, (b, block)| {
                let first = range.start + b * BLOCK;
                for (at, decided) in block.chunks_mut(per_point).enumerate() {
                    let i = first + at;
                    if valid(i) {
                        let evidence = self.evidence(i, s);
                        for (t, d) in decided.iter_mut().enumerate() {
                            *d = Some(HeldDecision::of(decision(i, t, &evidence)));
                        }
                    }
                }
            });
        }
        let start = range.start;
        let decided = move |i: usize, t: usize| match asks {
            true => held[(i - start) * per_point + t].map(HeldDecision::get),
            false => valid(i).then(|| decision(i, t, &(Evidence::None, 0))),
        };
        // The lattices first, before the outcomes take their room: for each
        // step, the points that take it.
        let mut users: Vec<Vec<u32>> = vec![Vec::new(); STEPS];
        for i in range.clone() {
            for (d, _) in (0..per_point).filter_map(|t| decided(i, t)) {
                if let Some(k) = d.step
                    && users[k].last() != Some(&(i as u32))
                {
                    users[k].push(i as u32);
                }
            }
        }
        // A run over the whole cloud builds each step's lattice over the
        // points that take it and their reach. A run over part of it, which
        // a worker makes in many ranges, builds each step's lattice over
        // the whole cloud once and keeps it for the others.
        let whole_run = range == (0..self.len());
        let buffers = BufferPool::default();
        let own: Vec<Option<StepColors>> = (users.into_iter().enumerate())
            .map(|(k, users)| match (whole_run, users.is_empty()) {
                (_, true) => None,
                (true, false) => {
                    let sliced = self.lattice_at(k, Some(&users), &buffers);
                    Some(StepColors::of(users, sliced))
                }
                (false, false) => {
                    self.lattices[k].get_or_init(|| self.lattice_at(k, None, &buffers));
                    None
                }
            })
            .collect();
        let colors = self.index.colors();
        move |i: usize, t: usize| match decided(i, t) {
            Some((decision, queried)) => {
                let sliced = |k: usize| match &own[k] {
                    Some(own) => own.at(i),
                    None => self.lattices[k].get().map(|sliced| sliced[i]),
                };
                let color = decision.step.and_then(sliced).unwrap_or(colors[i]);
                self.outcome(colors[i], decision, queried, color, 0)
            }
            None => PointOutcome::untouched(colors[i]),
        }
    }

    /// The lattice of step k's radius (σs = r/3 unless given, SPEC §3.1):
    /// the new color of each of `users` (ascending; None: every valid
    /// point), the others' as they are.
    ///
    /// The lattice is over the users and every point within its reach of
    /// them (`crate::slab::around`), or the whole cloud where that is most
    /// of it, cut into slabs, each with the halo the lattice reaches
    /// (`crate::slab`): one for each thread, and more where the halo is
    /// thin and the cloud large. Their lattices are built side by side: the
    /// same bits as one lattice, with none of its serial phases. Their
    /// arrays come from `buffers`.
    pub(super) fn lattice_at(
        &self,
        k: usize,
        users: Option<&[u32]>,
        buffers: &BufferPool,
    ) -> Vec<[u8; 3]> {
        let sigma_s = self.options.sigma_s_at(self.radius_of(k));
        let (positions, scale) = (self.index.positions(), LatticeScale::CHOSEN);
        let reach = scale.reach(sigma_s);
        let most = match self.options.method {
            Method::Original => crate::slab::SLAB_POINTS,
            _ => STEP_SLAB_POINTS,
        };
        let slabs = match users.and_then(|users| crate::slab::around(positions, users, reach)) {
            Some(around) => crate::slab::within(positions, around, threads(), reach, most),
            None => crate::slab::slabs_for_lattice(positions, threads(), reach, most),
        };
        lattice_over(
            (positions, self.index.colors()),
            [sigma_s, self.options.sigma_c],
            self.options.range,
            scale,
            (slabs, buffers),
        )
        .colors
    }
}

/// A decision as [`Smoother::lattice_outcomes`] holds it between the
/// lattices: its step in a byte, with the members its query examined.
#[derive(Clone, Copy)]
struct HeldDecision {
    entropy: f64,
    queried: u32,
    step: Option<u8>,
}

// Every step fits the byte, and a held decision its 16 bytes.
const _: () = assert!(STEPS <= 256 && std::mem::size_of::<Option<HeldDecision>>() == 16);

impl HeldDecision {
    fn of((decision, queried): (Decision, u32)) -> Self {
        HeldDecision {
            entropy: decision.entropy,
            queried,
            step: decision.step.map(|k| k as u8),
        }
    }

    fn get(self) -> (Decision, u32) {
        let step = self.step.map(usize::from);
        (
            Decision {
                step,
                entropy: self.entropy,
            },
            self.queried,
        )
    }
}

/// Points a slab of an entropy method's step lattice holds at most
/// where its halo is thin (`crate::slab::slabs_for_lattice`). Its lattices
/// sit on top of the decisions the method holds, and its small radius
/// steps make nearly d + 1 vertices per point, so their arrays are larger
/// for the points than the original method's: smaller slabs bound the
/// peak near the exact filters' in no more time (docs/performance.md).
const STEP_SLAB_POINTS: usize = 1 << 15;

/// A radius step's new colors: for every point, or for its users only
/// (ascending) where they are few.
enum StepColors {
    Every(Vec<[u8; 3]>),
    Users(Vec<u32>, Vec<[u8; 3]>),
}

impl StepColors {
    fn of(users: Vec<u32>, sliced: Vec<[u8; 3]>) -> Self {
        match users.len() * 2 < sliced.len() {
            true => {
                let colors = users.iter().map(|&i| sliced[i as usize]).collect();
                StepColors::Users(users, colors)
            }
            false => StepColors::Every(sliced),
        }
    }

    /// Point i's new color, if the step has it.
    fn at(&self, i: usize) -> Option<[u8; 3]> {
        match self {
            StepColors::Every(colors) => colors.get(i).copied(),
            StepColors::Users(users, colors) => {
                let at = users.binary_search(&(i as u32)).ok()?;
                colors.get(at).copied()
            }
        }
    }
}

/// What one lattice run gives: each point's new color (invalid points keep
/// theirs) and the vertices of its lattices (summed over slabs).
pub struct LatticeColors {
    /// The new colors.
    pub colors: Vec<[u8; 3]>,
    /// The lattices' vertices.
    pub vertices: usize,
}

/// The lattice filter (SPEC §3.1) of `cloud` at σs, σc with the scale and
/// stencil `scale`, as one lattice: for measuring scales against the exact
/// Gaussian (`colorsmooth lattice-accuracy`); smoothing runs use
/// [`LatticeScale::CHOSEN`].
pub fn lattice_with_scale(
    cloud: &PointCloud,
    sigma_s: f64,
    sigma_c: f64,
    range: ColorRange,
    scale: LatticeScale,
) -> LatticeColors {
    let arrays = (&cloud.positions[..], &cloud.colors[..]);
    let whole = vec![crate::slab::whole(&cloud.positions)];
    let buffers = BufferPool::default();
    lattice_over(arrays, [sigma_s, sigma_c], range, scale, (whole, &buffers))
}

/// The lattice over every valid point of (positions, colors) at `sigmas`
/// (σs, σc) with `scale`, cut into `slabs` with the halo its reach needs
/// (`crate::slab`), the slabs' lattices built side by side in `buffers`:
/// the same bits as one lattice.
fn lattice_over(
    (positions, colors): (&[[f32; 3]], &[[u8; 3]]),
    [sigma_s, sigma_c]: [f64; 2],
    range: ColorRange,
    scale: LatticeScale,
    (slabs, buffers): (Vec<crate::slab::Slab>, &BufferPool),
) -> LatticeColors {
    // Each slab's valid members, which the lattice reads, and which of them
    // it owns; the slabs' lists of all their members are gone before the
    // first lattice takes its room.
    let slabs = map_parts(
        slabs,
        || (),
        |_, slab| {
            let valid = |&(&i, _): &(&u32, bool)| is_valid_position(&positions[i as usize]);
            let (valid, own): (Vec<u32>, Vec<bool>) = (slab.members.iter())
                .zip(slab.owned_mask())
                .filter(valid)
                .unzip();
            (valid, own)
        },
    );
    let sliced = map_parts(
        slabs,
        || (),
        |_, (valid, own)| {
            let points = LatticePoints {
                positions,
                colors,
                valid: &valid,
                inv_s: (scale.features / sigma_s) as f32,
                inv_c: (scale.features / sigma_c) as f32,
            };
            // Rounded here, the slabs side by side, not in the merge.
            let mut levels = vec![[0u8; 3]; valid.len()];
            let out = (&mut levels[..], |v: [f32; 3]| {
                v.map(|x| round_to_level(x as f64))
            });
            let vertices = buffers.with(|buffers| match range {
                ColorRange::None => {
                    crate::lattice::filter::<3, 4, _>(&points, scale.side, buffers, out)
                }
                _ => crate::lattice::filter::<6, 7, _>(&points, scale.side, buffers, out),
            });
            (valid, own, levels, vertices)
        },
    );
    let mut out = LatticeColors {
        colors: colors.to_vec(),
        vertices: 0,
    };
    for (valid, own, levels, vertices) in sliced {
        out.vertices += vertices;
        for ((i, own), level) in valid.into_iter().zip(own).zip(levels) {
            if own {
                out.colors[i as usize] = level;
            }
        }
    }
    out
}

/// The valid points as a lattice reads them: positions / σs, and colors /
/// σc for the 6-D lattice (SPEC §3.1), straight from the cloud.
pub(super) struct LatticePoints<'a> {
    pub(super) positions: &'a [[f32; 3]],
    pub(super) colors: &'a [[u8; 3]],
    pub(super) valid: &'a [u32],
    pub(super) inv_s: f32,
    pub(super) inv_c: f32,
}

impl crate::lattice::Points<3> for LatticePoints<'_> {
    fn len(&self) -> usize {
        self.valid.len()
    }
    fn feature(&self, i: usize) -> [f32; 3] {
        self.positions[self.valid[i] as usize].map(|x| x * self.inv_s)
    }
    fn value(&self, i: usize) -> [f32; 3] {
        self.colors[self.valid[i] as usize].map(f32::from)
    }
}

impl crate::lattice::Points<6> for LatticePoints<'_> {
    fn len(&self) -> usize {
        self.valid.len()
    }
    fn feature(&self, i: usize) -> [f32; 6] {
        let at = self.valid[i] as usize;
        let (p, c) = (self.positions[at], self.colors[at]);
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
        self.colors[self.valid[i] as usize].map(f32::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slabs_on_one_thread_give_the_one_lattice_s_bits() {
        // A 800 × 200 sheet 1 mm apart (160,000 points, more than a slab
        // holds) with a halo of 4.3 % of it a cut: two slabs on one thread.
        let mut rng = crate::rng::SplitMix64::new(5);
        let (positions, colors): (Vec<[f32; 3]>, Vec<[u8; 3]>) = (0..160_000)
            .map(|i| {
                let (x, y) = ((i % 800) as f32 * 1e-3, (i / 800) as f32 * 1e-3);
                let p = [x, y, 1.0 + 0.02 * (x * 40.0).sin()];
                (p, std::array::from_fn(|_| (rng.next_u64() % 256) as u8))
            })
            .unzip();
        let (sigmas, scale) = ([0.004, 10.0], LatticeScale::CHOSEN);
        let slabs = crate::slab::slabs_for_lattice(
            &positions,
            1,
            scale.reach(sigmas[0]),
            crate::slab::SLAB_POINTS,
        );
        assert_eq!(slabs.len(), 2);
        let buffers = BufferPool::default();
        let arrays = (&positions[..], &colors[..]);
        let sliced = lattice_over(arrays, sigmas, ColorRange::Rgb, scale, (slabs, &buffers));
        let every: Vec<u32> = (0..positions.len() as u32).collect();
        let points = LatticePoints {
            positions: &positions,
            colors: &colors,
            valid: &every,
            inv_s: (scale.features / sigmas[0]) as f32,
            inv_c: (scale.features / sigmas[1]) as f32,
        };
        let mut levels = vec![[0u8; 3]; positions.len()];
        let out = (&mut levels[..], |v: [f32; 3]| {
            v.map(|x| round_to_level(x as f64))
        });
        let one = buffers
            .with(|buffers| crate::lattice::filter::<6, 7, _>(&points, scale.side, buffers, out));
        assert_eq!(sliced.colors, levels);
        assert!(sliced.vertices > one, "the halo's vertices count twice");
    }
}
