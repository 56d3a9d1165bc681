//! Where a PCD record keeps each field, its position and its color: the
//! record codec the whole-file reader and the streamed one share.

use super::types::{PcdColors, PcdField, bad, find_colors};
use crate::color_space::WideLevels;
use crate::error::Result;
use crate::io::bytes::repack;
use crate::io::bytes::unpack;
use crate::io::records::RecordCodec;

/// Where a PCD record keeps each field, its position and its color.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PcdLayout {
    pub(super) fields: Vec<PcdField>,
    pub(super) stride: usize,
    pub(super) position: [usize; 3],
    pub(super) color: PcdColors,
}

impl PcdLayout {
    /// The layout of records of `fields`: x, y and z floats (any case, as
    /// PDAL writes `X Y Z`) and a color (SPEC §9).
    pub(super) fn of(fields: Vec<PcdField>) -> Result<Self> {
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
                8 => f64::from_le_bytes(crate::io::bytes::array(at)),
                _ => f32::from_le_bytes(crate::io::bytes::array(at)) as f64,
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
            bands.map(|f| u16::from_le_bytes(crate::io::bytes::array(&record[self.offset(f)..])))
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
            PcdColors::Packed(f) => unpack(u32::from_le_bytes(crate::io::bytes::array(at(f)))),
            PcdColors::Separate(bands, None) => bands.map(|f| at(f)[0]),
            PcdColors::Separate(bands, Some(wide)) => {
                bands.map(|f| wide.level(u16::from_le_bytes(crate::io::bytes::array(at(f)))))
            }
        })
    }

    fn set_color(&self, record: &mut [u8], c: [u8; 3]) {
        match self.color {
            PcdColors::Packed(field) => {
                let at = self.offset(field);
                let bytes = &mut record[at..at + 4];
                let packed = repack(u32::from_le_bytes(crate::io::bytes::array(bytes)), c);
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
                    let old = u16::from_le_bytes(crate::io::bytes::array(&record[at..]));
                    record[at..at + 2].copy_from_slice(&wide.rewrite(old, c[b]).to_le_bytes());
                }
            }
        }
    }
}
