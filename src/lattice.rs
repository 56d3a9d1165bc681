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

use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

use crate::parallel::{BLOCK, fill_blocks, fill_runs, fill_runs_zip, map_blocks};

/// Where one point sits in the lattice: the remainder-0 point its simplex
/// starts from, the ranks that order the simplex's vertices, and the
/// point's barycentric weight on each vertex.
#[derive(Clone, Copy)]
struct Simplex<const D1: usize> {
    origin: [i32; D1],
    rank: [i32; D1],
    weights: [f32; D1],
}

impl<const D1: usize> Simplex<D1> {
    /// Vertex r's key (its first d coordinates; the last is implied): the
    /// origin plus the canonical simplex's r-th vertex, ordered by rank.
    fn keys<const D: usize>(&self) -> [[i32; D]; D1] {
        let d = D as i32;
        std::array::from_fn(|r| {
            let r = r as i32;
            std::array::from_fn(|k| {
                self.origin[k]
                    + if self.rank[k] <= d - r {
                        r
                    } else {
                        r - (d + 1)
                    }
            })
        })
    }

    /// The lattice direction from vertex r to vertex r + 1: the coordinate
    /// of rank d − r loses d, every other gains 1 (the blur's steps).
    fn directions(&self) -> [usize; D1] {
        let mut by_rank = [0usize; D1];
        for (k, &rank) in self.rank.iter().enumerate() {
            by_rank[rank as usize] = k;
        }
        std::array::from_fn(|r| by_rank[D1 - 1 - r])
    }
}

/// The lattice filter of `values` (r, g, b per point) over points whose
/// features are `features` (already divided by their sigmas; D of them, D1 =
/// D + 1): for each point, the Gaussian-weighted mean of all the values,
/// as f32 r, g, b.
///
/// The vertices are found by sorting, not hashing: every (key, point
/// vertex) pair is sorted by key, equal keys make one vertex, and the
/// vertices stay in key order. Adding a lattice direction to every key keeps
/// that order, so each blur pass finds all neighbours in one merge walk over
/// the sorted keys — streaming memory where a hash table's probes miss the
/// cache. Keys are packed into 128-bit integers (with the pair's number in
/// the low bits) and radix-sorted; a cloud too wide for that packing sorts
/// the keys themselves, to the same order and the same result.
pub(crate) fn filter<const D: usize, const D1: usize>(
    features: &[[f32; D]],
    values: &[[f32; 3]],
) -> Vec<[f32; 3]> {
    const { assert!(D1 == D + 1 && D <= 6, "d ≤ 6 features, a lattice of d + 1") };
    let steps: [[i32; D]; D1] = std::array::from_fn(|direction| {
        std::array::from_fn(|k| if k == direction { -(D as i32) } else { 1 })
    });
    let (low, high) = key_bounds::<D, D1>(features);
    match Packing::new(&low, &high, features.len() * D1) {
        Some(packing) => {
            let steps = steps.map(|s| packing.step(&s));
            let (weights, sorted) = packing.embed_and_sort::<D1>(features, &steps);
            blur_and_slice(sorted, &steps, &weights, values)
        }
        None => {
            let (weights, sorted) = embed_and_sort::<D, D1>(features);
            blur_and_slice(sorted, &steps, &weights, values)
        }
    }
}

