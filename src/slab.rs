//! Spatial slabs: one lattice (SPEC §3.1) split over threads or workers
//! without changing a bit of its output.
//!
//! The lattice is global, but a point's output depends only on the points
//! within a fixed distance of it along each position axis
//! (`LatticeScale::reach`: 3.46 σs along x, 4.00 along y, 4.24 along z in
//! the paper's lattice, ÷ α in a coarser one — 4.33, 5.00 and 5.30 σs in
//! ours — for either range). So a cloud cut into slabs along its widest
//! axis, each slab holding its own points and a halo of every point within
//! that reach, gives each own point exactly the global lattice's value: the
//! halo's points splat the same vertices in the same order, and every
//! vertex a blur pass reads exists in the slab as it does globally. Each
//! slab's lattice is then built on its own (a thread each natively, a
//! worker each in the page), where one global lattice has serial phases and
//! a worker would hold the whole cloud. Where the halo is thin, a large
//! cloud is cut into more slabs than threads, even on one: a smaller
//! lattice is faster per point and its memory is bounded.

use std::ops::Range;

use crate::cloud::is_valid_position;
use crate::halo::halo_along;
use crate::options::{Filter, Method, SmoothOptions};

/// One slab: the points it needs, ascending (its own and its halo's), and
/// where among them its own points are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Slab {
    /// Point indices, ascending.
    pub members: Vec<u32>,
    /// `[start, end)` runs of `members` that the slab owns (its output).
    pub owned: Vec<Range<usize>>,
}

impl Slab {
    /// For each member, whether the slab owns it.
    pub fn owned_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.members.len()];
        for run in &self.owned {
            mask[run.clone()].fill(true);
        }
        mask
    }

    /// The members as runs of consecutive point indices, `(j, i, len)` for
    /// `members[j + k] = i + k`, k < len: a slab across a scan's lines is a
    /// few hundred such runs, which a caller copies whole.
    pub fn member_runs(&self) -> Vec<(usize, u32, usize)> {
        let mut runs: Vec<(usize, u32, usize)> = Vec::new();
        for (j, &i) in self.members.iter().enumerate() {
            match runs.last_mut() {
                Some((start, first, len)) if j == *start + *len && i == *first + *len as u32 => {
                    *len += 1
                }
                _ => runs.push((j, i, 1)),
            }
        }
        runs
    }

    /// The point indices the slab owns, ascending.
    pub fn owned_points(&self) -> impl Iterator<Item = u32> + '_ {
        self.owned
            .iter()
            .flat_map(|run| self.members[run.clone()].iter().copied())
    }
}

/// The halo a slab needs along each position axis so that `options`
/// smooth its own points exactly as over the whole cloud: the tiles' rule,
/// [`halo_along`] (for the lattice, its reach for σs, at least R). `None`
/// unless the run is the lattice over every point (the original method):
/// the other runs ask neighbours, whose work budget (SPEC §9) is the whole
/// cloud's, so a caller splitting them would also have to split the budget.
pub fn lattice_halo(options: &SmoothOptions) -> Option<[f64; 3]> {
    if options.filter != Filter::Lattice || options.method != Method::Original {
        return None;
    }
    Some(halo_along(options))
}

/// The slabs a lattice run over `count` threads or workers uses: the cloud
/// cut along its widest axis into `count` slabs with `halo` (from
/// [`lattice_halo`]), or one slab when some slab's halo would take in most
/// of the cloud (then one lattice, its phases in parallel, beats slabs that
/// each rebuild most of it). The native run and the page's workers both
/// split this way.
pub fn slabs_for_workers(positions: &[[f32; 3]], count: usize, halo: [f64; 3]) -> Vec<Slab> {
    slabs_among(positions, count, count, halo)
}

/// Points a slab of the original method's lattice holds at most, on any
/// number of threads, when its halo is thin: a lattice over fewer points
/// keeps more of its vertices in cache and its memory bounded
/// (docs/performance.md gives the measurement that chose it).
pub(crate) const SLAB_POINTS: usize = 1 << 17;

/// The share of the cloud a cut's halo may hold for the extra slabs to pay:
/// a thicker halo is smoothed twice for less than the cache saves.
const THIN_HALO: f64 = 1.0 / 16.0;

