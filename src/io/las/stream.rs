//! LAS, LAZ and COPC streamed: the frame (head, tail, chunks, hierarchy)
//! held, the point records read and written a batch at a time, so a run
//! within a memory budget (SPEC §10) never holds the file. The local origin
//! comes from the header (SPEC §11); the color convention (§9) is decided by
//! a first pass over every record when the file is opened. A LAZ can keep
//! its records, decoded in that pass, in a run's scratch space: the later
//! passes then read them plainly instead of decoding again (for a decoder
//! with one thread, wasm's, decoding is most of a pass).

use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};

use laz::laszip::{ChunkTable, ChunkTableEntry};
use laz::{LasZipDecompressor, LazVlr};

use super::frame::{Frame, batch_len};
use super::layout::{RecordLayout, bad};
use super::laz_checks::{check_lone_chunk, guarded};
use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::Result;
use crate::io::decisions::FileDecisions;
use crate::io::source::{Input, Sink, Source};
use crate::io::stream::Decoding;

/// A LAS, LAZ or COPC file, read and written in batches of records.
#[derive(Debug)]
pub struct LasStream {
    input: Input,
    frame: Frame,
    decisions: FileDecisions,
    /// The records decoded by the first pass, when kept.
    decoded: Option<Input>,
}

/// The name of a stream's decoded records in a run's scratch space.
pub(crate) const DECODED_RECORDS: &str = "records.bin";

/// The point records of a file, in order, from its point data.
pub(super) struct Records<'a, R: Read + Seek + Send + Sync + 'a> {
    decoder: Decoder<'a, R>,
    layout: RecordLayout,
    vlr: Option<LazVlr>,
    /// Records given so far.
    given: u64,
}

enum Decoder<'a, R: Read + Seek + Send + Sync + 'a> {
    Plain(R),
    Laz(Box<LasZipDecompressor<'a, R>>),
    /// Natively, a LAZ whose chunk table fits its chunks decodes them in
    /// parallel (the same records; a batch spans many chunks).
    #[cfg(not(target_arch = "wasm32"))]
    ParallelLaz(Box<laz::ParLasZipDecompressor<R>>),
    /// Between a failed parallel decode and the decode in order.
    #[cfg(not(target_arch = "wasm32"))]
    Spent,
}

impl<'a, R: Read + Seek + Send + Sync + 'a> Records<'a, R> {
    /// The records of the file of header layout `layout` and laszip VLR
    /// `vlr` (none: uncompressed) in `source`: a LAZ natively decoded a
    /// chunk per thread when `parallel` (its chunk table fits its chunks,
    /// as [`Frame`] decided), else in order, chunk after chunk.
    pub(super) fn open(
        vlr: Option<&LazVlr>,
        layout: &RecordLayout,
        #[cfg_attr(target_arch = "wasm32", allow(unused_variables))] parallel: bool,
        mut source: R,
    ) -> Result<Self> {
        let data_start = layout.data_start as u64;
        let seek = |source: &mut R| {
            (source.seek(SeekFrom::Start(data_start)))
                .map(|_| ())
                .map_err(|e| bad(format!("point data: {e}")))
        };
        let decoder = match vlr {
            None => {
                seek(&mut source)?;
                Decoder::Plain(source)
            }
            #[cfg(not(target_arch = "wasm32"))]
            Some(vlr) if parallel => {
                seek(&mut source)?;
                let d = guarded(|| laz::ParLasZipDecompressor::new(source, vlr.clone()))
                    .map_err(|e| bad(format!("LAZ point data: {e}")))?;
                Decoder::ParallelLaz(Box::new(d))
            }
            Some(vlr) => {
                seek(&mut source)?;
                Decoder::Laz(in_order(vlr, source)?)
            }
        };
        Ok(Records {
            decoder,
            layout: *layout,
            vlr: vlr.cloned(),
            given: 0,
        })
    }

