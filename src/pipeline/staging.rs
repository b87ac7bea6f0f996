//! Atomic output: a report is written into a hidden sibling folder and swapped into place
//! only when complete, so a failed, interrupted or killed run leaves a complete report,
//! the previous one or the new one, never a mix.
//!
//! - On Linux the two folders are exchanged with one `renameat2(RENAME_EXCHANGE)`: there is
//!   no moment without a report at the final path.
//! - Elsewhere (or on a file system without the exchange) the previous report is first
//!   renamed to `.<name>.old-<pid>`, then the new one renamed into place. A process killed
//!   between the two leaves the previous report beside the final path; the next `begin`
//!   renames it back before anything else.
//! - Each staging folder `.<name>.tmp-<pid>` has a lock file `.<name>.tmp-<pid>.lock` beside
//!   it, held (OS advisory lock) by its writer until it is done and released by the OS if
//!   the writer dies. Left-overs are cleaned up only when their lock is free, so a live
//!   writer's folders are never touched; a folder that may be the only copy of a report
//!   (`.old-` with no report at the final path) is restored, never deleted.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::error::PipelineError;
use super::interrupt;

pub struct StagedDir {
    final_dir: PathBuf,
    tmp_dir: PathBuf,
    committed: bool,
    lock_path: PathBuf,
    /// Held from `begin` to drop: tells other writers this staging folder is live.
    _lock: File,
    /// Dropped after the folder is removed: a signal then ends the process.
    _interrupt: interrupt::StagingGuard,
}

/// The files of an output folder, made in memory: paths relative to the folder, with `/`.
#[derive(Debug, Default)]
pub struct Files(Vec<(String, Vec<u8>)>);

impl Files {
    pub fn put(&mut self, relative: &str, bytes: impl AsRef<[u8]>) {
        self.0.push((relative.to_string(), bytes.as_ref().to_vec()));
    }

    /// Moves `other`'s files after these.
    pub fn append(&mut self, mut other: Files) {
        self.0.append(&mut other.0);
    }

    /// The bytes of one file, if it is among these.
    pub fn get(&self, relative: &str) -> Option<&[u8]> {
        self.0.iter().find(|(path, _)| path == relative).map(|(_, bytes)| bytes.as_slice())
    }

    /// The files in the order they were put: relative path and bytes.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &[u8])> {
        self.0.iter().map(|(path, bytes)| (path.as_str(), bytes.as_slice()))
    }

    /// Whether `dir` holds these files byte for byte and nothing else but the `derived`
    /// files (made from these, e.g. a PDF printed from the HTML), which must be there too.
    pub fn match_folder(&self, dir: &Path, derived: &[&str]) -> bool {
        let mut found = Vec::new();
        if !list_files(dir, "", &mut found) {
            return false;
        }
        found.sort();
        let mut expected: Vec<&str> = self.0.iter().map(|(path, _)| path.as_str()).chain(derived.iter().copied()).collect();
        expected.sort_unstable();
        found == expected && self.0.iter().all(|(path, bytes)| std::fs::read(dir.join(path)).is_ok_and(|there| there == *bytes))
    }
}

/// Every file under `dir` (relative paths with `/`, in no particular order); `None` if a
/// folder cannot be read.
pub fn list_folder(dir: &Path) -> Option<Vec<String>> {
    let mut found = Vec::new();
    list_files(dir, "", &mut found).then_some(found)
}

/// Every file under `dir` (relative paths with `/`); false if a folder cannot be read.
fn list_files(dir: &Path, prefix: &str, out: &mut Vec<String>) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else { return false };
    for entry in entries {
        let Ok(entry) = entry else { return false };
        let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
        match entry.file_type() {
            Ok(kind) if kind.is_dir() => {
                if !list_files(&entry.path(), &format!("{name}/"), out) {
                    return false;
                }
            }
            Ok(_) => out.push(name),
            Err(_) => return false,
        }
    }
    true
}

fn name_of(dir: &Path) -> String {
    dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "report".into())
}

fn sibling(dir: &Path, tag: &str) -> PathBuf {
    dir.with_file_name(format!(".{}.{tag}-{}", name_of(dir), std::process::id()))
}

