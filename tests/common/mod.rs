//! Helpers for the end-to-end tests: a copy of a fixture in a temporary folder, edited,
//! and the regpipe binary run on it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// Copies `tests/fixtures/<name>` (file or folder, recursively) into `dir`.
pub fn copy_fixture(name: &str, dir: &Path) -> PathBuf {
    let src = fixtures().join(name);
    let dst = dir.join(name);
    copy_recursive(&src, &dst);
    dst
}

pub fn copy_recursive(src: &Path, dst: &Path) {
    if src.is_dir() {
        std::fs::create_dir_all(dst).unwrap();
        for entry in std::fs::read_dir(src).unwrap() {
            let entry = entry.unwrap();
            copy_recursive(&entry.path(), &dst.join(entry.file_name()));
        }
    } else {
        std::fs::copy(src, dst).unwrap();
    }
}

/// Replaces the first occurrence of `from` in `file` (which must contain it).
pub fn edit(file: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(file).unwrap();
    assert!(text.contains(from), "{} does not contain {from:?}", file.display());
    std::fs::write(file, text.replacen(from, to, 1)).unwrap();
}

pub struct Output {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn regpipe(args: &[&str], cwd: &Path) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_regpipe")).args(args).current_dir(cwd).output().unwrap();
    Output {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `regpipe run mini.toml` in `dir` with `extra` arguments, which must succeed.
pub fn run_ok(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "mini.toml"];
    args.extend_from_slice(extra);
    let out = regpipe(&args, dir);
    assert_eq!(out.code, 0, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
    out
}

/// A mini experiment in a fresh temporary folder.
pub fn mini() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("mini", dir.path());
    let toml = copy_fixture("mini.toml", dir.path());
    (dir, toml)
}

/// Every file under `dir` with its bytes, by path relative to `dir`, sorted.
pub fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(base, &path, out);
            } else {
                let rel = path.strip_prefix(base).unwrap().to_string_lossy().into_owned();
                out.push((rel, std::fs::read(&path).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Asserts two report trees are byte-identical, naming the first file that differs.
pub fn assert_same_tree(a: &Path, b: &Path) {
    let (ta, tb) = (tree(a), tree(b));
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&ta), names(&tb), "different file lists");
    for ((name, x), (_, y)) in ta.iter().zip(&tb) {
        assert!(x == y, "{name} differs between {} and {}", a.display(), b.display());
    }
}

/// The last run's node statuses, from `.regpipe-cache/<id>/last-run.json` of the report at
/// its default place `<dir>/reports/<id>`: (node id, "ran" | "cached").
pub fn node_statuses(report: &Path) -> Vec<(String, String)> {
    let id = report.file_name().unwrap();
    let dir = report.parent().unwrap().parent().unwrap();
    let text = std::fs::read_to_string(dir.join(".regpipe-cache").join(id).join("last-run.json")).unwrap();
    let last_run: serde_json::Value = serde_json::from_str(&text).unwrap();
    last_run["nodes"].as_array().unwrap().iter().map(|n| (n["id"].as_str().unwrap().to_string(), n["status"].as_str().unwrap().to_string())).collect()
}

pub fn ran(report: &Path) -> Vec<String> {
    let mut ran: Vec<String> = node_statuses(report).into_iter().filter(|(_, s)| s == "ran").map(|(id, _)| id).collect();
    ran.sort();
    ran
}

/// Bad input: exit 2, nothing on stdout, and one line on stderr starting `error: ` that
/// contains every string of `expected` and no trace of a panic or a debug print.
pub fn refused(out: &Output, expected: &[&str]) {
    assert_eq!(out.code, 2, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
    let message = out.stderr.trim();
    assert_eq!(message.lines().count(), 1, "expected one line: {message}");
    assert!(message.starts_with("error: "), "{message}");
    for e in expected {
        assert!(message.contains(e), "message {message:?} lacks {e:?}");
    }
    for forbidden in ["panicked", "RUST_BACKTRACE", "{ ", "Spanned"] {
        assert!(!message.contains(forbidden), "message {message:?} contains {forbidden:?}");
    }
    assert!(out.stdout.is_empty(), "{}", out.stdout);
}
