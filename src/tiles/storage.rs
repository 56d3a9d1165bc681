//! Where a tiled run keeps its temporary files — the tiles' buckets and
//! the results — behind one small trait: a folder natively, the browser's
//! origin-private file system through the binding. The run names its
//! files; the storage decides where they live.

use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::io::Source;

/// A temporary file: read, written and sought, its length settable.
pub trait ScratchFile: Read + Write + Seek {
    /// Truncates or extends the file to `len` bytes (zeros).
    fn set_len(&mut self, len: u64) -> std::io::Result<()>;
}

impl ScratchFile for File {
    fn set_len(&mut self, len: u64) -> std::io::Result<()> {
        File::set_len(self, len)
    }
}

/// A place for a run's temporary files, by name.
pub trait Scratch {
    /// A new, empty file `name` (an old one is truncated).
    fn create(&self, name: &str) -> Result<Box<dyn ScratchFile + '_>>;
    /// The file `name`, to read (and write).
    fn open(&self, name: &str) -> Result<Box<dyn ScratchFile + '_>>;
    /// The file `name` to read, as a source a stream can own (a compressed
    /// input's decoded records, read on every later pass).
    fn open_source(&self, name: &str) -> Result<Box<dyn Source>>;
    /// The length of file `name`, bytes.
    fn len(&self, name: &str) -> Result<u64>;
    /// Removes file `name`.
    fn remove(&self, name: &str) -> Result<()>;
    /// Where file `name` is, for messages (a path natively).
    fn locate(&self, name: &str) -> String;

    /// The error of an I/O call on file `name`.
    fn error(&self, name: &str, e: std::io::Error) -> Error {
        Error::Io {
            path: self.locate(name),
            message: e.to_string(),
        }
    }
}

/// A folder (created and emptied by the caller) as a run's scratch space.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Folder(pub PathBuf);

impl Folder {
    /// The path of file `name`.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Scratch for Folder {
    fn create(&self, name: &str) -> Result<Box<dyn ScratchFile + '_>> {
        let path = self.path(name);
        let file = (File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true))
        .open(&path)
        .map_err(Error::io(&path))?;
        Ok(Box::new(file))
    }

    fn open(&self, name: &str) -> Result<Box<dyn ScratchFile + '_>> {
        let path = self.path(name);
        let file = (File::options().read(true).write(true))
            .open(&path)
            .map_err(Error::io(&path))?;
        Ok(Box::new(file))
    }

    fn open_source(&self, name: &str) -> Result<Box<dyn Source>> {
        let path = self.path(name);
        Ok(Box::new(File::open(&path).map_err(Error::io(&path))?))
    }

    fn len(&self, name: &str) -> Result<u64> {
        let path = self.path(name);
        Ok(std::fs::metadata(&path).map_err(Error::io(&path))?.len())
    }

    fn remove(&self, name: &str) -> Result<()> {
        let path = self.path(name);
        std::fs::remove_file(&path).map_err(Error::io(&path))
    }

    fn locate(&self, name: &str) -> String {
        self.path(name).display().to_string()
    }
}
