//! Tiles (SPEC §10): a cloud processed in square pieces, each over its own
//! points and a halo of every valid point near its square, with the whole
//! run's answer — the unit of a run within a memory budget or spread over
//! machines.
//!
//! Every method but batch is local: a point's neighbourhoods, entropies,
//! radii and lattice values depend only on points within the halo h of it
//! (R for the exact filters, the larger of R and the lattice's reach along
//! x and y for the lattice), so a tile's own points come out bit for bit as
//! in the whole run, whatever the side. Batch's patches chain across space,
//! so each tile walks its own points in the global visiting order; its
//! answer depends on the side, which is stated with it.
//!
//! ```
//! use colorsmooth::{Filter, Method, SmoothOptions, make_scene, smooth, smooth_in_tiles};
//!
//! let cloud = make_scene("kinect", 64, 48, false, 0)?;
//! let options = SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(0.05);
//! // Tiles of 30 cm give the whole run's colors.
//! assert_eq!(smooth_in_tiles(&cloud, &options, 0.3, &|_| {})?.colors, smooth(&cloud, &options)?.colors);
//! # Ok::<(), colorsmooth::Error>(())
//! ```

use std::collections::BTreeMap;

use crate::cloud::{PointCloud, is_valid_position};
use crate::error::{Error, Result};
use crate::lattice::LatticeScale;
use crate::method::{BatchWalk, SmoothOutput, SmoothStats, Smoother};
use crate::options::{Filter, Method, SmoothOptions};
use crate::rng::visiting_order;

/// The tile of a valid point: (⌊x/T⌋, ⌊y/T⌋) in the cloud's coordinates
/// (those relative to the file's local origin, SPEC §9), in f64.
pub fn tile_of(position: &[f32; 3], side: f64) -> [i64; 2] {
    [0, 1].map(|k| (position[k] as f64 / side).floor() as i64)
}

/// How far from a point, along x, y and z, the points its result depends
/// on may lie (SPEC §10's halo): R for the exact filters (the sphere), and
/// for the lattice the larger of R and its reach along that axis for σs at
/// R. The one rule for the tiles' halo and the workers' slabs.
pub fn halo_along(options: &SmoothOptions) -> [f64; 3] {
    let big_r = options.radius;
    match options.filter {
        Filter::Lattice => {
            (LatticeScale::CHOSEN.reach(options.sigma_s_at(big_r))).map(|reach| reach.max(big_r))
        }
        _ => [big_r; 3],
    }
}

/// The halo a tile of a run with `options` needs (SPEC §10): the larger of
/// [`halo_along`] x and y (tiles are columns in z).
pub fn tile_halo(options: &SmoothOptions) -> f64 {
    let [x, y, _] = halo_along(options);
    x.max(y)
}

/// One tile: its grid key, the points it needs (own and halo, ascending)
/// and which of them it owns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tile {
    /// (⌊x/T⌋, ⌊y/T⌋).
    pub key: [i64; 2],
    /// Point indices, ascending: its own points and its halo's.
    pub members: Vec<u32>,
    /// Per member, whether the tile owns it.
    pub own: Vec<bool>,
}

/// How many tile sides a halo may span: 50, so a point is in at most
/// 101² tiles' halos.
const MOST_TILES_ACROSS_A_HALO: f64 = 50.0;

/// The grid of a tile plan: the side, and the halo grown by a millionth
/// (and a micrometre) so that a point's tile, found by a division, and its
/// neighbours, found by distances, never disagree by a rounding (any larger
/// halo gives the same answer). One rule for the plan held in memory and
/// the buckets of a streamed run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TileGrid {
    side: f64,
    halo: f64,
    /// How many tiles away a halo reaches.
    reach: i64,
}

