//! `regpipe export`: every single-transform variant in every format reads back to the
//! matrix `regpipe run` writes to registrations.json; the pipeline and cache are `run`'s;
//! clustering, residual-field and unknown variants are refused with exit 2. Also the
//! residual-field method and the `[cell] frames` of the experiment file.

mod common;

use std::path::Path;

use common::{edit, mini, node_statuses, regpipe};
use nalgebra::{Matrix4, Vector3};
use regpipe::geometry::pose::{MM_PER_M, matrix_from_quaternion_wxyz, matrix_from_ur_pose, proper_rotation};
use regpipe::geometry::{rigid_from_parts, rigid_inverse, translation_part};
use serde_json::Value;

fn export(dir: &Path, args: &[&str]) -> common::Output {
    let mut all = vec!["export", "mini.toml"];
    all.extend_from_slice(args);
    regpipe(&all, dir)
}

fn export_ok(dir: &Path, args: &[&str]) -> String {
    let out = export(dir, args);
    assert_eq!(out.code, 0, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
    out.stdout
}

fn registrations(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("reports/mini/registrations.json")).unwrap()).unwrap()
}

fn matrix_of(v: &Value) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| v[r][c].as_f64().unwrap())
}

fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect()
}

/// The transform of a ROS export's `ros2 run tf2_ros static_transform_publisher --x ..
/// --roll .. --frame-id .. --child-frame-id ..` line: Rz(yaw)·Ry(pitch)·Rx(roll), metres.
fn ros_matrix(text: &str) -> Matrix4<f64> {
    let line = text.lines().find(|l| l.starts_with("ros2 run tf2_ros static_transform_publisher ")).unwrap();
    let words: Vec<&str> = line.split_whitespace().skip(4).collect();
    let value = |name: &str| words.chunks(2).find(|p| p[0] == name).unwrap()[1].parse::<f64>().unwrap();
    let rotation = regpipe::geometry::rotation_from_euler_zyx(value("--roll"), value("--pitch"), value("--yaw"));
    rigid_from_parts(&rotation, &(Vector3::new(value("--x"), value("--y"), value("--z")) * MM_PER_M))
}

fn assert_close(a: &Matrix4<f64>, b: &Matrix4<f64>, what: &str) {
    let gap = (a - b).abs().max();
    assert!(gap < 1e-12, "{what}: {gap:e}\n{a}\n{b}");
}

/// The transform a controller gets: registrations.json's matrix with its rotation made
/// proper (a no-op except for the element-wise mean of eq. 6, whose defect we bound).
fn exported_form(m: &Matrix4<f64>) -> Matrix4<f64> {
    rigid_from_parts(&proper_rotation(m).unwrap(), &translation_part(m))
}

#[test]
fn every_format_reads_back_to_the_registrations_matrix() {
    let (dir, _) = mini();
    common::run_ok(dir.path(), &[]);
    let json = registrations(dir.path());
    let variants = json["variants"].as_array().unwrap();
    let single: Vec<&Value> = variants.iter().filter(|v| v.get("matrix").is_some()).collect();
    assert_eq!(single.len(), 4, "three-point, combinatorial, annealing, least squares");
    for v in single {
        let id = v["id"].as_str().unwrap();
        let m = matrix_of(&v["matrix"]);
        let expected = exported_form(&m);
        if v["method"] == "combinatorial" {
            // The element-wise mean is not a rotation: its projection moves it by about its
            // orthogonality defect.
            let defect = v["combinatorial"]["orthogonality_defect"].as_f64().unwrap();
            assert!((expected - m).abs().max() <= defect + 1e-12, "{id}");
        } else {
            assert_close(&expected, &m, id);
        }
        // registrations.json's own controller forms.
        let t = Vector3::new(v["translation_mm"][0].as_f64().unwrap(), v["translation_mm"][1].as_f64().unwrap(), v["translation_mm"][2].as_f64().unwrap());
        let q: [f64; 4] = numbers(&v["quaternion_wxyz"].to_string().replace(['[', ']'], "")).try_into().unwrap();
        let ur: [f64; 6] = numbers(&v["ur_pose"].to_string().replace(['[', ']'], "")).try_into().unwrap();
        assert_close(&matrix_from_quaternion_wxyz(&q, &t).unwrap(), &expected, &format!("{id} quaternion_wxyz"));
        assert_close(&matrix_from_ur_pose(&ur).unwrap(), &expected, &format!("{id} ur_pose"));

        // json: both directions.
        let text = export_ok(dir.path(), &["--variant", id, "--format", "json"]);
        let back: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back["variant"], id);
        assert_close(&matrix_of(&back["base_in_breadboard"]["matrix"]), &expected, &format!("{id} json"));
        let inverse = rigid_inverse(&expected);
        assert_close(&matrix_of(&back["breadboard_in_base"]["matrix"]), &inverse, &format!("{id} json inverse"));

        // urscript: the live line is the breadboard in the base, the comment the base in the board.
        let text = export_ok(dir.path(), &["--variant", id, "--format", "urscript"]);
        let pose = |prefix: &str| {
            let line = text.lines().find(|l| l.starts_with(prefix)).unwrap();
            let p: [f64; 6] = numbers(line.trim_start_matches(prefix).trim_end_matches(']')).try_into().unwrap();
            matrix_from_ur_pose(&p).unwrap()
        };
        assert_close(&pose("board_in_base = p["), &inverse, &format!("{id} urscript"));
        assert_close(&pose("# base_in_board = p["), &expected, &format!("{id} urscript comment"));

        // ros: the ros2 run line, metres and roll/pitch/yaw, the breadboard the parent.
        let text = export_ok(dir.path(), &["--variant", id, "--format", "ros"]);
        assert_close(&ros_matrix(&text), &expected, &format!("{id} ros"));
        assert!(text.trim_end().ends_with("--frame-id breadboard --child-frame-id base"), "{text}");
    }
}

