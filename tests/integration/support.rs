//! Small clouds the tests share.

use std::io::Cursor;

use colorsmooth::PointCloud;

/// Points on the x axis with gray colors.
pub fn line(xs: &[f32], grays: &[u8]) -> PointCloud {
    PointCloud::new(
        xs.iter().map(|&x| [x, 0.0, 0.0]).collect(),
        grays.iter().map(|&g| [g; 3]).collect(),
    )
    .unwrap()
}

/// A scratch space in memory: what a front-end without a folder (the
/// browser's private file system, say) gives the run through the trait.
#[derive(Default)]
pub struct MemoryScratch {
    /// The files by name.
    pub files: std::sync::Mutex<std::collections::HashMap<String, Vec<u8>>>,
    /// A full disk: the bytes all writes may add up to.
    pub capacity: Option<usize>,
    written: std::sync::atomic::AtomicUsize,
}

impl MemoryScratch {
    /// A scratch space that is full once `bytes` have been written.
    pub fn full_after(bytes: usize) -> Self {
        MemoryScratch {
            capacity: Some(bytes),
            ..Self::default()
        }
    }
}

/// A file of a [`MemoryScratch`], written back when dropped.
struct MemoryFile<'a> {
    name: String,
    bytes: Cursor<Vec<u8>>,
    scratch: &'a MemoryScratch,
}

impl Drop for MemoryFile<'_> {
    fn drop(&mut self) {
        let bytes = std::mem::take(self.bytes.get_mut());
        self.scratch
            .files
            .lock()
            .unwrap()
            .insert(self.name.clone(), bytes);
    }
}

impl std::io::Read for MemoryFile<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.bytes.read(buf)
    }
}

impl std::io::Write for MemoryFile<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let ordering = std::sync::atomic::Ordering::SeqCst;
        let before = self.scratch.written.fetch_add(buf.len(), ordering);
        if self
            .scratch
            .capacity
            .is_some_and(|c| before + buf.len() > c)
        {
            return Err(std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "no space left on the device",
            ));
        }
        self.bytes.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl std::io::Seek for MemoryFile<'_> {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.bytes.seek(to)
    }
}

impl colorsmooth::ScratchFile for MemoryFile<'_> {
    fn set_len(&mut self, len: u64) -> std::io::Result<()> {
        self.bytes.get_mut().resize(len as usize, 0);
        Ok(())
    }
}

impl colorsmooth::Scratch for MemoryScratch {
    fn create(&self, name: &str) -> colorsmooth::Result<Box<dyn colorsmooth::ScratchFile + '_>> {
        self.files.lock().unwrap().insert(name.into(), Vec::new());
        self.open(name)
    }
    fn open(&self, name: &str) -> colorsmooth::Result<Box<dyn colorsmooth::ScratchFile + '_>> {
        let bytes = self.files.lock().unwrap().remove(name);
        let bytes = bytes.ok_or_else(|| colorsmooth::Error::Io {
            path: name.into(),
            message: "no such file".into(),
        })?;
        Ok(Box::new(MemoryFile {
            name: name.into(),
            bytes: Cursor::new(bytes),
            scratch: self,
        }))
    }
    fn len(&self, name: &str) -> colorsmooth::Result<u64> {
        Ok(self
            .files
            .lock()
            .unwrap()
            .get(name)
            .map_or(0, |b| b.len() as u64))
    }
    fn remove(&self, name: &str) -> colorsmooth::Result<()> {
        self.files.lock().unwrap().remove(name);
        Ok(())
    }
    fn locate(&self, name: &str) -> String {
        format!("memory:{name}")
    }
}
