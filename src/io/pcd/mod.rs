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

mod body;
mod codec;
mod header;
mod types;

use body::{
    check_zero_padding, declared_bytes, read_ascii, read_binary, read_compressed, trailing_data,
    write_value,
};
use codec::PcdLayout;
use header::{Header, as_uint, parse_header, write_header};
pub use types::DataKind;
use types::{Line, PcdField};

use super::lzf;
use super::records::{self, RecordCodec};
use super::source::Input;
use crate::cloud::PointCloud;
use crate::color_space::WideLevelsScan;
use crate::error::{Error, Result};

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
            reason: "read it whole, without a memory budget, or write it as binary first (format binary)",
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
            encoding: super::encoding::Encoding::Binary,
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
