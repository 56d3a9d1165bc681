//! What a streamed reader reads and a streamed writer writes: any seekable
//! bytes — a local file, a buffer, and through the bindings a browser
//! `Blob`, an HTTP range reader or a file of the origin-private file
//! system. A stream makes several passes over its input, each from a
//! seek, never reopening it, so the input need not be a path.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;
use std::sync::Mutex;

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
