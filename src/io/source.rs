//! What a streamed reader reads and a streamed writer writes: any seekable
//! bytes — a local file, a buffer, and through the bindings a browser
//! `Blob`, an HTTP range reader or a file of the origin-private file
//! system. A stream makes several passes over its input, each from a
//! seek, never reopening it, so the input need not be a path.

use std::collections::BTreeMap;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;
use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};

/// Seekable bytes to read.
pub trait Source: Read + Seek + Send + Sync {}
impl<T: Read + Seek + Send + Sync> Source for T {}

/// Seekable bytes to write, read back too (a COPC's hierarchy is fixed
/// from the chunks written).
pub trait Sink: Read + Write + Seek + Send + Sync {}
impl<T: Read + Write + Seek + Send + Sync> Sink for T {}

/// An input of a streamed run: a [`Source`], its length, and its name
/// for messages.
pub struct Input {
    name: String,
    len: u64,
    source: Mutex<Box<dyn Source>>,
}

impl std::fmt::Debug for Input {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Input({:?}, {} bytes)", self.name, self.len)
    }
}

impl Input {
    /// `source`, named `name` in messages (a path, a file's name).
    pub fn new(name: impl Into<String>, mut source: Box<dyn Source>) -> Result<Self> {
        let name = name.into();
        let len = source.seek(SeekFrom::End(0)).map_err(|e| Error::Io {
            path: name.clone(),
            message: e.to_string(),
        })?;
        Ok(Input {
            name,
            len,
            source: Mutex::new(source),
        })
    }

    /// The file at `path`.
    pub fn open(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(Error::io(path))?;
        Self::new(path.display().to_string(), Box::new(file))
    }

    /// The input's bytes.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// True for an empty input.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The name messages give it.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The error of an I/O call on the input.
    pub(crate) fn error(&self, e: std::io::Error) -> Error {
        Error::Io {
            path: self.name.clone(),
            message: e.to_string(),
        }
    }

    /// Calls `read` with the source sought to byte `offset`; one pass at
    /// a time.
    pub(crate) fn at<T>(
        &self,
        offset: u64,
        read: impl FnOnce(&mut Box<dyn Source>) -> Result<T>,
    ) -> Result<T> {
        let mut source = self.source.lock().map_err(|_| Error::Io {
            path: self.name.clone(),
            message: "an earlier pass over it failed".into(),
        })?;
        source
            .seek(SeekFrom::Start(offset))
            .map_err(|e| self.error(e))?;
        read(&mut source)
    }

    /// Up to `most` bytes from `offset`.
    pub(crate) fn bytes_at(&self, offset: u64, most: u64) -> Result<Vec<u8>> {
        self.at(offset, |source| {
            let mut bytes = Vec::new();
            crate::io::bytes::reserve(
                &mut bytes,
                most.min(self.len.saturating_sub(offset)) as usize,
            )?;
            (source.take(most).read_to_end(&mut bytes)).map_err(|e| self.error(e))?;
            Ok(bytes)
        })
    }
}

/// A file's bytes fetched in pieces — a COPC's head, chunk table and
/// hierarchy, then the chunks of the nodes a region needs, by HTTP range
/// requests or `Blob` slices fetched asynchronously beforehand — read as a
/// [`Source`] of the file's length. A read of bytes no piece holds is an
/// error naming them, never a wait. Clones share the pieces: one is the
/// [`Input`]'s, another adds and drops pieces between reads.
#[derive(Debug, Clone)]
pub struct Pieces {
    len: u64,
    held: Arc<Mutex<BTreeMap<u64, Arc<[u8]>>>>,
    at: u64,
}

impl Pieces {
    /// No piece yet of a file of `len` bytes.
    pub fn new(len: u64) -> Self {
        Pieces {
            len,
            held: Arc::default(),
            at: 0,
        }
    }

    fn held(&self) -> std::sync::MutexGuard<'_, BTreeMap<u64, Arc<[u8]>>> {
        self.held
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Adds the bytes from `offset`; refused past the file's end.
    pub fn add(&self, offset: u64, bytes: Vec<u8>) -> Result<()> {
        if offset
            .checked_add(bytes.len() as u64)
            .is_none_or(|end| end > self.len)
        {
            return Err(Error::LengthMismatch {
                what: format!(
                    "{} bytes at offset {offset} run past the end of a file of {} bytes",
                    bytes.len(),
                    self.len
                ),
            });
        }
        self.held().insert(offset, bytes.into());
        Ok(())
    }

    /// Drops the piece that starts at `offset`, if any.
    pub fn remove(&self, offset: u64) {
        self.held().remove(&offset);
    }

    /// The bytes the pieces hold.
    pub fn held_bytes(&self) -> u64 {
        self.held().values().map(|p| p.len() as u64).sum()
    }
}

impl Read for Pieces {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.at >= self.len || buf.is_empty() {
            return Ok(0);
        }
        let held = self.held();
        let within = (held.range(..=self.at).next_back())
            .filter(|(start, piece)| self.at < **start + piece.len() as u64);
        let Some((start, piece)) = within else {
            return Err(std::io::Error::other(format!(
                "the bytes at offset {} were not fetched",
                self.at
            )));
        };
        let from = (self.at - start) as usize;
        let n = buf.len().min(piece.len() - from);
        buf[..n].copy_from_slice(&piece[from..from + n]);
        drop(held);
        self.at += n as u64;
        Ok(n)
    }
}

impl Seek for Pieces {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let at = match to {
            SeekFrom::Start(at) => Some(at),
            SeekFrom::End(delta) => self.len.checked_add_signed(delta),
            SeekFrom::Current(delta) => self.at.checked_add_signed(delta),
        };
        self.at = at.ok_or_else(|| std::io::Error::other("a seek before the start"))?;
        Ok(self.at)
    }
}
