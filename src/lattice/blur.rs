//! Splat, blur and slice over the sorted vertices.
//!
//! The vertices are numbered by remainder class, each class a block. A
//! lattice step takes a vertex of class c to class c + 1 (mod d + 1), so a
//! blur pass reads, for class c, only classes c − 1, c and c + 1: the
//! classes are blurred one after another into spare blocks, each copied
//! into place once no class still to blur reads its old values. That needs
//! three spare blocks, not a second grid: a lower peak for a little time,
//! the copies back costing most where the lattice is smallest.

use std::ops::Range;

use super::*;

/// Splat, blur and slice over the sorted vertices, the grid in `arena`:
/// point i's value, made by `emit` from its (r, g, b), into `out[i]`.
/// Gives the number of vertices.
pub(super) fn blur_and_slice<K: Key, T: Send, const D: usize, const D1: usize>(
    vertices: Vertices<K>,
    steps: &[K::Step; D1],
    (weights, points): (&[[f32; D1]], &impl Points<D>),
    side: f32,
    arena: &mut Arena,
    (out, emit): (&mut [T], impl Fn([f32; 3]) -> T + Sync),
) -> usize {
    let Vertices {
        keys,
        class_starts,
        vertex_of,
    } = vertices;
    let class_range = |c: usize| class_starts[c]..class_starts[c + 1];
    let longest = (0..D1).map(|c| class_range(c).len()).max().unwrap_or(0);
    // One row more than the vertices: a missing neighbour's, always zero.
    let (grid, spare) = grid_and_spares(arena, keys.len() + 1, longest);
    let vertex = |pair: usize| vertex_of[pair].load(Relaxed) as usize;

    // Splat: homogeneous values (r, g, b, 1) with the barycentric weights,
    // point after point onto its d + 1 vertices — each vertex's sum in
    // point order, the points' weights and values read in order.
    for (i, point_weights) in weights.iter().enumerate() {
        let [red, green, blue] = points.value(i);
        for (r, &w) in point_weights.iter().enumerate() {
            let sum = &mut grid[vertex(i * D1 + r)];
            sum[0] += w * red;
            sum[1] += w * green;
            sum[2] += w * blue;
            sum[3] += w;
        }
    }

    // Blur: class 0 is held until class d has read it, class c − 1 until
    // class c has.
    let [first, mut pending, mut free] = spare;
    for step in steps {
        let blur = |grid: &[Homogeneous], class: usize, block: &mut [Homogeneous]| {
            let range = class_range(class);
            let neighbours = [
                class_range((class + 1) % D1),
                class_range((class + D1 - 1) % D1),
            ];
            let out = &mut block[..range.len()];
            blur_class(grid, keys, (range, neighbours), step, side, out);
        };
        let put_back = |grid: &mut [Homogeneous], class: usize, block: &[Homogeneous]| {
            let range = class_range(class);
            grid[range.clone()].copy_from_slice(&block[..range.len()]);
        };
        blur(grid, 0, first);
        blur(grid, 1, pending);
        for class in 2..D1 {
            blur(grid, class, free);
            put_back(grid, class - 1, pending);
            std::mem::swap(&mut pending, &mut free);
        }
        put_back(grid, D1 - 1, pending);
        put_back(grid, 0, first);
    }

    // Slice with the splat's weights, normalized by the homogeneous weight.
    let grid = &*grid;
    fill_runs(BLOCK, out, |start, out| {
        for (i, o) in (start..).zip(out) {
            let mut acc = [0.0f32; 4];
            for (r, &w) in weights[i].iter().enumerate() {
                let v = grid[vertex(i * D1 + r)];
                for (a, x) in acc.iter_mut().zip(v) {
                    *a += w * x;
                }
            }
            *o = emit([acc[0] / acc[3], acc[1] / acc[3], acc[2] / acc[3]]);
        }
    });
    keys.len()
}

/// The vertices `own` (one class) blurred along `step` into `out`:
/// [a, 1 − 2a, a] over each vertex and its neighbours a step ahead (in the
/// class `ahead`) and a step behind (in `behind`); a missing neighbour reads
/// the grid's last row, which is zero.
fn blur_class<K: Key>(
    grid: &[Homogeneous],
    keys: &[K],
    (own, [ahead, behind]): (Range<usize>, [Range<usize>; 2]),
    step: &K::Step,
    side: f32,
    out: &mut [Homogeneous],
) {
    let centre = 1.0 - 2.0 * side;
    let zero_row = (grid.len() - 1) as u32;
    fill_runs(BLOCK, out, |first, out| {
        let run = own.start + first..own.start + first + out.len();
        let own_keys = &keys[run.clone()];
        let mut found = [[0u32; BLOCK]; 2];
        let [forward, backward] = found.each_mut().map(|f| &mut f[..own_keys.len()]);
        let class = keys[own.start];
        let ahead_of = class.mover(step, false);
        merge_neighbours(own_keys, keys, ahead.clone(), ahead_of, zero_row, forward);
        let behind_of = class.mover(step, true);
        merge_neighbours(
            own_keys,
            keys,
            behind.clone(),
            behind_of,
            zero_row,
            backward,
        );
        for ((v, o), (&a, &b)) in run.zip(out).zip(forward.iter().zip(backward.iter())) {
            let (x, y, z) = (grid[v], grid[a as usize], grid[b as usize]);
            *o = std::array::from_fn(|k| centre * x[k] + side * y[k] + side * z[k]);
        }
    });
}

/// Where each of `own`'s keys, moved by `to`, is among the sorted keys of
/// the class `other` (as an index into `keys`), or `missing`. `to` keeps
/// the keys' order, so this is a merge of two sorted sequences, in which
/// the comparisons only choose which side moves on: no branch to
/// mispredict. Two halves of `own` are merged in step, so that the two
/// chains of loads overlap (four halves gain nothing more).
fn merge_neighbours<K: Key>(
    own: &[K],
    keys: &[K],
    other: Range<usize>,
    to: impl Fn(K) -> K + Copy,
    missing: u32,
    found: &mut [u32],
) {
    const LANES: usize = 2;
    let (offset, other) = (other.start, &keys[other]);
    let n = own.len();
    let found = &mut found[..n];
    found.fill(missing);
    let ends: [usize; LANES] = std::array::from_fn(|l| (l + 1) * n / LANES);
    let mut i: [usize; LANES] = std::array::from_fn(|l| l * n / LANES);
    let mut j: [usize; LANES] = std::array::from_fn(|l| match own.get(i[l]) {
        Some(&first) => other.partition_point(|&k| k < to(first)),
        None => other.len(),
    });
    let mut step = |i: &mut usize, j: &mut usize| {
        let (target, key) = (to(own[*i]), other[*j]);
        // Written at every step, and last at the one that moves past i.
        found[*i] = if key == target {
            (offset + *j) as u32
        } else {
            missing
        };
        *i += usize::from(target <= key);
        *j += usize::from(key <= target);
    };
    while (0..LANES).all(|l| i[l] < ends[l] && j[l] < other.len()) {
        for l in 0..LANES {
            step(&mut i[l], &mut j[l]);
        }
    }
    for l in 0..LANES {
        while i[l] < ends[l] && j[l] < other.len() {
            step(&mut i[l], &mut j[l]);
        }
    }
}
