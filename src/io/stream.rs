//! Any cloud file a run within a memory budget streams (SPEC §10): LAS,
//! LAZ and COPC through their frame, binary PLY and binary PCD as fixed
//! records; one face for the tiles. Ascii bodies and PCD's
//! binary_compressed (one LZF block of whole columns) are refused with
//! what to do instead.

use super::decisions::FileDecisions;
use super::encoding::{Container, Encoding};
use super::las::{CoordinateSystem, LasStream};
use super::pcd::PcdFile;
use super::ply::PlyFile;
use super::records::RecordStream;
use super::source::{Input, Sink};
use crate::error::Result;
use crate::tiles::Scratch;

/// How a compressed input's (LAZ, COPC) records are decoded for a run's
/// passes; an uncompressed input's are read as they are.
pub enum Decoding<'a> {
    /// Each pass decodes them (natively a chunk per thread).
    EachPass,
    /// The scan decodes them once and keeps them in the scratch space (as
    /// `records.bin`), for the later passes to read plainly: for a decoder
    /// with one thread (wasm), where decoding is most of a pass.
    Once(&'a dyn Scratch),
    /// Decoded already, elsewhere (other instances, a range of chunks each:
    /// `LasStream::decode_range`), every record in order: every pass reads
    /// them plainly.
    Done(Input),
}

/// A cloud file read and written in batches of records.
#[derive(Debug)]
pub enum PointStream {
    /// LAS, LAZ or COPC (its frame is large: boxed).
    Las(Box<LasStream>),
    /// Binary PLY or binary PCD.
    Records(RecordStream),
}

impl PointStream {
    /// Opens `input` and makes the whole-file decisions (SPEC §9) in one
    /// pass over its records; `each` sees every record's coordinates and
    /// bytes in that pass (what a caller plans tiles from). A compressed
    /// input's (LAZ, COPC) records are decoded as `decoding` says.
    pub fn open(
        input: Input,
        each: &mut dyn FnMut([f64; 3], &[u8]),
        decoding: Decoding,
    ) -> Result<Self> {
        if let (Decoding::Done(_), Container::Ply | Container::Pcd) =
            (&decoding, container(&input)?)
        {
            return Err(crate::Error::LengthMismatch {
                what: format!(
                    "records decoded elsewhere were given for {}, which is not compressed",
                    input.name()
                ),
            });
        }
        Ok(match container(&input)? {
            Container::Las => PointStream::Las(Box::new(LasStream::open(input, each, decoding)?)),
            Container::Ply => {
                let (frame, codec) = PlyFile::open_records(&input)?;
                PointStream::Records(RecordStream::open(input, frame, codec, each)?)
            }
            Container::Pcd => {
                let (frame, codec) = PcdFile::open_records(&input)?;
                PointStream::Records(RecordStream::open(input, frame, codec, each)?)
            }
        })
    }

    /// Opens `input` with the whole-file decisions already made (by a plan
    /// that opened it before): no pass over the records.
    pub fn open_decided(input: Input, decisions: FileDecisions) -> Result<Self> {
        let frame_and_codec = match container(&input)? {
            Container::Las => {
                return Ok(PointStream::Las(Box::new(LasStream::open_decided(
                    input, decisions,
                )?)));
            }
            Container::Ply => PlyFile::open_records(&input)?,
            Container::Pcd => PcdFile::open_records(&input)?,
        };
        let (frame, codec) = frame_and_codec;
        Ok(PointStream::Records(RecordStream::open_decided(
            input, frame, codec, decisions,
        )))
    }

    /// A compressed `input`'s points split into at most `parts` ranges of
    /// whole chunks (`(first point, points)`) for other instances to decode
    /// ([`Decoding::Done`]); none if it is not compressed or its chunks
    /// cannot be decoded apart.
    pub fn decode_ranges(input: Input, parts: usize) -> Result<Option<Vec<(u64, u64)>>> {
        Ok(match container(&input)? {
            Container::Las => LasStream::framed(input)?.decode_ranges(parts),
            Container::Ply | Container::Pcd => None,
        })
    }

    /// Bytes of decoded records the passes read (kept in the scratch
    /// space, or decoded elsewhere).
    pub fn decoded_bytes(&self) -> u64 {
        match self {
            PointStream::Las(s) => s.decoded_bytes(),
            PointStream::Records(_) => 0,
        }
    }

    /// The number of points.
    pub fn points(&self) -> u64 {
        match self {
            PointStream::Las(s) => s.points(),
            PointStream::Records(s) => s.points(),
        }
    }

    /// Records a batch of a read or a write holds.
    pub fn batch_records(&self) -> usize {
        match self {
            PointStream::Las(s) => s.batch_records(),
            PointStream::Records(s) => s.batch_records(),
        }
    }

    /// Bytes per record.
    pub fn record_length(&self) -> usize {
        match self {
            PointStream::Las(s) => s.record_length(),
            PointStream::Records(s) => s.record_length(),
        }
    }

    /// The whole-file decisions: the origin and the color convention.
    pub fn decisions(&self) -> FileDecisions {
        match self {
            PointStream::Las(s) => s.decisions(),
            PointStream::Records(s) => s.decisions(),
        }
    }

