//! Several robots through one plate (SPEC §24): NIST's three real arms
//! (`raw-data/crpi-register`), their links, `export --link`, and the bad inputs a
//! multi-robot experiment can hold.

mod common;

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn links(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("tables/links.json")).unwrap()).unwrap()
}

fn link<'a>(table: &'a serde_json::Value, id: &str) -> &'a serde_json::Value {
    table["links"].as_array().unwrap().iter().find(|l| l["id"] == id).unwrap()
}

#[test]
fn crpi_register_report_is_what_run_produces() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("crpi-register");
    let run = common::regpipe(&["--quiet", "run", "experiments/crpi-register.toml", "--force", "--out", dir.to_str().unwrap()], root());
    assert_eq!(run.code, 0, "{}", run.stderr);
    common::assert_same_tree(&root().join("reports/crpi-register"), &dir);

    let table = links(&dir);
    // Both IRB 14000 arms report in one base frame: their link is the identity up to the
    // chain's errors (a few tenths of a degree and about a millimetre here).
    let arms = link(&table, "abb-left-to-right");
    assert!(arms["angle_from_identity_rad"].as_f64().unwrap() < 0.02, "{arms}");
    let t: Vec<f64> = arms["xyz_mm"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(t.iter().map(|v| v * v).sum::<f64>().sqrt() < 5.0, "{t:?}");
    assert!(arms["both_flipped"].as_bool().unwrap(), "every fit to the mirrored world points is flipped; the link is proper");
    // The UR5 to the left arm: five world points, each left out in turn.
    let ur5 = link(&table, "ur5-to-abb-left");
    assert_eq!(ur5["common_sites"].as_array().unwrap().len(), 5);
    assert_eq!(ur5["loso"]["sites"], 5);
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(page.contains("What to use, robot to robot") && page.contains("id=\"robot-to-robot\""));
}

/// A copy of the crpi-register experiment and dataset in a temporary folder.
fn register_copy() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    common::copy_recursive(&root().join("raw-data/crpi-register"), &dir.path().join("crpi-register"));
    let toml = dir.path().join("register.toml");
    let text = std::fs::read_to_string(root().join("experiments/crpi-register.toml")).unwrap();
    std::fs::write(&toml, text.replace("dataset = \"../raw-data/crpi-register\"", "dataset = \"crpi-register\"")).unwrap();
    (dir, toml)
}