/// Bounds on every key coordinate of every point's simplex, from the
/// features' ranges: the lift is linear, and a key lies within 2(d+1) of
/// the lifted point (3(d+1) and a relative 10⁻⁵ allowed, for f32's rounding).
fn key_bounds<const D: usize, const D1: usize>(features: &[[f32; D]]) -> ([i32; D], [i32; D]) {
    let (mut lo, mut hi) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
    for f in features {
        for k in 0..D {
            lo[k] = lo[k].min(f[k] as f64);
            hi[k] = hi[k].max(f[k] as f64);
        }
    }
    if features.is_empty() {
        return ([0; D], [0; D]);
    }
    let deviation = D1 as f64 * (2.0f64 / 3.0).sqrt();
    // scaled_i = f[i - 1] · c_i, c_i > 0
    let scaled = |i: usize| {
        let c = deviation / ((i * (i + 1)) as f64).sqrt();
        (lo[i - 1] * c, hi[i - 1] * c)
    };
    let (mut low, mut high) = ([0i32; D], [0i32; D]);
    for k in 0..D {
        // elevated[k] = Σ_{j > k} scaled_j − k · scaled_k
        let (mut a, mut b) = (0.0f64, 0.0f64);
        for j in k.max(1)..=D {
            let (s_lo, s_hi) = scaled(j);
            if j == k {
                a -= k as f64 * s_hi;
                b -= k as f64 * s_lo;
            } else {
                a += s_lo;
                b += s_hi;
            }
        }
        let slack = 3.0 * D1 as f64 + 1e-5 * (a.abs() + b.abs()) + 1.0;
        low[k] = (a - slack).floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
        high[k] = (b + slack).ceil().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
    }
    (low, high)
}

/// The pairs sorted by key: the distinct keys in order, where each one's
/// pairs start, each pair's number (point i's vertex r is i·D1 + r), the
/// pairs of one key in point order, and the other way round, the vertex of
/// each pair number.
struct SortedPairs<K> {
    keys: Vec<K>,
    starts: Vec<u32>,
    pairs: Vec<u32>,
    vertex_of: Vec<AtomicU32>,
}

impl<K: Copy + PartialEq + Send + Sync> SortedPairs<K> {
    /// From the sorted sequence of each pair's key and number, block by
    /// block in parallel. Each pair number has exactly one vertex, so the
    /// vertex numbers are stored through atomics in any order to the same
    /// result.
    fn from_sorted(
        len: usize,
        key: impl Fn(usize) -> K + Sync,
        pair: impl Fn(usize) -> u32 + Sync,
    ) -> Self {
        if len == 0 {
            let (keys, starts, pairs, vertex_of) = Default::default();
            return SortedPairs {
                keys,
                starts,
                pairs,
                vertex_of,
            };
        }
        let starts: Vec<u32> = map_blocks(
            0..len,
            || (),
            |_, block| {
                block
                    .filter(|&j| j == 0 || key(j) != key(j - 1))
                    .map(|j| j as u32)
                    .collect()
            },
        );
        let (mut keys, mut pairs) = (vec![key(0); starts.len()], vec![0u32; len]);
        fill_blocks(&mut keys, |v| key(starts[v] as usize));
        fill_blocks(&mut pairs, |j| pair(j));
        let vertex_of: Vec<AtomicU32> = (0..len).map(|_| AtomicU32::new(0)).collect();
        let blocks = (0..len)
            .step_by(BLOCK)
            .map(|first| first..(first + BLOCK).min(len));
        crate::parallel::each(blocks.collect(), |block| {
            let mut v = starts.partition_point(|&s| s as usize <= block.start) - 1;
            for j in block {
                if starts.get(v + 1) == Some(&(j as u32)) {
                    v += 1;
                }
                vertex_of[pairs[j] as usize].store(v as u32, Relaxed);
            }
        });
        SortedPairs {
            keys,
            starts,
            pairs,
            vertex_of,
        }
    }

    /// The numbers of vertex v's pairs.
    fn of(&self, v: usize) -> &[u32] {
        let end = self
            .starts
            .get(v + 1)
            .map_or(self.pairs.len(), |&e| e as usize);
        &self.pairs[self.starts[v] as usize..end]
    }
}

/// The fallback for clouds too wide to pack: the weights, and the keys
/// themselves sorted.
fn embed_and_sort<const D: usize, const D1: usize>(
    features: &[[f32; D]],
) -> (Vec<[f32; D1]>, SortedPairs<[i32; D]>) {
    let weights = map_blocks(
        0..features.len(),
        || (),
        |_, block| {
            block
                .map(|i| embed::<D, D1>(&features[i]).weights)
                .collect()
        },
    );
    let mut pairs: Vec<([i32; D], u32)> = map_blocks(
        0..features.len(),
        || (),
        |_, block| {
            block
                .flat_map(|i| {
                    let keys = embed::<D, D1>(&features[i]).keys::<D>();
                    (0..D1).map(move |r| (keys[r], (i * D1 + r) as u32))
                })
                .collect()
        },
    );
    crate::parallel::sort_unstable(&mut pairs);
    (
        weights,
        SortedPairs::from_sorted(pairs.len(), |j| pairs[j].0, |j| pairs[j].1),
    )
}

