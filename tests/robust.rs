//! Nothing lost, whatever happens: SIGKILL at many points (inside the swap too), SIGINT and
//! SIGTERM, two runs at once, byte-identical outputs however they were made, and input
//! files written by any editor (BOM, CRLF, quotes, non-ASCII text).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_same_tree, edit, mini, regpipe, run_ok, tree};

type Tree = Vec<(String, Vec<u8>)>;

fn report(dir: &Path) -> PathBuf {
    dir.join("reports/mini")
}

fn spawn(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Child {
    let mut command = Command::new(env!("CARGO_BIN_EXE_regpipe"));
    command.args(args).current_dir(dir).stdout(Stdio::piped()).stderr(Stdio::piped());
    for (k, v) in env {
        command.env(k, v);
    }
    command.spawn().unwrap()
}

/// Names in `reports/` other than the report itself (left-overs of a run).
fn beside_report(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir.join("reports")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| n != "mini").collect();
    names.sort();
    names
}

/// Waits until the run with `pid` holds the experiment's lock (it writes its pid there).
fn wait_for_lock(dir: &Path, pid: u32) {
    let lock = dir.join(".regpipe-cache/mini/run.lock");
    let start = Instant::now();
    while std::fs::read_to_string(&lock).unwrap_or_default() != format!("pid {pid}") {
        assert!(start.elapsed() < Duration::from_secs(60), "run {pid} never took the lock");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[cfg(unix)]
fn signal(child: &Child, signal: i32) {
    // SAFETY: kill(2) on a child we spawned and have not reaped, with a constant signal.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    assert_eq!(rc, 0);
}

/// A report that is exactly one of `complete` (never a mix, never partial).
fn assert_one_of(dir: &Path, complete: &[&Tree], when: &str) {
    let now = tree(&report(dir));
    assert!(complete.iter().any(|t| **t == now), "after {when}: the report is neither the previous nor the new one ({} files)", now.len());
}

/// The annealing iterations of the mini experiment: 2000 gives the old report, 2500 the new.
fn set_iterations(toml: &std::path::Path, iterations: u32) {
    let text = std::fs::read_to_string(toml).unwrap();
    let text = text.replace("iterations = 2000", &format!("iterations = {iterations}")).replace("iterations = 2500", &format!("iterations = {iterations}"));
    std::fs::write(toml, text).unwrap();
}

/// The previous report and the one an edited experiment gives, for the crash tests.
fn old_and_new() -> (tempfile::TempDir, Tree, Tree) {
    let (dir, toml) = mini();
    run_ok(dir.path(), &[]);
    let old = tree(&report(dir.path()));
    let (fresh, fresh_toml) = mini();
    edit(&fresh_toml, "iterations = 2000", "iterations = 2500");
    run_ok(fresh.path(), &[]);
    let new = tree(&report(fresh.path()));
    assert_ne!(old, new);
    edit(&toml, "iterations = 2000", "iterations = 2500");
    (dir, old, new)
}

#[cfg(unix)]
#[test]
fn sigkill_inside_the_swap_leaves_a_complete_report_old_or_new() {
    use std::os::unix::process::ExitStatusExt;
    if !cfg!(debug_assertions) {
        eprintln!("the kill points are compiled into debug builds only; skipped");
        return;
    }
    let (dir, old, new) = old_and_new();
    let toml = dir.path().join("mini.toml");
    // (kill point, fallback swap instead of the exchange)
    for (point, fallback) in [("before-swap", false), ("after-swap", false), ("before-swap", true), ("after-aside", true), ("after-swap", true)] {
        // A run that would write the report already there swaps nothing: aim each run at
        // the other of the two reports.
        let at_new = report(dir.path()).exists() && tree(&report(dir.path())) == new;
        set_iterations(&toml, if at_new { 2000 } else { 2500 });
        let mut env = vec![("REGPIPE_TEST_KILL_AT", point)];
        if fallback {
            env.push(("REGPIPE_TEST_NO_EXCHANGE", "1"));
        }
        let out = spawn(dir.path(), &["--quiet", "run", "mini.toml", "--force"], &env).wait_with_output().unwrap();
        assert_eq!(out.status.signal(), Some(libc::SIGKILL), "{point}: not killed: {}", String::from_utf8_lossy(&out.stderr));
        let when = format!("SIGKILL at {point}{}", if fallback { " (fallback)" } else { "" });
        if point == "after-aside" {
            // The only moment without a report at its path, and only in the fallback: the
            // previous report is beside it, whole, and the next run puts it back first.
            assert!(!report(dir.path()).exists());
            let aside: Vec<String> = beside_report(dir.path()).into_iter().filter(|n| n.starts_with(".mini.old-")).collect();
            assert_eq!(aside.len(), 1, "{when}: {:?}", beside_report(dir.path()));
            let aside = tree(&dir.path().join("reports").join(&aside[0]));
            assert!(aside == old || aside == new, "{when}: the moved-aside report is not whole");
            // The next run puts it back before anything else: killed just before its own
            // swap, it leaves exactly that report in place.
            let out = spawn(dir.path(), &["--quiet", "run", "mini.toml"], &[("REGPIPE_TEST_KILL_AT", "before-swap")]).wait_with_output().unwrap();
            assert_eq!(out.status.signal(), Some(libc::SIGKILL));
            assert!(tree(&report(dir.path())) == aside, "{when}: the moved-aside report was not restored");
        }
        assert_one_of(dir.path(), &[&old, &new], &when);
    }
    // Whatever was left beside the report goes with the next run.
    set_iterations(&toml, 2500);
    run_ok(dir.path(), &[]);
    assert_eq!(tree(&report(dir.path())), new);
    assert_eq!(beside_report(dir.path()), Vec::<String>::new());
}

#[cfg(unix)]
#[test]
fn sigkill_at_any_moment_leaves_a_complete_report_old_or_new() {
    let (dir, old, new) = old_and_new();
    // Spread over a whole run: start, compute, writing, swap, clean-up.
    for delay_ms in [0u64, 5, 10, 20, 30, 45, 60, 80, 100, 130, 160, 200, 260, 330, 420] {
        let mut child = spawn(dir.path(), &["--quiet", "run", "mini.toml", "--force"], &[]);
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        if report(dir.path()).exists() {
            assert_one_of(dir.path(), &[&old, &new], &format!("SIGKILL after {delay_ms} ms"));
        } else {
            panic!("no report after SIGKILL at {delay_ms} ms");
        }
    }
    run_ok(dir.path(), &[]);
    assert_eq!(tree(&report(dir.path())), new);
    assert_eq!(beside_report(dir.path()), Vec::<String>::new());
}

/// A run whose annealing takes many seconds, started and holding its lock.
fn slow_run(dir: &Path, extra: &[&str]) -> Child {
    let mut args = vec!["run", "mini.toml"];
    args.extend_from_slice(extra);
    let child = spawn(dir, &args, &[]);
    wait_for_lock(dir, child.id());
    child
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_exit_130_and_143_and_keep_the_previous_report() {
    let (dir, toml) = mini();
    run_ok(dir.path(), &[]);
    let before = tree(&report(dir.path()));
    edit(&toml, "iterations = 2000", "iterations = 5000000");
    for (sig, code, name) in [(libc::SIGINT, 130, "SIGINT"), (libc::SIGTERM, 143, "SIGTERM")] {
        let child = slow_run(dir.path(), &[]);
        std::thread::sleep(Duration::from_millis(150));
        let start = Instant::now();
        signal(&child, sig);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{name}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.starts_with(&format!("error: interrupted by {name}")), "{stderr}");
        // The annealing node still computing is abandoned, not waited for.
        assert!(start.elapsed() < Duration::from_secs(5), "{name} took {:?}", start.elapsed());
        assert!(tree(&report(dir.path())) == before, "{name} changed the previous report");
        assert_eq!(beside_report(dir.path()), Vec::<String>::new());
    }
}

/// Waits until the run `pid` has written its whole staging folder and is about to swap.
fn wait_for_staged(dir: &Path, pid: u32) {
    let manifest = dir.join(format!("reports/.mini.tmp-{pid}/manifest.json"));
    let start = Instant::now();
    while !manifest.exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "run {pid} never staged its report");
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(100));
}

