//! PCD, PCL's own format (v0.7; SPEC §9): `ascii`, `binary` and
//! `binary_compressed` (LZF over the fields stored one after another),
//! organized WIDTH×HEIGHT clouds with NaN points, colors packed into an
//! `rgb` (float or uint) or `rgba` field or held in three U 1 or U 2 fields
//! (as PDAL writes them), every other field kept.
//!
//! Our own codec rather than a crate: none we found keeps unknown fields,
//! `COUNT` > 1 fields and the data kind byte for byte and also reads
//! `binary_compressed`. It follows the PLY codec's rules: the points are held
//! as little-endian records, writing the same kind back is a copy, and a
//! smoothed color is a patch of three bytes in its record.

use std::io::Write;

use super::bytes::{repack, unpack};
use super::lzf;
use super::records::{self, RecordCodec};
use super::source::Input;
use crate::cloud::PointCloud;
use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::{Error, Result};
use crate::options::named_enum;

named_enum!(
    /// PCD's data kinds.
    DataKind, "PCD data kind", {
    /// One line of text per point.
    Ascii => "ascii",
    /// Little-endian records.
    Binary => "binary",
    /// Each field for all points in turn, LZF-compressed.
    BinaryCompressed => "binary_compressed",
});

/// One PCD field: `SIZE` bytes of `TYPE` (I, U or F), `COUNT` times.
#[derive(Debug, Clone, PartialEq)]
struct PcdField {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
    offset: usize,
}

impl PcdField {
    fn bytes(&self) -> usize {
        self.size * self.count
    }
}

/// A header line, kept in order and written back as read.
#[derive(Debug, Clone, PartialEq)]
enum Line {
    Text(String),
    /// `TYPE`: rewritten when ascii output stores a float `rgb` as uint (as PCL does).
    Type(String),
    /// `DATA`: rewritten when the kind changes.
    Data(String),
}

/// Where a PCD file keeps its colors.
#[derive(Debug, Clone, Copy, PartialEq)]
enum PcdColors {
    /// One packed `rgb` or `rgba` field (F 4 or U 4): 0x00RRGGBB.
    Packed(usize),
    /// Three fields `r g b` or `red green blue`, U 1 each (levels as they
    /// are, `None`) or U 2 each (16-bit values in the file's convention).
    Separate([usize; 3], Option<WideLevels>),
}

/// The color fields of a header: a packed `rgb`/`rgba`, else three
/// separate U 1 or U 2 fields (SPEC §9, revision 3).
fn find_colors(fields: &[PcdField], find: impl Fn(&str) -> Option<usize>) -> Result<PcdColors> {
    if let Some(color) = find("rgb").or_else(|| find("rgba")) {
        let c = &fields[color];
        if c.size != 4 || c.count != 1 || c.kind == b'I' {
            return Err(bad(
                "header",
                format!(
                    "field `{}` is {} {} × {}, expected a packed color (F 4 or U 4, COUNT 1)",
                    c.name, c.kind as char, c.size, c.count
                ),
            ));
        }
        return Ok(PcdColors::Packed(color));
    }
    let separate = [["r", "g", "b"], ["red", "green", "blue"]]
        .into_iter()
        .find_map(|names| {
            let [r, g, b] = names.map(&find);
            Some([r?, g?, b?])
        })
        .ok_or(Error::NoColors {
            format: "PCD",
            expected: "a packed `rgb` or `rgba` field, or `r g b` / `red green blue` fields",
        })?;
    let size = fields[separate[0]].size;
    for &k in &separate {
        let f = &fields[k];
        if f.kind != b'U' || f.count != 1 || !matches!(f.size, 1 | 2) || f.size != size {
            return Err(bad(
                "header",
                format!(
                    "color field `{}` is {} {} × {}, expected U 1 or U 2 (COUNT 1) like the other two",
                    f.name, f.kind as char, f.size, f.count
                ),
            ));
        }
    }
    Ok(PcdColors::Separate(separate, None))
}

