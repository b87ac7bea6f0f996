//! The stamp of the last run (`.regpipe-cache/<id>/stamp.json`): what a run was asked,
//! what it read and what it left in the report folder, so that the next run can tell it
//! is up to date before loading anything (docs/outputs.md, "The stamp of the last run").
//!
//! A run is up to date when the same build is asked the same thing from the same folder,
//! every input file hashes as it did, the dataset folder lists the same names, the cache
//! entries are where they were and the report folder holds exactly the files the run
//! wrote. An output is hashed only when its size or modification time moved: a file
//! touched but unchanged still matches, a file edited or deleted does not and the full
//! run rewrites the report. Anything unreadable or unexpected is "not up to date", never
//! an error: the full run then decides.
//!
//! The stamp lives beside the cache, never in the report, which depends on the inputs
//! alone (it holds modification times and the build).

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::pipeline::hash::{build_id, hex};
use crate::pipeline::staging::list_folder;

/// One file the run read, by its bytes, and how it stood when it was last known to hold
/// them: a file whose `seen` is as recorded is not read again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Input {
    pub path: PathBuf,
    pub sha256: String,
    /// `None` when the file was changed too shortly before the run to tell from its times
    /// (then it is hashed next time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seen: Option<Seen>,
}

/// A file's size, modification time and status-change time. Every write moves the
/// status-change time and nothing sets it back, so a file whose three are as recorded has
/// not been written since.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Seen {
    pub len: u64,
    pub mtime_ns: u64,
    pub ctime_ns: u64,
}

/// How much older than the run a file's last change must be for its times to vouch for
/// its bytes: file times come from a clock that may run a tick behind the system's.
const SETTLED: std::time::Duration = std::time::Duration::from_secs(2);

impl Seen {
    fn now(path: &Path) -> Option<Seen> {
        let meta = std::fs::metadata(path).ok()?;
        Some(Seen { len: meta.len(), mtime_ns: mtime_ns(&meta)?, ctime_ns: ctime_ns(&meta)? })
    }

    /// `path` as it stands, if its last change came well before `before` (the moment the
    /// run began reading): then the bytes the run read are the bytes it holds now.
    pub fn settled(path: &Path, before: SystemTime) -> Option<Seen> {
        let seen = Seen::now(path)?;
        let limit = before.checked_sub(SETTLED)?.duration_since(UNIX_EPOCH).ok()?.as_nanos();
        (u128::from(seen.ctime_ns.max(seen.mtime_ns)) < limit).then_some(seen)
    }
}

#[cfg(unix)]
fn ctime_ns(meta: &std::fs::Metadata) -> Option<u64> {
    use std::os::unix::fs::MetadataExt;
    let secs = u64::try_from(meta.ctime()).ok()?;
    secs.checked_mul(1_000_000_000)?.checked_add(u64::try_from(meta.ctime_nsec()).ok()?)
}

/// Without a status-change time, the times never vouch: every input is hashed.
#[cfg(not(unix))]
fn ctime_ns(_: &std::fs::Metadata) -> Option<u64> {
    None
}

/// A folder whose names the run depended on (a file appearing there may change it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Listing {
    pub dir: PathBuf,
    pub names: Vec<String>,
}

/// A file as the run left it: where, its size and modification time when written, and its
/// hash for when either moved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Written {
    pub path: String,
    pub len: u64,
    pub mtime_ns: u64,
    pub sha256: String,
}

/// What a run was asked: the same question of the same build gives the same report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Request {
    pub build: String,
    /// The working folder, absolute: the experiment and the report are named from it.
    pub cwd: PathBuf,
    pub experiment: PathBuf,
    pub out_dir: PathBuf,
    pub pdf: bool,
}

