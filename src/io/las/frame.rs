//! A LAS file's frame: everything but the point records — the head
//! (header and VLRs), the tail (EVLRs, waveform data), a LAZ's laszip VLR
//! and chunks, a COPC's hierarchy. Read from the head and any seekable
//! source, and written around records supplied a batch at a time, so one
//! code frames a file held in memory and one streamed from disk.

use std::io::{BufWriter, Read, Seek, SeekFrom, Write};

use laz::laszip::ChunkTable;
use laz::{LasZipCompressor, LazVlr};

use super::copc;
use super::layout::{EVLR_START, RecordLayout, bad, fixed_size_copc, le_u64};
use super::laz_checks::chunk_table_fits;
use super::laz_checks::{check_chunk_table, check_layer_sizes, guarded, laszip_vlr};
use crate::error::{Error, Result};

/// How many records a batch of a streamed read or write holds.
const BATCH_RECORDS: usize = 1 << 16;

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Frame {
    /// The header, the VLRs and anything else before the point data.
    pub(crate) head: Vec<u8>,
    /// Everything after the point data (EVLRs, waveform packets).
    pub(crate) tail: Vec<u8>,
    pub(crate) layout: RecordLayout,
    /// A LAZ file's laszip VLR.
    pub(crate) vlr: Option<LazVlr>,
    /// The point count of each chunk when the LAZ chunks are of variable
    /// size (COPC's nodes): each is compressed again on its own.
    pub(crate) chunk_points: Option<Vec<u64>>,
    /// A COPC file's hierarchy, patched when its chunks move.
    pub(crate) copc: Option<copc::Hierarchy>,
    /// A LAZ whose chunk table fits its chunks (`chunk_table_fits`),
    /// decided once when framed: its chunks decode apart — natively its
    /// passes decode them in parallel, and in wasm other instances can
    /// decode ranges of them (`LasStream::decode_ranges`).
    pub(crate) parallel: bool,
}

impl Frame {
    /// Records a batch of a read or a write holds: for LAZ, enough chunks
    /// for every thread to take some.
    pub(crate) fn batch_records(&self) -> usize {
        match &self.vlr {
            Some(_) => BATCH_RECORDS * 8,
            None => BATCH_RECORDS,
        }
    }

    /// Frames a file of `file_len` bytes whose head is `head`, reading its
    /// chunk table and tail from `source`; a LAZ's compressed bytes are
    /// checked against its laszip VLR and header first (`laz_checks`).
    /// With `walk_chunks` false (a COPC read by its nodes, fetched in
    /// pieces) the chunks are not walked: the chunk table and the tail are
    /// all that is read, each node's chunk is checked when it is read, and
    /// the chunks are not decoded in parallel.
    pub(crate) fn read<S: Read + Seek + Send>(
        head: &[u8],
        layout: RecordLayout,
        file_len: u64,
        source: &mut S,
        walk_chunks: bool,
    ) -> Result<Self> {
        let RecordLayout {
            count,
            header_size,
            data_start,
            record_length,
            ..
        } = layout;
        let points_len = layout.points_len();
        let (mut vlr, mut chunks) = (None, None);
        let mut parallel = false;
        let tail_start = if layout.compressed {
            let laszip = laszip_vlr(head, header_size, data_start)?;
            // LAZ compresses at best a few hundred-fold: refuse a count the file cannot hold.
            if points_len / 1024 > file_len {
                return Err(bad(format!(
                    "the header declares {count} points of {record_length} bytes, more than {file_len} compressed bytes can hold"
                )));
            }
            if laszip.items_size() != record_length as u64 {
                return Err(bad(format!(
                    "the header's records are {record_length} bytes but the laszip VLR's items make {}",
                    laszip.items_size()
                )));
            }
            // Refused before the chunk table and the points are read: with a
            // fixed chunk size they would not even decode.
            if !laszip.uses_variable_size_chunks() && copc::info_vlr(head, header_size).is_some() {
                return Err(fixed_size_copc());
            }
            check_chunk_table(source, file_len, &layout, &laszip)?;
            if walk_chunks {
                check_layer_sizes(source, file_len, &layout, &laszip)?;
                parallel = chunk_table_fits(source, &layout, &laszip);
            }
            if laszip.uses_variable_size_chunks() {
                // Old LASzip (1.2r0) wrote variable-size chunks without a
                // table; the points still decode in order, and are written
                // back as one chunk with a table. A COPC must have one.
                chunks = Some(chunk_layout(source, data_start, count, &laszip));
            }
            vlr = Some(laszip);
            let evlrs = match head[25] >= 4 && header_size >= 375 {
                true => le_u64(head, EVLR_START),
                false => 0,
            };
            if evlrs > 0 && evlrs <= file_len {
                evlrs
            } else {
                file_len
            }
        } else {
            let end = data_start as u64 + points_len;
            if end > file_len {
                return Err(bad(format!(
                    "the points are truncated at byte offset {file_len}: the header declares {count} of {record_length} bytes from offset {data_start}"
                )));
            }
            end
        };
        let mut tail = Vec::new();
        (source.seek(SeekFrom::Start(tail_start)))
            .and_then(|_| source.read_to_end(&mut tail))
            .map_err(|e| {
                bad(format!(
                    "reading the EVLRs at byte offset {tail_start}: {e}"
                ))
            })?;
        let mut copc = None;
        if let Some(info_at) = copc::info_vlr(head, header_size).filter(|_| layout.compressed) {
            let layout = chunks.as_ref().ok_or_else(fixed_size_copc)?;
            let chunks = layout.as_ref().map_err(Clone::clone)?;
            copc = Some(copc::Hierarchy::read(
                head, info_at, &tail, tail_start, chunks,
            )?);
        }
        Ok(Frame {
            head: head.to_vec(),
            tail,
            layout,
            vlr,
            chunk_points: (chunks.as_ref().and_then(|c| c.as_ref().ok()))
                .map(|c| c.iter().map(|c| c.2).collect()),
            copc,
            parallel,
        })
    }

