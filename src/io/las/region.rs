//! A region of a LAS-family file (SPEC §11), on the reading side: the
//! records that may lie near a box — from a COPC only the chunks of the
//! nodes whose cubes meet it, from any other file every record — and a
//! region's records written as a file of their own: a plain LAS or LAZ
//! (no COPC info VLR, no hierarchy) whose header counts and bounds are the
//! region's, every other VLR, EVLR and byte of a record kept.

use laz::LazVlr;
use laz::laszip::LazVlrBuilder;

use super::frame::Frame;
use super::layout::{EVLR_START, VLR_HEADER, bad, evlr_spans, le_u16, le_u64, vlr_spans};
use super::stream::LasStream;
use crate::error::Result;
use crate::io::source::Sink;

/// The chunk size LASzip and PDAL write a plain LAZ with.
const PLAIN_LAZ_CHUNK: u32 = 50_000;

/// What [`LasStream::for_each_record_near`] read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NearRead {
    /// For a COPC, the nodes whose chunks were read, of how many that
    /// hold points; none for a file read whole.
    pub copc_nodes: Option<(usize, usize)>,
    /// The bytes of the chunks read (a COPC's), or of the point data.
    pub point_bytes: u64,
}

impl LasStream {
    /// Calls `visit(index, record)` with every record that may lie in the
    /// closed box `min..=max` (the file's coordinates), and others: for a
    /// COPC the records of the nodes whose cubes meet the box, in hierarchy
    /// order (SPEC §11), reading only their chunks; for any other file
    /// every record, in file order.
    pub fn for_each_record_near(
        &self,
        min: [f64; 3],
        max: [f64; 3],
        visit: &mut dyn FnMut(u64, &[u8]) -> Result<()>,
    ) -> Result<NearRead> {
        let length = self.record_length();
        let Some(nodes) = self.copc_nodes() else {
            self.for_each_batch(&mut |first, records| {
                (records.chunks_exact(length).zip(first..))
                    .try_for_each(|(record, index)| visit(index, record))
            })?;
            let frame = self.frame();
            let around = (frame.head.len() + frame.tail.len()) as u64;
            return Ok(NearRead {
                copc_nodes: None,
                point_bytes: self.file_len().saturating_sub(around),
            });
        };
        let (mut read, mut bytes) = (0, 0);
        let mut records = Vec::new();
        for node in nodes.iter().filter(|n| n.meets(min, max)) {
            records.clear();
            self.read_copc_node(node, &mut records)?;
            (records.chunks_exact(length).zip(node.first..))
                .try_for_each(|(record, index)| visit(index, record))?;
            (read, bytes) = (read + 1, bytes + node.bytes);
        }
        Ok(NearRead {
            copc_nodes: Some((read, nodes.len())),
            point_bytes: bytes,
        })
    }

    /// Writes `records` (whole records of this file, e.g. a region's) as a
    /// file of their own to `out`: LAS stays LAS and LAZ (COPC too) becomes
    /// a plain LAZ of fixed-size chunks. The header's point counts (by
    /// return too) and bounds are the records'; a COPC's info VLR and
    /// hierarchy EVLR are left out, with every other VLR and EVLR kept.
    pub fn write_records(&self, records: &[u8], mut out: &mut dyn Sink) -> Result<()> {
        let frame = self.frame();
        let layout = frame.layout;
        let length = layout.record_length;
        if !records.len().is_multiple_of(length) {
            return Err(bad(format!(
                "{} bytes are not whole records of {length} bytes",
                records.len()
            )));
        }
        let vlr = (frame.vlr.as_ref()).map(|vlr| {
            LazVlrBuilder::new(vlr.items().clone())
                .with_fixed_chunk_size(PLAIN_LAZ_CHUNK)
                .build()
        });
        let copc = frame.copc.is_some();
        let mut head = head_without_copc(
            &frame.head,
            layout.header_size,
            layout.data_start,
            vlr.as_ref(),
            copc,
        )?;
        let (tail, evlr_count) = match copc {
            true => evlrs_without_copc(&frame.tail)?,
            false => (frame.tail.clone(), None),
        };
        let count = (records.len() / length) as u64;
        set_counts_and_bounds(&mut head, records, length, |r| layout.coordinates(r));
        if head[25] >= 4 && head.len() >= EVLR_START + 12 {
            if tail.is_empty() {
                head[EVLR_START..EVLR_START + 8].fill(0);
                head[EVLR_START + 8..EVLR_START + 12].fill(0);
            } else if let Some(evlrs) = evlr_count {
                head[EVLR_START + 8..EVLR_START + 12].copy_from_slice(&evlrs.to_le_bytes());
            }
        }
        // An uncompressed file's waveform packets after the points move
        // with their end (compressed ones keep the offset the header has).
        let waveform_at = 227;
        if vlr.is_none() && head[25] >= 3 && layout.header_size >= waveform_at + 8 {
            let old_end = (layout.data_start as u64) + layout.points_len();
            let start = le_u64(&head, waveform_at);
            if start >= old_end {
                let new_end = head.len() as u64 + records.len() as u64;
                let moved = start - old_end + new_end;
                head[waveform_at..waveform_at + 8].copy_from_slice(&moved.to_le_bytes());
            }
        }
        let mut region_layout = layout;
        region_layout.count = count;
        region_layout.data_start = head.len();
        let written = Frame {
            head,
            tail,
            layout: region_layout,
            vlr,
            chunk_points: None,
            copc: None,
            parallel: false,
        };
        let mut left = records;
        written.write(&mut out, frame.batch_records(), &mut |batch| {
            let (now, rest) = left.split_at(batch.len());
            batch.copy_from_slice(now);
            left = rest;
            Ok(())
        })
    }
}

