//! `regpipe simulate` end to end: the committed `raw-data/tase2018/` is exactly what the
//! recorded command writes, and bad testbeds end with exit code 2, one clear line, and
//! nothing written.

mod common;

use std::path::{Path, PathBuf};

use common::{assert_same_tree, regpipe};

const COMMAND: [&str; 4] = ["simulate", "experiments/tase2018-testbed.toml", "--out", "raw-data/tase2018"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `<tmp>/main/` with the tase2018 testbed's inputs (`experiments/` and `paper/`), so the
/// relative paths the command records are the same.
fn mirrored_layout() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main");
    std::fs::create_dir_all(main.join("experiments")).unwrap();
    for name in ["tase2018-testbed.toml", "tase2018-sites.csv", "tase2018.toml"] {
        std::fs::copy(root().join("experiments").join(name), main.join("experiments").join(name)).unwrap();
    }
    std::fs::create_dir_all(main.join("paper")).unwrap();
    std::fs::copy(root().join("paper/published.toml"), main.join("paper/published.toml")).unwrap();
    (dir, main)
}

#[test]
fn the_committed_dataset_is_what_the_command_writes() {
    let (_dir, main) = mirrored_layout();
    let out = regpipe(&COMMAND, &main);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert_same_tree(&main.join("raw-data/tase2018"), &root().join("raw-data/tase2018"));
}

/// Runs the command on a layout with `edit` applied to the testbed and checks the failure.
fn fails_cleanly(main: &Path, expected: &[&str]) {
    let out = regpipe(&COMMAND, main);
    assert_eq!(out.code, 2, "stdout {} stderr {}", out.stdout, out.stderr);
    let message = out.stderr.trim_end();
    assert_eq!(message.lines().count(), 1, "{message}");
    for part in expected {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
    assert!(!message.contains("panicked"), "{message}");
    let raw_data = main.join("raw-data");
    let left: Vec<_> = if raw_data.exists() {
        std::fs::read_dir(&raw_data).unwrap().map(|e| e.unwrap().file_name()).collect()
    } else {
        Vec::new()
    };
    assert!(left.is_empty(), "left behind in raw-data: {left:?}");
    let staged: Vec<_> = std::fs::read_dir(main)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n != ".regpipe-cache")
        .collect();
    assert!(staged.is_empty(), "hidden folders left: {staged:?}");
}

fn testbed(main: &Path) -> PathBuf {
    main.join("experiments/tase2018-testbed.toml")
}

#[test]
fn an_unreachable_site_is_refused() {
    let (_dir, main) = mirrored_layout();
    let sites = main.join("experiments/tase2018-sites.csv");
    let mut text = std::fs::read_to_string(&sites).unwrap();
    text.push_str("S99,2500,0,0\n");
    std::fs::write(&sites, text).unwrap();
    fails_cleanly(&main, &["tase2018-testbed.toml (site file ", "tase2018-sites.csv): site S99 is unreachable"]);
}

#[test]
fn a_negative_noise_size_is_refused() {
    let (_dir, main) = mirrored_layout();
    common::edit(&testbed(&main), "seating_mm = 0.08", "seating_mm = -0.08");
    fails_cleanly(&main, &["tase2018-testbed.toml", "errors.seating_mm", "found -0.08"]);
}

#[test]
fn an_unknown_robot_model_is_refused() {
    let (_dir, main) = mirrored_layout();
    common::edit(&testbed(&main), "model = \"ur5\"", "model = \"ur10\"");
    fails_cleanly(&main, &["tase2018-testbed.toml", "robot.model", "\"ur10\""]);
}

#[test]
fn more_matched_successes_than_trials_are_refused() {
    let (_dir, main) = mirrored_layout();
    common::edit(&testbed(&main), "large-3pt = 79", "large-3pt = 161");
    fails_cleanly(&main, &["peg.match_successes.large-3pt", "at most 160", "found 161"]);
}

#[test]
fn a_missing_testbed_file_is_refused() {
    let (_dir, main) = mirrored_layout();
    std::fs::remove_file(testbed(&main)).unwrap();
    fails_cleanly(&main, &["tase2018-testbed.toml"]);
}
