//! The strategies on real UR5 measurements (`raw-data/crpi-ur5/`): registration on rep 1
//! of each site, scoring reps 2-10. The committed `reports/crpi-ur5/` is exactly what
//! `run` produces, every number is locked, and the leave-one-site-out score of least
//! squares agrees with an independent computation.

mod common;
#[path = "common/digest.rs"]
mod digest;

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn crpi_ur5_report_is_what_run_produces_and_its_numbers_are_locked() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("crpi-ur5");
    let run = common::regpipe(&["--quiet", "run", "experiments/crpi-ur5.toml", "--force", "--out", dir.to_str().unwrap()], root());
    assert_eq!(run.code, 0, "{}", run.stderr);
    common::assert_same_tree(&root().join("reports/crpi-ur5"), &dir);
    insta::assert_snapshot!("crpi_ur5_tables", digest::tables_digest(&dir));
}

/// Rows of a CSV file as text cells (the data files have no quoted fields).
fn csv(name: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("raw-data/crpi-ur5").join(name)).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

/// Arun, Huang & Blostein (1987): the rigid fit n ≈ R r + t from the SVD of the
/// cross-covariance, with the reflection case turned into a rotation. A different route to
/// the least-squares optimum than the Horn quaternion eigenproblem the crate solves.
fn svd_fit(pairs: &[(Vector3<f64>, Vector3<f64>)]) -> (Matrix3<f64>, Vector3<f64>) {
    let n = pairs.len() as f64;
    let rc = pairs.iter().map(|p| p.0).sum::<Vector3<f64>>() / n;
    let nc = pairs.iter().map(|p| p.1).sum::<Vector3<f64>>() / n;
    let h: Matrix3<f64> = pairs.iter().map(|(r, q)| (r - rc) * (q - nc).transpose()).sum();
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (v_t.transpose() * u.transpose()).determinant().signum();
    let rotation = v_t.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    (rotation, nc - rotation * rc)
}

#[test]
fn leave_one_site_out_least_squares_matches_an_independent_computation() {
    let sites: Vec<(String, Vector3<f64>)> =
        csv("sites.csv").into_iter().map(|c| (c[0].clone(), Vector3::new(c[1].parse().unwrap(), c[2].parse().unwrap(), c[3].parse().unwrap()))).collect();
    let seatings: Vec<(String, u32, Vector3<f64>)> = csv("seatings.csv")
        .into_iter()
        .map(|c| (c[1].clone(), c[2].parse().unwrap(), Vector3::new(c[3].parse().unwrap(), c[4].parse().unwrap(), c[5].parse().unwrap())))
        .collect();
    let position = |site: &str| sites.iter().find(|s| s.0 == site).unwrap().1;
    // The experiment trains on rep 1 of every site and scores reps 2-10.
    let mut errors = Vec::new();
    for (left_out, truth) in &sites {
        let training: Vec<(Vector3<f64>, Vector3<f64>)> = seatings.iter().filter(|s| s.1 == 1 && &s.0 != left_out).map(|s| (s.2, position(&s.0))).collect();
        let (rotation, translation) = svd_fit(&training);
        errors.extend(seatings.iter().filter(|s| s.1 >= 2 && &s.0 == left_out).map(|s| (rotation * s.2 + translation - truth).norm()));
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = errors.iter().copied().fold(f64::MIN, f64::max);

    let heldout: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("reports/crpi-ur5/tables/heldout.json")).unwrap()).unwrap();
    let row = heldout["rows"].as_array().unwrap().iter().find(|r| r["variant"] == "least-squares").unwrap();
    let loso = &row["loso"];
    assert_eq!(loso["n"], 90);
    assert!((loso["mean_mm"].as_f64().unwrap() - mean).abs() < 1e-9, "{} vs {mean}", loso["mean_mm"]);
    assert!((loso["max_mm"].as_f64().unwrap() - max).abs() < 1e-9, "{} vs {max}", loso["max_mm"]);
    // Held out, least squares errs about a quarter more than in-sample.
    assert!(mean > row["in_sample"]["mean_mm"].as_f64().unwrap());
}

/// The three-point sweep fits every order of P01, P08, P03; the order the variant lists
/// scores what the variant's own held-out figure says, by an independent path (the
/// variant's registration and evaluation nodes).
#[test]
fn the_six_orders_of_p01_p08_p03_are_in_the_three_point_sweep() {
    let text = std::fs::read_to_string(root().join("reports/crpi-ur5/tables/sweep-three-point-order.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header, ["size", "sites", "held_out_sites", "n", "mean_mm", "max_mm", "diagonal_mm", "hull_area_mm2", "tre_pred_rms_mm", "ill_conditioned"]);
    let mut orders: Vec<(String, f64)> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|cells| {
            let mut sites: Vec<&str> = cells[1].split(' ').collect();
            sites.sort_unstable();
            sites == ["P01", "P03", "P08"]
        })
        .map(|cells| (cells[1].to_string(), cells[4].parse().unwrap()))
        .collect();
    orders.sort_by(|a, b| a.0.cmp(&b.0));
    let names: Vec<&str> = orders.iter().map(|o| o.0.as_str()).collect();
    assert_eq!(names, ["P01 P03 P08", "P01 P08 P03", "P03 P01 P08", "P03 P08 P01", "P08 P01 P03", "P08 P03 P01"]);
    let heldout: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("reports/crpi-ur5/tables/heldout.json")).unwrap()).unwrap();
    let row = heldout["rows"].as_array().unwrap().iter().find(|r| r["variant"] == "3pt-p01-p08-p03").unwrap();
    let variant_mean = row["held_out_sites"]["mean_mm"].as_f64().unwrap();
    let listed = orders.iter().find(|o| o.0 == "P01 P08 P03").unwrap().1;
    assert!((listed - variant_mean).abs() < 1e-12, "{listed} vs {variant_mean}");
    let (best, worst) = orders.iter().fold((f64::MAX, f64::MIN), |(lo, hi), o| (lo.min(o.1), hi.max(o.1)));
    assert!(worst / best > 1.5, "the order matters on this triple: {best} to {worst}");
}
