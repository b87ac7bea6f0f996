//! One run at a time per experiment: an OS advisory lock (`flock` on Unix, `LockFileEx` on
//! Windows, through `std::fs::File::try_lock`) on `run.lock` in the cache folder, held for
//! the run's life and released by the OS when the process ends, however it ends. There is
//! no stale lock to detect or take over. The file's text (the holder's pid) is only there
//! to name the holder in messages.

use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::Path;
use std::time::{Duration, Instant};

use super::error::PipelineError;
use super::interrupt;

pub struct RunLock {
    _file: File,
}

/// What to do when another run holds the lock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// Fail at once with `PipelineError::Locked`.
    No,
    /// Wait until it is free, or fail after this long (`None`: as long as it takes).
    Up(Option<Duration>),
}

impl RunLock {
    /// Takes the lock at `path`. `on_wait` is called once, with a description of the
    /// holder, if the lock is held and `wait` says to wait. A signal ends the wait.
    pub fn acquire(path: &Path, wait: Wait, on_wait: impl FnOnce(&str)) -> Result<RunLock, PipelineError> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(PipelineError::io(parent, "create the cache folder"))?;
        }
        let mut file = File::options().read(true).write(true).create(true).truncate(false).open(path).map_err(PipelineError::io(path, "open the run lock"))?;
        let start = Instant::now();
        let mut on_wait = Some(on_wait);
        loop {
            match file.try_lock() {
                Ok(()) => break,
                Err(TryLockError::WouldBlock) => {}
                Err(TryLockError::Error(e)) => {
                    return Err(PipelineError::io(path, "lock the run lock")(e));
                }
            }
            let locked = || PipelineError::Locked { path: path.to_path_buf(), holder: holder(path) };
            match wait {
                Wait::No => return Err(locked()),
                Wait::Up(Some(limit)) if start.elapsed() >= limit => return Err(locked()),
                Wait::Up(_) => {}
            }
            if let Some(tell) = on_wait.take() {
                tell(&holder(path));
            }
            interrupt::check()?;
            // Polled rather than a blocking `lock()`, so that Ctrl-C ends the wait.
            std::thread::sleep(Duration::from_millis(50));
        }
        // Informational only: the lock is what excludes, not this text.
        let _ = file.set_len(0).and_then(|()| file.rewind()).and_then(|()| write!(file, "pid {}", std::process::id()));
        let _ = file.flush();
        Ok(RunLock { _file: file })
    }
}

/// Who holds the lock at `path`, as its text says (a separate handle: reading does not
/// need the lock on Unix; where it does, the holder is unknown).
fn holder(path: &Path) -> String {
    let mut text = String::new();
    let read = File::open(path).and_then(|mut f| f.read_to_string(&mut text));
    match read {
        Ok(_) if text.starts_with("pid ") => format!("held by {}", text.trim()),
        _ => "held by another process".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_taker_is_refused_or_waits_and_the_lock_dies_with_its_holder() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cache").join("run.lock");
        let first = RunLock::acquire(&path, Wait::No, |_| {}).unwrap();
        match RunLock::acquire(&path, Wait::No, |_| panic!("told to wait with --no-wait")) {
            Err(PipelineError::Locked { holder, .. }) => {
                assert_eq!(holder, format!("held by pid {}", std::process::id()))
            }
            other => panic!("expected Locked, got {:?}", other.map(|_| ())),
        }
        let mut told = None;
        let second = RunLock::acquire(&path, Wait::Up(Some(Duration::from_millis(120))), |h| told = Some(h.to_string()));
        assert!(matches!(second, Err(PipelineError::Locked { .. })));
        assert!(told.is_some_and(|h| h.contains("pid")));
        // Dropping (or the process dying) releases it; a file left behind is no obstacle.
        drop(first);
        assert!(path.exists());
        let again = RunLock::acquire(&path, Wait::No, |_| {});
        assert!(again.is_ok());
    }

    #[test]
    fn a_waiting_taker_gets_the_lock_when_it_is_released() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.lock");
        let first = RunLock::acquire(&path, Wait::No, |_| {}).unwrap();
        let release = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(150));
            drop(first);
        });
        let mut waited = false;
        let second = RunLock::acquire(&path, Wait::Up(None), |_| waited = true);
        release.join().unwrap();
        assert!(second.is_ok() && waited);
    }
}