/// Keys packed into one integer: coordinate k less its field's origin in its
/// own bits, the first coordinate highest, so that packed keys order as the
/// keys do; each field has room for a blur step either way. Below the key,
/// the pair's number.
struct Packing<const D: usize> {
    origin: [i64; D],
    shift: [u32; D],
    pair_bits: u32,
    key_bits: u32,
}

impl<const D: usize> Packing<D> {
    /// None when the fields and the pair numbers need more than 128 bits.
    fn new(low: &[i32; D], high: &[i32; D], pairs: usize) -> Option<Self> {
        let pair_bits = usize::BITS - pairs.max(1).leading_zeros();
        let (mut origin, mut shift, mut used) = ([0i64; D], [0u32; D], pair_bits);
        for k in (0..D).rev() {
            let room = D as i64;
            origin[k] = low[k] as i64 - room;
            let span = (high[k] as i64 + room - origin[k]).max(0) as u64;
            shift[k] = used;
            used += u64::BITS - span.leading_zeros();
        }
        let key_bits = used - pair_bits;
        (key_bits <= u64::BITS).then_some(Packing {
            origin,
            shift,
            pair_bits,
            key_bits,
        })
    }

    /// The key alone, packed (shifted down by the pair bits).
    fn pack(&self, key: &[i32; D]) -> u64 {
        (0..D).fold(0, |packed, k| {
            packed | ((key[k] as i64 - self.origin[k]) as u64) << (self.shift[k] - self.pair_bits)
        })
    }

    /// What adding `step` to a key adds to its packed form (modulo 2¹²⁸),
    /// shifted down to the key alone.
    fn step(&self, step: &[i32; D]) -> u64 {
        (0..D).fold(0u64, |sum, k| {
            sum.wrapping_add(((step[k] as i64) << (self.shift[k] - self.pair_bits)) as u64)
        })
    }

    /// Every point's weights, and its vertices' packed keys and numbers
    /// sorted by key. Vertex r + 1's key is vertex r's plus one lattice
    /// step, so a point packs one key and adds six steps (`steps`, packed).
    fn embed_and_sort<const D1: usize>(
        &self,
        features: &[[f32; D]],
        steps: &[u64; D1],
    ) -> (Vec<[f32; D1]>, SortedPairs<u64>) {
        let n = features.len();
        let mut weights = vec![[0.0f32; D1]; n];
        let mut packed = vec![0u128; n * D1];
        fill_runs_zip(
            BLOCK,
            D1,
            &mut weights,
            &mut packed,
            |first, weights, packed| {
                for ((i, w), pairs) in (first..).zip(weights).zip(packed.chunks_mut(D1)) {
                    let simplex = embed::<D, D1>(&features[i]);
                    *w = simplex.weights;
                    let directions = simplex.directions();
                    let mut key = self.pack(&std::array::from_fn(|k| simplex.origin[k]));
                    for (r, pair) in pairs.iter_mut().enumerate() {
                        *pair = (key as u128) << self.pair_bits | (i * D1 + r) as u128;
                        key = key.wrapping_add(steps[directions[r]]);
                    }
                }
            },
        );
        sort_pairs(&mut packed, self.pair_bits + self.key_bits);
        let mask = (1u128 << self.pair_bits) - 1;
        let sorted = SortedPairs::from_sorted(
            n * D1,
            |j| (packed[j] >> self.pair_bits) as u64,
            |j| (packed[j] & mask) as u32,
        );
        (weights, sorted)
    }
}