fn parent_of(dir: &Path) -> &Path {
    dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

impl StagedDir {
    /// Starts a staged folder that will become `final_dir`. Waits for any other writer of
    /// the same folder, restores a report that a killed run left moved aside, and removes
    /// the staging folders of dead runs.
    pub fn begin(final_dir: &Path) -> Result<StagedDir, PipelineError> {
        let guard = interrupt::StagingGuard::enter()?;
        let parent = parent_of(final_dir);
        std::fs::create_dir_all(parent).map_err(PipelineError::io(parent, "create the output folder"))?;
        let tmp_dir = sibling(final_dir, "tmp");
        let lock_path = lock_of(&tmp_dir);
        let lock = File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(PipelineError::io(&lock_path, "create the staging lock"))?;
        lock.try_lock().map_err(|e| match e {
            std::fs::TryLockError::WouldBlock => {
                PipelineError::io(&lock_path, "lock the staging folder")(std::io::Error::other("this process is already writing this folder"))
            }
            std::fs::TryLockError::Error(e) => PipelineError::io(&lock_path, "lock the staging folder")(e),
        })?;
        recover(parent, final_dir)?;
        std::fs::create_dir_all(&tmp_dir).map_err(PipelineError::io(&tmp_dir, "create the staging folder"))?;
        Ok(StagedDir { final_dir: final_dir.to_path_buf(), tmp_dir, committed: false, lock_path, _lock: lock, _interrupt: guard })
    }

    pub fn path(&self) -> &Path {
        &self.tmp_dir
    }

    /// Writes `bytes` at `relative` inside the staged folder.
    pub fn write(&self, relative: &str, bytes: &[u8]) -> Result<(), PipelineError> {
        interrupt::check()?;
        let path = self.tmp_dir.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(PipelineError::io(parent, "create a folder"))?;
        }
        let mut file = File::create(&path).map_err(PipelineError::io(&path, "write"))?;
        file.write_all(bytes).map_err(PipelineError::io(&path, "write"))?;
        start_writeback(&file);
        Ok(())
    }

    pub fn write_files(&self, files: &Files) -> Result<(), PipelineError> {
        files.0.iter().try_for_each(|(relative, bytes)| self.write(relative, bytes))
    }

    /// Replaces `final_dir` by the staged folder. Everything staged is flushed to disk first,
    /// so a power cut after the swap cannot leave a report of empty files.
    pub fn commit(mut self) -> Result<(), PipelineError> {
        hook::point("commit");
        interrupt::check()?;
        sync_tree(&self.tmp_dir)?;
        let parent = parent_of(&self.final_dir).to_path_buf();
        sync_dir(&parent)?;
        hook::point("before-swap");
        if !self.final_dir.exists() {
            std::fs::rename(&self.tmp_dir, &self.final_dir).map_err(PipelineError::io(&self.final_dir, "move the new report into place"))?;
            self.committed = true;
            return sync_dir(&parent);
        }
        if exchange(&self.tmp_dir, &self.final_dir)? {
            // The previous report is now at the staging path.
            self.committed = true;
            sync_dir(&parent)?;
            hook::point("after-swap");
            let _ = std::fs::remove_dir_all(&self.tmp_dir);
            return Ok(());
        }
        let old = sibling(&self.final_dir, "old");
        std::fs::rename(&self.final_dir, &old).map_err(PipelineError::io(&self.final_dir, "move the previous report aside"))?;
        hook::point("after-aside");
        if let Err(e) = std::fs::rename(&self.tmp_dir, &self.final_dir) {
            let _ = std::fs::rename(&old, &self.final_dir);
            return Err(PipelineError::io(&self.final_dir, "move the new report into place")(e));
        }
        self.committed = true;
        sync_dir(&parent)?;
        hook::point("after-swap");
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp_dir);
        }
        // Removed while still locked: a cleaner that opened it meanwhile finds nothing to do.
        let _ = std::fs::remove_file(&self.lock_path);
    }
}