impl TileGrid {
    /// Tiles of side `side` with halo `halo` ([`tile_halo`]).
    pub fn new(side: f64, halo: f64) -> Result<Self> {
        if !(side.is_finite() && side > 0.0) {
            return Err(Error::invalid(
                "tile_size",
                side,
                "must be a finite number > 0",
            ));
        }
        let halo = halo * (1.0 + 1e-6) + 1e-6;
        // A point lies in the halos of up to (2·⌈h/T⌉ + 1)² tiles: far below
        // the halo, the plan would hold each point that many times.
        let reach = (halo / side).ceil();
        if reach > MOST_TILES_ACROSS_A_HALO {
            return Err(Error::invalid(
                "tile_size",
                side,
                "is too small for the halo: a point would be held by thousands of tiles (use at least a fiftieth of the radius)",
            ));
        }
        Ok(TileGrid {
            side,
            halo,
            reach: reach as i64,
        })
    }

    /// The side of the tiles.
    pub fn side(&self) -> f64 {
        self.side
    }

    /// The halo, grown.
    pub fn halo(&self) -> f64 {
        self.halo
    }

    /// Calls `join(key, own)` for the tile a valid point belongs to and
    /// every tile whose grown square holds it, in a fixed order (the plan's
    /// members come out in point order when points are visited in order).
    pub fn holders(&self, p: &[f32; 3], mut join: impl FnMut([i64; 2], bool)) {
        let (side, halo) = (self.side, self.halo);
        let near = |v: f64, low: f64| v >= low - halo && v <= low + side + halo;
        let home = tile_of(p, side);
        for dx in -self.reach..=self.reach {
            for dy in -self.reach..=self.reach {
                let key = [home[0] + dx, home[1] + dy];
                let (x0, y0) = (key[0] as f64 * side, key[1] as f64 * side);
                let own = key == home;
                if own || (near(p[0] as f64, x0) && near(p[1] as f64, y0)) {
                    join(key, own);
                }
            }
        }
    }
}

/// The tiles of side `side` over `positions` with halo `halo`, in key
/// order; tiles without own points are left out, invalid points belong to
/// none (the grid's rule, [`TileGrid`]).
pub fn plan_tiles(positions: &[[f32; 3]], side: f64, halo: f64) -> Result<Vec<Tile>> {
    let grid = TileGrid::new(side, halo)?;
    let valid = || (positions.iter().enumerate()).filter(|(_, p)| is_valid_position(p));
    // The tiles with own points; then each point, in order, joins its own
    // tile and every neighbour whose grown square holds it, so members come
    // out ascending.
    let mut tiles: BTreeMap<[i64; 2], Tile> = valid()
        .map(|(_, p)| tile_of(p, side))
        .map(|key| {
            (
                key,
                Tile {
                    key,
                    members: Vec::new(),
                    own: Vec::new(),
                },
            )
        })
        .collect();
    for (i, p) in valid() {
        grid.holders(p, |key, own| {
            if let Some(tile) = tiles.get_mut(&key) {
                tile.members.push(i as u32);
                tile.own.push(own);
            }
        });
    }
    Ok(tiles.into_values().collect())
}

