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
    let left: Vec<_> = if raw_data.exists() { std::fs::read_dir(&raw_data).unwrap().map(|e| e.unwrap().file_name()).collect() } else { Vec::new() };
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

#[test]
fn text_that_is_not_utf8_is_bad_input_naming_file_line_and_field() {
    let (_dir, main) = mirrored_layout();
    let sites = main.join("experiments/tase2018-sites.csv");
    let mut bytes = std::fs::read(&sites).unwrap();
    bytes.extend_from_slice(b"S99,1\xff0,0,0\n");
    std::fs::write(&sites, bytes).unwrap();
    fails_cleanly(&main, &["tase2018-sites.csv: line 18: field `x_mm`: expected UTF-8 text, found the byte 0xff"]);

    let (_dir, main) = mirrored_layout();
    let path = testbed(&main);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut bytes = text.replacen("id = \"tase2018\"", "id = \"tase2018\u{1}\"", 1).into_bytes();
    let at = bytes.iter().position(|&b| b == 1).unwrap();
    bytes[at] = 0xc3; // a lead byte followed by a quote: not UTF-8
    std::fs::write(&path, bytes).unwrap();
    fails_cleanly(&main, &["tase2018-testbed.toml:6:15: field `testbed.id`: expected UTF-8 text, found the byte 0xc3"]);
}

#[test]
fn a_bad_site_file_is_bad_input_from_the_data_layer() {
    let (_dir, main) = mirrored_layout();
    let sites = main.join("experiments/tase2018-sites.csv");
    common::edit(&sites, "S02,250,0,0", "S02,25O,0,0");
    fails_cleanly(&main, &["tase2018-sites.csv: line 3, column `x_mm`: expected a finite number, found `25O`"]);
}

/// The dataset `regpipe simulate` wrote to `dir`, as the data layer reads it.
fn read_back(dir: &Path) -> regpipe::simulate::SimulatedDataset {
    let dataset = regpipe::data::Dataset::load(dir, Some("peg_trials.csv")).unwrap();
    regpipe::simulate::SimulatedDataset {
        sites: dataset.sites,
        seatings: dataset.seatings,
        robots: dataset.robots,
        peg_trials: dataset.peg_trials.map(|t| t.into_iter().map(|(trial, _)| trial).collect()),
    }
}

#[test]
fn the_in_memory_dataset_is_what_the_command_writes_for_any_seed_and_parameters() {
    use regpipe::simulate::Testbed;
    use regpipe::study::simulate::simulate_member;

    let original = Testbed::load(&root().join("experiments/tase2018-testbed.toml")).unwrap();
    // (seed, parameters set in memory, the same change as edits of the testbed file)
    type Case<'a> = (u64, &'a [(&'a str, f64)], &'a [(&'a str, &'a str)]);
    let cases: [Case; 3] = [
        (2018, &[], &[]),
        (7, &[], &[("seed = 2018", "seed = 7")]),
        (
            7,
            &[("errors.joint_offset_rad", 0.0005), ("peg.trial_noise_mm", 0.2)],
            &[("seed = 2018", "seed = 7"), ("joint_offset_rad = 0.00035", "joint_offset_rad = 0.0005"), ("trial_noise_mm = 0.1", "trial_noise_mm = 0.2")],
        ),
    ];
    let mut members = Vec::new();
    for (seed, parameters, edits) in cases {
        let (_dir, main) = mirrored_layout();
        for (from, to) in edits {
            common::edit(&testbed(&main), from, to);
        }
        let out = regpipe(&COMMAND, &main);
        assert_eq!(out.code, 0, "{}", out.stderr);
        let written = read_back(&main.join("raw-data/tase2018"));
        let member = simulate_member(&original, seed, parameters).unwrap();
        assert_eq!(member, written, "seed {seed}, {parameters:?}");
        let trials = member.peg_trials.as_ref().unwrap();
        assert_eq!(trials.len(), 1120);
        assert!(trials.iter().all(|t| t.model_success.is_some()));
        members.push(member);
    }
    assert_ne!(members[0].seatings, members[1].seatings);
    assert_ne!(members[1].seatings, members[2].seatings);
    // The testbed fixes the success counts, so the reconstructed outcomes keep the paper's
    // count whatever the draw; the capture model's own outcomes follow the draw.
    let successes = |m: &regpipe::simulate::SimulatedDataset, model: bool| {
        m.peg_trials.as_ref().unwrap().iter().filter(|t| if model { t.model_success == Some(true) } else { t.success }).count()
    };
    assert_eq!(successes(&members[0], false), successes(&members[1], false));
    assert_ne!(successes(&members[0], true), successes(&members[0], false));
}

#[test]
fn an_unknown_parameter_names_the_known_ones() {
    let testbed = regpipe::simulate::Testbed::load(&root().join("experiments/tase2018-testbed.toml")).unwrap();
    let message = regpipe::study::simulate::simulate_member(&testbed, 1, &[("errors.plate_bow", 1.0)]).unwrap_err().to_string();
    assert!(message.starts_with("unknown testbed parameter `errors.plate_bow`, expected one of: "), "{message}");
    assert!(message.contains("errors.bow_mm") && message.contains("errors.joint_offset_rad"), "{message}");
}
