//! LAS, LAZ and COPC streamed: the frame (head, tail, chunks, hierarchy)
//! held, the point records read and written a batch at a time, so a run
//! within a memory budget (SPEC §10) never holds the file. The whole-file
//! decisions of SPEC §9 (the local origin, the color convention) are made
//! by a first pass over every record when the file is opened.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use laz::{LasZipDecompressor, LazVlr};

use super::frame::Frame;
use super::{RecordLayout, bad, guarded};
use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::{Error, Result};
use crate::io::{FileDecisions, LocalOrigin};

/// A LAS, LAZ or COPC file on disk, read and written in batches of records.
#[derive(Debug)]
pub struct LasStream {
    path: PathBuf,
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
    /// from `open()`: a LAZ natively decoded a chunk per thread through its
    /// chunk table, else (no table: old LASzip's variable chunks) in order.
    pub(super) fn open(vlr: Option<&LazVlr>, open: impl Fn() -> Result<R>) -> Result<Self> {
        let Some(vlr) = vlr else {
            return Ok(Records::Plain(open()?));
        };
        #[cfg(not(target_arch = "wasm32"))]
        {
            let source = open()?;
            if let Ok(d) = guarded(|| laz::ParLasZipDecompressor::new(source, vlr.clone())) {
                return Ok(Records::ParallelLaz(Box::new(d)));
            }
        }
        Self::in_order(vlr, open()?)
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

impl LasStream {
    /// Opens `path`, reads its frame, and makes the whole-file decisions in
    /// one pass over its records; `each` sees every record's scaled
    /// coordinates in that pass (what a caller plans tiles from).
    pub fn open(path: impl AsRef<Path>, each: &mut dyn FnMut([f64; 3])) -> Result<Self> {
        let mut stream = Self::framed(path.as_ref())?;
        let layout = stream.frame.layout;
        let (mut origin, mut wide) = (LocalOrigin::default(), WideLevelsScan::default());
        stream.for_each_batch(&mut |_, records| {
            for record in records.chunks_exact(layout.record_length) {
                let c = layout.coordinates(record);
                origin.add(c);
                wide.add(layout.rgb(record));
                each(c);
            }
            Ok(())
        })?;
        stream.decisions = FileDecisions {
            origin: origin.origin(),
            color_levels: wide.decide(),
        };
        Ok(stream)
    }

    /// Opens `path` with the whole-file decisions already made (by a plan
    /// that opened it before): no pass over the records.
    pub fn open_decided(path: impl AsRef<Path>, decisions: FileDecisions) -> Result<Self> {
        let mut stream = Self::framed(path.as_ref())?;
        stream.decisions = decisions;
        Ok(stream)
    }

    /// The file with its frame read, before any decision.
    fn framed(path: &Path) -> Result<Self> {
        let mut file = File::open(path).map_err(Error::io(path))?;
        let file_len = file.metadata().map_err(Error::io(path))?.len();
        let mut header = Vec::new();
        (&mut file)
            .take(375)
            .read_to_end(&mut header)
            .map_err(Error::io(path))?;
        let layout = RecordLayout::of_header(&header, file_len as usize)?;
        let mut head = vec![0; layout.data_start];
        (file.seek(SeekFrom::Start(0)))
            .and_then(|_| file.read_exact(&mut head))
            .map_err(Error::io(path))?;
        let frame = Frame::read(&head, layout, file_len, &mut file, |_| Ok(()))?;
        Ok(LasStream {
            path: path.to_path_buf(),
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

    fn records(&self) -> Result<Records<'static, BufReader<File>>> {
        let start = self.frame.layout.data_start as u64;
        Records::open(self.frame.vlr.as_ref(), || {
            let mut file = File::open(&self.path).map_err(Error::io(&self.path))?;
            file.seek(SeekFrom::Start(start))
                .map_err(Error::io(&self.path))?;
            Ok(BufReader::with_capacity(1 << 20, file))
        })
    }

    /// Calls `visit` with each batch of records in file order and the index
    /// of its first point.
    pub fn for_each_batch(&self, visit: &mut dyn FnMut(u64, &[u8]) -> Result<()>) -> Result<()> {
        let (count, length) = (self.frame.layout.count, self.record_length());
        let mut records = self.records()?;
        let per_batch = self.batch_records();
        let mut batch = vec![0u8; per_batch.min(count.max(1)) * length];
        for start in (0..count).step_by(per_batch) {
            let n = (count - start).min(per_batch);
            records.read(&mut batch[..n * length])?;
            visit(start as u64, &batch[..n * length])?;
        }
        Ok(())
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
        out: &mut File,
        patch: &mut dyn FnMut(u64, &mut [u8]) -> Result<()>,
    ) -> Result<()> {
        let mut records = self.records()?;
        let mut first = 0u64;
        let length = self.record_length();
        self.frame.write(out, self.batch_records(), &mut |batch| {
            records.read(batch)?;
            patch(first, batch)?;
            first += (batch.len() / length) as u64;
            Ok(())
        })
    }
}
