//! SPEC §3.1: the joint position–color Gaussian on the permutohedral lattice
//! (Adams, Baek, Davis 2010), in time linear in the points whatever the
//! radius.
//!
//! Each point's feature vector (position / σs, and color / σc for `range =
//! "rgb"`) is lifted onto the hyperplane of the d+1-dimensional lattice,
//! splatted onto the d+1 vertices of the simplex around it with barycentric
//! weights, blurred with [a, 1 − 2a, a] along each of the d+1 lattice
//! directions, and sliced back with the same weights. The features' scale α
//! and the stencil's a are [`LatticeScale`]: the paper's α = 1 and [1 2 1]/4,
//! or the coarser lattice with a narrower stencil this implementation uses,
//! chosen by measured accuracy (SPEC §3.1, revision 3). Deterministic by construction:
//! vertices are numbered in key order (a sort of every point's vertex keys,
//! each one distinct), splats are summed in point order, and the blur and
//! the slice read only the previous pass — so the thread count never
//! changes a bit, and f32 IEEE arithmetic (no transcendental function) is
//! the same on native and wasm.

use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

use crate::parallel::{BLOCK, fill_runs, fill_runs_zip, map_blocks};

mod blur;
mod buffers;
mod keys;
mod simplex;
mod sort;

use blur::*;
use buffers::*;
pub(crate) use buffers::{BufferPool, Buffers};
use keys::*;
use simplex::reach_along_in_sigmas;
use simplex::*;
use sort::*;

/// The lattice's scale and stencil (SPEC §3.1, revision 3): the features,
/// in sigmas, are multiplied by `features` (α) before they are lifted —
/// below 1 a coarser lattice, with fewer vertices — and each blur pass is
/// [`side`, 1 − 2·`side`, `side`] (a). The blur of the d + 1 passes is a
/// Gaussian of about √(2a)/α times the paper's width, and the linear splat
/// and slice widen it a little more, which a narrower stencil gives back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeScale {
    /// α: the factor on the features.
    pub features: f64,
    /// a: the weight of each neighbour in a blur pass.
    pub side: f32,
}

impl LatticeScale {
    /// Adams, Baek and Davis's lattice: α = 1, [1 2 1] / 4.
    pub const PAPER: LatticeScale = LatticeScale {
        features: 1.0,
        side: 0.25,
    };

    /// This implementation's, chosen by measured accuracy against the exact
    /// joint Gaussian (SPEC §3.1; docs/results.md): α = 0.8 and
    /// [0.175, 0.65, 0.175]: fewer vertices than the paper's lattice and a
    /// smaller mean error on the benchmark frame and two real scans at
    /// r = 0.05 and 0.11.
    pub const CHOSEN: LatticeScale = LatticeScale {
        features: 0.8,
        side: 0.175,
    };

    /// How far apart along x, y and z, in metres, two points can be and
    /// still affect each other's output, for spatial deviation `sigma_s`:
    /// the reach in sigmas grows as 1/α.
    pub fn reach(&self, sigma_s: f64) -> [f64; 3] {
        [0, 1, 2].map(|axis| reach_along_in_sigmas(axis) * sigma_s / self.features)
    }
}

/// The points a lattice filters: each one's features (already divided by
/// their sigmas) and its value (r, g, b), read where they are.
pub(crate) trait Points<const D: usize>: Sync {
    fn len(&self) -> usize;
    fn feature(&self, i: usize) -> [f32; D];
    fn value(&self, i: usize) -> [f32; 3];
}

