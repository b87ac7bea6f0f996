//! The testbed simulator's calibration (`docs/methods.md`), checked on the committed dataset: the
//! seven variants at the paper's magnitudes, the paper's peg success counts, and the same
//! simulated arm on the crpi-ur5 layout against the real crpi-ur5 measurements.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::regpipe;
use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `regpipe run <experiment> --out <out>` from the project root and returns the rows of
/// `tables/<table>.json` for each table asked.
fn run_tables(experiment: &Path, out: &Path, tables: &[&str]) -> Vec<Vec<Value>> {
    let result = regpipe(&["run", experiment.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"], &root());
    assert_eq!(result.code, 0, "{}", result.stderr);
    tables
        .iter()
        .map(|table| {
            let text = std::fs::read_to_string(out.join("tables").join(format!("{table}.json"))).unwrap();
            let json: Value = serde_json::from_str(&text).unwrap();
            json["rows"].as_array().unwrap().clone()
        })
        .collect()
}

fn by_variant<'a>(rows: &'a [Value], field: &str) -> BTreeMap<&'a str, f64> {
    rows.iter().map(|r| (r["variant"].as_str().unwrap(), r[field].as_f64().unwrap())).collect()
}

#[test]
fn the_tase2018_variants_land_at_the_papers_magnitudes() {
    let out = tempfile::tempdir().unwrap();
    let tables = run_tables(&root().join("experiments/tase2018.toml"), &out.path().join("report"), &["table1", "table2"]);
    let means = by_variant(&tables[1], "mean_mm");
    assert_eq!(means.len(), 7, "{means:?}");

    // Paper: Small 3-point 1.006 mm (seed 2018 is one draw: the bow is set so that the
    // paper is typical of the ensemble, `the_paper_is_typical_of_the_committed_ensemble`).
    let small = means["small-3pt"];
    assert!((0.6..=1.2).contains(&small), "Small 3-point mean {small} mm, expected 0.6-1.2 ({means:?})");

    // Paper: the best variants 0.38-0.42 mm.
    let (best, best_mean) = means.iter().min_by(|a, b| a.1.total_cmp(b.1)).unwrap();
    assert!((0.3..=0.5).contains(best_mean), "best variant {best} at {best_mean} mm, expected 0.3-0.5 ({means:?})");

    // Paper Table I: r = 0.855 for Small 3-point, significant.
    let row = tables[0].iter().find(|r| r["variant"] == "small-3pt").unwrap();
    let (r, p) = (row["r"].as_f64().unwrap(), row["p"].as_f64().unwrap());
    assert!(r > 0.5 && p < 0.001, "Small 3-point error vs distance: r {r}, p {p}");
    assert_eq!(row["significant"], Value::Bool(true));

    // Paper Table II: the larger pattern and more points help (Large 3-point / Small 3-point
    // = 0.69, Large 5-point below Large 3-point).
    let (large, five) = (means["large-3pt"], means["large-5pt"]);
    assert!(large < 0.85 * small, "Large 3-point {large} mm is not clearly below Small 3-point {small} mm");
    assert!(five < large, "Large 5-point {five} mm is not below Large 3-point {large} mm");
}

#[test]
fn the_peg_success_counts_are_the_papers() {
    let text = std::fs::read_to_string(root().join("raw-data/tase2018/peg_trials.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (variant_at, success_at) = (header.iter().position(|c| *c == "variant").unwrap(), header.iter().position(|c| *c == "success").unwrap());
    let mut counts: BTreeMap<String, (u32, u32)> = BTreeMap::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let entry = counts.entry(cells[variant_at].to_string()).or_default();
        entry.0 += 1;
        entry.1 += u32::from(cells[success_at] == "1");
    }
    // Table III order: Large 3-point, Small 3-point, SA Large 3-point, SA Small 3-point,
    // Large 5-point, Clustering, SA Large 5-point.
    let expected =
        [("large-3pt", 79), ("small-3pt", 105), ("sa-large-3pt", 139), ("sa-small-3pt", 149), ("large-5pt", 150), ("clustering", 160), ("sa-large-5pt", 160)];
    assert_eq!(counts.len(), expected.len(), "{counts:?}");
    for (variant, successes) in expected {
        assert_eq!(counts[variant], (160, successes), "{variant}");
    }
}

#[test]
fn the_simulated_arm_on_the_crpi_layout_errs_like_the_real_robot() {
    let dir = tempfile::tempdir().unwrap();
    let real = run_tables(&root().join("experiments/crpi-ur5.toml"), &dir.path().join("real"), &["table2"]);
    let real = by_variant(&real[0], "mean_mm");
    assert!((real["least-squares"] - 0.489).abs() < 0.0005, "{real:?}");
    assert!((real["3pt-p01-p08-p03"] - 0.534).abs() < 0.0005, "{real:?}");

    // The same experiment on the simulated crpi-ur5 data set.
    let simulated_data = dir.path().join("crpi-sim");
    let testbed = root().join("experiments/crpi-ur5-testbed.toml");
    let out = regpipe(&["simulate", testbed.to_str().unwrap(), "--out", simulated_data.to_str().unwrap()], &root());
    assert_eq!(out.code, 0, "{}", out.stderr);
    let experiment = std::fs::read_to_string(root().join("experiments/crpi-ur5.toml")).unwrap();
    let dataset_line = experiment.lines().find(|l| l.starts_with("dataset = ")).unwrap();
    let experiment = experiment.replacen(dataset_line, "dataset = \"crpi-sim\"", 1);
    let simulated_experiment = dir.path().join("crpi-ur5-sim.toml");
    std::fs::write(&simulated_experiment, experiment).unwrap();
    let simulated = run_tables(&simulated_experiment, &dir.path().join("sim-report"), &["table2"]);
    let simulated = by_variant(&simulated[0], "mean_mm");

    for variant in ["least-squares", "3pt-p01-p08-p03"] {
        let ratio = simulated[variant] / real[variant];
        assert!(
            (1.0 / 1.5..=1.5).contains(&ratio),
            "{variant}: simulated {} mm vs real {} mm (ratio {ratio}), expected within a factor 1.5",
            simulated[variant],
            real[variant]
        );
    }
}
