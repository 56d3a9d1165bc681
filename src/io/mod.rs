//! Cloud files: PLY, LAS/LAZ and PCD behind one entry point that recognises
//! the format from the first bytes, not the name (SPEC §9).
//!
//! Each codec keeps everything the filters do not touch and writes it back
//! unchanged; only the smoothed points' colors change. [`CloudFile`] is what
//! the CLI, the wasm API and the page use; the codecs stay reachable for
//! what only one format has (PLY elements, PCD fields, LAS versions).

pub mod las;
mod lzf;
pub mod pcd;
pub mod ply;
pub mod records;
pub mod stream;

use std::path::Path;

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::options::named_enum;
use las::LasFile;
use pcd::{DataKind, PcdFile};
use ply::PlyFile;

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

/// Reads a file of any format colorsmooth reads and keeps only its cloud
/// (for tools that score or picture clouds and write nothing back).
pub fn read_cloud(path: impl AsRef<Path>) -> Result<PointCloud> {
    Ok(CloudFile::read(path)?.cloud().clone())
}

/// A cloud file of any format colorsmooth reads.
#[derive(Debug, Clone, PartialEq)]
pub enum CloudFile {
    /// Stanford PLY.
    Ply(PlyFile),
    /// ASPRS LAS or LAZ.
    Las(LasFile),
    /// PCL's PCD.
    Pcd(PcdFile),
}

impl CloudFile {
    /// Parses a file held in memory, recognising its format from the first bytes.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        Ok(match Container::sniff(bytes)? {
            Container::Ply => CloudFile::Ply(PlyFile::parse(bytes)?),
            Container::Las => CloudFile::Las(LasFile::parse(bytes)?),
            Container::Pcd => CloudFile::Pcd(PcdFile::parse(bytes)?),
        })
    }

    /// The number of points the file's header declares, from the header
    /// alone: a front end with a memory ceiling refuses a cloud with this
    /// before reading its body. `bytes` may be just the file's start.
    pub fn declared_points(bytes: &[u8]) -> Result<u64> {
        match Container::sniff(bytes)? {
            Container::Ply => PlyFile::declared_points(bytes),
            Container::Las => LasFile::declared_points(bytes),
            Container::Pcd => PcdFile::declared_points(bytes),
        }
    }

    /// As [`CloudFile::parse`], taking the buffer: a binary PLY keeps its
    /// vertex records in it instead of copying them.
    pub fn parse_owned(bytes: Vec<u8>) -> Result<Self> {
        match Container::sniff(&bytes)? {
            Container::Ply => Ok(CloudFile::Ply(PlyFile::parse_owned(bytes)?)),
            _ => Self::parse(&bytes),
        }
    }

    /// Reads and parses a file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        Self::parse_owned(read_bytes(path.as_ref())?)
    }

    /// The cloud the filters work on.
    pub fn cloud(&self) -> &PointCloud {
        match self {
            CloudFile::Ply(f) => f.cloud(),
            CloudFile::Las(f) => f.cloud(),
            CloudFile::Pcd(f) => f.cloud(),
        }
    }

    /// What was subtracted from each axis before narrowing to f32 (SPEC §9).
    pub fn origin(&self) -> [f64; 3] {
        match self {
            CloudFile::Ply(f) => f.origin(),
            CloudFile::Las(f) => f.origin(),
            CloudFile::Pcd(f) => f.origin(),
        }
    }

    /// "PLY", "LAS" or "PCD".
    pub fn container(&self) -> &'static str {
        match self {
            CloudFile::Ply(_) => "PLY",
            CloudFile::Las(_) => "LAS",
            CloudFile::Pcd(_) => "PCD",
        }
    }

    /// The encoding the file was read in.
    pub fn encoding(&self) -> Encoding {
        match self {
            CloudFile::Ply(f) => match f.format() {
                ply::Format::Ascii => Encoding::Ascii,
                ply::Format::BinaryLittleEndian => Encoding::BinaryLittleEndian,
                ply::Format::BinaryBigEndian => Encoding::BinaryBigEndian,
            },
            CloudFile::Las(f) if f.is_compressed() => Encoding::Laz,
            CloudFile::Las(_) => Encoding::Las,
            CloudFile::Pcd(f) => match f.kind() {
                DataKind::Ascii => Encoding::Ascii,
                DataKind::Binary => Encoding::Binary,
                DataKind::BinaryCompressed => Encoding::BinaryCompressed,
            },
        }
    }

    /// Replaces the colors of the points where `rewrite` is true, each in
    /// its file's own representation; the other points keep their bytes.
    pub fn set_colors(&mut self, colors: &[[u8; 3]], rewrite: &[bool]) -> Result<()> {
        match self {
            CloudFile::Ply(f) => f.set_colors(colors, rewrite),
            CloudFile::Las(f) => f.set_colors(colors, rewrite),
            CloudFile::Pcd(f) => f.set_colors(colors, rewrite),
        }
    }

    /// The file in `encoding` (default: the one it was read in). A container
    /// is written in its own encodings only: PLY as PLY, LAZ as LAZ.
    pub fn to_bytes(&self, encoding: Option<Encoding>) -> Result<Vec<u8>> {
        let encoding = encoding.unwrap_or(self.encoding());
        let wrong = |expected: &'static str| Error::WrongEncoding {
            container: self.container(),
            encoding: encoding.name(),
            expected,
        };
        Ok(match (self, encoding) {
            (CloudFile::Ply(f), Encoding::Ascii) => f.to_bytes(ply::Format::Ascii),
            (CloudFile::Ply(f), Encoding::BinaryLittleEndian) => {
                f.to_bytes(ply::Format::BinaryLittleEndian)
            }
            (CloudFile::Ply(f), Encoding::BinaryBigEndian) => {
                f.to_bytes(ply::Format::BinaryBigEndian)
            }
            (CloudFile::Ply(_), _) => {
                return Err(wrong("ascii, binary_little_endian or binary_big_endian"));
            }
            (CloudFile::Pcd(f), Encoding::Ascii) => f.to_bytes(DataKind::Ascii),
            (CloudFile::Pcd(f), Encoding::Binary) => f.to_bytes(DataKind::Binary),
            (CloudFile::Pcd(f), Encoding::BinaryCompressed) => {
                f.to_bytes(DataKind::BinaryCompressed)
            }
            (CloudFile::Pcd(_), _) => return Err(wrong("ascii, binary or binary_compressed")),
            (CloudFile::Las(f), e) if e == self.encoding() => f.to_bytes()?,
            (CloudFile::Las(f), _) => {
                return Err(wrong(if f.is_compressed() {
                    "laz (LAZ in, LAZ out)"
                } else {
                    "las (LAS in, LAS out)"
                }));
            }
        })
    }
}

