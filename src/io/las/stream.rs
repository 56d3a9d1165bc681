//! LAS, LAZ and COPC streamed: the frame (head, tail, chunks, hierarchy)
//! held, the point records read and written a batch at a time, so a run
//! within a memory budget (SPEC §10) never holds the file. The local origin
//! comes from the header (SPEC §11); the color convention (§9) is decided by
//! a first pass over every record when the file is opened.

use std::io::{BufReader, Read, Seek};

use laz::{LasZipDecompressor, LazVlr};

use super::frame::Frame;
use super::layout::{RecordLayout, bad};
use super::laz_checks::guarded;
use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::Result;
use crate::io::decisions::FileDecisions;
use crate::io::source::{Input, Sink, Source};

/// A LAS, LAZ or COPC file, read and written in batches of records.
#[derive(Debug)]
pub struct LasStream {
    input: Input,
    frame: Frame,
    decisions: FileDecisions,
}

/// The point records of a file, in order, from a source at the start of
/// its point data.
pub(super) enum Records<'a, R: Read + Seek + Send + Sync + 'a> {
    Plain(R),
    Laz(Box<LasZipDecompressor<'a, R>>),
    /// Natively, a LAZ with a chunk table decodes its chunks in parallel
    /// (the same records; a batch spans many chunks).
    #[cfg(not(target_arch = "wasm32"))]
    ParallelLaz(Box<laz::ParLasZipDecompressor<R>>),
}

impl<'a, R: Read + Seek + Send + Sync + 'a> Records<'a, R> {
    /// The records of a file with laszip VLR `vlr` (none: uncompressed)
    /// from `source`, at the start of its point data `data_start`: a LAZ
    /// natively decoded a chunk per thread through its chunk table, else
    /// (no table: old LASzip's variable chunks) in order.
    pub(super) fn open(vlr: Option<&LazVlr>, mut source: R, data_start: u64) -> Result<Self> {
        let Some(vlr) = vlr else {
            return Ok(Records::Plain(source));
        };
        #[cfg(not(target_arch = "wasm32"))]
        let parallel = has_chunk_table(&mut source, data_start, vlr);
        (source.seek(std::io::SeekFrom::Start(data_start)))
            .map_err(|e| bad(format!("LAZ point data: {e}")))?;
        #[cfg(not(target_arch = "wasm32"))]
        if parallel {
            let d = guarded(|| laz::ParLasZipDecompressor::new(source, vlr.clone()))
                .map_err(|e| bad(format!("LAZ point data: {e}")))?;
            return Ok(Records::ParallelLaz(Box::new(d)));
        }
        Self::in_order(vlr, source)
    }

    /// A LAZ's records decoded in order, chunk after chunk: what names a
    /// corrupt stream best (the parallel decoder may only see a chunk table
    /// that does not fit).
    pub(super) fn in_order(vlr: &LazVlr, source: R) -> Result<Self> {
        Ok(Records::Laz(Box::new(
            guarded(|| LasZipDecompressor::new(source, vlr.clone()))
                .map_err(|e| bad(format!("LAZ point data: {e}")))?,
        )))
    }

    /// Fills `batch` with the next whole records.
    pub(super) fn read(&mut self, batch: &mut [u8]) -> Result<()> {
        match self {
            Records::Plain(r) => r
                .read_exact(batch)
                .map_err(|e| bad(format!("LAS point data: {e}"))),
            Records::Laz(d) => guarded(|| Ok(d.decompress_many(batch)?))
                .map_err(|e| bad(format!("LAZ point data: {e}"))),
            #[cfg(not(target_arch = "wasm32"))]
            Records::ParallelLaz(d) => guarded(|| d.decompress_many(batch))
                .map_err(|e| bad(format!("LAZ point data: {e}"))),
        }
    }
}

/// True when the LAZ whose point data start at `data_start` has a chunk
/// table that the parallel decoder can follow (the source is left
/// anywhere).
#[cfg(not(target_arch = "wasm32"))]
fn has_chunk_table<R: Read + Seek>(source: &mut R, data_start: u64, vlr: &LazVlr) -> bool {
    guarded(|| {
        source.seek(std::io::SeekFrom::Start(data_start))?;
        laz::laszip::ChunkTable::read_from(&mut *source, vlr)
    })
    .is_ok()
}

impl LasStream {
    /// Reads `input`'s frame and makes the whole-file decisions in one pass
    /// over its records; `each` sees every record's scaled coordinates in
    /// that pass (what a caller plans tiles from).
    pub fn open(input: Input, each: &mut dyn FnMut([f64; 3])) -> Result<Self> {
        let mut stream = Self::framed(input)?;
        let layout = stream.frame.layout;
        let mut wide = WideLevelsScan::default();
        stream.for_each_batch(&mut |_, records| {
            for record in records.chunks_exact(layout.record_length) {
                wide.add(layout.rgb(record));
                each(layout.coordinates(record));
            }
            Ok(())
        })?;
        stream.decisions = FileDecisions {
            origin: layout.origin,
            color_levels: wide.decide(),
        };
        Ok(stream)
    }