#[test]
fn export_runs_the_pipeline_with_runs_cache() {
    let (dir, _) = mini();
    // Before any run: computes the annealing variant and its base, and caches them.
    let text = export_ok(dir.path(), &["--variant", "sa-corner", "--format", "ros"]);
    common::run_ok(dir.path(), &[]);
    let statuses = node_statuses(&dir.path().join("reports/mini"));
    let status = |id: &str| statuses.iter().find(|(n, _)| n == id).map(|(_, s)| s.clone()).unwrap();
    assert_eq!(status("register/sa-corner"), "cached");
    assert_eq!(status("register/corner-3pt"), "cached");
    assert_eq!(status("register/ls"), "ran", "export computes only what the variant needs");
    // And after the run, the same text.
    assert_eq!(export_ok(dir.path(), &["--variant", "sa-corner", "--format", "ros"]), text);
}

#[test]
fn frames_come_from_the_experiment_file_or_the_flag() {
    let (dir, toml) = mini();
    edit(&toml, "[validation]", "[cell]\nframes = { breadboard = \"table\", robot_base = \"ur5_base_link\" }\n\n[validation]");
    let text = export_ok(dir.path(), &["--variant", "ls", "--format", "ros"]);
    assert!(text.trim_end().ends_with("--frame-id table --child-frame-id ur5_base_link"), "{text}");
    let text = export_ok(dir.path(), &["--variant", "ls", "--format", "ros", "--frames", "world,robot"]);
    assert!(text.trim_end().ends_with("--frame-id world --child-frame-id robot"), "{text}");
    let text = export_ok(dir.path(), &["--variant", "ls", "--format", "urscript"]);
    assert!(text.contains("breadboard frame table (N)"), "{text}");
}

