//! Fixed-radius neighbourhoods S(i, r) of SPEC §2, built once per cloud.
//!
//! `S(i, r) = { j valid : d²(i, j) ≤ r²·(1 + 1e-9) }` with d² in f64 from the
//! f32 coordinates. Two indexes answer the same query behind [`NeighborIndex`]:
//! a uniform grid of sorted cells (the default: fixed-radius queries on
//! surface-like clouds touch few cells, and the neighbours come out in one
//! fixed order, so sums are the same on every target) and kiddo's k-d tree.
//! Both find candidates with a slightly enlarged bound and decide membership
//! with the exact f64 test, so they return the same sets.

use crate::cloud::is_valid_position;

/// One member of a neighbourhood: its point index and squared distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Index of the point in the cloud.
    pub index: u32,
    /// Squared distance to the query point (f64 from the f32 coordinates).
    pub d2: f64,
}

/// The inclusive squared bound of SPEC §2 for radius `r`.
#[inline]
pub fn squared_bound(r: f64) -> f64 {
    r * r * (1.0 + 1e-9)
}

/// Squared distance as SPEC §2 and the reference compute it.
#[inline]
pub fn squared_distance(a: &[f32; 3], b: &[f32; 3]) -> f64 {
    let dx = a[0] as f64 - b[0] as f64;
    let dy = a[1] as f64 - b[1] as f64;
    let dz = a[2] as f64 - b[2] as f64;
    (dx * dx + dy * dy) + dz * dz
}

/// Which spatial structure answers the queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IndexKind {
    /// Uniform grid of sorted cells (default; faster for fixed radii).
    #[default]
    Grid,
    /// kiddo's immutable k-d tree.
    KdTree,
}

/// A spatial index over the valid points of one cloud.
pub struct NeighborIndex {
    positions: Vec<[f32; 3]>,
    inner: Inner,
}

enum Inner {
    Grid(Grid),
    KdTree {
        tree: kiddo::ImmutableKdTree<f32, 3>,
        valid: Vec<u32>,
    },
}

impl NeighborIndex {
    /// Builds the index; `cell_hint` is the largest radius that will be asked
    /// (the grid's cell size), ignored by the k-d tree.
    pub fn build(positions: &[[f32; 3]], kind: IndexKind, cell_hint: f64) -> Self {
        let inner = match kind {
            IndexKind::Grid => Inner::Grid(Grid::build(positions, cell_hint)),
            IndexKind::KdTree => {
                let valid: Vec<u32> = (0..positions.len() as u32)
                    .filter(|&i| is_valid_position(&positions[i as usize]))
                    .collect();
                let points: Vec<[f32; 3]> = valid.iter().map(|&i| positions[i as usize]).collect();
                // kiddo refuses only an empty slice; an empty cloud has no queries.
                let tree = kiddo::ImmutableKdTree::new_from_slice(if points.is_empty() {
                    &[[0.0; 3]]
                } else {
                    &points
                })
                .expect("a non-empty slice always builds");
                Inner::KdTree { tree, valid }
            }
        };
        NeighborIndex {
            positions: positions.to_vec(),
            inner,
        }
    }

    /// The positions the index was built over.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// Fills `out` with S(center, r); `center` must be a valid point.
    pub fn within(&self, center: usize, r: f64, out: &mut Vec<Neighbor>) {
        out.clear();
        let p = self.positions[center];
        let bound = squared_bound(r);
        match &self.inner {
            Inner::Grid(grid) => grid.within(&p, r, bound, out),
            Inner::KdTree { tree, valid } => {
                if valid.is_empty() {
                    return;
                }
                // Enlarged f32 bound for candidates; the f64 test decides.
                let coarse = (bound * (1.0 + 1e-5)) as f32;
                tree.query(&p)
                    .within::<kiddo::SquaredEuclidean<f32>>(coarse)
                    .unsorted()
                    .visit(|item| {
                        let index = valid[item.item as usize];
                        let d2 = squared_distance(&p, &self.positions[index as usize]);
                        if d2 <= bound {
                            out.push(Neighbor { index, d2 });
                        }
                    });
            }
        }
    }
}

/// Points sorted by cell (z, y, x); each cell a contiguous run in index order.
struct Grid {
    origin: [f64; 3],
    cell: f64,
    dims: [i64; 3],
    /// Sorted keys of the occupied cells and where each starts in `points`.
    cell_keys: Vec<u64>,
    cell_starts: Vec<u32>,
    /// For each row (cz, cy), the index of its first cell: the rows' cells
    /// without a search over all keys (None when the rows would not fit).
    row_first: Option<Vec<u32>>,
    /// Valid points in cell order: original index and position (widened to
    /// f64 once, exactly, so the distance loop does no conversions).
    order: Vec<u32>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
}

