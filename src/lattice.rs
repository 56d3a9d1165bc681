//! SPEC §3.1: the joint position–color Gaussian on the permutohedral lattice
//! (Adams, Baek, Davis 2010), in time linear in the points whatever the
//! radius.
//!
//! Each point's feature vector (position / σs, and color / σc for `range =
//! "rgb"`) is lifted onto the hyperplane of the d+1-dimensional lattice,
//! splatted onto the d+1 vertices of the simplex around it with barycentric
//! weights, blurred with [1 2 1] along each of the d+1 lattice directions,
//! and sliced back with the same weights. Deterministic by construction:
//! vertices are numbered in key order (a sort of every point's vertex keys,
//! each one distinct), splats are summed in point order, and the blur and
//! the slice read only the previous pass — so the thread count never
//! changes a bit, and f32 IEEE arithmetic (no transcendental function) is
//! the same on native and wasm.

use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

use crate::parallel::{BLOCK, fill_blocks, fill_runs, fill_runs_zip, map_blocks};

/// The points a lattice filters: each one's features (already divided by
/// their sigmas) and its value (r, g, b), read where they are.
pub(crate) trait Points<const D: usize>: Sync {
    fn len(&self) -> usize;
    fn feature(&self, i: usize) -> [f32; D];
    fn value(&self, i: usize) -> [f32; 3];
}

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

/// The lattice filter of the points' values over their features (D of
/// them, D1 = D + 1): for each point, the Gaussian-weighted mean of all the
/// values, as f32 r, g, b.
///
/// The vertices are found by sorting, not hashing: every (key, point
/// vertex) pair is sorted by key, equal keys make one vertex, and the
/// vertices stay in key order. Adding a lattice direction to every key keeps
/// that order, so each blur pass finds all neighbours in one merge walk over
/// the sorted keys — streaming memory where a hash table's probes miss the
/// cache. Keys are packed into 64 bits by remainder class (`Packing`),
/// with the point's number below them in one integer, and sorted in place;
/// a cloud too wide for that packing sorts the keys themselves, to the same
/// result.
pub(crate) fn filter<const D: usize, const D1: usize>(points: &impl Points<D>) -> Vec<[f32; 3]> {
    const { assert!(D1 == D + 1 && D <= 6, "d ≤ 6 features, a lattice of d + 1") };
    let steps: [[i32; D]; D1] = std::array::from_fn(|direction| {
        std::array::from_fn(|k| if k == direction { -(D as i32) } else { 1 })
    });
    let (low, high) = key_bounds::<D, D1>(points);
    match Packing::new(&low, &high) {
        Some(packing) => {
            let steps: [PackedStep; D1] = std::array::from_fn(|j| packing.step(j));
            let (weights, sorted) = if packing.key_bits + point_bits(points.len()) <= u64::BITS {
                packing.embed_and_sort::<u64, D1>(points, &steps)
            } else {
                packing.embed_and_sort::<u128, D1>(points, &steps)
            };
            blur_and_slice(sorted, &steps, &weights, points)
        }
        None => {
            let (weights, sorted) = embed_and_sort::<D, D1>(points);
            blur_and_slice(sorted, &steps, &weights, points)
        }
    }
}

/// Bounds on every key coordinate of every point's simplex: a key
/// coordinate lies within 2.5(d + 1) of the lifted point's (the rounding to
/// the remainder-0 point, its correction onto the hyperplane, the canonical
/// simplex), so the lifted points' ranges, widened by 3(d + 1), hold them.
fn key_bounds<const D: usize, const D1: usize>(points: &impl Points<D>) -> ([i32; D], [i32; D]) {
    let slack = 3.0 * D1 as f32;
    let per_block = map_blocks(
        0..points.len(),
        || (),
        |_, block| {
            let (mut lo, mut hi) = ([f32::INFINITY; D], [f32::NEG_INFINITY; D]);
            for i in block {
                let elevated = elevate::<D, D1>(&points.feature(i));
                for k in 0..D {
                    lo[k] = lo[k].min(elevated[k]);
                    hi[k] = hi[k].max(elevated[k]);
                }
            }
            vec![(lo, hi)]
        },
    );
    let (mut low, mut high) = ([i32::MAX; D], [i32::MIN; D]);
    for (lo, hi) in per_block {
        for k in 0..D {
            low[k] = low[k].min((lo[k] - slack).floor() as i32);
            high[k] = high[k].max((hi[k] + slack).ceil() as i32);
        }
    }
    (low, high)
}