/// A parsed PCD file: its cloud, and everything else it held.
#[derive(Debug, Clone, PartialEq)]
pub struct PcdFile {
    lines: Vec<Line>,
    layout: PcdLayout,
    points: usize,
    kind: DataKind,
    /// The points as little-endian records.
    data: Vec<u8>,
    /// Zero bytes after the data (PCL pads binary files to whole pages),
    /// written back when the kind is kept.
    padding: usize,
    cloud: PointCloud,
    origin: [f64; 3],
}

fn bad(location: impl Into<String>, message: impl Into<String>) -> Error {
    Error::BadPcd {
        location: location.into(),
        message: message.into(),
    }
}

impl PcdFile {
    /// True when `bytes` look like a PCD file (a `#` comment or a PCD keyword first).
    pub fn sniff(bytes: &[u8]) -> bool {
        [b"#".as_slice(), b"VERSION", b"FIELDS"]
            .iter()
            .any(|m| bytes.starts_with(m))
    }

    /// The `POINTS` the header declares, read from the header alone.
    pub fn declared_points(bytes: &[u8]) -> Result<u64> {
        Ok(parse_header(bytes)?.points as u64)
    }

    /// Parses a whole PCD file held in memory.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let Header {
            lines,
            fields,
            width,
            height,
            points,
            kind,
            body_start,
        } = parse_header(bytes)?;
        let mut layout = PcdLayout::of(fields)?;
        let (fields, stride) = (&layout.fields, layout.stride);
        let body = &bytes[body_start..];
        let (data, used) = match kind {
            DataKind::Ascii => (
                read_ascii(bytes, body_start, fields, points, stride)?,
                body.len(),
            ),
            DataKind::Binary => read_binary(body, body_start, points, stride)?,
            DataKind::BinaryCompressed => {
                read_compressed(body, body_start, fields, points, stride)?
            }
        };
        if let Some(k) = body[used..].iter().position(|&b| b != 0) {
            return Err(trailing_data((body_start + used + k) as u64));
        }
        let records = || data.chunks_exact(stride).take(points);
        let mut wide = WideLevelsScan::default();
        records()
            .filter_map(|r| layout.wide_rgb(r))
            .for_each(|v| wide.add(v));
        layout.decide_levels(wide.decide());
        let origin = records::local_origin(&layout, records());
        let mut file = PcdFile {
            lines,
            layout,
            points,
            kind,
            data,
            padding: body.len() - used,
            cloud: PointCloud::new(Vec::new(), Vec::new())?,
            origin,
        };
        file.cloud = file.decode_cloud()?;
        if height > 1 {
            file.cloud = file.cloud.with_grid(width, height)?;
        }
        Ok(file)
    }

    /// The frame and record codec of the binary PCD at `path`, for a run
    /// that streams its points (ascii and binary_compressed are read whole).
    pub(crate) fn open_records(
        input: &Input,
    ) -> Result<(records::RecordFrame, Box<dyn RecordCodec>)> {
        let header = records::parse_head(input, parse_header)?;
        let file_len = input.len();
        let layout = PcdLayout::of(header.fields)?;
        let refuse = |container| Error::NotStreamable {
            container,
            reason: "run without --memory, or write it as binary first (colorsmooth smooth --format binary)",
        };
        match header.kind {
            DataKind::Binary => {}
            DataKind::Ascii => return Err(refuse("ascii PCD")),
            DataKind::BinaryCompressed => return Err(refuse("binary_compressed PCD")),
        }
        let start = header.body_start as u64;
        let available = (file_len - start) as usize;
        let end = start
            + declared_bytes(header.points, layout.stride, available, header.body_start)? as u64;
        check_zero_padding(input, end, file_len)?;
        let mut head = Vec::new();
        write_header(
            &header.lines,
            &layout.fields,
            header.kind,
            header.kind,
            &mut head,
        );
        let frame = records::RecordFrame {
            header: head,
            before: start..start,
            records_start: start,
            count: header.points as u64,
            after: end..file_len,
            big_endian: None,
            encoding: super::Encoding::Binary,
        };
        Ok((frame, Box::new(layout)))
    }

    /// The cloud: f32 positions (NaN points invalid), 8-bit colors, organized size.
    pub fn cloud(&self) -> &PointCloud {
        &self.cloud
    }

    /// What was subtracted from each double (F 8) axis before narrowing (SPEC §9).
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// The data kind the file was read in.
    pub fn kind(&self) -> DataKind {
        self.kind
    }

    /// The field names, in order.
    pub fn field_names(&self) -> Vec<&str> {
        self.layout.fields.iter().map(|f| f.name.as_str()).collect()
    }

    /// Replaces the colors of the points where `rewrite` is true, in their
    /// own fields' type (a packed field's alpha byte kept; a 16-bit value
    /// whose level did not change kept); the other points keep their bytes.
    pub fn set_colors(&mut self, colors: &[[u8; 3]], rewrite: &[bool]) -> Result<()> {
        super::bytes::check_color_update(self.points, colors, rewrite)?;
        let stride = self.layout.stride;
        for (i, c) in colors.iter().enumerate().filter(|(i, _)| rewrite[*i]) {
            (self.layout).set_color(&mut self.data[i * stride..(i + 1) * stride], *c);
            self.cloud.colors[i] = *c;
        }
        Ok(())
    }

    /// The file with its data in `kind`.
    pub fn to_bytes(&self, kind: DataKind) -> Vec<u8> {
        let mut out = Vec::with_capacity(
            512 + self.data.len() * (1 + 2 * (kind == DataKind::Ascii) as usize),
        );
        let as_uint = |f: &PcdField| as_uint(f, kind);
        write_header(&self.lines, &self.layout.fields, self.kind, kind, &mut out);
        match kind {
            DataKind::Binary => out.extend_from_slice(&self.data),
            DataKind::BinaryCompressed => {
                let columns = self.columns();
                let packed = lzf::compress(&columns);
                out.extend_from_slice(&(packed.len() as u32).to_le_bytes());
                out.extend_from_slice(&(columns.len() as u32).to_le_bytes());
                out.extend_from_slice(&packed);
            }
            DataKind::Ascii => {
                for record in (self.data.chunks_exact(self.layout.stride.max(1))).take(self.points)
                {
                    let mut first = true;
                    for f in &self.layout.fields {
                        for c in 0..f.count {
                            if !first {
                                out.push(b' ');
                            }
                            first = false;
                            let at = &record[f.offset + c * f.size..];
                            write_value(&mut out, f, at, as_uint(f));
                        }
                    }
                    out.push(b'\n');
                }
            }
        }
        if kind == self.kind {
            out.resize(out.len() + self.padding, 0);
        }
        out
    }

    /// The records rearranged field by field, as `binary_compressed` stores them.
    fn columns(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.data.len());
        for f in &self.layout.fields {
            for record in (self.data.chunks_exact(self.layout.stride.max(1))).take(self.points) {
                out.extend_from_slice(&record[f.offset..f.offset + f.bytes()]);
            }
        }
        out
    }

    fn decode_cloud(&self) -> Result<PointCloud> {
        let mut positions = Vec::new();
        let mut colors = Vec::new();
        super::bytes::reserve(&mut positions, self.points)?;
        super::bytes::reserve(&mut colors, self.points)?;
        let records = self.data.chunks_exact(self.layout.stride).take(self.points);
        for (i, record) in records.enumerate() {
            positions.push(self.layout.position(record, self.origin));
            colors.push(self.layout.color(record, i as u64)?);
        }
        PointCloud::new(positions, colors)
    }
}

