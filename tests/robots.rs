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
