//! LAS 1.0–1.4, LAZ and COPC (SPEC §9): the point formats with RGB (2, 3,
//! 5, 7, 8, 10), 16-bit colors in the file's own convention (8-bit values,
//! or levels scaled by 256 or 257), coordinates taken relative to a local
//! origin.
//!
//! The file is kept as bytes: the header and every VLR before the points,
//! the point records, and whatever follows them (EVLRs, waveform data). A
//! smoothed color is a patch of six bytes in its record, so an LAS file comes
//! back byte for byte but for those patches. LAZ points are decompressed
//! with the `laz` crate (pure Rust, builds for wasm32) and compressed again
//! with the file's own laszip VLR and chunks; then only the header's EVLR
//! offset changes (and a COPC's hierarchy, `copc.rs`).

use std::io::Cursor;

use laz::{LazItemType, LazVlr};

mod copc;
mod frame;
mod stream;

use frame::Frame;
pub use stream::LasStream;

use super::decisions::LocalOrigin;
use crate::cloud::PointCloud;
use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::{Error, Result};

fn bad(message: impl Into<String>) -> Error {
    Error::BadLas {
        message: message.into(),
    }
}

/// A COPC's nodes are its variable-size LAZ chunks: without them its
/// hierarchy could not follow the recompressed data.
fn fixed_size_copc() -> Error {
    bad(
        "COPC hierarchy: the LAZ chunks are of fixed size, not one per node; the file is not rewritten",
    )
}

/// A parsed LAS or LAZ file: its cloud and every byte it held.
#[derive(Debug, Clone, PartialEq)]
pub struct LasFile {
    /// Everything but the point records.
    frame: Frame,
    /// The point records, uncompressed.
    points: Vec<u8>,
    /// How the file's RGB values hold levels, decided from all of them.
    wide: WideLevels,
    cloud: PointCloud,
    origin: [f64; 3],
}

/// Where RGB sits in a record of each point format that has it.
fn color_offset(format: u8) -> Option<usize> {
    match format {
        2 => Some(20),
        3 | 5 => Some(28),
        7 | 8 | 10 => Some(30),
        _ => None,
    }
}

/// The smallest record of a point format (extra bytes come after it).
fn minimum_record(format: u8) -> usize {
    match format {
        2 => 26,
        3 => 34,
        5 => 63,
        7 => 36,
        8 => 38,
        _ => 67,
    }
}

fn le_u16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes(super::bytes::array(&b[at..]))
}
fn le_u32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(super::bytes::array(&b[at..]))
}
fn le_i32(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes(super::bytes::array(&b[at..]))
}
fn le_u64(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(super::bytes::array(&b[at..]))
}
fn le_f64(b: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(super::bytes::array(&b[at..]))
}

/// Offset of the 1.4 header's "start of first EVLR".
const EVLR_START: usize = 235;

/// What a LAS header says about the point records, from the header alone
/// (checked against the file's length): shared by the whole-file parse and
/// the streamed reader.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RecordLayout {
    pub(crate) count: usize,
    pub(crate) header_size: usize,
    /// Offset of the point data (the head is everything before it).
    pub(crate) data_start: usize,
    pub(crate) compressed: bool,
    pub(crate) record_length: usize,
    pub(crate) color_offset: usize,
    scale: [f64; 3],
    offset: [f64; 3],
}

