//! `regpipe diff` and `regpipe verify`: diff(1)'s exit codes, the tolerance rule, the
//! bootstrap note beside a changed mean, poses and input files named first, a bounded
//! Markdown and annotation count, and one message for each kind of bad input.

mod common;

use std::path::{Path, PathBuf};

use common::{copy_recursive, regpipe};
use serde_json::Value;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Two copies of the committed crpi-ur5 report, `old` and `new`, in a temporary folder.
fn two_copies() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for side in ["old", "new"] {
        copy_recursive(&repo().join("reports/crpi-ur5"), &dir.path().join(side));
    }
    dir
}

/// Rewrites one JSON file of a report folder.
fn edit_json(file: &Path, change: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_slice(&std::fs::read(file).unwrap()).unwrap();
    change(&mut v);
    std::fs::write(file, serde_json::to_vec_pretty(&v).unwrap()).unwrap();
}

fn table2(dir: &Path) -> PathBuf {
    dir.join("new/tables/table2.json")
}

fn diff(dir: &Path, extra: &[&str]) -> common::Output {
    let mut args = vec!["diff", "old", "new"];
    args.extend_from_slice(extra);
    regpipe(&args, dir)
}

/// Exit code 2 and one line naming every string of `expected`, nothing on stdout.
fn rejects(out: &common::Output, expected: &[&str]) {
    assert_eq!(out.code, 2, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
    let message = out.stderr.trim();
    assert_eq!(message.lines().count(), 1, "expected one line: {message}");
    assert!(message.starts_with("error: "), "{message}");
    assert!(!message.contains("panicked"), "{message}");
    for e in expected {
        assert!(message.contains(e), "message {message:?} lacks {e:?}");
    }
    assert!(out.stdout.is_empty(), "{}", out.stdout);
}

const MEAN: f64 = 0.5341668741034556;

#[test]
fn identical_folders_have_no_differences() {
    let dir = two_copies();
    let out = diff(dir.path(), &[]);
    assert_eq!(out.code, 0, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert!(lines[0].contains("crpi-ur5") && lines[0].contains("regpipe 0.1.0") && lines[0].contains("sites.csv=a677e0f9ff1e"), "{}", lines[0]);
    assert_eq!(lines[1..], ["no differences"]);
}

#[test]
fn identical_ensembles_have_no_differences() {
    let out = regpipe(&["diff", "reports/tase2018-ensemble", "reports/tase2018-ensemble"], &repo());
    assert_eq!(out.code, 0, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.lines().next().unwrap().contains("1000 members"), "{}", out.stdout);
    assert!(out.stdout.ends_with("no differences\n"));
}

#[test]
fn a_mean_moved_beyond_tolerance_is_named_with_its_bootstrap_half_width() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| v["rows"][0]["mean_mm"] = (MEAN + 2e-3).into());
    let out = diff(dir.path(), &["--atol", "1e-3", "--rtol", "0"]);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines[1], "changed: 1 table, 1 row, 1 field (0 outside the run's own uncertainty), 0 poses, 0 input files");
    assert!(lines[2].starts_with("table2 3pt-p01-p08-p03 mean_mm: 0.5341668741034556 -> 0.5361668741034556"), "{}", lines[2]);
    // The uncertainty table's 95 % site-bootstrap interval is about ±0.128 mm.
    assert!(lines[2].contains("within the run's own uncertainty"), "{}", lines[2]);
    assert_eq!(lines.len(), 3, "{}", out.stdout);

    edit_json(&table2(dir.path()), |v| v["rows"][0]["mean_mm"] = (MEAN + 0.5).into());
    let out = diff(dir.path(), &["--format", "json"]);
    assert_eq!(out.code, 1);
    let doc: Value = serde_json::from_str(&out.stdout).unwrap();
    let d = &doc["differences"][0];
    assert_eq!(
        (d["table"].as_str(), d["row"].as_str(), d["field"].as_str(), d["kind"].as_str()),
        (Some("table2"), Some("3pt-p01-p08-p03"), Some("mean_mm"), Some("changed"))
    );
    assert_eq!(d["within_uncertainty"], Value::Bool(false));
    assert_eq!(doc["old"]["id"], "crpi-ur5");
}

