//! A COPC written from any cloud colorsmooth reads (LAS, LAZ, COPC, PLY,
//! PCD): the file users make to stream a scan, and the large test files of
//! the reads by nodes.
//!
//! The octree is built as PDAL's `writers.copc` builds it: a node with more
//! than [`LEAF_POINTS`] points keeps one point per cell of a 128³ grid over
//! its cube (the first in file order) and passes the rest to its eight
//! children, so every depth is a uniform sample and a leaf holds at most
//! about 100,000 points. Each node is one LAZ chunk (point formats 7 or 8,
//! variable-size chunks), listed in one hierarchy page; the hierarchy is
//! patched for the chunks' offsets and sizes as a smoothed COPC's is
//! (`copc.rs`, `Frame::write`).
//!
//! A LAS input keeps every dimension: formats 7 and 8 as they are, 2 and 3
//! converted field by field to 7 (the scan angle in 0.006° steps), extra
//! bytes after; every VLR and EVLR but the laszip and COPC ones. A PLY or
//! PCD input gets coordinates quantized at a power of ten that keeps their
//! f32 precision and colors as L·257. The points are held in memory (their
//! records and a u32 index each).

use laz::laszip::LazVlrBuilder;

use super::copc::{Hierarchy, info_vlr};
use super::frame::Frame;
use super::layout::{
    EVLR_HEADER, RecordLayout, bad, evlr_spans, le_u16, le_u32, le_u64, minimum_record, vlr_spans,
};
use super::stream::LasStream;
use crate::color_space::WideLevels;
use crate::error::Result;
use crate::io::Container;
use crate::io::source::{Input, Sink};
use crate::io::stream::{Decoding, PointStream};

/// A node holding more points than this passes some to its children.
pub const LEAF_POINTS: usize = 100_000;
/// Cells per axis of a node's sampling grid.
const SPAN: usize = 128;
/// No deeper: points that share a cell that far down stay together.
const MOST_DEPTH: i32 = 24;
/// The COPC info VLR's payload and an EVLR's header.
const INFO_LENGTH: usize = 160;
const HIERARCHY_ENTRY: usize = 32;

/// What a COPC build made.
#[derive(Debug, Clone, PartialEq)]
pub struct CopcBuilt {
    /// Points written (every point once).
    pub points: u64,
    /// Nodes that hold points.
    pub nodes: usize,
    /// The deepest node's depth.
    pub depth: i32,
    /// The most points one node holds.
    pub largest_node: u64,
    /// The output's point format (7 or 8).
    pub point_format: u8,
    /// A PLY's or PCD's points left out for a position that is not finite
    /// (a LAS point always has one).
    pub left_out: u64,
}

/// The points to write: records of the output's format, and the header
/// fields they are read with.
struct Points {
    records: Vec<u8>,
    length: usize,
    format: u8,
    /// Points left out (no finite position).
    left_out: u64,
    scale: [f64; 3],
    offset: [f64; 3],
    /// A LAS input's header (its identifiers, global encoding), VLRs to
    /// keep and EVLRs to keep.
    header: Option<Vec<u8>>,
    vlrs: Vec<u8>,
    vlr_count: u32,
    evlrs: Vec<u8>,
    evlr_count: u32,
}

impl Points {
    fn count(&self) -> usize {
        self.records.len() / self.length
    }

    fn record(&self, i: usize) -> &[u8] {
        &self.records[i * self.length..(i + 1) * self.length]
    }

    fn coordinates(&self, i: usize) -> [f64; 3] {
        let r = self.record(i);
        [0, 1, 2].map(|k| {
            f64::from(i32::from_le_bytes(crate::io::bytes::array(&r[4 * k..]))) * self.scale[k]
                + self.offset[k]
        })
    }
}

