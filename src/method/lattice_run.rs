//! The lattice filter as a method runs it (SPEC §3.1): one lattice per
//! radius step over every valid point, cut into slabs with the lattice's
//! halo when threads can share it.

use super::*;

impl Smoother {
    /// SPEC §3.1 under each threshold (`plans[t]`: the batch walk of
    /// `thresholds[t]`), per threshold the outcomes of `range`: every
    /// point's decisions as for the other filters, then one lattice per
    /// distinct step decided, built over all the cloud's valid points (so a
    /// range is exactly a slice of the whole run), each point sliced from
    /// its step's lattice.
    pub(super) fn lattice_outcomes(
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
    pub(super) fn lattice_at(&self, k: usize) -> Vec<[u8; 3]> {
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
}

/// The valid points as a lattice reads them: positions / σs, and colors /
/// σc for the 6-D lattice (SPEC §3.1), straight from the cloud.
pub(super) struct LatticePoints<'a> {
    pub(super) positions: &'a [[f32; 3]],
    pub(super) colors: &'a [[u8; 3]],
    pub(super) valid: &'a [usize],
    pub(super) inv_s: f32,
    pub(super) inv_c: f32,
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
