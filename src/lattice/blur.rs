//! Splat, blur and slice over the sorted vertices.
//!
//! The vertices are numbered by remainder class, each class a block. A
//! lattice step takes a vertex of class c to class c + 1 (mod d + 1), so a
//! blur pass reads, for class c, only classes c − 1, c and c + 1: the
//! classes are blurred one after another into spare blocks, each copied
//! into place once no class still to blur reads its old values. That needs
//! three spare blocks, not a second grid (measured on the 640×480 frame:
//! the peak at r = 0.05 100 → 82 MB, for 0.95–0.99× the speed, the copies
//! back costing most where the lattice is smallest).

use std::ops::Range;

use super::*;

/// Homogeneous values (r, g, b, weight) at one vertex.
type Homogeneous = [f32; 4];

/// Splat, blur and slice over the sorted vertices.
pub(super) fn blur_and_slice<K: Key, const D: usize, const D1: usize>(
    vertices: Vertices<K>,
    steps: &[K::Step; D1],
    weights: &[[f32; D1]],
    points: &impl Points<D>,
    side: f32,
) -> Filtered {
    let n = weights.len();
    let Vertices {
        keys,
        class_starts,
        vertex_of,
    } = vertices;
    let class_range = |c: usize| class_starts[c]..class_starts[c + 1];
    let longest = (0..D1).map(|c| class_range(c).len()).max().unwrap_or(0);
    let mut grid = vec![[0.0f32; 4]; keys.len()];

    // Splat: homogeneous values (r, g, b, 1) with the barycentric weights,
    // point after point onto its d + 1 vertices — each vertex's sum in
    // point order, the points' weights and values read in order.
    for (i, point_weights) in weights.iter().enumerate() {
        let [red, green, blue] = points.value(i);
        for (r, &w) in point_weights.iter().enumerate() {
            let sum = &mut grid[vertex_of[i * D1 + r] as usize];
            sum[0] += w * red;
            sum[1] += w * green;
            sum[2] += w * blue;
            sum[3] += w;
        }
    }

    // Blur: class 0 is held until class d has read it, class c − 1 until
    // class c has.
    let mut spare: Vec<Vec<Homogeneous>> = Vec::with_capacity(3);
    for step in steps {
        let blur = |grid: &[Homogeneous], class: usize, spare: &mut Vec<Vec<Homogeneous>>| {
            let mut block = spare.pop().unwrap_or_else(|| vec![[0.0; 4]; longest]);
            let range = class_range(class);
            let neighbours = [
                class_range((class + 1) % D1),
                class_range((class + D1 - 1) % D1),
            ];
            let out = &mut block[..range.len()];
            blur_class(grid, &keys, (range, neighbours), step, side, out);
            block
        };
        let put_back = |grid: &mut [Homogeneous], class: usize, block: &[Homogeneous]| {
            let range = class_range(class);
            grid[range.clone()].copy_from_slice(&block[..range.len()]);
        };
        let first = blur(&grid, 0, &mut spare);
        let mut pending = blur(&grid, 1, &mut spare);
        for class in 2..D1 {
            let blurred = blur(&grid, class, &mut spare);
            let done = std::mem::replace(&mut pending, blurred);
            put_back(&mut grid, class - 1, &done);
            spare.push(done);
        }
        for (class, done) in [(D1 - 1, pending), (0, first)] {
            put_back(&mut grid, class, &done);
            spare.push(done);
        }
    }
    let count = keys.len();
    drop((spare, keys));

    // Slice with the splat's weights, normalized by the homogeneous weight.
    let values = map_blocks(
        0..n,
        || (),
        |_, block| {
            block
                .map(|i| {
                    let mut acc = [0.0f32; 4];
                    for (r, &w) in weights[i].iter().enumerate() {
                        let v = grid[vertex_of[i * D1 + r] as usize];
                        for (a, x) in acc.iter_mut().zip(v) {
                            *a += w * x;
                        }
                    }
                    [acc[0] / acc[3], acc[1] / acc[3], acc[2] / acc[3]]
                })
                .collect()
        },
    );
    Filtered {
        values,
        vertices: count,
    }
}

/// The vertices `own` (one class) blurred along `step` into `out`:
/// [a, 1 − 2a, a] over each vertex and its neighbours a step ahead (in the
/// class `ahead`) and a step behind (in `behind`); a missing neighbour is 0.
fn blur_class<K: Key>(
    grid: &[Homogeneous],
    keys: &[K],
    (own, [ahead, behind]): (Range<usize>, [Range<usize>; 2]),
    step: &K::Step,
    side: f32,
    out: &mut [Homogeneous],
) {
    let centre = 1.0 - 2.0 * side;
    fill_runs(BLOCK, out, |first, out| {
        let mut forward = Walk::new(&keys[ahead.clone()], |key: K| key.plus(step));
        let mut backward = Walk::new(&keys[behind.clone()], |key: K| key.minus(step));
        for (v, o) in (own.start + first..).zip(out.iter_mut()) {
            *o = grid[v].map(|x| centre * x);
            let found = [
                forward.find(keys[v]).map(|u| ahead.start + u),
                backward.find(keys[v]).map(|u| behind.start + u),
            ];
            for u in found.into_iter().flatten() {
                for (o, x) in o.iter_mut().zip(grid[u]) {
                    *o += side * x;
                }
            }
        }
    });
}

/// The neighbours, among one class's sorted keys, of consecutive keys of
/// the class before or after it along one step, found by walking: the
/// stepped key grows with the key, so the walk moves forward.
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

    /// Where `key`'s neighbour is, if it is (keys asked in increasing order).
    fn find(&mut self, key: K) -> Option<usize> {
        let target = (self.to)(key);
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
