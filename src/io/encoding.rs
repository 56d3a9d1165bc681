//! The containers colorsmooth reads, told apart by their first bytes, and
//! their encodings, by the names the CLI, JS and the plans use.

use super::bytes::first_line;
use super::las::LasFile;
use super::pcd::PcdFile;
use crate::error::{Error, Result};
use crate::options::named_enum;

named_enum!(
    /// How a file is written: the encodings of every container colorsmooth reads.
    Encoding, "format", {
    /// PLY or PCD text.
    Ascii => "ascii",
    /// PLY, little-endian binary.
    BinaryLittleEndian => "binary_little_endian",
    /// PLY, big-endian binary.
    BinaryBigEndian => "binary_big_endian",
    /// PCD binary records.
    Binary => "binary",
    /// PCD, LZF-compressed columns.
    BinaryCompressed => "binary_compressed",
    /// Uncompressed LAS.
    Las => "las",
    /// LASzip-compressed LAS.
    Laz => "laz",
});

/// The containers colorsmooth reads, told apart by their first bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Container {
    Ply,
    Las,
    Pcd,
}

impl Container {
    /// The container whose signature `bytes` start with (SPEC §9), or an
    /// error that shows the first line.
    pub(crate) fn sniff(bytes: &[u8]) -> Result<Self> {
        if bytes.starts_with(b"ply") {
            Ok(Container::Ply)
        } else if LasFile::sniff(bytes) {
            Ok(Container::Las)
        } else if PcdFile::sniff(bytes) {
            Ok(Container::Pcd)
        } else {
            Err(Error::UnknownFileFormat {
                found: first_line(bytes),
            })
        }
    }
}
