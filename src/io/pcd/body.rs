//! PCD bodies: binary records, binary_compressed columns and ascii lines
//! read into little-endian records, and the zero padding after them.

use std::io::Write;

use super::types::{PcdField, bad};
use crate::error::{Error, Result};
use crate::io::lzf;
use crate::io::source::Input;

/// The bytes of the file at `path` from `start` to `end` must be zeros
/// (PCL pads binary files to whole pages), as the whole-file reader asks.
pub(super) fn check_zero_padding(input: &Input, start: u64, end: u64) -> Result<()> {
    use std::io::Read;
    input.at(start, |source| {
        let mut reader = source.take(end - start);
        let mut chunk = vec![0u8; 1 << 16];
        let mut at = start;
        loop {
            let n = reader.read(&mut chunk).map_err(|e| input.error(e))?;
            if n == 0 {
                return Ok(());
            }
            if let Some(k) = chunk[..n].iter().position(|&b| b != 0) {
                return Err(trailing_data(at + k as u64));
            }
            at += n as u64;
        }
    })
}

pub(super) fn trailing_data(offset: u64) -> Error {
    bad(
        format!("byte offset {offset}"),
        "trailing data after the last point",
    )
}

/// `points` records of `stride` bytes, checked against what the body holds.
pub(super) fn declared_bytes(
    points: usize,
    stride: usize,
    available: usize,
    offset: usize,
) -> Result<usize> {
    let needed = points
        .checked_mul(stride)
        .filter(|n| *n <= available)
        .ok_or_else(|| {
            bad(
                format!("body at byte offset {offset}"),
                format!(
                    "the header declares {points} points of {stride} bytes but the body holds only {available} bytes"
                ),
            )
        })?;
    Ok(needed)
}

/// The records and the bytes they took.
pub(super) fn read_binary(
    body: &[u8],
    body_start: usize,
    points: usize,
    stride: usize,
) -> Result<(Vec<u8>, usize)> {
    let needed = declared_bytes(points, stride, body.len(), body_start)?;
    Ok((body[..needed].to_vec(), needed))
}

pub(super) fn read_compressed(
    body: &[u8],
    body_start: usize,
    fields: &[PcdField],
    points: usize,
    stride: usize,
) -> Result<(Vec<u8>, usize)> {
    let (Some(a), Some(b)) = (body.get(0..4), body.get(4..8)) else {
        return Err(bad(
            format!("byte offset {}", body_start + body.len()),
            "binary_compressed data ends before its two sizes",
        ));
    };
    let compressed = u32::from_le_bytes(crate::io::bytes::array(a)) as usize;
    let size = u32::from_le_bytes(crate::io::bytes::array(b)) as usize;
    let at = format!("byte offset {body_start}");
    let expected = points
        .checked_mul(stride)
        .filter(|n| *n == size)
        .ok_or_else(|| {
            bad(
                &at,
                format!("uncompressed size {size} is not {points} points × {stride} bytes"),
            )
        })?;
    let stream = body.get(8..8 + compressed).ok_or_else(|| {
        bad(
            &at,
            format!(
                "compressed size {compressed} but only {} bytes follow",
                body.len() - 8
            ),
        )
    })?;
    // LZF expands at most 132-fold: refuse before allocating what cannot be there.
    if expected > compressed.saturating_mul(132) + 64 {
        return Err(bad(
            &at,
            format!("{compressed} compressed bytes cannot hold {expected}"),
        ));
    }
    let columns = lzf::decompress(stream, expected).ok_or_else(|| {
        bad(
            &at,
            "the LZF stream is corrupt or does not hold the declared size",
        )
    })?;
    let mut data = vec![0u8; expected];
    let mut column = 0;
    for f in fields {
        let n = f.bytes();
        for (i, value) in columns[column..column + points * n]
            .chunks_exact(n.max(1))
            .enumerate()
        {
            data[i * stride + f.offset..i * stride + f.offset + n].copy_from_slice(value);
        }
        column += points * n;
    }
    Ok((data, 8 + compressed))
}

