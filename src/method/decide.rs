//! The methods' decisions (SPEC §5): what a point's neighbourhood says
//! before any threshold (its entropy, or its entropy profile over the radius
//! steps), and whether and at which radius a threshold smooths it.

use super::*;

/// What the method learns of a point before any threshold applies: its
/// entropy at R (discrimination) or over the 20 radii (variation) from the
/// one query at R, which it leaves in the scratch; nothing for original and
/// batch (whose walk decided already).
pub(super) enum Evidence {
    None,
    Entropy(f64),
    Profile([f64; STEPS]),
}

/// Whether the method's evidence comes from a neighbourhood query
/// (discrimination, variation); original and batch need none.
pub(super) fn asks_neighbours(method: Method) -> bool {
    matches!(method, Method::Discrimination | Method::Variation)
}

/// SPEC §5 for one point under one threshold: the radius step it is
/// smoothed with (`None`: left as it is) and the entropy the method computed.
#[derive(Debug, Clone, Copy)]
pub(super) struct Decision {
    pub(super) step: Option<usize>,
    pub(super) entropy: f64,
}

/// SPEC §5.2's rule: the first step k = 0..=18 whose entropy is below the
/// threshold, else 19.
pub(super) fn first_step_below(profile: &[f64; STEPS], threshold: f64) -> usize {
    profile[..STEPS - 1]
        .iter()
        .position(|&h| is_below(h, threshold))
        .unwrap_or(STEPS - 1)
}

impl Smoother {
    /// What the method learns of valid point i before a threshold applies,
    /// and the members its query examined (|S(i, R)|, then held in
    /// `s.neighbors`, with the shells in `s.shells` for variation; 0 when
    /// it needs no query).
    pub(super) fn evidence(&self, i: usize, s: &mut Scratch) -> (Evidence, u32) {
        match self.options.method {
            method if !asks_neighbours(method) => (Evidence::None, 0),
            method => {
                self.index.within(i, self.options.radius, &mut s.neighbors);
                s.queried_at = None;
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
    pub(super) fn decide(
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

    /// Fills `s.shells` (each neighbour's last step k with it inside
    /// S(i, r_k)) and `s.by_shell` (neighbour positions grouped by shell);
    /// returns where each shell starts.
    pub(super) fn bucket_shells(&self, s: &mut Scratch) -> [u32; STEPS + 1] {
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
    pub(super) fn entropy_profile(&self, s: &mut Scratch) -> [f64; STEPS] {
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
}