/// The lattice filter of the points' values over their features (D of
/// them, D1 = D + 1): for each point, the Gaussian-weighted mean of all the
/// values, as f32 r, g, b.
///
/// The vertices are found by sorting, not hashing: every (key, point
/// vertex) pair is sorted by remainder class and key, equal keys make one
/// vertex, and the vertices stay in that order. Adding a lattice direction
/// to every key of a class keeps their order, so each blur pass finds all
/// neighbours in one merge walk over the sorted keys — streaming memory
/// where a hash table's probes miss the cache. Keys are packed into 64 bits
/// by remainder class (`Packing`), with the point's number below them in
/// one integer, and sorted in place;
/// a cloud too wide for that packing sorts the keys themselves, to the same
/// result.
///
/// `side` is the stencil's a ([`LatticeScale::side`]); the features' scale
/// is the points' (they give their features already scaled). Point i's
/// value, made by `emit` from its (r, g, b), goes into `out[i]`, the arrays
/// on the way in `buffers`. Gives the number of vertices.
pub(crate) fn filter<const D: usize, const D1: usize, T: Send>(
    points: &impl Points<D>,
    side: f32,
    buffers: &mut Buffers,
    out: (&mut [T], impl Fn([f32; 3]) -> T + Sync),
) -> usize {
    const { assert!(D1 == D + 1 && D <= 6, "d ≤ 6 features, a lattice of d + 1") };
    let steps: [[i32; D]; D1] = std::array::from_fn(|direction| {
        std::array::from_fn(|k| if k == direction { -(D as i32) } else { 1 })
    });
    let (low, high) = key_bounds::<D, D1>(points);
    match Packing::new(&low, &high) {
        Some(packing) => {
            let steps: [PackedStep; D1] = std::array::from_fn(|j| packing.step(j));
            match packing.key_bits + point_bits(points.len()) <= u64::BITS {
                true => packed::<u64, D, D1, T>(&packing, &steps, points, side, buffers, out),
                false => packed::<u128, D, D1, T>(&packing, &steps, points, side, buffers, out),
            }
        }
        None => {
            let Buffers {
                weights,
                arena,
                vertex_of,
                ..
            } = buffers;
            let mut keys = Vec::new();
            let (weights, vertices) =
                embed_and_sort::<D, D1>(points, (weights, vertex_of), &mut keys);
            blur_and_slice(vertices, &steps, (weights, points), side, arena, out)
        }
    }
}