/// Where a PCD record keeps each field, its position and its color.
#[derive(Debug, Clone, PartialEq)]
struct PcdLayout {
    fields: Vec<PcdField>,
    stride: usize,
    position: [usize; 3],
    color: PcdColors,
}

impl PcdLayout {
    /// The layout of records of `fields`: x, y and z floats (any case, as
    /// PDAL writes `X Y Z`) and a color (SPEC §9).
    fn of(fields: Vec<PcdField>) -> Result<Self> {
        let stride: usize = fields.iter().map(PcdField::bytes).sum();
        let find = |name: &str| {
            fields
                .iter()
                .position(|f| f.name.eq_ignore_ascii_case(name))
        };
        let mut position = [0; 3];
        for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
            let i = find(axis).ok_or_else(|| {
                bad(
                    "header",
                    format!("no `{axis}` field (x, y and z are required)"),
                )
            })?;
            let f = &fields[i];
            if f.kind != b'F' || f.count != 1 {
                return Err(bad(
                    "header",
                    format!(
                        "field `{axis}` is {} {} × {}, expected a float (F 4 or F 8, COUNT 1)",
                        f.kind as char, f.size, f.count
                    ),
                ));
            }
            position[k] = i;
        }
        let color = find_colors(&fields, find)?;
        Ok(PcdLayout {
            fields,
            stride,
            position,
            color,
        })
    }

    fn offset(&self, field: usize) -> usize {
        self.fields[field].offset
    }
}

