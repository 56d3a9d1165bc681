//! What a LAS header says: the point records' layout, the point count,
//! little-endian fields and the errors that name a bad file — shared by the
//! whole-file parse, the frame and the streamed reader.

use crate::color_space::WideLevels;
use crate::error::{Error, Result};

pub(super) fn bad(message: impl Into<String>) -> Error {
    Error::BadLas {
        message: message.into(),
    }
}

/// A COPC's nodes are its variable-size LAZ chunks: without them its
/// hierarchy could not follow the recompressed data.
pub(super) fn fixed_size_copc() -> Error {
    bad(
        "COPC hierarchy: the LAZ chunks are of fixed size, not one per node; the file is not rewritten",
    )
}

pub(super) fn color_offset(format: u8) -> Option<usize> {
    match format {
        2 => Some(20),
        3 | 5 => Some(28),
        7 | 8 | 10 => Some(30),
        _ => None,
    }
}

/// The smallest record of a point format (extra bytes come after it).
pub(super) fn minimum_record(format: u8) -> usize {
    match format {
        2 => 26,
        3 => 34,
        5 => 63,
        7 => 36,
        8 => 38,
        _ => 67,
    }
}

pub(super) fn le_u16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes(crate::io::bytes::array(&b[at..]))
}
pub(super) fn le_u32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(crate::io::bytes::array(&b[at..]))
}
pub(super) fn le_i32(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes(crate::io::bytes::array(&b[at..]))
}
pub(super) fn le_u64(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(crate::io::bytes::array(&b[at..]))
}
pub(super) fn le_f64(b: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(crate::io::bytes::array(&b[at..]))
}

/// Offset of the 1.4 header's "start of first EVLR".
pub(super) const EVLR_START: usize = 235;

/// A VLR's and an EVLR's header: 54 and 60 bytes before the payload.
pub(super) const VLR_HEADER: usize = 54;
pub(super) const EVLR_HEADER: usize = 60;

/// Where a VLR of the head or an EVLR of the tail is (its header
/// included), and whether it is laszip's or one of COPC's (user `copc`:
/// the info VLR, the hierarchy).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct VlrSpan {
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) laszip: bool,
    pub(super) copc: bool,
}

fn span(bytes: &[u8], start: usize, end: usize) -> VlrSpan {
    let user = &bytes[start + 2..start + 18];
    VlrSpan {
        start,
        end,
        laszip: user.starts_with(b"laszip encoded\0") && le_u16(bytes, start + 18) == 22204,
        copc: user.starts_with(b"copc\0"),
    }
}

/// The head's VLRs, as many as the header counts; one that runs past the
/// point data is an error naming it.
pub(super) fn vlr_spans(
    head: &[u8],
    header_size: usize,
    data_start: usize,
) -> Result<Vec<VlrSpan>> {
    let (mut at, mut found) = (header_size, Vec::new());
    for k in 0..le_u32(head, 100) {
        let end = (head.get(at..at + VLR_HEADER))
            .map(|h| at + VLR_HEADER + le_u16(h, 20) as usize)
            .filter(|&end| end <= data_start.min(head.len()))
            .ok_or_else(|| {
                bad(format!(
                    "VLR {k} at byte offset {at} runs past the point data"
                ))
            })?;
        found.push(span(head, at, end));
        at = end;
    }
    Ok(found)
}

/// The EVLRs that fill `tail`; one that runs past its end is an error.
pub(super) fn evlr_spans(tail: &[u8]) -> Result<Vec<VlrSpan>> {
    let (mut at, mut found) = (0, Vec::new());
    while at < tail.len() {
        let end = (tail.get(at..at + EVLR_HEADER))
            .and_then(|h| usize::try_from(le_u64(h, 20)).ok())
            .and_then(|len| (at + EVLR_HEADER).checked_add(len))
            .filter(|&end| end <= tail.len())
            .ok_or_else(|| {
                bad(format!(
                    "the EVLR at byte {at} after the points runs past the end of the file"
                ))
            })?;
        found.push(span(tail, at, end));
        at = end;
    }
    Ok(found)
}

/// What a LAS header says about the point records, from the header alone
/// (checked against the file's length): shared by the whole-file parse and
/// the streamed reader.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RecordLayout {
    /// Points, as the header declares them (u64: a streamed file may hold
    /// more bytes than a 32-bit build addresses).
    pub(crate) count: u64,
    pub(crate) header_size: usize,
    /// Offset of the point data (the head is everything before it).
    pub(crate) data_start: usize,
    pub(crate) compressed: bool,
    pub(crate) record_length: usize,
    pub(crate) color_offset: usize,
    /// SPEC §11's local origin: ⌊the header's minimum⌋ on each axis.
    pub(crate) origin: [f64; 3],
    pub(crate) scale: [f64; 3],
    offset: [f64; 3],
    /// The header's minimum and maximum of each scaled coordinate.
    bounds: [[f64; 2]; 3],
}

impl RecordLayout {
    /// The layout the header at the start of `bytes` gives, for a file of
    /// `file_len` bytes.
    pub(crate) fn of_header(bytes: &[u8], file_len: usize) -> Result<Self> {
        let count = declared_points(bytes)?;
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
        count
            .checked_mul(record_length as u64)
            .ok_or_else(|| bad(format!("{count} points of {record_length} bytes overflow")))?;
        let mut origin = [0.0; 3];
        for (k, (axis, at)) in [("x", 187), ("y", 203), ("z", 219)].into_iter().enumerate() {
            let minimum = le_f64(bytes, at);
            if !minimum.is_finite() {
                return Err(bad(format!(
                    "the header's minimum {axis} is {minimum}, not a finite number (SPEC §11 takes the origin from it)"
                )));
            }
            origin[k] = minimum.floor();
        }
        Ok(RecordLayout {
            count,
            header_size,
            data_start,
            compressed,
            record_length,
            color_offset,
            origin,
            scale: [131, 139, 147].map(|at| le_f64(bytes, at)),
            offset: [155, 163, 171].map(|at| le_f64(bytes, at)),
            bounds: [(187, 179), (203, 195), (219, 211)]
                .map(|(low, high)| [le_f64(bytes, low), le_f64(bytes, high)]),
        })
    }

    /// True when a record's scaled coordinates lie within the header's
    /// bounds, give or take a hundredth of their extent and a hundred
    /// units of the scale (writers round their bounds): what a LAZ chunk's
    /// first point, stored raw, must satisfy where the chunk table says a
    /// chunk starts.
    pub(crate) fn within_bounds(&self, record: &[u8]) -> bool {
        let c = self.coordinates(record);
        (0..3).all(|k| {
            let [low, high] = self.bounds[k];
            let slack = (high - low).abs() / 100.0 + 100.0 * self.scale[k].abs();
            c[k] >= low - slack && c[k] <= high + slack
        })
    }

    /// The header's minimum and maximum of each scaled coordinate.
    pub(crate) fn bounds(&self) -> [[f64; 2]; 3] {
        self.bounds
    }

    /// The point records' bytes (checked against overflow by `of_header`).
    pub(crate) fn points_len(&self) -> u64 {
        self.count * self.record_length as u64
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

/// The point count the header declares (LAS 1.4's 64-bit count when the
/// legacy one is zero), read from the header alone.
pub(super) fn declared_points(bytes: &[u8]) -> Result<u64> {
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
