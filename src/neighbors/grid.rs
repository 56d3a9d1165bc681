//! The default index: a uniform grid of sorted cells, r/2 wide, whose
//! rows are trimmed to the query sphere's chord, so that fixed-radius
//! queries on surface-like clouds touch few candidates and return them in
//! one fixed order.

use std::ops::Range;

use super::neighborhood::{Neighborhood, squared_bound};
use crate::cloud::is_valid_position;

/// Points sorted by cell (z, y, x); each cell a contiguous run in index order.
///
/// Cells are r/2 wide, so a query reaches five rows of cells (cy, cz) per
/// axis, and in each row only the cells within the sphere's chord at that
/// row's distance: about 0.6 times the candidates of 3×3×3 cells of size r
/// on surface-like clouds. Each row keeps a dense table of where its cells
/// start, so a row's candidates are found in O(1) once the row is found —
/// unless its occupied cells are few for its span (a surface that folds back
/// along x: a 10-million-point sheet had rows of thousands of cells with a
/// few occupied), then it lists its occupied cells, found by binary search,
/// so that the tables stay within a few entries per point.
pub(super) struct Grid {
    origin: [f64; 3],
    cell: f64,
    /// 1 / cell.
    inverse_cell: f64,
    dims: [i64; 3],
    /// Per row `cz·dims[1] + cy`: its first occupied cx and the offset of its
    /// table in `row_starts` (an empty row has no table).
    rows: Rows,
    /// Whether any row lists its cells.
    has_listed_rows: bool,
    /// For a dense row with cells cx_min..=cx_max, entry j is where the
    /// points of cells ≥ cx_min + j start in the sorted order (cx_max −
    /// cx_min + 2 entries, the last one the row's end). A listed row of m
    /// occupied cells has m + 1 entries (each cell's start, then the row's
    /// end) followed by the m cells' cx.
    row_starts: Vec<u32>,
    /// Valid points in cell order: original index, position (widened to
    /// f64 once, exactly, so the distance loop does no conversions) and levels.
    order: Vec<u32>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    bands: [Vec<u8>; 3],
}

/// The rows' tables: one slot per row while there are few rows, else the
/// occupied rows only, found by binary search (a stray point far from the
/// rest makes the rows of fine cells number in the billions).
pub(super) enum Rows {
    Dense(Vec<RowTable>),
    Sparse {
        ids: Vec<u64>,
        tables: Vec<RowTable>,
    },
}

impl Rows {
    #[inline]
    fn get(&self, row: u64) -> RowTable {
        match self {
            Rows::Dense(tables) => tables[row as usize],
            Rows::Sparse { ids, tables } => ids
                .binary_search(&row)
                .map_or(RowTable::default(), |k| tables[k]),
        }
    }
}

#[derive(Clone, Copy, Default)]
pub(super) struct RowTable {
    offset: u32,
    /// The first cell of a dense table; for a listed row, the cells it lists.
    cx_min: u32,
    /// Cells cx_min.. a dense table spans; 0 for a listed row, and for an
    /// empty one (whose `cx_min` is 0), so that the dense path tests one field.
    width: u32,
}

impl RowTable {
    /// A row of cells cx_min..cx_min + span with `occupied` of them
    /// occupied: listed when a dense table would take more than twice the
    /// entries of the list.
    fn for_row(offset: usize, cx_min: u32, span: u32, occupied: u32) -> Self {
        let listed = span as u64 + 1 > 2 * (2 * occupied as u64 + 1);
        RowTable {
            offset: offset as u32,
            cx_min: if listed { occupied } else { cx_min },
            width: if listed { 0 } else { span },
        }
    }

    /// The number of cells a listed row lists (0 for a dense or empty row).
    fn listed(&self) -> usize {
        match self.width {
            0 => self.cx_min as usize,
            _ => 0,
        }
    }

