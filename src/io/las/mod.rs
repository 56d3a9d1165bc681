//! LAS 1.0–1.4, LAZ and COPC (SPEC §9): the point formats with RGB (2, 3,
//! 5, 7, 8, 10), 16-bit colors in the file's own convention (8-bit values,
//! or levels scaled by 256 or 257), coordinates taken relative to a local
//! origin.
//!
//! The file is kept as bytes: the header and every VLR before the points,
//! the point records, and whatever follows them (EVLRs, waveform data). A
//! smoothed color is a patch of six bytes in its record, so an LAS file comes
//! back byte for byte but for those patches. LAZ points are decompressed
//! with the `laz` crate (pure Rust, builds for wasm32) and compressed again
//! with the file's own laszip VLR and chunks; then only the header's EVLR
//! offset changes (and a COPC's hierarchy, `copc.rs`).

use std::io::Cursor;

mod copc;
mod copc_build;
mod crs;
mod frame;
mod layout;
mod laz_checks;
mod region;
mod stream;
mod vpc;

pub use copc_build::{CopcBuilt, LEAF_POINTS, write_copc};
pub use crs::{CoordinateSystem, coordinate_system};
use frame::Frame;
use layout::{RecordLayout, declared_points};
pub use region::NearRead;
pub(crate) use stream::DECODED_RECORDS;
pub use stream::{CopcNode, LasStream};
pub use vpc::virtual_point_cloud;

use crate::cloud::PointCloud;
use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::Result;

/// What a LAS-family file's header says of its points, read from the
/// header alone: what a plan over many files needs of each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeaderExtent {
    /// Points, as the header declares them.
    pub points: u64,
    /// The header's minimum of each scaled coordinate.
    pub min: [f64; 3],
    /// Its maximum.
    pub max: [f64; 3],
    /// The local origin (SPEC §11: ⌊the header's minimum⌋).
    pub origin: [f64; 3],
}

/// The header of `input`, a LAS, LAZ or COPC file ([`HeaderExtent`]).
pub fn header_extent(input: &crate::io::Input) -> Result<HeaderExtent> {
    let header = input.bytes_at(0, 375)?;
    let layout = RecordLayout::of_header(&header, input.len() as usize)?;
    let bounds = layout.bounds();
    Ok(HeaderExtent {
        points: layout.count,
        min: bounds.map(|b| b[0]),
        max: bounds.map(|b| b[1]),
        origin: layout.origin,
    })
}

/// A parsed LAS or LAZ file: its cloud and every byte it held.
#[derive(Debug, Clone, PartialEq)]
pub struct LasFile {
    /// Everything but the point records.
    frame: Frame,
    /// The point records, uncompressed.
    points: Vec<u8>,
    /// How the file's RGB values hold levels, decided from all of them.
    wide: WideLevels,
    cloud: PointCloud,
    origin: [f64; 3],
}

/// Where RGB sits in a record of each point format that has it.
impl LasFile {
    /// True when `bytes` start with LAS's `LASF` signature.
    pub fn sniff(bytes: &[u8]) -> bool {
        bytes.starts_with(b"LASF")
    }

    /// The point count the header declares (LAS 1.4's 64-bit count when the
    /// legacy one is zero), read from the header alone.
    pub fn declared_points(bytes: &[u8]) -> Result<u64> {
        declared_points(bytes)
    }