/// Writes `input` as a COPC to `out`; `progress(done, total)` is told the
/// points read, then the points written.
pub fn write_copc(
    input: Input,
    mut out: &mut dyn Sink,
    progress: &dyn Fn(&str, u64, u64),
) -> Result<CopcBuilt> {
    let points = match Container::sniff(&input.bytes_at(0, 16)?)? {
        Container::Las => las_points(input, progress)?,
        Container::Ply | Container::Pcd => other_points(input, progress)?,
    };
    let count = points.count();
    if count == 0 {
        return Err(bad("a COPC needs at least one point; the input has none"));
    }
    if u32::try_from(count).is_err() {
        return Err(bad(format!(
            "{count} points: a COPC is built in memory, up to 2³² points"
        )));
    }
    let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for i in 0..count {
        let c = points.coordinates(i);
        for k in 0..3 {
            (min[k], max[k]) = (min[k].min(c[k]), max[k].max(c[k]));
        }
    }
    let center: [f64; 3] = std::array::from_fn(|k| (min[k] + max[k]) / 2.0);
    let extent = (0..3).map(|k| max[k] - min[k]).fold(0.0, f64::max);
    let halfsize = (extent / 2.0).max(points.scale.iter().fold(0.0, |a: f64, s| a.max(s.abs())));
    let nodes = octree(&points, center, halfsize);
    let order: Vec<u32> = nodes
        .iter()
        .flat_map(|n| n.points.iter().copied())
        .collect();
    let counts: Vec<u64> = nodes.iter().map(|n| n.points.len() as u64).collect();
    let built = CopcBuilt {
        points: count as u64,
        nodes: nodes.len(),
        depth: nodes.iter().map(|n| n.key[0]).max().unwrap_or(0),
        largest_node: counts.iter().copied().max().unwrap_or(0),
        point_format: points.format,
        left_out: points.left_out,
    };
    let frame = copc_frame(&points, &nodes, &counts, (min, max), (center, halfsize))?;
    let mut done = 0usize;
    let per_batch = frame.batch_records();
    frame.write(&mut out, per_batch, &mut |batch| {
        for record in batch.chunks_exact_mut(points.length) {
            record.copy_from_slice(points.record(order[done] as usize));
            done += 1;
        }
        progress("writing", done as u64, count as u64);
        Ok(())
    })?;
    Ok(built)
}

/// A node of the octree being built.
struct Node {
    key: [i32; 4],
    points: Vec<u32>,
}

/// The nodes that hold points, breadth first, each node's points in file
/// order.
fn octree(points: &Points, center: [f64; 3], halfsize: f64) -> Vec<Node> {
    let mut done = Vec::new();
    let mut queue = std::collections::VecDeque::from([Node {
        key: [0; 4],
        points: (0..points.count() as u32).collect(),
    }]);
    let mut taken = vec![0u64; (SPAN * SPAN * SPAN).div_ceil(64)];
    while let Some(node) = queue.pop_front() {
        let [d, x, y, z] = node.key;
        if node.points.len() <= LEAF_POINTS || d >= MOST_DEPTH {
            done.push(node);
            continue;
        }
        let side = 2.0 * halfsize / f64::powi(2.0, d);
        let low = [x, y, z].map(f64::from);
        let low: [f64; 3] = std::array::from_fn(|k| center[k] - halfsize + low[k] * side);
        taken.fill(0);
        let mut kept = Vec::new();
        let mut children: [Vec<u32>; 8] = Default::default();
        for &i in &node.points {
            let c = points.coordinates(i as usize);
            let cell = |k: usize, parts: usize| {
                (((c[k] - low[k]) / side * parts as f64).floor().max(0.0) as usize).min(parts - 1)
            };
            let voxel = (cell(2, SPAN) * SPAN + cell(1, SPAN)) * SPAN + cell(0, SPAN);
            let (word, bit) = (voxel / 64, 1u64 << (voxel % 64));
            if taken[word] & bit == 0 {
                taken[word] |= bit;
                kept.push(i);
            } else {
                children[cell(0, 2) + 2 * cell(1, 2) + 4 * cell(2, 2)].push(i);
            }
        }
        done.push(Node {
            key: node.key,
            points: kept,
        });
        for (octant, child) in children.into_iter().enumerate() {
            if !child.is_empty() {
                let o = octant as i32;
                queue.push_back(Node {
                    key: [
                        d + 1,
                        2 * x + (o & 1),
                        2 * y + ((o >> 1) & 1),
                        2 * z + ((o >> 2) & 1),
                    ],
                    points: child,
                });
            }
        }
    }
    done
}