#[test]
fn a_move_within_tolerance_is_no_difference() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| v["rows"][0]["mean_mm"] = (MEAN + 5e-4).into());
    let out = diff(dir.path(), &["--atol", "1e-3"]);
    assert_eq!(out.code, 0, "{}{}", out.stdout, out.stderr);
    // The default 1e-9 does not allow it.
    assert_eq!(diff(dir.path(), &[]).code, 1);
}

#[test]
fn tolerances_come_from_the_experiment_file_and_the_flags_win() {
    let dir = two_copies();
    copy_recursive(&repo().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    let text = std::fs::read_to_string(repo().join("experiments/crpi-ur5.toml")).unwrap();
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    let experiment = dir.path().join("experiments/crpi-ur5.toml");
    std::fs::write(&experiment, format!("{text}\n[check]\natol = 1e-9\n\n[check.fields]\n\"table2.mean_mm\" = {{ atol = 0.001 }}\n")).unwrap();
    edit_json(&table2(dir.path()), |v| v["rows"][0]["mean_mm"] = (MEAN + 5e-4).into());
    assert_eq!(diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml"]).code, 0);
    assert_eq!(diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml", "--atol", "1e-6"]).code, 1);

    std::fs::write(&experiment, format!("{text}\n[check.fields]\n\"tabel2.mean_mm\" = {{ atol = 0.001 }}\n")).unwrap();
    rejects(&diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml"]), &["crpi-ur5.toml", "check.fields", "tabel2.mean_mm"]);
    std::fs::write(&experiment, format!("{text}\n[check]\nrtol = -1.0\n")).unwrap();
    rejects(&diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml"]), &["check.rtol", "non-negative"]);
    std::fs::write(&experiment, format!("{text}\n[check]\natoll = 1.0\n")).unwrap();
    rejects(&diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml"]), &["crpi-ur5.toml", "atoll"]);
}

#[test]
fn a_flipped_star_differs_whatever_the_tolerance() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| v["rows"][1]["mean_significant"] = false.into());
    let out = diff(dir.path(), &["--atol", "1e9", "--rtol", "1e9"]);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("table2 3pt-p01-p05-p02 mean_significant: true -> false"), "{}", out.stdout);
}

#[test]
fn integers_compare_exactly() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| v["rows"][1]["n"] = 91.into());
    let out = diff(dir.path(), &["--atol", "5"]);
    assert_eq!(out.code, 1, "{}", out.stdout);
    assert!(out.stdout.contains("table2 3pt-p01-p05-p02 n: 90 -> 91"), "{}", out.stdout);
}

#[test]
fn added_rows_and_removed_fields_are_listed() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| {
        let rows = v["rows"].as_array_mut().unwrap();
        let mut extra = rows[0].clone();
        extra["variant"] = "new-variant".into();
        rows.push(extra);
        rows[2].as_object_mut().unwrap().remove("ks_p");
    });
    let out = diff(dir.path(), &[]);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("table2 new-variant: added"), "{}", out.stdout);
    assert!(out.stdout.contains("table2 5pt-combinatorial ks_p: removed 0.0544252960416394"), "{}", out.stdout);
    let md = diff(dir.path(), &["--format", "md"]);
    assert!(md.stdout.contains("| table2 | new-variant |  | added |"), "{}", md.stdout);
}

#[test]
fn out_writes_the_comparison_to_a_file() {
    let dir = two_copies();
    let out = diff(dir.path(), &["--out", "diff.md", "--format", "md"]);
    assert_eq!(out.code, 0);
    assert!(out.stdout.is_empty());
    assert!(std::fs::read_to_string(dir.path().join("diff.md")).unwrap().contains("no differences"));
}

