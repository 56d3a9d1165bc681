//! Output kept safe: a file this tool writes goes to a temporary file
//! renamed over the output, so an output is never half-written, and a
//! run's temporary file or folder is removed on an error, Ctrl-C, SIGTERM
//! or SIGHUP. Temporary names carry the host and the PID
//! (`.OUT.partial-HOST-PID`, `.colorsmooth-tiles-HOST-PID`): a run removes
//! the leftovers of runs of its own host that died (SIGKILL, a power cut),
//! never those of a live run or of another host sharing the folder.

use std::path::{Path, PathBuf};

use colorsmooth::{Error, Result};

/// The temporary files being written, removed if a signal stops the tool.
static PARTIAL: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
/// True once an output has been renamed into place.
static FINISHED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
/// A run's temporary folder (buckets, a merge's colors), removed if a
/// signal stops the tool.
static SCRATCH: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);

// A temporary file or folder is created, renamed and removed under its
// lock, which the signal handler takes and holds until the process exits:
// nothing is created after the handler has removed it.

/// Creates the run's temporary folder `path`, removed by a signal (or by
/// [`remove_scratch`]) until it is kept or moved.
pub(crate) fn create_scratch(path: &Path) -> Result<()> {
    let mut slot = SCRATCH
        .lock()
        .map_err(|_| Error::io(path)(std::io::Error::other("lock")))?;
    *slot = Some(path.to_path_buf());
    std::fs::create_dir_all(path).map_err(Error::io(path))
}

/// The temporary folder for a run's tile buckets in `parent` (the leftovers
/// of dead runs there removed first): `.colorsmooth-tiles-HOST-PID`.
pub(crate) fn tiles_scratch(parent: &Path) -> PathBuf {
    remove_dead_leftovers(parent);
    parent.join(format!(".colorsmooth-tiles-{}", run_tag()))
}

/// Writes `output` atomically with `write`, which gets the output and a
/// temporary folder beside it (`.colorsmooth-merge-HOST-PID`, removed
/// after, on every outcome): how a merge gathers the jobs' colors.
pub(crate) fn write_with_merge_scratch<T>(
    output: &Path,
    write: impl FnOnce(&mut OutputFile, &colorsmooth::Folder) -> Result<T>,
) -> Result<T> {
    let scratch = folder_of(output).join(format!(".colorsmooth-merge-{}", run_tag()));
    let mut done = None;
    let written = write_file_atomically(output, |out| {
        create_scratch(&scratch)?;
        done = Some(write(out, &colorsmooth::Folder(scratch.clone()))?);
        Ok(())
    });
    remove_scratch();
    written?;
    done.ok_or_else(|| Error::io(output)(std::io::Error::other("nothing written")))
}

/// Renames the run's temporary folder to `to` (over an older one there),
/// which a signal then removes until it is kept.
pub(crate) fn move_scratch(to: &Path) -> Result<()> {
    let mut slot = SCRATCH
        .lock()
        .map_err(|_| Error::io(to)(std::io::Error::other("lock")))?;
    let from = slot
        .clone()
        .ok_or_else(|| Error::io(to)(std::io::Error::other("no folder to move")))?;
    if to.exists() {
        std::fs::remove_dir_all(to).map_err(Error::io(to))?;
    }
    std::fs::rename(&from, to).map_err(Error::io(to))?;
    *slot = Some(to.to_path_buf());
    Ok(())
}

/// Removes the run's temporary folder, if any.
pub(crate) fn remove_scratch() {
    if let Ok(mut slot) = SCRATCH.lock()
        && let Some(path) = slot.take()
    {
        let _ = std::fs::remove_dir_all(path);
    }
}

/// Keeps the run's temporary folder: it is part of the output now.
pub(crate) fn keep_scratch() {
    if let Ok(mut slot) = SCRATCH.lock() {
        *slot = None;
    }
}

