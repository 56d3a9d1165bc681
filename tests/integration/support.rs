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
    fn open_source(&self, name: &str) -> colorsmooth::Result<Box<dyn colorsmooth::io::Source>> {
        let bytes = self.files.lock().unwrap().get(name).cloned();
        let bytes = bytes.ok_or_else(|| colorsmooth::Error::Io {
            path: name.into(),
            message: "no such file".into(),
        })?;
        Ok(Box::new(Cursor::new(bytes)))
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

/// A LAS file of point format `format` (3, or 7: LAS 1.4) holding
/// `records` (scale 0.001, the header's bounds `bounds` as [min, max] per
/// axis): LAZ in chunks of `chunk` points when given, else uncompressed.
pub fn las_file(format: u8, records: &[u8], chunk: Option<u32>, bounds: [[f64; 2]; 3]) -> Vec<u8> {
    let length: u16 = if format == 3 { 34 } else { 36 };
    let n = records.len() / length as usize;
    let vlr = chunk.map(|chunk| {
        let vlr = laz::LazVlrBuilder::default()
            .with_point_format(format, 0)
            .unwrap()
            .with_fixed_chunk_size(chunk)
            .build();
        let mut payload = Vec::new();
        vlr.write_to(&mut payload).unwrap();
        (vlr, payload)
    });
    let header_size: usize = if format == 3 { 227 } else { 375 };
    let payload_len = vlr.as_ref().map_or(0, |(_, p)| 54 + p.len());
    let data_start = header_size + payload_len;
    let mut head = vec![0u8; header_size];
    head[..4].copy_from_slice(b"LASF");
    (head[24], head[25]) = (1, if format == 3 { 2 } else { 4 });
    head[94..96].copy_from_slice(&(header_size as u16).to_le_bytes());
    head[96..100].copy_from_slice(&(data_start as u32).to_le_bytes());
    head[100..104].copy_from_slice(&(vlr.is_some() as u32).to_le_bytes());
    head[104] = format | if vlr.is_some() { 0x80 } else { 0 };
    head[105..107].copy_from_slice(&length.to_le_bytes());
    let legacy = if format == 3 { n as u32 } else { 0 };
    head[107..111].copy_from_slice(&legacy.to_le_bytes());
    for k in 0..3 {
        head[131 + 8 * k..139 + 8 * k].copy_from_slice(&0.001f64.to_le_bytes());
        head[179 + 16 * k..187 + 16 * k].copy_from_slice(&bounds[k][1].to_le_bytes());
        head[187 + 16 * k..195 + 16 * k].copy_from_slice(&bounds[k][0].to_le_bytes());
    }
    if format == 7 {
        head[247..255].copy_from_slice(&(n as u64).to_le_bytes());
    }
    let Some((vlr, payload)) = vlr else {
        return [&head, records].concat();
    };
    let mut vlr_header = vec![0u8; 54];
    vlr_header[2..16].copy_from_slice(b"laszip encoded");
    vlr_header[18..20].copy_from_slice(&22204u16.to_le_bytes());
    vlr_header[20..22].copy_from_slice(&(payload.len() as u16).to_le_bytes());
    let mut out = Cursor::new([head, vlr_header, payload].concat());
    out.set_position(data_start as u64);
    let mut c = laz::LasZipCompressor::new(&mut out, vlr).unwrap();
    c.compress_many(records).unwrap();
    c.done().unwrap();
    drop(c);
    out.into_inner()
}

/// Smooths the tiles of an open `run` here, one at a time, and writes its
/// output to `out`: `smooth_within_budget`'s loop, for a run opened
/// otherwise (over records decoded elsewhere). A failure leaves nothing.
pub fn smooth_here(
    mut run: colorsmooth::BudgetRun,
    out: &mut std::io::Cursor<Vec<u8>>,
    options: &colorsmooth::SmoothOptions,
    scratch: &dyn colorsmooth::Scratch,
) -> colorsmooth::Result<colorsmooth::BudgetReport> {
    let order = colorsmooth::BatchOrder::for_points(run.report().stats.points as u64, options)?;
    let mut tiles = || -> colorsmooth::Result<()> {
        for group in 0..run.report().groups {
            for bucket in run.bucket_group(group, scratch, &|_, _, _| {})? {
                let tile =
                    colorsmooth::smooth_bucket(scratch, &bucket.name, options, order.as_ref())?;
                scratch.remove(&bucket.name)?;
                run.add_tile(&bucket, &tile, scratch, &|_, _, _| {})?;
            }
        }
        Ok(())
    };
    if let Err(e) = tiles() {
        run.abandon(scratch);
        return Err(e);
    }
    run.finish(out, scratch, &|_, _, _| {})
}