impl Request {
    pub fn new(experiment: &Path, out_dir: &Path, pdf: bool) -> Option<Request> {
        let cwd = std::env::current_dir().ok()?;
        Some(Request { build: build_id().to_string(), cwd, experiment: experiment.to_path_buf(), out_dir: out_dir.to_path_buf(), pdf })
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stamp {
    pub request: Request,
    /// A PDF was printed (asked for, or by the experiment's `[report] formats`).
    pub want_pdf: bool,
    pub inputs: Vec<Input>,
    pub listings: Vec<Listing>,
    /// The node ids and keys of the graph that made the report, in graph order.
    pub nodes: Vec<(String, String)>,
    /// The cache entries the nodes were stored in, relative to the cache folder.
    pub cache: Vec<Written>,
    /// Every file of the report folder, relative to it, sorted by path.
    pub outputs: Vec<Written>,
    /// The warnings the run printed, to print again.
    pub warnings: Vec<String>,
    pub paper_check_ok: Option<bool>,
}

pub fn listing(dir: &Path) -> Option<Listing> {
    let mut names: Vec<String> = std::fs::read_dir(dir).ok()?.map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned())).collect::<Option<_>>()?;
    names.sort();
    Some(Listing { dir: dir.to_path_buf(), names })
}

fn mtime_ns(meta: &std::fs::Metadata) -> Option<u64> {
    let since = meta.modified().ok()?.duration_since(UNIX_EPOCH).ok()?;
    u64::try_from(since.as_nanos()).ok()
}

/// `path` under `dir` as it is now, with `sha256` the hash of the bytes the run wrote there.
pub fn written(dir: &Path, path: &str, sha256: String) -> Option<Written> {
    let meta = std::fs::metadata(dir.join(path)).ok()?;
    Some(Written { path: path.to_string(), len: meta.len(), mtime_ns: mtime_ns(&meta)?, sha256 })
}