/// A VLR (54-byte header) or, with `extended`, an EVLR (60).
fn record(user: &[u8], id: u16, description: &str, payload: &[u8], extended: bool) -> Vec<u8> {
    let mut out = vec![0u8; 2];
    let mut name = [0u8; 16];
    name[..user.len()].copy_from_slice(user);
    out.extend_from_slice(&name);
    out.extend_from_slice(&id.to_le_bytes());
    match extended {
        true => out.extend_from_slice(&(payload.len() as u64).to_le_bytes()),
        false => out.extend_from_slice(&(payload.len() as u16).to_le_bytes()),
    }
    let mut text = [0u8; 32];
    let d = description.as_bytes();
    text[..d.len().min(32)].copy_from_slice(&d[..d.len().min(32)]);
    out.extend_from_slice(&text);
    out.extend_from_slice(payload);
    out
}

/// The COPC's frame: its header, info and laszip VLRs and the input's,
/// the hierarchy EVLR (its offsets patched when the chunks are written).
fn copc_frame(
    points: &Points,
    nodes: &[Node],
    counts: &[u64],
    (min, max): ([f64; 3], [f64; 3]),
    (center, halfsize): ([f64; 3], f64),
) -> Result<Frame> {
    let extra = points.length - minimum_record(points.format);
    let vlr = LazVlrBuilder::default()
        .with_point_format(points.format, extra as u16)
        .map_err(|e| bad(format!("the laszip VLR: {e}")))?
        .with_variable_chunk_size()
        .build();
    let mut laszip = Vec::new();
    (vlr.write_to(&mut laszip)).map_err(|e| bad(format!("the laszip VLR: {e}")))?;
    let mut head = vec![0u8; 375];
    head[0..4].copy_from_slice(b"LASF");
    if let Some(h) = &points.header {
        head[4..58].copy_from_slice(&h[4..58]); // source id, encoding, GUID, system
        head[90..94].copy_from_slice(&h[90..94]); // creation day and year
    } else {
        head[26..37].copy_from_slice(b"colorsmooth");
    }
    head[6] |= 0x10; // the CRS, if any, is WKT (point formats 6 and up)
    head[58..69].copy_from_slice(b"colorsmooth");
    head[69..90].fill(0);
    (head[24], head[25]) = (1, 4);
    head[94..96].copy_from_slice(&375u16.to_le_bytes());
    head[104] = points.format | 0x80;
    head[105..107].copy_from_slice(&(points.length as u16).to_le_bytes());
    for k in 0..3 {
        head[131 + 8 * k..139 + 8 * k].copy_from_slice(&points.scale[k].to_le_bytes());
        head[155 + 8 * k..163 + 8 * k].copy_from_slice(&points.offset[k].to_le_bytes());
        head[179 + 16 * k..187 + 16 * k].copy_from_slice(&max[k].to_le_bytes());
        head[187 + 16 * k..195 + 16 * k].copy_from_slice(&min[k].to_le_bytes());
    }
    let mut by_return = [0u64; 15];
    let (mut gps_min, mut gps_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..points.count() {
        let r = points.record(i);
        let number = (r[14] & 0x0f) as usize;
        if (1..=15).contains(&number) {
            by_return[number - 1] += 1;
        }
        let gps = f64::from_le_bytes(crate::io::bytes::array(&r[22..]));
        (gps_min, gps_max) = (gps_min.min(gps), gps_max.max(gps));
    }
    head[247..255].copy_from_slice(&(points.count() as u64).to_le_bytes());
    for (r, n) in by_return.iter().enumerate() {
        head[255 + 8 * r..263 + 8 * r].copy_from_slice(&n.to_le_bytes());
    }
    head[243..247].copy_from_slice(&(1 + points.evlr_count).to_le_bytes());
    // The hierarchy: one page, its entries pointing at placeholder chunks
    // (chunk k at offset k + 1) until the written chunks are known.
    let mut page = Vec::with_capacity(nodes.len() * HIERARCHY_ENTRY);
    for (k, node) in nodes.iter().enumerate() {
        for v in node.key {
            page.extend_from_slice(&v.to_le_bytes());
        }
        page.extend_from_slice(&(k as u64 + 1).to_le_bytes());
        page.extend_from_slice(&0i32.to_le_bytes());
        page.extend_from_slice(&(node.points.len() as i32).to_le_bytes());
    }
    let mut info = vec![0u8; INFO_LENGTH];
    for (k, v) in [
        center[0],
        center[1],
        center[2],
        halfsize,
        2.0 * halfsize / SPAN as f64,
    ]
    .into_iter()
    .enumerate()
    {
        info[8 * k..8 * k + 8].copy_from_slice(&v.to_le_bytes());
    }
    let tail_start = 1u64 << 40; // a placeholder: moved to the real end
    info[40..48].copy_from_slice(&(tail_start + EVLR_HEADER as u64).to_le_bytes());
    info[48..56].copy_from_slice(&(page.len() as u64).to_le_bytes());
    let gps = if gps_min <= gps_max {
        [gps_min, gps_max]
    } else {
        [0.0; 2]
    };
    info[56..64].copy_from_slice(&gps[0].to_le_bytes());
    info[64..72].copy_from_slice(&gps[1].to_le_bytes());
    head.extend(record(b"copc", 1, "COPC info VLR", &info, false));
    head.extend(record(
        b"laszip encoded",
        22204,
        "by laz-rs",
        &laszip,
        false,
    ));
    head.extend_from_slice(&points.vlrs);
    let data_start = u32::try_from(head.len()).map_err(|_| bad("VLRs past 4 GiB"))?;
    head[96..100].copy_from_slice(&data_start.to_le_bytes());
    head[100..104].copy_from_slice(&(2 + points.vlr_count).to_le_bytes());
    let mut tail = record(b"copc", 1000, "EPT hierarchy", &page, true);
    tail.extend_from_slice(&points.evlrs);
    let placeholders: Vec<(u64, u64, u64)> = (counts.iter().enumerate())
        .map(|(k, &n)| (k as u64 + 1, 0, n))
        .collect();
    let info_at = info_vlr(&head, 375).ok_or_else(|| bad("the COPC info VLR"))?;
    let copc = Hierarchy::read(&head, info_at, &tail, tail_start, &placeholders)?;
    let layout = RecordLayout::of_header(&head, head.len())?;
    Ok(Frame {
        head,
        tail,
        layout,
        vlr: Some(vlr),
        chunk_points: Some(counts.to_vec()),
        copc: Some(copc),
        parallel: false,
    })
}

/// A LAS-family input's points in a COPC's point format.
fn las_points(input: Input, progress: &dyn Fn(&str, u64, u64)) -> Result<Points> {
    let stream = LasStream::framed(input)?;
    let layout = *stream.layout();
    let frame = stream.frame();
    let head = &frame.head;
    let format = head[104] & 0x3f;
    let extra = layout.record_length - minimum_record(format);
    let (out_format, out_length) = match format {
        2 | 3 => (7, 36 + extra),
        7 | 8 => (format, layout.record_length),
        _ => {
            return Err(bad(format!(
                "point format {format} holds waveform packets, which a COPC cannot keep"
            )));
        }
    };
    let count = stream.points();
    let mut records = Vec::new();
    crate::io::reserve(&mut records, count as usize * out_length)?;
    stream.for_each_batch(&mut |first, batch| {
        for record in batch.chunks_exact(layout.record_length) {
            match format {
                7 | 8 => records.extend_from_slice(record),
                _ => records.extend(legacy_as_format_7(record, format, extra)),
            }
        }
        progress(
            "reading",
            first + (batch.len() / layout.record_length) as u64,
            count,
        );
        Ok(())
    })?;
    let (vlrs, vlr_count) = kept_vlrs(head, layout.header_size)?;
    let (evlrs, evlr_count) = kept_evlrs(head, &frame.tail, frame.vlr.is_some())?;
    Ok(Points {
        records,
        length: out_length,
        format: out_format,
        left_out: 0,
        scale: layout.scale,
        offset: [155, 163, 171].map(|at| f64::from_le_bytes(crate::io::bytes::array(&head[at..]))),
        header: Some(head[..layout.header_size.min(375)].to_vec()),
        vlrs,
        vlr_count,
        evlrs,
        evlr_count,
    })
}

/// A record of point format 2 or 3 as format 7, field by field; extra
/// bytes after.
fn legacy_as_format_7(record: &[u8], format: u8, extra: usize) -> Vec<u8> {
    let mut out = vec![0u8; 36 + extra];
    out[..14].copy_from_slice(&record[..14]); // x, y, z, intensity
    let (flags, class) = (record[14], record[15]);
    out[14] = (flags & 0x07) | (((flags >> 3) & 0x07) << 4); // return, of returns
    out[15] = ((class >> 5) & 0x07) | (flags & 0xc0); // synthetic, key point, withheld; scan direction, edge
    out[16] = class & 0x1f;
    out[17] = record[17]; // user data
    let angle = f64::from(record[16] as i8) / 0.006;
    out[18..20].copy_from_slice(&(angle.round() as i16).to_le_bytes());
    out[20..22].copy_from_slice(&record[18..20]); // point source
    let rgb = match format {
        2 => 20,
        _ => {
            out[22..30].copy_from_slice(&record[20..28]); // GPS time
            28
        }
    };
    out[30..36].copy_from_slice(&record[rgb..rgb + 6]);
    let base = minimum_record(format);
    out[36..].copy_from_slice(&record[base..base + extra]);
    out
}

/// The head's VLRs but laszip's and COPC's, and how many they are.
fn kept_vlrs(head: &[u8], header_size: usize) -> Result<(Vec<u8>, u32)> {
    let (mut out, mut kept) = (Vec::new(), 0);
    let data_start = le_u32(head, 96) as usize;
    for span in vlr_spans(head, header_size, data_start)?
        .into_iter()
        .filter(|v| !v.laszip && !v.copc)
    {
        out.extend_from_slice(&head[span.start..span.end]);
        kept += 1;
    }
    Ok((out, kept))
}

/// A LAS 1.4 file's EVLRs but COPC's, and how many they are (a LAS
/// file's tail may hold waveform data first: only the EVLRs are kept).
fn kept_evlrs(head: &[u8], tail: &[u8], compressed: bool) -> Result<(Vec<u8>, u32)> {
    if head[25] < 4 || le_u16(head, 94) < 375 || le_u32(head, 243) == 0 {
        return Ok((Vec::new(), 0));
    }
    // A LAZ's tail starts at the first EVLR; a LAS file's after the points.
    let skip = match compressed {
        true => 0,
        false => {
            let start = le_u64(head, 235);
            let after_points = le_u32(head, 96) as u64
                + super::layout::declared_points(head)? * le_u16(head, 105) as u64;
            (start.saturating_sub(after_points) as usize).min(tail.len())
        }
    };
    let evlrs = &tail[skip..];
    let (mut out, mut kept) = (Vec::new(), 0);
    for span in evlr_spans(evlrs)?.into_iter().filter(|e| !e.copc) {
        out.extend_from_slice(&evlrs[span.start..span.end]);
        kept += 1;
    }
    Ok((out, kept))
}

/// A PLY's or PCD's points as format 7: coordinates quantized at a power
/// of ten that keeps their f32 precision (from ⌊the minimum⌋), colors as
/// L·257; points without a finite position are left out. A binary body is
/// streamed with its coordinates as stored; an ascii one (or PCD's
/// `binary_compressed`) is read whole, its coordinates as that reader
/// narrows them.
fn other_points(input: Input, progress: &dyn Fn(&str, u64, u64)) -> Result<Points> {
    let streamable = match Container::sniff(&input.bytes_at(0, 16)?)? {
        Container::Pcd => crate::io::pcd::PcdFile::open_records(&input).map(|_| ()),
        _ => crate::io::ply::PlyFile::open_records(&input).map(|_| ()),
    };
    let (coordinates, colors) = match streamable {
        Ok(()) => streamed_points(input, progress)?,
        Err(crate::Error::NotStreamable { .. }) => {
            let file = crate::io::CloudFile::parse_owned(input.bytes_at(0, input.len())?)?;
            let (cloud, origin) = (file.cloud(), file.origin());
            let coordinates = (cloud.positions.iter())
                .map(|p| [0, 1, 2].map(|k| origin[k] + f64::from(p[k])))
                .collect();
            (coordinates, cloud.colors.clone())
        }
        Err(e) => return Err(e),
    };
    let finite = |c: &[f64; 3]| c.iter().all(|v| v.is_finite());
    let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for c in coordinates.iter().filter(|c| finite(c)) {
        for k in 0..3 {
            (min[k], max[k]) = (min[k].min(c[k]), max[k].max(c[k]));
        }
    }
    let offset = min.map(|v| if v.is_finite() { v.floor() } else { 0.0 });
    let reach = (0..3)
        .map(|k| (max[k] - offset[k]).abs())
        .fold(0.0, f64::max)
        .max(1e-9);
    // The finest power of ten at which the reach fits in 2³¹ steps, and
    // none finer than f32 keeps at that reach.
    let scale = 10f64
        .powf((reach / 2e9).log10().ceil())
        .max(10f64.powf((reach * 1e-8).log10().floor()));
    let mut records = Vec::new();
    crate::io::reserve(&mut records, coordinates.len() * 36)?;
    let mut left_out = 0;
    for (c, color) in coordinates.iter().zip(&colors) {
        if !finite(c) {
            left_out += 1;
            continue;
        }
        let mut out = [0u8; 36];
        for a in 0..3 {
            let q = ((c[a] - offset[a]) / scale).round() as i32;
            out[4 * a..4 * a + 4].copy_from_slice(&q.to_le_bytes());
        }
        out[14] = 0x11; // return 1 of 1
        for b in 0..3 {
            let v = WideLevels::Times257.rewrite(0, color[b]);
            out[30 + 2 * b..32 + 2 * b].copy_from_slice(&v.to_le_bytes());
        }
        records.extend_from_slice(&out);
    }
    Ok(Points {
        records,
        length: 36,
        format: 7,
        left_out,
        scale: [scale; 3],
        offset,
        header: None,
        vlrs: Vec::new(),
        vlr_count: 0,
        evlrs: Vec::new(),
        evlr_count: 0,
    })
}

/// Points as f64 coordinates and levels.
type Colored = (Vec<[f64; 3]>, Vec<[u8; 3]>);

/// A binary PLY's or PCD's coordinates as stored and colors as levels.
fn streamed_points(input: Input, progress: &dyn Fn(&str, u64, u64)) -> Result<Colored> {
    let mut coordinates: Vec<[f64; 3]> = Vec::new();
    let stream = PointStream::open(input, &mut |c, _| coordinates.push(c), Decoding::EachPass)?;
    let (count, length) = (stream.points(), stream.record_length());
    let mut colors = Vec::new();
    crate::io::reserve(&mut colors, coordinates.len())?;
    stream.for_each_batch(&mut |first, batch| {
        for (k, record) in batch.chunks_exact(length).enumerate() {
            colors.push(stream.color(record, first + k as u64)?);
        }
        progress("reading", first + (batch.len() / length) as u64, count);
        Ok(())
    })?;
    Ok((coordinates, colors))
}