impl RecordCodec for PcdLayout {
    fn stride(&self) -> usize {
        self.stride
    }

    fn coordinates(&self, record: &[u8]) -> [f64; 3] {
        self.position.map(|field| {
            let at = &record[self.offset(field)..];
            match self.fields[field].size {
                8 => f64::from_le_bytes(super::bytes::array(at)),
                _ => f32::from_le_bytes(super::bytes::array(at)) as f64,
            }
        })
    }

    fn double_axes(&self) -> [bool; 3] {
        self.position.map(|field| self.fields[field].size == 8)
    }

    fn wide_rgb(&self, record: &[u8]) -> Option<[u16; 3]> {
        let PcdColors::Separate(bands, _) = self.color else {
            return None;
        };
        (self.fields[bands[0]].size == 2).then(|| {
            bands.map(|f| u16::from_le_bytes(super::bytes::array(&record[self.offset(f)..])))
        })
    }

    fn decide_levels(&mut self, levels: WideLevels) {
        if let PcdColors::Separate(bands, _) = self.color
            && self.fields[bands[0]].size == 2
        {
            self.color = PcdColors::Separate(bands, Some(levels));
        }
    }

    fn color(&self, record: &[u8], _index: u64) -> Result<[u8; 3]> {
        let at = |field: usize| &record[self.offset(field)..];
        Ok(match self.color {
            PcdColors::Packed(f) => unpack(u32::from_le_bytes(super::bytes::array(at(f)))),
            PcdColors::Separate(bands, None) => bands.map(|f| at(f)[0]),
            PcdColors::Separate(bands, Some(wide)) => {
                bands.map(|f| wide.level(u16::from_le_bytes(super::bytes::array(at(f)))))
            }
        })
    }

    fn set_color(&self, record: &mut [u8], c: [u8; 3]) {
        match self.color {
            PcdColors::Packed(field) => {
                let at = self.offset(field);
                let bytes = &mut record[at..at + 4];
                let packed = repack(u32::from_le_bytes(super::bytes::array(bytes)), c);
                bytes.copy_from_slice(&packed.to_le_bytes());
            }
            PcdColors::Separate(bands, None) => {
                for (b, &field) in bands.iter().enumerate() {
                    record[self.offset(field)] = c[b];
                }
            }
            PcdColors::Separate(bands, Some(wide)) => {
                for (b, &field) in bands.iter().enumerate() {
                    let at = self.offset(field);
                    let old = u16::from_le_bytes(super::bytes::array(&record[at..]));
                    record[at..at + 2].copy_from_slice(&wide.rewrite(old, c[b]).to_le_bytes());
                }
            }
        }
    }
}