/// The slabs one lattice over `threads` threads uses: as many slabs for
/// each thread as keep them within `slab_points` points (such as
/// [`SLAB_POINTS`]), when every cut's halo holds at most [`THIN_HALO`] of
/// the cloud; otherwise [`slabs_for_workers`] over the threads.
pub(crate) fn slabs_for_lattice(
    positions: &[[f32; 3]],
    threads: usize,
    halo: [f64; 3],
    slab_points: usize,
) -> Vec<Slab> {
    let threads = threads.max(1);
    let more = threads * positions.len().div_ceil(threads * slab_points.max(1));
    slabs_among(positions, threads, more, halo)
}

/// `more` slabs where each cut's halo is thin, else `workers` slabs where
/// no slab's halo takes in most of the cloud, else one: judged on the
/// sample that places the cuts, before any slab is made. The slabs hold
/// about equal numbers of valid points along the axis on which they spread
/// widest; invalid points belong to the first (they are never smoothed).
/// Fewer come back when there are fewer distinct coordinates than slabs.
fn slabs_among(positions: &[[f32; 3]], workers: usize, more: usize, halo: [f64; 3]) -> Vec<Slab> {
    if workers.max(more) < 2 {
        return vec![whole(positions)];
    }
    let sample = cut_sample(positions);
    let Some(axis) = widest_axis(&sample) else {
        // No valid point sampled (none, or only between the sampled ones): too few to cut.
        return vec![whole(positions)];
    };
    let (mut along, halo): (Vec<f32>, _) = (sample.iter().map(|p| p[axis]).collect(), halo[axis]);
    if more > workers {
        let cuts = cuts(&mut along, more);
        let thin = |&c: &f64| share_within(&along, c - halo, c + halo) <= THIN_HALO;
        if !cuts.is_empty() && cuts.iter().all(thin) {
            return slabs_at(positions, axis, &cuts, halo);
        }
    }
    let cuts = cuts(&mut along, workers);
    let most = |j: usize| {
        let (low, high) = owned_span(&cuts, j);
        share_within(&along, low - halo, high + halo) > 0.9
    };
    if cuts.is_empty() || (0..=cuts.len()).any(most) {
        return vec![whole(positions)];
    }
    slabs_at(positions, axis, &cuts, halo)
}

/// The share of the sampled coordinates `along` within [low, high).
fn share_within(along: &[f32], low: f64, high: f64) -> f64 {
    let within = along
        .iter()
        .filter(|&&x| (low..high).contains(&f64::from(x)));
    within.count() as f64 / along.len() as f64
}

/// The slab that owns `users` (ascending, valid) and holds every valid
/// point within `halo` of one of them along each axis, and a few more:
/// those in the grid cells next to a user's, the cells at least the halo
/// wide and at most [`AROUND_CELLS`] a side. So the lattice over it gives
/// each user the whole cloud's value. None when that takes in most of the
/// cloud (then slabs over all of it serve better). An entropy method gives
/// each radius step only some of the points, and each step's lattice is
/// then over those and their reach.
pub(crate) fn around(positions: &[[f32; 3]], users: &[u32], halo: [f64; 3]) -> Option<Slab> {
    let most = |count: usize| count * 10 > positions.len() * 9;
    if most(users.len()) || !halo.iter().all(|&h| h.is_finite() && h > 0.0) {
        return None;
    }
    let [low, high] = valid_bounds(positions)?;
    let side = AROUND_CELLS;
    let width: [f64; 3] = std::array::from_fn(|a| halo[a].max((high[a] - low[a]) / side as f64));
    // A point within the halo of a user is in its cell or the next one
    // along each axis (the top's cell folded into the last).
    let cell = |p: &[f32; 3]| -> [usize; 3] {
        std::array::from_fn(|a| (((f64::from(p[a]) - low[a]) / width[a]) as usize).min(side - 1))
    };
    let at = |c: [usize; 3]| (c[0] * side + c[1]) * side + c[2];
    let mut occupied = vec![false; side * side * side];
    for &i in users {
        occupied[at(cell(&positions[i as usize]))] = true;
    }
    let mut near = vec![false; side * side * side];
    for c in (0..occupied.len()).filter(|&c| occupied[c]) {
        let c = [c / (side * side), c / side % side, c % side];
        let span = |a: usize| c[a].saturating_sub(1)..=(c[a] + 1).min(side - 1);
        for x in span(0) {
            for y in span(1) {
                for z in span(2) {
                    near[at([x, y, z])] = true;
                }
            }
        }
    }
    let members: Vec<u32> = crate::parallel::map_blocks(
        0..positions.len(),
        || (),
        |_, block| {
            block
                .filter(|&i| is_valid_position(&positions[i]) && near[at(cell(&positions[i]))])
                .map(|i| i as u32)
                .collect()
        },
    );
    if most(members.len()) {
        return None;
    }
    let mut next = users.iter().peekable();
    let owned = runs((members.iter()).map(|member| next.next_if_eq(&member).is_some()));
    Some(Slab { members, owned })
}