fn line_of(file: &Path, needle: &str) -> usize {
    std::fs::read_to_string(file).unwrap().lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn a_link_between_variants_of_one_robot_is_refused() {
    let (dir, toml) = register_copy();
    common::edit(&toml, "from = \"ur5-3pt\"\nto = \"abb-left-ls\"", "from = \"ur5-3pt\"\nto = \"ur5-ls\"");
    let line = line_of(&toml, "to = \"ur5-ls\"");
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    common::refused(&out, &[&format!("register.toml: line {line}"), "`to` of link `ur5-3pt-to-abb-left`", "both robot `ur5`'s"]);
}

#[test]
fn a_variant_without_its_robot_is_refused_in_a_multi_robot_dataset() {
    let (dir, toml) = register_copy();
    common::edit(&toml, "robot = \"ur5\"\nmethod = \"three-point\"", "method = \"three-point\"");
    let line = line_of(&toml, "id = \"ur5-3pt\"");
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    common::refused(&out, &[&format!("register.toml: line {line}"), "`robot` of variant `ur5-3pt`", "ur5, abb_left, abb_right"]);
}

#[test]
fn a_direct_link_over_fewer_than_three_common_sites_is_refused() {
    let (dir, toml) = register_copy();
    common::edit(&toml, "sites = [\"W1\", \"W2\", \"W3\"]", "sites = [\"W1\", \"W4\", \"W5\"]");
    common::edit(
        &toml,
        "from = \"ur5-3pt\"\nto = \"abb-left-ls\"\nmethod = \"through-board\"",
        "from = \"ur5-3pt\"\nto = \"abb-left-ls\"\nmethod = \"direct\"",
    );
    std::fs::write(
        &toml,
        std::fs::read_to_string(&toml).unwrap().replace(
            "sites = [\"W1\", \"W2\", \"W3\", \"W4\", \"W5\"]\n\n[[variant]]\nid = \"abb-right-ls\"",
            "sites = [\"W1\", \"W2\", \"W3\"]\n\n[[variant]]\nid = \"abb-right-ls\"",
        ),
    )
    .unwrap();
    let line = line_of(&toml, "from = \"ur5-3pt\"") + 2;
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    common::refused(&out, &[&format!("register.toml: line {line}"), "`method` of link `ur5-3pt-to-abb-left`", "share 1 (W1), expected at least 3"]);
}

#[test]
fn an_unknown_robot_is_refused_naming_the_known_ones() {
    let (dir, toml) = register_copy();
    common::edit(&toml, "robot = \"abb_left\"", "robot = \"abb_lft\"");
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    common::refused(&out, &["`robot` of variant `abb-left-ls`", "unknown robot `abb_lft`", "did you mean `abb_left`"]);
}

#[test]
fn a_link_exports_as_json_ros_and_urscript() {
    let (dir, _) = register_copy();
    let json = common::regpipe(&["--quiet", "export", "register.toml", "--link", "ur5-to-abb-left"], dir.path());
    assert_eq!(json.code, 0, "{}", json.stderr);
    let exported: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
    assert_eq!((exported["from_frame"].as_str(), exported["to_frame"].as_str()), (Some("ur5_base"), Some("abb_left_base")));
    assert!(json.stderr.contains("both registrations are upside down"), "{}", json.stderr);
    let ros =
        common::regpipe(&["--quiet", "export", "register.toml", "--link", "ur5-to-abb-left", "--format", "ros", "--frames", "ur5_link0,yumi_base"], dir.path());
    assert!(ros.stdout.contains("--frame-id yumi_base --child-frame-id ur5_link0"), "{}", ros.stdout);
    let ur = common::regpipe(&["--quiet", "export", "register.toml", "--link", "ur5-to-abb-left", "--format", "urscript"], dir.path());
    assert!(ur.stdout.lines().any(|l| l.starts_with("from_in_to = p[")), "{}", ur.stdout);
    let unknown = common::regpipe(&["export", "register.toml", "--link", "nope"], dir.path());
    assert_eq!(unknown.code, 2, "{}", unknown.stderr);
}

#[test]
fn two_arm_report_and_dataset_are_what_simulate_and_run_produce() {
    let out = tempfile::tempdir().unwrap();
    let data = out.path().join("two-arm-data");
    let simulate = common::regpipe(&["simulate", "experiments/two-arm-testbed.toml", "--out", data.to_str().unwrap()], root());
    assert_eq!(simulate.code, 0, "{}", simulate.stderr);
    for name in ["sites.csv", "seatings.csv"] {
        assert_eq!(std::fs::read(data.join(name)).unwrap(), std::fs::read(root().join("raw-data/two-arm").join(name)).unwrap(), "{name}");
    }
    let seatings = std::fs::read_to_string(data.join("seatings.csv")).unwrap();
    assert!(seatings.starts_with("robot,phase,site,rep,"));
    assert_eq!(seatings.lines().filter(|l| l.starts_with("left,")).count(), 115);
    assert_eq!(seatings.lines().filter(|l| l.starts_with("right,")).count(), 115);

    let dir = out.path().join("two-arm");
    let run = common::regpipe(&["--quiet", "run", "experiments/two-arm.toml", "--force", "--out", dir.to_str().unwrap()], root());
    assert_eq!(run.code, 0, "{}", run.stderr);
    common::assert_same_tree(&root().join("reports/two-arm"), &dir);
}

/// The true transform from the left arm's base frame to the right arm's, and the sites
/// in the left arm's true base frame.
fn two_arm_truth() -> (nalgebra::Isometry3<f64>, Vec<nalgebra::Point3<f64>>) {
    use regpipe::simulate::arm::base_pose;
    let testbed = regpipe::simulate::Testbed::load(&root().join("experiments/two-arm-testbed.toml")).unwrap();
    let (left, right) = (base_pose(&testbed.robots[0].base), base_pose(&testbed.robots[1].base));
    let sites = testbed.sites.iter().map(|s| left.inverse() * nalgebra::Point3::from(s.position)).collect();
    (right.inverse() * left, sites)
}

/// The mean distance between where `h` and the true transform put the sites, and the
/// angle between their rotations.
fn off_truth(h: &nalgebra::Matrix4<f64>, truth: &nalgebra::Isometry3<f64>, sites: &[nalgebra::Point3<f64>]) -> (f64, f64) {
    let t = truth.to_homogeneous();
    let mean = sites.iter().map(|p| (h * p.to_homogeneous() - t * p.to_homogeneous()).norm()).sum::<f64>() / sites.len() as f64;
    let r = h.fixed_view::<3, 3>(0, 0) * t.fixed_view::<3, 3>(0, 0).transpose();
    // |R - R^T| = 2 sqrt(2) sin(angle): well conditioned at small angles, where acos is not.
    (mean, ((r - r.transpose()).norm() / (2.0 * 2f64.sqrt())).clamp(0.0, 1.0).asin())
}

#[test]
fn simulated_links_recover_the_true_base_to_base_transform() {
    let (truth, sites) = two_arm_truth();
    let table = links(&root().join("reports/two-arm"));
    for id in ["left-to-right", "left-to-right-direct"] {
        let l = link(&table, id);
        let h = nalgebra::Matrix4::from_fn(|r, c| l["matrix"][r][c].as_f64().unwrap());
        let (mean, angle) = off_truth(&h, &truth, &sites);
        // Each arm's kinematic errors bend its reported frame away from its true base (the
        // links map reported coordinates, which is what a hand-over needs): 1.36 mm and
        // 3.2 mrad here, with the inter-robot error at the touches 0.60 mm.
        assert!(mean < 2.0 && angle < 0.005, "{id}: {mean} mm, {angle} rad");
        assert!(l["in_sample"]["mean_mm"].as_f64().unwrap() < 1.0, "{l}");
    }

    // Without the arms' errors and the plate's, both links are the truth up to the
    // written files' 6 decimals.
    let ensemble = regpipe::ensemble::file::Ensemble::load(&root().join("experiments/two-arm-ensemble.toml")).unwrap();
    let parameters = regpipe::simulate::error_sources().into_iter().map(|s| (s.to_string(), 0.0)).collect();
    let spec = regpipe::ensemble::file::MemberSpec { index: 0, seed: 2024, parameters };
    let study = regpipe::ensemble::member::study(&ensemble, &spec).unwrap();
    for (l, true_errors) in &study.links {
        let (mean, angle) = off_truth(&l.h(), &truth, &sites);
        assert!(mean < 1e-5 && angle < 1e-8, "{}: {mean} mm, {angle} rad", l.id);
        assert!(true_errors.iter().all(|e| *e < 1e-5), "{}: {true_errors:?}", l.id);
    }
    assert_eq!(study.links.len(), 5);
}

#[test]
fn a_two_arm_ensemble_keeps_each_link_per_member() {
    let out = tempfile::tempdir().unwrap();
    let experiments = root().join("experiments");
    let file = out.path().join("small.toml");
    let text = format!(
        "[ensemble]\nid = \"two-arm-small\"\ntestbed = \"{}\"\nexperiment = \"{}\"\nseeds = {{ first = 2024, count = 10 }}\n",
        experiments.join("two-arm-testbed.toml").display(),
        experiments.join("two-arm.toml").display()
    );
    std::fs::write(&file, text).unwrap();
    let dir = out.path().join("ensemble");
    let run = common::regpipe(&["--quiet", "ensemble", file.to_str().unwrap(), "--out", dir.to_str().unwrap()], root());
    assert_eq!(run.code, 0, "{}", run.stderr);
    // Members are drawn by seed alone: these ten are the committed ensemble's first ten,
    // each with its 4 variant rows and then its 5 link rows.
    let members = std::fs::read_to_string(dir.join("members.csv")).unwrap();
    let committed = std::fs::read_to_string(root().join("reports/two-arm-ensemble/members.csv")).unwrap();
    let first: Vec<&str> = committed.lines().take(1 + 10 * 9).collect();
    assert_eq!(members.lines().collect::<Vec<_>>(), first);
    assert!(first[0].ends_with(",link,loso_mean_mm"));
    assert!(first[5].starts_with("0,2024,,,") && first[5].contains(",left-to-right,"), "{}", first[5]);
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["links"].as_array().unwrap().len(), 5);
    // Every two of the five links join the same two robots.
    assert_eq!(summary["link_pairs"].as_array().unwrap().len(), 10);
    assert!(std::fs::read_to_string(dir.join("index.html")).unwrap().contains("id=\"links\""));
}

