//! `regpipe init`: an experiment drafted from each committed dataset passes `check`, runs,
//! and keeps its comments; ambiguous phases are asked for; an existing file is kept unless
//! `--force`. `regpipe completions`: scripts the shells accept, naming the subcommands.

mod common;

use std::path::{Path, PathBuf};

use common::{Output, copy_recursive, refused, regpipe};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn ok(out: &Output, what: &str) {
    assert_eq!(out.code, 0, "{what}: stdout: {}\nstderr: {}", out.stdout, out.stderr);
}

/// `init` on `dataset` (relative to the repository) with `extra` flags, in a fresh folder
/// `<tmp>/work`: the file written, `check` and `run --out` on it must succeed.
fn init_check_run(dataset: &str, extra: &[&str]) -> (tempfile::TempDir, PathBuf, String) {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let dataset = root().join(dataset);
    let mut args = vec!["init", dataset.to_str().unwrap()];
    args.extend_from_slice(extra);
    let init = regpipe(&args, &work);
    ok(&init, "init");
    let id = dataset.file_name().unwrap().to_str().unwrap();
    let file = work.join("experiments").join(format!("{id}.toml"));
    assert_eq!(init.stdout.lines().last().unwrap(), format!("next: regpipe run experiments/{id}.toml"), "{}", init.stdout);
    assert!(init.stdout.starts_with(&format!("wrote experiments/{id}.toml (")), "{}", init.stdout);
    let text = std::fs::read_to_string(&file).unwrap();
    // The dataset is named relative to the file's folder.
    let expected_ref = common_relative(&file.parent().unwrap().canonicalize().unwrap(), &dataset.canonicalize().unwrap());
    assert!(text.contains(&format!("dataset = \"{expected_ref}\"")), "{expected_ref}:\n{text}");
    let check = regpipe(&["check", &format!("experiments/{id}.toml")], &work);
    ok(&check, "check");
    assert!(check.stdout.contains(&format!("experiment {id} ")), "{}", check.stdout);
    let report = tmp.path().join("report");
    let run = regpipe(&["--quiet", "run", &format!("experiments/{id}.toml"), "--out", report.to_str().unwrap()], &work);
    ok(&run, "run");
    assert!(report.join("index.html").is_file() && report.join("tables/table2.json").is_file());
    (tmp, file, text)
}