    /// Entries of `row_starts` the table takes.
    fn entries(&self) -> usize {
        match self.listed() {
            0 => self.width as usize + 1,
            m => 2 * m + 1,
        }
    }
}

thread_local! {
    /// The row runs of one query, reused by the queries of a thread.
    static RUNS: std::cell::RefCell<Vec<Range<u32>>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Cells per query radius along an axis.
pub(super) const CELLS_PER_RADIUS: f64 = 2.0;

/// Occupied cells queried to estimate a run's work.
pub(super) const SAMPLED_CELLS: usize = 4096;

/// The distance from `q` to the interval [lo, hi] (0 inside it).
#[inline]
pub(super) fn gap(q: f64, lo: f64, hi: f64) -> f64 {
    (lo - q).max(q - hi).max(0.0)
}

impl Grid {
    pub(super) fn build(positions: &[[f32; 3]], colors: &[[u8; 3]], radius_hint: f64) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let valid: Vec<u32> = (0..positions.len() as u32)
            .filter(|&i| is_valid_position(&positions[i as usize]))
            .collect();
        for &i in &valid {
            let p = positions[i as usize];
            for a in 0..3 {
                lo[a] = lo[a].min(p[a] as f64);
                hi[a] = hi[a].max(p[a] as f64);
            }
        }
        if valid.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
        let hint = radius_hint / CELLS_PER_RADIUS;
        // Tables stay proportional to the cloud: the row tables take at most
        // six entries per point (a dense row at most 4m + 2 for m occupied
        // cells, a listed one 2m + 1), within this budget, which also bounds
        // the counting sort and the one-slot-per-row index (else rows are
        // found by binary search). Were a table ever over it, the cell would
        // be doubled until it fits.
        let budget = 8 * valid.len() + (1 << 16);
        let mut cell = if hint.is_finite() && hint > 0.0 {
            hint
        } else {
            1.0
        };
        // Every axis within 2^30 cells, so cells fit a u32 and rows a u64.
        cell = cell.max(extent / (1u64 << 30) as f64).max(1e-9);
        loop {
            let dims = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / cell) as i64 + 1);
            if let Some(grid) = Self::try_build(positions, colors, &valid, lo, cell, dims, budget) {
                return grid;
            }
            cell *= 2.0;
        }
    }

    /// The grid with this cell size, or None when its row tables would
    /// exceed `budget` entries.
    fn try_build(
        positions: &[[f32; 3]],
        colors: &[[u8; 3]],
        valid: &[u32],
        origin: [f64; 3],
        cell: f64,
        dims: [i64; 3],
        budget: usize,
    ) -> Option<Self> {
        let inverse_cell = 1.0 / cell;
        let cell_of = |p: &[f32; 3]| -> [i64; 3] {
            [0, 1, 2]
                .map(|a| (((p[a] as f64 - origin[a]) * inverse_cell) as i64).clamp(0, dims[a] - 1))
        };
        // (row, cx, index), in index order.
        let keyed: Vec<(u64, u32, u32)> = valid
            .iter()
            .map(|&i| {
                let c = cell_of(&positions[i as usize]);
                ((c[2] * dims[1] + c[1]) as u64, c[0] as u32, i)
            })
            .collect();
        let rows_in_grid = (dims[1] * dims[2]) as usize;
        let keyed = sort_by_cell(keyed, rows_in_grid, dims[0] as usize, budget);
        // One slot per row (12 bytes) while there are at most as many rows
        // as the budget: the rows of a frame's fine cells outnumber its
        // points several times, and a slot is found without a search.
        let one_slot_per_row = rows_in_grid <= budget;
        let mut dense = one_slot_per_row.then(|| vec![RowTable::default(); rows_in_grid]);
        let (mut ids, mut tables) = (Vec::new(), Vec::new());
        let mut row_starts: Vec<u32> = Vec::new();
        let mut has_listed_rows = false;
        let mut k = 0;
        while k < keyed.len() {
            let row = keyed[k].0;
            let end = k + keyed[k..].partition_point(|e| e.0 == row);
            let (cx_min, cx_max) = (keyed[k].1, keyed[end - 1].1);
            let width = cx_max - cx_min + 1;
            let occupied = 1 + keyed[k..end]
                .windows(2)
                .filter(|w| w[0].1 != w[1].1)
                .count();
            let table = RowTable::for_row(row_starts.len(), cx_min, width, occupied as u32);
            if row_starts.len() + table.entries() > budget {
                return None;
            }
            match &mut dense {
                Some(rows) => rows[row as usize] = table,
                None => {
                    ids.push(row);
                    tables.push(table);
                }
            }
            has_listed_rows |= table.listed() > 0;
            if table.listed() == 0 {
                let mut j = k;
                for cx in cx_min..=cx_max {
                    while j < end && keyed[j].1 < cx {
                        j += 1;
                    }
                    row_starts.push(j as u32);
                }
                row_starts.push(end as u32);
            } else {
                let firsts = (k..end).filter(|&j| j == k || keyed[j - 1].1 != keyed[j].1);
                row_starts.extend(firsts.clone().map(|j| j as u32));
                row_starts.push(end as u32);
                row_starts.extend(firsts.map(|j| keyed[j].1));
            }
            k = end;
        }
        let order: Vec<u32> = keyed.iter().map(|e| e.2).collect();
        drop(keyed);
        let axis = |a: usize| -> Vec<f64> {
            order
                .iter()
                .map(|&i| positions[i as usize][a] as f64)
                .collect()
        };
        let band = |b: usize| -> Vec<u8> { order.iter().map(|&i| colors[i as usize][b]).collect() };
        let rows = match dense {
            Some(rows) => Rows::Dense(rows),
            None => Rows::Sparse { ids, tables },
        };
        Some(Grid {
            origin,
            cell,
            inverse_cell,
            dims,
            rows,
            has_listed_rows,
            row_starts,
            xs: axis(0),
            ys: axis(1),
            zs: axis(2),
            bands: [band(0), band(1), band(2)],
            order,
        })
    }

    /// Cells a..=b of an axis that the interval [q − reach, q + reach]
    /// touches, widened by a millionth of a cell so rounding never drops a
    /// boundary cell.
    #[inline]
    fn cells(&self, a: usize, q: f64, reach: f64) -> (i64, i64) {
        // Truncation is floor for the non-negative values, and a negative
        // one clamps to 0 either way (baseline x86-64 has no floor instruction).
        let lo = ((q - reach - self.origin[a]) * self.inverse_cell - 1e-6) as i64;
        let hi = ((q + reach - self.origin[a]) * self.inverse_cell + 1e-6) as i64;
        (lo.max(0), hi.min(self.dims[a] - 1))
    }

    /// The interval a cell covers along axis `a`, padded by a millionth of a
    /// cell against the rounding of the cell assignment.
    fn extent(&self, a: usize, c: i64) -> (f64, f64) {
        let pad = self.cell * 1e-6;
        let lo = self.origin[a] + c as f64 * self.cell;
        (lo - pad, lo + self.cell + pad)
    }

    pub(super) fn within(&self, p: &[f32; 3], r: f64, bound: f64, out: &mut Neighborhood) {
        let q = p.map(f64::from);
        RUNS.with_borrow_mut(|runs| {
            self.collect_runs(q, r, bound, runs);
            let columns = (&self.xs[..], &self.ys[..], &self.zs[..]);
            out.extend_within(q, columns, &self.order, runs, bound);
        });
    }

    /// [`super::NeighborIndex::fold_levels`] over the runs of the query's rows.
    #[inline]
    pub(super) fn fold_levels<A>(
        &self,
        p: &[f32; 3],
        r: f64,
        acc: &mut A,
        step: impl Fn(&mut A, u32, [u8; 3]),
    ) -> u32 {
        let q = p.map(f64::from);
        let bound = squared_bound(r);
        RUNS.with_borrow_mut(|runs| {
            self.collect_runs(q, r, bound, runs);
            let mut members = 0;
            for run in runs.iter() {
                let run = run.start as usize..run.end as usize;
                let (xs, ys, zs) = (
                    &self.xs[run.clone()],
                    &self.ys[run.clone()],
                    &self.zs[run.clone()],
                );
                let [r, g, b] = [0, 1, 2].map(|b| &self.bands[b][run.clone()]);
                for k in 0..xs.len() {
                    let (dx, dy, dz) = (xs[k] - q[0], ys[k] - q[1], zs[k] - q[2]);
                    let inside = ((dx * dx + dy * dy) + dz * dz <= bound) as u32;
                    members += inside;
                    step(acc, inside, [r[k], g[k], b[k]]);
                }
            }
            members
        })
    }

    /// See [`super::NeighborIndex::estimated_pairs`]: every k-th occupied cell (a
    /// fixed choice) is queried, so the estimate costs about a millisecond.
    pub(super) fn candidate_pairs(&self, r: f64) -> u64 {
        let bound = squared_bound(r);
        let tables: Vec<(u64, RowTable)> = match &self.rows {
            Rows::Dense(tables) => (0..)
                .zip(tables.iter().copied())
                .filter(|(_, t)| t.width > 0 || t.listed() > 0)
                .collect(),
            Rows::Sparse { ids, tables } => {
                ids.iter().copied().zip(tables.iter().copied()).collect()
            }
        };
        let occupied: usize = tables.iter().map(|(_, t)| self.row_cells(*t).count()).sum();
        let stride = occupied.div_ceil(SAMPLED_CELLS).max(1);
        let (mut runs, mut seen) = (Vec::new(), 0usize);
        let (mut sampled_points, mut sampled_pairs) = (0u64, 0u64);
        for (row, t) in &tables {
            let (cz, cy) = (*row as i64 / self.dims[1], *row as i64 % self.dims[1]);
            for (cx, points) in self.row_cells(*t) {
                seen += 1;
                if (seen - 1) % stride != 0 {
                    continue;
                }
                let cell = [cx, cy, cz];
                let centre = [0, 1, 2].map(|a| self.origin[a] + (cell[a] as f64 + 0.5) * self.cell);
                self.collect_runs(centre, r, bound, &mut runs);
                let candidates: u64 = runs.iter().map(|run| (run.end - run.start) as u64).sum();
                sampled_points += points;
                sampled_pairs = sampled_pairs.saturating_add(points.saturating_mul(candidates));
            }
        }
        if sampled_points == 0 {
            return 0;
        }
        let scale = self.order.len() as f64 / sampled_points as f64;
        let estimate = sampled_pairs as f64 * scale;
        if estimate >= u64::MAX as f64 {
            u64::MAX
        } else {
            estimate as u64
        }
    }

    /// The points of a listed row's cells x0..=x1, if any.
    #[cold]
    fn listed_run(&self, table: &RowTable, x0: i64, x1: i64) -> Option<Range<u32>> {
        let (first, m) = (table.offset as usize, table.listed());
        let cx = &self.row_starts[first + m + 1..][..m];
        let i = cx.partition_point(|&c| (c as i64) < x0);
        let j = cx.partition_point(|&c| c as i64 <= x1);
        (i < j).then(|| self.row_starts[first + i]..self.row_starts[first + j])
    }

    /// A row's occupied cells: (cx, points in it).
    fn row_cells(&self, table: RowTable) -> impl Iterator<Item = (i64, u64)> + '_ {
        let first = table.offset as usize;
        let m = table.listed();
        let listed = (m > 0).then_some(first + m + 1);
        (0..table.width as usize + m).filter_map(move |j| {
            let points = (self.row_starts[first + j + 1] - self.row_starts[first + j]) as u64;
            let cx = match listed {
                None => table.cx_min as i64 + j as i64,
                Some(at) => self.row_starts[at + j] as i64,
            };
            (points > 0).then_some((cx, points))
        })
    }

    /// Sets `runs` to the sorted ranges of the cells that the sphere of
    /// radius `r` (squared bound `bound`) around `q` may reach.
    fn collect_runs(&self, q: [f64; 3], r: f64, bound: f64, runs: &mut Vec<Range<u32>>) {
        // Two copies of the loop: the one for grids without listed rows
        // tests nothing more per row than it did before rows could list.
        match self.has_listed_rows {
            true => self.collect_row_runs::<true>(q, r, bound, runs),
            false => self.collect_row_runs::<false>(q, r, bound, runs),
        }
    }

    #[inline]
    fn collect_row_runs<const LISTED: bool>(
        &self,
        q: [f64; 3],
        r: f64,
        bound: f64,
        runs: &mut Vec<Range<u32>>,
    ) {
        let (z0, z1) = self.cells(2, q[2], r);
        let (y0, y1) = self.cells(1, q[1], r);
        runs.clear();
        for cz in z0..=z1 {
            let (zlo, zhi) = self.extent(2, cz);
            let dz = gap(q[2], zlo, zhi);
            let dz2 = dz * dz;
            if dz2 > bound {
                continue;
            }
            let first_row = cz * self.dims[1];
            for cy in y0..=y1 {
                let (ylo, yhi) = self.extent(1, cy);
                let dy = gap(q[1], ylo, yhi);
                let rho2 = dy * dy + dz2;
                if rho2 > bound {
                    continue;
                }
                let table = self.rows.get((first_row + cy) as u64);
                if table.width == 0 {
                    if LISTED && table.listed() > 0 {
                        let (x0, x1) = self.cells(0, q[0], (bound - rho2).sqrt());
                        runs.extend(self.listed_run(&table, x0, x1));
                    }
                    continue;
                }
                // Only the cells within the sphere's chord at this row.
                let (x0, x1) = self.cells(0, q[0], (bound - rho2).sqrt());
                let x0 = x0.max(table.cx_min as i64) - table.cx_min as i64;
                let x1 = x1.min((table.cx_min + table.width - 1) as i64) - table.cx_min as i64;
                if x0 <= x1 {
                    let first = table.offset as usize;
                    let s = self.row_starts[first + x0 as usize];
                    let e = self.row_starts[first + x1 as usize + 1];
                    runs.push(s..e);
                }
            }
        }
    }
}

