//! A region of a file (SPEC §11): the points inside a closed box, each
//! with the whole run's result, computed over the box grown by the halo —
//! one tile whose square is the box. A COPC is read by its nodes, so a
//! viewer's region costs the bytes of the nodes near it; any other LAS or
//! LAZ is read through once.
//!
//! The halo is taken in the run's own frame, as the tiles take theirs: a
//! point joins when its f32 position (relative to the header's origin) is
//! within the grown halo of the box's f32 image on each axis, so the region
//! and the whole run see the same neighbours whatever the roundings.

use crate::color_space::{WideLevels, WideLevelsScan};
use crate::error::{Error, Result};
use crate::halo::halo_along;
use crate::io::Input;
use crate::io::las::{LasStream, NearRead};
use crate::method::SmoothOutput;
use crate::options::{Method, SmoothOptions};

use super::in_memory::smooth_members;

/// A closed box, `min ≤ c ≤ max` on each axis, in a file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Region {
    /// The lower corner.
    pub min: [f64; 3],
    /// The upper corner.
    pub max: [f64; 3],
}

impl Region {
    /// The box from `min` to `max`: finite corners, `min ≤ max` on each axis.
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Result<Self> {
        for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
            if !(min[k].is_finite() && max[k].is_finite()) {
                return Err(Error::invalid(
                    "region",
                    format!("{axis} from {} to {}", min[k], max[k]),
                    "needs finite corners",
                ));
            }
            if min[k] > max[k] {
                return Err(Error::invalid(
                    "region",
                    format!("{axis} from {} to {}", min[k], max[k]),
                    "needs each minimum at most its maximum",
                ));
            }
        }
        Ok(Region { min, max })
    }

    /// The box written `minx,miny,minz,maxx,maxy,maxz`.
    pub fn parse(text: &str) -> Result<Self> {
        let values: Vec<f64> = (text.split(','))
            .map(|v| v.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .ok()
            .filter(|v: &Vec<f64>| v.len() == 6)
            .ok_or_else(|| {
                Error::invalid(
                    "region",
                    text,
                    "must be six numbers minx,miny,minz,maxx,maxy,maxz",
                )
            })?;
        Region::new(
            [values[0], values[1], values[2]],
            [values[3], values[4], values[5]],
        )
    }

    /// True when `c` lies in the box (its faces included).
    pub fn holds(&self, c: [f64; 3]) -> bool {
        (0..3).all(|k| self.min[k] <= c[k] && c[k] <= self.max[k])
    }
}

/// SPEC §11 refuses `batch` for a region and for given points: its
/// patches chain across the whole cloud.
fn refuse_batch(options: &SmoothOptions) -> Result<()> {
    match options.method {
        Method::Batch => Err(Error::invalid(
            "method",
            "batch",
            "is refused for a region or given points (SPEC §11): its patches chain across the whole cloud; smooth the whole file",
        )),
        _ => Ok(()),
    }
}

/// SPEC §11's given points: the first `own` of `positions` and `colors`
/// (levels) are the caller's own points, the rest their halo; each own
/// point gets the result of the whole run over all of them, in the order
/// given. That is the whole cloud's result when the positions are the
/// whole run's (f32 of x − o, [`local_positions`]) and the halo holds every
/// valid point within [`halo_along`] of the own points' box. The output
/// holds the own points only.
pub fn smooth_own(
    positions: Vec<[f32; 3]>,
    colors: Vec<[u8; 3]>,
    own: usize,
    options: &SmoothOptions,
) -> Result<SmoothOutput> {
    refuse_batch(options)?;
    crate::cloud::check_same_length(positions.len(), colors.len())?;
    if own > positions.len() {
        return Err(Error::LengthMismatch {
            what: format!("{own} own points of {} given", positions.len()),
        });
    }
    let marks: Vec<bool> = (0..positions.len()).map(|k| k < own).collect();
    let mut out = smooth_members(positions, colors, &marks, None, options)?;
    out.colors.truncate(own);
    out.smoothed.truncate(own);
    out.radius.truncate(own);
    out.entropy.truncate(own);
    Ok(out)
}

