//! A run that finds the report up to date decides it from the stamp of the last run
//! (`.regpipe-cache/<id>/stamp.json`): one test per way the report folder or the inputs
//! can move under it.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use common::{edit, mini, ran, run_ok};

fn report(dir: &Path) -> PathBuf {
    dir.join("reports/mini")
}

fn stamp(dir: &Path) -> PathBuf {
    dir.join(".regpipe-cache/mini/stamp.json")
}

fn modified(path: &Path) -> SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

/// A mini experiment run once (the stamp written) and found up to date once by its stamp.
fn ran_twice() -> tempfile::TempDir {
    let (dir, _) = mini();
    let first = run_ok(dir.path(), &[]);
    assert!(!first.stdout.contains("up to date"), "{}", first.stdout);
    assert!(stamp(dir.path()).is_file(), "the run left no stamp");
    let second = run_ok(dir.path(), &[]);
    assert!(second.stdout.contains("(0 ran, 28 cached)") && second.stdout.contains("(up to date: nothing rewritten)"), "{}", second.stdout);
    assert!(ran(&report(dir.path())).is_empty());
    dir
}

#[test]
fn an_output_edited_in_place_is_rewritten() {
    let dir = ran_twice();
    let table = report(dir.path()).join("tables/table1.csv");
    let good = std::fs::read(&table).unwrap();
    // The same size, one byte other: only its modification time gives it away.
    let mut edited = good.clone();
    let last = edited.len() - 2;
    edited[last] = if edited[last] == b'0' { b'1' } else { b'0' };
    std::fs::write(&table, &edited).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(!out.stdout.contains("up to date"), "{}", out.stdout);
    assert_eq!(std::fs::read(&table).unwrap(), good, "the edited file was not repaired");
    assert!(run_ok(dir.path(), &[]).stdout.contains("up to date"));
}

#[test]
fn a_deleted_output_is_restored() {
    let dir = ran_twice();
    let figure = std::fs::read_dir(report(dir.path()).join("figures")).unwrap().next().unwrap().unwrap().path();
    let good = std::fs::read(&figure).unwrap();
    std::fs::remove_file(&figure).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(!out.stdout.contains("up to date"), "{}", out.stdout);
    assert_eq!(std::fs::read(&figure).unwrap(), good);
}

#[test]
fn a_file_added_to_the_report_folder_is_removed() {
    let dir = ran_twice();
    std::fs::write(report(dir.path()).join("notes.txt"), b"mine").unwrap();
    assert!(!run_ok(dir.path(), &[]).stdout.contains("up to date"));
    assert!(!report(dir.path()).join("notes.txt").exists());
}

#[test]
fn an_output_touched_but_unchanged_is_not_rewritten() {
    let dir = ran_twice();
    let index = report(dir.path()).join("index.html");
    let long_ago = SystemTime::UNIX_EPOCH + Duration::from_secs(1_500_000_000);
    std::fs::File::options().write(true).open(&index).unwrap().set_modified(long_ago).unwrap();
    let before = std::fs::read(stamp(dir.path())).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(out.stdout.contains("(up to date: nothing rewritten)"), "{}", out.stdout);
    assert_eq!(modified(&index), long_ago, "index.html was rewritten");
    // The stamp now knows the file's new time, so the next run need not hash it again.
    assert_ne!(std::fs::read(stamp(dir.path())).unwrap(), before);
    assert!(run_ok(dir.path(), &[]).stdout.contains("up to date"));
    assert_eq!(modified(&index), long_ago);
}

#[test]
fn a_changed_input_reruns() {
    let dir = ran_twice();
    let seatings = dir.path().join("mini/seatings.csv");
    let text = std::fs::read_to_string(&seatings).unwrap();
    // One more seating line, a copy of the last with another rep.
    let last = text.lines().last().unwrap().to_string();
    let mut cells: Vec<String> = last.split(',').map(str::to_string).collect();
    cells[2] = (cells[2].parse::<u32>().unwrap() + 50).to_string();
    std::fs::write(&seatings, format!("{text}{}\n", cells.join(","))).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(!out.stdout.contains("(0 ran"), "{}", out.stdout);
    assert!(!ran(&report(dir.path())).is_empty());
}

#[test]
fn a_changed_experiment_file_or_a_new_file_in_the_dataset_folder_reruns() {
    let dir = ran_twice();
    edit(&dir.path().join("mini.toml"), "iterations = 2000", "iterations = 1500");
    run_ok(dir.path(), &[]);
    assert!(!ran(&report(dir.path())).is_empty());
    assert!(run_ok(dir.path(), &[]).stdout.contains("up to date"));
    // A name appearing in the dataset folder may change what it loads: the full way decides.
    std::fs::write(dir.path().join("mini/notes.md"), b"a note").unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(out.stdout.contains("up to date"), "the same report, found the full way: {}", out.stdout);
    assert!(run_ok(dir.path(), &[]).stdout.contains("up to date"));
}

#[test]
fn a_deleted_cache_entry_or_another_output_folder_is_not_taken_on_trust() {
    let dir = ran_twice();
    let cache = dir.path().join(".regpipe-cache/mini");
    let entry = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("table1-") && !p.to_string_lossy().contains("record"))
        .unwrap();
    std::fs::remove_file(&entry).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(out.stdout.contains("(1 ran, 27 cached)"), "{}", out.stdout);
    assert!(entry.is_file());
    let elsewhere = run_ok(dir.path(), &["--out", "elsewhere"]);
    assert!(!elsewhere.stdout.contains("up to date"), "{}", elsewhere.stdout);
    common::assert_same_tree(&report(dir.path()), &dir.path().join("elsewhere"));
}

/// The files outside the dataset that a study reads are in the stamp too: with one of the
/// ensembles' `members.csv` that the eq. (8) readings compare edited, the node reading it
/// runs again. (tase2018 without its sweeps, copied with the ensemble files it names.)
#[test]
fn a_changed_side_input_reruns() {
    let dir = tempfile::tempdir().unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    common::copy_recursive(&repo.join("raw-data/tase2018"), &dir.path().join("raw-data/tase2018"));
    for folder in ["reports/tase2018-ensemble", "reports/tase2018-sa-training"] {
        std::fs::create_dir_all(dir.path().join(folder)).unwrap();
        for file in ["summary.json", "members.csv"] {
            std::fs::copy(repo.join(folder).join(file), dir.path().join(folder).join(file)).unwrap();
        }
    }
    let experiment = std::fs::read_to_string(repo.join("experiments/tase2018.toml")).unwrap();
    let without_sweeps = &experiment[..experiment.find("[[sweep]]").unwrap()];
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::write(dir.path().join("experiments/tase2018.toml"), without_sweeps).unwrap();
    let run = || {
        let out = common::regpipe(&["run", "experiments/tase2018.toml"], dir.path());
        assert_eq!(out.code, 0, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
        out.stdout
    };
    assert!(!run().contains("(0 ran"));
    let second = run();
    assert!(second.contains("(0 ran") && second.contains("up to date"), "{second}");
    // One member's mean of the second file moved.
    let members = dir.path().join("reports/tase2018-sa-training/members.csv");
    let text = std::fs::read_to_string(&members).unwrap();
    let row = text.lines().nth(1).unwrap();
    let mut cells: Vec<&str> = row.split(',').collect();
    assert!(cells[4].parse::<f64>().is_ok() && cells[4] != "1.5", "{row}");
    cells[4] = "1.5";
    std::fs::write(&members, text.replacen(row, &cells.join(","), 1)).unwrap();
    let third = run();
    assert!(!third.contains("(0 ran"), "{third}");
}