impl RecordLayout {
    /// The layout the header at the start of `bytes` gives, for a file of
    /// `file_len` bytes.
    pub(crate) fn of_header(bytes: &[u8], file_len: usize) -> Result<Self> {
        let count = LasFile::declared_points(bytes)?;
        let (major, minor) = (bytes[24], bytes[25]);
        if major != 1 || minor > 4 {
            return Err(bad(format!(
                "version {major}.{minor} (colorsmooth reads 1.0 to 1.4)"
            )));
        }
        let header_size = le_u16(bytes, 94) as usize;
        let data_start = le_u32(bytes, 96) as usize;
        let format_byte = bytes[104];
        // LASzip marks a compressed file by setting bit 7 (or 6) of the format.
        let compressed = format_byte & 0xc0 != 0;
        let format = format_byte & 0x3f;
        let record_length = le_u16(bytes, 105) as usize;
        if header_size < 227 || data_start < header_size || data_start > file_len {
            return Err(bad(format!(
                "header size {header_size} and point data offset {data_start} do not fit a file of {file_len} bytes"
            )));
        }
        let color_offset = color_offset(format).ok_or(Error::NoColors {
            format: "LAS",
            expected: "a point format with RGB (2, 3, 5, 7, 8 or 10)",
        })?;
        if record_length < minimum_record(format) {
            return Err(bad(format!(
                "point format {format} needs records of at least {} bytes, the header says {record_length}",
                minimum_record(format)
            )));
        }
        let count = usize::try_from(count).map_err(|_| bad(format!("{count} points")))?;
        count
            .checked_mul(record_length)
            .ok_or_else(|| bad(format!("{count} points of {record_length} bytes overflow")))?;
        Ok(RecordLayout {
            count,
            header_size,
            data_start,
            compressed,
            record_length,
            color_offset,
            scale: [131, 139, 147].map(|at| le_f64(bytes, at)),
            offset: [155, 163, 171].map(|at| le_f64(bytes, at)),
        })
    }

    /// A record's scaled coordinates.
    pub(crate) fn coordinates(&self, record: &[u8]) -> [f64; 3] {
        [0, 1, 2].map(|k| le_i32(record, 4 * k) as f64 * self.scale[k] + self.offset[k])
    }

    /// A record's position in the cloud: relative to `origin`, narrowed.
    pub(crate) fn position(&self, record: &[u8], origin: [f64; 3]) -> [f32; 3] {
        let c = self.coordinates(record);
        [0, 1, 2].map(|k| (c[k] - origin[k]) as f32)
    }

    /// A record's R, G, B values as stored.
    pub(crate) fn rgb(&self, record: &[u8]) -> [u16; 3] {
        [0, 1, 2].map(|b| le_u16(record, self.color_offset + 2 * b))
    }

    /// Replaces a record's color bands whose level changed, in `wide`'s
    /// convention.
    pub(crate) fn set_rgb(&self, record: &mut [u8], color: [u8; 3], wide: WideLevels) {
        for (b, &level) in color.iter().enumerate() {
            let at = self.color_offset + 2 * b;
            let value = wide.rewrite(le_u16(record, at), level);
            record[at..at + 2].copy_from_slice(&value.to_le_bytes());
        }
    }
}

impl LasFile {
    /// True when `bytes` start with LAS's `LASF` signature.
    pub fn sniff(bytes: &[u8]) -> bool {
        bytes.starts_with(b"LASF")
    }

    /// The point count the header declares (LAS 1.4's 64-bit count when the
    /// legacy one is zero), read from the header alone.
    pub fn declared_points(bytes: &[u8]) -> Result<u64> {
        if bytes.len() < 227 {
            return Err(bad(format!(
                "the file has {} bytes, fewer than a header's 227",
                bytes.len()
            )));
        }
        let legacy_count = le_u32(bytes, 107) as u64;
        let extended = bytes[25] >= 4 && le_u16(bytes, 94) >= 375 && bytes.len() >= 255;
        Ok(match extended && legacy_count == 0 {
            true => le_u64(bytes, 247),
            false => legacy_count,
        })
    }

