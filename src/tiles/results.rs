//! The new colors of a tiled run in its scratch space: four bytes a point
//! (r, g, b, smoothed) at the point's place, zero (not smoothed) until a
//! tile writes — what the output pass reads back in file order.

use std::io::{BufReader, Read, Seek, SeekFrom, Write};

use super::bucket::TileColors;
use super::storage::{Scratch, ScratchFile};
use crate::error::Result;

/// Bytes of a point's entry.
pub const RESULT_BYTES: u64 = 4;

/// A results file being filled by tiles.
pub struct Results<'a> {
    scratch: &'a dyn Scratch,
    name: String,
    file: Box<dyn ScratchFile + 'a>,
}

impl<'a> Results<'a> {
    /// An empty results file `name` in `scratch` for `points` points.
    pub fn create(scratch: &'a dyn Scratch, name: &str, points: u64) -> Result<Self> {
        let mut file = scratch.create(name)?;
        (file.set_len(RESULT_BYTES * points)).map_err(|e| scratch.error(name, e))?;
        Ok(Results {
            scratch,
            name: name.to_string(),
            file,
        })
    }

    /// Writes a tile's own points' colors.
    pub fn write(&mut self, tile: &TileColors) -> Result<()> {
        self.write_entries((0..tile.indices.len()).map(|k| {
            let c = tile.colors[k];
            (tile.indices[k], [c[0], c[1], c[2], tile.smoothed[k] as u8])
        }))
    }

    /// Writes entries given in ascending point order, a run of consecutive
    /// points at a time.
    fn write_entries(&mut self, entries: impl Iterator<Item = (u64, [u8; 4])>) -> Result<()> {
        let (scratch, name) = (self.scratch, self.name.as_str());
        let mut run: Vec<u8> = Vec::new();
        let mut run_start = 0u64;
        let flush =
            |file: &mut Box<dyn ScratchFile + 'a>, start: u64, run: &mut Vec<u8>| -> Result<()> {
                if !run.is_empty() {
                    file.seek(SeekFrom::Start(RESULT_BYTES * start))
                        .and_then(|_| file.write_all(run))
                        .map_err(|e| scratch.error(name, e))?;
                    run.clear();
                }
                Ok(())
            };
        for (index, entry) in entries {
            if index != run_start + run.len() as u64 / RESULT_BYTES {
                flush(&mut self.file, run_start, &mut run)?;
                run_start = index;
            }
            run.extend_from_slice(&entry);
        }
        flush(&mut self.file, run_start, &mut run)
    }

    /// The entries in point order, from the first.
    pub(crate) fn reader(&mut self) -> Result<impl Read + '_> {
        (self
            .file
            .flush()
            .and_then(|()| self.file.seek(SeekFrom::Start(0))))
        .map_err(|e| self.scratch.error(&self.name, e))?;
        Ok(BufReader::with_capacity(1 << 20, &mut self.file))
    }

    /// Where the file is, for messages.
    pub(crate) fn locate(&self) -> String {
        self.scratch.locate(&self.name)
    }

    /// Closes and deletes the file (a storage may refuse to delete an open
    /// file, as the browser's does).
    pub fn remove(self) -> Result<()> {
        let Results {
            scratch,
            name,
            file,
        } = self;
        drop(file);
        scratch.remove(&name)
    }
}
