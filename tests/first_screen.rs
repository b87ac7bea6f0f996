//! The report's first screen: its counts are those of the committed `agreement.json`,
//! `conclusions.json` and the ensemble's `summary.json`, read back from the rendered HTML;
//! a report whose ensemble has not been run says so in one line and still renders; a
//! malformed `summary.json` is bad input naming the file and field; the summary is part of
//! the report node's key; and ensemble members never read the ensemble folder.

mod common;

use std::path::{Path, PathBuf};

use common::{copy_recursive, regpipe};
use html5ever::tendril::TendrilSink;
use html5ever::{ParseOpts, parse_document};
use markup5ever_rcdom::{Handle, NodeData, RcDom};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn parse(html: &str) -> RcDom {
    parse_document(RcDom::default(), ParseOpts::default()).from_utf8().read_from(&mut html.as_bytes()).unwrap()
}

fn name(node: &Handle) -> Option<String> {
    match &node.data {
        NodeData::Element { name, .. } => Some(name.local.to_string()),
        _ => None,
    }
}

fn attribute(node: &Handle, key: &str) -> Option<String> {
    match &node.data {
        NodeData::Element { attrs, .. } => attrs.borrow().iter().find(|a| &*a.name.local == key).map(|a| a.value.to_string()),
        _ => None,
    }
}

/// Every element under `node` (itself included) that `keep` accepts, in document order.
fn find(node: &Handle, keep: &dyn Fn(&Handle) -> bool, out: &mut Vec<Handle>) {
    if keep(node) {
        out.push(node.clone());
    }
    for child in node.children.borrow().iter() {
        find(child, keep, out);
    }
}

fn all(node: &Handle, tag: &str) -> Vec<Handle> {
    let mut out = Vec::new();
    find(node, &|n| name(n).as_deref() == Some(tag), &mut out);
    out
}

fn by_id(dom: &RcDom, id: &str) -> Option<Handle> {
    let mut out = Vec::new();
    find(&dom.document, &|n| attribute(n, "id").as_deref() == Some(id), &mut out);
    out.into_iter().next()
}