/// [`around`]'s slab cut as [`slabs_for_lattice`] cuts a cloud: each part
/// owns the users within its span and holds the points of `around` within
/// the halo of it.
pub(crate) fn within(
    positions: &[[f32; 3]],
    around: Slab,
    threads: usize,
    halo: [f64; 3],
    slab_points: usize,
) -> Vec<Slab> {
    let held: Vec<[f32; 3]> = around
        .members
        .iter()
        .map(|&i| positions[i as usize])
        .collect();
    let users = around.owned_mask();
    let parts = slabs_for_lattice(&held, threads, halo, slab_points);
    parts
        .into_iter()
        .map(|part| {
            let span = part.owned_mask();
            let ours = |(at, &m): (usize, &u32)| span[at] && users[m as usize];
            let owned = runs(part.members.iter().enumerate().map(ours));
            let members = part
                .members
                .iter()
                .map(|&m| around.members[m as usize])
                .collect();
            Slab { members, owned }
        })
        .collect()
}

/// The runs of consecutive positions where `flags` is true.
fn runs(flags: impl Iterator<Item = bool>) -> Vec<Range<usize>> {
    let mut runs = Vec::new();
    for (at, _) in flags.enumerate().filter(|&(_, flag)| flag) {
        extend_runs(&mut runs, at);
    }
    runs
}

/// Position `at` (past every run so far) added to `runs`: the last run
/// grown when `at` follows it, else a new run.
fn extend_runs(runs: &mut Vec<Range<usize>>, at: usize) {
    match runs.last_mut() {
        Some(run) if run.end == at => run.end = at + 1,
        _ => runs.push(at..at + 1),
    }
}

/// Grid cells a side in [`around`] at most: 128³ flags, 2 MiB.
const AROUND_CELLS: usize = 128;

/// The lowest and highest coordinates of the valid points along each axis,
/// kept in f32 (the coordinates' own type, so the same extremes) with a
/// compare and a select, which wasm does without the NaN rules of an f64
/// `min`/`max`.
fn valid_bounds(positions: &[[f32; 3]]) -> Option<[[f64; 3]; 2]> {
    let per_block = crate::parallel::map_blocks(
        0..positions.len(),
        || (),
        |_, block| {
            let (mut low, mut high) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
            for p in positions[block].iter().filter(|p| is_valid_position(p)) {
                for a in 0..3 {
                    low[a] = if p[a] < low[a] { p[a] } else { low[a] };
                    high[a] = if p[a] > high[a] { p[a] } else { high[a] };
                }
            }
            // A block without a valid point leaves low above high.
            if low[0] <= high[0] {
                vec![[low, high]]
            } else {
                Vec::new()
            }
        },
    );
    let [low, high] = per_block.into_iter().reduce(|[l, h], [bl, bh]| {
        [
            std::array::from_fn(|a| if bl[a] < l[a] { bl[a] } else { l[a] }),
            std::array::from_fn(|a| if bh[a] > h[a] { bh[a] } else { h[a] }),
        ]
    })?;
    Some([low.map(f64::from), high.map(f64::from)])
}

/// The whole cloud as one slab.
pub(crate) fn whole(positions: &[[f32; 3]]) -> Slab {
    let members: Vec<u32> = (0..positions.len() as u32).collect();
    let owned = std::iter::once(0..members.len()).collect();
    Slab { members, owned }
}