/// SPEC §9's local origin, ⌊min⌋ of the finite values of each axis (0 on
/// an axis without one), taken over points as they come.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LocalOrigin([f64; 3]);

impl Default for LocalOrigin {
    fn default() -> Self {
        LocalOrigin([f64::INFINITY; 3])
    }
}

impl LocalOrigin {
    pub(crate) fn add(&mut self, coordinates: [f64; 3]) {
        for (min, v) in self.0.iter_mut().zip(coordinates) {
            if v.is_finite() {
                *min = min.min(v);
            }
        }
    }

    pub(crate) fn origin(&self) -> [f64; 3] {
        self.0
            .map(|min| if min.is_finite() { min.floor() } else { 0.0 })
    }
}

/// A file's bytes, or an error naming the file.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(Error::io(path))
}

/// The start of a file for an error message: its first line within 16 bytes.
pub(crate) fn first_line(bytes: &[u8]) -> String {
    let head = &bytes[..bytes.len().min(16)];
    let head = head.split(|&b| b == b'\n').next().unwrap_or(head);
    String::from_utf8_lossy(head).into_owned()
}

/// The first N bytes of `bytes` (the caller knows there are enough).
#[inline]
pub(crate) fn array<const N: usize>(bytes: &[u8]) -> [u8; N] {
    let mut a = [0u8; N];
    a.copy_from_slice(&bytes[..N]);
    a
}

/// r, g, b of a packed 0xAARRGGBB value.
pub(crate) fn unpack(packed: u32) -> [u8; 3] {
    [(packed >> 16) as u8, (packed >> 8) as u8, packed as u8]
}

/// `packed` with its r, g, b replaced by `c`, its top (alpha) byte kept.
pub(crate) fn repack(packed: u32, c: [u8; 3]) -> u32 {
    (packed & 0xff00_0000) | (c[0] as u32) << 16 | (c[1] as u32) << 8 | c[2] as u32
}

/// New colors and their flags must cover the file's points.
pub(crate) fn check_color_update(
    points: usize,
    colors: &[[u8; 3]],
    rewrite: &[bool],
) -> Result<()> {
    if colors.len() != points || rewrite.len() != points {
        return Err(Error::LengthMismatch {
            what: format!(
                "{} colors and {} flags for a file of {points} points",
                colors.len(),
                rewrite.len()
            ),
        });
    }
    Ok(())
}

/// Room for `n` more items, or [`Error::OutOfMemory`] instead of an abort:
/// what readers and front ends use before copying a cloud of a size taken
/// from a file or a caller.
pub fn reserve<T>(v: &mut Vec<T>, n: usize) -> Result<()> {
    v.try_reserve_exact(n).map_err(|_| Error::OutOfMemory {
        what: format!("{n} × {} bytes", std::mem::size_of::<T>()),
    })
}

/// A count or size from a header: `Err` with what is wrong with `text` —
/// not a non-negative integer, or more than this build can address (on
/// wasm, 2³² − 1: a count the CLI reads can be too large for the page).
pub(crate) fn parse_count(text: &str) -> std::result::Result<usize, String> {
    let too_large = || {
        format!(
            "{text:?} is more than this build can address ({})",
            usize::MAX
        )
    };
    match text.parse::<u64>() {
        Ok(n) => usize::try_from(n).map_err(|_| too_large()),
        Err(e) if *e.kind() == std::num::IntErrorKind::PosOverflow => Err(too_large()),
        Err(_) => Err(format!("{text:?} is not a non-negative integer")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_is_a_non_negative_integer_this_build_can_address() {
        assert_eq!(parse_count("4096"), Ok(4096));
        assert_eq!(parse_count("0"), Ok(0));
        for bad in ["-1", "1.5", "", "12a"] {
            assert_eq!(
                parse_count(bad),
                Err(format!("{bad:?} is not a non-negative integer"))
            );
        }
        let huge = "99999999999999999999";
        assert_eq!(
            parse_count(huge),
            Err(format!(
                "{huge:?} is more than this build can address ({})",
                usize::MAX
            ))
        );
    }
}
