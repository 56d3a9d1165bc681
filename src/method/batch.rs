//! The batch method's walk (SPEC §5.3): seeds in the visiting order, each
//! with a patch of the unvisited points within its radius sharing its step.

use super::*;

/// Per point of the batch walk: the radius step of its patch and its seed's entropy.
pub(super) struct BatchPlan {
    pub(super) step: Vec<u8>,
    pub(super) entropy: Vec<f64>,
    pub(super) seeds: usize,
}

/// The seeds a batch walk visits, in order, and which points may join a
/// patch: the whole cloud in SPEC §5.3's visiting order, or a tile's own
/// points in the global order restricted to them (SPEC §10).
pub(crate) struct BatchWalk {
    pub(crate) order: Vec<u32>,
    /// `None`: every point joins.
    pub(crate) joins: Option<Vec<bool>>,
}

impl BatchWalk {
    /// The whole cloud's walk.
    pub(crate) fn whole(n: usize, seed: u64) -> Self {
        BatchWalk {
            order: visiting_order(n, seed),
            joins: None,
        }
    }

    fn joins(&self, q: usize) -> bool {
        self.joins.as_ref().is_none_or(|own| own[q])
    }
}

impl Smoother {
    /// SPEC §5.3 steps 1–4: which radius each point's patch shares.
    ///
    /// The walk is serial by definition, but its costly part — each seed's
    /// query and entropy profile — is not: on several threads, a window of
    /// the next seeds still open is worked out in parallel, then applied in
    /// visiting order, skipping those an earlier seed of the window has
    /// covered meanwhile (the serial walk would have skipped them too). The
    /// window grows while few are wasted and shrinks when many are. Same plan
    /// as the one-by-one walk, on any number of threads.
    pub(super) fn walk_batch(&self, threshold: f64, walk: &BatchWalk) -> BatchPlan {
        let n = self.len();
        let positions = self.index.positions();
        let mut plan = BatchPlan {
            step: vec![0; n],
            entropy: vec![f64::NAN; n],
            seeds: 0,
        };
        let mut visited = vec![false; n];
        let order = &walk.order;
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
                    if !visited[q] && walk.joins(q) {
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
    pub(super) fn patch(&self, seed: usize, threshold: f64, s: &mut Scratch) -> Patch {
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

/// Open seeds of the batch walk worked out together (the window's least and
/// largest width), and per worker block.
pub(super) const WALK_WINDOW: Range<usize> = 64..8192;
pub(super) const WALK_BLOCK: usize = 32;

/// What one seed of the batch walk would assign.
pub(super) struct Patch {
    pub(super) step: usize,
    pub(super) entropy: f64,
    pub(super) members: Vec<u32>,
}