/// The slabs between `cuts` (ascending) along `axis`, each with the points
/// within `halo` of it along that axis.
fn slabs_at(positions: &[[f32; 3]], axis: usize, cuts: &[f64], halo: f64) -> Vec<Slab> {
    // Slab j owns [cuts[j − 1], cuts[j]) along the axis (open at the ends)
    // and needs [cuts[j − 1] − halo, cuts[j] + halo).
    let slabs = cuts.len() + 1;
    // Each slab's members in one pass over the cloud, the slabs side by side.
    crate::parallel::map_blocks_of(
        1,
        0..slabs,
        || (),
        |_, one| {
            let (j, (low, high)) = (one.start, owned_span(cuts, one.start));
            let (need_low, need_high) = (low - halo, high + halo);
            let mut slab = Slab {
                members: Vec::new(),
                owned: Vec::new(),
            };
            for (i, p) in positions.iter().enumerate() {
                let (needed, own) = if is_valid_position(p) {
                    let x = f64::from(p[axis]);
                    (x >= need_low && x < need_high, x >= low && x < high)
                } else {
                    (j == 0, j == 0)
                };
                if !needed {
                    continue;
                }
                let at = slab.members.len();
                slab.members.push(i as u32);
                if own {
                    extend_runs(&mut slab.owned, at);
                }
            }
            vec![slab]
        },
    )
}

/// Where slab j's own points lie along the cut axis: [cuts[j − 1],
/// cuts[j]), open at the ends.
fn owned_span(cuts: &[f64], j: usize) -> (f64, f64) {
    let low = match j {
        0 => f64::NEG_INFINITY,
        _ => cuts[j - 1],
    };
    (low, cuts.get(j).copied().unwrap_or(f64::INFINITY))
}

/// The axis (0, 1, 2) along which the `sample` (valid points) spreads
/// widest (None when it is empty).
fn widest_axis(sample: &[[f32; 3]]) -> Option<usize> {
    let [low, high] = valid_bounds(sample)?;
    let spread = |axis: usize| high[axis] - low[axis];
    (0..3).max_by(|&a, &b| spread(a).total_cmp(&spread(b)))
}

/// Points that choose the axis and place the cuts: evenly strided through a
/// larger cloud, they put its quantiles within a fraction of a percent (the
/// output is the same wherever the cuts fall; only the balance moves).
const CUT_SAMPLE: usize = 1 << 16;

/// The valid points among every k-th point, for about [`CUT_SAMPLE`] of them.
fn cut_sample(positions: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let stride = (positions.len() / CUT_SAMPLE).max(1);
    (positions.iter().step_by(stride))
        .filter(|p| is_valid_position(p))
        .copied()
        .collect()
}