/// `../` for each folder of `from` below the common prefix, then the rest of `to`.
fn common_relative(from: &Path, to: &Path) -> String {
    let (f, t): (Vec<_>, Vec<_>) = (from.components().collect(), to.components().collect());
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".into(); f.len() - common];
    parts.extend(t[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    parts.join("/")
}

fn variant_ids(text: &str) -> Vec<String> {
    let file: toml::Table = toml::from_str(text).unwrap();
    file["variant"].as_array().unwrap().iter().map(|v| v["id"].as_str().unwrap().to_string()).collect()
}

fn sites_of(text: &str, id: &str) -> Vec<String> {
    let file: toml::Table = toml::from_str(text).unwrap();
    let variant = file["variant"].as_array().unwrap().iter().find(|v| v["id"].as_str() == Some(id)).unwrap();
    variant["sites"].as_array().unwrap().iter().map(|s| s.as_str().unwrap().to_string()).collect()
}

/// The comments' words as one paragraph, whatever their line breaks.
fn prose(text: &str) -> String {
    text.lines().filter_map(|l| l.strip_prefix("# ")).collect::<Vec<_>>().join(" ")
}

fn has_line(text: &str, line: &str) {
    assert!(text.lines().any(|l| l == line), "no line {line:?} in:\n{text}");
}

#[test]
fn tase2018_drafts_phases_from_their_names_and_the_paper_five_point_sites() {
    let (_tmp, _, text) = init_check_run("raw-data/tase2018", &[]);
    // 7 registration sites: a triangle, five spread sites, least squares; no field.
    assert_eq!(variant_ids(&text), ["three-point", "combinatorial-5pt", "sa-combinatorial-5pt", "least-squares"]);
    // S02, S13, S16 spread 410.2 mm across; the widest angle (69.1°) is at S02, and S16
    // (725.0 mm) is farther from it than S13 (581.5 mm).
    assert_eq!(sites_of(&text, "three-point"), ["S02", "S16", "S13"]);
    assert!(prose(&text).contains("the smaller singular value of its centred corners is 410.2 mm"), "{text}");
    // Farthest-point sampling gives the paper's Large 5-point sites.
    assert_eq!(sites_of(&text, "combinatorial-5pt"), ["S01", "S16", "S04", "S13", "S10"]);
    assert_eq!(sites_of(&text, "least-squares"), ["S01", "S02", "S04", "S05", "S10", "S13", "S16"]);
    has_line(&text, "phase = \"registration\"");
    has_line(&text, "phase = \"verification\"");
    has_line(&text, "sizes = [3, 7]");
    // The comments are kept: the file is written as text, not serialized.
    for line in ["[cell]", "# board_up = \"-z\"", "[report]", "# formats = [\"html\", \"pdf\"]", "# [validation]"] {
        has_line(&text, line);
    }
    assert!(prose(&text).contains("Chosen from the phase names: `registration` trains, `verification` is scored."), "{text}");
    assert!(prose(&text).contains("No residual-field variant: there are 7 training sites"), "{text}");
    assert!(!text.lines().any(|l| l.starts_with("published")), "{text}");
}

#[test]
fn crpi_ur5_one_phase_is_asked_for_then_splits_its_reps() {
    let tmp = tempfile::tempdir().unwrap();
    let dataset = root().join("raw-data/crpi-ur5");
    let asked = regpipe(&["init", dataset.to_str().unwrap()], tmp.path());
    refused(&asked, &["seatings.csv", "one phase, `verification` (100 seatings)", "--train-phase", "--eval-phase"]);
    assert!(!tmp.path().join("experiments").exists(), "a refused init created its folder");

    let (_tmp, _, text) = init_check_run("raw-data/crpi-ur5", &["--train-phase", "verification"]);
    // Rep 1 trains, reps 2-10 are scored, as experiments/crpi-ur5.toml does.
    has_line(&text, "reps = [1]");
    has_line(&text, "reps = [2, 3, 4, 5, 6, 7, 8, 9, 10]");
    assert_eq!(variant_ids(&text), ["three-point", "combinatorial-5pt", "sa-combinatorial-5pt", "least-squares", "ls-residual-field"]);
    // P01, P03, P09 and its mirror image P02, P08, P10 tie: the first in site order.
    assert_eq!(sites_of(&text, "three-point"), ["P09", "P03", "P01"]);
    assert_eq!(sites_of(&text, "combinatorial-5pt"), ["P03", "P04", "P09", "P01", "P10"]);
    // Every scored site trains: the largest subset leaves one out.
    has_line(&text, "sizes = [3, 9]");
    has_line(&text, "base = \"least-squares\"");
    assert!(prose(&text).contains("One phase, `verification`, trains and is scored"), "{text}");
}

/// A copy of tase2018's seatings and sites with its phases renamed `morning` / `evening`.
fn renamed_phases(dir: &Path) -> PathBuf {
    let data = dir.join("cell 2");
    std::fs::create_dir(&data).unwrap();
    for name in ["sites.csv", "dataset.toml"] {
        copy_recursive(&root().join("raw-data/tase2018").join(name), &data.join(name));
    }
    let seatings = std::fs::read_to_string(root().join("raw-data/tase2018/seatings.csv")).unwrap();
    std::fs::write(data.join("seatings.csv"), seatings.replace("registration,", "morning,").replace("verification,", "evening,")).unwrap();
    data
}

#[test]
fn ambiguous_phases_are_asked_for_then_the_flags_decide() {
    let tmp = tempfile::tempdir().unwrap();
    let data = renamed_phases(tmp.path());
    let asked = regpipe(&["init", "cell 2"], tmp.path());
    refused(
        &asked,
        &["cell 2/seatings.csv", "cannot tell which phase trains", "`morning` (35 seatings), `evening` (80 seatings)", "--train-phase", "--eval-phase"],
    );
    let unknown = regpipe(&["init", "cell 2", "--train-phase", "noon"], tmp.path());
    refused(&unknown, &["--train-phase `noon`", "phases there: `morning`, `evening`"]);

    let init = regpipe(&["init", "cell 2", "--train-phase", "morning", "--eval-phase", "evening"], tmp.path());
    ok(&init, "init with flags");
    // The folder name made an id; the file name follows it.
    let file = tmp.path().join("experiments/cell-2.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    has_line(&text, "id = \"cell-2\"");
    has_line(&text, "dataset = \"../cell 2\"");
    has_line(&text, "phase = \"morning\"");
    assert!(prose(&text).contains("Named with --train-phase / --eval-phase: `morning` trains, `evening` is scored."), "{text}");
    assert!(init.stdout.contains("next: regpipe run experiments/cell-2.toml"), "{}", init.stdout);
    ok(&regpipe(&["check", "experiments/cell-2.toml"], tmp.path()), "check");
    assert!(data.is_dir());
}

#[test]
fn an_existing_file_is_kept_unless_forced() {
    let tmp = tempfile::tempdir().unwrap();
    let dataset = root().join("raw-data/tase2018");
    let out = tmp.path().join("mine.toml");
    std::fs::write(&out, "# my own experiment\n").unwrap();
    let args = ["init", dataset.to_str().unwrap(), "--out", "mine.toml", "--id", "bench-2"];
    let kept = regpipe(&args, tmp.path());
    refused(&kept, &["mine.toml: already exists", "--force"]);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "# my own experiment\n");

    let mut forced_args = args.to_vec();
    forced_args.push("--force");
    let forced = regpipe(&forced_args, tmp.path());
    ok(&forced, "init --force");
    assert_eq!(forced.stdout.lines().last().unwrap(), "next: regpipe run mine.toml");
    let text = std::fs::read_to_string(&out).unwrap();
    has_line(&text, "id = \"bench-2\"");
    has_line(&text, &format!("dataset = \"{}\"", common_relative(&tmp.path().canonicalize().unwrap(), &dataset.canonicalize().unwrap())));
    // The same inputs write the same bytes, and no temporary file is left behind.
    ok(&regpipe(&forced_args, tmp.path()), "init --force again");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    let names: Vec<String> = std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["mine.toml"]);

    let bad_id = regpipe(&["init", dataset.to_str().unwrap(), "--id", "../up", "--out", "other.toml"], tmp.path());
    refused(&bad_id, &["--id `../up`", "expected a non-empty folder name"]);
    let folder = regpipe(&["init", dataset.to_str().unwrap(), "--out", "."], tmp.path());
    refused(&folder, &[".: is a folder"]);
    let missing = regpipe(&["init", "nowhere"], tmp.path());
    refused(&missing, &["nowhere: dataset folder not found"]);
}

