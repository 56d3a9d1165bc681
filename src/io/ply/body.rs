//! PLY bodies: ascii and binary (either endianness) to and from the
//! little-endian record store every element keeps.

use std::io::Write;

use super::types::{Element, Format, PropertyType, ScalarType};
use crate::error::{Error, Result};
use crate::io::bytes::array;

/// SPEC §9: refuse a declaration the body cannot hold, before allocating
/// (the whole reader and the streamed one alike).
pub(crate) fn check_declared(
    elements: &[Element],
    format: Format,
    body_start: usize,
    body_len: usize,
) -> Result<()> {
    let mut needed: u64 = 0;
    for el in elements {
        // Binary: the bytes of a record with empty lists. Ascii: every value
        // takes at least one character and one separator.
        let per_record = match format {
            Format::Ascii => 2 * el.properties.len() as u64,
            _ => el.min_record_bytes() as u64,
        };
        needed = needed.saturating_add((el.count as u64).saturating_mul(per_record));
        let available = body_len as u64 + if format == Format::Ascii { 1 } else { 0 };
        if needed > available {
            return Err(Error::DeclaredTooLarge {
                element: el.name.clone(),
                declared: el.count as u64,
                needed,
                available: body_len as u64,
                offset: body_start + body_len,
            });
        }
    }
    Ok(())
}

/// The records of one element left in the file's buffer, to be taken
/// without a copy by a reader that owns the buffer.
pub(crate) struct Untaken {
    /// Index of the element.
    pub element: usize,
    /// Its records' byte range in the file.
    pub range: std::ops::Range<usize>,
}

/// Fills every element's records from the body; with `leave_largest`, a
/// binary element of fixed-size records holding at least half the body
/// (the vertices, in practice) is left in the buffer and named instead.
pub(crate) fn read_body(
    elements: &mut [Element],
    format: Format,
    bytes: &[u8],
    body_start: usize,
    header_lines: usize,
    leave_largest: bool,
) -> Result<Option<Untaken>> {
    let body = &bytes[body_start..];
    check_declared(elements, format, body_start, body.len())?;
    match format {
        Format::Ascii => read_ascii(elements, bytes, body_start, header_lines).map(|()| None),
        Format::BinaryLittleEndian => read_binary(elements, body, body_start, false, leave_largest),
        Format::BinaryBigEndian => read_binary(elements, body, body_start, true, leave_largest),
    }
}

/// Reverses the bytes of every scalar of a store of fixed-size big-endian
/// records (variable-size records are converted as they are read).
pub(crate) fn to_little_endian(el: &mut Element, stride: usize) {
    let sizes = el.scalar_sizes();
    crate::io::records::swap_scalars(&mut el.data, stride, &sizes);
}

fn read_binary(
    elements: &mut [Element],
    body: &[u8],
    body_start: usize,
    big_endian: bool,
    leave_largest: bool,
) -> Result<Option<Untaken>> {
    let mut untaken = None;
    let mut pos = 0;
    for (k, el) in elements.iter_mut().enumerate() {
        let truncated = |pos: usize| Error::Truncated {
            offset: body_start + pos,
            element: el.name.clone(),
        };
        if let Some(stride) = el.fixed_stride() {
            let len = el.count * stride; // bounded by check_declared
            let records = body
                .get(pos..pos + len)
                .ok_or_else(|| truncated(body.len()))?;
            if leave_largest && untaken.is_none() && 2 * len >= body.len() {
                untaken = Some(Untaken {
                    element: k,
                    range: body_start + pos..body_start + pos + len,
                });
            } else {
                el.data = records.to_vec();
                if big_endian {
                    to_little_endian(el, stride);
                }
            }
            pos += len;
        } else {
            let mut data = Vec::with_capacity(el.count * el.min_record_bytes());
            for _ in 0..el.count {
                for p in &el.properties {
                    match p.ty {
                        PropertyType::Scalar(t) => {
                            pos = copy_scalar(body, pos, t, big_endian, &mut data)
                                .ok_or_else(|| truncated(body.len()))?;
                        }
                        PropertyType::List { count, item } => {
                            let at = data.len();
                            pos = copy_scalar(body, pos, count, big_endian, &mut data)
                                .ok_or_else(|| truncated(body.len()))?;
                            let n = list_len(count, &data[at..]).ok_or_else(|| {
                                Error::BadListCount {
                                    element: el.name.clone(),
                                    property: p.name.clone(),
                                    location: format!(
                                        "byte offset {}",
                                        body_start + pos - count.size()
                                    ),
                                }
                            })?;
                            let len = n * item.size();
                            if pos + len > body.len() {
                                return Err(truncated(body.len()));
                            }
                            for _ in 0..n {
                                pos = copy_scalar(body, pos, item, big_endian, &mut data)
                                    .ok_or_else(|| truncated(body.len()))?;
                            }
                        }
                    }
                }
            }
            el.data = data;
        }
    }
    if pos < body.len() {
        return Err(Error::TrailingData {
            offset: body_start + pos,
        });
    }
    Ok(untaken)
}

