//! Tiles of a cloud held in memory (SPEC §10): each tile smoothed over
//! its own points and halo, the own points' results stitched back — the
//! whole run's output for every method but batch, whose walk follows the
//! global visiting order tile by tile.

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::method::{BatchWalk, SmoothOutput, SmoothStats, Smoother, StatsSum};
use crate::options::{Method, SmoothOptions};
use crate::rng::{shuffled, visiting_order};

use super::grid::{Tile, plan_tiles, tile_halo};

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
            seeds: order.as_ref().map(|_| 0),
            ..SmoothStats::default()
        },
    };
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
        out.stats.add(&part.stats, StatsSum::Tiles);
    }
    out.stats.smoothed = out.smoothed.iter().filter(|&&s| s).count();
    Ok(out)
}

/// The batch method's global visiting order as each point's place in it
/// (SPEC §5.3), which every tile's walk follows: decided once for the
/// cloud, as §10 asks of whole-file decisions.
pub struct BatchOrder(Vec<u32>);

impl BatchOrder {
    /// The order of a batch run over `cloud`; `None` for the other methods.
    pub fn of(cloud: &PointCloud, options: &SmoothOptions) -> Option<Self> {
        (options.method == Method::Batch)
            .then(|| BatchOrder(rank_in(&visiting_order(cloud.len(), options.seed))))
    }

    /// The order of a batch run over `points` points, a count taken from a
    /// file or a plan: more than the walk's u32 places hold, or more than
    /// memory holds, is an error, not an abort.
    pub fn for_points(points: u64, options: &SmoothOptions) -> Result<Option<Self>> {
        if options.method != Method::Batch {
            return Ok(None);
        }
        let n = usize::try_from(points)
            .ok()
            .filter(|&n| n as u64 <= 1 << 32)
            .ok_or_else(|| Error::OverBudget {
                message: format!(
                    "batch's walk over {points} points: its order holds at most 2^32 points"
                ),
            })?;
        let mut perm = Vec::new();
        crate::io::reserve(&mut perm, n)?;
        perm.extend((0..n).map(|i| i as u32));
        let order = shuffled(perm, options.seed);
        let mut rank = Vec::new();
        crate::io::reserve(&mut rank, n)?;
        rank.resize(n, 0);
        for (place, &i) in order.iter().enumerate() {
            rank[i as usize] = place as u32;
        }
        Ok(Some(BatchOrder(rank)))
    }

    /// Point `i`'s place in the walk, if the walk has point `i`.
    pub(crate) fn rank(&self, i: u64) -> Option<u32> {
        usize::try_from(i).ok().and_then(|i| self.0.get(i).copied())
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

/// For each point, its place in `order`.
fn rank_in(order: &[u32]) -> Vec<u32> {
    let mut rank = vec![0; order.len()];
    for (place, &i) in order.iter().enumerate() {
        rank[i as usize] = place as u32;
    }
    rank
}
