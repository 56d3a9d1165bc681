//! Fixed-size point records, as binary PLY and binary PCD hold them, read
//! and written a batch at a time (SPEC §10 on one machine): the file's
//! header, the bytes before and after the points, and the points' records
//! in between, of which only the colors of smoothed points change.
//!
//! One `RecordCodec` per format says where a record keeps its position
//! and color; the whole-file readers decode with the same one, so a
//! streamed run gives the bytes the whole run writes.

use std::io::{BufReader, BufWriter, Read, Write};
use std::ops::Range;

use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::{Error, Result};
use crate::io::decisions::{FileDecisions, LocalOrigin};
use crate::io::encoding::Encoding;
use crate::io::source::{Input, Sink};

/// Where a format's point record (little-endian) keeps its position and
/// color.
pub(crate) trait RecordCodec: std::fmt::Debug + Send + Sync {
    /// Bytes per record.
    fn stride(&self) -> usize;

    /// Each axis's value as stored, in f64 (exact).
    fn coordinates(&self, record: &[u8]) -> [f64; 3];

    /// The axes stored as doubles, which a local origin is taken off.
    fn double_axes(&self) -> [bool; 3];

    /// The 16-bit color values whose convention the whole file decides
    /// (SPEC §9), if the record holds such.
    fn wide_rgb(&self, _record: &[u8]) -> Option<[u16; 3]> {
        None
    }

    /// Takes the whole file's 16-bit convention.
    fn decide_levels(&mut self, _levels: WideLevels) {}

    /// The position in the cloud: the coordinates less `origin`, in f32.
    fn position(&self, record: &[u8], origin: [f64; 3]) -> [f32; 3] {
        let c = self.coordinates(record);
        [0, 1, 2].map(|k| (c[k] - origin[k]) as f32)
    }

    /// The 8-bit color of point `index`, or what is wrong with it.
    fn color(&self, record: &[u8], index: u64) -> Result<[u8; 3]>;

    /// Writes a new color in the record's own representation.
    fn set_color(&self, record: &mut [u8], color: [u8; 3]);
}

/// SPEC §9: ⌊min⌋ over the finite values of each double axis; 0 on the
/// others.
pub(crate) fn local_origin<'a>(
    codec: &dyn RecordCodec,
    records: impl Iterator<Item = &'a [u8]>,
) -> [f64; 3] {
    let mut origin = LocalOrigin::default();
    records.for_each(|r| origin.add(codec.coordinates(r)));
    on_double_axes(&origin, codec)
}

/// The origin of the values seen, on the axes `codec` stores as doubles.
fn on_double_axes(origin: &LocalOrigin, codec: &dyn RecordCodec) -> [f64; 3] {
    let (o, double) = (origin.origin(), codec.double_axes());
    [0, 1, 2].map(|k| if double[k] { o[k] } else { 0.0 })
}

/// How a file around its point records is laid out, as its reader found it.
#[derive(Debug)]
pub(crate) struct RecordFrame {
    /// The header the whole run writes.
    pub header: Vec<u8>,
    /// Bytes copied unchanged between the header and the records (PLY
    /// elements before the vertices).
    pub before: Range<u64>,
    /// Where the records start, and how many there are.
    pub records_start: u64,
    pub count: u64,
    /// Bytes copied unchanged after the records (PLY elements after the
    /// vertices, PCD's zero padding).
    pub after: Range<u64>,
    /// For a big-endian file, the size of each scalar of a record in
    /// order: the records are turned little-endian to be read and back to
    /// be written.
    pub big_endian: Option<Vec<usize>>,
    /// The file's encoding (the output's).
    pub encoding: Encoding,
}

/// A binary PLY or PCD, read and written in batches of records.
#[derive(Debug)]
pub struct RecordStream {
    input: Input,
    frame: RecordFrame,
    codec: Box<dyn RecordCodec>,
    decisions: FileDecisions,
}

/// Records a batch holds.
const BATCH_RECORDS: usize = 1 << 16;

/// Reverses the bytes of each scalar (of sizes `sizes`, in order) of every
/// record of `stride` bytes: big-endian records to little and back.
pub(crate) fn swap_scalars(records: &mut [u8], stride: usize, sizes: &[usize]) {
    for record in records.chunks_exact_mut(stride) {
        let mut at = 0;
        for &size in sizes {
            record[at..at + size].reverse();
            at += size;
        }
    }
}

impl RecordStream {
    /// `input` with its frame and codec, its whole-file decisions made and
    /// its colors checked in one pass over its records; `each` sees every
    /// record's coordinates and its (little-endian) bytes in that pass.
    pub(crate) fn open(
        input: Input,
        frame: RecordFrame,
        codec: Box<dyn RecordCodec>,
        each: &mut dyn FnMut([f64; 3], &[u8]),
    ) -> Result<Self> {
        let mut stream = RecordStream {
            input,
            frame,
            codec,
            decisions: FileDecisions {
                origin: [0.0; 3],
                color_levels: WideLevels::EightBit,
            },
        };
        let (mut origin, mut wide) = (LocalOrigin::default(), WideLevelsScan::default());
        let stride = stream.codec.stride();
        // Every color must decode, as the whole-file reader checks (only a
        // float color can fail, whatever the 16-bit convention).
        stream.for_each_batch(&mut |first, records| {
            for (i, record) in records.chunks_exact(stride).enumerate() {
                stream.codec.color(record, first + i as u64)?;
                let c = stream.codec.coordinates(record);
                origin.add(c);
                if let Some(rgb) = stream.codec.wide_rgb(record) {
                    wide.add(rgb);
                }
                each(c, record);
            }
            Ok(())
        })?;
        stream.decisions = FileDecisions {
            origin: on_double_axes(&origin, stream.codec.as_ref()),
            color_levels: wide.decide(),
        };
        stream.codec.decide_levels(stream.decisions.color_levels);
        Ok(stream)
    }

