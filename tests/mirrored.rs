//! Mirrored site files (SPEC §19): the real crpi-ur5 sites with x and y swapped, or x
//! negated, fit exactly as well as the true ones with the breadboard upside down. `check`,
//! `run` and `export` say so (export refuses without `--accept-flipped`); the true sites
//! do not warn; an inverted robot warns unless `[cell] board_up = "-z"` says it hangs.

mod common;

use std::path::{Path, PathBuf};

use common::{Output, copy_recursive, edit, regpipe};

const EXPERIMENT: &str = "experiments/crpi-ur5.toml";
const VARIANTS: [&str; 7] = ["3pt-p01-p08-p03", "3pt-p01-p05-p02", "5pt-combinatorial", "sa-5pt", "least-squares", "clustering", "ls-residual-field"];
const UPSIDE_DOWN: &str = "the breadboard is fitted upside down";
const MISTAKE: &str = "Likely mistake: two axes of the site file swapped, or one negated";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `<tmp>/experiments/crpi-ur5.toml` (without its sweeps, which judge nothing here) and
/// `<tmp>/raw-data/crpi-ur5/`, as in the repository.
fn layout() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    let text = std::fs::read_to_string(root().join(EXPERIMENT)).unwrap();
    let variants_only = &text[..text.find("[[sweep]]").unwrap()];
    std::fs::write(dir.path().join(EXPERIMENT), variants_only).unwrap();
    copy_recursive(&root().join("raw-data/crpi-ur5"), &dir.path().join("raw-data/crpi-ur5"));
    dir
}

/// Rewrites every data row of `raw-data/crpi-ur5/<file>`: `f` maps the x, y, z cells at
/// columns `first..first + 3`.
fn rewrite(dir: &Path, file: &str, first: usize, f: impl Fn(f64, f64, f64) -> [f64; 3]) {
    let path = dir.join("raw-data/crpi-ur5").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let mut out = vec![lines.next().unwrap().to_string()];
    for line in lines {
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        let v: Vec<f64> = cells[first..first + 3].iter().map(|c| c.parse().unwrap()).collect();
        for (cell, value) in cells[first..first + 3].iter_mut().zip(f(v[0], v[1], v[2])) {
            *cell = value.to_string();
        }
        out.push(cells.join(","));
    }
    std::fs::write(&path, out.join("\n") + "\n").unwrap();
}

fn swap_xy(dir: &Path) {
    rewrite(dir, "sites.csv", 1, |x, y, z| [y, x, z]);
}

fn negate_x(dir: &Path) {
    rewrite(dir, "sites.csv", 1, |x, y, z| [-x, y, z]);
}

/// The readings of a robot hung upside down above the board: R turned by π about its x axis.
fn invert_robot(dir: &Path) {
    rewrite(dir, "seatings.csv", 3, |x, y, z| [x, -y, -z]);
}

fn check(dir: &Path) -> Output {
    let out = regpipe(&["check", EXPERIMENT], dir);
    assert_eq!(out.code, 0, "check: {}", out.stderr);
    assert!(out.stdout.contains("variants (7):"), "{}", out.stdout);
    out
}

fn run(dir: &Path) -> (Output, String) {
    let out = regpipe(&["run", EXPERIMENT], dir);
    assert_eq!(out.code, 0, "run: {}", out.stderr);
    let html = std::fs::read_to_string(dir.join("reports/crpi-ur5/index.html")).unwrap();
    (out, html)
}

fn export(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["export", EXPERIMENT, "--variant", "least-squares", "--format", "urscript"];
    args.extend_from_slice(extra);
    regpipe(&args, dir)
}

fn warnings(stderr: &str) -> Vec<&str> {
    stderr.lines().filter(|l| l.contains(UPSIDE_DOWN)).collect()
}

