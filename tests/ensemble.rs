//! `regpipe ensemble`: a member is the study `regpipe run` makes (seed 2018 gives the
//! committed tase2018 Tables I and II), the merge of all shards is the unsharded run byte
//! for byte, whatever the thread count, and bad input ends with exit 2 and one message.

mod common;

use std::path::{Path, PathBuf};

use polars::prelude::{ParquetReader, SerReader};
use regpipe::ensemble::{Ensemble, study_member};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A small ensemble over the committed tase2018 testbed and experiment.
fn small(dir: &Path, name: &str, body: &str) -> PathBuf {
    let experiments = root().join("experiments");
    let text = format!(
        "[ensemble]\nid = \"{name}\"\ntestbed = \"{}\"\nexperiment = \"{}\"\n{body}",
        experiments.join("tase2018-testbed.toml").display(),
        experiments.join("tase2018.toml").display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn run(args: &[&str], cwd: &Path) -> common::Output {
    let out = common::regpipe(args, cwd);
    assert_eq!(out.code, 0, "regpipe {args:?}: {}", out.stderr);
    out
}

#[test]
fn the_seed_2018_member_has_the_committed_tase2018_tables_i_and_ii() {
    let ensemble = Ensemble::load(&root().join("experiments/tase2018-ensemble.toml")).unwrap();
    let spec = ensemble.member(0);
    assert_eq!((spec.seed, spec.parameters.len()), (2018, 0));
    let study = study_member(&ensemble, &spec).unwrap();
    let tables = root().join("reports/tase2018/tables");
    assert_eq!(serde_json::to_value(&study.table1).unwrap(), json(&tables.join("table1.json")));
    assert_eq!(serde_json::to_value(&study.table2).unwrap(), json(&tables.join("table2.json")));
    // Table III is on the capture model's own outcomes, not the paper's counts.
    let table3 = study.table3.unwrap();
    assert_eq!(table3.rows.len(), 7);
    assert!(table3.rows.iter().all(|r| r.trials == 160));
    assert_eq!(study.conclusions.len(), 4);
}

#[test]
fn a_member_resolving_its_experiment_once_for_the_pegs_and_the_study_is_the_member_resolving_it_twice() {
    let once = Ensemble::load(&root().join("experiments/tase2018-ensemble.toml")).unwrap();
    let shared = once.sources.peg.as_ref().unwrap();
    assert!(std::sync::Arc::ptr_eq(shared, &once.sources.experiment), "the testbed's pegs are placed by tase2018.toml itself");
    // The same file read again: another source, so the pegs' plan is resolved on its own.
    let mut twice = once.clone();
    twice.sources.peg = Some(std::sync::Arc::new(regpipe::experiment::read_experiment(shared.path()).unwrap()));
    for index in [0, 1] {
        let spec = once.member(index);
        let (a, b) = (study_member(&once, &spec).unwrap(), study_member(&twice, &spec).unwrap());
        // Debug prints every float exactly.
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "member {index}");
    }
}

#[test]
fn merging_every_shard_gives_the_unsharded_outputs_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = small(dir, "small", "seeds = { first = 2018, count = 2 }\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = [0.5, 0.9]\n");
    let file = file.to_str().unwrap();
    let whole = dir.join("whole");
    run(&["--quiet", "--jobs", "1", "ensemble", file, "--out", whole.to_str().unwrap()], dir);
    let mut shards = Vec::new();
    for k in 1..=3 {
        let out = dir.join(format!("s{k}"));
        let text = run(&["--jobs", "2", "ensemble", file, "--shard", &format!("{k}/3"), "--out", out.to_str().unwrap()], dir);
        assert!(text.stdout.contains(&format!("shard {k}/3")), "{}", text.stdout);
        shards.push(out.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged");
    let mut args = vec!["--quiet", "ensemble", "merge"];
    args.extend(shards.iter().rev().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    run(&args, dir);
    common::assert_same_tree(&whole, &merged);

    let names: Vec<String> = common::tree(&whole).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["index.html", "members.csv", "members.parquet", "summary.json"]);
    let summary = json(&whole.join("summary.json"));
    assert_eq!(summary["members"], 4);
    assert_eq!(summary["grid_points"].as_array().unwrap().len(), 2);
    assert_eq!(summary["verdicts"].as_array().unwrap().len(), 4);
    // Every member has one of the four verdicts on each conclusion.
    for v in summary["verdicts"].as_array().unwrap() {
        let counted: u64 = ["contradicted", "inconclusive", "not_assessable"].iter().map(|k| v[*k].as_u64().unwrap()).sum();
        assert_eq!(v["supported"]["count"].as_u64().unwrap() + counted, 4, "{v}");
    }
    // 7 Table I stars, 6 x 3 Table II stars, 7 Table III stars.
    assert_eq!(summary["stars"].as_array().unwrap().len(), 32);
    assert_eq!(summary["variants"].as_array().unwrap().len(), 7);
    let csv = std::fs::read_to_string(whole.join("members.csv")).unwrap();
    assert!(csv.starts_with(
        "member,seed,errors.bow_mm,variant,label,mean_mm,variance_mm2,max_mm,r,r_significant,ks_significant,variance_significant,mean_significant,successes,ps,ps_significant,verdict_1,verdict_2,verdict_3,verdict_4,true_mean_mm,true_max_mm,truth_1,truth_2,truth_3,truth_4\n"
    ), "{csv}");
    assert_eq!(csv.lines().count(), 1 + 4 * 7);
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        for verdict in &cells[16..20] {
            assert!(["supported", "contradicted", "inconclusive", "not-assessable"].contains(verdict), "{line}");
        }
        for truth in &cells[22..26] {
            assert!(["true", "false", "undefined"].contains(truth), "{line}");
        }
    }
    let mut file = std::fs::File::open(whole.join("members.parquet")).unwrap();
    let frame = ParquetReader::new(&mut file).finish().unwrap();
    assert_eq!(frame.shape(), (28, 26));
    let html = std::fs::read_to_string(whole.join("index.html")).unwrap();
    assert!(html.contains("How often the paper’s conclusions hold") && !html.contains("<script"));
}

fn fails(args: &[&str], cwd: &Path, expected: &str) {
    let out = common::regpipe(args, cwd);
    assert_eq!(out.code, 2, "regpipe {args:?}: {}", out.stderr);
    assert_eq!(out.stderr.lines().count(), 1, "{}", out.stderr);
    assert!(out.stderr.starts_with("error: ") && out.stderr.contains(expected), "expected {expected:?} in {}", out.stderr);
}

#[test]
fn bad_input_ends_with_exit_2_and_one_message() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let one = |name: &str, body: &str| small(dir, name, body).to_str().unwrap().to_string();
    let unknown = one("unknown", "seeds = { first = 1, count = 1 }\n[[ensemble.vary]]\nparameter = \"errors.size\"\nvalues = [1.0]\n");
    fails(&["ensemble", &unknown], dir, "unknown testbed parameter `errors.size`");
    let empty = one("empty", "seeds = { first = 1, count = 1 }\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = []\n");
    fails(&["ensemble", &empty], dir, "an empty grid");
    let zero = one("zero", "seeds = { first = 1, count = 0 }\n");
    fails(&["ensemble", &zero], dir, "`ensemble.seeds.count`: 0: expected a whole number >= 1");
    let tuned = one("tuned", "tuned = [\"table2.mean\"]\nseeds = { first = 1, count = 1 }\n");
    fails(&["ensemble", &tuned], dir, "`ensemble.tuned`: “table2.mean”: expected one of table1.r, table2.mean_mm");
    let fine = one("fine", "seeds = { first = 2018, count = 1 }\n");
    fails(&["ensemble", &fine, "--shard", "4/3"], dir, "--shard 4/3: expected K/N");
    fails(&["ensemble", &fine, "--shard", "1/0"], dir, "--shard 1/0: expected K/N");
    fails(&["ensemble", "missing.toml"], dir, "missing.toml: ensemble file not found");

    let other = one("other", "seeds = { first = 2019, count = 1 }\n");
    let (a1, a2, b2) = (dir.join("a1"), dir.join("a2"), dir.join("b2"));
    run(&["--quiet", "ensemble", &fine, "--shard", "1/2", "--out", a1.to_str().unwrap()], dir);
    run(&["--quiet", "ensemble", &fine, "--shard", "2/2", "--out", a2.to_str().unwrap()], dir);
    run(&["--quiet", "ensemble", &other, "--shard", "2/2", "--out", b2.to_str().unwrap()], dir);
    let out = dir.join("merged");
    let merge = |dirs: &[&Path]| {
        let mut args: Vec<String> = ["ensemble", "merge"].map(String::from).to_vec();
        args.extend(dirs.iter().map(|d| d.to_str().unwrap().to_string()));
        args.extend(["--out".to_string(), out.to_str().unwrap().to_string()]);
        args
    };
    let call = |args: Vec<String>, expected: &str| fails(&args.iter().map(String::as_str).collect::<Vec<_>>(), dir, expected);
    call(merge(&[&a1, &b2]), "expected shards of one ensemble with the same inputs");
    call(merge(&[&a1]), "incomplete shard set: missing shard 2/2");
    call(merge(&[&a1, &a1]), "are both shard 1/2");
    call(merge(&[&a1, dir]), "cannot read shard.json");
    assert!(!out.exists());
    run(&merge(&[&a1, &a2]).iter().map(String::as_str).collect::<Vec<_>>(), dir);
    assert_eq!(json(&out.join("summary.json"))["members"], 1);
}