/// A signal stops at once and leaves no partial output: a run writes
/// nothing until it is done, and a write or temporary folder under way is
/// removed — again until it is gone, since the run's threads may still be
/// creating files in it.
pub(crate) fn remove_on_interrupt() {
    let _ = ctrlc::set_handler(|| {
        // Held until exit: no write starts or finishes meanwhile.
        let (partial_slot, scratch_slot) = (PARTIAL.lock(), SCRATCH.lock());
        let partial = partial_slot
            .as_ref()
            .map(|p| (**p).clone())
            .unwrap_or_default();
        for path in &partial {
            let _ = std::fs::remove_file(path);
        }
        if let Some(path) = scratch_slot.as_ref().ok().and_then(|p| (**p).clone()) {
            for _ in 0..1000 {
                if std::fs::remove_dir_all(&path).is_ok() || !path.exists() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
        match partial.is_empty() && FINISHED.load(std::sync::atomic::Ordering::SeqCst) {
            true => eprintln!("colorsmooth: interrupted; the output was already written"),
            false => eprintln!("colorsmooth: interrupted; no output written"),
        }
        std::process::exit(130);
    });
}

/// Raises the soft limit on open files towards the hard one so that
/// `needed` descriptors fit (a set of files holds its inputs and its
/// outputs open at once, beside the buckets); a limit it cannot raise is
/// left, and the open that fails names its file.
pub(crate) fn allow_open_files(needed: u64) {
    #[cfg(unix)]
    {
        use nix::sys::resource::{Resource, getrlimit, setrlimit};
        if let Ok((soft, hard)) = getrlimit(Resource::RLIMIT_NOFILE)
            && soft < needed
        {
            let _ = setrlimit(Resource::RLIMIT_NOFILE, needed.min(hard), hard);
        }
    }
    #[cfg(not(unix))]
    let _ = needed;
}

/// This run's tag in temporary names: `HOST-PID`.
pub(crate) fn run_tag() -> String {
    format!("{}-{}", host(), std::process::id())
}

/// The host's name, as a file name may hold it.
fn host() -> String {
    #[cfg(unix)]
    let name = nix::unistd::gethostname()
        .ok()
        .map(|h| h.to_string_lossy().into_owned());
    #[cfg(not(unix))]
    let name = std::env::var("COMPUTERNAME").ok();
    let name = name
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| "host".into());
    name.chars()
        .map(
            |c| match c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                true => c,
                false => '_',
            },
        )
        .collect()
}

/// True unless process `pid` of this host is known to have ended.
fn is_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = i32::try_from(pid) else {
            return true;
        };
        let probe = nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid), None);
        probe != Err(nix::errno::Errno::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// The markers of this tool's temporary names; each is followed by
/// `HOST-PID`.
const TEMPORARY_MARKERS: [&str; 3] = [".partial-", ".colorsmooth-tiles-", ".colorsmooth-merge-"];

/// Removes from `folder` the temporary files and folders of runs of this
/// host that have ended (killed before they could clean up), saying so.
pub(crate) fn remove_dead_leftovers(folder: &Path) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let host = host();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let tag = TEMPORARY_MARKERS
            .iter()
            .find_map(|m| name.starts_with('.').then(|| name.rsplit_once(m)).flatten());
        let Some((host_of, pid)) = tag.and_then(|(_, tag)| tag.rsplit_once('-')) else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if host_of != host || pid == std::process::id() || is_alive(pid) {
            continue;
        }
        let path = entry.path();
        let removed = match path.is_dir() {
            true => std::fs::remove_dir_all(&path),
            false => std::fs::remove_file(&path),
        };
        if removed.is_ok() {
            eprintln!(
                "colorsmooth: removed {}, left by run {pid} that ended without cleaning up",
                path.display()
            );
        }
    }
}

/// The output being written: a file whose I/O errors name its path (a
/// full disk in a write pass says where).
pub(crate) struct OutputFile {
    file: std::fs::File,
    path: PathBuf,
}

impl OutputFile {
    fn named(&self, e: std::io::Error) -> std::io::Error {
        std::io::Error::new(e.kind(), format!("{}: {e}", self.path.display()))
    }
}