/// The text of a node, whitespace collapsed.
fn text(node: &Handle) -> String {
    fn collect(node: &Handle, out: &mut String) {
        if let NodeData::Text { contents } = &node.data {
            out.push_str(&contents.borrow());
        }
        for child in node.children.borrow().iter() {
            collect(child, out);
        }
    }
    let mut out = String::new();
    collect(node, &mut out);
    out.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The first screen's table as rows of cell texts, and its header texts.
fn first_screen_table(dom: &RcDom) -> (Vec<String>, Vec<Vec<String>>) {
    let table = by_id(dom, "tab-first-screen").expect("the first screen's table");
    let headers = all(&table, "th").iter().map(text).collect();
    let body = all(&table, "tbody").remove(0);
    // A verdict's or a rate's own span (a reason, or the other verdicts' counts, may follow it).
    let cell = |td: &Handle| {
        let mut verdicts = Vec::new();
        find(td, &|n| attribute(n, "class").is_some_and(|c| c.starts_with("verdict ") || c == "rate"), &mut verdicts);
        verdicts.first().map_or_else(|| text(td), text)
    };
    let rows = all(&body, "tr").iter().map(|tr| all(tr, "td").iter().map(cell).collect()).collect();
    (headers, rows)
}

fn first_screen_lines(dom: &RcDom) -> Vec<String> {
    let section = by_id(dom, "first-screen").expect("the first screen");
    all(&section, "ul").into_iter().filter(|ul| attribute(ul, "class").as_deref() == Some("counts")).flat_map(|ul| all(&ul, "li")).map(|li| text(&li)).collect()
}

fn verdict_text(v: &serde_json::Value) -> String {
    v.as_str().unwrap().replace('-', " ")
}

#[test]
fn the_tase2018_first_screen_states_the_committed_counts() {
    let dir = root().join("reports/tase2018");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let dom = parse(&html);
    let (headers, rows) = first_screen_table(&dom);
    let summary = json(&root().join("reports/tase2018-ensemble/summary.json"));
    let members = summary["members"].as_u64().unwrap();
    assert_eq!(headers[4..], [format!("True (of {members} testbeds)"), "Detected by the paper’s design (of those)".to_string()]);
    let conclusions = json(&dir.join("tables/conclusions.json"));
    let conclusions = conclusions["rows"].as_array().unwrap();
    assert_eq!(rows.len(), conclusions.len());
    for (row, c) in rows.iter().zip(conclusions) {
        assert_eq!(row[0], c["number"].to_string());
        assert_eq!(row[2], verdict_text(&c["verdict"]), "conclusion {}", c["number"]);
        assert_eq!(row[3], verdict_text(&c["held_out_verdict"]), "conclusion {}", c["number"]);
        let v = summary["verdicts"].as_array().unwrap().iter().find(|v| v["number"] == c["number"]).unwrap();
        let rate = |r: &serde_json::Value| format!("{:.1} % ({}/{})", 100.0 * r["fraction"].as_f64().unwrap(), r["count"], r["of"]);
        // The claim's truth in the testbeds, then how often the paper's design detects it
        // where it is true (conclusion 4 has no noise-free truth: its supported rate).
        match (v.get("true_rate"), v.get("detection_rate")) {
            (Some(truth), Some(detected)) => {
                assert_eq!(row[4], rate(truth), "conclusion {}", c["number"]);
                assert!(row[5].starts_with(&rate(detected)), "conclusion {}: {}", c["number"], row[5]);
            }
            _ => {
                assert!(row[4].starts_with("not defined"), "conclusion {}: {}", c["number"], row[4]);
                assert!(row[5].starts_with(&rate(&v["supported"])), "conclusion {}: {}", c["number"], row[5]);
            }
        }
        let count = v["supported"]["count"].as_u64().unwrap();
        assert_eq!(count + v["contradicted"].as_u64().unwrap() + v["inconclusive"].as_u64().unwrap() + v["not_assessable"].as_u64().unwrap(), members);
    }
    let fourth = all(&all(&by_id(&dom, "tab-first-screen").unwrap(), "tbody").remove(0), "tr").remove(3);
    let v4 = &summary["verdicts"][3];
    let others = format!("{} contradicted, {} inconclusive, {} not assessable", v4["contradicted"], v4["inconclusive"], v4["not_assessable"]);
    assert!(text(&fourth).ends_with(&others), "{}", text(&fourth));
    // Conclusion 3 is true in 874 of the 1000 testbeds; the paper's design detects it in 406.
    assert_eq!(rows[2][4], "87.4 % (874/1000)");
    assert!(rows[2][5].starts_with("46.5 % (406/874)"), "{}", rows[2][5]);

    let agreement = json(&dir.join("tables/agreement.json"));
    let t = &agreement["tables"];
    let lines = first_screen_lines(&dom);
    for (key, table) in [("table1", "Table I"), ("table2", "Table II")] {
        let expected = format!(
            "{table}: stars {} of {} agree (starring every row scores {}, none {}), values {} of {} within printed tolerance",
            t[key]["stars_agree"],
            t[key]["stars_total"],
            t[key]["stars_if_all_starred"],
            t[key]["stars_if_none_starred"],
            t[key]["values_agree"],
            t[key]["values_total"]
        );
        assert!(lines.contains(&expected), "{expected:?} not among {lines:#?}");
    }
    // Reconstructed outcomes: Table III's stars are the paper's, so only its values count.
    let table3 = lines.iter().find(|l| l.starts_with("Table III: ")).unwrap();
    assert!(
        table3.starts_with(&format!("Table III: values {} of {} within printed tolerance", t["table3"]["values_agree"], t["table3"]["values_total"])),
        "{table3}"
    );
    let m = &t["table3_model"];
    assert!(
        table3.ends_with(&format!(
            "on the capture model’s own outcomes, stars {} of {} agree (starring every row scores {}, none {}), values {} of {} within printed \
             tolerance",
            m["stars_agree"], m["stars_total"], m["stars_if_all_starred"], m["stars_if_none_starred"], m["values_agree"], m["values_total"]
        )),
        "{table3}"
    );
    let section5 = lines.iter().find(|l| l.starts_with("Section V: ")).unwrap();
    assert!(
        section5.starts_with(&format!("Section V: values {} of {} within printed tolerance", t["section5"]["values_agree"], t["section5"]["values_total"]))
    );
    // The first screen comes before the summary, and it is not the summary's bold bullets.
    assert!(html.find("id=\"first-screen\"").unwrap() < html.find("<section id=\"summary\">").unwrap());
    assert!(by_id(&dom, "what-to-use").is_none(), "simulated data: no advice on which variant to use");
}

#[test]
fn the_crpi_ur5_first_screen_says_what_to_use_from_the_like_for_like_table() {
    let dir = root().join("reports/crpi-ur5");
    let dom = parse(&std::fs::read_to_string(dir.join("index.html")).unwrap());
    let (headers, rows) = first_screen_table(&dom);
    assert_eq!(headers.len(), 4, "no ensemble named: no ensemble column");
    assert_eq!(rows.len(), 4);
    assert!(first_screen_lines(&dom).is_empty(), "own data: no agreement with the paper to count");
    let section = by_id(&dom, "first-screen").unwrap();
    assert_eq!(all(&section, "h2").iter().map(text).collect::<Vec<_>>(), ["What to use", "The paper’s claims tested on this data"]);
    // The rule, by an independent reading of like_for_like.json: among the variants export
    // writes as one pose (registrations.json's methods), the most held-out sites, then the
    // lowest held-out mean.
    let registrations = json(&dir.join("registrations.json"));
    let one_pose = |id: &str| {
        let v = registrations["variants"].as_array().unwrap().iter().find(|v| v["id"] == id).unwrap();
        !matches!(v["method"].as_str(), Some("clustering" | "residual-field"))
    };
    let table = json(&dir.join("tables/like_for_like.json"));
    let variants: Vec<&serde_json::Value> = table["variants"].as_array().unwrap().iter().filter(|v| one_pose(v["variant"].as_str().unwrap())).collect();
    let most = variants.iter().map(|v| v["sites"].as_array().unwrap().len()).max().unwrap();
    let best = variants
        .iter()
        .filter(|v| v["sites"].as_array().unwrap().len() == most)
        .min_by(|a, b| a["mean_mm"].as_f64().unwrap().total_cmp(&b["mean_mm"].as_f64().unwrap()))
        .unwrap();
    let id = best["variant"].as_str().unwrap();
    let w = text(&by_id(&dom, "what-to-use").unwrap());
    assert!(w.contains(&format!("regpipe export experiments/crpi-ur5.toml --variant {id}")), "{w}");
    let [lo, hi] = [0, 1].map(|i| best["mean_ci"][i].as_f64().unwrap());
    assert!(
        w.contains(&format!(
            "Expect a mean error of {:.3} mm over places like the {most} scored ones (95 % site-bootstrap interval of that mean {lo:.3} to {hi:.3} mm",
            best["mean_mm"].as_f64().unwrap()
        )),
        "{w}"
    );
    assert!(w.contains("95 % prediction interval over the 10 sites") && w.contains("Single touches: 95 % at or below"), "{w}");
    assert!(w.contains("nothing measured supports these figures above or below the board"), "crpi-ur5's sites lie in one plane: {w}");
    let tre = json(&dir.join("tables/tre.json"));
    let ratio = tre["variants"].as_array().unwrap().iter().find(|v| v["variant"] == id).unwrap()["ratio"].as_f64().unwrap();
    assert!(w.contains(&format!("Observed error is {ratio:.2} times")), "{w}");
}

/// `<tmp>/experiments/crpi-ur5.toml` (without its sweeps) naming the ensemble folder
/// `reports/crpi-ensemble`, and `<tmp>/raw-data/crpi-ur5/`.
fn layout() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    let text = std::fs::read_to_string(root().join("experiments/crpi-ur5.toml")).unwrap();
    let variants_only = &text[..text.find("[[sweep]]").unwrap()];
    std::fs::write(dir.path().join("experiments/crpi-ur5.toml"), format!("{variants_only}\n[report]\nensemble = \"../reports/crpi-ensemble\"\n")).unwrap();
    copy_recursive(&root().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    dir
}

fn stale(dir: &Path) -> Vec<String> {
    let out = regpipe(&["dag", "experiments/crpi-ur5.toml"], dir);
    assert_eq!(out.code, 0, "{}", out.stderr);
    out.stdout.lines().filter(|l| l.contains("STALE")).filter_map(|l| l.split_whitespace().next()).map(str::to_string).collect()
}

#[test]
fn an_ensemble_not_yet_run_is_one_line_and_a_malformed_one_is_bad_input() {
    let tmp = layout();
    let dir = tmp.path();
    let run = || regpipe(&["--quiet", "run", "experiments/crpi-ur5.toml", "--out", "out"], dir);
    let out = run();
    assert_eq!(out.code, 0, "{}", out.stderr);
    let missing_line = || {
        let html = std::fs::read_to_string(dir.join("out/index.html")).unwrap();
        assert_eq!(html.matches("has no summary.json").count(), 1, "the line, once");
        let dom = parse(&html);
        let mut notes = Vec::new();
        find(&by_id(&dom, "first-screen").unwrap(), &|n| attribute(n, "class").as_deref() == Some("note"), &mut notes);
        notes.iter().map(text).collect::<Vec<_>>()
    };
    assert_eq!(
        missing_line(),
        [
            "The ensemble named in the experiment file, reports/crpi-ensemble, has no summary.json: run regpipe ensemble <ensemble file> --out reports/crpi-ensemble."
        ]
    );

    // An ensemble file beside the experiment that runs it: the line names it.
    std::fs::write(dir.join("experiments/crpi-ensemble.toml"), "[ensemble]\nid = \"crpi-ensemble\"\nexperiment = \"crpi-ur5.toml\"\n").unwrap();
    assert!(stale(dir).contains(&"report".to_string()));
    assert_eq!(run().code, 0);
    assert_eq!(
        missing_line(),
        [
            "The ensemble named in the experiment file, reports/crpi-ensemble, has no summary.json: run regpipe ensemble experiments/crpi-ensemble.toml --out reports/crpi-ensemble."
        ]
    );

    // Its summary is part of the report node's input, and its error budget of the advice's
    // (the predicted-versus-observed reading names the largest source): writing it stales
    // those two alone.
    let folder = dir.join("reports/crpi-ensemble");
    std::fs::create_dir_all(&folder).unwrap();
    let committed = std::fs::read_to_string(root().join("reports/tase2018-ensemble/summary.json")).unwrap();
    std::fs::write(folder.join("summary.json"), &committed).unwrap();
    assert_eq!(stale(dir), ["advice", "report"]);
    assert_eq!(run().code, 0);
    let dom = parse(&std::fs::read_to_string(dir.join("out/index.html")).unwrap());
    let (_, rows) = first_screen_table(&dom);
    // True in 927 of the 1000 testbeds, detected in 833 of those (not "supported in 836").
    assert_eq!(rows[0][rows[0].len() - 2..], ["92.7 % (927/1000)", "89.9 % (833/927)"]);
    let manifest = json(&dir.join("out/manifest.json"));
    assert!(manifest["inputs"].as_array().unwrap().iter().any(|i| i["path"] == "../reports/crpi-ensemble/summary.json"), "{manifest}");
    // An edited rate: the report again, and nothing else.
    let edited = committed.replacen("\"count\": 836,", "\"count\": 835,", 1).replacen("\"fraction\": 0.836,", "\"fraction\": 0.835,", 1);
    assert_ne!(edited, committed);
    std::fs::write(folder.join("summary.json"), &edited).unwrap();
    assert_eq!(stale(dir), ["report"]);

    // Malformed: exit 2, one message naming the file and the field; the report is kept.
    std::fs::write(folder.join("summary.json"), committed.replacen("\"count\": 836,", "\"count\": \"many\",", 1)).unwrap();
    let out = run();
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("reports/crpi-ensemble/summary.json") && out.stderr.contains("verdicts[0].supported.count"), "{}", out.stderr);
    assert_eq!(out.stderr.trim().lines().count(), 1, "{}", out.stderr);
    // A pose does not depend on the ensemble: export reads no summary.
    let out = regpipe(&["export", "experiments/crpi-ur5.toml", "--variant", "least-squares"], dir);
    assert_eq!(out.code, 0, "{}", out.stderr);
    std::fs::write(folder.join("summary.json"), "{\"members\": ").unwrap();
    let out = run();
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("summary.json") && out.stderr.contains("line 1"), "{}", out.stderr);
    assert!(dir.join("out/index.html").is_file());
}

