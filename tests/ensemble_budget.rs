//! The error budget (SPEC §22): with every source off a member has no error; one source
//! alone in an ensemble is what `regpipe simulate` and `regpipe run` give on the same
//! testbed with the other sources zeroed; an unknown source is exit 2 naming the valid
//! ones. And the ensemble page's counts: the members left out of Section V's r are those
//! of `members.csv` whose variants all have one success count, and each grid point's
//! joint-typicality interval is a direct bootstrap of `members.csv`.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use regpipe::ensemble::member::budget_means;
use regpipe::ensemble::{Ensemble, grid_interval, percentiles};
use regpipe::simulate::error_sources;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run(args: &[&str], cwd: &Path) -> common::Output {
    let out = common::regpipe(args, cwd);
    assert_eq!(out.code, 0, "regpipe {args:?}: {}", out.stderr);
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-12)
}

#[test]
fn with_every_source_off_a_member_has_no_error() {
    let mut ensemble = Ensemble::load(&root().join("experiments/tase2018-ensemble.toml")).unwrap();
    for source in error_sources() {
        regpipe::simulate::set_parameter(&mut ensemble.testbed, source, 0.0).unwrap();
    }
    let spec = ensemble.member(0);
    for (source, alone) in [("errors.bow_mm", true), ("errors.seating_mm", false)] {
        let means = budget_means(&ensemble, &spec, source, alone).unwrap();
        assert_eq!(means.len(), 7);
        // The written seatings keep 6 decimals of a mm: what is left is their rounding.
        for m in means {
            assert!(m < 1e-5, "{source}: {m}");
        }
    }
}

/// `text` with each quoted relative file name replaced by the quoted absolute path.
fn absolute(text: &str, pairs: &[(&str, PathBuf)]) -> String {
    let mut text = text.to_string();
    for (from, to) in pairs {
        let quoted = format!("\"{from}\"");
        assert!(text.contains(&quoted), "{from}");
        text = text.replace(&quoted, &format!("\"{}\"", to.display()));
    }
    text
}