impl std::io::Read for OutputFile {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.file.read(buf).map_err(|e| self.named(e))
    }
}

impl std::io::Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf).map_err(|e| self.named(e))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush().map_err(|e| self.named(e))
    }
}

impl std::io::Seek for OutputFile {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(to).map_err(|e| self.named(e))
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically_then(path, bytes, || {})
}

/// [`write_atomically`], calling `renamed` right after the rename, before
/// a signal can act: what makes other files part of the output with it.
pub(crate) fn write_atomically_then(
    path: &Path,
    bytes: &[u8],
    renamed: impl FnOnce(),
) -> Result<()> {
    write_and_rename(
        path,
        |file| std::io::Write::write_all(file, bytes).map_err(Error::io(path)),
        renamed,
    )
}

/// Has `write` fill a temporary file beside `path` (open for reading too),
/// then renames it over `path`; on an error or a signal the temporary file
/// is removed. The folder must exist, as for any output.
pub(crate) fn write_file_atomically(
    path: &Path,
    write: impl FnOnce(&mut OutputFile) -> Result<()>,
) -> Result<()> {
    write_and_rename(path, write, || {})
}

fn write_and_rename(
    path: &Path,
    write: impl FnOnce(&mut OutputFile) -> Result<()>,
    renamed: impl FnOnce(),
) -> Result<()> {
    write_all_and_rename(
        std::slice::from_ref(&path.to_path_buf()),
        |files| write(&mut files[0]),
        renamed,
    )
}

/// [`write_file_atomically`] for several outputs written together (a set
/// of files, each smoothed into its own): every temporary file is renamed
/// into place once `write` has filled them all, none if it fails.
pub(crate) fn write_files_atomically(
    paths: &[PathBuf],
    write: impl FnOnce(&mut [OutputFile]) -> Result<()>,
) -> Result<()> {
    write_all_and_rename(paths, write, || {})
}

fn write_all_and_rename(
    paths: &[PathBuf],
    write: impl FnOnce(&mut [OutputFile]) -> Result<()>,
    renamed: impl FnOnce(),
) -> Result<()> {
    let mut temporary = Vec::new();
    for path in paths {
        let name = (path.file_name())
            .ok_or_else(|| Error::io(path)(std::io::Error::other("not a file name")))?;
        remove_dead_leftovers(&folder_of(path));
        temporary.push(path.with_file_name(format!(
            ".{}.partial-{}",
            name.to_string_lossy(),
            run_tag()
        )));
    }
    let options = std::fs::File::options()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .clone();
    // Registered before each is created: a signal removes what exists.
    let opened: Result<Vec<OutputFile>> = match PARTIAL.lock() {
        Ok(mut slot) => (temporary.iter().zip(paths))
            .map(|(tmp, path)| {
                slot.push(tmp.clone());
                let file = options.open(tmp).map_err(Error::io(path))?;
                Ok(OutputFile {
                    file,
                    path: tmp.clone(),
                })
            })
            .collect(),
        Err(_) => Err(Error::io(&paths[0])(std::io::Error::other("lock"))),
    };
    let written = opened.and_then(|mut files| {
        write(&mut files)?;
        drop(files);
        hold_before_rename();
        let mut held = PARTIAL.lock();
        for (tmp, path) in temporary.iter().zip(paths) {
            std::fs::rename(tmp, path).map_err(Error::io(path))?;
        }
        if let Ok(slot) = &mut held {
            slot.clear(); // the outputs are finished: a signal leaves them
        }
        FINISHED.store(true, std::sync::atomic::Ordering::SeqCst);
        renamed();
        Ok(())
    });
    remove_partials(&temporary, written)
}

/// Forgets the temporary files `temporary`, removing those left when
/// `written` failed; gives `written`.
fn remove_partials(temporary: &[PathBuf], written: Result<()>) -> Result<()> {
    if let Ok(mut slot) = PARTIAL.lock() {
        slot.clear();
        if written.is_err() {
            for tmp in temporary {
                let _ = std::fs::remove_file(tmp);
            }
        }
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
