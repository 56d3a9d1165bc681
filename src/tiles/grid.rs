//! The tile grid (SPEC §10): square tiles of side T in x and y (columns
//! in z), each holding its own points and a halo of every valid point
//! within h of its square, grown by a rounding so that a point's tile and
//! its neighbours never disagree. One rule for tiles planned in memory, the
//! buckets of a streamed run and the jobs of a plan.

use std::collections::{BTreeMap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};

use crate::cloud::is_valid_position;
use crate::error::{Error, Result};
use crate::halo::halo_along;
use crate::options::SmoothOptions;

/// The tile of a valid point: (⌊x/T⌋, ⌊y/T⌋) in the cloud's coordinates
/// (those relative to the file's local origin, SPEC §9), in f64.
pub fn tile_of(position: &[f32; 3], side: f64) -> [i64; 2] {
    [0, 1].map(|k| (position[k] as f64 / side).floor() as i64)
}

/// A map keyed by grid cells or tiles, hashed by [`KeyHasher`]: the scan
/// and the bucket pass look one up for every point, where the standard
/// library's SipHash (built to resist chosen keys, which coordinates are
/// not) was most of the scan's time in wasm.
pub(crate) type KeyMap<V> = HashMap<[i64; 2], V, BuildHasherDefault<KeyHasher>>;

/// A multiply-rotate hash of a key's two integers (the rustc compiler's
/// "Fx" hash): a few instructions a word, and the same on every target.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_i64(&mut self, word: i64) {
        self.write_u64(word as u64);
    }

    fn finish(&self) -> u64 {
        self.0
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