#[test]
fn the_committed_ensemble_report_is_complete() {
    let report = root().join("reports/tase2018-ensemble");
    let summary = json(&report.join("summary.json"));
    assert_eq!(summary["members"], 1000);
    assert_eq!(summary["seeds"]["first"], 2018);
    assert_eq!(summary["verdicts"].as_array().unwrap().len(), 4);
    let csv = std::fs::read_to_string(report.join("members.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 1000 * 7);
    // Member 0 is the seed-2018 draw: its Table II means are the committed run's.
    let table2 = json(&root().join("reports/tase2018/tables/table2.json"));
    let small = table2["rows"].as_array().unwrap().iter().find(|r| r["variant"] == "small-3pt").unwrap();
    let row = csv.lines().nth(1).unwrap();
    assert!(row.starts_with("0,2018,small-3pt,Small 3-point,"), "{row}");
    let mean: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
    assert_eq!(mean, small["mean_mm"].as_f64().unwrap());
}

/// What `raw-data/tase2018/README.md` discloses: the testbed's bow was set where the paper's
/// seven Table II means are jointly typical of the testbeds. Counted here from the committed
/// ensemble's `members.csv`, not read from its summary: every paper mean lies inside the
/// members' central 95 % (typicality 2 min(F, 1 - F) of at least 0.05).
#[test]
fn the_paper_is_typical_of_the_committed_ensemble() {
    let csv = std::fs::read_to_string(root().join("reports/tase2018-ensemble/members.csv")).unwrap();
    let mut by_label: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        by_label.entry(cells[3].to_string()).or_default().push(cells[4].parse().unwrap());
    }
    let published = std::fs::read_to_string(root().join("raw-data/tase2018/published.toml")).unwrap();
    let published: toml::Value = toml::from_str(&published).unwrap();
    let (order, paper_means) = (published["table2"]["order"].as_array().unwrap(), published["table2"]["mean_mm"].as_array().unwrap());
    assert_eq!(by_label.len(), 7);
    for (label, means) in &by_label {
        let row = order.iter().position(|l| l.as_str() == Some(label.as_str())).unwrap();
        let paper = paper_means[row].as_float().unwrap();
        let at_or_below = means.iter().filter(|m| **m <= paper).count() as f64 / means.len() as f64;
        let typicality = 2.0 * at_or_below.min(1.0 - at_or_below);
        assert!(typicality >= 0.05, "{label}: the paper's {paper} mm has {:.1} % of the testbeds at or below it", 100.0 * at_or_below);
    }
    let readme = std::fs::read_to_string(root().join("raw-data/tase2018/README.md")).unwrap();
    assert!(readme.contains("jointly most typical of the testbeds near bow 0.6 mm"), "the disclosure is gone");
}