#[test]
fn bad_input_exits_2_with_one_message() {
    let dir = two_copies();
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    rejects(&regpipe(&["diff", "old", "empty"], dir.path()), &["empty", "not a report folder"]);
    rejects(&regpipe(&["diff", "old", "missing"], dir.path()), &["missing", "not a report folder"]);
    rejects(&regpipe(&["diff", "old", &repo().join("reports/tase2018-ensemble").display().to_string()], dir.path()), &["run report", "ensemble report"]);
    rejects(&diff(dir.path(), &["--atol", "-1"]), &["atol", "non-negative"]);
    rejects(&diff(dir.path(), &["--rtol", "NaN"]), &["rtol", "non-negative"]);
    rejects(&diff(dir.path(), &["--rtol", "inf"]), &["rtol", "non-negative"]);

    std::fs::write(dir.path().join("new/tables/tre.json"), "{\"rows\": [\n  {\"variant\": }\n").unwrap();
    rejects(&diff(dir.path(), &[]), &["tre.json", "malformed JSON", "line 2"]);

    std::fs::remove_dir_all(dir.path().join("new/tables")).unwrap();
    rejects(&diff(dir.path(), &[]), &["new", "tables/"]);
}

/// The committed report can lag behind the code (it is re-run by hand), so `verify` is
/// checked against a report this build has just written.
#[test]
fn verify_accepts_a_fresh_report_and_names_a_changed_number() {
    let dir = tempfile::tempdir().unwrap();
    copy_recursive(&repo().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(repo().join("experiments/crpi-ur5.toml"), dir.path().join("experiments/crpi-ur5.toml")).unwrap();
    let run = regpipe(&["run", "experiments/crpi-ur5.toml", "--out", "reports/crpi-ur5"], dir.path());
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);

    let out = regpipe(&["verify", "experiments/crpi-ur5.toml"], dir.path());
    assert_eq!(out.code, 0, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.ends_with("no differences\n"), "{}", out.stdout);

    let committed = dir.path().join("reports/crpi-ur5/tables/table2.json");
    edit_json(&committed, |v| v["rows"][0]["mean_mm"] = (v["rows"][0]["mean_mm"].as_f64().unwrap() + 0.25).into());
    let summary = dir.path().join("summary.md");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_regpipe"))
        .args(["verify", "experiments/crpi-ur5.toml", "--against", "reports/crpi-ur5"])
        .current_dir(dir.path())
        .env("GITHUB_ACTIONS", "true")
        .env("GITHUB_STEP_SUMMARY", &summary)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("table2 3pt-p01-p08-p03 mean_mm: "), "{stdout}");
    assert!(stdout.contains("outside the run's own uncertainty"), "{stdout}");
    assert!(stdout.contains("::error file=reports/crpi-ur5/tables/table2.json,title=table2 3pt-p01-p08-p03 mean_mm::"), "{stdout}");
    assert!(std::fs::read_to_string(&summary).unwrap().contains("| table2 | 3pt-p01-p08-p03 | mean_mm | changed |"));

    rejects(&regpipe(&["verify", "experiments/crpi-ur5.toml", "--against", "nowhere"], dir.path()), &["nowhere", "not a report folder"]);
}

