//! SPEC §3.1: the joint position–color Gaussian on the permutohedral lattice
//! (Adams, Baek, Davis 2010), in time linear in the points whatever the
//! radius.
//!
//! Each point's feature vector (position / σs, and color / σc for `range =
//! "rgb"`) is lifted onto the hyperplane of the d+1-dimensional lattice,
//! splatted onto the d+1 vertices of the simplex around it with barycentric
//! weights, blurred with [1 2 1] along each of the d+1 lattice directions,
//! and sliced back with the same weights. Deterministic by construction:
//! vertices are numbered in the order the points first reach them, splats
//! are summed in point order, and the blur and the slice read only the
//! previous pass — so the thread count never changes a bit, and f32 IEEE
//! arithmetic (no transcendental function) is the same on native and wasm.

use crate::parallel::{fill_blocks, map_blocks};

/// The lattice's vertices: their keys in the order points first reach them,
/// and an open-addressing table of their numbers (4 bytes a slot, at most
/// half full; 11 % faster than a HashMap of the keys). The hash only places
/// numbers in the table: it never changes a result.
struct Vertices<const D: usize> {
    keys: Vec<[i32; D]>,
    slots: Vec<u32>,
}

const EMPTY: u32 = u32::MAX;

impl<const D: usize> Vertices<D> {
    fn with_capacity(points: usize) -> Self {
        let slots = (2 * points).next_power_of_two().max(16);
        Vertices {
            keys: Vec::with_capacity(points),
            slots: vec![EMPTY; slots],
        }
    }

