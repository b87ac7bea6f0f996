//! `regpipe check`: a valid experiment is accepted; every kind of bad input ends with exit
//! code 2 and one message naming the file, the line, the field and what was expected.

mod common;

use common::{edit, mini, regpipe};

/// Runs `check` on the mini experiment after `setup` edits its copy; expects exit 2 and a
/// one-line message containing every string of `expected`.
fn rejects(setup: impl FnOnce(&std::path::Path), expected: &[&str]) {
    let (dir, _) = mini();
    setup(dir.path());
    common::refused(&regpipe(&["check", "mini.toml"], dir.path()), expected);
}

fn toml(d: &std::path::Path) -> std::path::PathBuf {
    d.join("mini.toml")
}
fn data(d: &std::path::Path, f: &str) -> std::path::PathBuf {
    d.join("mini").join(f)
}

#[test]
fn accepts_the_mini_experiment() {
    let (dir, _) = mini();
    let out = regpipe(&["check", "mini.toml"], dir.path());
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("experiment mini"));
    assert!(out.stdout.contains("8 sites, 31 seatings, 96 peg trials"));
    assert!(
        out.stdout
            .contains("sa-corner   annealing (base corner-3pt, 2000 iterations, cost over the base's training sites); sites A1,A3,C1 (9 training seatings)")
    );
    assert!(out.stdout.contains("scored seatings: 16"));
}

#[test]
fn accepts_the_real_crpi_ur5_experiment() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = regpipe(&["check", "experiments/crpi-ur5.toml"], root);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("10 sites, 100 seatings, no peg trials"), "{}", out.stdout);
    assert!(out.stdout.contains("evaluation: phase verification, reps 2,3,4,5,6,7,8,9,10 (90 seatings)"));
}

#[test]
fn missing_experiment_file() {
    rejects(|d| std::fs::remove_file(toml(d)).unwrap(), &["mini.toml", "not found"]);
}

#[test]
fn malformed_toml() {
    rejects(|d| edit(&toml(d), "seed = 7", "seed = = 7"), &["mini.toml", "line 5", "column"]);
}

#[test]
fn unknown_key() {
    rejects(|d| edit(&toml(d), "seed = 7", "seed = 7\ncolour = \"red\""), &["mini.toml", "line 6", "colour"]);
}

#[test]
fn missing_dataset_folder() {
    rejects(|d| edit(&toml(d), "dataset = \"mini\"", "dataset = \"nowhere\""), &["mini.toml", "line 4", "experiment.dataset", "nowhere", "not found"]);
}

#[test]
fn missing_dataset_file() {
    rejects(|d| std::fs::remove_file(data(d, "sites.csv")).unwrap(), &["sites.csv", "not found"]);
}

#[test]
fn missing_column() {
    rejects(|d| edit(&data(d, "seatings.csv"), "phase,site,rep,x_mm", "phase,site,rep,xx_mm"), &["seatings.csv", "line 1", "x_mm"]);
}

#[test]
fn number_that_does_not_parse() {
    rejects(|d| edit(&data(d, "sites.csv"), "A2,150,0,0", "A2,15o,0,0"), &["sites.csv", "line 3", "x_mm", "finite number", "15o"]);
}

#[test]
fn nan_is_refused() {
    rejects(|d| edit(&data(d, "sites.csv"), "A2,150,0,0", "A2,NaN,0,0"), &["sites.csv", "line 3", "x_mm", "finite number"]);
}

#[test]
fn inf_is_refused() {
    rejects(|d| edit(&data(d, "sites.csv"), "A2,150,0,0", "A2,150,inf,0"), &["sites.csv", "line 3", "y_mm", "finite number"]);
}

#[test]
fn empty_site_id() {
    rejects(|d| edit(&data(d, "sites.csv"), "A2,150,0,0", ",150,0,0"), &["sites.csv", "line 3", "site", "non-empty id"]);
}

#[test]
fn duplicate_site() {
    rejects(|d| edit(&data(d, "sites.csv"), "A2,150,0,0", "A1,150,0,0"), &["sites.csv", "line 3", "duplicate site A1", "line 2"]);
}

#[test]
fn duplicate_seating_key() {
    rejects(
        |d| edit(&data(d, "seatings.csv"), "registration,A1,2,", "registration,A1,1,"),
        &["seatings.csv", "line 3", "duplicate seating", "(registration, A1, 1)"],
    );
}