/// Positions in a run's frame: each coordinate less `origin`, narrowed to
/// f32 as the readers narrow it (the given points' positions, SPEC §11).
pub fn local_positions(coordinates: &[[f64; 3]], origin: [f64; 3]) -> Vec<[f32; 3]> {
    (coordinates.iter())
        .map(|c| [0, 1, 2].map(|k| (c[k] - origin[k]) as f32))
        .collect()
}

/// A COPC node's points for a view ([`RegionFile::node_points`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NodePoints {
    /// Positions in the run's frame (relative to the header's origin).
    pub positions: Vec<[f32; 3]>,
    /// Levels in `convention`.
    pub levels: Vec<[u8; 3]>,
    /// The color convention used.
    pub convention: WideLevels,
}

/// How far a region's reads reach: the box's image in the run's f32
/// frame, grown by the halo as the tile grid grows it.
struct Reach {
    low: [f64; 3],
    high: [f64; 3],
}

impl Reach {
    fn of(region: &Region, options: &SmoothOptions, origin: [f64; 3]) -> Self {
        let halo = halo_along(options).map(|h| h * (1.0 + 1e-6) + 1e-6);
        let image = |v: f64, o: f64| f64::from((v - o) as f32);
        Reach {
            low: std::array::from_fn(|k| image(region.min[k], origin[k]) - halo[k]),
            high: std::array::from_fn(|k| image(region.max[k], origin[k]) + halo[k]),
        }
    }

    /// The box of the file's coordinates to read: the reach, with a margin
    /// for the f32 roundings.
    fn read_box(&self, origin: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let margin = |v: f64| (v.abs() + 1.0) * 1e-6;
        (
            std::array::from_fn(|k| origin[k] + self.low[k] - margin(self.low[k])),
            std::array::from_fn(|k| origin[k] + self.high[k] + margin(self.high[k])),
        )
    }
}

/// A LAS, LAZ or COPC file opened for regions: its frame (and a COPC's
/// hierarchy) read, no point yet.
#[derive(Debug)]
pub struct RegionFile {
    stream: LasStream,
}

/// A region's points, smoothed: in hierarchy order for a COPC (nodes as
/// the hierarchy lists them, points in node order), else in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionPoints {
    /// Each point's index in the file.
    pub indices: Vec<u64>,
    /// Each point's record as the file holds it, its new color written in
    /// (as the whole run writes it), one after the other.
    pub records: Vec<u8>,
    /// Each point's coordinates as the file stores them (scaled).
    pub coordinates: Vec<[f64; 3]>,
    /// Each point's new R, G, B values as the file stores them.
    pub values: Vec<[u16; 3]>,
    /// Each point's new levels.
    pub levels: Vec<[u8; 3]>,
    /// Each point's levels before (the input's, in `convention`).
    pub before: Vec<[u8; 3]>,
    /// Whether each point was smoothed.
    pub smoothed: Vec<bool>,
    /// The color convention the levels were read and written in.
    pub convention: WideLevels,
    /// The halo's points: those near the region, outside it.
    pub halo_points: usize,
    /// What was read for it.
    pub read: NearRead,
}

impl RegionFile {
    /// Opens `input`, which must be a LAS, LAZ or COPC file.
    pub fn open(input: Input) -> Result<Self> {
        let head = input.bytes_at(0, 4)?;
        if !crate::io::las::LasFile::sniff(&head) {
            return Err(Error::invalid(
                "region",
                input.name(),
                "is read from a LAS, LAZ or COPC file (SPEC §11); this file is not one",
            ));
        }
        Ok(RegionFile {
            stream: LasStream::framed(input)?,
        })
    }

