//! A tile's bucket: its own and halo points copied out of the input, as
//! the whole-file reader gives them, so that the tile is smoothed from the
//! bucket alone. A record is the point's index (the top bit set for an
//! own point), its position (three f32) and its color, little-endian.

use std::io::{BufReader, Read};

use super::in_memory::{BatchOrder, smooth_members};
use super::storage::Scratch;
use crate::error::{Error, Result};
use crate::method::{SmoothOutput, SmoothStats};
use crate::options::SmoothOptions;

/// Bytes of a bucket record.
pub(crate) const BUCKET_RECORD: usize = 8 + 12 + 3;
const OWN_BIT: u64 = 1 << 63;

/// A bucket record of point `index` (own to the tile or in its halo).
pub(crate) fn bucket_record(
    index: u64,
    own: bool,
    position: &[f32; 3],
    color: [u8; 3],
) -> [u8; BUCKET_RECORD] {
    let mut entry = [0u8; BUCKET_RECORD];
    let tagged = index | if own { OWN_BIT } else { 0 };
    entry[..8].copy_from_slice(&tagged.to_le_bytes());
    for (axis, v) in position.iter().enumerate() {
        entry[8 + 4 * axis..12 + 4 * axis].copy_from_slice(&v.to_le_bytes());
    }
    entry[20..].copy_from_slice(&color);
    entry
}

/// The name of tile `key`'s bucket in a run's scratch space.
pub(crate) fn bucket_name(key: [i64; 2]) -> String {
    format!("bucket_{}_{}.bin", key[0], key[1])
}

/// A tile's bucket in a run's scratch space.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bucket {
    /// The tile, (⌊x/T⌋, ⌊y/T⌋).
    pub key: [i64; 2],
    /// The bucket's name in the scratch space.
    pub name: String,
    /// Points (own and halo) in it.
    pub members: u64,
    /// Own points in it.
    pub own: u64,
    /// The wrapping sum of its own points' indices: what a tile's colors
    /// given back are checked against.
    pub own_sum: u64,
}

/// Points (own and halo) in bucket `name`.
pub fn bucket_members(scratch: &dyn Scratch, name: &str) -> Result<u64> {
    Ok(scratch.len(name)? / BUCKET_RECORD as u64)
}

/// A tile's own points after its run: their indices (ascending), new
/// colors and what the method did, and the tile's work.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TileColors {
    /// The own points' indices in the file, ascending.
    pub indices: Vec<u64>,
    /// Their new colors.
    pub colors: Vec<[u8; 3]>,
    /// Smoothed or not.
    pub smoothed: Vec<bool>,
    /// The radius each was smoothed with.
    pub radius: Vec<f64>,
    /// Each one's entropy (NaN where the method computes none).
    pub entropy: Vec<f64>,
    /// The tile's work, its halo included.
    pub stats: SmoothStats,
}

impl TileColors {
    /// The own members' part of a tile's run: member k is own when
    /// `own[k]`, and point `index(k)` of the file.
    pub fn of_own(part: SmoothOutput, own: &[bool], index: impl Fn(usize) -> u64) -> Self {
        let own: Vec<usize> = (0..own.len()).filter(|&k| own[k]).collect();
        TileColors {
            indices: own.iter().map(|&k| index(k)).collect(),
            colors: own.iter().map(|&k| part.colors[k]).collect(),
            smoothed: own.iter().map(|&k| part.smoothed[k]).collect(),
            radius: own.iter().map(|&k| part.radius[k]).collect(),
            entropy: own.iter().map(|&k| part.entropy[k]).collect(),
            stats: part.stats,
        }
    }
}

/// A tile's colors as bytes: the magic, the tile's work, then per own
/// point its index, r g b, the smoothed flag, its radius and entropy.
const TILE_COLORS_MAGIC: &[u8; 8] = b"CSCOLOR1";
const TILE_COLORS_HEADER: usize = 8 + 8 + 8 * 8;
pub(crate) const TILE_COLORS_RECORD: usize = 8 + 3 + 1 + 8 + 8;

impl TileColors {
    /// The tile as bytes, for a run whose tiles are smoothed in another
    /// instance (a browser worker) and given back to
    /// [`super::BudgetRun::add_tile`]: everything, bit for bit.
    pub fn to_bytes(&self) -> Vec<u8> {
        let n = self.indices.len();
        let mut bytes = Vec::with_capacity(TILE_COLORS_HEADER + n * TILE_COLORS_RECORD);
        bytes.extend_from_slice(TILE_COLORS_MAGIC);
        bytes.extend_from_slice(&(n as u64).to_le_bytes());
        let s = &self.stats;
        let seeds = s.seeds.map_or(u64::MAX, |k| k as u64);
        for v in [s.points as u64, s.valid as u64, s.smoothed as u64, seeds]
            .into_iter()
            .chain([s.neighbors_visited, s.estimated_pairs])
        {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&s.index_ms.to_le_bytes());
        bytes.extend_from_slice(&s.filter_ms.to_le_bytes());
        for k in 0..n {
            bytes.extend_from_slice(&self.indices[k].to_le_bytes());
            bytes.extend_from_slice(&self.colors[k]);
            bytes.push(u8::from(self.smoothed[k]));
            bytes.extend_from_slice(&self.radius[k].to_le_bytes());
            bytes.extend_from_slice(&self.entropy[k].to_le_bytes());
        }
        bytes
    }