pub fn sha256(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// How a recorded file compares with what is there now.
#[derive(Debug, PartialEq)]
enum Check {
    /// Same size and modification time.
    Same,
    /// Size or time moved but the bytes hash as recorded: `Written` is as it is now.
    Touched(Written),
    Changed,
}

fn check(dir: &Path, recorded: &Written, hash_on_mismatch: bool) -> Check {
    let path = dir.join(&recorded.path);
    let Ok(meta) = std::fs::metadata(&path) else { return Check::Changed };
    let mtime = mtime_ns(&meta);
    if meta.len() == recorded.len && mtime == Some(recorded.mtime_ns) {
        return Check::Same;
    }
    if !hash_on_mismatch {
        return Check::Changed;
    }
    match (std::fs::read(&path), mtime) {
        (Ok(bytes), Some(mtime_ns)) if sha256(&bytes) == recorded.sha256 => Check::Touched(Written { len: bytes.len() as u64, mtime_ns, ..recorded.clone() }),
        _ => Check::Changed,
    }
}

/// Where the stamp of an experiment's runs is kept.
pub fn path(cache_dir: &Path) -> PathBuf {
    cache_dir.join("stamp.json")
}

/// The experiment's id as its file names it, read without resolving the plan (the cache
/// folder, and so the stamp, are named by it). `None` when the file does not say plainly:
/// the full run then reports what is wrong.
pub fn experiment_id(experiment_text: &str) -> Option<String> {
    let table: toml::Table = experiment_text.parse().ok()?;
    let id = table.get("experiment")?.get("id")?.as_str()?;
    crate::experiment::resolve::valid_experiment_id(id).then(|| id.to_string())
}

impl Stamp {
    pub fn read(cache_dir: &Path) -> Option<Stamp> {
        serde_json::from_slice(&std::fs::read(path(cache_dir)).ok()?).ok()
    }

    /// Written aside and renamed, so a reader never sees half a stamp. Best effort: without
    /// a stamp the next run is a full one, as it would be anyway.
    pub fn write(&self, cache_dir: &Path) {
        let Ok(mut bytes) = serde_json::to_vec_pretty(self) else { return };
        bytes.push(b'\n');
        let tmp = cache_dir.join(format!("stamp.json.tmp-{}", std::process::id()));
        if std::fs::write(&tmp, &bytes).is_err() || std::fs::rename(&tmp, path(cache_dir)).is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
    }

    /// Removed when a run could not stamp what it did: the next run is then a full one.
    pub fn remove(cache_dir: &Path) {
        let _ = std::fs::remove_file(path(cache_dir));
    }

    /// Whether the report this stamp describes is still current for `request`. `Some`
    /// with the stamp to keep (its times refreshed for outputs touched but unchanged), or
    /// `None` when anything differs. `experiment_bytes`: the experiment file as just read.
    pub fn still_current(&self, request: &Request, experiment_bytes: &[u8], cache_dir: &Path) -> Option<Stamp> {
        if self.request != *request {
            return None;
        }
        let started = SystemTime::now();
        let mut kept = self.clone();
        for recorded in &mut kept.inputs {
            if recorded.path == request.experiment {
                // Read already: hashed as read, whatever its times say.
                if sha256(experiment_bytes) != recorded.sha256 {
                    return None;
                }
                continue;
            }
            // Taken before the bytes are read: a write after this moves the times again.
            let now = Seen::now(&recorded.path)?;
            if recorded.seen.as_ref() == Some(&now) {
                continue;
            }
            if sha256(&std::fs::read(&recorded.path).ok()?) != recorded.sha256 {
                return None;
            }
            recorded.seen = Seen::settled(&recorded.path, started).filter(|settled| *settled == now);
        }
        if !self.inputs.iter().any(|i| i.path == request.experiment) {
            return None;
        }
        if self.listings.iter().any(|l| listing(&l.dir).as_ref() != Some(l)) {
            return None;
        }
        // The cache entries are only stat-ed: the full run verifies an entry before it
        // trusts one.
        if self.cache.iter().any(|entry| check(cache_dir, entry, false) != Check::Same) {
            return None;
        }
        let mut found = list_folder(&request.out_dir)?;
        found.sort();
        if found.len() != self.outputs.len() || found.iter().zip(&self.outputs).any(|(f, o)| *f != o.path) {
            return None;
        }
        for output in &mut kept.outputs {
            match check(&request.out_dir, output, true) {
                Check::Same => {}
                Check::Touched(now) => *output = now,
                Check::Changed => return None,
            }
        }
        Some(kept)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An input as a run records it, hashed now; `started`: when the run began reading.
    fn input(path: &Path, started: SystemTime) -> Option<Input> {
        let bytes = std::fs::read(path).ok()?;
        Some(Input { path: path.to_path_buf(), sha256: sha256(&bytes), seen: Seen::settled(path, started) })
    }

    fn set_mtime(path: &Path, seconds: u64) {
        let file = std::fs::File::options().write(true).open(path).unwrap();
        file.set_modified(std::time::UNIX_EPOCH + std::time::Duration::from_secs(seconds)).unwrap();
    }

    /// A report folder of two files, an input, and the stamp of having written them.
    fn setup() -> (tempfile::TempDir, Request, Vec<u8>, Stamp) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir_all(out.join("tables")).unwrap();
        std::fs::write(out.join("index.html"), b"<p>report</p>").unwrap();
        std::fs::write(out.join("tables/t.csv"), b"a,b\n1,2\n").unwrap();
        let experiment = dir.path().join("e.toml");
        let text = b"[experiment]\nid = \"e\"\n".to_vec();
        std::fs::write(&experiment, &text).unwrap();
        let request = Request::new(&experiment, &out, false).unwrap();
        let outputs = ["index.html", "tables/t.csv"].iter().map(|p| written(&out, p, sha256(&std::fs::read(out.join(p)).unwrap())).unwrap()).collect();
        let stamp = Stamp {
            request: request.clone(),
            want_pdf: false,
            inputs: vec![input(&experiment, SystemTime::now()).unwrap()],
            listings: vec![listing(dir.path()).unwrap()],
            nodes: vec![("n".into(), "k".into())],
            cache: Vec::new(),
            outputs,
            warnings: Vec::new(),
            paper_check_ok: None,
        };
        (dir, request, text, stamp)
    }

    #[test]
    fn an_untouched_report_is_current() {
        let (dir, request, text, stamp) = setup();
        assert_eq!(stamp.still_current(&request, &text, dir.path()), Some(stamp.clone()));
        assert_eq!(experiment_id(std::str::from_utf8(&text).unwrap()).as_deref(), Some("e"));
        assert_eq!(experiment_id("[experiment]\nid = \"a/b\"\n"), None);
    }

    #[test]
    fn a_touched_output_is_hashed_and_kept_an_edited_or_deleted_one_is_not() {
        let (dir, request, text, stamp) = setup();
        let csv = request.out_dir.join("tables/t.csv");
        set_mtime(&csv, 1_000_000);
        let kept = stamp.still_current(&request, &text, dir.path()).expect("touched but unchanged");
        assert_eq!(kept.outputs[1].mtime_ns, 1_000_000 * 1_000_000_000);
        assert_eq!(kept.outputs[0], stamp.outputs[0]);

        std::fs::write(&csv, b"a,b\n1,3\n").unwrap();
        assert_eq!(kept.still_current(&request, &text, dir.path()), None);

        std::fs::remove_file(&csv).unwrap();
        assert_eq!(stamp.still_current(&request, &text, dir.path()), None);
    }

    /// A data file beside the experiment, stamped as a run that began `ahead` from now
    /// would stamp it (a run in the future finds it long settled).
    fn with_data(dir: &Path, stamp: &Stamp, ahead: std::time::Duration) -> (PathBuf, Stamp) {
        let data = dir.join("seatings.csv");
        std::fs::write(&data, b"site,x\nP01,1.000\n").unwrap();
        let mut stamp = stamp.clone();
        stamp.inputs.push(input(&data, SystemTime::now() + ahead).unwrap());
        stamp.listings = vec![listing(dir).unwrap()];
        (data, stamp)
    }

    #[test]
    fn an_input_is_read_again_only_when_its_times_moved() {
        let (dir, request, text, stamp) = setup();
        let (data, stamp) = with_data(dir.path(), &stamp, std::time::Duration::from_secs(10));
        assert!(stamp.inputs[1].seen.is_some(), "settled before a run 10 s from now");
        assert_eq!(stamp.still_current(&request, &text, dir.path()), Some(stamp.clone()));

        // Same bytes, new times: hashed, still current, and not vouched for by times that
        // moved just now.
        set_mtime(&data, 1_000_000);
        let kept = stamp.still_current(&request, &text, dir.path()).expect("touched but unchanged");
        assert_eq!(kept.inputs[1].seen, None);
        assert_eq!(kept.inputs[1].sha256, stamp.inputs[1].sha256);
        assert_eq!(kept.still_current(&request, &text, dir.path()), Some(kept.clone()));
    }

    #[test]
    fn an_input_edited_with_its_size_and_modification_time_put_back_is_noticed() {
        let (dir, request, text, stamp) = setup();
        let (data, stamp) = with_data(dir.path(), &stamp, std::time::Duration::from_secs(10));
        let Some(Seen { mtime_ns, .. }) = stamp.inputs[1].seen else { panic!("settled") };
        std::fs::write(&data, b"site,x\nP01,2.000\n").unwrap();
        let file = std::fs::File::options().write(true).open(&data).unwrap();
        file.set_modified(UNIX_EPOCH + std::time::Duration::from_nanos(mtime_ns)).unwrap();
        assert_eq!(Seen::now(&data).map(|s| (s.len, s.mtime_ns)), stamp.inputs[1].seen.as_ref().map(|s| (s.len, s.mtime_ns)));
        assert_eq!(stamp.still_current(&request, &text, dir.path()), None);
    }

    #[test]
    fn a_file_changed_just_before_the_run_is_not_vouched_for_by_its_times() {
        let (dir, _, _, stamp) = setup();
        let (data, stamp) = with_data(dir.path(), &stamp, std::time::Duration::ZERO);
        assert_eq!(stamp.inputs[1].seen, None);
        assert!(Seen::settled(&data, SystemTime::now() + SETTLED + std::time::Duration::from_secs(1)).is_some());
    }

    #[test]
    fn an_extra_file_an_input_a_listing_or_the_request_changing_is_not_current() {
        let (dir, request, text, stamp) = setup();
        std::fs::write(request.out_dir.join("extra.txt"), b"x").unwrap();
        assert_eq!(stamp.still_current(&request, &text, dir.path()), None);
        std::fs::remove_file(request.out_dir.join("extra.txt")).unwrap();

        assert_eq!(stamp.still_current(&request, b"[experiment]\nid = \"f\"\n", dir.path()), None);
        let other = Request { pdf: true, ..request.clone() };
        assert_eq!(stamp.still_current(&other, &text, dir.path()), None);
        let other = Request { build: "0.0.0+other".into(), ..request.clone() };
        assert_eq!(stamp.still_current(&other, &text, dir.path()), None);

        std::fs::write(dir.path().join("new.csv"), b"").unwrap();
        assert_eq!(stamp.still_current(&request, &text, dir.path()), None);
    }
}