    /// Opens a COPC fetched in pieces ([`Pieces`](crate::io::Pieces)):
    /// framed from [`RegionFile::frame_pieces`] alone; a region then reads
    /// the pieces of [`RegionFile::pieces_for`].
    pub fn open_by_nodes(input: Input) -> Result<Self> {
        Ok(RegionFile {
            stream: LasStream::framed_by_nodes(input)?,
        })
    }

    /// The byte ranges `(offset, length)` a COPC read by its nodes is
    /// framed from, given its first bytes `first` of a file of `len`
    /// bytes: the head and the chunk table's offset, and once `first` holds
    /// those, the chunk table and everything after it (the EVLRs, the
    /// hierarchy). A range `first` does not hold is to be fetched, then
    /// asked again.
    pub fn frame_pieces(first: &[u8], len: u64) -> Result<Vec<(u64, u64)>> {
        let bad = |message: String| Error::BadLas { message };
        if first.len() < 100 || !crate::io::las::LasFile::sniff(first) {
            return Err(bad(format!(
                "its first {} bytes are not a LAS header",
                first.len()
            )));
        }
        let data_start = u64::from(u32::from_le_bytes(crate::io::bytes::array(&first[96..])));
        let head = (0, data_start + 8);
        if (first.len() as u64) < data_start + 8 {
            return Ok(vec![head]);
        }
        let at = data_start as usize;
        let table = i64::from_le_bytes(crate::io::bytes::array(&first[at..]));
        match u64::try_from(table) {
            Ok(table) if table > data_start && table < len => Ok(vec![head, (table, len - table)]),
            _ => Err(bad(format!(
                "the chunk table's offset {table} (at byte {data_start}) is not within the file of {len} bytes"
            ))),
        }
    }

    /// The stream read (its nodes, its points).
    pub fn stream(&self) -> &LasStream {
        &self.stream
    }

    /// The local origin every run of the file takes: ⌊the header's minimum⌋.
    pub fn origin(&self) -> [f64; 3] {
        self.stream.layout().origin
    }

    /// The header's bounds, as a box (they may be looser than the points,
    /// or tighter: a point outside them is still read).
    pub fn bounds(&self) -> Region {
        let b = self.stream.layout().bounds();
        Region {
            min: b.map(|[low, _]| low),
            max: b.map(|[_, high]| high),
        }
    }

    /// True for a COPC: a region reads only the nodes near it.
    pub fn is_copc(&self) -> bool {
        self.stream.copc_nodes().is_some()
    }

