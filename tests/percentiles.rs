//! Where the paper sits among an ensemble's members (SPEC §18): every fraction in
//! `summary.json` is a direct count over `members.csv`, the grid's most typical point is
//! the one a brute-force search over the members picks, Section V's r from a member's rows
//! is the study's own, and bad grids end with exit 2 or a note.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use regpipe::ensemble::{Ensemble, percentiles, study_member};
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// An ensemble file over the committed tase2018 testbed (or `testbed`) and experiment.
fn ensemble_file(dir: &Path, name: &str, testbed: &str, body: &str) -> PathBuf {
    let experiments = root().join("experiments");
    let text = format!(
        "[ensemble]\nid = \"{name}\"\ntestbed = \"{}\"\nexperiment = \"{}\"\n{body}",
        experiments.join(testbed).display(),
        experiments.join("tase2018.toml").display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn run(file: &Path, out: &Path) {
    let result = common::regpipe(&["--quiet", "ensemble", file.to_str().unwrap(), "--out", out.to_str().unwrap()], out.parent().unwrap());
    assert_eq!(result.code, 0, "{}", result.stderr);
}

/// `members.csv` as rows of named cells.
fn members(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("members.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines.map(|line| header.iter().cloned().zip(line.split(',').map(|c| c.trim_matches('"').to_string())).collect()).collect()
}

fn number(row: &BTreeMap<String, String>, column: &str) -> Option<f64> {
    row.get(column).filter(|c| !c.is_empty()).map(|c| c.parse().unwrap())
}

/// Pearson r, written out.
fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let syy: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// The member's values of one `paper_percentiles` entry, straight from its csv rows.
fn values(rows: &[&BTreeMap<String, String>], entry: &Value) -> Vec<f64> {
    let field = entry["field"].as_str().unwrap();
    match entry["variant"].as_str() {
        // PS as the paper prints it, rounded up to 3 decimals.
        Some(variant) if field == "ps" => {
            rows.iter().filter(|r| r["variant"] == variant).filter_map(|r| number(r, field)).map(|ps| regpipe::stats::ps_display(ps).parse().unwrap()).collect()
        }
        Some(variant) => rows.iter().filter(|r| r["variant"] == variant).filter_map(|r| number(r, field)).collect(),
        None => {
            let error = if field == "r_max_error" { "max_mm" } else { "mean_mm" };
            let mut by_member: BTreeMap<&str, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
            for r in rows {
                if let (Some(s), Some(e)) = (number(r, "successes"), number(r, error)) {
                    let m = by_member.entry(r["member"].as_str()).or_default();
                    m.0.push(s);
                    m.1.push(e);
                }
            }
            by_member.values().filter_map(|(s, e)| pearson(s, e)).collect()
        }
    }
}

/// Every entry of `paper_percentiles` against a direct count over `rows`.
fn check_counts(entries: &Value, rows: &[&BTreeMap<String, String>], what: &str) {
    let entries = entries.as_array().unwrap();
    assert!(!entries.is_empty(), "{what}: no percentiles");
    for e in entries {
        let paper = e["paper"].as_f64().unwrap();
        let values = values(rows, e);
        let n = values.len() as f64;
        let below = values.iter().filter(|&&v| v <= paper).count() as f64 / n;
        let above = values.iter().filter(|&&v| v >= paper).count() as f64 / n;
        let typicality = (2.0 * below.min(above)).min(1.0);
        if e["table"] == "section5" {
            // r recomputed here in another order of operations: equal to the last bits.
            assert!((e["fraction_at_or_below"].as_f64().unwrap() - below).abs() < 1e-12, "{what}: {e}");
        } else {
            assert_eq!(e["fraction_at_or_below"].as_f64().unwrap(), below, "{what}: {e}");
            assert_eq!(e["typicality"].as_f64().unwrap(), typicality, "{what}: {e}");
        }
        assert_eq!(e["outside_central_95"].as_bool().unwrap(), e["typicality"].as_f64().unwrap() < 0.05, "{what}: {e}");
    }
    let tables: Vec<(&str, &str)> = entries.iter().map(|e| (e["table"].as_str().unwrap(), e["field"].as_str().unwrap())).collect();
    for expected in [
        ("table1", "r"),
        ("table2", "mean_mm"),
        ("table2", "variance_mm2"),
        ("table3", "max_mm"),
        ("table3", "successes"),
        ("table3", "ps"),
        ("section5", "r_max_error"),
    ] {
        assert!(tables.contains(&expected), "{what}: {expected:?} missing");
    }
}

/// The joint typicality by its definition (docs/methods.md): every vector's sorted
/// typicalities against all the others, compared in order; the paper counts itself.
fn joint_by_brute_force(paper: &[f64], members: &[Vec<f64>]) -> f64 {
    let mut all = members.to_vec();
    all.push(paper.to_vec());
    let profile = |i: usize| {
        let mut t: Vec<f64> = (0..paper.len())
            .map(|d| {
                let x = all[i][d];
                let others = all.len() as f64 - 1.0;
                let below = (0..all.len()).filter(|&j| j != i && all[j][d] <= x).count() as f64 / others;
                let above = (0..all.len()).filter(|&j| j != i && all[j][d] >= x).count() as f64 / others;
                (2.0 * below.min(above)).min(1.0)
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t
    };
    let p = profile(all.len() - 1);
    (0..all.len()).filter(|&i| profile(i) <= p).count() as f64 / all.len() as f64
}

#[test]
fn percentiles_and_the_most_typical_point_are_counts_over_members_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let file = ensemble_file(
        tmp.path(),
        "grid",
        "tase2018-testbed.toml",
        "seeds = { first = 2018, count = 5 }\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = [0.3, 1.5]\n[[ensemble.vary]]\nparameter = \"errors.seating_mm\"\nvalues = [0.02, 0.16]\n",
    );
    let out = tmp.path().join("out");
    run(&file, &out);
    check_report(&out, 4, 5);
}

/// The committed reports: the whole ensemble's and the grid's numbers are the counts over
/// their own `members.csv`, the grid's best point the brute-force search's.
#[test]
fn the_committed_ensembles_place_the_paper_by_their_members() {
    check_report(&root().join("reports/tase2018-ensemble"), 0, 1000);
    check_report(&root().join("reports/tase2018-grid"), 27, 200);
    let summary = json(&root().join("reports/tase2018-grid/summary.json"));
    assert_eq!(summary["members"], 5400);
    let varied: Vec<&str> = summary["grid"].as_array().unwrap().iter().map(|g| g["parameter"].as_str().unwrap()).collect();
    assert_eq!(varied, ["errors.bow_mm", "errors.joint_offset_rad", "errors.seating_mm"]);
    // Each parameter's effect on each variant's median.
    for s in summary["sensitivity"].as_array().unwrap() {
        assert_eq!(s["by_parameter"].as_array().unwrap().len(), 3, "{s}");
        assert!(s["strongest"].is_string(), "{s}");
    }
}

/// `out`'s `summary.json` against its `members.csv`: every percentile (overall and per
/// grid point) by a direct count, every joint typicality by brute force, the most typical
/// point by a search over them.
fn check_report(out: &Path, grid_points: usize, per_point: usize) {
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    // SPEC §18's fields, in its order (serde_json's Value would sort them).
    let first = &text[text.find("\"paper_percentiles\": [").unwrap()..];
    let first = &first[..first.find('}').unwrap()];
    let keys: Vec<&str> = first.lines().skip(2).filter_map(|l| l.trim_start().strip_prefix('"')?.split_once("\":").map(|(k, _)| k)).collect();
    assert_eq!(keys, ["table", "variant", "field", "paper", "fraction_at_or_below", "typicality", "outside_central_95"], "{first}");
    let summary: Value = serde_json::from_str(&text).unwrap();
    let rows = members(out);
    let all: Vec<&BTreeMap<String, String>> = rows.iter().collect();
    check_counts(&summary["paper_percentiles"], &all, "all members");
    assert_eq!(summary["paper_percentiles_skipped"], Value::Array(Vec::new()));
    // The seven Table II means in the paper's values, in the experiment's variant order.
    let means: Vec<(String, f64)> = summary["paper_percentiles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["table"] == "table2" && e["field"] == "mean_mm")
        .map(|e| (e["variant"].as_str().unwrap().to_string(), e["paper"].as_f64().unwrap()))
        .collect();
    assert_eq!(means.len(), 7);
    let paper: Vec<f64> = means.iter().map(|m| m.1).collect();
    let vectors = |rows: &[&BTreeMap<String, String>]| -> Vec<Vec<f64>> {
        rows.chunks(7)
            .map(|member| means.iter().map(|(v, _)| number(member.iter().find(|r| &r["variant"] == v).unwrap(), "mean_mm").unwrap()).collect())
            .collect()
    };
    assert_eq!(summary["joint_typicality"].as_f64().unwrap(), joint_by_brute_force(&paper, &vectors(&all)));

    let points = summary["grid_points"].as_array().unwrap();
    assert_eq!(points.len(), grid_points);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("Where the paper sits among the testbeds"), "the page lacks the place");
    // A grid's histograms pool its points: their marks carry no share below the paper.
    if grid_points == 0 {
        assert!(html.contains(" %)</text>"), "the histograms' marks carry no percentile");
    } else {
        assert!(!html.contains(" %)</text>") && html.contains("so the share below the paper is not shown"), "a grid's histograms carry a pooled percentile");
    }
    if grid_points == 0 {
        assert_eq!(summary["grid_typicality"], Value::Null);
        return;
    }
    let mut best: Option<(usize, f64, usize)> = None;
    for (k, point) in points.iter().enumerate() {
        let values: Vec<(String, f64)> =
            point["parameters"].as_array().unwrap().iter().map(|p| (p["parameter"].as_str().unwrap().to_string(), p["value"].as_f64().unwrap())).collect();
        let here: Vec<&BTreeMap<String, String>> = rows.iter().filter(|r| values.iter().all(|(p, v)| number(r, p) == Some(*v))).collect();
        assert_eq!(here.len(), per_point * 7);
        check_counts(&point["paper_percentiles"], &here, &format!("point {k}"));
        let joint = joint_by_brute_force(&paper, &vectors(&here));
        assert_eq!(point["joint_typicality"].as_f64().unwrap(), joint, "point {k}");
        let typical = point["paper_percentiles"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["table"] == "table2" && e["field"] == "mean_mm" && e["typicality"].as_f64().unwrap() >= 0.05)
            .count();
        if best.is_none_or(|(_, j, c)| joint > j || (joint == j && typical > c)) {
            best = Some((k, joint, typical));
        }
    }
    let (k, joint, _) = best.unwrap();
    let grid = &summary["grid_typicality"];
    assert_eq!(grid["most_typical_point"].as_u64(), Some(k as u64));
    assert_eq!(grid["joint_typicality"].as_f64(), Some(joint));
    assert_eq!(grid["parameters"], points[k]["parameters"]);
    assert_eq!(grid["three_point"], serde_json::json!(["small-3pt", "large-3pt"]));
    assert_eq!(grid["refined"].as_array().unwrap().len(), 5);
    assert_eq!(summary["sensitivity"].as_array().unwrap().len(), 7);
    assert!(html.contains("The paper is most typical at <b>"), "the page does not name the most typical point");
}

#[test]
fn section_v_from_a_members_rows_is_the_studys_own() {
    let ensemble = Ensemble::load(&root().join("experiments/tase2018-ensemble.toml")).unwrap();
    let context = regpipe::ensemble::context(&ensemble).unwrap();
    let (numbers, skipped) = percentiles::paper_numbers(&context);
    assert!(skipped.is_empty(), "{skipped:?}");
    for index in [0, 3] {
        let spec = ensemble.member(index);
        let study = study_member(&ensemble, &spec).unwrap();
        let record = study.record(&spec);
        let section5 = study.section5.clone().unwrap();
        for (field, study_r) in [("r_max_error", section5.r_max_error), ("r_mean_error", section5.r_mean_error)] {
            let n = numbers.iter().find(|n| n.table == "section5" && n.field == field).unwrap();
            let from_rows = n.value(&record).unwrap();
            assert!((from_rows - study_r.unwrap()).abs() < 1e-12, "member {index} {field}: {from_rows} against {study_r:?}");
        }
    }
}

fn fails(args: &[&str], cwd: &Path, expected: &[&str]) {
    let out = common::regpipe(args, cwd);
    assert_eq!(out.code, 2, "regpipe {args:?}: {}", out.stderr);
    assert_eq!(out.stderr.lines().count(), 1, "{}", out.stderr);
    for e in expected {
        assert!(out.stderr.contains(e), "expected {e:?} in {}", out.stderr);
    }
}

#[test]
fn a_grid_parameter_the_testbed_lacks_is_exit_2_naming_file_line_and_the_valid_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // crpi-ur5's testbed has no [peg] table, so no peg parameters.
    let peg = ensemble_file(
        dir,
        "peg",
        "crpi-ur5-testbed.toml",
        "seeds = { first = 1, count = 1 }\n[[ensemble.vary]]\nparameter = \"peg.trial_noise_mm\"\nvalues = [0.1]\n",
    );
    fails(
        &["ensemble", peg.to_str().unwrap()],
        dir,
        &[
            "peg.toml: line 7",
            "`ensemble.vary[0].parameter`",
            "`peg.trial_noise_mm` is not in",
            "crpi-ur5-testbed.toml (it has no [peg] table)",
            "expected one of robot.tool_length_mm,",
            "errors.encoder_rad",
        ],
    );
    let out = common::regpipe(&["ensemble", peg.to_str().unwrap()], dir);
    assert!(!out.stderr.contains("peg.tolerance"), "peg parameters listed as valid: {}", out.stderr);
    let unknown = ensemble_file(
        dir,
        "unknown",
        "tase2018-testbed.toml",
        "seeds = { first = 1, count = 1 }\n[[ensemble.vary]]\nparameter = \"errors.bow\"\nvalues = [0.1]\n",
    );
    fails(
        &["ensemble", unknown.to_str().unwrap()],
        dir,
        &["unknown.toml: line 7", "unknown testbed parameter `errors.bow`", "errors.bow_mm", "peg.trial_noise_mm"],
    );
    let twice = ensemble_file(
        dir,
        "twice",
        "tase2018-testbed.toml",
        "seeds = { first = 1, count = 1 }\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = [0.5, 0.9, 0.5]\n",
    );
    fails(&["ensemble", twice.to_str().unwrap()], dir, &["twice.toml: line 8", "`ensemble.vary[0].values`: 0.5 is listed twice"]);
}

#[test]
fn more_than_three_varied_parameters_leave_the_joint_table_out_with_a_note() {
    let tmp = tempfile::tempdir().unwrap();
    let vary: String = [("errors.bow_mm", 0.9), ("errors.seating_mm", 0.08), ("errors.joint_offset_rad", 0.00035), ("errors.collimator_mm", 0.15)]
        .iter()
        .map(|(p, v)| format!("[[ensemble.vary]]\nparameter = \"{p}\"\nvalues = [{v}]\n"))
        .collect();
    let file = ensemble_file(tmp.path(), "four", "tase2018-testbed.toml", &format!("seeds = {{ first = 2018, count = 2 }}\n{vary}"));
    let out = tmp.path().join("out");
    run(&file, &out);
    let summary = json(&out.join("summary.json"));
    let grid = &summary["grid_typicality"];
    assert_eq!(grid["most_typical_point"], Value::Null);
    assert!(grid["note"].as_str().unwrap().contains("4 parameters are varied, it covers grids of at most 3"), "{grid}");
    let point = &summary["grid_points"][0];
    assert_eq!(point["joint_typicality"], Value::Null);
    // The percentiles themselves are still there, per point and over all members.
    assert_eq!(point["paper_percentiles"].as_array().unwrap().len(), summary["paper_percentiles"].as_array().unwrap().len());
    assert!(summary["joint_typicality"].is_f64());
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("<p class=\"note\">the joint table is left out: 4 parameters are varied"), "no note on the page");
}

/// numpy's median ("linear"), written out.
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n % 2 == 1 { sorted[n / 2] } else { (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0 }
}

/// Each of the paper's effects in the committed ensemble's `summary.json` by a direct count
/// over its `members.csv`: every member's gain mean(b) − mean(a) against the paper's gain,
/// the paper's Table II means read from `paper/published.toml`.
#[test]
fn the_paper_effects_are_counts_over_members_csv() {
    let report = root().join("reports/tase2018-ensemble");
    let summary = json(&report.join("summary.json"));
    let rows = members(&report);
    let published: toml::Value = toml::from_str(&std::fs::read_to_string(root().join("paper/published.toml")).unwrap()).unwrap();
    let order: Vec<&str> = published["table2"]["order"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    let paper_means: Vec<f64> = published["table2"]["mean_mm"].as_array().unwrap().iter().map(|m| m.as_float().unwrap()).collect();
    let paper_mean = |variant: &str| {
        let label = &rows.iter().find(|r| r["variant"] == variant).unwrap()["label"];
        paper_means[order.iter().position(|l| l == label).unwrap()]
    };
    let effects = summary["paper_effects"].as_array().unwrap();
    let sources: Vec<&str> = effects.iter().map(|e| e["source"].as_str().unwrap()).collect();
    let named = |what: &str| sources.iter().any(|s| s.split("; ").any(|part| part == what));
    assert!(named("conclusion 1") && named("conclusion 2") && named("conclusion 3") && named("table2 star"), "{sources:?}");
    // A pair is listed once, with every source it has.
    let pairs: std::collections::BTreeSet<(&str, &str)> = effects.iter().map(|e| (e["a"].as_str().unwrap(), e["b"].as_str().unwrap())).collect();
    assert_eq!(pairs.len(), effects.len(), "{sources:?}");
    assert_eq!(summary["tuned"], serde_json::json!(["table2.mean_mm"]));
    for e in effects {
        let (a, b) = (e["a"].as_str().unwrap(), e["b"].as_str().unwrap());
        let mean_of = |variant: &str| -> BTreeMap<String, f64> {
            rows.iter().filter(|r| r["variant"] == variant).map(|r| (r["member"].clone(), number(r, "mean_mm").unwrap())).collect()
        };
        let (means_a, means_b) = (mean_of(a), mean_of(b));
        assert_eq!(means_a.len(), 1000, "{e}");
        let gains: Vec<f64> = means_a.iter().map(|(member, mean_a)| means_b[member] - mean_a).collect();
        let paper_gain = paper_mean(b) - paper_mean(a);
        assert!((e["paper_diff_mm"].as_f64().unwrap() - paper_gain).abs() < 1e-12, "{e}");
        let at_least = gains.iter().filter(|&&g| g >= paper_gain).count() as f64 / gains.len() as f64;
        assert_eq!(e["fraction_at_least"].as_f64().unwrap(), at_least, "{e}");
        assert!((e["median_diff_mm"].as_f64().unwrap() - median(&gains)).abs() < 1e-12, "{e}");
    }
    // The SA gain on Small 3-point: the paper's 0.412 mm in 1.0 % of the testbeds.
    let small = effects.iter().find(|e| e["a"] == "sa-small-3pt" && e["b"] == "small-3pt").unwrap();
    assert_eq!(small["fraction_at_least"].as_f64(), Some(0.01));
}
