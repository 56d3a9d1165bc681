//! PCD's shared types: its data kinds, fields, header lines and where a
//! file keeps its colors.

use crate::color_space::WideLevels;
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
pub(super) struct PcdField {
    pub(super) name: String,
    pub(super) size: usize,
    pub(super) kind: u8,
    pub(super) count: usize,
    pub(super) offset: usize,
}

impl PcdField {
    pub(super) fn bytes(&self) -> usize {
        self.size * self.count
    }
}

/// A header line, kept in order and written back as read.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Line {
    Text(String),
    /// `TYPE`: rewritten when ascii output stores a float `rgb` as uint (as PCL does).
    Type(String),
    /// `DATA`: rewritten when the kind changes.
    Data(String),
}

/// Where a PCD file keeps its colors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum PcdColors {
    /// One packed `rgb` or `rgba` field (F 4 or U 4): 0x00RRGGBB.
    Packed(usize),
    /// Three fields `r g b` or `red green blue`, U 1 each (levels as they
    /// are, `None`) or U 2 each (16-bit values in the file's convention).
    Separate([usize; 3], Option<WideLevels>),
}

/// The color fields of a header: a packed `rgb`/`rgba`, else three
/// separate U 1 or U 2 fields (SPEC §9, revision 3).
pub(super) fn find_colors(
    fields: &[PcdField],
    find: impl Fn(&str) -> Option<usize>,
) -> Result<PcdColors> {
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

pub(super) fn bad(location: impl Into<String>, message: impl Into<String>) -> Error {
    Error::BadPcd {
        location: location.into(),
        message: message.into(),
    }
}
