//! Our own PLY codec (SPEC §9): ascii and binary of either endianness,
//! float or double positions (doubles taken relative to a local origin),
//! colors under three name families and four types or packed into one
//! `rgb`/`rgba` value, and everything else — normals, alpha, faces,
//! comments, obj_info — kept and written back unchanged.
//!
//! Every element is held as little-endian records whatever the file's
//! format, so writing the same format back is a copy, changing colors is a
//! patch of a few bytes per point, and converting formats is one walk.

mod body;
mod header;
mod types;

use std::path::Path;

pub use types::{Element, Format, Property, PropertyType, ScalarType};

use super::bytes::{array, check_color_update, repack, unpack};
use super::encoding::Encoding;
use super::records::{self, RecordCodec, RecordFrame};
use super::source::Input;
use crate::cloud::PointCloud;
use crate::color_space::{ColorSpace, level_of_u16, level_of_unit, u16_of_level};
use crate::error::{Error, Result};
use header::{Header, HeaderLine, parse_header};

/// Where one vertex property lives in a record, and its type.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Field {
    name: &'static str,
    offset: usize,
    ty: ScalarType,
}

/// Where a vertex keeps its color.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ColorFields {
    /// One property per band.
    Bands([Field; 3]),
    /// `rgb` or `rgba` as 0xAARRGGBB in a float's or a uint's four bytes.
    Packed(Field),
}

#[derive(Debug, Clone, PartialEq)]
struct VertexLayout {
    element: usize,
    stride: usize,
    position: [Field; 3],
    color: ColorFields,
}

/// A parsed PLY file: the cloud colorsmooth works on, plus everything else
/// the file held, to be written back.
#[derive(Debug, Clone, PartialEq)]
pub struct PlyFile {
    format: Format,
    lines: Vec<HeaderLine>,
    /// The bytes of the header's `Text` lines.
    text: Vec<u8>,
    elements: Vec<Element>,
    layout: VertexLayout,
    cloud: PointCloud,
    origin: [f64; 3],
}

const COLOR_FAMILIES: [[&str; 3]; 3] = [
    ["red", "green", "blue"],
    ["diffuse_red", "diffuse_green", "diffuse_blue"],
    ["r", "g", "b"],
];

