//! The checks of a LAZ's compressed bytes against its laszip VLR and
//! header (the chunk table's size, the layers' sizes), made before anything
//! is decoded and before the `laz` crate sizes a buffer from them, on any
//! seekable source: one set of checks for the whole reader and the
//! streamed one. Then whether the chunk table can be followed (what the
//! parallel decoder does), and the guard that turns the decoder's panics
//! into errors.

use std::io::{Read, Seek, SeekFrom};

use laz::laszip::ChunkTable;
use laz::{LazItemType, LazVlr};

use super::layout::{RecordLayout, bad, le_u16, le_u32};
use crate::error::Result;

/// `N` bytes at offset `at` of `source`, or `None` past its end.
fn bytes_at<const N: usize, S: Read + Seek>(source: &mut S, at: u64) -> Option<[u8; N]> {
    let mut bytes = [0u8; N];
    (source.seek(SeekFrom::Start(at)).is_ok() && source.read_exact(&mut bytes).is_ok())
        .then_some(bytes)
}

fn u32_at<S: Read + Seek>(source: &mut S, at: u64) -> Option<u64> {
    bytes_at(source, at).map(|b| u32::from_le_bytes(b) as u64)
}

/// Where the chunk table is, as the `laz` crate finds it: the offset at the
/// start of the point data, or in the file's last 8 bytes.
fn chunk_table_offset<S: Read + Seek>(
    source: &mut S,
    file_len: u64,
    data_start: u64,
) -> Option<u64> {
    let after_start = |o: i64| (o > data_start as i64).then_some(o as u64);
    let offset_at = |source: &mut S, at: u64| bytes_at(source, at).map(i64::from_le_bytes);
    (offset_at(source, data_start).and_then(after_start)).or_else(|| {
        (file_len.checked_sub(8))
            .and_then(|at| offset_at(source, at))
            .and_then(after_start)
    })
}

/// The chunk table's entry count against the points it can describe,
/// before the crate allocates the entries: a corrupt count would otherwise
/// ask for gigabytes.
pub(super) fn check_chunk_table<S: Read + Seek>(
    source: &mut S,
    file_len: u64,
    layout: &RecordLayout,
    vlr: &LazVlr,
) -> Result<()> {
    let (data_start, count) = (layout.data_start as u64, layout.count);
    let Some(table) = chunk_table_offset(source, file_len, data_start) else {
        return Ok(()); // no table: the crate reports it
    };
    let Some(entries) = u32_at(source, table + 4) else {
        return Ok(()); // out of the file: the crate reports it
    };
    let most = if vlr.uses_variable_size_chunks() {
        count
    } else {
        count.div_ceil(vlr.chunk_size().max(1) as u64)
    } + 1;
    if entries > most {
        return Err(bad(format!(
            "the LAZ chunk table at byte offset {table} lists {entries} chunks, more than {count} points can fill"
        )));
    }
    Ok(())
}

/// How many layers a chunk of LASzip's layered items (point formats 6–10)
/// has; `None` for the older, unlayered items.
fn layers(vlr: &LazVlr) -> Option<u64> {
    vlr.items()
        .iter()
        .map(|item| match item.item_type() {
            LazItemType::Point14 => Some(9),
            LazItemType::RGB14 | LazItemType::WavePacket14 => Some(1),
            LazItemType::RGBNIR14 => Some(2),
            LazItemType::Byte14(n) => Some(n as u64),
            _ => None,
        })
        .sum()
}

/// A layered chunk at `chunk`: its point count and where it ends, from the
/// count and layer sizes after its first point; `None` if cut short.
fn layered_chunk<S: Read + Seek>(
    source: &mut S,
    chunk: u64,
    vlr: &LazVlr,
    layers: u64,
) -> Option<(u64, u64)> {
    let count_at = chunk + vlr.items_size();
    let points = u32_at(source, count_at)?;
    let mut end = count_at + 4 + 4 * layers;
    for l in 0..layers {
        end += u32_at(source, count_at + 4 + 4 * l)?;
    }
    Some((points, end))
}

/// LASzip's layered chunks (point formats 6–10) hold the first point, the
/// chunk's point count and the byte size of every layer, then the layers;
/// the `laz` crate sizes a buffer from each size before reading it. The
/// chunks are walked here first, as the crate reads them one after another,
/// and every size checked against what the file holds.
pub(super) fn check_layer_sizes<S: Read + Seek>(
    source: &mut S,
    file_len: u64,
    layout: &RecordLayout,
    vlr: &LazVlr,
) -> Result<()> {
    let Some(layers) = layers(vlr) else {
        return Ok(()); // not layered
    };
    let (mut chunk, mut points) = (layout.data_start as u64 + 8, 0u64);
    let mut k = 0;
    while points < layout.count {
        let (in_chunk, end) = layered_chunk(source, chunk, vlr, layers)
            .ok_or_else(|| bad(format!("LAZ chunk {k} at byte offset {chunk} is cut short")))?;
        if end > file_len || in_chunk == 0 {
            return Err(bad(format!(
                "LAZ chunk {k} at byte offset {chunk} declares {in_chunk} points in layers of {} bytes, past the file's end",
                end - chunk
            )));
        }
        points += in_chunk;
        chunk = end;
        k += 1;
    }
    Ok(())
}