#[test]
fn duplicate_trial_key() {
    rejects(|d| edit(&data(d, "peg_trials.csv"), "corner-3pt,A1,0,2,", "corner-3pt,A1,0,1,"), &["peg_trials.csv", "line 3", "duplicate trial"]);
}

#[test]
fn rep_not_a_positive_integer() {
    rejects(|d| edit(&data(d, "seatings.csv"), "registration,A1,2,", "registration,A1,0,"), &["seatings.csv", "line 3", "rep", "positive integer"]);
    rejects(|d| edit(&data(d, "seatings.csv"), "registration,A1,2,", "registration,A1,1.5,"), &["seatings.csv", "line 3", "rep", "positive integer"]);
}

#[test]
fn success_not_boolean() {
    rejects(
        |d| edit(&data(d, "peg_trials.csv"), "corner-3pt,A1,0,1,", "corner-3pt,A1,0,1,2#"),
        &["peg_trials.csv", "line 2", "success", "0, 1, true or false"],
    );
}

#[test]
fn variant_names_unknown_site() {
    rejects(
        |d| edit(&toml(d), "sites = [\"A1\", \"A3\", \"C1\"]", "sites = [\"A1\", \"A3\", \"Z9\"]"),
        &["mini.toml", "line 17", "sites", "unknown site `Z9`"],
    );
}

#[test]
fn variant_site_without_registration_seating() {
    rejects(
        |d| edit(&toml(d), "sites = [\"A1\", \"A3\", \"C1\"]", "sites = [\"A1\", \"A3\", \"B1\"]"),
        &["mini.toml", "line 17", "sites", "site `B1` has no seating with phase `registration`"],
    );
}

#[test]
fn unknown_method() {
    rejects(|d| edit(&toml(d), "method = \"three-point\"", "method = \"four-point\""), &["mini.toml", "line 16", "method", "unknown method `four-point`"]);
}

#[test]
fn annealing_without_base() {
    rejects(|d| edit(&toml(d), "base = \"corner-3pt\"\n", ""), &["mini.toml", "sa-corner", "base", "needs `base"]);
}

#[test]
fn annealing_with_unknown_base() {
    rejects(|d| edit(&toml(d), "base = \"corner-3pt\"", "base = \"nothing\""), &["mini.toml", "line 29", "base", "unknown variant `nothing`"]);
}

#[test]
fn annealing_base_cycle() {
    rejects(
        |d| {
            edit(&toml(d), "base = \"corner-3pt\"", "base = \"sa-twice\"");
            let t = std::fs::read_to_string(toml(d)).unwrap();
            let t = t.replacen("[statistics]", "[[variant]]\nid = \"sa-twice\"\nmethod = \"annealing\"\nbase = \"sa-corner\"\n\n[statistics]", 1);
            std::fs::write(toml(d), t.replace("\"ls\"]", "\"ls\", \"sa-twice\"]")).unwrap();
        },
        &["mini.toml", "base", "cycle", "sa-corner -> sa-twice -> sa-corner"],
    );
}

#[test]
fn clusters_zero_or_too_many() {
    rejects(
        |d| edit(&toml(d), "clusters = 2", "clusters = 0"),
        &["mini.toml", "line 36", "clusters", "between 1 and the number of training sites (4), found 0"],
    );
    rejects(|d| edit(&toml(d), "clusters = 2", "clusters = 5"), &["mini.toml", "line 36", "clusters", "found 5"]);
}

#[test]
fn unknown_variant_in_peg_trials() {
    rejects(|d| edit(&data(d, "peg_trials.csv"), "corner-3pt,A1,0,1,", "corner-4pt,A1,0,1,"), &["peg_trials.csv", "line 2", "variant", "corner-4pt"]);
}

#[test]
fn the_smallest_difference_that_matters_must_be_positive() {
    for bad in ["0.0", "-0.05", "nan"] {
        rejects(|d| edit(&toml(d), "[statistics]", &format!("[statistics]\nmin_effect_mm = {bad}")), &["mini.toml", "statistics.min_effect_mm", "positive"]);
    }
}

#[test]
fn table2_order_must_name_each_variant_once() {
    rejects(|d| edit(&toml(d), "\"clusters\", \"all-5pt\"", "\"clusters\", \"clusters\""), &["mini.toml", "table2_order", "listed twice"]);
    rejects(|d| edit(&toml(d), ", \"ls\"]", "]"), &["mini.toml", "table2_order", "`ls` is missing"]);
}