fn lock_of(staging: &Path) -> PathBuf {
    let mut name = staging.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

/// Whether the writer of `.<name>.tmp-<pid>` (and `.old-<pid>`) is still at work: its lock
/// file exists and is locked. Our own pid counts as dead: our lock is the one just taken,
/// any folder with our pid is from an earlier process that had the same pid.
fn writer_alive(parent: &Path, prefix: &str, pid: &str) -> bool {
    if pid == std::process::id().to_string() {
        return false;
    }
    let Ok(file) = File::open(parent.join(format!("{prefix}tmp-{pid}.lock"))) else {
        return false;
    };
    matches!(file.try_lock_shared(), Err(std::fs::TryLockError::WouldBlock))
}

/// What dead writers of `final_dir` left beside it, removed (or, for a report moved aside,
/// restored): for a run that finds the report up to date and so stages nothing.
pub fn remove_abandoned(final_dir: &Path) -> Result<(), PipelineError> {
    recover(parent_of(final_dir), final_dir)
}

/// Before a new staging folder is made: a report moved aside by a run killed in the middle
/// of the fallback swap goes back to the final path (or is deleted when a newer complete
/// report is there); the staging folders and lock files of dead writers are removed.
fn recover(parent: &Path, final_dir: &Path) -> Result<(), PipelineError> {
    let prefix = format!(".{}.", name_of(final_dir));
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    let mut old = Vec::new();
    let mut tmp = Vec::new();
    let mut locks = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file_name.strip_prefix(&prefix) else {
            continue;
        };
        let (kind, pid) = rest.split_once('-').unwrap_or((rest, ""));
        let (pid, is_lock) = match pid.strip_suffix(".lock") {
            Some(pid) => (pid, true),
            None => (pid, false),
        };
        if pid.is_empty() || writer_alive(parent, &prefix, pid) {
            continue;
        }
        match (kind, is_lock) {
            ("old", false) => old.push(entry.path()),
            ("tmp", false) => tmp.push(entry.path()),
            ("tmp", true) if pid != std::process::id().to_string() => locks.push(entry.path()),
            _ => {}
        }
    }
    old.sort();
    for aside in old {
        if final_dir.exists() {
            // A complete report is in place (only a complete folder is ever renamed there),
            // so this one is a superseded copy.
            let _ = std::fs::remove_dir_all(&aside);
        } else {
            std::fs::rename(&aside, final_dir).map_err(PipelineError::io(&aside, "restore the previous report"))?;
            sync_dir(parent)?;
        }
    }
    // A staging folder is never the only copy of a report: before a swap it is unfinished,
    // after an exchange the final path holds the newer complete report.
    for staging in tmp {
        std::fs::remove_dir_all(&staging).map_err(PipelineError::io(&staging, "remove a stale staging folder"))?;
    }
    for lock in locks {
        let _ = std::fs::remove_file(lock);
    }
    Ok(())
}