fn installed(shell: &str) -> bool {
    std::process::Command::new(shell).arg("-c").arg("true").output().is_ok_and(|o| o.status.success())
}

/// `shell -n` (parse only) on `script`.
fn parses(shell: &str, script: &str) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("regpipe.completion");
    std::fs::write(&file, script).unwrap();
    let out = std::process::Command::new(shell).arg("-n").arg(&file).output().unwrap();
    assert!(out.status.success(), "{shell} -n: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn completion_scripts_parse_and_name_the_subcommands() {
    let subcommands = ["run", "check", "dag", "export", "ensemble", "diff", "verify", "simulate", "init", "completions"];
    for shell in ["bash", "zsh", "fish"] {
        let out = regpipe(&["completions", shell], root());
        ok(&out, shell);
        assert!(!out.stdout.is_empty());
        for sub in subcommands {
            assert!(out.stdout.contains(sub), "{shell} script lacks {sub}");
        }
        assert!(out.stdout.contains("train-phase"), "{shell} script lacks init's flags");
        if shell == "bash" {
            assert!(installed("bash"), "bash is needed to check the bash script");
        }
        if installed(shell) {
            parses(shell, &out.stdout);
        }
    }
    let unknown = regpipe(&["completions", "tcsh"], root());
    assert_eq!(unknown.code, 2, "{}", unknown.stderr);
    assert!(unknown.stderr.contains("tcsh"), "{}", unknown.stderr);
}