impl PlyFile {
    /// Parses a whole PLY file held in memory.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let (header, layout, _) = Self::read_records(bytes, false)?;
        Self::assemble(header, layout)
    }

    /// As [`PlyFile::parse`], taking the buffer: a binary file's vertex
    /// records stay in it (moved to its start) instead of being copied, so
    /// reading costs the file's size once plus the cloud.
    pub fn parse_owned(mut bytes: Vec<u8>) -> Result<Self> {
        let (mut header, layout, untaken) = Self::read_records(&bytes, true)?;
        if let Some(body::Untaken { element, range }) = untaken {
            bytes.truncate(range.end);
            bytes.drain(..range.start);
            let el = &mut header.elements[element];
            el.data = bytes;
            if let (Format::BinaryBigEndian, Some(stride)) = (header.format, el.fixed_stride()) {
                body::to_little_endian(el, stride);
            }
        }
        Self::assemble(header, layout)
    }

    fn read_records(
        bytes: &[u8],
        leave_largest: bool,
    ) -> Result<(Header, VertexLayout, Option<body::Untaken>)> {
        let mut header = parse_header(bytes)?;
        let layout = vertex_layout(&header.elements)?;
        let untaken = body::read_body(
            &mut header.elements,
            header.format,
            bytes,
            header.body_start,
            header.line_count,
            leave_largest,
        )?;
        Ok((header, layout, untaken))
    }

    fn assemble(header: Header, layout: VertexLayout) -> Result<Self> {
        let mut ply = PlyFile {
            format: header.format,
            lines: header.lines,
            text: header.text,
            elements: header.elements,
            layout,
            cloud: PointCloud {
                positions: Vec::new(),
                colors: Vec::new(),
                grid: None,
            },
            origin: [0.0; 3],
        };
        ply.origin = ply.local_origin();
        ply.cloud = ply.decode_cloud()?;
        Ok(ply)
    }

    /// The vertex count the header declares, read from the header alone
    /// (for refusing a cloud before its body is read).
    pub fn declared_points(bytes: &[u8]) -> Result<u64> {
        let header = parse_header(bytes)?;
        let vertex = header.elements.iter().find(|e| e.name == "vertex");
        Ok(vertex.ok_or(Error::MissingVertexElement)?.count as u64)
    }

    /// Reads and parses a file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        Self::parse_owned(super::bytes::read_bytes(path.as_ref())?)
    }

    /// The frame and vertex codec of the binary PLY at `path`, for a run
    /// that streams its vertices (ascii bodies are read whole).
    pub(crate) fn open_records(input: &Input) -> Result<(RecordFrame, Box<dyn RecordCodec>)> {
        let header = records::parse_head(input, parse_header)?;
        let file_len = input.len();
        let layout = vertex_layout(&header.elements)?;
        let big_endian = match header.format {
            Format::Ascii => {
                return Err(Error::NotStreamable {
                    container: "ascii PLY",
                    reason: "read it whole, without a memory budget, or write it as binary first (format binary_little_endian)",
                });
            }
            Format::BinaryLittleEndian => false,
            Format::BinaryBigEndian => true,
        };
        // (In wasm32 a body past 4 GiB is more than any count can refuse.)
        let body_len = usize::try_from(file_len.saturating_sub(header.body_start as u64))
            .unwrap_or(usize::MAX - header.body_start);
        body::check_declared(&header.elements, header.format, header.body_start, body_len)?;
        let mut at = header.body_start as u64;
        let mut records_start = at;
        input.at(at, |source| {
            let mut reader = std::io::BufReader::with_capacity(1 << 16, source);
            for (k, el) in header.elements.iter().enumerate() {
                if k == layout.element {
                    records_start = at;
                }
                at += body::binary_element_len(el, &mut reader, at, big_endian)?;
                if at > file_len {
                    return Err(Error::Truncated {
                        offset: file_len as usize,
                        element: el.name.clone(),
                    });
                }
            }
            Ok(())
        })?;
        if at < file_len {
            return Err(Error::TrailingData {
                offset: at as usize,
            });
        }
        let vertex = &header.elements[layout.element];
        let records_end = records_start + (vertex.count * layout.stride) as u64;
        let mut head = Vec::new();
        write_header(
            header.format,
            &header.lines,
            &header.text,
            &header.elements,
            &mut head,
        );
        let frame = RecordFrame {
            header: head,
            before: header.body_start as u64..records_start,
            records_start,
            count: vertex.count as u64,
            after: records_end..file_len,
            big_endian: big_endian.then(|| vertex.scalar_sizes()),
            encoding: match big_endian {
                true => Encoding::BinaryBigEndian,
                false => Encoding::BinaryLittleEndian,
            },
        };
        Ok((frame, Box::new(layout)))
    }

    /// A new binary little-endian file holding `cloud` (float x y z, uchar
    /// red green blue; `obj_info num_cols/num_rows` when organized).
    pub fn from_cloud(cloud: &PointCloud, comment: &str) -> Self {
        let mut lines = vec![HeaderLine::Format];
        let mut text = Vec::new();
        let mut push_text = |line: String| {
            let start = text.len();
            text.extend_from_slice(line.as_bytes());
            lines.push(HeaderLine::Text(start..text.len()));
        };
        for line in comment.lines() {
            push_text(format!("comment {line}"));
        }
        if let Some(g) = cloud.grid {
            push_text(format!("obj_info num_cols {}", g.width));
            push_text(format!("obj_info num_rows {}", g.height));
        }
        lines.push(HeaderLine::Element(0));
        let scalar = |ty: ScalarType, name: &str| Property {
            name: name.to_string(),
            ty: PropertyType::Scalar(ty),
            declaration: format!("property {} {name}", ty.name()),
        };
        let mut data = Vec::with_capacity(cloud.len() * 15);
        for (p, c) in cloud.positions.iter().zip(&cloud.colors) {
            for v in p {
                data.extend_from_slice(&v.to_le_bytes());
            }
            data.extend_from_slice(c);
        }
        let elements = vec![Element {
            name: "vertex".into(),
            count: cloud.len(),
            properties: vec![
                scalar(ScalarType::Float, "x"),
                scalar(ScalarType::Float, "y"),
                scalar(ScalarType::Float, "z"),
                scalar(ScalarType::UChar, "red"),
                scalar(ScalarType::UChar, "green"),
                scalar(ScalarType::UChar, "blue"),
            ],
            declaration: format!("element vertex {}", cloud.len()),
            data,
        }];
        let field = |name, offset, ty| Field { name, offset, ty };
        let f = ScalarType::Float;
        let u = ScalarType::UChar;
        PlyFile {
            format: Format::BinaryLittleEndian,
            lines,
            text,
            elements,
            layout: VertexLayout {
                element: 0,
                stride: 15,
                position: [field("x", 0, f), field("y", 4, f), field("z", 8, f)],
                color: ColorFields::Bands([
                    field("red", 12, u),
                    field("green", 13, u),
                    field("blue", 14, u),
                ]),
            },
            cloud: cloud.clone(),
            origin: [0.0; 3],
        }
    }

    /// The cloud: f32 positions, 8-bit colors, organized size if the file has one.
    pub fn cloud(&self) -> &PointCloud {
        &self.cloud
    }

    /// What was subtracted from each axis before narrowing to f32 (SPEC §9):
    /// ⌊minimum⌋ of a double axis, 0 for a float axis.
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// The body format the file was read in.
    pub fn format(&self) -> Format {
        self.format
    }

    /// Every element, the vertex element included.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Replaces the colors of the points where `rewrite` is true, each in
    /// its own property type (SPEC §9); the other points keep their bytes.
    pub fn set_colors(&mut self, colors: &[[u8; 3]], rewrite: &[bool]) -> Result<()> {
        check_color_update(self.cloud.len(), colors, rewrite)?;
        let layout = &self.layout;
        let data = &mut self.elements[layout.element].data;
        for (i, (c, _)) in (colors.iter().zip(rewrite).enumerate()).filter(|(_, (_, r))| **r) {
            layout.set_color(&mut data[i * layout.stride..(i + 1) * layout.stride], *c);
            self.cloud.colors[i] = *c;
        }
        Ok(())
    }

    /// The file in `format` (header lines and every element kept). In ascii
    /// a packed `float rgb` is written as `uint rgb`, the integer of its
    /// bits, as PCL does for PCD: an opaque color's bits are a NaN as a
    /// float, and "nan" would lose them.
    pub fn to_bytes(&self, format: Format) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.written_len(format));
        self.write_into(format, &mut out);
        out
    }

    /// At least the bytes [`PlyFile::to_bytes`] gives in `format` (a
    /// caller reserves them first, so a failed allocation is an error).
    pub(crate) fn written_len(&self, format: Format) -> usize {
        let body: usize = self.elements.iter().map(|e| e.data.len()).sum();
        let body = if format == Format::Ascii {
            body * 3
        } else {
            body
        };
        let declarations: usize = (self.elements.iter())
            .map(|e| {
                2 + e.declaration.len()
                    + e.properties
                        .iter()
                        .map(|p| 2 + p.declaration.len())
                        .sum::<usize>()
            })
            .sum();
        256 + self.text.len() + self.lines.len() + declarations + body
    }

    /// Appends the file in `format` to `out`.
    pub(crate) fn write_into(&self, format: Format, out: &mut Vec<u8>) {
        let retyped;
        let elements = match self.layout.color {
            ColorFields::Packed(f) if f.ty == ScalarType::Float && format == Format::Ascii => {
                retyped = self.with_uint_color(f.name);
                &retyped
            }
            _ => &self.elements,
        };
        write_header(format, &self.lines, &self.text, elements, out);
        body::write_body(elements, format, out);
    }

    /// The elements with the vertex property `name` declared `uint`.
    fn with_uint_color(&self, name: &str) -> Vec<Element> {
        let mut elements = self.elements.clone();
        for p in &mut elements[self.layout.element].properties {
            if p.name == name {
                p.ty = PropertyType::Scalar(ScalarType::UInt);
                p.declaration = format!("property uint {name}");
            }
        }
        elements
    }

    fn decode_cloud(&self) -> Result<PointCloud> {
        let l = &self.layout;
        let el = &self.elements[l.element];
        let mut positions = Vec::with_capacity(el.count);
        let mut colors = Vec::with_capacity(el.count);
        for (i, record) in el.data.chunks_exact(l.stride).enumerate() {
            positions.push(l.position(record, self.origin));
            colors.push(l.color(record, i as u64)?);
        }
        let cloud = PointCloud::new(positions, colors)?;
        let info = |key: &str| {
            self.lines.iter().find_map(|line| match line {
                HeaderLine::Text(range) => {
                    let mut w = std::str::from_utf8(&self.text[range.clone()])
                        .ok()?
                        .split_ascii_whitespace();
                    (w.next() == Some("obj_info") && w.next() == Some(key))
                        .then(|| w.next()?.parse::<usize>().ok())
                        .flatten()
                }
                _ => None,
            })
        };
        Ok(match (info("num_cols"), info("num_rows")) {
            (Some(w), Some(h)) if w.checked_mul(h) == Some(cloud.len()) => cloud.with_grid(w, h)?,
            _ => cloud,
        })
    }

    /// SPEC §9: ⌊min⌋ over the finite values of each double axis, in f64.
    fn local_origin(&self) -> [f64; 3] {
        let l = &self.layout;
        super::records::local_origin(l, self.elements[l.element].data.chunks_exact(l.stride))
    }
}