#[test]
fn an_ensemble_rate_is_judged_against_its_old_clopper_pearson_interval() {
    let dir = tempfile::tempdir().unwrap();
    for side in ["old", "new"] {
        copy_recursive(&repo().join("reports/tase2018-ensemble"), &dir.path().join(side));
    }
    // New fractions from the old intervals: one well below, one halfway inside.
    let old: Value = serde_json::from_slice(&std::fs::read(dir.path().join("old/summary.json")).unwrap()).unwrap();
    let (star, verdict) = (&old["stars"][0]["with_star"], &old["verdicts"][0]["supported"]);
    let below = star["ci"][0].as_f64().unwrap() - 0.05;
    let inside = (verdict["fraction"].as_f64().unwrap() + verdict["ci"][1].as_f64().unwrap()) / 2.0;
    assert!(below >= 0.0 && inside != verdict["fraction"].as_f64().unwrap(), "the committed rates leave no room: {star} {verdict}");
    edit_json(&dir.path().join("new/summary.json"), |v| {
        v["stars"][0]["with_star"]["fraction"] = below.into();
        v["verdicts"][0]["supported"]["fraction"] = inside.into();
    });
    let out = diff(dir.path(), &[]);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines.len(), 4, "{}", out.stdout);
    // An ensemble has neither poses nor input files.
    assert!(lines[1].starts_with("changed: 1 table, 2 rows, 2 fields (1 outside") && lines[1].ends_with(", 0 poses, 0 input files"), "{}", lines[1]);
    // Stars share a variant: their rows add the table and field to stay apart.
    assert!(lines[2].starts_with("summary stars.small-3pt/table1/r_significant with_star.fraction: "), "{}", lines[2]);
    assert!(lines[2].contains("outside the old Clopper-Pearson interval"), "{}", lines[2]);
    assert!(lines[3].starts_with("summary verdicts.1 supported.fraction: "), "{}", lines[3]);
    assert!(lines[3].contains("inside the old Clopper-Pearson interval"), "{}", lines[3]);
}

#[test]
fn a_report_against_itself_moved_in_row_order_is_the_same() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| v["rows"].as_array_mut().unwrap().reverse());
    assert_eq!(diff(dir.path(), &[]).code, 0);
}

#[test]
fn html_is_one_escaped_page_with_the_changed_cells_marked() {
    let dir = two_copies();
    edit_json(&table2(dir.path()), |v| {
        v["rows"][0]["mean_mm"] = (MEAN + 0.01).into();
        v["rows"][0]["label"] = "<script>alert(1)</script>".into();
    });
    let out = diff(dir.path(), &["--format", "html"]);
    assert_eq!(out.code, 1, "{}", out.stderr);
    assert!(out.stdout.starts_with("<!DOCTYPE html>"));
    assert!(out.stdout.contains("<h2>table2</h2>"));
    assert!(out.stdout.contains("<td class=\"num changed\">0.5441668741034557</td>"), "{}", out.stdout);
    assert!(out.stdout.contains("&lt;script&gt;alert(1)&lt;/script&gt;") && !out.stdout.contains("<script>"));
    assert!(!out.stdout.contains("<link") && !out.stdout.contains("src=\"http"));
}

/// A recommendation is a reading like any number: re-recorded touches that change which
/// variant "What to use" names show in the diff as `advice`.
#[test]
fn a_changed_seating_that_flips_the_recommendation_names_advice() {
    let dir = tempfile::tempdir().unwrap();
    copy_recursive(&repo().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(repo().join("experiments/crpi-ur5.toml"), dir.path().join("experiments/crpi-ur5.toml")).unwrap();
    let run = |out: &str| {
        let run = regpipe(&["--quiet", "run", "experiments/crpi-ur5.toml", "--out", out], dir.path());
        assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
        let advice: Value = serde_json::from_slice(&std::fs::read(dir.path().join(out).join("tables/advice.json")).unwrap()).unwrap();
        advice["choice"]["variant"].as_str().unwrap().to_string()
    };
    assert_eq!(run("old"), "least-squares");
    // P02's training touch (rep 1) recorded 3 mm off in x: least squares, the only
    // variant that trains on P02, moves; the annealed 5-point fit does not.
    let seatings = dir.path().join("raw-data/crpi-ur5/seatings.csv");
    let text = std::fs::read_to_string(&seatings).unwrap();
    let shifted: Vec<String> = text
        .lines()
        .map(|line| {
            let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
            if cells[1] == "P02" && cells[2] == "1" {
                cells[3] = format!("{:.3}", cells[3].parse::<f64>().unwrap() + 3.0);
            }
            cells.join(",")
        })
        .collect();
    std::fs::write(&seatings, shifted.join("\n") + "\n").unwrap();
    assert_eq!(run("new"), "sa-5pt");

    let out = diff(dir.path(), &[]);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let changed: Vec<&str> = out.stdout.lines().filter(|l| l.starts_with("advice ") && l.contains("choice.variant")).collect();
    assert_eq!(changed.len(), 1, "{}", out.stdout);
    assert!(changed[0].contains("least-squares") && changed[0].contains("sa-5pt"), "{}", changed[0]);
}

/// The crpi-ur5 raw data and experiment in a temporary folder, run into `reports/crpi-ur5`:
/// the committed report `verify` compares a run on edited data against.
fn crpi_with_report() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_recursive(&repo().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(repo().join("experiments/crpi-ur5.toml"), dir.path().join("experiments/crpi-ur5.toml")).unwrap();
    run_into(dir.path(), "reports/crpi-ur5");
    dir
}

fn run_into(dir: &Path, out: &str) {
    let run = regpipe(&["--quiet", "run", "experiments/crpi-ur5.toml", "--out", out], dir);
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
}

/// Rewrites each site of the copied site file (`site,x_mm,y_mm,z_mm`) through `motion`.
fn move_sites(dir: &Path, motion: impl Fn(&str, [f64; 3]) -> [f64; 3]) {
    let file = dir.join("raw-data/crpi-ur5/sites.csv");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    let mut moved = vec![lines.next().unwrap().to_string()];
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let xyz = [1, 2, 3].map(|i| cells[i].parse::<f64>().unwrap());
        // `+ 0.0` turns a -0 into 0.
        let [x, y, z] = motion(cells[0], xyz).map(|v| v + 0.0);
        moved.push(format!("{},{x},{y},{z}", cells[0]));
    }
    std::fs::write(&file, moved.join("\n") + "\n").unwrap();
}