/// The lattice with packed keys in records of type R, whose memory then
/// holds the grid.
fn packed<R: Record, const D: usize, const D1: usize, T: Send>(
    packing: &Packing<D>,
    steps: &[PackedStep; D1],
    points: &impl Points<D>,
    side: f32,
    buffers: &mut Buffers,
    out: (&mut [T], impl Fn([f32; 3]) -> T + Sync),
) -> usize {
    let (weights, vertices, arena) = packing.embed_and_sort::<R, D1>(points, steps, buffers);
    blur_and_slice(vertices, steps, (weights, points), side, arena, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points held in two arrays.
    struct Arrays<'a, const D: usize>(&'a [[f32; D]], &'a [[f32; 3]]);

    impl<const D: usize> Points<D> for Arrays<'_, D> {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn feature(&self, i: usize) -> [f32; D] {
            self.0[i]
        }
        fn value(&self, i: usize) -> [f32; 3] {
            self.1[i]
        }
    }

    /// The lattice's values, in buffers of their own.
    fn filtered<const D: usize, const D1: usize>(
        points: &impl Points<D>,
        side: f32,
    ) -> Vec<[f32; 3]> {
        let mut out = vec![[0.0; 3]; points.len()];
        filter::<D, D1, _>(points, side, &mut Buffers::default(), (&mut out, |v| v));
        out
    }

    #[test]
    fn rounding_matches_the_standard_library() {
        let mut rng = crate::rng::SplitMix64::new(3);
        let edges = [
            0.5f32,
            -0.5,
            1.5,
            -2.5,
            0.49999997,
            -0.49999997,
            8388607.5,
            2.1e9,
            3e9,
            -3e9,
        ];
        let random = (0..100_000).map(|_| f32::from_bits(rng.next_u64() as u32));
        for x in edges
            .into_iter()
            .chain(random)
            .chain([f32::NAN, f32::INFINITY, f32::NEG_INFINITY])
        {
            assert_eq!(round_half_away(x), x.round() as i32, "{x:e}");
        }
    }

    #[test]
    fn packed_and_unpacked_keys_give_the_same_result() {
        // Keys packed with their point in 64-bit records (the usual case),
        // in 128-bit records (more points, or a wider cloud), or too wide
        // for 64 bits of key and sorted as they are: all three agree bit
        // for bit.
        let mut rng = crate::rng::SplitMix64::new(11);
        let mut uniform = |scale: f64| (rng.next_f64() * scale) as f32;
        let features: Vec<[f32; 6]> = (0..3000)
            .map(|_| std::array::from_fn(|k| uniform(if k < 3 { 40.0 } else { 8.0 })))
            .collect();
        let values: Vec<[f32; 3]> = (0..3000)
            .map(|_| std::array::from_fn(|_| uniform(255.0)))
            .collect();
        let steps: [[i32; 6]; 7] =
            std::array::from_fn(|j| std::array::from_fn(|k| if k == j { -6 } else { 1 }));
        let mut records = Vec::new();
        for scale in [1.0f32, 16.0, 25_000.0] {
            let scaled: Vec<[f32; 6]> = features.iter().map(|f| f.map(|x| x * scale)).collect();
            let points = Arrays(&scaled, &values);
            let mut buffers = Buffers::default();
            let Buffers {
                weights,
                arena,
                vertex_of,
                ..
            } = &mut buffers;
            let mut keys = Vec::new();
            let (weights, vertices) =
                embed_and_sort::<6, 7>(&points, (weights, vertex_of), &mut keys);
            let mut unpacked = vec![[0.0; 3]; points.len()];
            let out = (&mut unpacked[..], |v| v);
            blur_and_slice(vertices, &steps, (weights, &points), 0.25, arena, out);
            let (low, high) = key_bounds::<6, 7>(&points);
            records.push(Packing::new(&low, &high).map(|p| p.key_bits + point_bits(3000) <= 64));
            let packed = filtered::<6, 7>(&points, 0.25);
            let same = |(a, b): (&[f32; 3], &[f32; 3])| a.map(f32::to_bits) == b.map(f32::to_bits);
            assert!(packed.iter().zip(&unpacked).all(same), "scale {scale}");
        }
        assert_eq!(
            records,
            [Some(true), Some(false), None],
            "u64, u128, unpacked"
        );
        // 10⁶ sigmas across, each point alone: it keeps its own value.
        let wide: Vec<[f32; 6]> = features.iter().map(|f| f.map(|x| x * 25_000.0)).collect();
        for (o, v) in filtered::<6, 7>(&Arrays(&wide, &values), 0.25)
            .iter()
            .zip(&values)
        {
            assert!((0..3).all(|b| (o[b] - v[b]).abs() < 1e-3), "{o:?} vs {v:?}");
        }
    }

    #[test]
    fn buffers_kept_from_other_lattices_change_no_bit() {
        // Lattices of different sizes and kinds (6-D and 3-D; keys in
        // 64-bit records, 128-bit records and unpacked) one after another
        // in the same buffers: each gives the bits of fresh buffers,
        // whatever the one before left in them.
        let mut rng = crate::rng::SplitMix64::new(17);
        let mut kept = Buffers::default();
        let same = |a: &[[f32; 3]], b: &[[f32; 3]]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits))
        };
        for (n, scale) in [
            (3000, 1.0f32),
            (500, 1.0),
            (3000, 16.0),
            (800, 25_000.0),
            (3000, 1.0),
        ] {
            let mut uniform = |scale: f64| (rng.next_f64() * scale) as f32;
            let features: Vec<[f32; 6]> = (0..n)
                .map(|_| std::array::from_fn(|k| uniform(if k < 3 { 40.0 } else { 8.0 }) * scale))
                .collect();
            let values: Vec<[f32; 3]> = (0..n)
                .map(|_| std::array::from_fn(|_| uniform(255.0)))
                .collect();
            let positions: Vec<[f32; 3]> = features.iter().map(|f| [f[0], f[1], f[2]]).collect();
            let mut out = vec![[0.0; 3]; n];
            let full = Arrays(&features, &values);
            filter::<6, 7, _>(&full, 0.175, &mut kept, (&mut out, |v| v));
            assert!(
                same(&out, &filtered::<6, 7>(&full, 0.175)),
                "6-D, {n} at {scale}"
            );
            let spatial = Arrays(&positions, &values);
            filter::<3, 4, _>(&spatial, 0.175, &mut kept, (&mut out, |v| v));
            assert!(
                same(&out, &filtered::<3, 4>(&spatial, 0.175)),
                "3-D, {n} at {scale}"
            );
        }
    }

    #[test]
    fn no_points_make_no_lattice() {
        assert!(filtered::<6, 7>(&Arrays(&[], &[]), 0.25).is_empty());
        assert!(filtered::<3, 4>(&Arrays(&[], &[]), 0.25).is_empty());
    }

    #[test]
    fn barycentric_weights_sum_to_one_and_the_vertices_surround_the_point() {
        for f in [[0.0f32, 0.0, 0.0], [0.3, -1.7, 2.2], [10.5, 3.25, -7.0]] {
            let e = embed::<3, 4>(&f);
            let total: f32 = e.weights.iter().sum();
            assert!((total - 1.0).abs() < 1e-5, "{f:?}: {total}");
            assert!(
                e.weights.iter().all(|&w| (-1e-6..=1.0 + 1e-6).contains(&w)),
                "{f:?}: {:?}",
                e.weights
            );
        }
    }

    #[test]
    fn random_values_come_within_two_levels_of_the_exact_gaussian() {
        // The worst case for a lattice: values with no spatial structure.
        // (Its kernel's deviation is about 1.05 of the nominal one: over
        // scales 0.8–1.3 the error is least between 1.0 and 1.1, 1.2 levels.)
        let mut rng = crate::rng::SplitMix64::new(7);
        let n = 1000;
        let mut uniform = |scale: f64| (rng.next_f64() * scale) as f32;
        let features: Vec<[f32; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| uniform(10.0)))
            .collect();
        let values: Vec<[f32; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| uniform(255.0)))
            .collect();
        let out = filtered::<3, 4>(&Arrays(&features, &values), 0.25);
        let mut error = 0.0f64;
        for i in 0..n {
            let (mut num, mut den) = ([0.0f64; 3], 0.0f64);
            for j in 0..n {
                let d2: f64 = (0..3)
                    .map(|k| ((features[i][k] - features[j][k]) as f64).powi(2))
                    .sum();
                let w = (-d2 / 2.0).exp();
                den += w;
                for b in 0..3 {
                    num[b] += w * values[j][b] as f64;
                }
            }
            for b in 0..3 {
                error += (num[b] / den - out[i][b] as f64).abs();
            }
        }
        let mean = error / (3 * n) as f64;
        assert!(mean < 2.0, "mean absolute error {mean:.3} levels");
    }

    #[test]
    fn a_constant_field_stays_constant_and_far_groups_do_not_mix() {
        // Two clusters 100 sigmas apart: each keeps its own color.
        let mut features = Vec::new();
        let mut values = Vec::new();
        for i in 0..50 {
            let t = i as f32 * 0.1;
            features.push([t, 0.0, 0.0]);
            values.push([10.0, 20.0, 30.0]);
            features.push([t + 100.0, 0.0, 0.0]);
            values.push([200.0, 100.0, 0.0]);
        }
        let out = filtered::<3, 4>(&Arrays(&features, &values), 0.25);
        for (o, v) in out.iter().zip(&values) {
            for b in 0..3 {
                assert!((o[b] - v[b]).abs() < 1e-3, "{o:?} vs {v:?}");
            }
        }
    }
}
