//! The density scan of a run within a budget: points counted on a square
//! grid of absolute coordinates that coarsens (doubling its cell) whenever
//! it would hold too many cells — from which the tile side is chosen and
//! every tile's points (own and halo) are bounded before any is bucketed.

use std::collections::BTreeSet;

use super::grid::{KeyMap, TileGrid};

/// Cells the grid may hold before it coarsens.
const MOST_DENSITY_CELLS: usize = 1 << 20;

/// A [`Density`] being counted: consecutive points of a file mostly share
/// a cell (a scan line, an image row), so a run of them is counted with
/// one lookup in the cells' map (a point each was most of the scan's time,
/// the map far larger than a cache). The same counts as a point at a time:
/// a cell's points coarsen with it whenever they are added.
pub(crate) struct DensityCount {
    density: Density,
    /// The cell of the points counted since the last lookup.
    run: [i64; 2],
    in_run: u64,
}

impl DensityCount {
    pub(crate) fn add(&mut self, c: [f64; 3]) {
        if !(c[0].is_finite() && c[1].is_finite()) {
            return;
        }
        let key = self.density.key_of(c);
        if self.in_run > 0 && key == self.run {
            self.in_run += 1;
            return;
        }
        if self.in_run > 0 {
            let cell = self.density.cell;
            self.density.add_to(self.run, self.in_run);
            if self.density.cell != cell {
                // Coarsened: the point's cell on the new grid.
                return self.restart(self.density.key_of(c));
            }
        }
        self.restart(key);
    }

    fn restart(&mut self, key: [i64; 2]) {
        (self.run, self.in_run) = (key, 1);
    }

    /// The counts, every point in.
    pub(crate) fn finish(mut self) -> Density {
        if self.in_run > 0 {
            self.density.add_to(self.run, self.in_run);
        }
        self.density
    }
}

/// Points counted on a square grid of absolute coordinates that coarsens
/// (doubling its cell) whenever it would hold too many cells.
pub(crate) struct Density {
    pub(crate) cell: f64,
    /// The most cells before the grid coarsens.
    most_cells: usize,
    pub(crate) counts: KeyMap<u64>,
}

impl Density {
    /// A count on cells of side `cell`, to which points are added.
    pub(crate) fn counting(cell: f64) -> DensityCount {
        Self::counting_with_most_cells(cell, MOST_DENSITY_CELLS)
    }

    fn counting_with_most_cells(cell: f64, most_cells: usize) -> DensityCount {
        DensityCount {
            density: Density {
                cell,
                most_cells,
                counts: KeyMap::default(),
            },
            run: [0, 0],
            in_run: 0,
        }
    }

    /// Adds `n` points in cell `key`, coarsening the grid if it then
    /// holds too many cells.
    fn add_to(&mut self, key: [i64; 2], n: u64) {
        *self.counts.entry(key).or_insert(0) += n;
        if self.counts.len() > self.most_cells {
            self.cell *= 2.0;
            let mut coarse = KeyMap::default();
            for (k, n) in self.counts.drain() {
                *coarse.entry(k.map(|v| v.div_euclid(2))).or_insert(0) += n;
            }
            self.counts = coarse;
        }
    }

    fn key_of(&self, c: [f64; 3]) -> [i64; 2] {
        [
            (c[0] / self.cell).floor() as i64,
            (c[1] / self.cell).floor() as i64,
        ]
    }

    /// About how many points a point has within `radius` (itself
    /// included), were the points of each block of cells at least 4
    /// radii across spread evenly over it: what a run can tell of its
    /// neighbourhoods before it smooths (points on a surface seen from
    /// above, as a lidar's or a camera's are). Blocks, not cells: a cell
    /// smaller than the disk says little of the density around it.
    pub(crate) fn mean_neighbours(&self, radius: f64) -> Option<f64> {
        let (side, points, pairs) = self.blocks_for(radius);
        (points > 0.0)
            .then(|| 1.0 + pairs / points * std::f64::consts::PI * radius * radius / (side * side))
    }

    /// A radius at which [`Density::mean_neighbours`] gives about
    /// `neighbours`; none when no radius within the cloud's extent would.
    pub(crate) fn radius_for(&self, neighbours: f64) -> Option<f64> {
        // The blocks depend on the radius: grown until blocks hold pairs,
        // then a few rounds settle it.
        let mut radius = self.cell;
        let mut rounds = 0;
        while rounds < 6 && radius <= self.extent() {
            let (side, points, pairs) = self.blocks_for(radius);
            if pairs == 0.0 {
                radius *= 4.0;
                continue;
            }
            radius =
                side * ((neighbours - 1.0).max(0.0) * points / pairs / std::f64::consts::PI).sqrt();
            rounds += 1;
        }
        (rounds == 6 && radius <= self.extent()).then_some(radius)
    }