    /// Writes the file to `out` (at its start): the head, the records that
    /// `next` fills a batch at a time (whole records, in file order), the
    /// tail. LAZ is compressed again in the same chunks, its EVLR offset
    /// and a COPC's hierarchy and info VLR updated for them.
    pub(crate) fn write<W: Read + Write + Seek + Send + Sync>(
        &self,
        out: &mut W,
        per_batch: usize,
        next: &mut dyn FnMut(&mut [u8]) -> Result<()>,
    ) -> Result<()> {
        let io = |e: std::io::Error| bad(format!("writing: {e}"));
        let (count, record_length) = (self.layout.count, self.layout.record_length);
        let mut batch = vec![0u8; batch_len(count, per_batch) * record_length];
        out.write_all(&self.head).map_err(io)?;
        let Some(vlr) = &self.vlr else {
            for start in (0..count).step_by(per_batch) {
                let records = &mut batch[..batch_len(count - start, per_batch) * record_length];
                next(records)?;
                out.write_all(records).map_err(io)?;
            }
            return out.write_all(&self.tail).map_err(io);
        };
        // Variable-size chunks keep their point counts: every chunk but the
        // last is finished by hand, the last by `done` (which would add an
        // empty chunk after a finished one).
        let chunks = match &self.chunk_points {
            Some(points) => points.clone(),
            None => vec![count],
        };
        let mut failed: Option<Error> = None;
        // Feeds every chunk's records, a batch at a time, to `compress`
        // (`Some(records)`), with `None` between chunks.
        let mut feed = |compress: &mut dyn FnMut(Option<&[u8]>) -> std::io::Result<()>| {
            for (k, &points) in chunks.iter().enumerate() {
                for start in (0..points).step_by(per_batch) {
                    let records =
                        &mut batch[..batch_len(points - start, per_batch) * record_length];
                    if let Err(e) = next(records) {
                        failed = Some(e);
                        return Err(laz::LasZipError::IoError(std::io::Error::other("stopped")));
                    }
                    compress(Some(records))?;
                }
                if k + 1 < chunks.len() {
                    compress(None)?;
                }
            }
            Ok(())
        };
        let compressed = guarded(|| {
            let writer = BufWriter::new(&mut *out);
            // Natively, fixed-size chunks (one run, no `None`) are compressed
            // a chunk per thread: each chunk starts afresh, the same bytes.
            #[cfg(not(target_arch = "wasm32"))]
            if !vlr.uses_variable_size_chunks() {
                let mut c = laz::ParLasZipCompressor::new(writer, vlr.clone())?;
                feed(&mut |records| records.map_or(Ok(()), |r| c.compress_many(r)))?;
                c.done()?;
                return Ok(c.into_inner().flush()?);
            }
            let mut c = LasZipCompressor::new(writer, vlr.clone())?;
            feed(&mut |records| match records {
                Some(r) => c.compress_many(r),
                None => c.finish_current_chunk(),
            })?;
            c.done()?;
            Ok(c.get_mut().flush()?)
        });
        if let Some(e) = failed {
            return Err(e);
        }
        compressed.map_err(|e| bad(format!("LAZ compression: {e}")))?;
        let end = out.seek(SeekFrom::End(0)).map_err(io)?;
        let (mut head, mut tail) = (self.head.clone(), self.tail.clone());
        if let Some(copc) = &self.copc {
            let chunks = chunk_layout(out, self.head.len(), count, vlr)?;
            copc.rewrite(&mut head, &mut tail, end, &chunks)?;
        }
        if !self.tail.is_empty() && head.len() >= EVLR_START + 8 && head[25] >= 4 {
            head[EVLR_START..EVLR_START + 8].copy_from_slice(&end.to_le_bytes());
        }
        (out.seek(SeekFrom::Start(0))
            .and_then(|_| out.write_all(&head)))
        .and_then(|_| out.seek(SeekFrom::End(0)))
        .and_then(|_| out.write_all(&tail))
        .map_err(io)
    }
}

/// Records in a batch of at most `per_batch` when `left` remain.
pub(crate) fn batch_len(left: u64, per_batch: usize) -> usize {
    usize::try_from(left).map_or(per_batch, |left| left.min(per_batch))
}

/// Each LAZ chunk's file offset, byte size and point count, from the chunk
/// table of a file with variable-size chunks (whose counts must add up to
/// the header's).
pub(crate) fn chunk_layout<S: Read + Seek + Send>(
    source: &mut S,
    data_start: usize,
    count: u64,
    vlr: &LazVlr,
) -> Result<Vec<(u64, u64, u64)>> {
    let table = guarded(|| {
        source.seek(SeekFrom::Start(data_start as u64))?;
        ChunkTable::read_from(&mut *source, vlr)
    })
    .map_err(|e| bad(format!("LAZ chunk table: {e}")))?;
    let mut offset = data_start as u64 + 8;
    let chunks: Vec<(u64, u64, u64)> = (table.as_ref().iter())
        .map(|c| {
            let chunk = (offset, c.byte_count, c.point_count);
            offset += c.byte_count;
            chunk
        })
        .collect();
    let listed: u64 = chunks.iter().map(|c| c.2).sum();
    if listed != count {
        return Err(bad(format!(
            "the LAZ chunk table lists {listed} points in {} chunks, the header {count}",
            chunks.len()
        )));
    }
    Ok(chunks)
}