    /// Parses a whole LAS or LAZ file held in memory.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let layout = RecordLayout::of_header(bytes, bytes.len())?;
        let (count, data_start) = (layout.count as u64, layout.data_start);
        let frame = Frame::read(
            &bytes[..data_start],
            layout,
            bytes.len() as u64,
            &mut Cursor::new(bytes),
            |vlr| {
                check_chunk_table(bytes, data_start, count, vlr)?;
                check_layer_sizes(bytes, data_start, count, vlr)
            },
        )?;
        let points_len = layout.count * layout.record_length;
        let points = match &frame.vlr {
            Some(vlr) => {
                let mut points = Vec::new();
                super::bytes::reserve(&mut points, points_len)?;
                points.resize(points_len, 0);
                let source = || {
                    let mut source = Cursor::new(bytes);
                    source.set_position(data_start as u64);
                    source
                };
                // A failed parallel decode is decoded again in order, which
                // names what is corrupt.
                if stream::Records::open(Some(vlr), source(), data_start as u64)?
                    .read(&mut points)
                    .is_err()
                {
                    stream::Records::in_order(vlr, source())?.read(&mut points)?;
                }
                points
            }
            None => bytes[data_start..data_start + points_len].to_vec(),
        };
        let mut origin = LocalOrigin::default();
        let mut wide = WideLevelsScan::default();
        for record in points.chunks_exact(layout.record_length) {
            origin.add(layout.coordinates(record));
            wide.add(layout.rgb(record));
        }
        let (origin, wide) = (origin.origin(), wide.decide());
        let mut positions = Vec::new();
        let mut colors = Vec::new();
        super::bytes::reserve(&mut positions, layout.count)?;
        super::bytes::reserve(&mut colors, layout.count)?;
        for record in points.chunks_exact(layout.record_length) {
            positions.push(layout.position(record, origin));
            colors.push(layout.rgb(record).map(|v| wide.level(v)));
        }
        Ok(LasFile {
            frame,
            points,
            wide,
            cloud: PointCloud::new(positions, colors)?,
            origin,
        })
    }

    /// The cloud: positions relative to [`origin`](Self::origin), 8-bit colors.
    pub fn cloud(&self) -> &PointCloud {
        &self.cloud
    }

    /// ⌊minimum⌋ of each scaled coordinate, subtracted before narrowing (SPEC §9).
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// True for LAZ.
    pub fn is_compressed(&self) -> bool {
        self.frame.layout.compressed
    }

    /// The LAS version, e.g. (1, 4).
    pub fn version(&self) -> (u8, u8) {
        (self.frame.head[24], self.frame.head[25])
    }

    /// The point records, uncompressed, in file order.
    pub fn records(&self) -> &[u8] {
        &self.points
    }

    /// Bytes per point record (extra bytes included).
    pub fn record_length(&self) -> usize {
        self.frame.layout.record_length
    }

    /// The point data format (2, 3, 5, 7, 8 or 10).
    pub fn point_format(&self) -> u8 {
        self.frame.head[104] & 0x3f
    }

    /// How the file's RGB values hold levels (SPEC §9): 8-bit as they are,
    /// or levels scaled by 256 or 257.
    pub fn color_levels(&self) -> WideLevels {
        self.wide
    }

    /// Sets the colors of the points where `rewrite` is true, each band in
    /// the file's own convention ([`color_levels`](Self::color_levels)); a
    /// band whose level did not change, and every other byte, stays.
    pub fn set_colors(&mut self, colors: &[[u8; 3]], rewrite: &[bool]) -> Result<()> {
        super::bytes::check_color_update(self.cloud.len(), colors, rewrite)?;
        for (i, c) in colors.iter().enumerate().filter(|(i, _)| rewrite[*i]) {
            let record = &mut self.points
                [i * self.frame.layout.record_length..(i + 1) * self.frame.layout.record_length];
            self.frame.layout.set_rgb(record, *c, self.wide);
            self.cloud.colors[i] = *c;
        }
        Ok(())
    }

    /// True for a COPC file (its hierarchy is rewritten with its chunks).
    pub fn is_copc(&self) -> bool {
        self.frame.copc.is_some()
    }

    /// The file: LAS as read with its colors patched, LAZ compressed again
    /// in the same chunks (a COPC's hierarchy and info VLR updated for them).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let mut out = Cursor::new(Vec::new());
        let mut records = self.points.as_slice();
        self.frame
            .write(&mut out, self.frame.batch_records(), &mut |batch| {
                let (now, rest) = records.split_at(batch.len());
                batch.copy_from_slice(now);
                records = rest;
                Ok(())
            })?;
        Ok(out.into_inner())
    }
}

/// The chunk table's entry count against the points it can describe, read
/// as the `laz` crate finds the table (an offset at the start of the point
/// data, or in the file's last 8 bytes), before the crate allocates the
/// entries: a corrupt count would otherwise ask for gigabytes.
fn check_chunk_table(bytes: &[u8], data_start: usize, count: u64, vlr: &LazVlr) -> Result<()> {
    let offset_at = |at: usize| {
        bytes
            .get(at..at + 8)
            .map(|b| i64::from_le_bytes(super::bytes::array(b)))
    };
    let after_start = |o: i64| (o > data_start as i64).then_some(o as u64);
    let table = offset_at(data_start).and_then(after_start).or_else(|| {
        bytes
            .len()
            .checked_sub(8)
            .and_then(offset_at)
            .and_then(after_start)
    });
    let Some(table) = table else {
        return Ok(()); // no table: the crate reports it
    };
    let Some(entries) = usize::try_from(table)
        .ok()
        .and_then(|t| bytes.get(t + 4..t + 8))
        .map(|b| u32::from_le_bytes(super::bytes::array(b)) as u64)
    else {
        return Ok(()); // out of the file: the crate reports it
    };
    let most = if vlr.uses_variable_size_chunks() {
        count
    } else {
        count.div_ceil(vlr.chunk_size().max(1) as u64)
    } + 1;
    if entries > most {
        return Err(bad(format!(
            "the LAZ chunk table at byte offset {table} lists {entries} chunks, more than {count} points can fill"
        )));
    }
    Ok(())
}

