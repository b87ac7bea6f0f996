//! Touches far from their site's others, on a copy of the real crpi-ur5 data: named with
//! file and line on the console, in `tables/advice.json` and in "What to use", read before
//! any observed / predicted ratio; `[data] exclude` leaves them out, recorded in the
//! manifest and shown in the report.

mod common;

use std::path::{Path, PathBuf};

use common::{copy_recursive, regpipe};
use serde_json::Value;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn crpi_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_recursive(&repo().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(repo().join("experiments/crpi-ur5.toml"), dir.path().join("experiments/crpi-ur5.toml")).unwrap();
    dir
}

/// Moves `(site, rep)`'s touch by `dx` mm in x; returns the line it stands on.
fn move_touch(dir: &Path, site: &str, rep: &str, dx: f64) -> usize {
    let file = dir.join("raw-data/crpi-ur5/seatings.csv");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut at = 0;
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, line)| {
            let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
            if cells[1] == site && cells[2] == rep {
                cells[3] = format!("{:.3}", cells[3].parse::<f64>().unwrap() + dx);
                at = i + 1;
            }
            cells.join(",")
        })
        .collect();
    std::fs::write(&file, lines.join("\n") + "\n").unwrap();
    assert!(at > 0, "no {site}/{rep}");
    at
}

fn run(dir: &Path) -> common::Output {
    let out = regpipe(&["run", "experiments/crpi-ur5.toml", "--out", "out"], dir);
    assert_eq!(out.code, 0, "{}{}", out.stdout, out.stderr);
    out
}

fn advice(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("out/tables/advice.json")).unwrap()).unwrap()
}

#[test]
fn one_touch_5_mm_off_is_named_with_its_line_and_read_before_the_ratio() {
    let dir = crpi_copy();
    let line = move_touch(dir.path(), "P04", "3", 5.0);
    let out = run(dir.path());
    let warning: Vec<&str> = out.stderr.lines().filter(|l| l.contains("robust SDs")).collect();
    assert_eq!(warning.len(), 1, "{}", out.stderr);
    assert!(
        warning[0].starts_with("warning: ") && warning[0].contains(&format!("seatings.csv, line {line}: P04 rep 3 (verification) lies 5.")),
        "{}",
        warning[0]
    );
    let a = advice(dir.path());
    let outliers = a["outliers"].as_array().unwrap();
    assert_eq!(outliers.len(), 1);
    assert_eq!((outliers[0]["site"].as_str(), outliers[0]["rep"].as_u64(), outliers[0]["line"].as_u64()), (Some("P04"), Some(3), Some(line as u64)));
    // The ratio is not read as noise while a touch is this far out.
    let next = a["choice"]["next"].as_str().unwrap();
    assert!(next.starts_with("Re-touch or leave out the seating named above first ([data] exclude = [\"verification/P04/3\"])"), "{next}");
    assert!(!next.contains("near 1"), "{next}");
    let html = std::fs::read_to_string(dir.path().join("out/index.html")).unwrap();
    assert!(html.contains(&format!("seatings.csv, line {line}: P04 rep 3 (verification)")), "the box names the touch");

    // Left out, the data are clean again and the report says what was left out.
    let experiment = dir.path().join("experiments/crpi-ur5.toml");
    let text = std::fs::read_to_string(&experiment).unwrap();
    std::fs::write(&experiment, text + "\n[data]\nexclude = [\"verification/P04/3\"]\n").unwrap();
    let out = run(dir.path());
    assert!(!out.stderr.contains("robust SDs"), "{}", out.stderr);
    assert!(advice(dir.path())["outliers"].as_array().unwrap().is_empty());
    let manifest: Value = serde_json::from_slice(&std::fs::read(dir.path().join("out/manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["excluded"][0]["entry"], "verification/P04/3");
    assert_eq!(manifest["excluded"][0]["line"].as_u64(), Some(line as u64));
    let html = std::fs::read_to_string(dir.path().join("out/index.html")).unwrap();
    assert!(
        html.contains("<dt>Left out</dt>") && html.contains(&format!("P04 rep 3 (verification), seatings.csv line {line}")),
        "the report shows the exclusion"
    );
}

#[test]
fn three_touches_off_at_three_sites_are_all_named() {
    let dir = crpi_copy();
    let lines = [move_touch(dir.path(), "P04", "3", 5.0), move_touch(dir.path(), "P07", "5", -4.0), move_touch(dir.path(), "P09", "8", 3.0)];
    let out = run(dir.path());
    assert_eq!(out.stderr.lines().filter(|l| l.contains("robust SDs")).count(), 3, "{}", out.stderr);
    let a = advice(dir.path());
    let named: Vec<u64> = a["outliers"].as_array().unwrap().iter().map(|o| o["line"].as_u64().unwrap()).collect();
    assert_eq!(named, lines.map(|l| l as u64));
    assert!(a["choice"]["next"].as_str().unwrap().starts_with("Re-touch or leave out the 3 seatings named above first"));
}

#[test]
fn an_exclusion_that_names_no_touch_is_bad_input() {
    let dir = crpi_copy();
    let experiment = dir.path().join("experiments/crpi-ur5.toml");
    for (entry, says) in [("P99/1", "`P99/1` names no seating of"), ("P04", "expected \"SITE/REP\" or \"PHASE/SITE/REP\""), ("P04/x", "the rep `x` is not")] {
        let text = std::fs::read_to_string(repo().join("experiments/crpi-ur5.toml")).unwrap();
        std::fs::write(&experiment, format!("{text}\n[data]\nexclude = [\"{entry}\"]\n")).unwrap();
        let out = regpipe(&["check", "experiments/crpi-ur5.toml"], dir.path());
        assert_eq!(out.code, 2, "{entry}: {}{}", out.stdout, out.stderr);
        let message = out.stderr.trim();
        assert_eq!(message.lines().count(), 1, "{message}");
        assert!(message.contains("crpi-ur5.toml") && message.contains("data.exclude") && message.contains(says), "{message}");
    }
}