    /// `input` with the decisions a plan made when it opened it.
    pub(crate) fn open_decided(
        input: Input,
        frame: RecordFrame,
        mut codec: Box<dyn RecordCodec>,
        decisions: FileDecisions,
    ) -> Self {
        codec.decide_levels(decisions.color_levels);
        RecordStream {
            input,
            frame,
            codec,
            decisions,
        }
    }

    /// The number of points.
    pub fn points(&self) -> u64 {
        self.frame.count
    }

    /// Records a batch of a read or a write holds.
    pub fn batch_records(&self) -> usize {
        BATCH_RECORDS
    }

    /// Bytes per record.
    pub fn record_length(&self) -> usize {
        self.codec.stride()
    }

    /// The file's encoding.
    pub fn encoding(&self) -> Encoding {
        self.frame.encoding
    }

    /// The whole-file decisions.
    pub fn decisions(&self) -> FileDecisions {
        self.decisions
    }

    /// Positions taken from `origin` on the axes stored as doubles (a set
    /// of files' origin, SPEC §11); the others stay as stored.
    pub fn set_origin(&mut self, origin: [f64; 3]) {
        let double = self.codec.double_axes();
        self.decisions.origin = [0, 1, 2].map(|k| if double[k] { origin[k] } else { 0.0 });
    }

    /// The axes an origin is taken off (those stored as doubles).
    pub fn origin_axes(&self) -> [bool; 3] {
        self.codec.double_axes()
    }

    /// Calls `visit` with each batch of records (little-endian) in file
    /// order and the index of its first point.
    pub fn for_each_batch(
        &self,
        visit: &mut dyn FnMut(u64, &mut [u8]) -> Result<()>,
    ) -> Result<()> {
        self.for_each_batch_in(0..self.frame.count, visit)
    }

    /// [`RecordStream::for_each_batch`] over the records `range` only.
    pub fn for_each_batch_in(
        &self,
        range: Range<u64>,
        visit: &mut dyn FnMut(u64, &mut [u8]) -> Result<()>,
    ) -> Result<()> {
        let stride = self.record_length();
        let end = range.end.min(self.frame.count);
        let count = end.saturating_sub(range.start);
        let mut batch = vec![0u8; (BATCH_RECORDS as u64).min(count.max(1)) as usize * stride];
        let at = self.frame.records_start + range.start * stride as u64;
        self.input.at(at, |source| {
            let mut reader = BufReader::with_capacity(1 << 20, source);
            for start in (range.start..end).step_by(BATCH_RECORDS) {
                let n = (end - start).min(BATCH_RECORDS as u64) as usize;
                let records = &mut batch[..n * stride];
                let read = reader.read_exact(records);
                read.map_err(|e| self.input.error(e))?;
                if let Some(sizes) = &self.frame.big_endian {
                    swap_scalars(records, stride, sizes);
                }
                visit(start, records)?;
            }
            Ok(())
        })
    }

    /// A record's position in the cloud the whole-file reader gives.
    pub fn position(&self, record: &[u8]) -> [f32; 3] {
        self.codec.position(record, self.decisions.origin)
    }

    /// A record's color as the whole-file reader gives it (checked when
    /// the file was opened).
    pub fn color(&self, record: &[u8], index: u64) -> Result<[u8; 3]> {
        self.codec.color(record, index)
    }

    /// Writes a record's new color, as the whole-file codec does.
    pub fn set_color(&self, record: &mut [u8], color: [u8; 3]) {
        self.codec.set_color(record, color)
    }

    /// Writes the file to `out`, reading the records again: `patch` gets
    /// each batch (little-endian, with its first point's index) to change
    /// before it is written. The bytes are those the whole-file codec
    /// writes for the same changes.
    pub fn write(
        &self,
        out: &mut dyn Sink,
        patch: &mut dyn FnMut(u64, &mut [u8]) -> Result<()>,
    ) -> Result<()> {
        let out_error = |e: std::io::Error| Error::Io {
            path: "the output".into(),
            message: e.to_string(),
        };
        let mut writer = BufWriter::with_capacity(1 << 20, out);
        writer.write_all(&self.frame.header).map_err(out_error)?;
        self.copy(&self.frame.before, &mut writer)?;
        let stride = self.record_length();
        self.for_each_batch(&mut |first, records| {
            patch(first, records)?;
            if let Some(sizes) = &self.frame.big_endian {
                swap_scalars(records, stride, sizes);
            }
            writer.write_all(records).map_err(out_error)
        })?;
        self.copy(&self.frame.after, &mut writer)?;
        writer.flush().map_err(out_error)
    }

    /// Copies the input's bytes `range` to `out` unchanged.
    fn copy(&self, range: &Range<u64>, out: &mut impl Write) -> Result<()> {
        self.input.at(range.start, |source| {
            let mut bytes = BufReader::with_capacity(1 << 20, source).take(range.end - range.start);
            std::io::copy(&mut bytes, out).map_err(|e| self.input.error(e))?;
            Ok(())
        })
    }
}

/// Parses the header at the start of `input` with `parse`, reading a
/// megabyte of it first and more (up to 64 MiB) only when the header runs
/// past that.
pub(crate) fn parse_head<T>(input: &Input, parse: impl Fn(&[u8]) -> Result<T>) -> Result<T> {
    let head = input.bytes_at(0, 1 << 20)?;
    match parse(&head) {
        Err(_) if (head.len() as u64) < input.len() => parse(&input.bytes_at(0, 64 << 20)?),
        parsed => parsed,
    }
}
