//! COPC, the cloud-optimized LAZ 1.4 that Potree, PDAL and QGIS stream
//! (SPEC §9, revision 3): an octree whose every node is one LAZ chunk, and a
//! hierarchy of pages (in an EVLR) that gives each node's chunk offset,
//! byte size and point count.
//!
//! Smoothing keeps the octree: the same points in each node in the same
//! order, so each chunk is recompressed on its own (variable-size chunks
//! keep their point counts) and only the byte figures move. The hierarchy
//! is walked once when the file is read, and every entry is checked against
//! the chunk table; a file whose hierarchy does not describe its chunks is
//! refused then, so a COPC is never written with a stale hierarchy. On
//! writing, each node entry gets its chunk's new offset and byte size, and
//! each page reference (and the info VLR's root page) moves with the EVLRs
//! (a page held in a VLR before the points stays where it is).

use super::layout::{bad, le_f64, le_i32, le_u16, le_u32, le_u64};
use crate::error::Result;

/// The info VLR: user `copc`, record 1, 160 bytes; the root hierarchy
/// page's offset and size are its u64s at 40 and 48.
const INFO_RECORD: u16 = 1;
const INFO_LENGTH: usize = 160;
const ROOT_OFFSET: usize = 40;
/// One hierarchy entry: a key (d, x, y, z as i32), the offset (u64), the
/// byte size (i32) and the point count (i32; −1 for a child page).
const ENTRY: usize = 32;

/// What a hierarchy entry points at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    /// A node's points: chunk k of the chunk table.
    Chunk(usize),
    /// A child page, somewhere in the EVLRs.
    Page,
}

/// Where a hierarchy page's bytes are: in the head (a VLR before the
/// points, which never moves) or in the tail (the EVLRs, which move with
/// the end of the point data), at a byte index of that part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Site {
    in_head: bool,
    at: usize,
}

/// A COPC file's hierarchy, as sites to patch when the chunks move, and
/// as the octree's nodes for reads by bounds.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Hierarchy {
    /// Where the info VLR's payload starts in the file's head.
    info_at: usize,
    /// Every entry that points at something: where it is, and at what.
    entries: Vec<(Site, Target)>,
    /// The file offset the tail started at when read.
    tail_start: u64,
    /// The root cube's center and half side (the info VLR's first four
    /// doubles).
    center: [f64; 3],
    halfsize: f64,
    /// The nodes that hold points, in hierarchy order (the root page's
    /// entries in order, then each child page's, in the order the pages
    /// are referred to).
    nodes: Vec<NodeEntry>,
}

/// A hierarchy entry of a node that holds points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct NodeEntry {
    /// (depth, x, y, z).
    pub(super) key: [i32; 4],
    /// Its chunk's index in the chunk table, file offset and byte size
    /// (checked to agree with the chunk table).
    pub(super) chunk: usize,
    pub(super) offset: u64,
    pub(super) bytes: u64,
}

impl Hierarchy {
    /// The nodes that hold points, in hierarchy order.
    pub(super) fn nodes(&self) -> &[NodeEntry] {
        &self.nodes
    }

    /// The cube of the node `key`, `(min, max)` on each axis: the root
    /// cube halved `depth` times, the node `(x, y, z)`-th along each axis.
    pub(super) fn cube(&self, key: [i32; 4]) -> ([f64; 3], [f64; 3]) {
        let side = 2.0 * self.halfsize / f64::powi(2.0, key[0]);
        let low = [0, 1, 2].map(|k| self.center[k] - self.halfsize + f64::from(key[k + 1]) * side);
        (low, low.map(|v| v + side))
    }
}

/// The byte index of the info VLR's payload in the head, if the file is a
/// COPC (its first VLR, by the COPC spec; found among any of them here).
pub(super) fn info_vlr(head: &[u8], header_size: usize) -> Option<usize> {
    let vlrs = le_u32(head, 100) as usize;
    let mut at = header_size;
    for _ in 0..vlrs {
        let len = le_u16(head.get(..at + 22)?, at + 20) as usize;
        let user = head.get(at + 2..at + 18)?;
        let record = le_u16(head, at + 18);
        if user.starts_with(b"copc\0") && record == INFO_RECORD && len == INFO_LENGTH {
            return (head.len() >= at + 54 + len).then_some(at + 54);
        }
        at += 54 + len;
    }
    None
}