/// A chunk held alone (a COPC node's, `chunk` its bytes) against the
/// points its node lists: a layered chunk's count and layer sizes must fit
/// its bytes, as [`check_layer_sizes`] checks every chunk of a whole file.
pub(super) fn check_lone_chunk(vlr: &LazVlr, chunk: &[u8], points: u64) -> Result<()> {
    let Some(layers) = layers(vlr) else {
        return Ok(()); // not layered
    };
    let found = layered_chunk(&mut std::io::Cursor::new(chunk), 0, vlr, layers);
    match found {
        Some((in_chunk, end)) if in_chunk == points && end == chunk.len() as u64 => Ok(()),
        Some((in_chunk, end)) => Err(bad(format!(
            "its chunk of {} bytes declares {in_chunk} points in layers of {end} bytes, where the hierarchy lists {points} points",
            chunk.len()
        ))),
        None => Err(bad(format!(
            "its chunk of {} bytes is cut short",
            chunk.len()
        ))),
    }
}

/// True when the chunk table can be followed to every chunk, as the
/// parallel decoder follows it: the chunks it lists end where the table
/// starts, and each lands on a first point (stored raw) within the
/// header's bounds — for layered chunks also on the table's point count and
/// layer sizes that add up to the table's byte count. A table that does not
/// fit is not followed: the chunks are decoded in order, as written.
pub(super) fn chunk_table_fits<S: Read + Seek>(
    source: &mut S,
    layout: &RecordLayout,
    vlr: &LazVlr,
) -> bool {
    let data_start = layout.data_start as u64;
    let Ok(file_len) = source.seek(SeekFrom::End(0)) else {
        return false;
    };
    let Some(table_at) = chunk_table_offset(source, file_len, data_start) else {
        return false;
    };
    let table = guarded(|| {
        source.seek(SeekFrom::Start(data_start))?;
        ChunkTable::read_from(&mut *source, vlr)
    });
    let Ok(table) = table else {
        return false;
    };
    let (layers, fixed) = (layers(vlr), !vlr.uses_variable_size_chunks());
    let mut first_point = vec![0u8; layout.record_length];
    let (mut chunk, mut left) = (data_start + 8, layout.count);
    for entry in table.as_ref() {
        let points = if fixed {
            (vlr.chunk_size() as u64).min(left)
        } else {
            entry.point_count
        };
        let lands = source.seek(SeekFrom::Start(chunk)).is_ok()
            && source.read_exact(&mut first_point).is_ok()
            && layout.within_bounds(&first_point);
        let layered_fits = layers.is_none_or(|layers| {
            layered_chunk(source, chunk, vlr, layers) == Some((points, chunk + entry.byte_count))
        });
        if !lands || !layered_fits {
            return false;
        }
        chunk += entry.byte_count;
        left = left.saturating_sub(points);
    }
    chunk == table_at
}

/// Runs a call into the `laz` crate. The panics fuzzing found in its
/// decoders on corrupt data are fixed in the vendored copy
/// (vendor/README.md); this guard is the last resort for any not yet
/// found: natively such a panic becomes an error. In wasm a panic aborts,
/// which is why the page parses files in a worker of its own (see
/// docs/reliability.md).
pub(super) fn guarded<T>(
    call: impl FnOnce() -> std::result::Result<T, laz::LasZipError>,
) -> std::result::Result<T, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(call)) {
        Ok(result) => result.map_err(|e| e.to_string()),
        Err(_) => Err("the laz decoder failed: a corrupt stream, or a LASzip variant the laz crate does not read".into()),
    }
}

/// The laszip VLR (user "laszip encoded", record 22204) among the VLRs.
pub(super) fn laszip_vlr(bytes: &[u8], header_size: usize, data_start: usize) -> Result<LazVlr> {
    let vlrs = le_u32(bytes, 100) as usize;
    let mut at = header_size;
    for _ in 0..vlrs {
        if at + 54 > data_start {
            break;
        }
        let user = &bytes[at + 2..at + 18];
        let record = le_u16(bytes, at + 18);
        let len = le_u16(bytes, at + 20) as usize;
        let data = bytes
            .get(at + 54..at + 54 + len)
            .ok_or_else(|| bad(format!("VLR at byte offset {at} runs past the file")))?;
        if user.starts_with(b"laszip encoded") && record == 22204 {
            return LazVlr::from_buffer(data).map_err(|e| bad(format!("laszip VLR: {e}")));
        }
        at += 54 + len;
    }
    Err(bad("compressed (LAZ) but no laszip VLR"))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use std::io::Cursor;

    use super::*;

    /// Every LAZ and COPC the field's tools wrote (the test fixtures), and
    /// each as colorsmooth writes it back, has a chunk table the parallel
    /// decoder follows: none falls back to the slower decode in order.
    #[test]
    fn the_field_s_laz_files_have_chunk_tables_that_fit() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
        let mut seen = 0;
        for dir in ["lidar", "las", "potree"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_none_or(|e| e != "laz") {
                    continue;
                }
                let read = std::fs::read(&path).unwrap();
                // The file as colorsmooth writes it back fits too.
                let written = crate::io::las::LasFile::parse(&read)
                    .unwrap()
                    .to_bytes()
                    .unwrap();
                for bytes in [read, written] {
                    let layout = RecordLayout::of_header(&bytes, bytes.len()).unwrap();
                    let vlr = laszip_vlr(&bytes, layout.header_size, layout.data_start).unwrap();
                    assert!(
                        chunk_table_fits(&mut Cursor::new(&bytes), &layout, &vlr),
                        "{}",
                        path.display()
                    );
                }
                seen += 1;
            }
        }
        assert!(seen >= 8, "{seen} LAZ files");
    }
}