    /// `input` with the whole-file decisions already made (by a plan that
    /// opened it before): no pass over the records.
    pub fn open_decided(input: Input, decisions: FileDecisions) -> Result<Self> {
        let mut stream = Self::framed(input)?;
        stream.decisions = decisions;
        Ok(stream)
    }

    /// The file with its frame read, before any decision.
    fn framed(input: Input) -> Result<Self> {
        let file_len = input.len();
        let header = input.bytes_at(0, 375)?;
        let layout = RecordLayout::of_header(&header, file_len as usize)?;
        let head = input.bytes_at(0, layout.data_start as u64)?;
        if head.len() < layout.data_start {
            return Err(bad(format!(
                "the point data start at byte offset {}, past the end of the file ({file_len} bytes)",
                layout.data_start
            )));
        }
        let frame = input.at(0, |source| {
            Frame::read(&head, layout, file_len, source, |_| Ok(()))
        })?;
        Ok(LasStream {
            input,
            frame,
            decisions: FileDecisions {
                origin: [0.0; 3],
                color_levels: WideLevels::EightBit,
            },
        })
    }

    /// The number of points.
    pub fn points(&self) -> u64 {
        self.frame.layout.count as u64
    }

    /// True for LAZ (and COPC).
    pub fn is_compressed(&self) -> bool {
        self.frame.vlr.is_some()
    }

    /// Records a batch of a read or a write holds.
    pub fn batch_records(&self) -> usize {
        self.frame.batch_records()
    }

    /// Bytes per record.
    pub fn record_length(&self) -> usize {
        self.frame.layout.record_length
    }

    /// The whole-file decisions: the origin and the color convention.
    pub fn decisions(&self) -> FileDecisions {
        self.decisions
    }

    /// Calls `read` with the records from the first.
    fn with_records<T>(
        &self,
        read: impl FnOnce(&mut Records<'_, BufReader<&mut Box<dyn Source>>>) -> Result<T>,
    ) -> Result<T> {
        let start = self.frame.layout.data_start as u64;
        self.input.at(start, |source| {
            let source = BufReader::with_capacity(1 << 20, source);
            read(&mut Records::open(self.frame.vlr.as_ref(), source, start)?)
        })
    }

    /// Calls `visit` with each batch of records in file order and the index
    /// of its first point.
    pub fn for_each_batch(&self, visit: &mut dyn FnMut(u64, &[u8]) -> Result<()>) -> Result<()> {
        let (count, length) = (self.frame.layout.count, self.record_length());
        let per_batch = self.batch_records();
        let mut batch = vec![0u8; per_batch.min(count.max(1)) * length];
        self.with_records(|records| {
            for start in (0..count).step_by(per_batch) {
                let n = (count - start).min(per_batch);
                records.read(&mut batch[..n * length])?;
                visit(start as u64, &batch[..n * length])?;
            }
            Ok(())
        })
    }

    /// A record's position in the cloud the whole-file reader gives.
    pub fn position(&self, record: &[u8]) -> [f32; 3] {
        self.frame.layout.position(record, self.decisions.origin)
    }

    /// A record's color as the whole-file reader gives it.
    pub fn color(&self, record: &[u8]) -> [u8; 3] {
        self.frame
            .layout
            .rgb(record)
            .map(|v| self.decisions.color_levels.level(v))
    }

    /// Writes a record's new color, as [`LasFile::set_colors`](super::LasFile::set_colors) does.
    pub fn set_color(&self, record: &mut [u8], color: [u8; 3]) {
        self.frame
            .layout
            .set_rgb(record, color, self.decisions.color_levels);
    }

    /// Writes the file to `out`, reading the records again: `patch` gets
    /// each batch (with its first point's index) to change before it is
    /// written. The bytes are those [`LasFile::to_bytes`](super::LasFile::to_bytes)
    /// gives for the same changes.
    pub fn write(
        &self,
        mut out: &mut dyn Sink,
        patch: &mut dyn FnMut(u64, &mut [u8]) -> Result<()>,
    ) -> Result<()> {
        let mut first = 0u64;
        let length = self.record_length();
        self.with_records(|records| {
            self.frame
                .write(&mut out, self.batch_records(), &mut |batch| {
                    records.read(batch)?;
                    patch(first, batch)?;
                    first += (batch.len() / length) as u64;
                    Ok(())
                })
        })
    }
}
