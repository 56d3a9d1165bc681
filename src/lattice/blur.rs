//! Splat, blur and slice over the sorted vertices.

use super::*;

/// Splat, blur and slice over the sorted vertices.
pub(super) fn blur_and_slice<K: Key, const D: usize, const D1: usize>(
    sorted: SortedPairs<K>,
    steps: &[K::Step; D1],
    weights: &[[f32; D1]],
    points: &impl Points<D>,
    side: f32,
) -> Filtered {
    let (n, vertices) = (weights.len(), sorted.keys.len());

    let vertex_of = sorted.vertex_of();
    let SortedPairs {
        keys,
        starts,
        pairs,
    } = sorted;
    drop((starts, pairs));

    // Splat: homogeneous values (r, g, b, 1) with the barycentric weights,
    // point after point onto its d + 1 vertices — each vertex's sum in
    // point order, the points' weights and values read in order.
    let mut grid = vec![[0.0f32; 4]; vertices];
    for (i, point_weights) in weights.iter().enumerate() {
        let [red, green, blue] = points.value(i);
        for (r, &w) in point_weights.iter().enumerate() {
            let sum = &mut grid[vertex_of[i * D1 + r].load(Relaxed) as usize];
            sum[0] += w * red;
            sum[1] += w * green;
            sum[2] += w * blue;
            sum[3] += w;
        }
    }

    // Blur: [a, 1 − 2a, a] along each lattice direction; a missing
    // neighbour is 0.
    let centre = 1.0 - 2.0 * side;
    let mut blurred = vec![[0.0f32; 4]; vertices];
    for &step in steps {
        let previous = &grid;
        fill_runs(BLOCK, &mut blurred, |first, out| {
            let mut ahead = Walk::new(&keys, |key: K| key.plus(&step));
            let mut behind = Walk::new(&keys, |key: K| key.minus(&step));
            for (v, o) in (first..).zip(out.iter_mut()) {
                *o = previous[v].map(|x| centre * x);
                for u in [ahead.find(v), behind.find(v)].into_iter().flatten() {
                    for (o, x) in o.iter_mut().zip(previous[u]) {
                        *o += side * x;
                    }
                }
            }
        });
        std::mem::swap(&mut grid, &mut blurred);
    }

    // Slice with the splat's weights, normalized by the homogeneous weight.
    let values = map_blocks(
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
    );
    Filtered { values, vertices }
}

/// The neighbours of consecutive vertices along one step, found by walking
/// the sorted keys: the stepped key grows with the key (within a remainder
/// class, for packed keys), so the walk moves forward, and seeks again
/// where the stepped keys start over (at a class boundary).
pub(super) struct Walk<'a, K, F> {
    pub(super) keys: &'a [K],
    pub(super) to: F,
    pub(super) at: usize,
    pub(super) last: Option<K>,
}

impl<'a, K: Key, F: Fn(K) -> K> Walk<'a, K, F> {
    pub(super) fn new(keys: &'a [K], to: F) -> Self {
        Walk {
            keys,
            to,
            at: 0,
            last: None,
        }
    }

    /// The neighbour of vertex v (vertices asked in increasing order).
    pub(super) fn find(&mut self, v: usize) -> Option<usize> {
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