    /// Fills `batch` with the next whole records. A parallel decode that
    /// fails goes on in order from the file's first chunk (past the records
    /// given): a corrupt chunk is named as the decode in order names it.
    pub(super) fn read(&mut self, batch: &mut [u8]) -> Result<()> {
        let read = match &mut self.decoder {
            Decoder::Plain(r) => r
                .read_exact(batch)
                .map_err(|e| bad(format!("LAS point data: {e}"))),
            Decoder::Laz(d) => {
                // Fixed-size chunks are decoded a chunk at a time, so that
                // an error names the chunk (and its points) it is in.
                let length = self.layout.record_length;
                let chunk = self.vlr.as_ref().map_or(u64::MAX, fixed_chunk);
                let mut first = self.given;
                let mut pieces = &mut batch[..];
                while !pieces.is_empty() {
                    let in_chunk = (chunk - first % chunk).min((pieces.len() / length) as u64);
                    let (piece, rest) = pieces.split_at_mut(in_chunk as usize * length);
                    guarded(|| Ok(d.decompress_many(piece)?))
                        .map_err(|e| chunk_error(chunk, first, self.layout.count, e))?;
                    (first, pieces) = (first + in_chunk, rest);
                }
                Ok(())
            }
            #[cfg(not(target_arch = "wasm32"))]
            Decoder::ParallelLaz(d) => match guarded(|| d.decompress_many(batch)) {
                Ok(()) => Ok(()),
                Err(_) => return self.in_order_from_here().and_then(|()| self.read(batch)),
            },
            #[cfg(not(target_arch = "wasm32"))]
            Decoder::Spent => Err(bad("LAZ point data: the decoder failed")),
        };
        read?;
        self.given += (batch.len() / self.layout.record_length) as u64;
        Ok(())
    }

    /// Replaces the parallel decoder by one in order at the same record.
    #[cfg(not(target_arch = "wasm32"))]
    fn in_order_from_here(&mut self) -> Result<()> {
        let (Decoder::ParallelLaz(parallel), Some(vlr)) = (
            std::mem::replace(&mut self.decoder, Decoder::Spent),
            &self.vlr,
        ) else {
            return Err(bad("LAZ point data: no parallel decode to go on from"));
        };
        let mut source = parallel.into_inner();
        (source.seek(SeekFrom::Start(self.layout.data_start as u64)))
            .map_err(|e| bad(format!("LAZ point data: {e}")))?;
        let mut decoder = in_order(vlr, source)?;
        let length = self.layout.record_length;
        let mut skipped = vec![0u8; length * (self.given.min(1 << 16) as usize)];
        let mut left = self.given;
        while left > 0 {
            let n = left.min(1 << 16) as usize;
            guarded(|| Ok(decoder.decompress_many(&mut skipped[..n * length])?))
                .map_err(|e| bad(format!("LAZ point data: {e}")))?;
            left -= n as u64;
        }
        self.decoder = Decoder::Laz(decoder);
        Ok(())
    }
}

/// The points in each of a LAZ's chunks, for fixed-size chunks; else
/// `u64::MAX` (one run of points, as far as naming goes).
fn fixed_chunk(vlr: &LazVlr) -> u64 {
    match vlr.uses_variable_size_chunks() {
        false => vlr.chunk_size().max(1) as u64,
        true => u64::MAX,
    }
}

/// A decoding error at point `first` of a file of `count` points in
/// chunks of `chunk` points: the chunk and its points named (for
/// variable-size chunks, the point data).
fn chunk_error(chunk: u64, first: u64, count: u64, e: impl std::fmt::Display) -> crate::Error {
    match chunk {
        u64::MAX => bad(format!("LAZ point data: {e}")),
        _ => bad(format!(
            "LAZ chunk {} (points {} to {}): {e}",
            first / chunk,
            first / chunk * chunk,
            ((first / chunk + 1) * chunk).min(count) - 1
        )),
    }
}