pub(super) fn read_ascii(
    bytes: &[u8],
    body_start: usize,
    fields: &[PcdField],
    points: usize,
    stride: usize,
) -> Result<Vec<u8>> {
    // Every value takes at least one character and one separator.
    let values: usize = fields.iter().map(|f| f.count).sum();
    declared_bytes(points, 2 * values, bytes.len() - body_start + 1, body_start)?;
    let mut data = Vec::new();
    crate::io::bytes::reserve(&mut data, points * stride)?;
    let mut pos = body_start;
    let mut line = bytes[..body_start].iter().filter(|&&b| b == b'\n').count() + 1;
    let next = |pos: &mut usize, line: &mut usize| -> Option<(usize, usize)> {
        while *pos < bytes.len() && bytes[*pos].is_ascii_whitespace() {
            *line += (bytes[*pos] == b'\n') as usize;
            *pos += 1;
        }
        let start = *pos;
        while *pos < bytes.len() && !bytes[*pos].is_ascii_whitespace() {
            *pos += 1;
        }
        (*pos > start).then_some((start, *line))
    };
    for point in 0..points {
        for f in fields {
            for _ in 0..f.count {
                let Some((start, at_line)) = next(&mut pos, &mut line) else {
                    return Err(bad(
                        format!("line {line}"),
                        format!("the data ends at point {point} of {points}"),
                    ));
                };
                let token = &bytes[start..pos];
                parse_value(token, f, &mut data).ok_or_else(|| {
                    bad(
                        format!("line {at_line}"),
                        format!(
                            "{:?} is not a valid {} {} (field `{}`)",
                            String::from_utf8_lossy(token),
                            f.kind as char,
                            f.size,
                            f.name
                        ),
                    )
                })?;
            }
        }
    }
    if let Some((start, at_line)) = next(&mut pos, &mut line) {
        return Err(bad(
            format!("line {at_line}, byte offset {start}"),
            "trailing data after the last point",
        ));
    }
    Ok(data)
}

/// One ascii value of field `f`, appended little-endian.
pub(super) fn parse_value(token: &[u8], f: &PcdField, out: &mut Vec<u8>) -> Option<()> {
    let text = std::str::from_utf8(token).ok()?;
    macro_rules! put {
        ($t:ty) => {
            out.extend_from_slice(&text.parse::<$t>().ok()?.to_le_bytes())
        };
    }
    match (f.kind, f.size) {
        (b'F', 4) => put!(f32),
        (b'F', _) => put!(f64),
        (b'U', 1) => put!(u8),
        (b'U', 2) => put!(u16),
        (b'U', 4) => put!(u32),
        (b'U', _) => put!(u64),
        (b'I', 1) => put!(i8),
        (b'I', 2) => put!(i16),
        (b'I', 4) => put!(i32),
        _ => put!(i64),
    }
    Some(())
}

pub(super) fn write_value(out: &mut Vec<u8>, f: &PcdField, at: &[u8], as_uint: bool) {
    let float = |out: &mut Vec<u8>, v: f64, text: std::fmt::Arguments| {
        if v.is_nan() {
            out.extend_from_slice(b"nan");
        } else {
            let _ = out.write_fmt(text);
        }
    };
    let _ = match (f.kind, f.size) {
        _ if as_uint => write!(out, "{}", u32::from_le_bytes(crate::io::bytes::array(at))),
        (b'F', 4) => {
            let v = f32::from_le_bytes(crate::io::bytes::array(at));
            float(out, v as f64, format_args!("{v}"));
            Ok(())
        }
        (b'F', _) => {
            let v = f64::from_le_bytes(crate::io::bytes::array(at));
            float(out, v, format_args!("{v}"));
            Ok(())
        }
        (b'U', 1) => write!(out, "{}", at[0]),
        (b'U', 2) => write!(out, "{}", u16::from_le_bytes(crate::io::bytes::array(at))),
        (b'U', 4) => write!(out, "{}", u32::from_le_bytes(crate::io::bytes::array(at))),
        (b'U', _) => write!(out, "{}", u64::from_le_bytes(crate::io::bytes::array(at))),
        (b'I', 1) => write!(out, "{}", at[0] as i8),
        (b'I', 2) => write!(out, "{}", i16::from_le_bytes(crate::io::bytes::array(at))),
        (b'I', 4) => write!(out, "{}", i32::from_le_bytes(crate::io::bytes::array(at))),
        _ => write!(out, "{}", i64::from_le_bytes(crate::io::bytes::array(at))),
    };
}