/// Up to `count − 1` distinct cut coordinates at the quantiles of `along`
/// (reordered), ascending (each a selection, not a sort).
fn cuts(along: &mut [f32], count: usize) -> Vec<f64> {
    let least = along.iter().copied().fold(f32::INFINITY, f32::min);
    let valid = along.len();
    let mut cuts: Vec<f64> = (1..count)
        .map(|j| {
            f64::from(
                *along
                    .select_nth_unstable_by(j * valid / count, f32::total_cmp)
                    .1,
            )
        })
        .filter(|&c| c > f64::from(least))
        .collect();
    cuts.dedup();
    cuts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::ColorRange;

    fn line(n: usize) -> Vec<[f32; 3]> {
        (0..n)
            .map(|i| [i as f32, 0.5, (i % 3) as f32 * 0.1])
            .collect()
    }

    #[test]
    fn a_step_s_users_are_owned_with_every_point_in_their_reach() {
        // A 300 × 300 sheet, 1 cm apart with a ripple in z, an invalid
        // point among it; users in two patches, and along the top row.
        let mut rng = crate::rng::SplitMix64::new(9);
        let mut positions: Vec<[f32; 3]> = (0..90_000)
            .map(|i| {
                let (x, y) = ((i % 300) as f32 * 0.01, (i / 300) as f32 * 0.01);
                [x, y, 0.05 * (rng.next_f64() as f32)]
            })
            .collect();
        positions[40_000] = [f32::NAN; 3];
        let users: Vec<u32> = (0..90_000u32)
            .filter(|&i| {
                let (x, y) = (i % 300, i / 300);
                (x < 20 && y < 30) || (x + 40 > 300 && (200..230).contains(&y)) || y == 299
            })
            .collect();
        let halo = [0.031, 0.052, 0.04];
        let around = around(&positions, &users, halo).unwrap();
        assert_eq!(around.owned_points().collect::<Vec<_>>(), users);
        assert!(around.members.is_sorted() && around.members.len() < 40_000);
        let within =
            |p: &[f32; 3], q: &[f32; 3]| (0..3).all(|a| f64::from((p[a] - q[a]).abs()) <= halo[a]);
        let held: std::collections::HashSet<u32> = around.members.iter().copied().collect();
        for (j, p) in positions.iter().enumerate() {
            let near = users.iter().any(|&u| within(p, &positions[u as usize]));
            if near && is_valid_position(p) {
                assert!(held.contains(&(j as u32)), "point {j} is within reach");
            }
        }
        assert!(!held.contains(&40_000), "the invalid point is left out");
        // Cut further on two threads: every user owned once, each part
        // holding the points of the slab within its halo.
        let parts = super::within(&positions, around.clone(), 2, halo, SLAB_POINTS);
        let mut owned: Vec<u32> = parts.iter().flat_map(Slab::owned_points).collect();
        owned.sort_unstable();
        assert_eq!(owned, users);
        for part in &parts {
            let held: std::collections::HashSet<u32> = part.members.iter().copied().collect();
            for u in part.owned_points() {
                for &m in &around.members {
                    if within(&positions[m as usize], &positions[u as usize]) {
                        assert!(held.contains(&m), "{m} is within reach of {u}");
                    }
                }
            }
        }
        // Users that are most of the cloud: no slab around them.
        let most: Vec<u32> = (0..85_000).collect();
        assert_eq!(super::around(&positions, &most, halo), None);
    }

    #[test]
    fn every_point_is_owned_by_exactly_one_slab() {
        let mut positions = line(100);
        positions[7] = [f32::NAN; 3];
        for count in 1..5 {
            let slabs = slabs_for_workers(&positions, count, [2.5; 3]);
            assert_eq!(slabs.len(), count);
            let mut owned: Vec<u32> = slabs.iter().flat_map(Slab::owned_points).collect();
            owned.sort_unstable();
            assert_eq!(owned, (0..100).collect::<Vec<_>>(), "{count} slabs");
            assert!(
                slabs[0].owned_points().any(|i| i == 7),
                "invalid points go to the first slab"
            );
        }
    }

    #[test]
    fn each_slab_holds_exactly_the_points_within_its_halo() {
        // Scattered points over more than one block of the pass, invalid
        // ones among them, and cuts both farther apart than the halo and
        // closer (a point then needed by three slabs).
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut positions: Vec<[f32; 3]> = (0..150_000)
            .map(|_| [(rng.next_f64() * 10.0) as f32, rng.next_f64() as f32, 0.0])
            .collect();
        for i in (0..positions.len()).step_by(997) {
            positions[i] = [f32::NAN; 3];
        }
        let (cuts, halo) = ([2.0, 5.0, 5.5, 5.7, 9.0], 0.4);
        let slabs = slabs_at(&positions, 0, &cuts, halo);
        assert_eq!(slabs.len(), cuts.len() + 1);
        for (j, slab) in slabs.iter().enumerate() {
            let (low, high) = owned_span(&cuts, j);
            let (mut members, mut owned) = (Vec::new(), Vec::new());
            for (i, p) in positions.iter().enumerate() {
                let x = f64::from(p[0]);
                let (needed, own) = match is_valid_position(p) {
                    true => (x >= low - halo && x < high + halo, x >= low && x < high),
                    false => (j == 0, j == 0),
                };
                if needed {
                    members.push(i as u32);
                    owned.push(own);
                }
            }
            assert_eq!(slab.members, members, "slab {j}'s members");
            assert_eq!(slab.owned_mask(), owned, "slab {j}'s own points");
            assert_eq!(slab.owned, runs(owned.into_iter()), "slab {j}'s runs");
        }
    }

    #[test]
    fn slabs_split_the_widest_axis_evenly_and_hold_their_halo() {
        // x runs 0..99; two slabs own x < 50 and x ≥ 50, each with 2.5 m more.
        let slabs = slabs_for_workers(&line(100), 2, [2.5, 0.0, 0.0]);
        assert_eq!(slabs[0].owned, vec![0..50]);
        assert_eq!(slabs[0].members, (0..53).collect::<Vec<_>>());
        assert_eq!(slabs[1].members, (48..100).collect::<Vec<_>>());
        assert_eq!(slabs[1].owned, vec![2..52]);
    }

    #[test]
    fn a_slab_s_members_come_as_runs_of_consecutive_points() {
        let slab = Slab {
            members: vec![3, 4, 5, 9, 10, 12],
            owned: vec![1..2, 2..4],
        };
        assert_eq!(slab.member_runs(), vec![(0, 3, 3), (3, 9, 2), (5, 12, 1)]);
        assert_eq!(whole(&line(4)).member_runs(), vec![(0, 0, 4)]);
        assert_eq!(whole(&[]).member_runs(), vec![]);
    }

    #[test]
    fn a_lattice_takes_more_slabs_than_threads_only_where_their_halo_is_thin() {
        // 2^19 points along 0..2^19 m: 4 slabs of 2^17, whatever the halo
        // of a thin one; with a halo of 1/16 of the line a cut, the threads'.
        let positions = line(1 << 19);
        let owned = |slabs: &[Slab]| {
            slabs
                .iter()
                .map(|s| s.owned_points().count())
                .collect::<Vec<_>>()
        };
        let thin = slabs_for_lattice(&positions, 1, [1000.0; 3], SLAB_POINTS);
        assert_eq!(owned(&thin), vec![1 << 17; 4]);
        assert_eq!(
            owned(&slabs_for_lattice(&positions, 2, [1000.0; 3], SLAB_POINTS)),
            vec![1 << 17; 4]
        );
        assert_eq!(
            slabs_for_lattice(&positions, 1, [20_000.0; 3], SLAB_POINTS).len(),
            1
        );
        assert_eq!(
            owned(&slabs_for_lattice(
                &positions,
                2,
                [20_000.0; 3],
                SLAB_POINTS
            )),
            vec![1 << 18; 2]
        );
    }

    #[test]
    fn a_cloud_with_too_few_distinct_coordinates_gives_fewer_slabs() {
        // Valid points only between the sampled ones: one slab.
        let mut sparse = vec![[f32::NAN; 3]; 1 << 18];
        sparse[1] = [1.0, 2.0, 3.0];
        sparse[3] = [2.0, 2.0, 3.0];
        assert_eq!(slabs_for_workers(&sparse, 2, [0.1; 3]).len(), 1);
        let positions = vec![[1.0f32, 2.0, 3.0]; 10];
        assert_eq!(slabs_for_workers(&positions, 4, [0.1; 3]).len(), 1);
        assert_eq!(slabs_for_workers(&[], 4, [0.1; 3]).len(), 1);
    }

    #[test]
    fn the_halo_is_the_lattice_reach_of_sigma_s_and_at_least_r() {
        let options = |method, sigma_s, range| SmoothOptions {
            filter: Filter::Lattice,
            method,
            radius: 0.3,
            sigma_s,
            range,
            ..SmoothOptions::default()
        };
        let halo = |o: SmoothOptions| lattice_halo(&o);
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-4);
        // 3.4641, 4.0 and 4.2426 σs (+1 %) in the paper's lattice, for
        // either range; ÷ α = 0.8 in the coarser one.
        let reach = [3.49874, 4.04, 4.28507].map(|x| x / 0.8);
        let rgb = halo(options(Method::Original, None, ColorRange::Rgb)).unwrap();
        assert!(close(rgb, reach.map(|x| x * 0.1)), "{rgb:?}");
        let none = halo(options(Method::Original, Some(0.2), ColorRange::None)).unwrap();
        assert!(close(none, reach.map(|x| x * 0.2)), "{none:?}");
        // A σs far below R/3: R reaches further than the lattice.
        let narrow = halo(options(Method::Original, Some(0.01), ColorRange::Rgb)).unwrap();
        assert_eq!(narrow, [0.3; 3]);
        assert_eq!(
            halo(options(Method::Variation, None, ColorRange::Rgb)),
            None
        );
        assert_eq!(halo(options(Method::Batch, None, ColorRange::Rgb)), None);
        let bilateral = SmoothOptions::default();
        assert_eq!(lattice_halo(&bilateral), None);
    }
}
