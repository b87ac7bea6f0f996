//! What a new user meets first, end to end on copies of the real UR5 dataset: files in
//! the wrong unit are refused before anything is fitted (exit 2, one line naming the
//! files, the columns and the likely units); one scored seating and touches that repeat
//! exactly give nulls with reasons, not an abort; `--quiet` keeps a command's product;
//! messages name the mistake the file has; the ROS export is a runnable line.

mod common;

use std::path::{Path, PathBuf};

use common::{edit, refused, regpipe};
use serde_json::Value;

const EXPERIMENT: &str = "experiments/crpi-ur5.toml";

/// `raw-data/crpi-ur5` and `experiments/crpi-ur5.toml` in a fresh temporary folder.
fn crpi_ur5() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    common::copy_recursive(&root.join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(root.join(EXPERIMENT), dir.path().join(EXPERIMENT)).unwrap();
    dir
}

fn data(dir: &Path, file: &str) -> PathBuf {
    dir.join("raw-data/crpi-ur5").join(file)
}

/// Rewrites a CSV file row by row (the header kept): `change(columns, fields)`.
fn rewrite(path: &Path, change: impl Fn(&[&str], &mut Vec<String>)) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut out = vec![header.join(",")];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
        change(&header, &mut fields);
        out.push(fields.join(","));
    }
    std::fs::write(path, out.join("\n") + "\n").unwrap();
}

/// Divides the x_mm, y_mm, z_mm columns of `file` by `factor`.
fn in_unit(dir: &Path, file: &str, factor: f64) {
    rewrite(&data(dir, file), |header, fields| {
        for (i, name) in header.iter().enumerate() {
            if name.ends_with("_mm") {
                fields[i] = (fields[i].parse::<f64>().unwrap() / factor).to_string();
            }
        }
    });
}

fn table(dir: &Path, out: &str, name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("tables").join(name)).unwrap()).unwrap()
}

const SEATINGS_IN_METRES: &[&str] = &[
    "raw-data/crpi-ur5/seatings.csv: columns x_mm, y_mm, z_mm: seatings look like metres; sites like millimetres",
    "raw-data/crpi-ur5/sites.csv",
    "scale 1000.",
    "scale_tolerance",
    "by 1000",
];

#[test]
fn seatings_in_metres_are_refused_by_check_run_init_and_export() {
    let dir = crpi_ur5();
    in_unit(dir.path(), "seatings.csv", 1000.0);
    for args in [vec!["check", EXPERIMENT], vec!["run", EXPERIMENT, "--out", "out"], vec!["export", EXPERIMENT, "--variant", "least-squares"]] {
        let out = regpipe(&args, dir.path());
        refused(&out, SEATINGS_IN_METRES);
        assert!(!out.stderr.contains("collinear"), "{}", out.stderr);
    }
    assert!(!dir.path().join("out").exists());
    let init = regpipe(&["init", "raw-data/crpi-ur5", "--train-phase", "verification", "--out", "drafted.toml"], dir.path());
    refused(&init, SEATINGS_IN_METRES);
    assert!(!dir.path().join("drafted.toml").exists());
    // Export says how to go on, and goes on with a warning when told to.
    let export = regpipe(&["export", EXPERIMENT, "--variant", "least-squares"], dir.path());
    assert!(export.stderr.contains("pass --accept-scale"), "{}", export.stderr);
    let accepted = regpipe(&["export", EXPERIMENT, "--variant", "least-squares", "--accept-scale"], dir.path());
    assert_eq!(accepted.code, 0, "{}", accepted.stderr);
    assert!(accepted.stdout.contains("base_in_breadboard"), "{}", accepted.stdout);
    assert_eq!(accepted.stderr.lines().count(), 1, "{}", accepted.stderr);
    assert!(accepted.stderr.starts_with("warning: exported with --accept-scale although ") && accepted.stderr.contains("seatings look like metres"));
}