fn copy_scalar(
    body: &[u8],
    pos: usize,
    t: ScalarType,
    big_endian: bool,
    out: &mut Vec<u8>,
) -> Option<usize> {
    let bytes = body.get(pos..pos + t.size())?;
    let at = out.len();
    out.extend_from_slice(bytes);
    if big_endian {
        out[at..].reverse();
    }
    Some(pos + t.size())
}

/// A list count stored little-endian; None when negative.
fn list_len(count: ScalarType, bytes: &[u8]) -> Option<usize> {
    let v = count.read_f64(bytes);
    (v >= 0.0).then_some(v as usize)
}

/// Whitespace-separated tokens with their line numbers and offsets.
struct Tokens<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self) -> Option<(&'a [u8], usize)> {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.line += (self.bytes[self.pos] == b'\n') as usize;
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| (&self.bytes[start..self.pos], self.line))
    }
}

fn read_ascii(
    elements: &mut [Element],
    bytes: &[u8],
    body_start: usize,
    header_lines: usize,
) -> Result<()> {
    let mut tokens = Tokens {
        bytes,
        pos: body_start,
        line: header_lines + 1,
    };
    for el in elements.iter_mut() {
        let mut data = Vec::with_capacity(el.count * el.min_record_bytes());
        for _ in 0..el.count {
            for p in &el.properties {
                match p.ty {
                    PropertyType::Scalar(t) => {
                        ascii_value(&mut tokens, t, el, &p.name, &mut data)?;
                    }
                    PropertyType::List { count, item } => {
                        let n = ascii_value(&mut tokens, count, el, &p.name, &mut data)?;
                        if n < 0.0 {
                            return Err(Error::BadListCount {
                                element: el.name.clone(),
                                property: p.name.clone(),
                                location: format!("line {}", tokens.line),
                            });
                        }
                        for _ in 0..n as usize {
                            ascii_value(&mut tokens, item, el, &p.name, &mut data)?;
                        }
                    }
                }
            }
        }
        el.data = data;
    }
    if tokens.next().is_some() {
        let offset = tokens.pos
            - tokens.bytes[..tokens.pos]
                .iter()
                .rev()
                .take_while(|b| !b.is_ascii_whitespace())
                .count();
        return Err(Error::TrailingData { offset });
    }
    Ok(())
}

/// The next token as a value of type `t`, appended to `data`.
fn ascii_value(
    tokens: &mut Tokens,
    t: ScalarType,
    el: &Element,
    property: &str,
    data: &mut Vec<u8>,
) -> Result<f64> {
    let (token, line) = tokens.next().ok_or_else(|| Error::Truncated {
        offset: tokens.bytes.len(),
        element: el.name.clone(),
    })?;
    parse_token(token, t, data).ok_or_else(|| Error::BadAsciiToken {
        line,
        token: String::from_utf8_lossy(token).into_owned(),
        type_name: t.name(),
        element: el.name.clone(),
        property: property.to_string(),
    })
}

/// Parses one ascii value of type `t`, appends it little-endian, returns it.
fn parse_token(token: &[u8], t: ScalarType, out: &mut Vec<u8>) -> Option<f64> {
    let text = std::str::from_utf8(token).ok()?;
    macro_rules! int {
        ($ty:ty) => {{
            let v: $ty = text.parse().ok()?;
            out.extend_from_slice(&v.to_le_bytes());
            v as f64
        }};
    }
    Some(match t {
        ScalarType::Char => int!(i8),
        ScalarType::UChar => int!(u8),
        ScalarType::Short => int!(i16),
        ScalarType::UShort => int!(u16),
        ScalarType::Int => int!(i32),
        ScalarType::UInt => int!(u32),
        ScalarType::Float => int!(f32),
        ScalarType::Double => int!(f64),
    })
}

/// Writes every element's records in `format`.
pub(crate) fn write_body(elements: &[Element], format: Format, out: &mut Vec<u8>) {
    match format {
        Format::BinaryLittleEndian => {
            for el in elements {
                out.extend_from_slice(&el.data);
            }
        }
        Format::BinaryBigEndian => {
            for el in elements {
                for_each_value(el, |event| {
                    if let Value::Scalar { ty, bytes, .. } = event {
                        out.extend(bytes[..ty.size()].iter().rev());
                    }
                });
            }
        }
        Format::Ascii => {
            for el in elements {
                for_each_value(el, |event| match event {
                    Value::Scalar { ty, bytes, first } => {
                        if !first {
                            out.push(b' ');
                        }
                        write_ascii_value(out, ty, bytes);
                    }
                    Value::EndOfRecord => out.push(b'\n'),
                });
            }
        }
    }
}

