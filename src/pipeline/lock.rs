//! One run at a time per experiment: a lock file in the cache folder holding the pid of
//! its owner. A second run waits for it (saying so once), then refuses; a lock whose
//! owner is no longer alive is taken over.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::error::PipelineError;

pub struct RunLock {
    path: PathBuf,
}

fn owner_alive(pid: &str) -> bool {
    match pid.trim().parse::<u32>() {
        Ok(pid) if pid == std::process::id() => true,
        Ok(pid) => Path::new(&format!("/proc/{pid}")).exists(),
        Err(_) => false,
    }
}

impl RunLock {
    /// Takes the lock at `path`, waiting up to `wait` for another run to finish.
    /// `on_wait` is called once if the lock is held by a live process.
    pub fn acquire(path: &Path, wait: Duration, mut on_wait: impl FnMut(&str)) -> Result<RunLock, PipelineError> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(PipelineError::io(parent, "create the cache folder"))?;
        }
        let start = Instant::now();
        let mut told = false;
        loop {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(path) {
                Ok(mut file) => {
                    let _ = write!(file, "{}", std::process::id());
                    return Ok(RunLock { path: path.to_path_buf() });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let pid = std::fs::read_to_string(path).unwrap_or_default();
                    if !pid.trim().is_empty() && !owner_alive(&pid) {
                        // The owner died without cleaning up: the lock is stale.
                        let _ = std::fs::remove_file(path);
                        continue;
                    }
                    if start.elapsed() >= wait {
                        return Err(PipelineError::Locked { path: path.to_path_buf(), pid: pid.trim().to_string(), waited_s: wait.as_secs() });
                    }
                    if !told {
                        on_wait(pid.trim());
                        told = true;
                    }
                    std::thread::sleep(Duration::from_millis(50));
                }
                Err(e) => return Err(PipelineError::io(path, "create the run lock")(e)),
            }
        }
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_taker_waits_then_refuses_and_stale_locks_are_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.lock");
        let first = RunLock::acquire(&path, Duration::ZERO, |_| {}).unwrap();
        let mut waited = false;
        let second = RunLock::acquire(&path, Duration::from_millis(120), |_| waited = true);
        assert!(matches!(second, Err(PipelineError::Locked { .. })));
        assert!(waited);
        drop(first);
        assert!(!path.exists());
        std::fs::write(&path, "4294967294").unwrap();
        let taken = RunLock::acquire(&path, Duration::ZERO, |_| {});
        assert!(taken.is_ok());
    }
}