/// Sorts packed pairs (each one distinct: its number is in its low bits)
/// in place: one pass moves them into buckets by their top bits, swapping
/// each into its bucket's next free slot (an American flag sort); then each
/// bucket, small enough for the cache, is sorted on its own, the buckets in
/// parallel. No second buffer: the pairs are the lattice's largest array.
fn sort_pairs(items: &mut [u128], high: u32) {
    const TOP: u32 = 11;
    let buckets = 1usize << TOP;
    let shift = high.saturating_sub(TOP);
    let bucket = |x: u128| (x >> shift) as usize & (buckets - 1);
    let mut ends = vec![0usize; buckets];
    for &x in items.iter() {
        ends[bucket(x)] += 1;
    }
    let mut next = vec![0usize; buckets];
    let mut total = 0;
    for b in 0..buckets {
        next[b] = total;
        total += ends[b];
        ends[b] = total;
    }
    for b in 0..buckets {
        while next[b] < ends[b] {
            let mut x = items[next[b]];
            let mut home = bucket(x);
            while home != b {
                std::mem::swap(&mut x, &mut items[next[home]]);
                next[home] += 1;
                home = bucket(x);
            }
            items[next[b]] = x;
            next[b] += 1;
        }
    }
    let mut parts = Vec::with_capacity(buckets);
    let mut rest = items;
    let mut start = 0;
    for &end in &ends {
        let (part, tail) = rest.split_at_mut(end - start);
        parts.push(part);
        (rest, start) = (tail, end);
    }
    crate::parallel::each(parts, |part| part.sort_unstable());
}

/// A vertex key that the blur steps from: a step added to every key keeps
/// their order.
trait Key: Ord + Copy + Send + Sync {
    fn plus(self, step: Self) -> Self;
    fn minus(self, step: Self) -> Self;
}

impl<const D: usize> Key for [i32; D] {
    fn plus(self, step: Self) -> Self {
        std::array::from_fn(|k| self[k].wrapping_add(step[k]))
    }
    fn minus(self, step: Self) -> Self {
        std::array::from_fn(|k| self[k].wrapping_sub(step[k]))
    }
}

impl Key for u64 {
    fn plus(self, step: Self) -> Self {
        self.wrapping_add(step)
    }
    fn minus(self, step: Self) -> Self {
        self.wrapping_sub(step)
    }
}