/// The pairs sorted by key: the distinct keys in order, where each one's
/// pairs start, and each pair's number (point i's vertex r is i·D1 + r), the
/// pairs of one key in point order.
struct SortedPairs<K> {
    keys: Vec<K>,
    starts: Vec<u32>,
    pairs: Vec<u32>,
}

impl<K: Copy + PartialEq + Send + Sync> SortedPairs<K> {
    /// From the sorted sequence of each pair's key and number, block by
    /// block in parallel.
    fn from_sorted(
        len: usize,
        key: impl Fn(usize) -> K + Sync,
        pair: impl Fn(usize) -> u32 + Sync,
    ) -> Self {
        if len == 0 {
            let (keys, starts, pairs) = Default::default();
            return SortedPairs {
                keys,
                starts,
                pairs,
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
        fill_blocks(&mut pairs, &pair);
        SortedPairs {
            keys,
            starts,
            pairs,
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

    /// The vertex of each pair number (made after the sorted records are
    /// gone, to lower the peak). Each pair number has exactly one vertex,
    /// so the numbers are stored through atomics, block by block in
    /// parallel, in any order to the same result.
    fn vertex_of(&self) -> Vec<AtomicU32> {
        let len = self.pairs.len();
        let vertex_of: Vec<AtomicU32> = (0..len).map(|_| AtomicU32::new(0)).collect();
        let blocks = (0..len)
            .step_by(BLOCK)
            .map(|first| first..(first + BLOCK).min(len));
        crate::parallel::each(blocks.collect(), |block| {
            let mut v = self.starts.partition_point(|&s| s as usize <= block.start) - 1;
            for j in block {
                if self.starts.get(v + 1) == Some(&(j as u32)) {
                    v += 1;
                }
                vertex_of[self.pairs[j] as usize].store(v as u32, Relaxed);
            }
        });
        vertex_of
    }
}

/// The fallback for clouds too wide to pack: the weights, and the keys
/// themselves sorted.
fn embed_and_sort<const D: usize, const D1: usize>(
    points: &impl Points<D>,
) -> (Vec<[f32; D1]>, SortedPairs<[i32; D]>) {
    let weights = map_blocks(
        0..points.len(),
        || (),
        |_, block| {
            block
                .map(|i| embed::<D, D1>(&points.feature(i)).weights)
                .collect()
        },
    );
    let mut pairs: Vec<([i32; D], u32)> = map_blocks(
        0..points.len(),
        || (),
        |_, block| {
            block
                .flat_map(|i| {
                    let keys = embed::<D, D1>(&points.feature(i)).keys::<D>();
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

/// Keys packed into 64 bits. Every coordinate of a vertex of remainder class
/// c (the simplex's vertex c) is c modulo d + 1, so a key is its class and
/// the quotients m_k = (key_k − c)/(d + 1): the class in the top bits, then
/// each m_k less its field's origin, the first highest — about 14 bits fewer
/// than the coordinates for d = 6. Each field has room for one blur step
/// either way.
struct Packing<const D: usize> {
    origin: [i64; D],
    shift: [u32; D],
    class_shift: u32,
    key_bits: u32,
}

/// A lattice step in packed form: what it adds to a key whose class stays
/// below d (`regular`: class + 1, the step's own coordinate's quotient − 1),
/// and to a key of class d (`wrap`: class back to 0, every other quotient
/// + 1), modulo 2⁶⁴.
#[derive(Clone, Copy)]
struct PackedStep {
    regular: u64,
    wrap: u64,
    class_shift: u32,
    top_class: u64,
}

impl<const D: usize> Packing<D> {
    /// From bounds on the key coordinates; None when the key needs more
    /// than 64 bits.
    fn new(low: &[i32; D], high: &[i32; D]) -> Option<Self> {
        let d1 = D as i64 + 1;
        let (mut origin, mut shift, mut used) = ([0i64; D], [0u32; D], 0u32);
        for k in (0..D).rev() {
            // m = (key − c)/(d + 1) over classes 0..=d, one step of room.
            origin[k] = (low[k] as i64 - D as i64).div_euclid(d1) - 1;
            let top = (high[k] as i64).div_euclid(d1) + 1;
            let span = (top - origin[k]).max(0) as u64;
            shift[k] = used;
            used += u64::BITS - span.leading_zeros();
        }
        let class_bits = usize::BITS - D.leading_zeros();
        let key_bits = used + class_bits;
        (key_bits <= u64::BITS).then_some(Packing {
            origin,
            shift,
            class_shift: used,
            key_bits,
        })
    }

    /// The key of a remainder-0 point (class 0: every coordinate a
    /// multiple of d + 1).
    fn pack(&self, origin: &[i32; D]) -> u64 {
        let d1 = D as i64 + 1;
        (0..D).fold(0, |packed, k| {
            let quotient = (origin[k] as i64).div_euclid(d1);
            packed | ((quotient - self.origin[k]) as u64) << self.shift[k]
        })
    }

    /// The packed form of the lattice step along `direction` (its
    /// coordinate loses d, the others gain 1; direction d: all gain 1).
    fn step(&self, direction: usize) -> PackedStep {
        let unit = |k: usize| 1u64 << self.shift[k];
        let others = (0..D)
            .filter(|&k| k != direction)
            .fold(0u64, |sum, k| sum.wrapping_add(unit(k)));
        let own = if direction < D { unit(direction) } else { 0 };
        PackedStep {
            regular: (1u64 << self.class_shift).wrapping_sub(own),
            wrap: others.wrapping_sub((D as u64) << self.class_shift),
            class_shift: self.class_shift,
            top_class: D as u64,
        }
    }

    /// Every point's weights, and its vertices' packed keys sorted (with
    /// the point's number below each key, in records of type R). Vertex
    /// r + 1's key is vertex r's plus one regular step, so a point packs
    /// one key and adds six steps.
    fn embed_and_sort<R: Record, const D1: usize>(
        &self,
        points: &impl Points<D>,
        steps: &[PackedStep; D1],
    ) -> (Vec<[f32; D1]>, SortedPairs<u64>) {
        let n = points.len();
        let point_bits = point_bits(n);
        let mut weights = vec![[0.0f32; D1]; n];
        let mut records = vec![R::default(); n * D1];
        fill_runs_zip(
            BLOCK,
            D1,
            &mut weights,
            &mut records,
            |first, weights, records| {
                for ((i, w), records) in (first..).zip(weights).zip(records.chunks_mut(D1)) {
                    let simplex = embed::<D, D1>(&points.feature(i));
                    *w = simplex.weights;
                    let directions = simplex.directions();
                    let mut key = self.pack(&std::array::from_fn(|k| simplex.origin[k]));
                    for (r, record) in records.iter_mut().enumerate() {
                        *record = R::new(key, i, point_bits);
                        key = key.wrapping_add(steps[directions[r]].regular);
                    }
                }
            },
        );
        sort_pairs(&mut records, point_bits + self.key_bits);
        let class_shift = self.class_shift;
        let sorted = SortedPairs::from_sorted(
            n * D1,
            |j| records[j].key(point_bits),
            |j| {
                let class = (records[j].key(point_bits) >> class_shift) as usize;
                (records[j].point(point_bits) * D1 + class) as u32
            },
        );
        (weights, sorted)
    }
}

/// Bits for the numbers of `points` points.
fn point_bits(points: usize) -> u32 {
    usize::BITS - points.max(1).leading_zeros()
}

/// A sortable (key, point number) integer: the key above the number, so
/// records order by key, then by point.
trait Record: Copy + Ord + Send + Sync + Default {
    fn new(key: u64, point: usize, point_bits: u32) -> Self;
    fn key(self, point_bits: u32) -> u64;
    fn point(self, point_bits: u32) -> usize;
    /// The bits from `shift` up.
    fn above(self, shift: u32) -> usize;
}

impl Record for u64 {
    fn new(key: u64, point: usize, point_bits: u32) -> Self {
        key << point_bits | point as u64
    }
    fn key(self, point_bits: u32) -> u64 {
        self >> point_bits
    }
    fn point(self, point_bits: u32) -> usize {
        (self & ((1 << point_bits) - 1)) as usize
    }
    fn above(self, shift: u32) -> usize {
        (self >> shift) as usize
    }
}

impl Record for u128 {
    fn new(key: u64, point: usize, point_bits: u32) -> Self {
        (key as u128) << point_bits | point as u128
    }
    fn key(self, point_bits: u32) -> u64 {
        (self >> point_bits) as u64
    }
    fn point(self, point_bits: u32) -> usize {
        (self & ((1 << point_bits) - 1)) as usize
    }
    fn above(self, shift: u32) -> usize {
        (self >> shift) as usize
    }
}

/// Sorts records below 2^`high` (each one distinct: a point's vertices
/// differ in class) in place: one pass moves them into buckets by their
/// top bits, swapping each into its bucket's next free slot (an American
/// flag sort); then each bucket, small enough for the cache, is sorted on
/// its own, the buckets in parallel. No second buffer: the records are the
/// lattice's largest array.
fn sort_pairs<R: Record>(items: &mut [R], high: u32) {
    const TOP: u32 = 11;
    let buckets = 1usize << TOP;
    let shift = high.saturating_sub(TOP);
    let bucket = |x: R| x.above(shift) & (buckets - 1);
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

/// A vertex key that the blur steps from: a step added to keys keeps
/// their order (for packed keys, within one remainder class).
trait Key: Ord + Copy + Send + Sync {
    type Step: Copy + Send + Sync;
    fn plus(self, step: &Self::Step) -> Self;
    fn minus(self, step: &Self::Step) -> Self;
}

impl<const D: usize> Key for [i32; D] {
    type Step = [i32; D];
    fn plus(self, step: &Self::Step) -> Self {
        std::array::from_fn(|k| self[k].wrapping_add(step[k]))
    }
    fn minus(self, step: &Self::Step) -> Self {
        std::array::from_fn(|k| self[k].wrapping_sub(step[k]))
    }
}

impl Key for u64 {
    type Step = PackedStep;
    fn plus(self, step: &PackedStep) -> Self {
        if self >> step.class_shift < step.top_class {
            self.wrapping_add(step.regular)
        } else {
            self.wrapping_add(step.wrap)
        }
    }
    fn minus(self, step: &PackedStep) -> Self {
        if self >> step.class_shift > 0 {
            self.wrapping_sub(step.regular)
        } else {
            self.wrapping_sub(step.wrap)
        }
    }
}

/// Splat, blur and slice over the sorted vertices.
fn blur_and_slice<K: Key, const D: usize, const D1: usize>(
    sorted: SortedPairs<K>,
    steps: &[K::Step; D1],
    weights: &[[f32; D1]],
    points: &impl Points<D>,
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
            let [red, green, blue] = points.value(i);
            sum[0] += w * red;
            sum[1] += w * green;
            sum[2] += w * blue;
            sum[3] += w;
        }
        sum
    });
    let vertex_of = sorted.vertex_of();
    let SortedPairs {
        keys,
        starts,
        pairs,
    } = sorted;
    drop((starts, pairs));

    // Blur: [1 2 1] / 4 along each lattice direction; a missing neighbour is 0.
    let mut blurred = vec![[0.0f32; 4]; vertices];
    for &step in steps {
        let previous = &grid;
        fill_runs(BLOCK, &mut blurred, |first, out| {
            let mut ahead = Walk::new(&keys, |key: K| key.plus(&step));
            let mut behind = Walk::new(&keys, |key: K| key.minus(&step));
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
/// the sorted keys: the stepped key grows with the key (within a remainder
/// class, for packed keys), so the walk moves forward, and seeks again
/// where the stepped keys start over (at a class boundary).
struct Walk<'a, K, F> {
    keys: &'a [K],
    to: F,
    at: usize,
    last: Option<K>,
}

impl<'a, K: Key, F: Fn(K) -> K> Walk<'a, K, F> {
    fn new(keys: &'a [K], to: F) -> Self {
        Walk {
            keys,
            to,
            at: 0,
            last: None,
        }
    }

    /// The neighbour of vertex v (vertices asked in increasing order).
    fn find(&mut self, v: usize) -> Option<usize> {
        let target = (self.to)(self.keys[v]);
        if self.last.is_none_or(|last| target < last) {
            self.at = self.keys.partition_point(|&k| k < target);
        }
        self.last = Some(target);
        while self.at < self.keys.len() && self.keys[self.at] < target {
            self.at += 1;
        }
        (self.keys.get(self.at) == Some(&target)).then_some(self.at)
    }
}

/// How far apart along feature `feature` (0-based: x, y, z first), in
/// sigmas, two points can be and still affect each other's output, in a
/// lattice of any dimension; a little more, for f32 rounding. `elevate`
/// maps feature i + 1 onto the unit column w = (1, …, 1, −(i + 1), 0, …) /
/// √((i + 1)(i + 2)) (i + 1 ones), scaled by `deviation`, so the feature's
/// difference between two points is w · (the difference of their elevated
/// positions) / deviation. A point lies in its simplex, whose vertices
/// differ by (d + 1) 1_S − |S| 1 for subsets S: along w it is at most
/// (d + 1) ‖w‖₁ / 2 from each vertex it splats onto or slices from. The
/// d + 1 blur passes move a value at most one step ±((d + 1) e_j − 1) along
/// each direction j: at most (d + 1) ‖w‖₁ along w. In all 2 (d + 1) ‖w‖₁,
/// and deviation = (d + 1) √(2/3): 2 ‖w‖₁ / √(2/3), whatever d is — 3.46 σ
/// for x, 4.00 for y, 4.24 for z. (The vertices a blur path passes through
/// exist, in the whole lattice, through points within the same bound.)
pub(crate) fn reach_along_in_sigmas(feature: usize) -> f64 {
    let i = (feature + 1) as f64;
    let l1 = 2.0 * i / (i * (i + 1.0)).sqrt();
    2.0 * l1 / (2.0f64 / 3.0).sqrt() * 1.01
}

/// A feature vector lifted onto the lattice's hyperplane (d + 1
/// coordinates summing to 0).
fn elevate<const D: usize, const D1: usize>(feature: &[f32; D]) -> [f32; D1] {
    // The blur's [1 2 1] passes make a Gaussian of deviation √(2/3)(d+1) in
    // lattice units: features in sigmas are scaled to it.
    let deviation = D1 as f32 * (2.0f32 / 3.0).sqrt();
    let mut elevated = [0.0f32; D1];
    let mut sum = 0.0f32;
    for i in (1..=D).rev() {
        let scaled = feature[i - 1] * deviation / ((i * (i + 1)) as f32).sqrt();
        elevated[i] = sum - i as f32 * scaled;
        sum += scaled;
    }
    elevated[0] = sum;
    elevated
}

/// Lifts a feature vector onto the lattice's hyperplane and finds the
/// simplex around it (the reference algorithm of Adams et al., in f32).
fn embed<const D: usize, const D1: usize>(feature: &[f32; D]) -> Simplex<D1> {
    let d = D as i32;
    let elevated = elevate::<D, D1>(feature);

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
            let (weights, sorted) = embed_and_sort::<6, 7>(&points);
            let unpacked = blur_and_slice(sorted, &steps, &weights, &points);
            let (low, high) = key_bounds::<6, 7>(&points);
            records.push(Packing::new(&low, &high).map(|p| p.key_bits + point_bits(3000) <= 64));
            let packed = filter::<6, 7>(&points);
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
        for (o, v) in filter::<6, 7>(&Arrays(&wide, &values)).iter().zip(&values) {
            assert!((0..3).all(|b| (o[b] - v[b]).abs() < 1e-3), "{o:?} vs {v:?}");
        }
    }

    #[test]
    fn no_points_make_no_lattice() {
        assert!(filter::<6, 7>(&Arrays(&[], &[])).is_empty());
        assert!(filter::<3, 4>(&Arrays(&[], &[])).is_empty());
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
        let out = filter::<3, 4>(&Arrays(&features, &values));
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
        let out = filter::<3, 4>(&Arrays(&features, &values));
        for (o, v) in out.iter().zip(&values) {
            for b in 0..3 {
                assert!((o[b] - v[b]).abs() < 1e-3, "{o:?} vs {v:?}");
            }
        }
    }
}
