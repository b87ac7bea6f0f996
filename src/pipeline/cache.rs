//! The node cache (`.regpipe-cache/` beside the experiment file). Each entry is one file:
//! a header line (regpipe version, node key, SHA-256 and length of the payload) and the
//! JSON payload. An entry that does not verify is a miss, never trusted.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::dag::NodeRecord;
use super::error::PipelineError;
use super::hash::{VERSION, build_id, hex};
use super::lock::RunLock;
use sha2::{Digest, Sha256};

#[derive(Serialize, serde::Deserialize)]
struct Header {
    regpipe: String,
    /// The build that wrote the entry (`build_id`).
    build: String,
    key: String,
    sha256: String,
    len: usize,
}

/// What `load` found.
pub enum Lookup<T> {
    Hit(T),
    Miss,
    /// An entry exists but failed verification (truncated, edited, other version).
    Corrupt(String),
}

pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    pub fn new(dir: PathBuf) -> Self {
        Cache { dir }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file name of an entry, in `dir()`.
    pub fn entry_name(&self, node_id: &str, key: &str) -> String {
        let safe: String = node_id.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
        format!("{safe}-{}.json", &key[..key.len().min(32)])
    }

    fn entry_path(&self, node_id: &str, key: &str) -> PathBuf {
        self.dir.join(self.entry_name(node_id, key))
    }

    fn record_path(&self, node_id: &str) -> PathBuf {
        self.entry_path(node_id, "last").with_extension("record.json")
    }

    /// What `node_id` was last computed from, if it ever was.
    pub fn last_record(&self, node_id: &str) -> Option<NodeRecord> {
        let bytes = std::fs::read(self.record_path(node_id)).ok()?;
        serde_json::from_slice(&bytes).ok()
    }

    pub fn store_record(&self, node_id: &str, record: &NodeRecord) -> Result<(), PipelineError> {
        let bytes = serde_json::to_vec_pretty(record).map_err(|e| PipelineError::Serialise { node: node_id.into(), message: e.to_string() })?;
        let path = self.record_path(node_id);
        let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
        std::fs::write(&tmp, bytes).map_err(PipelineError::io(&tmp, "write a cache record"))?;
        std::fs::rename(&tmp, &path).map_err(PipelineError::io(&path, "move a cache record into place"))
    }

    /// Removes the temporary files (`*.tmp-<pid>`) of writers that were killed before they
    /// could move their entry into place. Only a holder of the run lock may call it: then no
    /// other writer is at work. Returns how many were removed.
    pub fn remove_abandoned(&self, _held: &RunLock) -> usize {
        let Ok(entries) = std::fs::read_dir(&self.dir) else { return 0 };
        let abandoned = entries.filter_map(Result::ok).map(|e| e.path()).filter(|path| {
            let extension = path.extension().and_then(|e| e.to_str()).unwrap_or_default();
            extension.strip_prefix("tmp-").is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
        });
        abandoned.filter(|path| std::fs::remove_file(path).is_ok()).count()
    }

    /// Whether a verified entry of this build exists for `key`.
    pub fn contains(&self, node_id: &str, key: &str) -> bool {
        matches!(self.load::<serde::de::IgnoredAny>(node_id, key), Lookup::Hit(_))
    }

    pub fn load<T: DeserializeOwned>(&self, node_id: &str, key: &str) -> Lookup<T> {
        let path = self.entry_path(node_id, key);
        let Ok(bytes) = std::fs::read(&path) else { return Lookup::Miss };
        match verify(&bytes, key) {
            Ok(None) => Lookup::Miss,
            Ok(Some(payload)) => match serde_json::from_slice(payload) {
                Ok(value) => Lookup::Hit(value),
                Err(e) => Lookup::Corrupt(format!("payload does not decode: {e}")),
            },
            Err(reason) => Lookup::Corrupt(reason),
        }
    }

    /// Writes an entry atomically (temporary file, then rename).
    pub fn store<T: Serialize>(&self, node_id: &str, key: &str, value: &T) -> Result<(), PipelineError> {
        let payload = serde_json::to_vec(value).map_err(|e| PipelineError::Serialise { node: node_id.into(), message: e.to_string() })?;
        let header = Header { regpipe: VERSION.into(), build: build_id().into(), key: key.into(), sha256: hex(&Sha256::digest(&payload)), len: payload.len() };
        let mut bytes = serde_json::to_vec(&header).map_err(|e| PipelineError::Serialise { node: node_id.into(), message: e.to_string() })?;
        bytes.push(b'\n');
        bytes.extend_from_slice(&payload);
        std::fs::create_dir_all(&self.dir).map_err(PipelineError::io(&self.dir, "create the cache folder"))?;
        let path = self.entry_path(node_id, key);
        let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
        std::fs::write(&tmp, &bytes).map_err(PipelineError::io(&tmp, "write a cache entry"))?;
        std::fs::rename(&tmp, &path).map_err(PipelineError::io(&path, "move a cache entry into place"))?;
        Ok(())
    }
}