#[test]
fn one_source_alone_is_a_simulate_and_run_with_the_others_zeroed() {
    let tmp = tempfile::tempdir().unwrap();
    let experiments = root().join("experiments");
    let bow = "errors.bow_mm";
    let ensemble = tmp.path().join("budget.toml");
    std::fs::write(
        &ensemble,
        format!(
            "[ensemble]\nid = \"budget\"\ntestbed = \"{}\"\nexperiment = \"{}\"\nseeds = {{ first = 2018, count = 1 }}\nbudget_members = 5\n\
             [[ensemble.budget]]\nsource = \"{bow}\"\n",
            experiments.join("tase2018-testbed.toml").display(),
            experiments.join("tase2018.toml").display()
        ),
    )
    .unwrap();
    run(&["--quiet", "ensemble", "budget.toml", "--out", "ens"], tmp.path());
    let summary = json(&tmp.path().join("ens/summary.json"));
    let budget = &summary["budget"];
    // The budget runs at most the ensemble's members.
    assert_eq!(budget["members"], 1);
    assert_eq!(budget["sources"][0]["source"], bow);
    assert_eq!(budget["sources"][0]["size"], 0.6);

    // The same testbed with every other source zero, simulated and run.
    let testbed_text = std::fs::read_to_string(experiments.join("tase2018-testbed.toml")).unwrap();
    let mut testbed_text = absolute(
        &testbed_text,
        &[
            ("tase2018-sites.csv", experiments.join("tase2018-sites.csv")),
            ("../paper/published.toml", root().join("paper/published.toml")),
            ("tase2018.toml", experiments.join("tase2018.toml")),
        ],
    );
    for source in error_sources().into_iter().filter(|s| *s != bow) {
        let key = source.trim_start_matches("errors.");
        let start = testbed_text.find(&format!("\n{key} = ")).unwrap_or_else(|| panic!("{key}")) + 1;
        let end = start + testbed_text[start..].find('\n').unwrap();
        testbed_text.replace_range(start..end, &format!("{key} = 0.0"));
    }
    std::fs::write(tmp.path().join("testbed.toml"), &testbed_text).unwrap();
    run(&["--quiet", "simulate", "testbed.toml", "--out", "data"], tmp.path());

    let experiment = std::fs::read_to_string(experiments.join("tase2018.toml")).unwrap();
    // The sweeps (last in the file) and the ensemble are not what this compares.
    let experiment = &experiment[..experiment.find("\n[[sweep]]").unwrap()];
    let experiment =
        experiment.replace("ensemble = \"../reports/tase2018-ensemble\"\n", "").replace("ensemble_cost_training = \"../reports/tase2018-sa-training\"\n", "");
    let experiment = absolute(
        &experiment,
        &[("../raw-data/tase2018/published.toml", root().join("raw-data/tase2018/published.toml")), ("../raw-data/tase2018", tmp.path().join("data"))],
    );
    std::fs::write(tmp.path().join("experiment.toml"), experiment).unwrap();
    run(&["--quiet", "run", "experiment.toml", "--out", "run"], tmp.path());

    let table2 = json(&tmp.path().join("run/tables/table2.json"));
    let run_means: BTreeMap<String, f64> =
        table2["rows"].as_array().unwrap().iter().map(|r| (r["variant"].as_str().unwrap().to_string(), r["mean_mm"].as_f64().unwrap())).collect();
    let variants = budget["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 7);
    for v in variants {
        let id = v["variant"].as_str().unwrap();
        let alone = v["alone"][bow].as_f64().unwrap();
        assert!(close(alone, run_means[id]), "{id}: budget {alone}, run {}", run_means[id]);
        // Bow alone is less than every source together, and without the bow less too.
        let (all, without) = (v["all_mm"].as_f64().unwrap(), v["without"][bow].as_f64().unwrap());
        assert!(alone < all && without < all, "{id}: {alone} {without} {all}");
        assert!(close(v["remainder_mm"].as_f64().unwrap(), all - alone), "{id}");
    }
    // With one member, "all" is that member's own mean error in members.csv.
    let csv = std::fs::read_to_string(tmp.path().join("ens/members.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (vc, mc) = (header.iter().position(|h| *h == "variant").unwrap(), header.iter().position(|h| *h == "mean_mm").unwrap());
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let v = variants.iter().find(|v| v["variant"] == cells[vc]).unwrap();
        assert!(close(v["all_mm"].as_f64().unwrap(), cells[mc].parse().unwrap()), "{line}");
    }
}

#[test]
fn an_unknown_budget_source_is_exit_2_naming_the_valid_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let experiments = root().join("experiments");
    std::fs::write(
        tmp.path().join("bad.toml"),
        format!(
            "[ensemble]\nid = \"bad\"\ntestbed = \"{}\"\nexperiment = \"{}\"\nseeds = {{ first = 1, count = 2 }}\n[[ensemble.budget]]\nsource = \"errors.bow\"\n",
            experiments.join("tase2018-testbed.toml").display(),
            experiments.join("tase2018.toml").display()
        ),
    )
    .unwrap();
    let out = common::regpipe(&["ensemble", "bad.toml"], tmp.path());
    assert_eq!(out.code, 2, "{}", out.stderr);
    let message = out.stderr.trim();
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(
        message.contains("bad.toml: line 7")
            && message.contains("`ensemble.budget[0].source`: `errors.bow` is not an error source of the testbed, expected one of errors.joint_offset_rad,")
            && message.contains("did you mean `errors.bow_mm`?"),
        "{message}"
    );
}

/// `members.csv` of a committed ensemble: per member, (column -> cell) of each variant row.
fn members_csv(name: &str) -> Vec<Vec<BTreeMap<String, String>>> {
    let text = std::fs::read_to_string(root().join("reports").join(name).join("members.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let mut members: Vec<Vec<BTreeMap<String, String>>> = Vec::new();
    for line in lines {
        // No quoted cell holds a comma in these files' numeric and id columns used here.
        let row: BTreeMap<String, String> = header.iter().cloned().zip(line.split(',').map(str::to_string)).collect();
        let member: usize = row["member"].parse().unwrap();
        if members.len() <= member {
            members.resize(member + 1, Vec::new());
        }
        members[member].push(row);
    }
    members
}

#[test]
fn the_members_left_out_of_section_v_are_those_with_one_success_count() {
    let members = members_csv("tase2018-ensemble");
    let same: usize = members
        .iter()
        .filter(|rows| {
            let s: Vec<&str> = rows.iter().map(|r| r["successes"].as_str()).collect();
            s.iter().all(|x| *x == s[0])
        })
        .count();
    assert!(same > 0);
    let summary = json(&root().join("reports/tase2018-ensemble/summary.json"));
    let without = summary["paper_percentiles_without"].as_array().unwrap();
    let r: Vec<&serde_json::Value> = without.iter().filter(|w| w["table"] == "section5").collect();
    assert_eq!(r.len(), 2);
    for w in r {
        assert_eq!(w["members"].as_u64().unwrap() as usize, same, "{w}");
        assert_eq!(w["of"].as_u64().unwrap() as usize, members.len());
        assert!(w["reason"].as_str().unwrap().starts_with(&format!("in {same} every variant has the same success count")), "{w}");
    }
    let html = std::fs::read_to_string(root().join("reports/tase2018-ensemble/index.html")).unwrap();
    assert!(html.contains(&format!("Left out of Section V r, success against max error: {same} of the {} members", members.len())), "page");
}

#[test]
fn each_grid_points_interval_is_a_direct_bootstrap_of_members_csv() {
    let members = members_csv("tase2018-grid");
    let summary = json(&root().join("reports/tase2018-grid/summary.json"));
    let per_point = summary["seeds"]["count"].as_u64().unwrap() as usize;
    let confidence = summary["confidence"].as_f64().unwrap();
    let published = regpipe::tables::read_published(&root().join("raw-data/tase2018/published.toml")).unwrap();
    let points = summary["grid_points"].as_array().unwrap();
    let best = summary["grid_typicality"]["most_typical_point"].as_u64().unwrap() as usize;
    let draws = grid_interval::resamples(per_point);
    let interval_of = |k: usize| -> [f64; 2] {
        // Each member's Table II means in the paper's Table II order, and the paper's.
        let order = &published.table2.order;
        let paper: Vec<f64> = published.table2.mean_mm.clone();
        let means: Vec<Vec<f64>> = members[k * per_point..(k + 1) * per_point]
            .iter()
            .map(|rows| order.iter().map(|label| rows.iter().find(|r| &r["label"] == label).unwrap()["mean_mm"].parse().unwrap()).collect())
            .collect();
        let mut values: Vec<f64> =
            draws.iter().map(|d| percentiles::joint_typicality(&paper, &d.iter().map(|&i| means[i].clone()).collect::<Vec<_>>()).unwrap()).collect();
        values.sort_by(f64::total_cmp);
        // numpy's linear quantile.
        let q = |p: f64| {
            let h = (values.len() - 1) as f64 * p;
            let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
            values[lo] + (h - lo as f64) * (values[hi] - values[lo])
        };
        let tail = (1.0 - confidence) / 2.0;
        [q(tail), q(1.0 - tail)]
    };
    let best_ci = interval_of(best);
    for k in [best, 0, points.len() - 1] {
        let ci = if k == best { best_ci } else { interval_of(k) };
        let written = &points[k]["joint_typicality_ci"];
        for (i, bound) in ci.iter().enumerate() {
            assert!(close(*bound, written[i].as_f64().unwrap()), "point {k}: {ci:?} against {written}");
        }
        if k != best {
            let overlap = ci[0] <= best_ci[1] && best_ci[0] <= ci[1];
            assert_eq!(points[k]["not_distinguishable_from_best"].as_bool(), Some(overlap), "point {k}");
        }
    }
}

#[test]
fn the_budget_is_the_same_bytes_for_any_thread_count_and_through_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let experiments = root().join("experiments");
    std::fs::write(
        tmp.path().join("b.toml"),
        format!(
            "[ensemble]\nid = \"b\"\ntestbed = \"{}\"\nexperiment = \"{}\"\nseeds = {{ first = 2018, count = 3 }}\nbudget_members = 2\n\
             [[ensemble.budget]]\nsource = \"errors.collimator_mm\"\n[[ensemble.budget]]\nsource = \"errors.seating_mm\"\n",
            experiments.join("tase2018-testbed.toml").display(),
            experiments.join("tase2018.toml").display()
        ),
    )
    .unwrap();
    run(&["--quiet", "ensemble", "b.toml", "--jobs", "1", "--out", "one"], tmp.path());
    run(&["--quiet", "ensemble", "b.toml", "--jobs", "2", "--out", "two"], tmp.path());
    run(&["--quiet", "ensemble", "b.toml", "--shard", "1/2", "--out", "s1"], tmp.path());
    run(&["--quiet", "ensemble", "b.toml", "--shard", "2/2", "--out", "s2"], tmp.path());
    run(&["--quiet", "ensemble", "merge", "s1", "s2", "--out", "merged"], tmp.path());
    let read = |dir: &str, file: &str| std::fs::read(tmp.path().join(dir).join(file)).unwrap();
    for file in ["summary.json", "index.html", "members.csv"] {
        assert!(read("one", file) == read("two", file), "{file}: --jobs 1 and 2 differ");
        assert!(read("one", file) == read("merged", file), "{file}: the merged shards differ");
    }
    let summary = json(&tmp.path().join("one/summary.json"));
    assert_eq!(summary["budget"]["members"], 2);
    assert!(String::from_utf8(read("one", "index.html")).unwrap().contains("<section id=\"budget\">"));
}