    fn slot(&self, key: &[i32; D]) -> usize {
        // Multiply-rotate over the coordinates, then SplitMix64's finalizer.
        let mut h = 0u64;
        for &c in key {
            h = (h.rotate_left(5) ^ c as u32 as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
        }
        h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (h ^ (h >> 31)) as usize & (self.slots.len() - 1)
    }

    /// The slot where the probe for `key` ends: its vertex's, or an empty one.
    fn find(&self, key: &[i32; D]) -> usize {
        let mut s = self.slot(key);
        while self.slots[s] != EMPTY && self.keys[self.slots[s] as usize] != *key {
            s = (s + 1) & (self.slots.len() - 1);
        }
        s
    }

    /// The number of the vertex with this key, if there is one.
    fn get(&self, key: &[i32; D]) -> Option<u32> {
        Some(self.slots[self.find(key)]).filter(|&id| id != EMPTY)
    }

    /// The number of the vertex with this key, numbering it if it is new.
    fn number(&mut self, key: [i32; D]) -> u32 {
        if 2 * (self.keys.len() + 1) > self.slots.len() {
            self.slots = vec![EMPTY; 2 * self.slots.len()];
            for id in 0..self.keys.len() {
                let s = self.find(&self.keys[id]);
                self.slots[s] = id as u32;
            }
        }
        let s = self.find(&key);
        if self.slots[s] == EMPTY {
            self.slots[s] = self.keys.len() as u32;
            self.keys.push(key);
        }
        self.slots[s]
    }
}

/// Where one point sits in the lattice: its simplex's vertices and weights.
#[derive(Clone, Copy)]
struct Embedding<const D: usize, const D1: usize> {
    /// The first d coordinates of each vertex's key (the last is implied).
    keys: [[i32; D]; D1],
    weights: [f32; D1],
}

/// The lattice filter of `values` (r, g, b per point) over points whose
/// features are `features` (already divided by their sigmas; D of them, D1 =
/// D + 1): for each point, the Gaussian-weighted mean of all the values,
/// as f32 r, g, b.
pub(crate) fn filter<const D: usize, const D1: usize>(
    features: &[[f32; D]],
    values: &[[f32; 3]],
) -> Vec<[f32; 3]> {
    const { assert!(D1 == D + 1 && D <= 6, "d ≤ 6 features, a lattice of d + 1") };
    let n = features.len();
    let embeddings: Vec<Embedding<D, D1>> = map_blocks(
        0..n,
        || (),
        |_, block| block.map(|i| embed::<D, D1>(&features[i])).collect(),
    );

    // Vertices numbered in the order the points reach them.
    let mut table = Vertices::<D>::with_capacity(2 * n);
    let mut vertex_of: Vec<u32> = Vec::with_capacity(n * D1);
    for e in &embeddings {
        for &key in &e.keys {
            vertex_of.push(table.number(key));
        }
    }
    let keys = &table.keys;

    // Splat: homogeneous values (r, g, b, 1) with the barycentric weights, in point order.
    let vertices = keys.len();
    let mut grid = vec![[0.0f32; 4]; vertices];
    for (i, e) in embeddings.iter().enumerate() {
        let [r, g, b] = values[i];
        for (k, &w) in e.weights.iter().enumerate() {
            let v = &mut grid[vertex_of[i * D1 + k] as usize];
            v[0] += w * r;
            v[1] += w * g;
            v[2] += w * b;
            v[3] += w;
        }
    }

    // Blur: [1 2 1] / 4 along each lattice direction; a missing neighbour is 0.
    for direction in 0..D1 {
        let neighbours = |v: usize, sign: i32| -> Option<usize> {
            let mut key = keys[v];
            for (k, c) in key.iter_mut().enumerate() {
                *c += if k == direction {
                    -sign * D as i32
                } else {
                    sign
                };
            }
            table.get(&key).map(|id| id as usize)
        };
        let previous = std::mem::replace(&mut grid, vec![[0.0; 4]; vertices]);
        fill_blocks(&mut grid, |v| {
            let mut out = previous[v].map(|x| 0.5 * x);
            for sign in [1, -1] {
                if let Some(u) = neighbours(v, sign) {
                    for (o, x) in out.iter_mut().zip(previous[u]) {
                        *o += 0.25 * x;
                    }
                }
            }
            out
        });
    }

    // Slice with the splat's weights, normalized by the homogeneous weight.
    map_blocks(
        0..n,
        || (),
        |_, block| {
            block
                .map(|i| {
                    let mut acc = [0.0f32; 4];
                    for (k, &w) in embeddings[i].weights.iter().enumerate() {
                        let v = grid[vertex_of[i * D1 + k] as usize];
                        for (a, x) in acc.iter_mut().zip(v) {
                            *a += w * x;
                        }
                    }
                    [acc[0] / acc[3], acc[1] / acc[3], acc[2] / acc[3]]
                })
                .collect()
        },
    )
}

/// Lifts a feature vector onto the lattice's hyperplane and finds the
/// simplex around it (the reference algorithm of Adams et al., in f32).
fn embed<const D: usize, const D1: usize>(feature: &[f32; D]) -> Embedding<D, D1> {
    let d = D as i32;
    // The blur's [1 2 1] passes make a Gaussian of deviation √(2/3)(d+1) in
    // lattice units: features in sigmas are scaled to it.
    let deviation = (d + 1) as f32 * (2.0f32 / 3.0).sqrt();
    let mut elevated = [0.0f32; D1];
    let mut sum = 0.0f32;
    for i in (1..=D).rev() {
        let scaled = feature[i - 1] * deviation / ((i * (i + 1)) as f32).sqrt();
        elevated[i] = sum - i as f32 * scaled;
        sum += scaled;
    }
    elevated[0] = sum;

    // The nearest remainder-0 lattice point, then the simplex's ordering.
    let down = 1.0 / (d + 1) as f32;
    let mut greedy = [0i32; D1];
    let mut excess = 0i32;
    for i in 0..D1 {
        let rounded = (elevated[i] * down).round() as i32;
        greedy[i] = rounded * (d + 1);
        excess += rounded;
    }
    let mut rank = [0i32; D1];
    for i in 0..D {
        let di = elevated[i] - greedy[i] as f32;
        for j in i + 1..D1 {
            if di < elevated[j] - greedy[j] as f32 {
                rank[i] += 1;
            } else {
                rank[j] += 1;
            }
        }
    }
    // Back onto the hyperplane (coordinates summing to 0).
    for i in 0..D1 {
        if excess > 0 {
            if rank[i] >= d + 1 - excess {
                greedy[i] -= d + 1;
                rank[i] += excess - (d + 1);
            } else {
                rank[i] += excess;
            }
        } else if excess < 0 {
            if rank[i] < -excess {
                greedy[i] += d + 1;
                rank[i] += d + 1 + excess;
            } else {
                rank[i] += excess;
            }
        }
    }

    // d + 2 of them (the last folds into the first); d ≤ 6.
    let mut barycentric = [0.0f32; 8];
    for i in 0..D1 {
        let delta = (elevated[i] - greedy[i] as f32) * down;
        barycentric[(d - rank[i]) as usize] += delta;
        barycentric[(d + 1 - rank[i]) as usize] -= delta;
    }
    barycentric[0] += 1.0 + barycentric[D1];

    // Vertex r of the simplex: the remainder-0 point plus the canonical
    // simplex's r-th vertex, ordered by rank.
    let mut keys = [[0i32; D]; D1];
    for (r, key) in keys.iter_mut().enumerate() {
        let r = r as i32;
        for i in 0..D {
            let canonical = if rank[i] <= d - r { r } else { r - (d + 1) };
            key[i] = greedy[i] + canonical;
        }
    }
    Embedding {
        keys,
        weights: std::array::from_fn(|r| barycentric[r]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let out = filter::<3, 4>(&features, &values);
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
        let out = filter::<3, 4>(&features, &values);
        for (o, v) in out.iter().zip(&values) {
            for b in 0..3 {
                assert!((o[b] - v[b]).abs() < 1e-3, "{o:?} vs {v:?}");
            }
        }
    }
}