#[test]
fn ensemble_members_do_not_read_the_ensemble_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::create_dir_all(dir.join("experiments")).unwrap();
    for name in ["tase2018-testbed.toml", "tase2018-sites.csv", "tase2018.toml"] {
        std::fs::copy(root().join("experiments").join(name), dir.join("experiments").join(name)).unwrap();
    }
    copy_recursive(&root().join("paper"), &dir.join("paper"));
    copy_recursive(&root().join("raw-data/tase2018"), &dir.join("raw-data/tase2018"));
    // The experiment names reports/tase2018-ensemble; a broken summary there would stop
    // anything that read it.
    std::fs::create_dir_all(dir.join("reports/tase2018-ensemble")).unwrap();
    std::fs::write(dir.join("reports/tase2018-ensemble/summary.json"), "not json").unwrap();
    std::fs::write(
        dir.join("experiments/one.toml"),
        "[ensemble]\nid = \"one\"\ntestbed = \"tase2018-testbed.toml\"\nexperiment = \"tase2018.toml\"\nseeds = { first = 2018, count = 1 }\nsweep_max_subsets = 2\n",
    )
    .unwrap();
    let out = regpipe(&["--quiet", "ensemble", "experiments/one.toml", "--out", "ens"], dir);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert_eq!(json(&dir.join("ens/summary.json"))["members"], 1);
    // The run itself does read it.
    let out = regpipe(&["--quiet", "run", "experiments/tase2018.toml", "--out", "r"], dir);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("tase2018-ensemble/summary.json"), "{}", out.stderr);
}