    /// Smooths `region` with `options`: each of its points gets the whole
    /// run's result when `convention` is the whole file's (a COPC's region
    /// otherwise decides it from the points it reads, region and halo;
    /// any other file from all of its points, as the whole run does).
    /// `batch` is refused: its patches chain across the whole cloud.
    pub fn smooth(
        &self,
        region: &Region,
        options: &SmoothOptions,
        convention: Option<WideLevels>,
    ) -> Result<RegionPoints> {
        refuse_batch(options)?;
        let layout = *self.stream.layout();
        let origin = layout.origin;
        let reach = Reach::of(region, options, origin);
        let near = |p: [f32; 3]| {
            (0..3).all(|k| reach.low[k] <= f64::from(p[k]) && f64::from(p[k]) <= reach.high[k])
        };
        let length = layout.record_length;
        let (mut indices, mut records) = (Vec::new(), Vec::new());
        let mut whole_file = WideLevelsScan::default();
        let (read_min, read_max) = reach.read_box(origin);
        let read = self
            .stream
            .for_each_record_near(read_min, read_max, &mut |index, record| {
                whole_file.add(layout.rgb(record));
                if near(layout.position(record, origin)) {
                    indices.push(index);
                    records.extend_from_slice(record);
                }
                Ok(())
            })?;
        let convention = convention.unwrap_or_else(|| match read.copc_nodes {
            Some(_) => {
                let mut members = WideLevelsScan::default();
                records
                    .chunks_exact(length)
                    .for_each(|r| members.add(layout.rgb(r)));
                members.decide()
            }
            None => whole_file.decide(),
        });
        // Smoothed as the whole run visits them: in file order.
        let mut order: Vec<usize> = (0..indices.len()).collect();
        order.sort_by_key(|&m| indices[m]);
        let record = |m: usize| &records[m * length..(m + 1) * length];
        let positions = order
            .iter()
            .map(|&m| layout.position(record(m), origin))
            .collect();
        let colors = (order.iter())
            .map(|&m| layout.rgb(record(m)).map(|v| convention.level(v)))
            .collect();
        let own: Vec<bool> = (order.iter())
            .map(|&m| region.holds(layout.coordinates(record(m))))
            .collect();
        let out = smooth_members(positions, colors, &own, None, options)?;
        let mut result_of = vec![usize::MAX; indices.len()];
        for (place, &m) in order.iter().enumerate() {
            result_of[m] = place;
        }
        let mut points = RegionPoints {
            indices: Vec::new(),
            records: Vec::new(),
            coordinates: Vec::new(),
            values: Vec::new(),
            levels: Vec::new(),
            before: Vec::new(),
            smoothed: Vec::new(),
            convention,
            halo_points: 0,
            read,
        };
        for (m, &place) in result_of.iter().enumerate() {
            if !own[place] {
                points.halo_points += 1;
                continue;
            }
            let mut bytes = record(m).to_vec();
            points
                .before
                .push(layout.rgb(&bytes).map(|v| convention.level(v)));
            if out.smoothed[place] {
                layout.set_rgb(&mut bytes, out.colors[place], convention);
            }
            points.indices.push(indices[m]);
            points.coordinates.push(layout.coordinates(&bytes));
            points.values.push(layout.rgb(&bytes));
            points.levels.push(out.colors[place]);
            points.smoothed.push(out.smoothed[place]);
            points.records.extend_from_slice(&bytes);
        }
        Ok(points)
    }

    /// The byte ranges `(offset, length)` [`RegionFile::smooth`] reads for
    /// `region` with `options` from a COPC: the chunks of the nodes whose
    /// cubes meet the region grown by the halo, in hierarchy order. None
    /// for any other file (it is read whole).
    pub fn pieces_for(&self, region: &Region, options: &SmoothOptions) -> Option<Vec<(u64, u64)>> {
        let origin = self.origin();
        let (min, max) = Reach::of(region, options, origin).read_box(origin);
        let nodes = self.stream.copc_nodes_meeting(min, max)?;
        Some(nodes.iter().map(|n| (n.offset, n.bytes)).collect())
    }

    /// The points of node `node` (an index of the COPC's nodes, in
    /// hierarchy order) for a view: their positions in the run's frame and
    /// their levels in `convention` (decided from the node's values when
    /// none is given), and the convention used.
    pub fn node_points(&self, node: usize, convention: Option<WideLevels>) -> Result<NodePoints> {
        let nodes = self.stream.copc_nodes().unwrap_or_default();
        let Some(node) = nodes.get(node) else {
            return Err(Error::LengthMismatch {
                what: format!("node {node} of a COPC of {} nodes", nodes.len()),
            });
        };
        let mut records = Vec::new();
        self.stream.read_copc_node(node, &mut records)?;
        let layout = self.stream.layout();
        let records = records.chunks_exact(layout.record_length);
        let convention = convention.unwrap_or_else(|| {
            let mut scan = WideLevelsScan::default();
            records.clone().for_each(|r| scan.add(layout.rgb(r)));
            scan.decide()
        });
        let positions = records
            .clone()
            .map(|r| layout.position(r, layout.origin))
            .collect();
        let levels = records
            .map(|r| layout.rgb(r).map(|v| convention.level(v)))
            .collect();
        Ok(NodePoints {
            positions,
            levels,
            convention,
        })
    }

    /// Writes `points` (of this file) as a plain LAS or LAZ of their own
    /// ([`LasStream::write_records`]).
    pub fn write(&self, points: &RegionPoints, out: &mut dyn crate::io::Sink) -> Result<()> {
        self.stream.write_records(&points.records, out)
    }
}