/// A LAZ's records decoded in order, chunk after chunk, from `source` at
/// the start of its point data.
fn in_order<'a, R: Read + Seek + Send + Sync + 'a>(
    vlr: &LazVlr,
    source: R,
) -> Result<Box<LasZipDecompressor<'a, R>>> {
    Ok(Box::new(
        guarded(|| LasZipDecompressor::new(source, vlr.clone()))
            .map_err(|e| bad(format!("LAZ point data: {e}")))?,
    ))
}

/// Decodes one LAZ chunk of variable size, `chunk` its bytes alone (as a
/// COPC node's hierarchy entry locates them), holding `points` records,
/// into `out`: framed as a LAZ point data block of one chunk (the chunk
/// table's offset, the chunk, a chunk table of one entry) for the laszip
/// decoder.
fn decode_lone_chunk(vlr: &LazVlr, chunk: &[u8], points: u64, out: &mut [u8]) -> Result<()> {
    check_lone_chunk(vlr, chunk, points)?;
    let mut data = Vec::with_capacity(chunk.len() + 64);
    data.extend_from_slice(&(8 + chunk.len() as i64).to_le_bytes());
    data.extend_from_slice(chunk);
    let mut table = ChunkTable::with_capacity(1);
    table.push(ChunkTableEntry {
        point_count: points,
        byte_count: chunk.len() as u64,
    });
    (table.write_to(&mut data, vlr)).map_err(|e| bad(format!("its chunk table: {e}")))?;
    let mut decoder = in_order(vlr, std::io::Cursor::new(data))?;
    guarded(|| Ok(decoder.decompress_many(out)?)).map_err(|e| bad(e.to_string()))
}

/// A COPC node that holds points: its key, its points' place in the
/// file's point order (its chunk's), where its chunk is, and its cube in
/// the file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CopcNode {
    /// (depth, x, y, z).
    pub key: [i32; 4],
    /// The index of its first point in the file.
    pub first: u64,
    /// Its points.
    pub points: u64,
    /// Its chunk's file offset.
    pub offset: u64,
    /// Its chunk's byte size.
    pub bytes: u64,
    /// Its cube's lower corner.
    pub min: [f64; 3],
    /// Its cube's upper corner.
    pub max: [f64; 3],
}

impl CopcNode {
    /// True when the node's cube meets the closed box `min..=max`.
    pub fn meets(&self, min: [f64; 3], max: [f64; 3]) -> bool {
        (0..3).all(|k| self.min[k] <= max[k] && min[k] <= self.max[k])
    }
}

impl LasStream {
    /// Reads `input`'s frame and makes the whole-file decisions in one pass
    /// over its records; `each` sees every record's scaled coordinates and
    /// its bytes in that pass (what a caller plans tiles from).
    /// A LAZ's records are decoded as `decoding` says.
    pub fn open(
        input: Input,
        each: &mut dyn FnMut([f64; 3], &[u8]),
        decoding: Decoding,
    ) -> Result<Self> {
        let mut stream = Self::framed(input)?;
        let layout = stream.frame.layout;
        let mut wide = WideLevelsScan::default();
        let keep = match decoding {
            Decoding::Once(scratch) if stream.is_compressed() => Some(scratch),
            Decoding::Done(records) => {
                stream.decoded_elsewhere(records)?;
                None
            }
            _ => None,
        };
        let mut kept = match keep {
            Some(scratch) => Some(BufWriter::with_capacity(
                1 << 20,
                scratch.create(DECODED_RECORDS)?,
            )),
            None => None,
        };
        let scanned = stream.for_each_batch(&mut |_, records| {
            for record in records.chunks_exact(layout.record_length) {
                wide.add(layout.rgb(record));
                each(layout.coordinates(record), record);
            }
            match (&mut kept, keep) {
                (Some(file), Some(scratch)) => {
                    (file.write_all(records)).map_err(|e| scratch.error(DECODED_RECORDS, e))
                }
                _ => Ok(()),
            }
        });
        if let (Some(file), Some(scratch)) = (kept, keep) {
            let closed = scanned.and_then(|()| {
                let mut file = (file.into_inner())
                    .map_err(|e| scratch.error(DECODED_RECORDS, e.into_error()))?;
                file.flush()
                    .map_err(|e| scratch.error(DECODED_RECORDS, e))?;
                drop(file);
                let source = scratch.open_source(DECODED_RECORDS)?;
                stream.decoded = Some(Input::new(scratch.locate(DECODED_RECORDS), source)?);
                Ok(())
            });
            if closed.is_err() {
                let _ = scratch.remove(DECODED_RECORDS);
            }
            closed?;
        } else {
            scanned?;
        }
        stream.decisions = FileDecisions {
            origin: layout.origin,
            color_levels: wide.decide(),
        };
        Ok(stream)
    }