/// `regpipe verify` against `reports/crpi-ur5`, as on GitHub Actions (with a step summary)
/// or, with `None`, outside it whatever the environment running the tests.
fn verify(dir: &Path, step_summary: Option<&Path>) -> common::Output {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_regpipe"));
    command.args(["verify", "experiments/crpi-ur5.toml"]).current_dir(dir);
    match step_summary {
        Some(summary) => command.env("GITHUB_ACTIONS", "true").env("GITHUB_STEP_SUMMARY", summary),
        None => command.env_remove("GITHUB_ACTIONS").env_remove("GITHUB_STEP_SUMMARY"),
    };
    let out = command.output().unwrap();
    common::Output {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Every transform of the crpi-ur5 report, in `registrations.json`'s order.
const POSES: [&str; 8] = [
    "3pt-p01-p08-p03",
    "3pt-p01-p05-p02",
    "5pt-combinatorial",
    "sa-5pt",
    "least-squares",
    "clustering kernel 1",
    "clustering kernel 2",
    "ls-residual-field base pose",
];

/// The translation (mm) and rotation (mrad) a text line gives for `pose`.
fn pose_line(line: &str, pose: &str) -> (f64, f64) {
    let rest = line.strip_prefix(&format!("pose {pose}: translation ")).unwrap_or_else(|| panic!("not pose {pose}: {line}"));
    let (t, r) = rest.strip_suffix(" mrad").and_then(|r| r.split_once(" mm, rotation ")).unwrap_or_else(|| panic!("{line}"));
    (t.parse().unwrap(), r.parse().unwrap())
}

/// The errors do not change when the whole board turns, so before poses were compared
/// `verify` said "no differences" here.
#[test]
fn a_site_file_turned_a_quarter_turn_names_every_pose_in_the_first_lines() {
    let dir = crpi_with_report();
    move_sites(dir.path(), |_, [x, y, z]| [-y, x, z]);
    let out = verify(dir.path(), None);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert!(lines[1].starts_with("changed: ") && lines[1].ends_with(", 8 poses, 1 input file"), "{}", out.stdout);
    assert!(lines[2].starts_with("input ../raw-data/crpi-ur5/sites.csv: sha256 a677e0f9ff1e -> "), "{}", out.stdout);
    for (line, pose) in lines[3..11].iter().zip(POSES) {
        let (translation, rotation) = pose_line(line, pose);
        // Every fit turns by 90°; the combinatorial picks and the averaged kernels a little more.
        assert!((rotation - 1e3 * std::f64::consts::FRAC_PI_2).abs() < 0.2, "{line}");
        assert!(translation > 1.0, "{line}");
    }
}

#[test]
fn a_site_file_shifted_1_mm_moves_every_pose_1_mm() {
    let dir = crpi_with_report();
    move_sites(dir.path(), |_, [x, y, z]| [x + 1.0, y, z]);
    run_into(dir.path(), "new");
    let out = regpipe(&["diff", "reports/crpi-ur5", "new"], dir.path());
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert!(lines[1].ends_with(", 8 poses, 1 input file"), "{}", out.stdout);
    assert!(lines[2].starts_with("input ../raw-data/crpi-ur5/sites.csv: "), "{}", out.stdout);
    for (line, pose) in lines[3..11].iter().zip(POSES) {
        assert_eq!(*line, format!("pose {pose}: translation 1.000000 mm, rotation 0.000000 mrad"));
    }
    let json = regpipe(&["diff", "reports/crpi-ur5", "new", "--format", "json"], dir.path());
    let doc: Value = serde_json::from_str(&json.stdout).unwrap();
    for pose in doc["poses"].as_array().unwrap() {
        assert!((pose["translation_mm"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{pose}");
        assert!(pose["rotation_mrad"].as_f64().unwrap() < 1e-6, "{pose}");
    }
}

/// A 1 µm move of one site changes nearly every number a little: the count comes first, the
/// step summary fits a GitHub comment and the annotations stop at ten and the count.
#[test]
fn a_one_micrometre_move_is_counted_first_and_kept_short_on_github_actions() {
    let dir = crpi_with_report();
    move_sites(dir.path(), |site, [x, y, z]| [if site == "P01" { x + 1e-3 } else { x }, y, z]);
    let summary = dir.path().join("summary.md");
    let out = verify(dir.path(), Some(&summary));
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert!(lines[1].starts_with("changed: ") && lines[1].ends_with(" poses, 1 input file"), "{}", lines[1]);
    let errors: Vec<&str> = lines.iter().copied().filter(|l| l.starts_with("::error")).collect();
    assert_eq!(errors.len(), 11, "{}", errors.join("\n"));
    assert!(
        errors[0].starts_with("::error file=reports/crpi-ur5/manifest.json,title=input ../raw-data/crpi-ur5/sites.csv::sha256 a677e0f9ff1e -> "),
        "{}",
        errors[0]
    );
    assert!(errors[1].starts_with("::error file=reports/crpi-ur5/registrations.json,title=pose 3pt-p01-p08-p03::translation "), "{}", errors[1]);
    let listed = lines.len() - 2 - errors.len();
    assert!(listed > 100, "{}", out.stdout);
    assert_eq!(errors[10], format!("::error title=regpipe verify crpi-ur5::{}; 10 of {listed} annotated, `regpipe diff --format json` lists all", lines[1]));

    let md = std::fs::read_to_string(&summary).unwrap();
    assert!(md.len() <= 60_000, "{}", md.len());
    assert!(md.contains(&format!("\n\n{}\n", lines[1])), "the count line leads: {}", &md[..500]);
    assert!(md.contains("changes left out to keep this under 60000 characters; `regpipe diff --format json` has the full list."), "{}", &md[md.len() - 300..]);
}

/// Every number of every table a little off: far more changes than a pull request comment
/// holds, so the Markdown stops and says how many it left out.
#[test]
fn a_long_markdown_list_stops_before_60000_characters_and_says_what_it_left_out() {
    let dir = two_copies();
    fn nudge(v: &mut Value) {
        match v {
            Value::Number(n) if n.is_f64() => *v = (n.as_f64().unwrap() * (1.0 + 1e-6) + 1e-6).into(),
            Value::Array(items) => items.iter_mut().for_each(nudge),
            Value::Object(map) => map.values_mut().for_each(nudge),
            _ => {}
        }
    }
    for entry in std::fs::read_dir(dir.path().join("new/tables")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "json") {
            edit_json(&path, nudge);
        }
    }
    let text = diff(dir.path(), &[]);
    assert_eq!(text.code, 1);
    let total = text.stdout.lines().count() - 2;
    let md = diff(dir.path(), &["--format", "md"]);
    assert_eq!(md.code, 1);
    assert!(md.stdout.len() <= 60_000 && md.stdout.len() > 50_000, "{}", md.stdout.len());
    let shown = md.stdout.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| table |")).count();
    assert!(shown < total, "{shown} of {total}");
    assert!(md.stdout.ends_with(&format!(
        "_{} of {total} changes left out to keep this under 60000 characters; `regpipe diff --format json` has the full list._\n",
        total - shown
    )));
    let json: Value = serde_json::from_str(&diff(dir.path(), &["--format", "json"]).stdout).unwrap();
    assert_eq!(json["differences"].as_array().unwrap().len(), total);
}

#[test]
fn a_moved_or_missing_pose_is_named_and_pose_tolerances_come_from_the_experiment() {
    let dir = two_copies();
    copy_recursive(&repo().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    let text = std::fs::read_to_string(repo().join("experiments/crpi-ur5.toml")).unwrap();
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    let experiment = dir.path().join("experiments/crpi-ur5.toml");
    let registrations = dir.path().join("new/registrations.json");
    edit_json(&registrations, |v| {
        let least_squares = v["variants"].as_array_mut().unwrap().iter_mut().find(|v| v["id"] == "least-squares").unwrap();
        least_squares["matrix"][0][3] = (least_squares["matrix"][0][3].as_f64().unwrap() + 5e-4).into();
    });
    let out = diff(dir.path(), &[]);
    assert_eq!(out.code, 1, "{}{}", out.stdout, out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines[1], "changed: 0 tables, 0 rows, 0 fields (0 outside the run's own uncertainty), 1 pose, 0 input files");
    let (translation, rotation) = pose_line(lines[2], "least-squares");
    assert!((translation - 5e-4).abs() < 1e-9 && rotation == 0.0, "{}", lines[2]);

    std::fs::write(&experiment, format!("{text}\n[check]\npose_mm = 1e-3\n")).unwrap();
    assert_eq!(diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml"]).code, 0);
    std::fs::write(&experiment, format!("{text}\n[check]\npose_mrad = -1.0\n")).unwrap();
    rejects(&diff(dir.path(), &["--experiment", "experiments/crpi-ur5.toml"]), &["crpi-ur5.toml", "check.pose_mrad", "non-negative"]);

    edit_json(&registrations, |v| {
        let variants = v["variants"].as_array_mut().unwrap();
        variants.iter_mut().find(|v| v["id"] == "clustering").unwrap()["kernels"].as_array_mut().unwrap().pop();
        variants.retain(|v| v["id"] != "sa-5pt");
    });
    let out = diff(dir.path(), &[]);
    assert!(out.stdout.contains("\npose sa-5pt: removed\n") && out.stdout.contains("\npose clustering kernel 2: removed\n"), "{}", out.stdout);
    let md = diff(dir.path(), &["--format", "md"]);
    assert!(md.stdout.contains("| least-squares | changed | 5.000e-4 | 0.000000 |"), "{}", md.stdout);
    let html = diff(dir.path(), &["--format", "html"]);
    assert!(html.stdout.contains("<h2>Poses</h2>") && html.stdout.contains("<td>clustering kernel 2</td><td>removed</td>"), "{}", html.stdout);

    edit_json(&registrations, |v| v["variants"][0]["matrix"] = serde_json::json!([[1, 0, 0], [0, 1, 0]]));
    rejects(&diff(dir.path(), &[]), &["registrations.json", "variants[0].matrix", "4x4"]);
    std::fs::write(&registrations, "{\"variants\": 3}").unwrap();
    rejects(&diff(dir.path(), &[]), &["registrations.json", "variants", "array"]);
}