#[test]
fn three_point_needs_three_sites() {
    rejects(|d| edit(&toml(d), "sites = [\"A1\", \"A3\", \"C1\"]", "sites = [\"A1\", \"A3\"]"), &["mini.toml", "line 17", "exactly 3 sites, found 2"]);
}

#[test]
fn board_up_is_plus_or_minus_z() {
    rejects(
        |d| edit(&toml(d), "[validation]", "[cell]\nboard_up = \"down\"\n\n[validation]"),
        &["mini.toml", "line ", "cell.board_up", "\"+z\"", "\"-z\"", "found \"down\""],
    );
    rejects(
        |d| edit(&toml(d), "[validation]", "[cell]\nboard_up = 1\n\n[validation]"),
        &["mini.toml", "line ", "cell.board_up", "\"-z\"", "found integer value"],
    );
    let (dir, _) = mini();
    edit(&toml(dir.path()), "[validation]", "[cell]\nboard_up = \"+z\"\n\n[validation]");
    let out = regpipe(&["check", "mini.toml"], dir.path());
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(!out.stderr.contains("upside down"), "{}", out.stderr);
}

#[test]
fn a_misspelt_name_suggests_the_nearest_valid_one() {
    rejects(|d| edit(&toml(d), "method = \"three-point\"", "method = \"three-piont\""), &["mini.toml", "line 16", "did you mean `three-point`?"]);
    rejects(|d| edit(&toml(d), "seed = 7", "sede = 7"), &["mini.toml", "line 5", "unknown field `sede`", "did you mean `seed`?"]);
    rejects(
        |d| edit(&toml(d), "sites = [\"A1\", \"A3\", \"C1\"]", "sites = [\"A1\", \"A3\", \"C01\"]"),
        &["mini.toml", "line 17", "unknown site `C01`", "did you mean `C1`?"],
    );
    rejects(|d| edit(&toml(d), "base = \"corner-3pt\"", "base = \"corner-3p\""), &["mini.toml", "line 29", "did you mean `corner-3pt`?"]);
}

#[test]
fn annealing_cost_over_every_training_site_is_shown_in_the_plan() {
    let (dir, _) = mini();
    edit(&toml(dir.path()), "iterations = 2000", "iterations = 2000\ncost_sites = \"training\"");
    let out = regpipe(&["check", "mini.toml"], dir.path());
    assert_eq!(out.code, 0, "{}", out.stderr);
    // The base's sites first, then the other training sites in site-file order.
    assert!(
        out.stdout
            .contains("sa-corner   annealing (base corner-3pt, 2000 iterations, cost over every training site); sites A1,A3,C1,B2,C3 (15 training seatings)"),
        "{}",
        out.stdout
    );
}

#[test]
fn annealing_cost_sites_name_unknown_ids_and_empty_lists() {
    rejects(
        |d| edit(&toml(d), "iterations = 2000", "iterations = 2000\ncost_sites = [\"A1\", \"Z9\"]"),
        &["mini.toml", "line 31", "`cost_sites` of variant `sa-corner`", "unknown site `Z9`"],
    );
    rejects(|d| edit(&toml(d), "iterations = 2000", "iterations = 2000\ncost_sites = []"), &["mini.toml", "line 31", "cost_sites", "an empty list"]);
    rejects(
        |d| edit(&toml(d), "iterations = 2000", "iterations = 2000\ncost_sites = \"all\""),
        &["mini.toml", "line 31", "cost_sites", "`all`: expected \"base\", \"training\" or a list of site ids"],
    );
    rejects(|d| edit(&toml(d), "iterations = 2000", "iterations = 2000\ncost_sites = [\"A2\"]"), &["mini.toml", "cost_sites", "site `A2` has no seating"]);
    rejects(
        |d| edit(&toml(d), "iterations = 2000", "iterations = 2000\ncost_sites = 3"),
        &["mini.toml", "cost_sites", "expected \"base\", \"training\" or a list of site ids, found a integer"],
    );
    rejects(
        |d| edit(&toml(d), "clusters = 2", "clusters = 2\ncost_sites = \"training\""),
        &["mini.toml", "`cost_sites` of variant `clusters`", "applies only to method annealing"],
    );
    rejects(
        |d| std::fs::write(toml(d), std::fs::read_to_string(toml(d)).unwrap() + "\n[annealing]\ncost_sites = [\"Q1\"]\n").unwrap(),
        &["mini.toml", "cost_sites", "unknown site `Q1`"],
    );
}