    /// The side of square blocks of cells at least `4·radius` across, the
    /// points counted and the ordered pairs of points sharing a block.
    fn blocks_for(&self, radius: f64) -> (f64, f64, f64) {
        let k = (4.0 * radius / self.cell).ceil().clamp(1.0, 1e6) as i64;
        let mut blocks: KeyMap<u64> = KeyMap::default();
        for (key, &n) in &self.counts {
            *blocks.entry(key.map(|v| v.div_euclid(k))).or_insert(0) += n;
        }
        let (points, pairs) = blocks.values().fold((0.0, 0.0), |(points, pairs), &c| {
            let c = c as f64;
            (points + c, pairs + c * (c - 1.0))
        });
        (k as f64 * self.cell, points, pairs)
    }

    /// For each tile of `grid` that may hold points, at most how many
    /// points (own and halo) it holds: each cell's count goes to every tile
    /// whose grown square its square meets. `origin` is the local origin.
    pub(crate) fn tiles(&self, grid: &TileGrid, origin: [f64; 3]) -> KeyMap<u64> {
        let mut tiles = KeyMap::default();
        self.cells_in_tiles(grid.side(), grid.halo(), origin, |tile, n| {
            *tiles.entry(tile).or_insert(0) += n
        });
        tiles
    }

    /// The tiles whose own squares may hold points.
    pub(crate) fn own_tiles(&self, side: f64, origin: [f64; 3]) -> BTreeSet<[i64; 2]> {
        let mut tiles = BTreeSet::new();
        self.cells_in_tiles(side, 0.0, origin, |tile, _| {
            tiles.insert(tile);
        });
        tiles
    }

    /// Calls `meet(tile, count)` for each cell and every tile of side
    /// `side` whose square grown by `margin` meets the cell's square
    /// (relative to `origin`, a rounding wider).
    fn cells_in_tiles(
        &self,
        side: f64,
        margin: f64,
        origin: [f64; 3],
        mut meet: impl FnMut([i64; 2], u64),
    ) {
        let cell = self.cell;
        for (key, &n) in &self.counts {
            let low = [0, 1].map(|k| key[k] as f64 * cell - origin[k] - 1e-6 * cell);
            let high = [0, 1].map(|k| (key[k] + 1) as f64 * cell - origin[k] + 1e-6 * cell);
            let first = low.map(|v| ((v - margin) / side).floor() as i64);
            let last = high.map(|v| ((v + margin) / side).floor() as i64);
            for tx in first[0]..=last[0] {
                for ty in first[1]..=last[1] {
                    meet([tx, ty], n);
                }
            }
        }
    }