#[test]
fn a_link_sweep_past_its_pool_or_with_a_site_twice_is_refused() {
    let (dir, toml) = register_copy();
    let through = "from = \"ur5-ls\"\nto = \"abb-left-ls\"\nmethod = \"through-board\"";
    common::edit(&toml, through, &format!("{through}\nsweep = {{ sizes = [3, 5] }}"));
    let line = line_of(&toml, "sweep = {");
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    // All five world points train and are scored: a subset of five leaves none to score.
    common::refused(&out, &[&format!("register.toml: line {line}"), "`sweep.sizes` of link `ur5-to-abb-left`", "3 <= lo <= hi <= 4, found [3, 5]"]);
    common::edit(&toml, "sweep = { sizes = [3, 5] }", "sweep = { pool = [\"W1\", \"W2\", \"W1\"] }");
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    common::refused(&out, &[&format!("register.toml: line {line}"), "`sweep.pool` of link `ur5-to-abb-left`", "site `W1` is listed twice"]);
    common::edit(&toml, "sweep = { pool = [\"W1\", \"W2\", \"W1\"] }", "sweep = { pool = [\"W1\", \"W2\", \"W3\", \"W4\"], max_subsets = 2 }");
    let out = common::regpipe(&["check", "register.toml"], dir.path());
    assert_eq!(out.code, 0, "{}", out.stderr);
}