/// The bytes of the file at `path` from `start` to `end` must be zeros
/// (PCL pads binary files to whole pages), as the whole-file reader asks.
fn check_zero_padding(input: &Input, start: u64, end: u64) -> Result<()> {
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

fn trailing_data(offset: u64) -> Error {
    bad(
        format!("byte offset {offset}"),
        "trailing data after the last point",
    )
}

/// PCL writes a float `rgb` in ascii as the integer of its bits, and says
/// so in TYPE.
fn as_uint(f: &PcdField, kind: DataKind) -> bool {
    kind == DataKind::Ascii && f.name.eq_ignore_ascii_case("rgb") && f.kind == b'F'
}

/// Writes the header lines of a file read as `read` and written as `kind`.
fn write_header(
    lines: &[Line],
    fields: &[PcdField],
    read: DataKind,
    kind: DataKind,
    out: &mut Vec<u8>,
) {
    for line in lines {
        let text = match line {
            Line::Text(t) => t.clone(),
            Line::Type(t) if !fields.iter().any(|f| as_uint(f, kind)) => t.clone(),
            Line::Type(_) => {
                let types: Vec<String> = fields
                    .iter()
                    .map(|f| {
                        (if as_uint(f, kind) {
                            'U'
                        } else {
                            f.kind as char
                        })
                        .to_string()
                    })
                    .collect();
                format!("TYPE {}", types.join(" "))
            }
            Line::Data(t) if kind == read => t.clone(),
            Line::Data(_) => format!("DATA {kind}"),
        };
        out.extend_from_slice(text.as_bytes());
        out.push(b'\n');
    }
}

struct Header {
    lines: Vec<Line>,
    fields: Vec<PcdField>,
    width: usize,
    height: usize,
    points: usize,
    kind: DataKind,
    body_start: usize,
}

fn parse_header(bytes: &[u8]) -> Result<Header> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut lines = Vec::new();
    let (mut names, mut sizes, mut types, mut counts) = (None, None, None, None);
    let (mut width, mut height, mut points) = (None, None, None);
    loop {
        line_no += 1;
        let here = format!("header line {line_no}");
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(bad(here, "the header ends before its `DATA` line"));
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let text = std::str::from_utf8(raw).map_err(|_| bad(&here, "the line is not text"))?;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        let Some(&keyword) = words.first() else {
            lines.push(Line::Text(text.to_string()));
            continue;
        };
        if keyword.starts_with('#') {
            lines.push(Line::Text(text.to_string()));
            continue;
        }
        let values = &words[1..];
        let number = |v: &str| crate::io::bytes::parse_count(v).map_err(|what| bad(&here, what));
        let numbers = || values.iter().map(|v| number(v)).collect::<Result<Vec<_>>>();
        match keyword {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" => names = Some(values.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
            "SIZE" => sizes = Some(numbers()?),
            "TYPE" => {
                let t = values
                    .iter()
                    .map(|v| match *v {
                        "I" | "U" | "F" => Ok(v.as_bytes()[0]),
                        _ => Err(bad(
                            &here,
                            format!("unknown TYPE {v:?} (expected I, U or F)"),
                        )),
                    })
                    .collect::<Result<Vec<_>>>()?;
                types = Some(t);
                lines.push(Line::Type(text.to_string()));
                continue;
            }
            "COUNT" => counts = Some(numbers()?),
            "WIDTH" => width = Some(single(values, &here, number)?),
            "HEIGHT" => height = Some(single(values, &here, number)?),
            "POINTS" => points = Some(single(values, &here, number)?),
            "DATA" => {
                let kind = match values {
                    [k] => k.parse::<DataKind>().map_err(|_| {
                        bad(
                            &here,
                            format!(
                                "unknown DATA {k:?} (expected ascii, binary or binary_compressed)"
                            ),
                        )
                    })?,
                    _ => return Err(bad(&here, "expected `DATA ascii|binary|binary_compressed`")),
                };
                lines.push(Line::Data(text.to_string()));
                let names = names.ok_or_else(|| bad(&here, "no FIELDS line before DATA"))?;
                let sizes = sizes.ok_or_else(|| bad(&here, "no SIZE line before DATA"))?;
                let types = types.ok_or_else(|| bad(&here, "no TYPE line before DATA"))?;
                let counts = counts.unwrap_or_else(|| vec![1; names.len()]);
                if sizes.len() != names.len()
                    || types.len() != names.len()
                    || counts.len() != names.len()
                {
                    return Err(bad(
                        "header",
                        format!(
                            "{} FIELDS but {} SIZE, {} TYPE and {} COUNT values",
                            names.len(),
                            sizes.len(),
                            types.len(),
                            counts.len()
                        ),
                    ));
                }
                let fields = make_fields(names, &sizes, &types, &counts)?;
                let width = width.ok_or_else(|| bad(&here, "no WIDTH line before DATA"))?;
                let height = height.unwrap_or(1);
                let points = points.unwrap_or(width.saturating_mul(height));
                if width.checked_mul(height) != Some(points) {
                    return Err(bad(
                        "header",
                        format!("WIDTH {width} × HEIGHT {height} is not POINTS {points}"),
                    ));
                }
                return Ok(Header {
                    lines,
                    fields,
                    width,
                    height,
                    points,
                    kind,
                    body_start: pos,
                });
            }
            other => return Err(bad(here, format!("unknown header keyword {other:?}"))),
        }
        lines.push(Line::Text(text.to_string()));
    }
}

