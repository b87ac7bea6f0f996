//! The unit check (`[cell] scale_tolerance`): the committed datasets, with their
//! experiments, pass it as measured and under any rigid motion of the robot frame; their
//! seatings scaled to metres (or their sites) always fail it. The scale each committed
//! training set fits at is printed (`cargo test --test scale -- --nocapture`).
//!
//! `PROPTEST_CASES=N` sets the random motions per dataset (default 32).

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use regpipe::data::Dataset;
use regpipe::experiment::{ExperimentError, PlanOptions, read_experiment};
use regpipe::registration::scale::{DEFAULT_SCALE_TOLERANCE, LikelyUnits, training_scale};

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(32)
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every committed experiment that reads a committed dataset, with that dataset.
fn committed() -> Vec<(PathBuf, Dataset)> {
    ["experiments/crpi-ur5.toml", "experiments/tase2018.toml"]
        .iter()
        .map(|file| {
            let plan = regpipe::experiment::load_plan(&root().join(file)).unwrap();
            let trials = plan.dataset.peg_trials_file.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned());
            (root().join(file), Dataset::load(&plan.dataset.dir, trials.as_deref()).unwrap())
        })
        .collect()
}

fn resolve(file: &Path, dataset: Dataset) -> Result<regpipe::experiment::Plan, ExperimentError> {
    read_experiment(file).unwrap().resolve(PlanOptions { dataset: Some(dataset), ..PlanOptions::default() })
}

fn moved(dataset: &Dataset, rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> Dataset {
    let mut moved = dataset.clone();
    for s in &mut moved.seatings {
        s.position = rotation * s.position + translation;
    }
    moved
}

#[test]
fn committed_training_sets_fit_near_one() {
    for (file, dataset) in committed() {
        let plan = resolve(&file, dataset).unwrap();
        assert!(plan.scale_mismatches.is_empty());
        for v in &plan.variants {
            let training: Vec<_> = plan.training_seatings(v).collect();
            let scale = training_scale(&v.sites, &plan.dataset.sites, &training).unwrap();
            println!("{} variant {}: scale {scale:.6}", plan.id, v.id);
            assert!((scale - 1.0).abs() < DEFAULT_SCALE_TOLERANCE / 4.0, "{} {}: {scale}", plan.id, v.id);
        }
        for sweep in &plan.sweeps {
            let training: Vec<_> = plan.dataset.seatings.iter().filter(|s| sweep.training.selects(s) && sweep.pool.iter().any(|id| *id == s.site)).collect();
            let scale = training_scale(&sweep.pool, &plan.dataset.sites, &training).unwrap();
            println!("{} sweep {}: scale {scale:.6}", plan.id, sweep.id);
            assert!((scale - 1.0).abs() < DEFAULT_SCALE_TOLERANCE / 4.0, "{} {}: {scale}", plan.id, sweep.id);
        }
    }
}

#[test]
fn rigid_motions_pass_and_unit_mixups_fail() {
    let datasets = committed();
    let mut runner = TestRunner::new(Config { cases: cases(), failure_persistence: None, ..Config::default() });
    let motion = (prop::array::uniform4(-1.0f64..1.0), prop::array::uniform3(-2000.0f64..2000.0));
    runner
        .run(&motion, |(q, t)| {
            prop_assume!(q.iter().map(|v| v * v).sum::<f64>() > 1e-6);
            let rotation = UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().into_inner();
            let translation = Vector3::from(t);
            for (file, dataset) in &datasets {
                let rigid = moved(dataset, &rotation, &translation);
                if let Err(e) = resolve(file, rigid.clone()) {
                    return Err(TestCaseError::fail(format!("{}: a rigid motion was refused: {e}", file.display())));
                }
                // Seatings in metres: a thousandth of the motion's millimetres.
                let mut metres = rigid.clone();
                for s in &mut metres.seatings {
                    s.position /= 1000.0;
                }
                match resolve(file, metres) {
                    Err(ExperimentError::Scale(m)) if m.units() == LikelyUnits::SeatingsInMetres => {}
                    other => return Err(TestCaseError::fail(format!("{}: seatings in metres: {:?}", file.display(), other.map(|p| p.id)))),
                }
                let mut sites = rigid;
                for s in &mut sites.sites {
                    s.position /= 1000.0;
                }
                match resolve(file, sites) {
                    Err(ExperimentError::Scale(m)) if m.units() == LikelyUnits::SitesInMetres => {}
                    other => return Err(TestCaseError::fail(format!("{}: sites in metres: {:?}", file.display(), other.map(|p| p.id)))),
                }
            }
            Ok(())
        })
        .unwrap();
}