/// Writes the header: the `format` line for `format`, the text lines as
/// they were read, each element's declaration and properties.
fn write_header(
    format: Format,
    lines: &[HeaderLine],
    text: &[u8],
    elements: &[Element],
    out: &mut Vec<u8>,
) {
    out.extend_from_slice(b"ply\n");
    for line in lines {
        match line {
            HeaderLine::Format => {
                out.extend_from_slice(format!("format {format} 1.0\n").as_bytes())
            }
            HeaderLine::Text(range) => {
                out.extend_from_slice(&text[range.clone()]);
                out.push(b'\n');
            }
            HeaderLine::Element(e) => {
                let el = &elements[*e];
                out.extend_from_slice(el.declaration.as_bytes());
                out.push(b'\n');
                for p in &el.properties {
                    out.extend_from_slice(p.declaration.as_bytes());
                    out.push(b'\n');
                }
            }
        }
    }
    out.extend_from_slice(b"end_header\n");
}

impl RecordCodec for VertexLayout {
    fn stride(&self) -> usize {
        self.stride
    }

    fn coordinates(&self, record: &[u8]) -> [f64; 3] {
        self.position.map(|f| f.ty.read_f64(&record[f.offset..]))
    }

    fn double_axes(&self) -> [bool; 3] {
        self.position.map(|f| f.ty == ScalarType::Double)
    }

