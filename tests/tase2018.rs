//! The main job: `regpipe run experiments/tase2018.toml`. The committed `reports/tase2018/`
//! is exactly what it produces, and every table number and the report's text are locked.

mod common;
#[path = "common/digest.rs"]
mod digest;

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The report's HTML with each inline `<svg>...</svg>` replaced by a marker: the figures
/// are locked byte for byte by the committed report, the text is reviewable here.
fn html_without_svg(html: &str) -> String {
    let mut out = String::with_capacity(html.len());
    let mut rest = html;
    while let Some(start) = rest.find("<svg") {
        out.push_str(&rest[..start]);
        let Some(end) = rest[start..].find("</svg>") else { break };
        out.push_str("<svg/>");
        rest = &rest[start + end + "</svg>".len()..];
    }
    out.push_str(rest);
    out
}

#[test]
fn the_committed_report_is_what_run_produces_and_its_numbers_are_locked() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("tase2018");
    let run = common::regpipe(&["--quiet", "run", "experiments/tase2018.toml", "--force", "--out", out.to_str().unwrap()], root());
    assert_eq!(run.code, 0, "{}", run.stderr);
    common::assert_same_tree(&root().join("reports/tase2018"), &out);
    insta::assert_snapshot!("tase2018_tables", digest::tables_digest(&out));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    insta::assert_snapshot!("tase2018_report_html", html_without_svg(&html));
}

/// The summary's first lines state this run's agreement with the paper, per table, as the
/// counts of `tables/agreement.json`, and the paper's self-consistency apart from it.
#[test]
fn the_summary_states_the_run_versus_paper_counts() {
    let dir = root().join("reports/tase2018");
    let agreement: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("tables/agreement.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let summary = &html[html.find("id=\"summary\"").unwrap()..html.find("class=\"conclusions\"").unwrap()];
    for (table, name) in [("table1", "Table I"), ("table2", "Table II")] {
        let t = &agreement["tables"][table];
        let expected = format!(
            "{name}: stars {} of {} (starring every row scores {}, none {}), values {} of {}",
            t["stars_agree"], t["stars_total"], t["stars_if_all_starred"], t["stars_if_none_starred"], t["values_agree"], t["values_total"]
        );
        assert!(summary.contains(&expected), "the summary lacks {expected:?}");
    }
    // The baselines are the paper's stars and blanks: Table I stars 5 of its 7 rows,
    // Table II 8 of its 18 compared cells; the capture model's Table III 4 of 7.
    let baselines = |table: &str| (agreement["tables"][table]["stars_if_all_starred"].as_u64(), agreement["tables"][table]["stars_if_none_starred"].as_u64());
    assert_eq!(baselines("table1"), (Some(5), Some(2)));
    assert_eq!(baselines("table2"), (Some(8), Some(10)));
    assert_eq!(baselines("table3_model"), (Some(4), Some(3)));
    // Each equals the count of the paper's stars (or blanks) among the compared cells.
    for table in ["table1", "table2", "table3_model"] {
        let stars: Vec<&serde_json::Value> = agreement["cells"].as_array().unwrap().iter().filter(|c| c["table"] == table && c["kind"] == "star").collect();
        let starred = stars.iter().filter(|c| c["paper"].as_f64() == Some(1.0)).count() as u64;
        assert_eq!(baselines(table), (Some(starred), Some(stars.len() as u64 - starred)), "{table}");
    }
    let t3 = &agreement["tables"]["table3"];
    assert_eq!(t3["stars_total"], 0, "reconstructed outcomes: Table III's stars are inputs, not counted");
    assert!(summary.contains(&format!("Table III: values {} of {}", t3["values_agree"], t3["values_total"])));
    assert!(summary.contains("table3.successes, table3.ps, table3.significant"), "the inputs are named");
    assert!(summary.contains("The paper's self-consistency") || summary.contains("The paper&#x27;s self-consistency"));
    assert!(!summary.contains("match the published numbers"), "the self-check is not presented as reproduction");
}

#[test]
fn the_paper_check_reproduces_the_published_ps_column_stars_and_section_v() {
    let check: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("reports/tase2018/tables/paper_check.json")).unwrap()).unwrap();
    assert_eq!(check["all_ok"], true);
    let names: Vec<&str> = check["checks"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    for expected in ["Table III PS, Large 3-point", "Table III PS, SA Large 5-point"] {
        assert!(names.contains(&expected), "{names:?}");
    }
}

#[test]
fn the_report_prints_to_a_pdf_of_the_expected_length() {
    if regpipe::report::find_chromium().is_none() {
        assert!(std::env::var_os("REGPIPE_REQUIRE_CHROMIUM").is_none(), "REGPIPE_REQUIRE_CHROMIUM is set but no Chromium is on PATH");
        println!("note: no Chromium on PATH, the PDF report is not tested here");
        let tmp = tempfile::tempdir().unwrap();
        let run = common::regpipe(&["run", "experiments/tase2018.toml", "--pdf", "--out", tmp.path().join("r").to_str().unwrap()], root());
        assert_eq!(run.code, 1, "{}", run.stderr);
        assert!(run.stderr.contains("Chromium"), "{}", run.stderr);
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("tase2018");
    let run = common::regpipe(&["--quiet", "run", "experiments/tase2018.toml", "--pdf", "--out", out.to_str().unwrap()], root());
    assert_eq!(run.code, 0, "{}", run.stderr);
    let pdf = std::fs::read(out.join("report.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF"));
    let pages = pdf.windows(b"/Type /Page".len()).enumerate().filter(|(i, w)| *w == b"/Type /Page" && pdf.get(i + w.len()) != Some(&b's')).count();
    assert_eq!(pages, EXPECTED_PAGES, "report.pdf has {pages} pages");
}

/// A4 pages of the tase2018 report as Debian's Chromium prints it.
const EXPECTED_PAGES: usize = 27;