/// Every command warns, naming every variant and the likely mistake.
fn assert_warns_everywhere(dir: &Path, mistake: &str) {
    let checked = check(dir);
    let lines = warnings(&checked.stderr);
    assert_eq!(lines.len(), 1, "one warning line for all variants: {}", checked.stderr);
    assert!(lines[0].starts_with("warning: in the least-squares fit of each variant's training seatings, the breadboard"), "{}", lines[0]);
    for v in VARIANTS {
        assert!(lines[0].contains(&format!("`{v}`")), "check names {v}: {}", lines[0]);
    }
    assert!(lines[0].contains(mistake), "{}", lines[0]);
    assert!(lines[0].contains("N's z axis points against the stated up, +z of the robot base (dot product -1.000)"), "{}", lines[0]);

    let (ran, html) = run(dir);
    let lines = warnings(&ran.stderr);
    assert_eq!(lines.len(), 1, "{}", ran.stderr);
    assert!(lines[0].starts_with("warning: the breadboard is fitted upside down in variants `3pt-p01-p08-p03`, "), "{}", lines[0]);
    assert!(lines[0].contains(mistake), "{}", lines[0]);
    assert!(lines[0].ends_with("See the box at the top of reports/crpi-ur5/index.html."), "{}", lines[0]);
    // The box comes first in the page, before the title.
    let body = &html[html.find("<body>").unwrap()..];
    assert!(body.starts_with("<body>\n<aside id=\"flipped\" role=\"alert\""), "{}", &body[..200.min(body.len())]);
    let aside = &body[..body.find("</aside>").unwrap()];
    for v in VARIANTS {
        assert!(aside.contains(&format!("<code>{v}</code>")), "the box names {v}");
    }
    assert!(aside.contains("Likely mistake: two axes of the site file swapped, or one negated"), "{aside}");
    assert!(aside.contains("--accept-flipped"));

    let refused = export(dir, &[]);
    assert_eq!(refused.code, 2, "export of a flipped variant: {}", refused.stderr);
    assert!(refused.stdout.is_empty(), "{}", refused.stdout);
    let message = refused.stderr.trim();
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(message.starts_with("error: not exported: the breadboard is fitted upside down in variant `least-squares`: "), "{message}");
    assert!(message.contains(mistake), "{message}");
    assert!(message.ends_with("To export variant `least-squares` anyway, pass --accept-flipped."), "{message}");

    let accepted = export(dir, &["--accept-flipped"]);
    assert_eq!(accepted.code, 0, "{}", accepted.stderr);
    assert!(accepted.stdout.contains("board_in_base = p["), "{}", accepted.stdout);
    let lines = warnings(&accepted.stderr);
    assert_eq!(lines.len(), 1, "{}", accepted.stderr);
    assert!(lines[0].starts_with("warning: exported with --accept-flipped although the breadboard is fitted upside down in variant `least-squares`"));
}

fn assert_silent_everywhere(dir: &Path) {
    let checked = check(dir);
    assert!(warnings(&checked.stderr).is_empty(), "{}", checked.stderr);
    let (ran, html) = run(dir);
    assert!(warnings(&ran.stderr).is_empty(), "{}", ran.stderr);
    assert!(!html.contains("id=\"flipped\""));
    let exported = export(dir, &[]);
    assert_eq!(exported.code, 0, "{}", exported.stderr);
    assert!(warnings(&exported.stderr).is_empty(), "{}", exported.stderr);
}

#[test]
fn the_true_sites_do_not_warn() {
    let dir = layout();
    assert_silent_everywhere(dir.path());
}

#[test]
fn swapped_x_and_y_fit_as_well_and_warn_on_check_run_and_export() {
    let truth = layout();
    let (_, _) = run(truth.path());
    let dir = layout();
    swap_xy(dir.path());
    assert_warns_everywhere(dir.path(), MISTAKE);
    // Why nothing else notices: the errors are the true sites' (to rounding).
    let means = |d: &Path| -> Vec<f64> {
        let table: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("reports/crpi-ur5/tables/table2.json")).unwrap()).unwrap();
        table["rows"].as_array().unwrap().iter().map(|r| r["mean_mm"].as_f64().unwrap()).collect()
    };
    let (mirrored, true_sites) = (means(dir.path()), means(truth.path()));
    assert_eq!(mirrored.len(), VARIANTS.len());
    for (a, b) in mirrored.iter().zip(&true_sites) {
        assert!((a - b).abs() < 1e-9, "{a} against {b}");
    }
}

#[test]
fn a_negated_x_axis_warns_on_check_run_and_export() {
    let dir = layout();
    negate_x(dir.path());
    assert_warns_everywhere(dir.path(), MISTAKE);
}

#[test]
fn an_inverted_robot_warns_unless_board_up_says_it_hangs() {
    let dir = layout();
    invert_robot(dir.path());
    // No orientation is logged to tell a mirrored file from a hung robot: both are named.
    assert_warns_everywhere(dir.path(), "`[cell] board_up = \"-z\"` missing from the experiment file");
    let experiment = dir.path().join(EXPERIMENT);
    edit(&experiment, "[registration]", "[cell]\nboard_up = \"-z\"\n\n[registration]");
    assert_silent_everywhere(dir.path());
    // The upright robot stated as hung is flagged in turn.
    let upright = layout();
    edit(&upright.path().join(EXPERIMENT), "[registration]", "[cell]\nboard_up = \"-z\"\n\n[registration]");
    let checked = check(upright.path());
    let lines = warnings(&checked.stderr);
    assert_eq!(lines.len(), 1, "{}", checked.stderr);
    assert!(lines[0].contains("against the stated up, -z of the robot base"), "{}", lines[0]);
    assert!(lines[0].contains("stated for a robot that is not mounted upside down"), "{}", lines[0]);
}