/// The head (header and VLRs) without the COPC VLRs, the laszip VLR's
/// payload replaced by `vlr`'s, the VLR count and the point data offset
/// set for what is left; bytes after the last VLR are kept.
fn head_without_copc(
    head: &[u8],
    header_size: usize,
    data_start: usize,
    vlr: Option<&LazVlr>,
    copc: bool,
) -> Result<Vec<u8>> {
    let mut out = head[..header_size].to_vec();
    let (mut after, mut kept) = (header_size, 0u32);
    for span in vlr_spans(head, header_size, data_start)? {
        after = span.end;
        if copc && span.copc {
            continue;
        }
        match vlr.filter(|_| span.laszip) {
            Some(vlr) => {
                let mut bytes = Vec::new();
                (vlr.write_to(&mut bytes)).map_err(|e| bad(format!("the laszip VLR: {e}")))?;
                let mut header = head[span.start..span.start + VLR_HEADER].to_vec();
                header[20..22].copy_from_slice(&(bytes.len() as u16).to_le_bytes());
                out.extend_from_slice(&header);
                out.extend_from_slice(&bytes);
            }
            None => out.extend_from_slice(&head[span.start..span.end]),
        }
        kept += 1;
    }
    out.extend_from_slice(&head[after..]);
    out[100..104].copy_from_slice(&kept.to_le_bytes());
    let start = u32::try_from(out.len()).map_err(|_| bad("a head past 4 GiB"))?;
    out[96..100].copy_from_slice(&start.to_le_bytes());
    Ok(out)
}

/// The EVLRs in `tail` but COPC's, and how many they are.
fn evlrs_without_copc(tail: &[u8]) -> Result<(Vec<u8>, Option<u32>)> {
    let (mut out, mut kept) = (Vec::new(), 0);
    for span in evlr_spans(tail)?.into_iter().filter(|e| !e.copc) {
        out.extend_from_slice(&tail[span.start..span.end]);
        kept += 1;
    }
    Ok((out, Some(kept)))
}

/// Sets the header's point counts (legacy and LAS 1.4's, by return too)
/// and bounds for `records`.
fn set_counts_and_bounds(
    head: &mut [u8],
    records: &[u8],
    length: usize,
    coordinates: impl Fn(&[u8]) -> [f64; 3],
) {
    let format = head[104] & 0x3f;
    let count = (records.len() / length) as u64;
    let mut by_return = [0u64; 15];
    let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for record in records.chunks_exact(length) {
        let number = match format >= 6 {
            true => record[14] & 0x0f,
            false => record[14] & 0x07,
        };
        if (1..=15).contains(&number) {
            by_return[number as usize - 1] += 1;
        }
        let c = coordinates(record);
        for k in 0..3 {
            (min[k], max[k]) = (min[k].min(c[k]), max[k].max(c[k]));
        }
    }
    let put_u32 = |head: &mut [u8], at: usize, v: u64| {
        head[at..at + 4].copy_from_slice(&(u32::try_from(v).unwrap_or(0)).to_le_bytes());
    };
    let legacy = format < 6 && u32::try_from(count).is_ok();
    put_u32(head, 107, if legacy { count } else { 0 });
    for (r, &n) in by_return[..5].iter().enumerate() {
        put_u32(head, 111 + 4 * r, if legacy { n } else { 0 });
    }
    if head[25] >= 4 && le_u16(head, 94) >= 375 {
        head[247..255].copy_from_slice(&count.to_le_bytes());
        for (r, n) in by_return.iter().enumerate() {
            head[255 + 8 * r..263 + 8 * r].copy_from_slice(&n.to_le_bytes());
        }
    }
    if count > 0 {
        for k in 0..3 {
            head[179 + 16 * k..187 + 16 * k].copy_from_slice(&max[k].to_le_bytes());
            head[187 + 16 * k..195 + 16 * k].copy_from_slice(&min[k].to_le_bytes());
        }
    }
}