#[test]
fn seatings_in_inches_are_named_as_inches() {
    let dir = crpi_ur5();
    in_unit(dir.path(), "seatings.csv", 25.4);
    refused(&regpipe(&["check", EXPERIMENT], dir.path()), &["seatings.csv", "seatings look like inches; sites like millimetres", "scale 25.4", "by 25.4"]);
}

#[test]
fn sites_in_metres_are_refused_before_any_triangle_is_judged() {
    let dir = crpi_ur5();
    in_unit(dir.path(), "sites.csv", 1000.0);
    let out = regpipe(&["check", EXPERIMENT], dir.path());
    refused(&out, &["raw-data/crpi-ur5/sites.csv: columns x_mm, y_mm, z_mm: sites look like metres; seatings like millimetres", "(1/999.", "by 1000"]);
    assert!(!out.stderr.contains("pool") && !out.stderr.contains("degenerate"), "{}", out.stderr);
}

#[test]
fn a_scale_tolerance_is_checked_and_obeyed() {
    let dir = crpi_ur5();
    let toml = dir.path().join(EXPERIMENT);
    edit(&toml, "[[variant]]", "[cell]\nscale_tolerance = -1\n\n[[variant]]");
    refused(&regpipe(&["check", EXPERIMENT], dir.path()), &["crpi-ur5.toml", "line 19", "cell.scale_tolerance", "non-negative finite number", "-1"]);
    // The real data fit at about 1.0006: a tolerance of 1e-4 refuses them, naming the scale.
    edit(&toml, "scale_tolerance = -1", "scale_tolerance = 0.0001");
    refused(&regpipe(&["check", EXPERIMENT], dir.path()), &["seatings.csv and raw-data/crpi-ur5/sites.csv", "scale 1.00", "expected 1 within 0.0001"]);
}

#[test]
fn one_scored_seating_gives_a_null_r_with_its_reason() {
    let dir = crpi_ur5();
    rewrite(&data(dir.path(), "seatings.csv"), |_, fields| {
        // Rep 1 of every site trains; rep 2 of P01 alone is scored.
        if fields[2] != "1" && !(fields[2] == "2" && fields[1] == "P01") {
            fields[0] = "unused".into();
        }
    });
    edit(&dir.path().join(EXPERIMENT), "reps = [2, 3, 4, 5, 6, 7, 8, 9, 10]", "reps = [2]");
    let run = regpipe(&["--quiet", "run", EXPERIMENT, "--out", "out"], dir.path());
    assert_eq!(run.code, 0, "{}", run.stderr);
    for row in table(dir.path(), "out", "table1.json")["rows"].as_array().unwrap() {
        assert_eq!((row["n"].as_u64(), &row["r"]), (Some(1), &Value::Null), "{row}");
        assert_eq!(row["reason"], "1 scored seating: a correlation needs at least 3");
    }
}

#[test]
fn touches_that_repeat_exactly_give_no_ratio_but_say_why() {
    let dir = crpi_ur5();
    let text = std::fs::read_to_string(data(dir.path(), "seatings.csv")).unwrap();
    let first: Vec<(String, String)> = text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2] == "1").then(|| (f[1].to_string(), f[3..6].join(",")))
        })
        .collect();
    rewrite(&data(dir.path(), "seatings.csv"), |_, fields| {
        let position = &first.iter().find(|(site, _)| *site == fields[1]).unwrap().1;
        let parts: Vec<String> = position.split(',').map(str::to_string).collect();
        fields.splice(3..6, parts);
    });
    let run = regpipe(&["--quiet", "run", EXPERIMENT, "--out", "out"], dir.path());
    assert_eq!(run.code, 0, "{}", run.stderr);
    let tre = table(dir.path(), "out", "tre.json");
    // Zero to the rounding of the means of identical readings.
    assert!(tre["fle"]["fle_rms_mm"].as_f64().unwrap() < 1e-9, "{}", tre["fle"]);
    for v in tre["variants"].as_array().unwrap() {
        assert_eq!((&v["ratio"], v["note"].as_str()), (&Value::Null, Some("the touches repeat exactly: no noise to predict from")), "{v}");
    }
}

