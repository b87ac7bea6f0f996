//! `regpipe run` as a cached, reproducible graph: determinism, incrementality, faults.

mod common;

use std::path::Path;

use common::{assert_same_tree, edit, mini, ran, regpipe, run_ok};

fn report(dir: &Path) -> std::path::PathBuf {
    dir.join("reports/mini")
}

fn sorted(ids: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = ids.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

#[test]
fn cold_forced_and_single_threaded_runs_are_byte_identical() {
    let (a, _) = mini();
    let (b, _) = mini();
    run_ok(a.path(), &[]);
    run_ok(b.path(), &[]);
    assert_same_tree(&report(a.path()), &report(b.path()));

    let forced = tempfile::tempdir().unwrap();
    run_ok(a.path(), &["--force", "--out", forced.path().join("r").to_str().unwrap()]);
    assert_same_tree(&report(a.path()), &forced.path().join("r"));

    let (c, _) = mini();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_regpipe"))
        .args(["run", "mini.toml"])
        .env("RAYON_NUM_THREADS", "1")
        .current_dir(c.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_same_tree(&report(a.path()), &report(c.path()));

    let (d, _) = mini();
    run_ok(d.path(), &["--jobs", "2"]);
    assert_same_tree(&report(a.path()), &report(d.path()));
}

#[test]
fn a_second_run_recomputes_nothing_and_gives_the_same_results() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let first = common::tree(&report(dir.path()));
    let out = run_ok(dir.path(), &[]);
    assert!(out.stdout.contains("(0 ran, 28 cached)"), "{}", out.stdout);
    assert!(ran(&report(dir.path())).is_empty());
    // Byte-identical, the manifest included.
    assert!(first == common::tree(&report(dir.path())), "the report changed on a cached run");
}

#[test]
fn a_run_that_would_write_the_same_bytes_rewrites_nothing_and_says_so() {
    let (dir, toml) = mini();
    let first = run_ok(dir.path(), &[]);
    assert!(!first.stdout.contains("up to date"), "{}", first.stdout);
    let index = report(dir.path()).join("index.html");
    let written = std::fs::metadata(&index).unwrap().modified().unwrap();
    let cached = run_ok(dir.path(), &[]);
    assert!(cached.stdout.contains("(up to date: nothing rewritten)"), "{}", cached.stdout);
    assert_eq!(std::fs::metadata(&index).unwrap().modified().unwrap(), written, "index.html was rewritten");
    // A file removed, added or changed in the folder is not the same report: it is rewritten.
    std::fs::write(report(dir.path()).join("notes.txt"), b"mine").unwrap();
    std::fs::write(report(dir.path()).join("tables/table1.csv"), b"edited").unwrap();
    let repaired = run_ok(dir.path(), &[]);
    assert!(!repaired.stdout.contains("up to date"), "{}", repaired.stdout);
    assert!(!report(dir.path()).join("notes.txt").exists());
    // So is a change of the inputs.
    common::edit(&toml, "iterations = 2000", "iterations = 1500");
    assert!(!run_ok(dir.path(), &[]).stdout.contains("up to date"));
}

#[test]
fn temporary_files_of_a_killed_run_are_removed_by_the_next() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let cache = dir.path().join(".regpipe-cache/mini");
    let entry = cache_files(dir.path()).into_iter().next().unwrap();
    let abandoned = entry.with_extension("tmp-999999");
    std::fs::write(&abandoned, b"half an entry").unwrap();
    run_ok(dir.path(), &[]);
    assert!(!abandoned.exists(), "{} is still in {}", abandoned.display(), cache.display());
}

#[test]
fn editing_one_training_seating_recomputes_exactly_its_downstream() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    // B2 trains only all-5pt and ls.
    let seatings = dir.path().join("mini/seatings.csv");
    let text = std::fs::read_to_string(&seatings).unwrap();
    let line = text.lines().find(|l| l.starts_with("registration,B2,2,")).unwrap().to_string();
    let (head, z) = line.rsplit_once(',').unwrap();
    let moved = format!("{head},{}", z.parse::<f64>().unwrap() + 0.01);
    edit(&seatings, &line, &moved);
    run_ok(dir.path(), &[]);
    assert_eq!(
        ran(&report(dir.path())),
        sorted(&[
            "register/all-5pt",
            "register/ls",
            "evaluate/all-5pt",
            "evaluate/ls",
            "loso/all-5pt",
            "loso/ls",
            "table1",
            "table2",
            "table3",
            "section5",
            "uncertainty",
            "paired",
            "heldout",
            "like-for-like",
            "tre",
            "orientation",
            "conclusions",
            "advice",
            "report"
        ])
    );
}