#[cfg(unix)]
#[test]
fn sigint_while_the_report_is_staged_removes_it_and_a_second_one_exits_at_once() {
    if !cfg!(debug_assertions) {
        eprintln!("the pause points are compiled into debug builds only; skipped");
        return;
    }
    let (dir, toml) = mini();
    run_ok(dir.path(), &[]);
    let before = tree(&report(dir.path()));
    edit(&toml, "iterations = 2000", "iterations = 2500");
    // Once: the staging folder is removed, the previous report kept.
    let child = spawn(dir.path(), &["run", "mini.toml"], &[("REGPIPE_TEST_PAUSE_AT", "commit")]);
    wait_for_staged(dir.path(), child.id());
    signal(&child, libc::SIGINT);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(tree(&report(dir.path())) == before, "the staged report replaced the previous one");
    assert_eq!(beside_report(dir.path()), Vec::<String>::new(), "the staging folder was not removed");
    // Twice, with the run stuck: the second one ends it at once, the report is untouched.
    let mut child = spawn(dir.path(), &["run", "mini.toml"], &[("REGPIPE_TEST_STALL_AT", "commit")]);
    wait_for_staged(dir.path(), child.id());
    let start = Instant::now();
    signal(&child, libc::SIGINT);
    std::thread::sleep(Duration::from_millis(200));
    assert!(child.try_wait().unwrap().is_none(), "one SIGINT ended a run with an open staging folder at once");
    signal(&child, libc::SIGINT);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(start.elapsed() < Duration::from_secs(10));
    assert!(tree(&report(dir.path())) == before);
    // The next run clears what the second signal left.
    run_ok(dir.path(), &[]);
    assert_eq!(beside_report(dir.path()), Vec::<String>::new());
}

