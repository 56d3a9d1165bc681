//! Cloud files: PLY, LAS/LAZ and PCD behind one entry point that recognises
//! the format from the first bytes, not the name (SPEC §9).
//!
//! Each codec keeps everything the filters do not touch and writes it back
//! unchanged; only the smoothed points' colors change. [`CloudFile`] is what
//! the CLI, the wasm API and the page use; the codecs stay reachable for
//! what only one format has (PLY elements, PCD fields, LAS versions).

pub(crate) mod bytes;
pub(crate) mod decisions;
mod encoding;
pub mod las;
mod lzf;
pub mod pcd;
pub mod ply;
pub mod records;
pub mod source;
pub mod stream;

pub use bytes::reserve;
pub use decisions::FileDecisions;
pub(crate) use encoding::Container;
pub use encoding::Encoding;
pub use source::{Input, Pieces, Sink, Source};

use std::path::Path;

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use bytes::read_bytes;
use las::LasFile;
use pcd::{DataKind, PcdFile};
use ply::PlyFile;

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
            (CloudFile::Ply(f), Encoding::Ascii) => ply_bytes(f, ply::Format::Ascii)?,
            (CloudFile::Ply(f), Encoding::BinaryLittleEndian) => {
                ply_bytes(f, ply::Format::BinaryLittleEndian)?
            }
            (CloudFile::Ply(f), Encoding::BinaryBigEndian) => {
                ply_bytes(f, ply::Format::BinaryBigEndian)?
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

/// A PLY file's bytes in `format`, their room reserved first: a failed
/// allocation is an error (SPEC §9), not an abort.
fn ply_bytes(file: &PlyFile, format: ply::Format) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    bytes::reserve(&mut out, file.written_len(format))?;
    file.write_into(format, &mut out);
    Ok(out)
}