    /// Takes `records`, decoded elsewhere, for every pass to read: all
    /// the file's records, in order.
    fn decoded_elsewhere(&mut self, records: Input) -> Result<()> {
        let layout = &self.frame.layout;
        let expected = layout.count * layout.record_length as u64;
        if !self.is_compressed() || records.len() != expected {
            return Err(bad(format!(
                "the records decoded elsewhere ({}) hold {} bytes, not the {} points of {} bytes of {}{}",
                records.name(),
                records.len(),
                layout.count,
                layout.record_length,
                self.input.name(),
                if self.is_compressed() {
                    ""
                } else {
                    ", which is not compressed"
                }
            )));
        }
        self.decoded = Some(records);
        Ok(())
    }

    /// Splits the points into at most `parts` ranges of whole chunks of
    /// about as many points, `(first point, points)`, for other instances
    /// to decode ([`LasStream::decode_range`]); none for an uncompressed
    /// file or a LAZ whose chunks cannot be decoded apart (its chunk table
    /// does not fit them).
    pub fn decode_ranges(&self, parts: usize) -> Option<Vec<(u64, u64)>> {
        let vlr = self.frame.vlr.as_ref().filter(|_| self.frame.parallel)?;
        let count = self.points();
        let chunks = match &self.frame.chunk_points {
            Some(points) => points.clone(),
            None => {
                let size = u64::from(vlr.chunk_size()).max(1);
                (0..count.div_ceil(size))
                    .map(|k| size.min(count - k * size))
                    .collect()
            }
        };
        let share = count.div_ceil(parts.max(1) as u64);
        let (mut ranges, mut first, mut taken) = (Vec::new(), 0, 0);
        for points in chunks {
            taken += points;
            if taken >= share {
                ranges.push((first, taken));
                (first, taken) = (first + taken, 0);
            }
        }
        if taken > 0 {
            ranges.push((first, taken));
        }
        Some(ranges)
    }

    /// Decodes the `points` records from point `first` (a range of
    /// [`LasStream::decode_ranges`]) into `out`, plainly, a chunk at a
    /// time; `progress` is told the points done. A corrupt chunk is named
    /// as the decode in order names it.
    pub fn decode_range(
        &self,
        first: u64,
        points: u64,
        out: &mut dyn Write,
        progress: &mut dyn FnMut(u64),
    ) -> Result<()> {
        let (layout, count) = (&self.frame.layout, self.points());
        let vlr = (self.frame.vlr.as_ref())
            .filter(|_| self.frame.parallel)
            .ok_or_else(|| bad("its chunks cannot be decoded apart (uncompressed, or a chunk table that does not fit its chunks)"))?;
        if first.checked_add(points).is_none_or(|end| end > count) {
            return Err(bad(format!(
                "points {first} to {} are past its {count} points",
                first.saturating_add(points)
            )));
        }
        let length = layout.record_length;
        self.input.at(layout.data_start as u64, |source| {
            let source = BufReader::with_capacity(1 << 20, source);
            let chunk = fixed_chunk(vlr);
            let mut decoder = in_order(vlr, source)?;
            guarded(|| decoder.seek(first)).map_err(|e| chunk_error(chunk, first, count, e))?;
            // A batch never spans two fixed-size chunks.
            let per_batch = chunk.clamp(1, 1 << 16);
            let mut batch = vec![0u8; per_batch.min(points) as usize * length];
            let mut done = 0;
            while done < points {
                let at = first + done;
                let n = (per_batch - at % per_batch).min(points - done) as usize;
                let records = &mut batch[..n * length];
                guarded(|| Ok(decoder.decompress_many(records)?))
                    .map_err(|e| chunk_error(chunk, at, count, e))?;
                (out.write_all(records)).map_err(|e| bad(format!("writing its records: {e}")))?;
                done += n as u64;
                progress(done);
            }
            Ok(())
        })
    }