/// Splat, blur and slice over the sorted vertices.
fn blur_and_slice<K: Key, const D1: usize>(
    sorted: SortedPairs<K>,
    steps: &[K; D1],
    weights: &[[f32; D1]],
    values: &[[f32; 3]],
) -> Vec<[f32; 3]> {
    let (n, vertices) = (weights.len(), sorted.keys.len());

    // Splat: homogeneous values (r, g, b, 1) with the barycentric weights,
    // each vertex's in point order.
    let mut grid = vec![[0.0f32; 4]; vertices];
    fill_blocks(&mut grid, |v| {
        let mut sum = [0.0f32; 4];
        for &p in sorted.of(v) {
            let (i, r) = (p as usize / D1, p as usize % D1);
            let w = weights[i][r];
            let [red, green, blue] = values[i];
            sum[0] += w * red;
            sum[1] += w * green;
            sum[2] += w * blue;
            sum[3] += w;
        }
        sum
    });
    let SortedPairs {
        keys,
        starts,
        pairs,
        vertex_of,
    } = sorted;
    drop((starts, pairs));

    // Blur: [1 2 1] / 4 along each lattice direction; a missing neighbour is 0.
    let mut blurred = vec![[0.0f32; 4]; vertices];
    for &step in steps {
        let previous = &grid;
        fill_runs(BLOCK, &mut blurred, |first, out| {
            let mut ahead = Walk::new(&keys, first, |key| key.plus(step));
            let mut behind = Walk::new(&keys, first, |key| key.minus(step));
            for (v, o) in (first..).zip(out.iter_mut()) {
                *o = previous[v].map(|x| 0.5 * x);
                for u in [ahead.find(v), behind.find(v)].into_iter().flatten() {
                    for (o, x) in o.iter_mut().zip(previous[u]) {
                        *o += 0.25 * x;
                    }
                }
            }
        });
        std::mem::swap(&mut grid, &mut blurred);
    }

    // Slice with the splat's weights, normalized by the homogeneous weight.
    map_blocks(
        0..n,
        || (),
        |_, block| {
            block
                .map(|i| {
                    let mut acc = [0.0f32; 4];
                    for (r, &w) in weights[i].iter().enumerate() {
                        let v = grid[vertex_of[i * D1 + r].load(Relaxed) as usize];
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

/// The neighbours of consecutive vertices along one step, found by walking
/// the sorted keys: the stepped key grows with the key, so the walk only
/// moves forward.
struct Walk<'a, K, F> {
    keys: &'a [K],
    to: F,
    at: usize,
}

impl<'a, K: Key, F: Fn(K) -> K> Walk<'a, K, F> {
    /// A walk for the vertices from `first` on.
    fn new(keys: &'a [K], first: usize, to: F) -> Self {
        let at = keys
            .get(first)
            .map_or(keys.len(), |&key| keys.partition_point(|&k| k < to(key)));
        Walk { keys, to, at }
    }

    /// The neighbour of vertex v (vertices asked in increasing order).
    fn find(&mut self, v: usize) -> Option<usize> {
        let target = (self.to)(self.keys[v]);
        while self.at < self.keys.len() && self.keys[self.at] < target {
            self.at += 1;
        }
        (self.keys.get(self.at) == Some(&target)).then_some(self.at)
    }
}

/// Lifts a feature vector onto the lattice's hyperplane and finds the
/// simplex around it (the reference algorithm of Adams et al., in f32).
fn embed<const D: usize, const D1: usize>(feature: &[f32; D]) -> Simplex<D1> {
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
        let rounded = round_half_away(elevated[i] * down);
        greedy[i] = rounded * (d + 1);
        excess += rounded;
    }
    let mut rank = [0i32; D1];
    for i in 0..D {
        let di = elevated[i] - greedy[i] as f32;
        for j in i + 1..D1 {
            let before = (di < elevated[j] - greedy[j] as f32) as i32;
            rank[i] += before;
            rank[j] += 1 - before;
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

    Simplex {
        origin: greedy,
        rank,
        weights: std::array::from_fn(|r| barycentric[r]),
    }
}

/// `x.round() as i32` (halves away from zero, saturating) without the
/// library call that `round` is on baseline x86-64 and wasm: the fraction
/// x − trunc(x) is exact in f32.
fn round_half_away(x: f32) -> i32 {
    let whole = x as i32;
    let fraction = x - whole as f32;
    if fraction >= 0.5 {
        whole.saturating_add(1)
    } else if fraction <= -0.5 {
        whole.saturating_sub(1)
    } else {
        whole
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        // The packed path is the usual one; clouds too wide for 64 bits of
        // key sort the keys themselves. Both must agree bit for bit.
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
        let (weights, sorted) = embed_and_sort::<6, 7>(&features);
        let unpacked = blur_and_slice(sorted, &steps, &weights, &values);
        let (low, high) = key_bounds::<6, 7>(&features);
        assert!(Packing::new(&low, &high, 7 * features.len()).is_some());
        let packed = filter::<6, 7>(&features, &values);
        assert!(
            packed
                .iter()
                .zip(&unpacked)
                .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits))
        );
        // 10⁶ sigmas across: more than 64 bits of key.
        let wide: Vec<[f32; 6]> = features.iter().map(|f| f.map(|x| x * 25_000.0)).collect();
        let (low, high) = key_bounds::<6, 7>(&wide);
        assert!(Packing::new(&low, &high, 7 * wide.len()).is_none());
        // Each point is alone there: it keeps its own value.
        for (o, v) in filter::<6, 7>(&wide, &values).iter().zip(&values) {
            assert!((0..3).all(|b| (o[b] - v[b]).abs() < 1e-3), "{o:?} vs {v:?}");
        }
    }

    #[test]
    fn no_points_make_no_lattice() {
        assert!(filter::<6, 7>(&[], &[]).is_empty());
        assert!(filter::<3, 4>(&[], &[]).is_empty());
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