#[test]
fn editing_an_annealing_parameter_recomputes_that_variant_and_its_dependents() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    edit(&dir.path().join("mini.toml"), "iterations = 2000", "iterations = 1500");
    let dag = regpipe(&["dag", "mini.toml"], dir.path());
    let state = |id: &str| dag.stdout.lines().find(|l| l.split_whitespace().next() == Some(id)).unwrap_or_default().to_string();
    assert!(state("register/sa-corner").ends_with("STALE: input changed: method"), "{}", dag.stdout);
    assert!(state("evaluate/sa-corner").ends_with("STALE: upstream changed: register/sa-corner"), "{}", dag.stdout);
    assert!(state("register/corner-3pt").ends_with("fresh"), "{}", dag.stdout);
    run_ok(dir.path(), &[]);
    assert_eq!(
        ran(&report(dir.path())),
        sorted(&[
            "register/sa-corner",
            "evaluate/sa-corner",
            "loso/sa-corner",
            "table1",
            "table2",
            "table3",
            "section5",
            "uncertainty",
            "paired",
            "heldout",
            "like-for-like",
            "tre",
            "orientation",
            "conclusions",
            "advice",
            "report"
        ])
    );
}

fn cache_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let cache = dir.join(".regpipe-cache/mini");
    let mut files: Vec<_> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json") && !p.to_string_lossy().ends_with(".record.json"))
        .collect();
    files.sort();
    files
}

#[test]
fn a_truncated_cache_entry_is_detected_and_recomputed() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let before = common::tree(&report(dir.path()));
    let entry = cache_files(dir.path()).into_iter().find(|p| p.to_string_lossy().contains("table2")).unwrap();
    let bytes = std::fs::read(&entry).unwrap();
    std::fs::write(&entry, &bytes[..bytes.len() / 2]).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(out.stderr.contains("cache entry of table2 was invalid (truncated"), "{}", out.stderr);
    assert_eq!(ran(&report(dir.path())), sorted(&["table2"]));
    let after = common::tree(&report(dir.path()));
    for ((name, a), (_, b)) in before.iter().zip(&after) {
        if name != "manifest.json" {
            assert!(a == b, "{name} differs after recovering the cache");
        }
    }
}

#[test]
fn a_cache_entry_from_another_version_is_not_trusted() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let entry = cache_files(dir.path()).into_iter().find(|p| p.to_string_lossy().contains("register_ls")).unwrap();
    let text = std::fs::read_to_string(&entry).unwrap();
    let version = format!("\"regpipe\":\"{}\"", env!("CARGO_PKG_VERSION"));
    assert!(text.contains(&version));
    std::fs::write(&entry, text.replacen(&version, "\"regpipe\":\"0.0.1\"", 1)).unwrap();
    let out = run_ok(dir.path(), &[]);
    assert!(out.stderr.contains("written by regpipe 0.0.1"), "{}", out.stderr);
    assert_eq!(ran(&report(dir.path())), sorted(&["register/ls"]));
}

#[test]
fn bad_input_after_a_good_run_leaves_the_previous_report_untouched() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let before = common::tree(&report(dir.path()));
    edit(&dir.path().join("mini/sites.csv"), "A2,150,0,0", "A2,abc,0,0");
    let out = regpipe(&["run", "mini.toml"], dir.path());
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("sites.csv: line 3, column `x_mm`"), "{}", out.stderr);
    assert_eq!(before, common::tree(&report(dir.path())));
    // nothing half-written beside it
    let names: Vec<String> = std::fs::read_dir(dir.path().join("reports")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, vec!["mini".to_string()]);
}

#[test]
fn a_read_only_reports_folder_is_a_machine_failure_and_changes_nothing() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let before = common::tree(&report(dir.path()));
    let reports = dir.path().join("reports");
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&reports, std::fs::Permissions::from_mode(0o555)).unwrap();
    // root ignores permissions; only assert where the folder really is read-only
    let probe = reports.join(".probe");
    let writable = std::fs::write(&probe, b"x").is_ok();
    let _ = std::fs::remove_file(&probe);
    let out = regpipe(&["run", "mini.toml", "--force"], dir.path());
    std::fs::set_permissions(&reports, std::fs::Permissions::from_mode(0o755)).unwrap();
    if writable {
        eprintln!("note: running as a user that can write read-only folders; exercising a file in place of the folder instead");
        std::fs::remove_dir_all(&reports).unwrap();
        std::fs::write(&reports, b"not a folder").unwrap();
        let out = regpipe(&["run", "mini.toml"], dir.path());
        assert_eq!(out.code, 1, "{}", out.stderr);
        assert!(out.stderr.contains("reports"), "{}", out.stderr);
        assert_eq!(std::fs::read(&reports).unwrap(), b"not a folder");
        return;
    }
    assert_eq!(out.code, 1, "{}", out.stderr);
    assert!(out.stderr.contains("reports"), "{}", out.stderr);
    assert_eq!(before, common::tree(&report(dir.path())));
}

