//! Every field of the experiment that reaches an output is covered by the cache keys of
//! exactly the nodes that read it: edit one field at a time and check which nodes become
//! stale (`regpipe dag`), that a run recomputes them, and that the affected outputs change.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::{copy_recursive, edit, regpipe};

const EXPERIMENT: &str = "experiments/tase2018.toml";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `<tmp>/experiments/tase2018.toml` and `<tmp>/raw-data/tase2018/`, as in the repository.
fn layout() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(root().join(EXPERIMENT), dir.path().join(EXPERIMENT)).unwrap();
    copy_recursive(&root().join("raw-data/tase2018"), &dir.path().join("raw-data/tase2018"));
    dir
}

/// The nodes `regpipe dag` reports as stale.
fn stale(dir: &Path) -> BTreeSet<String> {
    let out = regpipe(&["dag", EXPERIMENT], dir);
    assert_eq!(out.code, 0, "{}", out.stderr);
    out.stdout.lines().filter(|l| l.contains("STALE")).filter_map(|l| l.split_whitespace().next()).map(str::to_string).collect()
}

fn run(dir: &Path) {
    let out = regpipe(&["--quiet", "run", EXPERIMENT, "--out", "out"], dir);
    assert_eq!(out.code, 0, "{}", out.stderr);
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join("out").join(file)).unwrap()
}

fn set(items: &[&str]) -> BTreeSet<String> {
    items.iter().map(|s| s.to_string()).collect()
}

const ALL_VARIANTS: [&str; 7] = ["small-3pt", "large-3pt", "large-5pt", "sa-small-3pt", "sa-large-3pt", "sa-large-5pt", "clustering"];

fn evaluations() -> Vec<String> {
    ALL_VARIANTS.iter().map(|v| format!("evaluate/{v}")).collect()
}

/// Every node downstream of all evaluations.
const TABLES: [&str; 14] = [
    "table1",
    "table2",
    "table3",
    "section5",
    "table3-model",
    "section5-model",
    "agreement",
    "uncertainty",
    "paired",
    "heldout",
    "like-for-like",
    "conclusions",
    "advice",
    "report",
];

fn without(items: &[&str], left_out: &[&str]) -> BTreeSet<String> {
    items.iter().filter(|i| !left_out.contains(i)).map(|s| s.to_string()).collect()
}