/// Swaps the two folders atomically. `Ok(false)` when this OS or file system cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> Result<bool, PipelineError> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;

    if hook::no_exchange() {
        return Ok(false);
    }
    let c = |p: &Path| CString::new(p.as_os_str().as_bytes()).map_err(|_| PipelineError::io(p, "name a folder")(std::io::ErrorKind::InvalidInput.into()));
    let (ca, cb) = (c(a)?, c(b)?);
    const RENAME_EXCHANGE: libc::c_uint = 1 << 1;
    // SAFETY: both paths are NUL-terminated strings that outlive the call; the syscall only
    // reads them. Called directly (not through glibc's wrapper) so that it works on any libc.
    let rc = unsafe { libc::syscall(libc::SYS_renameat2, libc::AT_FDCWD, ca.as_ptr(), libc::AT_FDCWD, cb.as_ptr(), RENAME_EXCHANGE) };
    if rc == 0 {
        return Ok(true);
    }
    let error = std::io::Error::last_os_error();
    match error.raw_os_error() {
        // No such syscall (old kernel) or a file system that cannot exchange.
        Some(libc::ENOSYS) | Some(libc::EINVAL) | Some(libc::ENOTSUP) => Ok(false),
        _ => Err(PipelineError::io(b, "exchange the new report with the previous one")(error)),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> Result<bool, PipelineError> {
    Ok(false)
}

/// Asks the kernel to start writing a file's pages to disk now, without waiting: the
/// commit's fsyncs then wait on writes already under way instead of starting each in turn
/// and waiting for it. Best effort; Linux only.
fn start_writeback(file: &File) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: the descriptor is open for the call's length; the call only schedules I/O.
        unsafe {
            libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = file;
}

/// fsync every file and folder under `dir`, the files and sub-folders at once on a few
/// threads: the file system then commits their journal entries together rather than one
/// after another, which under a busy disk is most of the commit's time. The threads wait on
/// the disk, not the processor, so they are not the run's workers.
fn sync_tree(dir: &Path) -> Result<(), PipelineError> {
    let mut files = Vec::new();
    let mut dirs = Vec::new();
    list_tree(dir, &mut files, &mut dirs)?;
    const SYNCING_THREADS: usize = 8;
    let next = std::sync::atomic::AtomicUsize::new(0);
    let all: Vec<(&PathBuf, bool)> = files.iter().map(|f| (f, true)).chain(dirs.iter().map(|d| (d, false))).collect();
    let failures: Vec<(usize, PipelineError)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..SYNCING_THREADS.min(all.len()))
            .map(|_| {
                scope.spawn(|| {
                    let mut failed = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(path, is_file)) = all.get(k) else { return failed };
                        let synced = if is_file { sync_file(path) } else { sync_dir(path) };
                        if let Err(e) = synced {
                            failed.push((k, e));
                        }
                    }
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().unwrap_or_default()).collect()
    });
    // The first in listing order, whichever thread met it.
    if let Some((_, error)) = failures.into_iter().min_by_key(|(k, _)| *k) {
        return Err(error);
    }
    sync_dir(dir)
}

/// The files and sub-folders under `dir`, in listing order.
fn list_tree(dir: &Path, files: &mut Vec<PathBuf>, dirs: &mut Vec<PathBuf>) -> Result<(), PipelineError> {
    let entries = std::fs::read_dir(dir).map_err(PipelineError::io(dir, "list the staging folder"))?;
    for entry in entries {
        let entry = entry.map_err(PipelineError::io(dir, "list the staging folder"))?;
        let path = entry.path();
        let kind = entry.file_type().map_err(PipelineError::io(&path, "inspect"))?;
        if kind.is_dir() {
            list_tree(&path, files, dirs)?;
            dirs.push(path);
        } else if kind.is_file() {
            files.push(path);
        }
    }
    Ok(())
}

fn sync_file(path: &Path) -> Result<(), PipelineError> {
    // Writable handle: Windows cannot flush a file opened read-only.
    let file = File::options().write(cfg!(windows)).read(true).open(path).map_err(PipelineError::io(path, "open for fsync"))?;
    file.sync_all().map_err(PipelineError::io(path, "fsync"))
}

/// fsync a folder, so the names in it (renames, new files) are on disk. Unix only: other
/// OSes cannot open a folder as a file, and flush its entries with the files.
fn sync_dir(dir: &Path) -> Result<(), PipelineError> {
    if cfg!(unix) {
        let handle = File::open(dir).map_err(PipelineError::io(dir, "open for fsync"))?;
        handle.sync_all().map_err(PipelineError::io(dir, "fsync"))?;
    }
    Ok(())
}

