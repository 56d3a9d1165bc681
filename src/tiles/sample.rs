//! A uniform random sample of a streamed cloud, to draw. A run within a
//! budget never holds the cloud, yet a viewer wants to see it before and
//! after: the scan keeps a fixed number of records chosen uniformly among
//! all (reservoir sampling, Algorithm R, driven by the project's one
//! generator so every target keeps the same points); once the whole-file
//! decisions are made they become positions and colors, as the whole-file
//! reader gives them, and the write pass adds each kept point's new color.
//! Scores are never taken over it: they are sums over every point.

use crate::cloud::is_valid_position;
use crate::error::Result;
use crate::io::stream::PointStream;
use crate::rng::SplitMix64;

/// The seed of the sample's generator: any fixed value keeps the sample
/// the same from run to run.
const SAMPLE_SEED: u64 = 0x5A4D_504C_4553;

/// Records kept as the scan goes: after `seen` records, each of them is
/// among the kept with the same chance.
#[derive(Debug)]
pub(crate) struct Reservoir {
    wanted: usize,
    seen: u64,
    rng: SplitMix64,
    indices: Vec<u64>,
    records: Vec<u8>,
}

impl Reservoir {
    /// A reservoir of `wanted` records.
    pub(crate) fn new(wanted: usize) -> Self {
        Reservoir {
            wanted,
            seen: 0,
            rng: SplitMix64::new(SAMPLE_SEED),
            indices: Vec::new(),
            records: Vec::new(),
        }
    }

    /// Offers the next record of the file (in file order).
    pub(crate) fn offer(&mut self, record: &[u8]) {
        let index = self.seen;
        self.seen += 1;
        if self.wanted == 0 {
            return;
        }
        if self.indices.len() < self.wanted {
            self.indices.push(index);
            self.records.extend_from_slice(record);
            return;
        }
        // A uniform slot in 0..=index (the high half of a 128-bit product).
        let slot = ((self.rng.next_u64() as u128 * (index as u128 + 1)) >> 64) as usize;
        if slot < self.wanted {
            self.indices[slot] = index;
            let length = record.len();
            self.records[slot * length..(slot + 1) * length].copy_from_slice(record);
        }
    }

    /// The kept points with a valid position, in file order, read by
    /// `stream` once its whole-file decisions are made.
    pub(crate) fn resolve(self, stream: &PointStream) -> Result<Sample> {
        let length = stream.record_length();
        let mut order: Vec<usize> = (0..self.indices.len()).collect();
        order.sort_unstable_by_key(|&k| self.indices[k]);
        let mut sample = Sample {
            points: self.seen,
            ..Sample::default()
        };
        for k in order {
            let record = &self.records[k * length..(k + 1) * length];
            let position = stream.position(record);
            if !is_valid_position(&position) {
                continue;
            }
            let index = self.indices[k];
            sample.indices.push(index);
            sample.positions.push(position);
            sample.before.push(stream.color(record, index)?);
        }
        Ok(sample)
    }
}

/// A uniform random sample of a streamed cloud's valid points, in file
/// order, before and after the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sample {
    /// The cloud's points, of which these were drawn (valid or not).
    pub points: u64,
    /// Each kept point's index in the file, ascending.
    pub indices: Vec<u64>,
    /// Their positions, as the whole-file reader gives them.
    pub positions: Vec<[f32; 3]>,
    /// Their colors in the input.
    pub before: Vec<[u8; 3]>,
    /// Their colors in the output, once it is written (else empty).
    pub after: Vec<[u8; 3]>,
}

impl Sample {
    /// What a sample of `wanted` records of `record_length` bytes holds at
    /// most, bytes: the records while the scan keeps them, then each point's
    /// index, position and two colors.
    pub fn bytes_for(wanted: usize, record_length: usize) -> u64 {
        wanted as u64 * (record_length as u64 + 8 + 12 + 6)
    }
}