fn single(values: &[&str], here: &str, number: impl Fn(&str) -> Result<usize>) -> Result<usize> {
    match values {
        [v] => number(v),
        _ => Err(bad(here, "expected one value")),
    }
}

fn make_fields(
    names: Vec<String>,
    sizes: &[usize],
    types: &[u8],
    counts: &[usize],
) -> Result<Vec<PcdField>> {
    let mut offset = 0usize;
    let mut fields = Vec::with_capacity(names.len());
    for (k, name) in names.into_iter().enumerate() {
        let (size, kind, count) = (sizes[k], types[k], counts[k]);
        let valid_size = match kind {
            b'F' => matches!(size, 4 | 8),
            _ => matches!(size, 1 | 2 | 4 | 8),
        };
        if !valid_size || count == 0 {
            return Err(bad(
                "header",
                format!(
                    "field `{name}` has TYPE {} SIZE {size} COUNT {count}",
                    kind as char
                ),
            ));
        }
        if name != "_" && fields.iter().any(|f: &PcdField| f.name == name) {
            return Err(bad("header", format!("field `{name}` declared twice")));
        }
        let bytes = size
            .checked_mul(count)
            .filter(|b| *b <= 1 << 20)
            .ok_or_else(|| bad("header", format!("field `{name}` is too large")))?;
        fields.push(PcdField {
            name,
            size,
            kind,
            count,
            offset,
        });
        offset += bytes;
    }
    Ok(fields)
}

/// `points` records of `stride` bytes, checked against what the body holds.
fn declared_bytes(points: usize, stride: usize, available: usize, offset: usize) -> Result<usize> {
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
fn read_binary(
    body: &[u8],
    body_start: usize,
    points: usize,
    stride: usize,
) -> Result<(Vec<u8>, usize)> {
    let needed = declared_bytes(points, stride, body.len(), body_start)?;
    Ok((body[..needed].to_vec(), needed))
}

fn read_compressed(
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
    let compressed = u32::from_le_bytes(super::bytes::array(a)) as usize;
    let size = u32::from_le_bytes(super::bytes::array(b)) as usize;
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

fn read_ascii(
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
    super::bytes::reserve(&mut data, points * stride)?;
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
fn parse_value(token: &[u8], f: &PcdField, out: &mut Vec<u8>) -> Option<()> {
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

fn write_value(out: &mut Vec<u8>, f: &PcdField, at: &[u8], as_uint: bool) {
    let float = |out: &mut Vec<u8>, v: f64, text: std::fmt::Arguments| {
        if v.is_nan() {
            out.extend_from_slice(b"nan");
        } else {
            let _ = out.write_fmt(text);
        }
    };
    let _ = match (f.kind, f.size) {
        _ if as_uint => write!(out, "{}", u32::from_le_bytes(super::bytes::array(at))),
        (b'F', 4) => {
            let v = f32::from_le_bytes(super::bytes::array(at));
            float(out, v as f64, format_args!("{v}"));
            Ok(())
        }
        (b'F', _) => {
            let v = f64::from_le_bytes(super::bytes::array(at));
            float(out, v, format_args!("{v}"));
            Ok(())
        }
        (b'U', 1) => write!(out, "{}", at[0]),
        (b'U', 2) => write!(out, "{}", u16::from_le_bytes(super::bytes::array(at))),
        (b'U', 4) => write!(out, "{}", u32::from_le_bytes(super::bytes::array(at))),
        (b'U', _) => write!(out, "{}", u64::from_le_bytes(super::bytes::array(at))),
        (b'I', 1) => write!(out, "{}", at[0] as i8),
        (b'I', 2) => write!(out, "{}", i16::from_le_bytes(super::bytes::array(at))),
        (b'I', 4) => write!(out, "{}", i32::from_le_bytes(super::bytes::array(at))),
        _ => write!(out, "{}", i64::from_le_bytes(super::bytes::array(at))),
    };
}