#[test]
fn each_edited_field_recomputes_exactly_what_reads_it() {
    let dir = layout();
    let d = dir.path();
    run(d);
    assert!(stale(d).is_empty(), "a fresh run leaves stale nodes: {:?}", stale(d));
    let experiment = d.join(EXPERIMENT);
    let data = d.join("raw-data/tase2018");

    struct Case {
        name: &'static str,
        apply: Box<dyn Fn()>,
        stale: BTreeSet<String>,
        /// An output file that must change, and a text it must then contain (if any).
        changes: (&'static str, Option<&'static str>),
    }
    let report_only = set(&["report"]);
    let cases = vec![
        Case {
            name: "title",
            apply: Box::new({
                let f = experiment.clone();
                move || edit(&f, "title = \"Strategies", "title = \"Edited strategies")
            }),
            stale: report_only.clone(),
            changes: ("index.html", Some("Edited strategies")),
        },
        Case {
            name: "description",
            apply: Box::new({
                let f = experiment.clone();
                move || edit(&f, "description = \"A UR5", "description = \"An edited UR5")
            }),
            stale: report_only.clone(),
            changes: ("index.html", Some("An edited UR5")),
        },
        Case {
            name: "a label",
            apply: Box::new({
                let f = experiment.clone();
                move || edit(&f, "label = \"Large 3-point\"", "label = \"Wide 3-point\"")
            }),
            // tre.json names the variants by label too.
            stale: set(&[&TABLES[..], &["tre"]].concat()),
            changes: ("tables/table1.json", Some("Wide 3-point")),
        },
        Case {
            name: "confidence",
            apply: Box::new({
                let f = experiment.clone();
                move || edit(&f, "confidence = 0.95", "confidence = 0.9")
            }),
            // The held-out scores do not depend on the confidence level; the sweeps' rank
            // correlation intervals do.
            stale: {
                let mut s = without(&TABLES, &["heldout"]);
                s.extend(["sweep/ls-size", "sweep/three-point-order"].map(String::from));
                s
            },
            changes: ("tables/table3.json", None),
        },
        Case {
            name: "a method option",
            apply: Box::new({
                let f = experiment.clone();
                move || edit(&f, "base = \"large-3pt\"", "base = \"large-3pt\"\niterations = 20001")
            }),
            stale: {
                let mut s = set(&TABLES);
                // The orientation check reads every fit.
                s.extend(["register/sa-large-3pt", "evaluate/sa-large-3pt", "loso/sa-large-3pt", "tre", "orientation"].map(String::from));
                s
            },
            changes: ("registrations.json", None),
        },
        Case {
            name: "a training seating",
            apply: Box::new({
                let f = data.join("seatings.csv");
                move || {
                    let text = std::fs::read_to_string(&f).unwrap();
                    let edited: Vec<String> = text
                        .lines()
                        .map(|line| match line.strip_prefix("registration,S02,1,") {
                            Some(rest) => {
                                let (x, tail) = rest.split_once(',').unwrap();
                                format!("registration,S02,1,{},{tail}", x.parse::<f64>().unwrap() + 0.001)
                            }
                            None => line.to_string(),
                        })
                        .collect();
                    std::fs::write(&f, edited.join("\n") + "\n").unwrap();
                }
            }),
            stale: {
                let mut s = set(&TABLES);
                for v in ["small-3pt", "sa-small-3pt"] {
                    s.extend([format!("register/{v}"), format!("evaluate/{v}"), format!("loso/{v}")]);
                }
                // FLE is pooled over every seating: the predicted errors of tre and the sweeps.
                s.insert("tre".to_string());
                s.insert("orientation".to_string());
                s.extend(["sweep/ls-size", "sweep/three-point-order"].map(String::from));
                s
            },
            changes: ("errors.csv", None),
        },
        Case {
            name: "a site coordinate",
            apply: Box::new({
                let f = data.join("sites.csv");
                move || edit(&f, "S16,750.000000,", "S16,750.001000,")
            }),
            stale: {
                let mut s = set(&TABLES);
                s.extend(evaluations());
                s.extend(ALL_VARIANTS.iter().map(|v| format!("loso/{v}")));
                // The variants that train on S16.
                for v in ["large-5pt", "sa-large-5pt", "clustering"] {
                    s.insert(format!("register/{v}"));
                }
                s.insert("tre".to_string());
                s.insert("orientation".to_string());
                s.extend(["sweep/ls-size", "sweep/three-point-order"].map(String::from));
                s
            },
            changes: ("errors.csv", None),
        },
        Case {
            name: "the published file",
            apply: Box::new({
                let f = data.join("published.toml");
                move || edit(&f, "r_max_error = -0.805", "r_max_error = -0.8055")
            }),
            // Section V's power is computed at the paper's r, and conclusion 4 reads it.
            stale: set(&["paper-check", "section5", "section5-model", "agreement", "conclusions", "report"]),
            changes: ("tables/paper_check.json", None),
        },
    ];
    for case in cases {
        let before = read(d, case.changes.0);
        (case.apply)();
        assert_eq!(stale(d), case.stale, "editing {}: stale nodes", case.name);
        run(d);
        assert!(stale(d).is_empty(), "editing {}: still stale after the run", case.name);
        let after = read(d, case.changes.0);
        assert_ne!(before, after, "editing {}: {} did not change", case.name, case.changes.0);
        if let Some(text) = case.changes.1 {
            assert!(after.contains(text), "editing {}: {} lacks {text:?}", case.name, case.changes.0);
        }
    }
}