    /// A COPC's nodes that hold points, in hierarchy order (SPEC §11);
    /// none for any other file.
    pub fn copc_nodes(&self) -> Option<Vec<CopcNode>> {
        let hierarchy = self.frame.copc.as_ref()?;
        let chunk_points = self.frame.chunk_points.as_ref()?;
        let mut firsts = Vec::with_capacity(chunk_points.len());
        let mut first = 0;
        for &points in chunk_points {
            firsts.push(first);
            first += points;
        }
        Some(
            (hierarchy.nodes().iter())
                .map(|entry| {
                    let (min, max) = hierarchy.cube(entry.key);
                    CopcNode {
                        key: entry.key,
                        first: firsts[entry.chunk],
                        points: chunk_points[entry.chunk],
                        offset: entry.offset,
                        bytes: entry.bytes,
                        min,
                        max,
                    }
                })
                .collect(),
        )
    }

    /// The COPC nodes, of every depth, whose cubes meet the closed box
    /// `min..=max` (the file's coordinates), in hierarchy order: the only
    /// nodes that can hold its points (SPEC §11); none for a file that is
    /// not a COPC.
    pub fn copc_nodes_meeting(&self, min: [f64; 3], max: [f64; 3]) -> Option<Vec<CopcNode>> {
        Some(
            (self.copc_nodes()?.into_iter())
                .filter(|n| n.meets(min, max))
                .collect(),
        )
    }

    /// Decodes `node`'s records (whole, plainly) onto the end of `out`,
    /// reading only its chunk (besides what [`LasStream::framed`] read); a
    /// point outside its node's cube is an error naming the node (COPC's
    /// rule, which reads by bounds trust). `node` is one of
    /// [`LasStream::copc_nodes`].
    pub fn read_copc_node(&self, node: &CopcNode, out: &mut Vec<u8>) -> Result<()> {
        let layout = &self.frame.layout;
        let vlr = (self.frame.vlr.as_ref()).ok_or_else(|| bad("a COPC without a laszip VLR"))?;
        let [d, x, y, z] = node.key;
        let chunk = self.input.bytes_at(node.offset, node.bytes)?;
        let start = out.len();
        out.resize(start + node.points as usize * layout.record_length, 0);
        decode_lone_chunk(vlr, &chunk, node.points, &mut out[start..])
            .map_err(|e| bad(format!("COPC node {d}-{x}-{y}-{z}: {e}")))?;
        // A rounding of the coordinates' scale is allowed past each face.
        let slack = layout.scale.map(f64::abs);
        for record in out[start..].chunks_exact(layout.record_length) {
            let c = layout.coordinates(record);
            if (0..3).any(|k| c[k] < node.min[k] - slack[k] || c[k] > node.max[k] + slack[k]) {
                return Err(bad(format!(
                    "COPC node {d}-{x}-{y}-{z} holds a point at ({}, {}, {}), outside its cube from ({}, {}, {}) to ({}, {}, {})",
                    c[0],
                    c[1],
                    c[2],
                    node.min[0],
                    node.min[1],
                    node.min[2],
                    node.max[0],
                    node.max[1],
                    node.max[2]
                )));
            }
        }
        Ok(())
    }