#[test]
fn quiet_keeps_the_commands_product() {
    let dir = crpi_ur5();
    let export = regpipe(&["--quiet", "export", EXPERIMENT, "--variant", "least-squares", "--format", "urscript"], dir.path());
    assert_eq!(export.code, 0, "{}", export.stderr);
    assert!(export.stdout.contains("board_in_base = p["), "{}", export.stdout);
    let check = regpipe(&["--quiet", "check", EXPERIMENT], dir.path());
    assert!(check.code == 0 && check.stdout.contains("10 sites, 100 seatings"), "{}", check.stdout);
    let dag = regpipe(&["--quiet", "dag", EXPERIMENT], dir.path());
    assert!(dag.code == 0 && dag.stdout.contains("register/least-squares"), "{}", dag.stdout);
    // A run's summary line is a note: silenced.
    let run = regpipe(&["--quiet", "run", EXPERIMENT, "--out", "out"], dir.path());
    assert!(run.code == 0 && run.stdout.is_empty(), "{}", run.stdout);
}

#[test]
fn a_misspelt_method_is_named_before_its_base() {
    let dir = crpi_ur5();
    edit(&dir.path().join(EXPERIMENT), "method = \"annealing\"", "method = \"anealing\"");
    let out = regpipe(&["check", EXPERIMENT], dir.path());
    refused(&out, &["crpi-ur5.toml", "line 39", "`method` of variant `sa-5pt`", "unknown method `anealing`", "did you mean `annealing`?"]);
    assert!(!out.stderr.contains("`base`"), "{}", out.stderr);
}

#[test]
fn an_unknown_phase_lists_the_phases_there_are() {
    let dir = crpi_ur5();
    edit(&dir.path().join(EXPERIMENT), "phase = \"verification\"", "phase = \"registration\"");
    refused(
        &regpipe(&["check", EXPERIMENT], dir.path()),
        &[
            "crpi-ur5.toml",
            "line 11",
            "`registration.phase`",
            "unknown phase `registration`",
            "raw-data/crpi-ur5/seatings.csv has phase `verification` (100 seatings)",
        ],
    );
}

#[test]
fn an_unknown_export_variant_suggests_the_nearest() {
    let dir = crpi_ur5();
    refused(
        &regpipe(&["export", EXPERIMENT, "--variant", "least-sqaures"], dir.path()),
        &["crpi-ur5.toml", "no variant `least-sqaures`", "did you mean `least-squares`?"],
    );
}

#[test]
fn the_ros_export_is_a_runnable_line_with_its_parent_frame() {
    let dir = crpi_ur5();
    edit(&dir.path().join(EXPERIMENT), "[[variant]]", "[cell]\nframes = { breadboard = \"table\", robot_base = \"base_link\" }\n\n[[variant]]");
    let out = regpipe(&["export", EXPERIMENT, "--variant", "least-squares", "--format", "ros"], dir.path());
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(
        out.stdout.starts_with("# Variant least-squares: the robot base frame base_link (R, the child) in the breadboard frame table (N, the parent);"),
        "{}",
        out.stdout
    );
    let line = out.stdout.lines().find(|l| !l.starts_with('#')).unwrap();
    let words: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(&words[..4], ["ros2", "run", "tf2_ros", "static_transform_publisher"]);
    let names: Vec<&str> = words[4..].iter().step_by(2).copied().collect();
    assert_eq!(names, ["--x", "--y", "--z", "--roll", "--pitch", "--yaw", "--frame-id", "--child-frame-id"]);
    assert_eq!(&words[words.len() - 3..], ["table", "--child-frame-id", "base_link"]);
    for value in words[5..16].iter().step_by(2) {
        assert!(value.parse::<f64>().is_ok_and(f64::is_finite), "{value} in {line}");
    }
}