    fn color(&self, record: &[u8], vertex: u64) -> Result<[u8; 3]> {
        Ok(match self.color {
            ColorFields::Bands(fields) => band_color(record, &fields, vertex as usize)?,
            ColorFields::Packed(f) => {
                unpack(u32::from_le_bytes(array(&record[f.offset..f.offset + 4])))
            }
        })
    }

    fn set_color(&self, record: &mut [u8], c: [u8; 3]) {
        match self.color {
            ColorFields::Bands(fields) => {
                for (field, v) in fields.iter().zip(c) {
                    let at = &mut record[field.offset..field.offset + field.ty.size()];
                    match field.ty {
                        ScalarType::UChar => at[0] = v,
                        ScalarType::UShort => at.copy_from_slice(&u16_of_level(v).to_le_bytes()),
                        ScalarType::Float => at.copy_from_slice(&(v as f32 / 255.0).to_le_bytes()),
                        _ => at.copy_from_slice(&(v as f64 / 255.0).to_le_bytes()),
                    }
                }
            }
            ColorFields::Packed(field) => {
                let at = &mut record[field.offset..field.offset + 4];
                let packed = repack(u32::from_le_bytes(array(at)), c);
                at.copy_from_slice(&packed.to_le_bytes());
            }
        }
    }
}