#[cfg(unix)]
#[test]
fn two_runs_at_once_from_the_cli_the_second_refuses_or_waits() {
    let (dir, toml) = mini();
    edit(&toml, "iterations = 2000", "iterations = 5000000");
    let first = slow_run(dir.path(), &["--force"]);
    let first_pid = first.id();

    let refused = regpipe(&["run", "mini.toml", "--no-wait"], dir.path());
    assert_eq!(refused.code, 2, "{}", refused.stderr);
    assert!(refused.stderr.contains("in progress") && refused.stderr.contains(&format!("pid {}", first.id())), "{}", refused.stderr);
    assert_eq!(refused.stderr.lines().count(), 1, "{}", refused.stderr);

    // Without --no-wait the second one says it waits, then takes the lock when it is free.
    let second = spawn(dir.path(), &["run", "mini.toml"], &[]);
    std::thread::sleep(Duration::from_millis(300));
    signal(&first, libc::SIGINT);
    assert_eq!(first.wait_with_output().unwrap().status.code(), Some(130));
    wait_for_lock(dir.path(), second.id());
    signal(&second, libc::SIGINT);
    let out = second.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("waiting for another regpipe run of mini (held by pid {first_pid})")), "{stderr}");
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(!report(dir.path()).exists(), "an interrupted first run left a report");
}

#[test]
fn cold_cached_forced_and_single_threaded_outputs_are_byte_identical() {
    let (a, _) = mini();
    run_ok(a.path(), &[]);
    let cold = tree(&report(a.path()));
    let cached = run_ok(a.path(), &[]);
    assert!(cached.stdout.contains("(0 ran, 28 cached)"), "{}", cached.stdout);
    assert!(tree(&report(a.path())) == cold, "a cached run wrote different bytes");
    run_ok(a.path(), &["--force"]);
    assert!(tree(&report(a.path())) == cold, "a forced run wrote different bytes");
    let (b, _) = mini();
    run_ok(b.path(), &["--jobs", "1"]);
    assert_same_tree(&report(a.path()), &report(b.path()));
    let (c, _) = mini();
    run_ok(c.path(), &["--jobs", "2"]);
    assert_same_tree(&report(a.path()), &report(c.path()));
    // What ran is recorded beside the cache instead.
    let last: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(b.path().join(".regpipe-cache/mini/last-run.json")).unwrap()).unwrap();
    assert_eq!(last["threads"], 1);
    assert!(last["nodes"].as_array().unwrap().iter().all(|n| n["status"] == "ran" && n["compute_ms"].is_number()));
}