    /// The side of the square that holds every point.
    pub(crate) fn extent(&self) -> f64 {
        let span = |k: usize| {
            let (lo, hi) = (self.counts.keys()).fold((i64::MAX, i64::MIN), |(lo, hi), c| {
                (lo.min(c[k]), hi.max(c[k]))
            });
            (hi - lo + 1).max(1) as f64 * self.cell
        };
        span(0).max(span(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::tiles::grid::plan_tiles;

    /// On a 20 cm grid (25 points a square metre) counted in 10 cm cells
    /// (each holds 1 point or none): about 1 + 25·π·0.3² ≈ 8 points within
    /// 30 cm, itself included (the grid has 9 there; 5 cm cells alone
    /// would say 1), and the proposal gives about what it is asked for.
    #[test]
    fn neighbours_are_estimated_from_blocks_of_cells_and_a_radius_proposed() {
        let mut density = Density::counting(0.1);
        for i in 0..200 {
            for j in 0..200 {
                density.add([i as f64 * 0.2 + 0.01, j as f64 * 0.2 + 0.01, 0.0]);
            }
        }
        let density = density.finish();
        let at = density.mean_neighbours(0.3).unwrap();
        let even = 1.0 + 25.0 * std::f64::consts::PI * 0.09;
        assert!((at / even - 1.0).abs() < 0.05, "{at} against {even}");
        let r = density.radius_for(10.0).unwrap();
        assert!(
            (density.mean_neighbours(r).unwrap() - 10.0).abs() < 0.5,
            "{r}"
        );
        // Points far apart: a proposal of their spacing's order, found
        // from blocks too small to hold two of them at first.
        let r = density.radius_for(10.0).unwrap();
        let mut sparse = Density::counting(0.03);
        for i in 0..100 {
            for j in 0..100 {
                sparse.add([i as f64 * 5.0, j as f64 * 5.0, 0.0]);
            }
        }
        let sparse = sparse.finish();
        assert_eq!(sparse.mean_neighbours(0.03), Some(1.0));
        let far = sparse.radius_for(10.0).unwrap();
        assert!(
            (far / (r * 25.0) - 1.0).abs() < 0.2,
            "{far} for points 25 times as far apart as those {r} suits"
        );
        // Two lone points: no radius within their extent gives ten.
        let mut lone = Density::counting(1.0);
        lone.add([0.5, 0.5, 0.0]);
        lone.add([50.5, 0.5, 0.0]);
        let lone = lone.finish();
        assert_eq!(
            (lone.mean_neighbours(0.3), lone.radius_for(10.0)),
            (Some(1.0), None)
        );
    }

    /// Runs of points in one cell counted at once give the counts of a
    /// point at a time, the grid coarsening mid-run included.
    #[test]
    fn counting_by_runs_gives_the_counts_of_a_point_at_a_time() {
        let mut rng = SplitMix64::new(3);
        for most_cells in [8, 64, 1 << 20] {
            let mut runs = Density::counting_with_most_cells(0.25, most_cells);
            let mut each = Density::counting_with_most_cells(0.25, most_cells).finish();
            let mut at = [0.0, 0.0];
            for _ in 0..5000 {
                // Mostly small steps (runs in a cell), now and then a jump.
                let step = if rng.next_f64() < 0.05 { 30.0 } else { 0.1 };
                at = at.map(|v| (v + step * (rng.next_f64() - 0.5)).clamp(-40.0, 40.0));
                let c = [at[0], at[1], 0.0];
                runs.add(c);
                each.add_to(each.key_of(c), 1);
            }
            let runs = runs.finish();
            assert_eq!(
                (runs.cell, runs.counts),
                (each.cell, each.counts),
                "{most_cells}"
            );
        }
    }

    /// What the budget rests on: for every tile, the density grid's bound
    /// is at least the points (own and halo) the plan gives it, whether the
    /// grid stayed fine or coarsened, and however the cells and tiles align.
    #[test]
    fn the_density_bound_holds_every_tile_s_points() {
        let mut rng = SplitMix64::new(7);
        for case in 0..24 {
            let origin_hint = [512_345.6 + case as f64, 4_100_000.2, 10.0];
            let clusters: Vec<[f64; 2]> = (0..4)
                .map(|_| [rng.next_f64() * 40.0, rng.next_f64() * 40.0])
                .collect();
            let points: Vec<[f64; 3]> = (0..3000)
                .map(|i| {
                    let c = clusters[i % 4];
                    let spread = 1.0 + 9.0 * rng.next_f64();
                    [0, 1, 2].map(|k| match k {
                        2 => origin_hint[2] + rng.next_f64(),
                        _ => origin_hint[k] + c[k] + spread * (rng.next_f64() - 0.5),
                    })
                })
                .collect();
            let (halo, side) = (0.3 + rng.next_f64(), 2.0 + 20.0 * rng.next_f64());
            let most_cells = if case % 2 == 0 { 64 } else { 1 << 20 };
            let mut density = Density::counting_with_most_cells(0.5, most_cells);
            let mut origin = crate::io::decisions::LocalOrigin::default();
            for &p in &points {
                density.add(p);
                origin.add(p);
            }
            let density = density.finish();
            let origin = origin.origin();
            assert_eq!(density.counts.values().sum::<u64>(), 3000);
            assert!(most_cells > 64 || density.counts.len() <= 64, "coarsened");
            let positions: Vec<[f32; 3]> = (points.iter())
                .map(|p| [0, 1, 2].map(|k| (p[k] - origin[k]) as f32))
                .collect();
            let grid = TileGrid::new(side, halo).unwrap();
            let bound = density.tiles(&grid, origin);
            let owners = density.own_tiles(side, origin);
            for tile in plan_tiles(&positions, side, halo).unwrap() {
                let held = tile.members.len() as u64;
                assert!(
                    bound.get(&tile.key).copied().unwrap_or(0) >= held,
                    "case {case}: tile {:?} holds {held}, bound {:?}",
                    tile.key,
                    bound.get(&tile.key)
                );
                assert!(owners.contains(&tile.key), "case {case}: {:?}", tile.key);
            }
        }
    }
}
