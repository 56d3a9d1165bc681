//! Vertex keys: their bounds over a cloud, their packing into 64 bits by
//! remainder class, and the one-step neighbours a blur pass reads.

use super::*;

/// Bounds on every key coordinate of every point's simplex: a key
/// coordinate lies within 2.5(d + 1) of the lifted point's (the rounding to
/// the remainder-0 point, its correction onto the hyperplane, the canonical
/// simplex), so the lifted points' ranges, widened by 3(d + 1), hold them.
pub(super) fn key_bounds<const D: usize, const D1: usize>(
    points: &impl Points<D>,
) -> ([i32; D], [i32; D]) {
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

/// Keys packed into 64 bits. Every coordinate of a vertex of remainder class
/// c (the simplex's vertex c) is c modulo d + 1, so a key is its class and
/// the quotients m_k = (key_k − c)/(d + 1): the class in the top bits, then
/// each m_k less its field's origin, the first highest — about 14 bits fewer
/// than the coordinates for d = 6. Each field has room for one blur step
/// either way.
pub(super) struct Packing<const D: usize> {
    pub(super) origin: [i64; D],
    pub(super) shift: [u32; D],
    pub(super) class_shift: u32,
    pub(super) key_bits: u32,
}

/// A lattice step in packed form: what it adds to a key whose class stays
/// below d (`regular`: class + 1, the step's own coordinate's quotient − 1),
/// and to a key of class d (`wrap`: class back to 0, every other quotient
/// + 1), modulo 2⁶⁴.
#[derive(Clone, Copy)]
pub(super) struct PackedStep {
    pub(super) regular: u64,
    pub(super) wrap: u64,
    pub(super) class_shift: u32,
    pub(super) top_class: u64,
}

impl<const D: usize> Packing<D> {
    /// From bounds on the key coordinates; None when the key needs more
    /// than 64 bits.
    pub(super) fn new(low: &[i32; D], high: &[i32; D]) -> Option<Self> {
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
    pub(super) fn pack(&self, origin: &[i32; D]) -> u64 {
        let d1 = D as i64 + 1;
        (0..D).fold(0, |packed, k| {
            let quotient = (origin[k] as i64).div_euclid(d1);
            packed | ((quotient - self.origin[k]) as u64) << self.shift[k]
        })
    }

    /// The packed form of the lattice step along `direction` (its
    /// coordinate loses d, the others gain 1; direction d: all gain 1).
    pub(super) fn step(&self, direction: usize) -> PackedStep {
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

    /// Every point's weights and its vertices' packed keys sorted (with
    /// the point's number below each key, in records of type R, in the
    /// arena), in `buffers`. Vertex r + 1's key is vertex r's plus one
    /// regular step, so a point packs one key and adds six steps.
    pub(super) fn embed_and_sort<'b, R: Record, const D1: usize>(
        &self,
        points: &impl Points<D>,
        steps: &[PackedStep; D1],
        buffers: &'b mut Buffers,
    ) -> (&'b [[f32; D1]], Vertices<'b, u64>, &'b mut Arena) {
        let n = points.len();
        let point_bits = point_bits(n);
        let Buffers {
            weights,
            arena,
            vertex_of,
            keys,
        } = buffers;
        let weights = weights_of::<D1>(weights, n);
        let records = records::<R>(arena, n * D1);
        fill_runs_zip(BLOCK, D1, weights, records, |first, weights, records| {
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
        });
        sort_pairs(records, point_bits + self.key_bits);
        let class_shift = self.class_shift;
        let class = |key: u64| (key >> class_shift) as usize;
        let records = &*records;
        let vertices = Vertices::from_sorted(
            (n * D1, D1),
            |j| records[j].key(point_bits),
            |j| (records[j].point(point_bits) * D1 + class(records[j].key(point_bits))) as u32,
            class,
            (keys, vertex_of),
        );
        (weights, vertices, arena)
    }
}

/// Bits for the numbers of `points` points.
pub(super) fn point_bits(points: usize) -> u32 {
    usize::BITS - points.max(1).leading_zeros()
}

/// A vertex key that the blur steps from: a step moves every key of one
/// remainder class by the same amount, so it keeps their order, and the
/// move is found once per class.
pub(super) trait Key: Ord + Copy + Send + Sync {
    type Step: Copy + Send + Sync;
    /// The move of one step forward along `step` (`back`: one step back)
    /// for the keys of this key's class.
    fn mover(self, step: &Self::Step, back: bool) -> impl Fn(Self) -> Self + Copy;
}

impl<const D: usize> Key for [i32; D] {
    type Step = [i32; D];
    fn mover(self, step: &Self::Step, back: bool) -> impl Fn(Self) -> Self + Copy {
        let by = match back {
            false => *step,
            true => step.map(i32::wrapping_neg),
        };
        move |key: Self| std::array::from_fn(|k| key[k].wrapping_add(by[k]))
    }
}

impl Key for u64 {
    type Step = PackedStep;
    fn mover(self, step: &PackedStep, back: bool) -> impl Fn(Self) -> Self + Copy {
        let class = self >> step.class_shift;
        let by = match (back, class) {
            (false, c) if c < step.top_class => step.regular,
            (false, _) => step.wrap,
            (true, 0) => step.wrap.wrapping_neg(),
            (true, _) => step.regular.wrapping_neg(),
        };
        move |key: u64| key.wrapping_add(by)
    }
}