    /// Bytes of the decoded records the passes read, kept in the scratch
    /// space or decoded elsewhere (none: 0).
    pub fn decoded_bytes(&self) -> u64 {
        self.decoded.as_ref().map_or(0, Input::len)
    }

    /// `input` with the whole-file decisions already made (by a plan that
    /// opened it before): no pass over the records.
    pub fn open_decided(input: Input, decisions: FileDecisions) -> Result<Self> {
        let mut stream = Self::framed(input)?;
        stream.decisions = decisions;
        Ok(stream)
    }

    /// The file with its frame read, before any decision: to split its
    /// chunks ([`LasStream::decode_ranges`]) or decode a range of them.
    pub fn framed(input: Input) -> Result<Self> {
        Self::framed_walking(input, true)
    }

    /// A COPC framed for reads by nodes from an input fetched in pieces
    /// ([`Pieces`](crate::io::Pieces)): only its head, its chunk table and
    /// what follows (the EVLRs) are read, not every chunk; each node's
    /// chunk is checked when it is read ([`LasStream::read_copc_node`]).
    /// Refused for a file that is not a COPC.
    pub fn framed_by_nodes(input: Input) -> Result<Self> {
        let stream = Self::framed_walking(input, false)?;
        match stream.frame.copc {
            Some(_) => Ok(stream),
            None => Err(bad(format!(
                "{} is not a COPC (no copc info VLR and hierarchy): only a COPC is read by its nodes",
                stream.input.name()
            ))),
        }
    }

    fn framed_walking(input: Input, walk_chunks: bool) -> Result<Self> {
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
            Frame::read(&head, layout, file_len, source, walk_chunks)
        })?;
        Ok(LasStream {
            input,
            frame,
            decisions: FileDecisions {
                origin: [0.0; 3],
                color_levels: WideLevels::EightBit,
            },
            decoded: None,
        })
    }

    /// The number of points.
    pub fn points(&self) -> u64 {
        self.frame.layout.count
    }

    /// The header's layout of the records.
    pub(crate) fn layout(&self) -> &RecordLayout {
        &self.frame.layout
    }

    /// The file's length in bytes.
    pub(super) fn file_len(&self) -> u64 {
        self.input.len()
    }

    /// Everything but the point records.
    pub(super) fn frame(&self) -> &Frame {
        &self.frame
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

    /// Positions taken from `origin` (a set of files' origin, SPEC §11).
    pub fn set_origin(&mut self, origin: [f64; 3]) {
        self.decisions.origin = origin;
    }

    /// Calls `read` with the records from the first.
    fn with_records<T>(
        &self,
        read: impl FnOnce(&mut Records<'_, BufReader<&mut Box<dyn Source>>>) -> Result<T>,
    ) -> Result<T> {
        let layout = &self.frame.layout;
        if let Some(decoded) = &self.decoded {
            let mut plain = *layout;
            plain.data_start = 0;
            return decoded.at(0, |source| {
                let source = BufReader::with_capacity(1 << 20, source);
                read(&mut Records::open(None, &plain, false, source)?)
            });
        }
        self.input.at(layout.data_start as u64, |source| {
            let source = BufReader::with_capacity(1 << 20, source);
            read(&mut Records::open(
                self.frame.vlr.as_ref(),
                layout,
                self.frame.parallel,
                source,
            )?)
        })
    }

    /// Calls `visit` with each batch of records in file order and the index
    /// of its first point.
    pub fn for_each_batch(&self, visit: &mut dyn FnMut(u64, &[u8]) -> Result<()>) -> Result<()> {
        let (count, length) = (self.frame.layout.count, self.record_length());
        let per_batch = self.batch_records();
        let mut batch = vec![0u8; batch_len(count, per_batch) * length];
        self.with_records(|records| {
            for start in (0..count).step_by(per_batch) {
                let n = batch_len(count - start, per_batch);
                records.read(&mut batch[..n * length])?;
                visit(start, &batch[..n * length])?;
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