    /// Parses a whole LAS or LAZ file held in memory.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let layout = RecordLayout::of_header(bytes, bytes.len())?;
        let data_start = layout.data_start;
        let frame = Frame::read(
            &bytes[..data_start],
            layout,
            bytes.len() as u64,
            &mut Cursor::new(bytes),
            true,
        )?;
        // Held whole: the records must fit this build's address space.
        let (points_len, count) = usize::try_from(layout.points_len())
            .ok()
            .zip(usize::try_from(layout.count).ok())
            .ok_or_else(|| {
                layout::bad(format!(
                    "{} points of {} bytes are more than this build can hold (read it within a memory budget)",
                    layout.count, layout.record_length
                ))
            })?;
        let points = match &frame.vlr {
            Some(vlr) => {
                let mut points = Vec::new();
                crate::io::bytes::reserve(&mut points, points_len)?;
                points.resize(points_len, 0);
                stream::Records::open(Some(vlr), &layout, frame.parallel, Cursor::new(bytes))?
                    .read(&mut points)?;
                points
            }
            None => bytes[data_start..data_start + points_len].to_vec(),
        };
        let mut wide = WideLevelsScan::default();
        for record in points.chunks_exact(layout.record_length) {
            wide.add(layout.rgb(record));
        }
        let (origin, wide) = (layout.origin, wide.decide());
        let mut positions = Vec::new();
        let mut colors = Vec::new();
        crate::io::bytes::reserve(&mut positions, count)?;
        crate::io::bytes::reserve(&mut colors, count)?;
        for record in points.chunks_exact(layout.record_length) {
            positions.push(layout.position(record, origin));
            colors.push(layout.rgb(record).map(|v| wide.level(v)));
        }
        Ok(LasFile {
            frame,
            points,
            wide,
            cloud: PointCloud::new(positions, colors)?,
            origin,
        })
    }

    /// The cloud: positions relative to [`origin`](Self::origin), 8-bit colors.
    pub fn cloud(&self) -> &PointCloud {
        &self.cloud
    }

    /// ⌊minimum⌋ of each scaled coordinate, subtracted before narrowing (SPEC §9).
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// True for LAZ.
    pub fn is_compressed(&self) -> bool {
        self.frame.layout.compressed
    }

    /// The LAS version, e.g. (1, 4).
    pub fn version(&self) -> (u8, u8) {
        (self.frame.head[24], self.frame.head[25])
    }

    /// The point records, uncompressed, in file order.
    pub fn records(&self) -> &[u8] {
        &self.points
    }

    /// Bytes per point record (extra bytes included).
    pub fn record_length(&self) -> usize {
        self.frame.layout.record_length
    }

    /// The point data format (2, 3, 5, 7, 8 or 10).
    pub fn point_format(&self) -> u8 {
        self.frame.head[104] & 0x3f
    }

    /// How the file's RGB values hold levels (SPEC §9): 8-bit as they are,
    /// or levels scaled by 256 or 257.
    pub fn color_levels(&self) -> WideLevels {
        self.wide
    }

    /// Sets the colors of the points where `rewrite` is true, each band in
    /// the file's own convention ([`color_levels`](Self::color_levels)); a
    /// band whose level did not change, and every other byte, stays.
    pub fn set_colors(&mut self, colors: &[[u8; 3]], rewrite: &[bool]) -> Result<()> {
        crate::io::bytes::check_color_update(self.cloud.len(), colors, rewrite)?;
        for (i, c) in colors.iter().enumerate().filter(|(i, _)| rewrite[*i]) {
            let record = &mut self.points
                [i * self.frame.layout.record_length..(i + 1) * self.frame.layout.record_length];
            self.frame.layout.set_rgb(record, *c, self.wide);
            self.cloud.colors[i] = *c;
        }
        Ok(())
    }

    /// True for a COPC file (its hierarchy is rewritten with its chunks).
    pub fn is_copc(&self) -> bool {
        self.frame.copc.is_some()
    }

    /// The file: LAS as read with its colors patched, LAZ compressed again
    /// in the same chunks (a COPC's hierarchy and info VLR updated for them).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let mut out = Cursor::new(Vec::new());
        let mut records = self.points.as_slice();
        self.frame
            .write(&mut out, self.frame.batch_records(), &mut |batch| {
                let (now, rest) = records.split_at(batch.len());
                batch.copy_from_slice(now);
                records = rest;
                Ok(())
            })?;
        Ok(out.into_inner())
    }
}