    /// Positions taken from `origin` from now on (a set of files' origin,
    /// SPEC §11), on the axes [`PointStream::origin_axes`] gives.
    pub fn set_origin(&mut self, origin: [f64; 3]) {
        match self {
            PointStream::Las(s) => s.set_origin(origin),
            PointStream::Records(s) => s.set_origin(origin),
        }
    }

    /// The axes a local origin is taken off: every axis of a LAS-family
    /// file, a PLY's or PCD's axes stored as doubles.
    pub fn origin_axes(&self) -> [bool; 3] {
        match self {
            PointStream::Las(_) => [true; 3],
            PointStream::Records(s) => s.origin_axes(),
        }
    }

    /// The coordinate system the file names (a LAS-family file's VLRs and
    /// EVLRs; a PLY or PCD names none).
    pub fn coordinate_system(input: &Input) -> Result<CoordinateSystem> {
        match container(input)? {
            Container::Las => super::las::coordinate_system(input),
            Container::Ply | Container::Pcd => Ok(CoordinateSystem::default()),
        }
    }

    /// False for a cloud file without colors, read from its header alone
    /// (a LAS point format without RGB, a PLY vertex or PCD fields without
    /// them): what a set of files may leave out and copy unchanged.
    pub fn has_colors(input: &Input) -> Result<bool> {
        let checked = match container(input)? {
            Container::Las => super::las::header_extent(input).map(drop),
            Container::Ply => PlyFile::open_records(input).map(drop),
            Container::Pcd => PcdFile::open_records(input).map(drop),
        };
        match checked {
            Err(crate::Error::NoColors { .. } | crate::Error::MissingColor) => Ok(false),
            // An ascii body's colors were found before it was refused.
            Ok(()) | Err(crate::Error::NotStreamable { .. }) => Ok(true),
            Err(e) => Err(e),
        }
    }

    /// The file's encoding (the output's).
    pub fn encoding(&self) -> Encoding {
        match self {
            PointStream::Las(s) if s.is_compressed() => Encoding::Laz,
            PointStream::Las(_) => Encoding::Las,
            PointStream::Records(s) => s.encoding(),
        }
    }

    /// Calls `visit` with each batch of records in file order and the
    /// index of its first point.
    pub fn for_each_batch(&self, visit: &mut dyn FnMut(u64, &[u8]) -> Result<()>) -> Result<()> {
        self.for_each_batch_in(0..self.points(), visit)
    }

    /// [`PointStream::for_each_batch`] over the records `range` only:
    /// any range of fixed records ([`PointStream::reads_ranges`]), every
    /// record of a LAS-family file.
    pub fn for_each_batch_in(
        &self,
        range: std::ops::Range<u64>,
        visit: &mut dyn FnMut(u64, &[u8]) -> Result<()>,
    ) -> Result<()> {
        match self {
            PointStream::Las(_) if range != (0..self.points()) => {
                Err(crate::Error::LengthMismatch {
                    what: format!(
                        "a LAS-family file's records are read whole, not points {range:?}"
                    ),
                })
            }
            PointStream::Las(s) => s.for_each_batch(visit),
            PointStream::Records(s) => {
                s.for_each_batch_in(range, &mut |first, batch| visit(first, batch))
            }
        }
    }

    /// True when any range of records reads on its own (binary PLY and
    /// PCD: fixed records at known offsets).
    pub fn reads_ranges(&self) -> bool {
        matches!(self, PointStream::Records(_))
    }

    /// A record's position in the cloud the whole-file reader gives.
    pub fn position(&self, record: &[u8]) -> [f32; 3] {
        match self {
            PointStream::Las(s) => s.position(record),
            PointStream::Records(s) => s.position(record),
        }
    }

    /// Point `index`'s color as the whole-file reader gives it.
    pub fn color(&self, record: &[u8], index: u64) -> Result<[u8; 3]> {
        match self {
            PointStream::Las(s) => Ok(s.color(record)),
            PointStream::Records(s) => s.color(record, index),
        }
    }

    /// Writes a record's new color, as the whole-file codec does.
    pub fn set_color(&self, record: &mut [u8], color: [u8; 3]) {
        match self {
            PointStream::Las(s) => s.set_color(record, color),
            PointStream::Records(s) => s.set_color(record, color),
        }
    }

    /// Writes the file to `out` (opened for reading too: a COPC's
    /// hierarchy is fixed from what was written), reading the records
    /// again: `patch` gets each batch (with its first point's index) to
    /// change before it is written. The bytes are those the whole-file
    /// codec writes for the same changes.
    pub fn write(
        &self,
        out: &mut dyn Sink,
        patch: &mut dyn FnMut(u64, &mut [u8]) -> Result<()>,
    ) -> Result<()> {
        match self {
            PointStream::Las(s) => s.write(out, patch),
            PointStream::Records(s) => s.write(out, patch),
        }
    }
}

/// The container of `input`, from its first bytes.
fn container(input: &Input) -> Result<Container> {
    Container::sniff(&input.bytes_at(0, 16)?)
}