/// Smooths `cloud` tile by tile (SPEC §10), tiles of side `side` in its
/// coordinates: the whole run's output, bit for bit, for every method but
/// batch, which follows §10's per-tile rule. The counts are the whole
/// cloud's; `neighbors_visited`, `estimated_pairs` and the times add up the
/// tiles' work, halos included.
///
/// `progress` is told how many own points each finished tile held.
pub fn smooth_in_tiles(
    cloud: &PointCloud,
    options: &SmoothOptions,
    side: f64,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SmoothOutput> {
    options.validate()?;
    let tiles = plan_tiles(&cloud.positions, side, tile_halo(options))?;
    let n = cloud.len();
    let order = BatchOrder::of(cloud, options);
    let mut out = SmoothOutput {
        colors: cloud.colors.clone(),
        smoothed: vec![false; n],
        radius: vec![0.0; n],
        entropy: vec![f64::NAN; n],
        stats: SmoothStats {
            points: n,
            valid: cloud.valid_count(),
            ..SmoothStats::default()
        },
    };
    let mut seeds = 0;
    for tile in &tiles {
        let part = smooth_tile(cloud, options, tile, order.as_ref())?;
        let members = tile.members.iter().map(|&m| m as usize);
        for (k, m) in members.enumerate().filter(|&(k, _)| tile.own[k]) {
            out.colors[m] = part.colors[k];
            out.smoothed[m] = part.smoothed[k];
            out.radius[m] = part.radius[k];
            out.entropy[m] = part.entropy[k];
        }
        progress(tile.own.iter().filter(|&&o| o).count());
        add_tile_work(&mut out.stats, &mut seeds, &part.stats);
    }
    out.stats.smoothed = out.smoothed.iter().filter(|&&s| s).count();
    out.stats.seeds = order.map(|_| seeds);
    Ok(out)
}

/// The batch method's global visiting order as each point's place in it
/// (SPEC §5.3), which every tile's walk follows: decided once for the
/// cloud, as §10 asks of whole-file decisions.
pub struct BatchOrder(Vec<u32>);

impl BatchOrder {
    /// The order of a batch run over `cloud`; `None` for the other methods.
    pub fn of(cloud: &PointCloud, options: &SmoothOptions) -> Option<Self> {
        Self::for_points(cloud.len(), options)
    }

    /// The order of a batch run over `points` points.
    pub fn for_points(points: usize, options: &SmoothOptions) -> Option<Self> {
        (options.method == Method::Batch)
            .then(|| BatchOrder(rank_in(&visiting_order(points, options.seed))))
    }

    /// Point `i`'s place in the walk.
    pub(crate) fn rank(&self, i: usize) -> u32 {
        self.0[i]
    }
}

/// One tile's run over its members (own and halo points, in `tile.members`
/// order); the results of its own points are the tiled run's. `order` is
/// [`BatchOrder::of`] the whole cloud (batch only).
pub fn smooth_tile(
    cloud: &PointCloud,
    options: &SmoothOptions,
    tile: &Tile,
    order: Option<&BatchOrder>,
) -> Result<SmoothOutput> {
    let members = tile.members.iter().map(|&m| m as usize);
    if members.clone().any(|m| m >= cloud.len()) || tile.own.len() != tile.members.len() {
        return Err(Error::LengthMismatch {
            what: format!(
                "tile {:?} does not fit a cloud of {} points",
                tile.key,
                cloud.len()
            ),
        });
    }
    let positions = members.clone().map(|m| cloud.positions[m]).collect();
    let colors = members.map(|m| cloud.colors[m]).collect();
    let ranks =
        order.map(|BatchOrder(rank)| tile.members.iter().map(|&m| rank[m as usize]).collect());
    smooth_members(positions, colors, &tile.own, ranks, options)
}

/// One tile's run over its members' positions and colors, given which it
/// owns and (batch only) each member's place in the global visiting order.
pub(crate) fn smooth_members(
    positions: Vec<[f32; 3]>,
    colors: Vec<[u8; 3]>,
    own: &[bool],
    ranks: Option<Vec<u32>>,
    options: &SmoothOptions,
) -> Result<SmoothOutput> {
    let walk = ranks.map(|rank| {
        let mut order: Vec<u32> = (0..own.len() as u32).filter(|&k| own[k as usize]).collect();
        order.sort_by_key(|&k| rank[k as usize]);
        BatchWalk {
            order,
            joins: Some(own.to_vec()),
        }
    });
    let smoother = Smoother::for_tile(positions, colors, options.clone(), walk)?;
    Ok(smoother.run(0..smoother.len(), &|_| {}))
}

/// Adds a tile's work to a tiled run's: the neighbours visited, the
/// estimated pairs, the times and (batch) the seeds, halos included.
pub(crate) fn add_tile_work(total: &mut SmoothStats, seeds: &mut usize, part: &SmoothStats) {
    *seeds += part.seeds.unwrap_or(0);
    total.neighbors_visited += part.neighbors_visited;
    total.estimated_pairs += part.estimated_pairs;
    total.index_ms += part.index_ms;
    total.filter_ms += part.filter_ms;
}

/// For each point, its place in `order`.
fn rank_in(order: &[u32]) -> Vec<u32> {
    let mut rank = vec![0; order.len()];
    for (place, &i) in order.iter().enumerate() {
        rank[i as usize] = place as u32;
    }
    rank
}