/// (row, cx, index) triples in index order, sorted by row, then cx, then
/// index: two stable counting passes (by cx, then by row) when both key
/// ranges fit in `budget` — a few linear passes instead of a comparison
/// sort — else a comparison sort.
pub(super) fn sort_by_cell(
    mut keyed: Vec<(u64, u32, u32)>,
    rows: usize,
    columns: usize,
    budget: usize,
) -> Vec<(u64, u32, u32)> {
    if rows > budget || columns > budget {
        crate::parallel::sort_unstable(&mut keyed);
        return keyed;
    }
    let by_column = counting_pass(&keyed, columns, |e| e.1 as usize);
    drop(keyed);
    counting_pass(&by_column, rows, |e| e.0 as usize)
}

/// `items` stably sorted by `key` (< `buckets`).
pub(super) fn counting_pass<T: Copy + Default>(
    items: &[T],
    buckets: usize,
    key: impl Fn(&T) -> usize,
) -> Vec<T> {
    let mut next = vec![0u32; buckets + 1];
    for e in items {
        next[key(e) + 1] += 1;
    }
    for b in 1..=buckets {
        next[b] += next[b - 1];
    }
    let mut out = vec![T::default(); items.len()];
    for e in items {
        let slot = &mut next[key(e)];
        out[*slot as usize] = *e;
        *slot += 1;
    }
    out
}