/// Rewrites a text file as another editor would: BOM, CRLF, every CSV field quoted, blank
/// trailing lines.
fn as_windows_editor(file: &Path) {
    let text = std::fs::read_to_string(file).unwrap();
    let csv = file.extension().is_some_and(|e| e == "csv");
    let lines: Vec<String> =
        text.lines().map(|l| if csv { l.split(',').map(|f| format!("\"{f}\"")).collect::<Vec<_>>().join(",") } else { l.to_string() }).collect();
    std::fs::write(file, format!("\u{feff}{}\r\n\r\n\r\n", lines.join("\r\n"))).unwrap();
}

#[test]
fn bom_crlf_quoted_fields_and_blank_lines_give_the_same_report() {
    let (plain, _) = mini();
    run_ok(plain.path(), &[]);
    let (windows, toml) = mini();
    for f in ["sites.csv", "seatings.csv", "peg_trials.csv", "dataset.toml"] {
        as_windows_editor(&windows.path().join("mini").join(f));
    }
    as_windows_editor(&toml);
    run_ok(windows.path(), &[]);
    // Same results; only the manifest differs, by the input files' hashes.
    let (a, b) = (tree(&report(plain.path())), tree(&report(windows.path())));
    assert_eq!(a.len(), b.len());
    for ((name, x), (other, y)) in a.iter().zip(&b) {
        assert_eq!(name, other);
        if name != "manifest.json" {
            assert!(x == y, "{name} differs for a file saved with BOM, CRLF and quotes");
        }
    }
}

#[test]
fn invalid_utf8_in_any_input_is_bad_input_naming_file_and_line() {
    for (file, line) in [("mini/sites.csv", 3), ("mini/seatings.csv", 3), ("mini/peg_trials.csv", 3), ("mini/dataset.toml", 2), ("mini.toml", 3)] {
        let (dir, _) = mini();
        let path = dir.path().join(file);
        let text = std::fs::read(&path).unwrap();
        let mut lines: Vec<Vec<u8>> = text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
        lines[line - 1].splice(0..0, *b"\xff\xfe");
        std::fs::write(&path, lines.join(&b'\n')).unwrap();
        for command in ["check", "run"] {
            let out = regpipe(&[command, "mini.toml"], dir.path());
            assert_eq!(out.code, 2, "{file}: {}", out.stderr);
            assert_eq!(out.stderr.lines().count(), 1, "{}", out.stderr);
            assert!(out.stderr.contains(file) && out.stderr.contains(&format!("line {line}, column 1: not valid UTF-8")), "{}", out.stderr);
        }
        assert!(!report(dir.path()).exists());
    }
}

#[test]
fn non_ascii_site_ids_labels_and_titles_work_end_to_end() {
    let (dir, toml) = mini();
    for f in ["sites.csv", "seatings.csv", "peg_trials.csv"] {
        let path = dir.path().join("mini").join(f);
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, text.replace(",A1,", ",Ä1,").replace("\nA1,", "\nÄ1,")).unwrap();
    }
    let text = std::fs::read_to_string(&toml).unwrap().replace("\"A1\"", "\"Ä1\"");
    std::fs::write(&toml, text).unwrap();
    edit(&toml, "title = \"Mini fixture experiment\"", "title = \"Étude « mini » 日本語\"");
    edit(&toml, "label = \"Corner 3-point\"", "label = \"Ecke 3-Punkt Ω\"");
    run_ok(dir.path(), &[]);
    let read = |rel: &str| std::fs::read_to_string(report(dir.path()).join(rel)).unwrap();
    let html = read("index.html");
    assert!(html.contains("Étude « mini » 日本語") && html.contains("Ecke 3-Punkt Ω") && html.contains("Ä1"), "text missing from the HTML");
    assert!(read("errors.csv").contains(",Ä1,"));
    let table1: serde_json::Value = serde_json::from_str(&read("tables/table1.json")).unwrap();
    assert!(table1["rows"].as_array().unwrap().iter().any(|r| r["label"] == "Ecke 3-Punkt Ω"));
    let svgs: Vec<String> =
        std::fs::read_dir(report(dir.path()).join("figures")).unwrap().map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap()).collect();
    assert!(svgs.iter().any(|s| s.contains("Ä1")), "no figure names the site Ä1");
}