#[test]
fn two_runs_at_once_do_not_corrupt_cache_or_report() {
    let (dir, _) = mini();
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_regpipe"))
            .args(["run", "mini.toml", "--force"])
            .current_dir(dir.path())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success() && b.status.success(), "{}\n{}", String::from_utf8_lossy(&a.stderr), String::from_utf8_lossy(&b.stderr));
    let (fresh, _) = mini();
    run_ok(fresh.path(), &[]);
    assert_same_tree(&report(dir.path()), &report(fresh.path()));
    let out = run_ok(dir.path(), &[]);
    assert!(out.stdout.contains("(0 ran, 28 cached)"), "{}", out.stdout);
}

#[test]
fn an_interrupted_run_leaves_either_the_previous_report_or_the_complete_new_one() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let before = common::tree(&report(dir.path()));
    edit(&dir.path().join("mini.toml"), "iterations = 2000", "iterations = 2500");
    for delay_ms in [30, 120, 250] {
        let child =
            std::process::Command::new(env!("CARGO_BIN_EXE_regpipe")).args(["--quiet", "run", "mini.toml", "--force"]).current_dir(dir.path()).spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        let mut child = child;
        let _ = child.wait();
        let after = common::tree(&report(dir.path()));
        let complete = after.iter().any(|(n, _)| n == "index.html") && after.iter().any(|(n, _)| n == "manifest.json");
        assert!(after == before || complete, "a partial report after an interrupt at {delay_ms} ms");
    }
    // The next run cleans up whatever an interrupt left beside the report.
    run_ok(dir.path(), &[]);
    let names: Vec<String> = std::fs::read_dir(dir.path().join("reports")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, vec!["mini".to_string()]);
}

#[test]
fn text_from_input_files_is_escaped_in_the_report_and_neutralised_in_csv() {
    let (dir, _) = mini();
    edit(&dir.path().join("mini.toml"), "label = \"Corner 3-point\"", "label = \"<script>alert(1)</script>\"");
    edit(&dir.path().join("mini.toml"), "label = \"Least squares\"", "label = \"=HYPERLINK(\\\"http://x\\\")\"");
    run_ok(dir.path(), &[]);
    let html = std::fs::read_to_string(report(dir.path()).join("index.html")).unwrap();
    assert!(!html.contains("<script>alert(1)</script>"), "the label reached the HTML unescaped");
    assert!(html.contains("&lt;script&gt;alert(1)&lt;"), "the escaped label is missing");
    assert!(!html.contains("<script"), "a script element in the report");
    let csv = std::fs::read_to_string(report(dir.path()).join("tables/table1.csv")).unwrap();
    assert!(csv.contains(",\"'=HYPERLINK(\"\"http://x\"\")\","), "{csv}");
    assert!(!csv.contains(",=HYPERLINK"), "{csv}");
}

/// The text minijinja writes for `text` in an HTML template.
fn html_escaped(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&#x27;").replace('/', "&#x2f;")
}

/// The page with the glossary's links taken out: the first use of a term is linked, so a
/// sentence reads as its JSON does only without them.
fn without_term_links(html: &str) -> String {
    let mut out = String::with_capacity(html.len());
    let mut rest = html;
    while let Some(at) = rest.find("<a class=\"term\"") {
        out.push_str(&rest[..at]);
        let open_end = at + rest[at..].find('>').unwrap() + 1;
        let close = open_end + rest[open_end..].find("</a>").unwrap();
        out.push_str(&rest[open_end..close]);
        rest = &rest[close + "</a>".len()..];
    }
    out.push_str(rest);
    out
}

#[test]
fn the_verdicts_are_data_the_report_renders_and_quote_only_their_own_numbers() {
    let (dir, _) = mini();
    run_ok(dir.path(), &[]);
    let text = std::fs::read_to_string(report(dir.path()).join("tables/conclusions.json")).unwrap();
    let table: serde_json::Value = serde_json::from_str(&text).unwrap();
    let html = without_term_links(&std::fs::read_to_string(report(dir.path()).join("index.html")).unwrap());
    let rows = table["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for row in rows {
        let unsourced = regpipe::tables::conclusions::unsourced_numbers(row);
        assert!(unsourced.is_empty(), "conclusion {}: {unsourced:?}", row["number"]);
        for key in ["verdict", "held_out_verdict"] {
            let verdict = row[key].as_str().unwrap();
            assert!(["supported", "contradicted", "inconclusive", "not-assessable"].contains(&verdict), "{verdict}");
            assert!(html.contains(&format!("verdict {verdict}\">")), "{key} {verdict} is not rendered");
        }
        for line in row["evidence"].as_array().unwrap().iter().chain(row["held_out"]["evidence"].as_array().unwrap()) {
            let line = html_escaped(line.as_str().unwrap());
            assert!(html.contains(&format!("<li>{line}</li>")), "the report does not show {line:?}");
        }
    }
}
