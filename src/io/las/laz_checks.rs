//! The whole reader's checks of a LAZ's compressed bytes against its
//! laszip VLR and header (the chunk table, the layers' sizes), made before
//! anything is decoded, and the guard that turns the decoder's panics into
//! errors.

use laz::{LazItemType, LazVlr};

use super::layout::{bad, le_u16, le_u32};
use crate::error::Result;

/// The chunk table's entry count against the points it can describe, read
/// as the `laz` crate finds the table (an offset at the start of the point
/// data, or in the file's last 8 bytes), before the crate allocates the
/// entries: a corrupt count would otherwise ask for gigabytes.
pub(super) fn check_chunk_table(
    bytes: &[u8],
    data_start: usize,
    count: u64,
    vlr: &LazVlr,
) -> Result<()> {
    let offset_at = |at: usize| {
        bytes
            .get(at..at + 8)
            .map(|b| i64::from_le_bytes(crate::io::bytes::array(b)))
    };
    let after_start = |o: i64| (o > data_start as i64).then_some(o as u64);
    let table = offset_at(data_start).and_then(after_start).or_else(|| {
        bytes
            .len()
            .checked_sub(8)
            .and_then(offset_at)
            .and_then(after_start)
    });
    let Some(table) = table else {
        return Ok(()); // no table: the crate reports it
    };
    let Some(entries) = usize::try_from(table)
        .ok()
        .and_then(|t| bytes.get(t + 4..t + 8))
        .map(|b| u32::from_le_bytes(crate::io::bytes::array(b)) as u64)
    else {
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

/// LASzip's layered chunks (point formats 6–10) hold the first point, the
/// chunk's point count and the byte size of every layer, then the layers;
/// the `laz` crate sizes a buffer from each size before reading it. The
/// chunks are walked here first, as the crate reads them one after another,
/// and every size checked against what the file holds.
pub(super) fn check_layer_sizes(
    bytes: &[u8],
    data_start: usize,
    count: u64,
    vlr: &LazVlr,
) -> Result<()> {
    let layers: Option<usize> = vlr
        .items()
        .iter()
        .map(|item| match item.item_type() {
            LazItemType::Point14 => Some(9),
            LazItemType::RGB14 | LazItemType::WavePacket14 => Some(1),
            LazItemType::RGBNIR14 => Some(2),
            LazItemType::Byte14(n) => Some(n as usize),
            _ => None,
        })
        .sum();
    let Some(layers) = layers else {
        return Ok(()); // not layered
    };
    let u32_at = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes(crate::io::bytes::array(b)) as u64)
    };
    let first_point = vlr.items_size() as usize;
    let (mut chunk, mut points) = (data_start + 8, 0u64);
    let mut k = 0;
    while points < count {
        let cut = || bad(format!("LAZ chunk {k} at byte offset {chunk} is cut short"));
        let in_chunk = u32_at(chunk + first_point).ok_or_else(cut)?;
        let sizes_at = chunk + first_point + 4;
        let mut end = (sizes_at + 4 * layers) as u64;
        for l in 0..layers {
            end += u32_at(sizes_at + 4 * l).ok_or_else(cut)?;
        }
        if end > bytes.len() as u64 || in_chunk == 0 {
            return Err(bad(format!(
                "LAZ chunk {k} at byte offset {chunk} declares {in_chunk} points in layers of {} bytes, past the file's end",
                end - chunk as u64
            )));
        }
        points += in_chunk;
        chunk = end as usize;
        k += 1;
    }
    Ok(())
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
