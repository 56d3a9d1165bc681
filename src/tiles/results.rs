//! The new colors of a tiled run in its scratch space: four bytes a point
//! (r, g, b, smoothed) at the point's place, zero (not smoothed) until a
//! tile writes — what the output pass reads back in file order.

use std::io::{BufReader, Read, SeekFrom, Write};

use super::bucket::TileColors;
use super::storage::{Scratch, ScratchFile};
use crate::error::Result;

/// Bytes of a point's entry.
pub const RESULT_BYTES: u64 = 4;

/// A results file being filled by tiles: its name in the run's scratch
/// space, each write opening it (a run smoothed step by step holds no file
/// between steps).
#[derive(Debug, Clone)]
pub struct Results {
    name: String,
}

impl Results {
    /// An empty results file `name` in `scratch` for `points` points.
    pub fn create(scratch: &dyn Scratch, name: &str, points: u64) -> Result<Self> {
        let mut file = scratch.create(name)?;
        (file.set_len(RESULT_BYTES * points)).map_err(|e| scratch.error(name, e))?;
        Ok(Results {
            name: name.to_string(),
        })
    }

    /// Writes a tile's own points' colors.
    pub fn write(&self, scratch: &dyn Scratch, tile: &TileColors) -> Result<()> {
        let name = self.name.as_str();
        let mut file = scratch.open(name)?;
        let entries = (0..tile.indices.len()).map(|k| {
            let c = tile.colors[k];
            (tile.indices[k], [c[0], c[1], c[2], tile.smoothed[k] as u8])
        });
        write_entries(file.as_mut(), entries).map_err(|e| scratch.error(name, e))?;
        file.flush().map_err(|e| scratch.error(name, e))
    }

    /// The entries in point order, from the first.
    pub(crate) fn reader<'a>(&self, scratch: &'a dyn Scratch) -> Result<impl Read + 'a> {
        Ok(BufReader::with_capacity(1 << 20, scratch.open(&self.name)?))
    }

    /// Where the file is, for messages.
    pub(crate) fn locate(&self, scratch: &dyn Scratch) -> String {
        scratch.locate(&self.name)
    }

    /// Deletes the file.
    pub fn remove(self, scratch: &dyn Scratch) -> Result<()> {
        scratch.remove(&self.name)
    }
}

/// Writes entries given in ascending point order, a run of consecutive
/// points at a time.
fn write_entries(
    file: &mut dyn ScratchFile,
    entries: impl Iterator<Item = (u64, [u8; 4])>,
) -> std::io::Result<()> {
    let mut run: Vec<u8> = Vec::new();
    let mut run_start = 0u64;
    let flush = |file: &mut dyn ScratchFile, start: u64, run: &mut Vec<u8>| {
        if !run.is_empty() {
            file.seek(SeekFrom::Start(RESULT_BYTES * start))?;
            file.write_all(run)?;
            run.clear();
        }
        Ok(())
    };
    for (index, entry) in entries {
        if index != run_start + run.len() as u64 / RESULT_BYTES {
            flush(file, run_start, &mut run)?;
            run_start = index;
        }
        run.extend_from_slice(&entry);
    }
    flush(file, run_start, &mut run)
}
