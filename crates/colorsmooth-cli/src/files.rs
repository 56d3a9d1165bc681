//! Output kept safe: a file this tool writes goes to a temporary file
//! renamed over the output, so an output is never half-written, and a
//! run's temporary file or folder is removed on an error or Ctrl-C.

use std::path::{Path, PathBuf};

use colorsmooth::{Error, Result};

/// The temporary file being written, removed if Ctrl-C stops the tool.
static PARTIAL: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);
/// A run's temporary folder (the buckets of `smooth --memory`), removed on Ctrl-C.
static SCRATCH: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);

/// The output file being written, removed if the run is interrupted.
pub(crate) fn set_partial(path: Option<PathBuf>) {
    if let Ok(mut slot) = PARTIAL.lock() {
        *slot = path;
    }
}

/// The temporary folder in use, removed if the run is interrupted.
pub(crate) fn set_scratch(path: Option<PathBuf>) {
    if let Ok(mut slot) = SCRATCH.lock() {
        *slot = path;
    }
}

/// Ctrl-C stops at once and leaves no partial output: a run writes
/// nothing until it is done, and a write or temporary folder under way is
/// removed.
pub(crate) fn remove_on_interrupt() {
    let _ = ctrlc::set_handler(|| {
        if let Some(path) = PARTIAL.lock().ok().and_then(|mut p| p.take()) {
            let _ = std::fs::remove_file(path);
        }
        if let Some(path) = SCRATCH.lock().ok().and_then(|mut p| p.take()) {
            let _ = std::fs::remove_dir_all(path);
        }
        eprintln!("colorsmooth: interrupted; no output written");
        std::process::exit(130);
    });
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_file_atomically(path, |file| {
        std::io::Write::write_all(file, bytes).map_err(Error::io(path))
    })
}

/// Has `write` fill a temporary file beside `path` (open for reading too),
/// then renames it over `path`; on an error or Ctrl-C the temporary file
/// is removed.
pub(crate) fn write_file_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> Result<()>,
) -> Result<()> {
    let io = Error::io(path);
    let name = path
        .file_name()
        .ok_or_else(|| io(std::io::Error::other("not a file name")))?;
    let tmp = path.with_file_name(format!(
        ".{}.partial-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    set_partial(Some(tmp.clone()));
    let options = std::fs::File::options()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .clone();
    let written = options.open(&tmp).map_err(&io).and_then(|mut file| {
        write(&mut file)?;
        hold_before_rename();
        std::fs::rename(&tmp, path).map_err(&io)
    });
    set_partial(None);
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// With `COLORSMOOTH_HOLD_OUTPUT_MS` set, waits that long between writing
/// the temporary file and renaming it: how the tests interrupt a write under
/// way, which is otherwise over in milliseconds.
pub(crate) fn hold_before_rename() {
    let hold = std::env::var("COLORSMOOTH_HOLD_OUTPUT_MS").ok();
    if let Some(ms) = hold.and_then(|v| v.parse().ok()) {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

/// The folder a file at `path` is in ("." for a bare name).
pub(crate) fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}