impl Hierarchy {
    /// Walks the hierarchy from the root page and checks every entry
    /// against the chunks (`chunks`: each one's file offset, byte size and
    /// point count, in file order).
    pub(super) fn read(
        head: &[u8],
        info_at: usize,
        tail: &[u8],
        tail_start: u64,
        chunks: &[(u64, u64, u64)],
    ) -> Result<Self> {
        let refuse = |why: String| bad(format!("COPC hierarchy: {why}; the file is not rewritten"));
        let page = |offset: u64, size: u64| -> Result<(Site, usize)> {
            let whole = size.is_multiple_of(ENTRY as u64);
            if whole
                && offset
                    .checked_add(size)
                    .is_some_and(|end| end <= head.len() as u64)
            {
                return Ok((
                    Site {
                        in_head: true,
                        at: offset as usize,
                    },
                    size as usize,
                ));
            }
            let start = (offset.checked_sub(tail_start))
                .filter(|s| whole && s + size <= tail.len() as u64)
                .ok_or_else(|| {
                    refuse(format!(
                        "a page of {size} bytes at offset {offset} is neither among the VLRs nor the EVLRs"
                    ))
                })?;
            Ok((
                Site {
                    in_head: false,
                    at: start as usize,
                },
                size as usize,
            ))
        };
        let chunk_at: std::collections::HashMap<u64, usize> =
            (chunks.iter().enumerate()).map(|(k, c)| (c.0, k)).collect();
        let root = (
            le_u64(head, info_at + ROOT_OFFSET),
            le_u64(head, info_at + ROOT_OFFSET + 8),
        );
        let mut pages = std::collections::VecDeque::from([page(root.0, root.1)?]);
        let (mut entries, mut nodes, mut seen_pages) = (Vec::new(), Vec::new(), 0);
        let mut referenced = vec![false; chunks.len()];
        while let Some((site, size)) = pages.pop_front() {
            seen_pages += 1;
            if seen_pages > (head.len() + tail.len()) / ENTRY + 1 {
                return Err(refuse("its pages refer to each other in a loop".into()));
            }
            let bytes = if site.in_head { head } else { tail };
            for at in (site.at..site.at + size).step_by(ENTRY) {
                let entry = Site { at, ..site };
                let offset = le_u64(bytes, at + 16);
                let size = le_i32(bytes, at + 24);
                let points = le_i32(bytes, at + 28);
                let key = [0, 4, 8, 12].map(|k| le_i32(bytes, at + k));
                match points {
                    -1 => {
                        pages.push_back(page(offset, size.max(0) as u64)?);
                        entries.push((entry, Target::Page));
                    }
                    0 => {}
                    n if n > 0 => {
                        let k = *chunk_at.get(&offset).ok_or_else(|| {
                            refuse(format!(
                                "node {key:?} points at offset {offset}, where no chunk starts"
                            ))
                        })?;
                        let (_, bytes, count) = chunks[k];
                        if count != n as u64 || bytes != size as u64 || referenced[k] {
                            return Err(refuse(format!(
                                "node {key:?} says {n} points in {size} bytes, chunk {k} holds {count} in {bytes}{}",
                                if referenced[k] {
                                    " and another node's"
                                } else {
                                    ""
                                }
                            )));
                        }
                        referenced[k] = true;
                        entries.push((entry, Target::Chunk(k)));
                        nodes.push(NodeEntry {
                            key,
                            chunk: k,
                            offset,
                            bytes,
                        });
                    }
                    n => return Err(refuse(format!("node {key:?} has {n} points"))),
                }
            }
        }
        let double = |k: usize| le_f64(head, info_at + 8 * k);
        Ok(Hierarchy {
            info_at,
            entries,
            tail_start,
            center: [0, 1, 2].map(double),
            halfsize: double(3),
            nodes,
        })
    }

    /// Patches the written file's head (`out`, the info VLR) and a copy of
    /// the tail for the chunks' new offsets and byte sizes (`chunks`, as in
    /// [`read`](Self::read)) and the tail's new start.
    pub(super) fn rewrite(
        &self,
        out: &mut [u8],
        tail: &mut [u8],
        tail_start: u64,
        chunks: &[(u64, u64, u64)],
    ) -> Result<()> {
        let moved = |offset: u64| match offset >= self.tail_start {
            true => offset - self.tail_start + tail_start,
            false => offset, // a page among the VLRs stays where it is
        };
        let root = self.info_at + ROOT_OFFSET;
        let root_offset = moved(le_u64(out, root));
        out[root..root + 8].copy_from_slice(&root_offset.to_le_bytes());
        for &(site, target) in &self.entries {
            let bytes = match site.in_head {
                true => &mut out[..],
                false => &mut tail[..],
            };
            let at = site.at;
            match target {
                Target::Page => {
                    let offset = moved(le_u64(bytes, at + 16));
                    bytes[at + 16..at + 24].copy_from_slice(&offset.to_le_bytes());
                }
                Target::Chunk(k) => {
                    let (offset, size, _) = chunks[k];
                    let size = i32::try_from(size).map_err(|_| {
                        bad(format!(
                            "COPC chunk {k} of {size} bytes is past the hierarchy's 32-bit sizes"
                        ))
                    })?;
                    bytes[at + 16..at + 24].copy_from_slice(&offset.to_le_bytes());
                    bytes[at + 24..at + 28].copy_from_slice(&size.to_le_bytes());
                }
            }
        }
        Ok(())
    }
}