    /// A tile read back from [`TileColors::to_bytes`]; other bytes are
    /// refused by name.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let wrong = |why: String| Error::LengthMismatch {
            what: format!("a tile's colors: {why}"),
        };
        if bytes.len() < TILE_COLORS_HEADER || &bytes[..8] != TILE_COLORS_MAGIC {
            return Err(wrong(format!(
                "{} bytes, not a tile's colors (CSCOLOR1)",
                bytes.len()
            )));
        }
        let word = |at: usize| u64::from_le_bytes(crate::io::bytes::array(&bytes[at..]));
        let n = word(8);
        let body = bytes.len() - TILE_COLORS_HEADER;
        if n.checked_mul(TILE_COLORS_RECORD as u64) != Some(body as u64) {
            return Err(wrong(format!(
                "{body} bytes of records, not {n} records of {TILE_COLORS_RECORD}"
            )));
        }
        let count = |at: usize| usize::try_from(word(at)).unwrap_or(usize::MAX);
        let stats = SmoothStats {
            points: count(16),
            valid: count(24),
            smoothed: count(32),
            seeds: (word(40) != u64::MAX).then(|| count(40)),
            neighbors_visited: word(48),
            estimated_pairs: word(56),
            index_ms: f64::from_bits(word(64)),
            filter_ms: f64::from_bits(word(72)),
        };
        let mut tile = TileColors {
            stats,
            ..TileColors::default()
        };
        for r in bytes[TILE_COLORS_HEADER..].chunks_exact(TILE_COLORS_RECORD) {
            let word = |at: usize| u64::from_le_bytes(crate::io::bytes::array(&r[at..]));
            tile.indices.push(word(0));
            tile.colors.push([r[8], r[9], r[10]]);
            tile.smoothed.push(r[11] != 0);
            tile.radius.push(f64::from_bits(word(12)));
            tile.entropy.push(f64::from_bits(word(20)));
        }
        Ok(tile)
    }
}

/// Smooths the tile whose bucket is `name` in `scratch` (SPEC §10): its
/// own points' results are the whole run's. `order` is batch's walk over
/// the file's points ([`BatchOrder::for_points`]).
pub fn smooth_bucket(
    scratch: &dyn Scratch,
    name: &str,
    options: &SmoothOptions,
    order: Option<&BatchOrder>,
) -> Result<TileColors> {
    smooth_bucket_parts(scratch, &[name.to_string()], options, order)
}

/// [`smooth_bucket`] over a bucket written in parts (`names`, in order:
/// the files of a set, each bucketing its own points), its points theirs
/// one after the other.
pub(crate) fn smooth_bucket_parts(
    scratch: &dyn Scratch,
    names: &[String],
    options: &SmoothOptions,
    order: Option<&BatchOrder>,
) -> Result<TileColors> {
    let tile = read_bucket(scratch, names)?;
    let ranks = order
        .map(|o| {
            (tile.indices.iter())
                .map(|&i| {
                    o.rank(i).ok_or_else(|| Error::Io {
                        path: scratch.locate(&names[0]),
                        message: format!("the bucket holds point {i}, beyond the run's points"),
                    })
                })
                .collect::<Result<Vec<u32>>>()
        })
        .transpose()?;
    let part = smooth_members(tile.positions, tile.colors, &tile.own, ranks, options)?;
    Ok(TileColors::of_own(part, &tile.own, |k| tile.indices[k]))
}

/// A tile read back from its bucket.
struct BucketTile {
    indices: Vec<u64>,
    positions: Vec<[f32; 3]>,
    colors: Vec<[u8; 3]>,
    own: Vec<bool>,
}

/// The tile whose bucket is the files `names` in `scratch`, one after the other.
fn read_bucket(scratch: &dyn Scratch, names: &[String]) -> Result<BucketTile> {
    let mut sizes = Vec::new();
    for name in names {
        sizes.push(usize::try_from(bucket_members(scratch, name)?).unwrap_or(usize::MAX));
    }
    let members = sizes.iter().fold(0usize, |sum, &n| sum.saturating_add(n));
    let mut tile = BucketTile {
        indices: Vec::new(),
        positions: Vec::new(),
        colors: Vec::new(),
        own: Vec::new(),
    };
    crate::io::reserve(&mut tile.indices, members)?;
    crate::io::reserve(&mut tile.positions, members)?;
    crate::io::reserve(&mut tile.colors, members)?;
    crate::io::reserve(&mut tile.own, members)?;
    for (name, &size) in names.iter().zip(&sizes) {
        let mut reader = BufReader::with_capacity(1 << 20, scratch.open(name)?);
        let mut entry = [0u8; BUCKET_RECORD];
        for _ in 0..size {
            (reader.read_exact(&mut entry)).map_err(|e| scratch.error(name, e))?;
            let tagged = u64::from_le_bytes(crate::io::bytes::array(&entry));
            tile.indices.push(tagged & !OWN_BIT);
            tile.own.push(tagged & OWN_BIT != 0);
            tile.positions.push(
                [0, 1, 2].map(|k| f32::from_le_bytes(crate::io::bytes::array(&entry[8 + 4 * k..]))),
            );
            tile.colors.push([entry[20], entry[21], entry[22]]);
        }
    }
    Ok(tile)
}