fn refused(dir: &Path, args: &[&str], expected: &[&str]) {
    let out = export(dir, args);
    assert_eq!(out.code, 2, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
    assert!(out.stdout.is_empty());
    let message = out.stderr.trim();
    assert_eq!(message.lines().count(), 1, "{message}");
    for e in expected {
        assert!(message.contains(e), "{message:?} lacks {e:?}");
    }
}

#[test]
fn clustering_residual_field_and_unknown_variants_are_refused() {
    let (dir, toml) = mini();
    edit(&toml, "[statistics]", "[[variant]]\nid = \"ls-field\"\nmethod = \"residual-field\"\nbase = \"ls\"\n\n[statistics]");
    edit(&toml, "\"all-5pt\", \"ls\"]", "\"all-5pt\", \"ls\", \"ls-field\"]");
    refused(dir.path(), &["--variant", "clusters"], &["`clusters`", "kernel", "no single pose", "registrations.json"]);
    refused(dir.path(), &["--variant", "ls-field"], &["`ls-field`", "field", "no single pose", "registrations.json", "--variant ls"]);
    refused(dir.path(), &["--variant", "nope"], &["no variant `nope`", "corner-3pt", "all-5pt", "sa-corner", "clusters", "ls", "ls-field"]);
    refused(dir.path(), &["--variant", "ls", "--frames", "only-one"], &["--frames", "two frame names"]);
}

#[test]
fn a_residual_field_variant_runs_and_its_field_is_exported() {
    let (dir, toml) = mini();
    edit(&toml, "[statistics]", "[[variant]]\nid = \"ls-field\"\nlabel = \"LS + field\"\nmethod = \"residual-field\"\nbase = \"ls\"\n\n[statistics]");
    edit(&toml, "\"all-5pt\", \"ls\"]", "\"all-5pt\", \"ls\", \"ls-field\"]");
    common::run_ok(dir.path(), &[]);
    let json = registrations(dir.path());
    let field = json["variants"].as_array().unwrap().iter().find(|v| v["id"] == "ls-field").unwrap();
    assert_eq!(field["method"], "residual-field");
    assert!(field.get("matrix").is_none(), "no single matrix");
    let details = &field["residual_field"];
    assert_eq!(details["base"], "ls");
    let ls = json["variants"].as_array().unwrap().iter().find(|v| v["id"] == "ls").unwrap();
    assert_eq!(details["base_pose"]["matrix"], ls["matrix"]);
    let f = &details["field"];
    assert_eq!(f["kernel"], "squared-exponential");
    assert_eq!(f["training_points"].as_array().unwrap().len(), 5);
    assert_eq!(f["weights"].as_array().unwrap().len(), 5);
    assert!(f["formula"].as_str().unwrap().contains("exp("));
    // Its errors are scored like any variant's, and a cached rerun gives the same files.
    let errors = std::fs::read_to_string(dir.path().join("reports/mini/errors.csv")).unwrap();
    assert_eq!(errors.lines().filter(|l| l.starts_with("ls-field,")).count(), 16);
    let before = common::tree(&dir.path().join("reports/mini"));
    common::run_ok(dir.path(), &[]);
    let after = common::tree(&dir.path().join("reports/mini"));
    assert_eq!(before.len(), after.len());
    for ((name, a), (_, b)) in before.iter().zip(&after) {
        if name != "manifest.json" {
            assert!(a == b, "{name} differs after a cached run");
        }
    }
    // The TRE table covers the single-transform variants only.
    let tre: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("reports/mini/tables/tre.json")).unwrap()).unwrap();
    let ids: Vec<&str> = tre["variants"].as_array().unwrap().iter().map(|v| v["variant"].as_str().unwrap()).collect();
    assert_eq!(ids, ["corner-3pt", "all-5pt", "sa-corner", "ls"]);
    for row in tre["rows"].as_array().unwrap() {
        for key in ["variant", "site", "tre_mm", "predicted_rms_mm", "observed_rms_mm", "ratio"] {
            assert!(row.get(key).is_some(), "{key}");
        }
    }
    assert_eq!(tre["rigid_checks"].as_array().unwrap().len(), 6);
    let html = std::fs::read_to_string(dir.path().join("reports/mini/index.html")).unwrap();
    assert!(html.contains("<section id=\"tre\">") && html.contains("Residual field: LS + field"));
}

fn check_refuses(setup: impl FnOnce(&Path), expected: &[&str]) {
    let (dir, _) = mini();
    setup(&dir.path().join("mini.toml"));
    let out = regpipe(&["check", "mini.toml"], dir.path());
    assert_eq!(out.code, 2, "stdout: {}\nstderr: {}", out.stdout, out.stderr);
    for e in expected {
        assert!(out.stderr.contains(e), "{:?} lacks {e:?}", out.stderr);
    }
}

fn add_variant(toml: &Path, body: &str) {
    edit(toml, "[statistics]", &format!("[[variant]]\n{body}\n\n[statistics]"));
    edit(toml, "table2_order = [", "# table2_order = [");
}

#[test]
fn residual_field_variants_and_frames_are_checked() {
    check_refuses(|t| add_variant(t, "id = \"f\"\nmethod = \"residual-field\""), &["mini.toml", "base", "needs `base"]);
    check_refuses(|t| add_variant(t, "id = \"f\"\nmethod = \"residual-field\"\nbase = \"ls\"\nsites = [\"A1\"]"), &["mini.toml", "sites", "base's sites"]);
    check_refuses(|t| add_variant(t, "id = \"f\"\nmethod = \"residual-field\"\nbase = \"clusters\""), &["clustering variant", "single transform"]);
    check_refuses(
        |t| add_variant(t, "id = \"f\"\nmethod = \"residual-field\"\nbase = \"ls\"\n\n[[variant]]\nid = \"g\"\nmethod = \"annealing\"\nbase = \"f\""),
        &["`f` is a residual-field variant", "annealing refines a single transform"],
    );
    check_refuses(|t| add_variant(t, "id = \"f\"\nmethod = \"residual-field\"\nbase = \"nope\""), &["unknown variant `nope`"]);
    check_refuses(
        |t| edit(t, "[validation]", "[cell]\nframes = { breadboard = \"my table\" }\n\n[validation]"),
        &["mini.toml", "cell.frames.breadboard", "without spaces"],
    );
    check_refuses(|t| edit(t, "[validation]", "[cell]\nframe = 1\n\n[validation]"), &["mini.toml", "frame"]);
}