/// Fault injection for the crash tests (tests/robust.rs), in debug builds only; release
/// builds compile these to nothing.
///
/// - `REGPIPE_TEST_KILL_AT=<point>` sends SIGKILL to this process at that point of the swap:
///   `commit` (its start), `before-swap`, `after-aside` (fallback only) or `after-swap`.
/// - `REGPIPE_TEST_PAUSE_AT=<point>` waits there until a signal asks the run to stop (at
///   most a minute); `REGPIPE_TEST_STALL_AT=<point>` waits a minute whatever happens.
/// - `REGPIPE_TEST_NO_EXCHANGE=1` takes the fallback swap even where the exchange works.
mod hook {
    #[cfg(all(debug_assertions, unix))]
    pub fn point(name: &str) {
        let at = |var: &str| std::env::var(var).is_ok_and(|v| v == name);
        if at("REGPIPE_TEST_KILL_AT") {
            // SAFETY: kill(2) on our own pid with a constant signal has no memory effects.
            unsafe {
                libc::kill(libc::getpid(), libc::SIGKILL);
            }
        }
        let (pause, stall) = (at("REGPIPE_TEST_PAUSE_AT"), at("REGPIPE_TEST_STALL_AT"));
        let start = std::time::Instant::now();
        while (pause || stall) && start.elapsed() < std::time::Duration::from_secs(60) && !(pause && super::interrupt::requested().is_some()) {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }

    #[cfg(not(all(debug_assertions, unix)))]
    pub fn point(_name: &str) {}

    #[cfg(debug_assertions)]
    pub fn no_exchange() -> bool {
        std::env::var_os("REGPIPE_TEST_NO_EXCHANGE").is_some()
    }

    #[cfg(not(debug_assertions))]
    pub fn no_exchange() -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn commit_replaces_and_abandoning_keeps_the_previous() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("reports").join("x");
        let s = StagedDir::begin(&target).unwrap();
        s.write("a/b.txt", b"one").unwrap();
        s.commit().unwrap();
        assert_eq!(std::fs::read(target.join("a/b.txt")).unwrap(), b"one");

        let s = StagedDir::begin(&target).unwrap();
        s.write("a/b.txt", b"two").unwrap();
        drop(s); // a failed run
        assert_eq!(std::fs::read(target.join("a/b.txt")).unwrap(), b"one");
        assert_eq!(names(&dir.path().join("reports")), vec!["x"]);

        let s = StagedDir::begin(&target).unwrap();
        s.write("c.txt", b"three").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&target), vec!["c.txt"], "a mix of the old and the new report");
        assert_eq!(names(&dir.path().join("reports")), vec!["x"]);
    }

    #[test]
    fn a_report_moved_aside_by_a_killed_run_is_restored_and_never_deleted() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("x");
        // Killed between the two renames of the fallback: only `.x.old-<pid>` is a report,
        // beside an unfinished staging folder.
        let aside = dir.path().join(".x.old-4294967294");
        std::fs::create_dir_all(&aside).unwrap();
        std::fs::write(aside.join("index.html"), b"previous").unwrap();
        std::fs::create_dir_all(dir.path().join(".x.tmp-4294967294")).unwrap();
        let s = StagedDir::begin(&target).unwrap();
        assert_eq!(std::fs::read(target.join("index.html")).unwrap(), b"previous");
        drop(s);
        assert_eq!(names(dir.path()), vec!["x"]);

        // A superseded copy beside a complete report is removed.
        std::fs::create_dir_all(&aside).unwrap();
        std::fs::write(aside.join("index.html"), b"older").unwrap();
        drop(StagedDir::begin(&target).unwrap());
        assert_eq!(std::fs::read(target.join("index.html")).unwrap(), b"previous");
        assert_eq!(names(dir.path()), vec!["x"]);
    }

    #[test]
    fn a_live_writers_folders_are_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("x");
        // Another live writer: its lock file is locked.
        let other = dir.path().join(".x.tmp-4294967293");
        std::fs::create_dir_all(&other).unwrap();
        let lock = File::create(lock_of(&other)).unwrap();
        lock.lock().unwrap();
        drop(StagedDir::begin(&target).unwrap());
        assert!(other.is_dir(), "a live writer's staging folder was removed");
        drop(lock);
        drop(StagedDir::begin(&target).unwrap());
        assert_eq!(names(dir.path()), Vec::<String>::new());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn the_exchange_swaps_two_folders() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir(&a).unwrap();
        std::fs::create_dir(&b).unwrap();
        std::fs::write(a.join("f"), b"a").unwrap();
        std::fs::write(b.join("f"), b"b").unwrap();
        assert!(exchange(&a, &b).unwrap());
        assert_eq!(std::fs::read(a.join("f")).unwrap(), b"b");
        assert_eq!(std::fs::read(b.join("f")).unwrap(), b"a");
    }
}