/// The payload of a sound entry; `None` for a sound entry of another build of this
/// version (a plain miss: the code may have changed); an error for anything else.
fn verify<'a>(bytes: &'a [u8], key: &str) -> Result<Option<&'a [u8]>, String> {
    let newline = bytes.iter().position(|&b| b == b'\n').ok_or("no header line")?;
    let header: Header = serde_json::from_slice(&bytes[..newline]).map_err(|_| "unreadable header".to_string())?;
    let payload = &bytes[newline + 1..];
    if header.regpipe != VERSION {
        return Err(format!("written by regpipe {}, this is {VERSION}", header.regpipe));
    }
    if header.key != key {
        return Err("key mismatch".into());
    }
    if header.len != payload.len() {
        return Err(format!("truncated: {} of {} bytes", payload.len(), header.len));
    }
    if hex(&Sha256::digest(payload)) != header.sha256 {
        return Err("checksum mismatch".into());
    }
    Ok((header.build == build_id()).then_some(payload))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_temporaries_of_killed_writers_are_removed_under_the_lock() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path().to_path_buf());
        cache.store("table1", "abc", &1).unwrap();
        for name in ["table1-abc.tmp-4242", "table2-last.record.tmp-17"] {
            std::fs::write(dir.path().join(name), b"half").unwrap();
        }
        std::fs::write(dir.path().join("notes.tmp-old"), b"kept").unwrap();
        let lock = RunLock::acquire(&dir.path().join("run.lock"), super::super::lock::Wait::No, |_| {}).unwrap();
        assert_eq!(cache.remove_abandoned(&lock), 2);
        let mut left: Vec<String> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        left.sort();
        assert_eq!(left, ["notes.tmp-old", "run.lock", "table1-abc.json"]);
        assert!(matches!(cache.load::<i32>("table1", "abc"), Lookup::Hit(1)));
    }

    #[test]
    fn round_trip_and_corruption_is_detected() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path().to_path_buf());
        cache.store("table:1", "abc123", &vec![1.5, 2.5]).unwrap();
        assert!(matches!(cache.load::<Vec<f64>>("table:1", "abc123"), Lookup::Hit(v) if v == vec![1.5, 2.5]));
        assert!(matches!(cache.load::<Vec<f64>>("table:1", "other"), Lookup::Miss));

        let path = cache.entry_path("table:1", "abc123");
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 2]).unwrap();
        assert!(matches!(cache.load::<Vec<f64>>("table:1", "abc123"), Lookup::Corrupt(r) if r.contains("truncated")));

        let other_build = String::from_utf8(bytes.clone()).unwrap().replacen(build_id(), "0.1.0+another-binary", 1);
        std::fs::write(&path, other_build).unwrap();
        assert!(matches!(cache.load::<Vec<f64>>("table:1", "abc123"), Lookup::Miss));
        assert!(!cache.contains("table:1", "abc123"));

        let text = String::from_utf8(bytes).unwrap().replacen(VERSION, "0.0.0-other", 1);
        std::fs::write(&path, text).unwrap();
        assert!(matches!(cache.load::<Vec<f64>>("table:1", "abc123"), Lookup::Corrupt(r) if r.contains("0.0.0-other")));
    }
}
