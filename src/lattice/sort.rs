//! The (point, vertex) pairs sorted by vertex key — a radix sort of packed
//! records, or, for a cloud too wide to pack, of the keys themselves — and
//! the vertices they make.

use super::*;

/// The lattice's vertices: the distinct keys sorted by remainder class and
/// then by key (the classes' blocks one after another), where each class's
/// block starts (d + 2 bounds), and each pair's vertex (point i's vertex
/// r, of class r, is pair i·D1 + r), in a lattice's buffers.
pub(super) struct Vertices<'b, K> {
    pub(super) keys: &'b [K],
    pub(super) class_starts: Vec<usize>,
    pub(super) vertex_of: &'b [AtomicU32],
}

impl<'b, K: Copy + PartialEq + Send + Sync> Vertices<'b, K> {
    /// From the sorted sequence of each pair's key and number (sorted by
    /// class first: `class` gives a key's), in one pass over it, into
    /// `keys` and `vertex_of`: each block counts its new keys, then each
    /// block writes its keys and its pairs' vertex numbers, the blocks in
    /// parallel. Each pair number has exactly one vertex, so the numbers
    /// are stored through atomics, in any order to the same result.
    pub(super) fn from_sorted(
        (len, classes): (usize, usize),
        key: impl Fn(usize) -> K + Sync,
        pair: impl Fn(usize) -> u32 + Sync,
        class: impl Fn(K) -> usize,
        (keys, vertex_of): (&'b mut Vec<K>, &'b mut Vec<AtomicU32>),
    ) -> Self {
        let new_key = |j: usize| j == 0 || key(j) != key(j - 1);
        let counts: Vec<usize> = map_blocks(
            0..len,
            || (),
            |_, block| vec![block.filter(|&j| new_key(j)).count()],
        );
        let vertex_of = &*first_items(vertex_of, len, || AtomicU32::new(0));
        let keys: &mut [K] = match len {
            0 => &mut [],
            _ => first_items(keys, counts.iter().sum(), || key(0)),
        };
        let mut blocks = Vec::with_capacity(counts.len());
        let (mut rest, mut first_vertex) = (&mut keys[..], 0);
        for (b, &count) in counts.iter().enumerate() {
            let (own, tail) = rest.split_at_mut(count);
            blocks.push((b * BLOCK..((b + 1) * BLOCK).min(len), first_vertex, own));
            (rest, first_vertex) = (tail, first_vertex + count);
        }
        crate::parallel::each(blocks, |(block, first_vertex, own)| {
            // A block that starts inside a key's run continues the vertex
            // before it.
            let mut next = first_vertex;
            for j in block {
                if new_key(j) {
                    own[next - first_vertex] = key(j);
                    next += 1;
                }
                vertex_of[pair(j) as usize].store((next - 1) as u32, Relaxed);
            }
        });
        let keys = &*keys;
        let class_starts: Vec<usize> = (0..=classes)
            .map(|c| keys.partition_point(|&k| class(k) < c))
            .collect();
        Vertices {
            keys,
            class_starts,
            vertex_of,
        }
    }
}

/// The fallback for clouds too wide to pack: the weights, and the keys
/// themselves sorted by class, then key (into `keys`).
pub(super) fn embed_and_sort<'b, const D: usize, const D1: usize>(
    points: &impl Points<D>,
    (weights, vertex_of): (&'b mut Arena, &'b mut Vec<AtomicU32>),
    keys: &'b mut Vec<[i32; D]>,
) -> (&'b [[f32; D1]], Vertices<'b, [i32; D]>) {
    let weights = weights_of::<D1>(weights, points.len());
    fill_runs(BLOCK, weights, |first, weights| {
        for (i, w) in (first..).zip(weights) {
            *w = embed::<D, D1>(&points.feature(i)).weights;
        }
    });
    let mut pairs: Vec<(usize, [i32; D], u32)> = map_blocks(
        0..points.len(),
        || (),
        |_, block| {
            block
                .flat_map(|i| {
                    let keys = embed::<D, D1>(&points.feature(i)).keys::<D>();
                    (0..D1).map(move |r| (r, keys[r], (i * D1 + r) as u32))
                })
                .collect()
        },
    );
    crate::parallel::sort_unstable(&mut pairs);
    let vertices = Vertices::from_sorted(
        (pairs.len(), D1),
        |j| pairs[j].1,
        |j| pairs[j].2,
        |key| key[0].rem_euclid(D1 as i32) as usize,
        (keys, vertex_of),
    );
    (weights, vertices)
}

/// A sortable (key, point number) integer: the key above the number, so
/// records order by key, then by point.
pub(super) trait Record: bytemuck::Pod + Ord + Send + Sync {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_radix_sort_gives_the_standard_order() {
        // Distinct records below 2^high, spread over every bit or crowded
        // into a few buckets (the top bits all equal, or a bucket far
        // larger than the cache-sized split), in 64 and 128 bits.
        let mut rng = crate::rng::SplitMix64::new(23);
        for (count, high, crowd) in [
            (0, 20, 0),
            (1, 20, 0),
            (5_000, 6, 0),
            (5_000, 13, 0),
            (100_000, 40, 0),
            (100_000, 40, 30),
            (100_000, 59, 55),
            (100_000, 64, 0),
        ] {
            // Random records below 2^high, those from bit `crowd` up
            // cleared but for bit 0 of them, then made distinct.
            let below = |x: u64, bits: u32| x.checked_shr(64 - bits).unwrap_or(0);
            let mut items: Vec<u64> = (0..count)
                .map(|_| {
                    let x = below(rng.next_u64(), high);
                    match crowd {
                        0 => x,
                        c => below(x, c) | 1 << (high - 1),
                    }
                })
                .collect();
            items.sort_unstable();
            items.dedup();
            let mut shuffled = items.clone();
            for i in (1..shuffled.len()).rev() {
                shuffled.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
            }
            let mut wide: Vec<u128> = shuffled.iter().map(|&x| x as u128).collect();
            sort_pairs(&mut shuffled, high);
            assert_eq!(
                shuffled, items,
                "{count} below 2^{high}, crowded at {crowd}"
            );
            sort_pairs(&mut wide, high);
            assert!(wide.iter().zip(&items).all(|(&a, &b)| a == b as u128));
        }
    }
}
