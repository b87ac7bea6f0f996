//! Atomic output: a report is written into a hidden sibling folder and renamed into place
//! only when complete, so a failed or interrupted run leaves the previous report as it was.

use std::path::{Path, PathBuf};

use super::error::PipelineError;

pub struct StagedDir {
    final_dir: PathBuf,
    tmp_dir: PathBuf,
    committed: bool,
}

fn sibling(dir: &Path, tag: &str) -> PathBuf {
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "report".into());
    dir.with_file_name(format!(".{name}.{tag}-{}", std::process::id()))
}

impl StagedDir {
    /// Starts a staged folder that will become `final_dir`. Left-overs of interrupted runs
    /// (hidden siblings whose process is gone) are removed first.
    pub fn begin(final_dir: &Path) -> Result<StagedDir, PipelineError> {
        let parent = final_dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(PipelineError::io(parent, "create the output folder"))?;
        remove_leftovers(parent, final_dir);
        let tmp_dir = sibling(final_dir, "tmp");
        if tmp_dir.exists() {
            std::fs::remove_dir_all(&tmp_dir).map_err(PipelineError::io(&tmp_dir, "remove a stale staging folder"))?;
        }
        std::fs::create_dir_all(&tmp_dir).map_err(PipelineError::io(&tmp_dir, "create the staging folder"))?;
        Ok(StagedDir { final_dir: final_dir.to_path_buf(), tmp_dir, committed: false })
    }

    pub fn path(&self) -> &Path {
        &self.tmp_dir
    }

    /// Writes `bytes` at `relative` inside the staged folder.
    pub fn write(&self, relative: &str, bytes: &[u8]) -> Result<(), PipelineError> {
        let path = self.tmp_dir.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(PipelineError::io(parent, "create a folder"))?;
        }
        std::fs::write(&path, bytes).map_err(PipelineError::io(&path, "write"))
    }

    /// Replaces `final_dir` by the staged folder.
    pub fn commit(mut self) -> Result<(), PipelineError> {
        let old = sibling(&self.final_dir, "old");
        let had_previous = self.final_dir.exists();
        if had_previous {
            std::fs::rename(&self.final_dir, &old).map_err(PipelineError::io(&self.final_dir, "move the previous report aside"))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp_dir, &self.final_dir) {
            if had_previous {
                let _ = std::fs::rename(&old, &self.final_dir);
            }
            return Err(PipelineError::io(&self.final_dir, "move the new report into place")(e));
        }
        self.committed = true;
        if had_previous {
            let _ = std::fs::remove_dir_all(&old);
        }
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp_dir);
        }
    }
}

fn remove_leftovers(parent: &Path, final_dir: &Path) {
    let Some(name) = final_dir.file_name().map(|n| n.to_string_lossy().into_owned()) else { return };
    let Ok(entries) = std::fs::read_dir(parent) else { return };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file_name.strip_prefix(&format!(".{name}.")) else { continue };
        let pid = rest.rsplit('-').next().unwrap_or("");
        let alive = pid.parse::<u32>().is_ok_and(|p| p == std::process::id() || Path::new(&format!("/proc/{p}")).exists());
        if !alive && (rest.starts_with("tmp-") || rest.starts_with("old-")) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(std::fs::read_dir(dir.path().join("reports")).unwrap().count(), 1);
    }
}