thread_local! {
    /// Squared distances of one row run, reused by the queries of a thread.
    static RUN_D2: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

const AXIS_BITS: u32 = 21;
const AXIS_CELLS: i64 = 1 << AXIS_BITS;

impl Grid {
    fn build(positions: &[[f32; 3]], cell_hint: f64) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in positions.iter().filter(|p| is_valid_position(p)) {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a] as f64);
                hi[a] = hi[a].max(p[a] as f64);
            }
        }
        if lo[0] > hi[0] {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
        // Keep every axis within AXIS_CELLS so a key fits in 63 bits.
        let min_cell = extent / (AXIS_CELLS - 2) as f64;
        let cell = if cell_hint.is_finite() && cell_hint > min_cell {
            cell_hint
        } else {
            min_cell.max(1e-6)
        };
        let dims = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / cell) as i64 + 1);
        let cell_of = |p: &[f32; 3]| -> u64 {
            let c = [0, 1, 2]
                .map(|a| (((p[a] as f64 - lo[a]) / cell) as i64).clamp(0, dims[a] - 1) as u64);
            (c[2] << (2 * AXIS_BITS)) | (c[1] << AXIS_BITS) | c[0]
        };
        let mut keyed: Vec<(u64, u32)> = (0..positions.len() as u32)
            .filter(|&i| is_valid_position(&positions[i as usize]))
            .map(|i| (cell_of(&positions[i as usize]), i))
            .collect();
        keyed.sort_unstable();
        let mut cell_keys = Vec::new();
        let mut cell_starts = Vec::new();
        for (k, &(key, _)) in keyed.iter().enumerate() {
            if cell_keys.last() != Some(&key) {
                cell_keys.push(key);
                cell_starts.push(k as u32);
            }
        }
        cell_starts.push(keyed.len() as u32);
        let order: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
        let axis = |a: usize| {
            order
                .iter()
                .map(|&i| positions[i as usize][a] as f64)
                .collect::<Vec<f64>>()
        };
        let (xs, ys, zs) = (axis(0), axis(1), axis(2));
        let rows = dims[1] * dims[2];
        let row_first = (rows <= 1 << 24).then(|| {
            let row_of = |key: u64| {
                ((key >> (2 * AXIS_BITS)) as i64 * dims[1]
                    + ((key >> AXIS_BITS) & (AXIS_CELLS as u64 - 1)) as i64)
                    as usize
            };
            let mut first = vec![0u32; rows as usize + 1];
            for &key in &cell_keys {
                first[row_of(key) + 1] += 1;
            }
            for r in 1..first.len() {
                first[r] += first[r - 1];
            }
            first
        });
        Grid {
            origin: lo,
            cell,
            dims,
            cell_keys,
            cell_starts,
            row_first,
            order,
            xs,
            ys,
            zs,
        }
    }

    fn within(&self, p: &[f32; 3], r: f64, bound: f64, out: &mut Vec<Neighbor>) {
        // Cell ranges widened by a hair so rounding never drops a boundary cell.
        let span = |a: usize| {
            let lo = ((p[a] as f64 - r - self.origin[a]) / self.cell - 1e-9).floor() as i64;
            let hi = ((p[a] as f64 + r - self.origin[a]) / self.cell + 1e-9).floor() as i64;
            (lo.max(0), hi.min(self.dims[a] - 1))
        };
        let (x0, x1) = span(0);
        let (y0, y1) = span(1);
        let (z0, z1) = span(2);
        if x0 > x1 || y0 > y1 || z0 > z1 {
            return;
        }
        for cz in z0..=z1 {
            for cy in y0..=y1 {
                // The cells x0..=x1 of a row are consecutive keys, so their
                // points are one contiguous run of the sorted points.
                let row = ((cz as u64) << (2 * AXIS_BITS)) | ((cy as u64) << AXIS_BITS);
                let (lo, hi) = match &self.row_first {
                    Some(f) => {
                        let r = (cz * self.dims[1] + cy) as usize;
                        (f[r] as usize, f[r + 1] as usize)
                    }
                    None => (0, self.cell_keys.len()),
                };
                let cells = &self.cell_keys[lo..hi];
                let first = lo + cells.partition_point(|&k| k < row | x0 as u64);
                let last = lo + cells.partition_point(|&k| k <= row | x1 as u64);
                let (s, e) = (
                    self.cell_starts[first] as usize,
                    self.cell_starts[last] as usize,
                );
                // Distances of the whole run first (a loop that vectorizes),
                // then the members kept in place.
                let q = p.map(f64::from);
                RUN_D2.with_borrow_mut(|d2| {
                    d2.clear();
                    d2.extend((s..e).map(|k| {
                        let (dx, dy, dz) =
                            (self.xs[k] - q[0], self.ys[k] - q[1], self.zs[k] - q[2]);
                        (dx * dx + dy * dy) + dz * dz
                    }));
                    for (&d2, &index) in d2.iter().zip(&self.order[s..e]) {
                        if d2 <= bound {
                            out.push(Neighbor { index, d2 });
                        }
                    }
                });
            }
        }
    }
}

/// S(center, r) by scanning every point: the reference the indexes are tested against.
pub fn brute_force_within(positions: &[[f32; 3]], center: usize, r: f64) -> Vec<Neighbor> {
    let p = positions[center];
    let bound = squared_bound(r);
    (0..positions.len())
        .filter(|&j| is_valid_position(&positions[j]))
        .map(|j| Neighbor {
            index: j as u32,
            d2: squared_distance(&p, &positions[j]),
        })
        .filter(|n| n.d2 <= bound)
        .collect()
}