/// Runs a call into the `laz` crate. The panics fuzzing found in its
/// decoders on corrupt data are fixed in the vendored copy
/// (vendor/README.md); this guard is the last resort for any not yet
/// found: natively such a panic becomes an error. In wasm a panic aborts,
/// which is why the page parses files in a worker of its own (see
/// docs/reliability.md).
fn guarded<T>(
    call: impl FnOnce() -> std::result::Result<T, laz::LasZipError>,
) -> std::result::Result<T, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(call)) {
        Ok(result) => result.map_err(|e| e.to_string()),
        Err(_) => Err("the laz decoder failed: a corrupt stream, or a LASzip variant the laz crate does not read".into()),
    }
}

/// LASzip's layered chunks (point formats 6–10) hold the first point, the
/// chunk's point count and the byte size of every layer, then the layers;
/// the `laz` crate sizes a buffer from each size before reading it. The
/// chunks are walked here first, as the crate reads them one after another,
/// and every size checked against what the file holds.
fn check_layer_sizes(bytes: &[u8], data_start: usize, count: u64, vlr: &LazVlr) -> Result<()> {
    let layers: Option<usize> = vlr
        .items()
        .iter()
        .map(|item| match item.item_type() {
            LazItemType::Point14 => Some(9),
            LazItemType::RGB14 | LazItemType::WavePacket14 => Some(1),
            LazItemType::RGBNIR14 => Some(2),
            LazItemType::Byte14(n) => Some(n as usize),
            _ => None,
        })
        .sum();
    let Some(layers) = layers else {
        return Ok(()); // not layered
    };
    let u32_at = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes(super::bytes::array(b)) as u64)
    };
    let first_point = vlr.items_size() as usize;
    let (mut chunk, mut points) = (data_start + 8, 0u64);
    let mut k = 0;
    while points < count {
        let cut = || bad(format!("LAZ chunk {k} at byte offset {chunk} is cut short"));
        let in_chunk = u32_at(chunk + first_point).ok_or_else(cut)?;
        let sizes_at = chunk + first_point + 4;
        let mut end = (sizes_at + 4 * layers) as u64;
        for l in 0..layers {
            end += u32_at(sizes_at + 4 * l).ok_or_else(cut)?;
        }
        if end > bytes.len() as u64 || in_chunk == 0 {
            return Err(bad(format!(
                "LAZ chunk {k} at byte offset {chunk} declares {in_chunk} points in layers of {} bytes, past the file's end",
                end - chunk as u64
            )));
        }
        points += in_chunk;
        chunk = end as usize;
        k += 1;
    }
    Ok(())
}

/// The laszip VLR (user "laszip encoded", record 22204) among the VLRs.
fn laszip_vlr(bytes: &[u8], header_size: usize, data_start: usize) -> Result<LazVlr> {
    let vlrs = le_u32(bytes, 100) as usize;
    let mut at = header_size;
    for _ in 0..vlrs {
        if at + 54 > data_start {
            break;
        }
        let user = &bytes[at + 2..at + 18];
        let record = le_u16(bytes, at + 18);
        let len = le_u16(bytes, at + 20) as usize;
        let data = bytes
            .get(at + 54..at + 54 + len)
            .ok_or_else(|| bad(format!("VLR at byte offset {at} runs past the file")))?;
        if user.starts_with(b"laszip encoded") && record == 22204 {
            return LazVlr::from_buffer(data).map_err(|e| bad(format!("laszip VLR: {e}")));
        }
        at += 54 + len;
    }
    Err(bad("compressed (LAZ) but no laszip VLR"))
}
