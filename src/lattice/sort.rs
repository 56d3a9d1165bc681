//! The (point, vertex) pairs sorted by vertex key: a radix sort of packed
//! records, or, for a cloud too wide to pack, of the keys themselves.

use super::*;

/// The pairs sorted by key: the distinct keys in order, where each one's
/// pairs start, and each pair's number (point i's vertex r is i·D1 + r), the
/// pairs of one key in point order.
pub(super) struct SortedPairs<K> {
    pub(super) keys: Vec<K>,
    pub(super) starts: Vec<u32>,
    pub(super) pairs: Vec<u32>,
}

impl<K: Copy + PartialEq + Send + Sync> SortedPairs<K> {
    /// From the sorted sequence of each pair's key and number, block by
    /// block in parallel.
    pub(super) fn from_sorted(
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

    /// The vertex of each pair number (made after the sorted records are
    /// gone, to lower the peak). Each pair number has exactly one vertex,
    /// so the numbers are stored through atomics, block by block in
    /// parallel, in any order to the same result.
    pub(super) fn vertex_of(&self) -> Vec<AtomicU32> {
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
pub(super) fn embed_and_sort<const D: usize, const D1: usize>(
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

/// A sortable (key, point number) integer: the key above the number, so
/// records order by key, then by point.
pub(super) trait Record: Copy + Ord + Send + Sync + Default {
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
pub(super) fn sort_pairs<R: Record>(items: &mut [R], high: u32) {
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