/// What [`for_each_value`] reports, in file order.
enum Value<'a> {
    /// One stored value (its bytes start the slice); `first` in its record.
    Scalar {
        ty: ScalarType,
        bytes: &'a [u8],
        first: bool,
    },
    /// The record just ended.
    EndOfRecord,
}

fn for_each_value<'a>(el: &'a Element, mut f: impl FnMut(Value<'a>)) {
    let data = &el.data;
    let mut pos = 0;
    for _ in 0..el.count {
        let mut first = true;
        let mut emit = |ty: ScalarType, pos: &mut usize| {
            f(Value::Scalar {
                ty,
                bytes: &data[*pos..],
                first,
            });
            first = false;
            *pos += ty.size();
        };
        for p in &el.properties {
            match p.ty {
                PropertyType::Scalar(t) => emit(t, &mut pos),
                PropertyType::List { count, item } => {
                    let n = list_len(count, &data[pos..]).unwrap_or(0);
                    emit(count, &mut pos);
                    for _ in 0..n {
                        emit(item, &mut pos);
                    }
                }
            }
        }
        f(Value::EndOfRecord);
    }
}

fn write_ascii_value(out: &mut Vec<u8>, t: ScalarType, bytes: &[u8]) {
    let float = |out: &mut Vec<u8>, v: f64, text: std::fmt::Arguments| {
        if v.is_nan() {
            out.extend_from_slice(b"nan");
        } else if v.is_infinite() {
            out.extend_from_slice(if v > 0.0 { b"inf" } else { b"-inf" });
        } else {
            let _ = out.write_fmt(text);
        }
    };
    let _ = match t {
        ScalarType::Char => write!(out, "{}", bytes[0] as i8),
        ScalarType::UChar => write!(out, "{}", bytes[0]),
        ScalarType::Short => write!(out, "{}", i16::from_le_bytes(array(bytes))),
        ScalarType::UShort => write!(out, "{}", u16::from_le_bytes(array(bytes))),
        ScalarType::Int => write!(out, "{}", i32::from_le_bytes(array(bytes))),
        ScalarType::UInt => write!(out, "{}", u32::from_le_bytes(array(bytes))),
        ScalarType::Float => {
            let v = f32::from_le_bytes(array(bytes));
            float(out, v as f64, format_args!("{v}"));
            Ok(())
        }
        ScalarType::Double => {
            let v = f64::from_le_bytes(array(bytes));
            float(out, v, format_args!("{v}"));
            Ok(())
        }
    };
}

/// The bytes element `el` takes in a binary body, its records read from
/// `reader` (at `start` in the file) only when they hold lists; checked
/// as the whole-file reader checks them.
pub(crate) fn binary_element_len(
    el: &Element,
    reader: &mut std::io::BufReader<impl std::io::Read + std::io::Seek>,
    start: u64,
    big_endian: bool,
) -> Result<u64> {
    if let Some(stride) = el.fixed_stride() {
        return (el.count as u64)
            .checked_mul(stride as u64)
            .ok_or_else(|| truncated(el, start));
    }
    std::io::Seek::seek(reader, std::io::SeekFrom::Start(start))
        .map_err(|_| truncated(el, start))?;
    let mut pos = start;
    let mut count_bytes = [0u8; 8];
    for _ in 0..el.count {
        for p in &el.properties {
            let skip = match p.ty {
                PropertyType::Scalar(t) => t.size() as u64,
                PropertyType::List { count, item } => {
                    let bytes = &mut count_bytes[..count.size()];
                    std::io::Read::read_exact(reader, bytes).map_err(|_| truncated(el, pos))?;
                    if big_endian {
                        bytes.reverse();
                    }
                    pos += count.size() as u64;
                    let n = list_len(count, bytes).ok_or_else(|| Error::BadListCount {
                        element: el.name.clone(),
                        property: p.name.clone(),
                        location: format!("byte offset {}", pos - count.size() as u64),
                    })?;
                    (n * item.size()) as u64
                }
            };
            reader
                .seek_relative(skip as i64)
                .map_err(|_| truncated(el, pos))?;
            pos += skip;
        }
    }
    Ok(pos - start)
}

fn truncated(el: &Element, offset: u64) -> Error {
    Error::Truncated {
        offset: offset as usize,
        element: el.name.clone(),
    }
}