/// One color from its three band properties (SPEC §9's type rules).
fn band_color(record: &[u8], fields: &[Field; 3], vertex: usize) -> Result<[u8; 3]> {
    let mut c = [0u8; 3];
    for (b, f) in fields.iter().enumerate() {
        let raw = &record[f.offset..];
        c[b] = match f.ty {
            ScalarType::UChar => raw[0],
            ScalarType::UShort => level_of_u16(u16::from_le_bytes(array(raw))),
            _ => {
                let v = f.ty.read_f64(raw);
                if v.is_nan() {
                    return Err(Error::NanColor {
                        vertex,
                        property: f.name.to_string(),
                    });
                }
                level_of_unit(v, ColorSpace::Srgb)
            }
        };
    }
    Ok(c)
}

/// Byte offset of a scalar property in a fixed-size record.
fn property_offset(el: &Element, name: &str) -> Option<usize> {
    let mut offset = 0;
    for p in &el.properties {
        if p.name == name {
            return Some(offset);
        }
        match p.ty {
            PropertyType::Scalar(t) => offset += t.size(),
            PropertyType::List { .. } => return None,
        }
    }
    None
}

fn vertex_layout(elements: &[Element]) -> Result<VertexLayout> {
    let element = elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or(Error::MissingVertexElement)?;
    let el = &elements[element];
    if let Some(p) = el
        .properties
        .iter()
        .find(|p| matches!(p.ty, PropertyType::List { .. }))
    {
        return Err(Error::ListInVertex {
            property: p.name.clone(),
        });
    }
    let stride = el.fixed_stride().unwrap_or(0);
    let field = |name: &'static str,
                 allowed: &[ScalarType],
                 expected: &'static str|
     -> Result<Option<Field>> {
        let Some(p) = el.properties.iter().find(|p| p.name == name) else {
            return Ok(None);
        };
        let PropertyType::Scalar(ty) = p.ty else {
            return Err(Error::ListInVertex {
                property: p.name.clone(),
            });
        };
        if !allowed.contains(&ty) {
            return Err(Error::UnsupportedPropertyType {
                property: name.to_string(),
                type_name: ty.name(),
                expected,
            });
        }
        Ok(property_offset(el, name).map(|offset| Field { name, offset, ty }))
    };
    use ScalarType::*;
    let mut position = [Field {
        name: "x",
        offset: 0,
        ty: Float,
    }; 3];
    for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
        position[k] = field(axis, &[Float, Double], "float or double")?
            .ok_or(Error::MissingPosition { axis })?;
    }
    for family in COLOR_FAMILIES {
        let found: Vec<Option<Field>> = family
            .iter()
            .map(|name| {
                field(
                    name,
                    &[UChar, UShort, Float, Double],
                    "uchar, ushort, float or double",
                )
            })
            .collect::<Result<_>>()?;
        if let [Some(r), Some(g), Some(b)] = found[..] {
            return Ok(VertexLayout {
                element,
                stride,
                position,
                color: ColorFields::Bands([r, g, b]),
            });
        }
    }
    let packed = match field("rgb", &[Float, UInt], "float or uint (packed 0x00RRGGBB)")? {
        Some(f) => Some(f),
        None => field("rgba", &[UInt], "uint (packed 0xAARRGGBB)")?,
    };
    packed
        .map(|f| VertexLayout {
            element,
            stride,
            position,
            color: ColorFields::Packed(f),
        })
        .ok_or(Error::MissingColor)
}
