//! The testbed simulator (`docs/methods.md`, "The simulated tase2018 dataset"): a dataset
//! in the format the README describes, from a physical model of a robot cell,
//! deterministically from a seed.
//!
//! `simulate_seatings` produces the sites and seatings (`noise_free_seatings` the same
//! testbed's seatings without seating noise: the truth an ensemble member is scored
//! against), and [`write::as_written`] rounds
//! them to what the written files hold. Peg trials need each variant's registration error
//! at each site, which the registration engine computes from those seatings; the caller
//! passes them to `peg_trials` as [`SiteError`]s, then writes the folder with
//! `write_dataset` (`crate::study::simulate` does all of it, on disk or in memory).
//! [`parameters`] changes a testbed's numbers by their names in the testbed file.

pub mod arm;
pub mod error;
pub mod parameters;
pub mod peg;
pub mod plate;
pub mod seating;
pub mod testbed;
pub mod ur5;
pub mod write;

pub use arm::TrueArm;
pub use error::SimulateError;
pub use parameters::{error_sources, only_source, parameter, parameter_names, set_parameter, source_name};
pub use peg::{SimulatedTrial, SiteError};
pub use testbed::Testbed;
pub use write::{as_written, to_dataset, write_dataset};

use crate::data::model::{PegTrial, Seating, Site};
use testbed::{RobotModel, TestbedRobot};
use ur5::DhArm;

/// A simulated dataset exactly as the data layer reads it back from the files
/// `write_dataset` writes: positions rounded to the written decimals, trials in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedDataset {
    pub sites: Vec<Site>,
    pub seatings: Vec<Seating>,
    /// The robots a seating's `robot` indexes (`Dataset::robots`).
    pub robots: Vec<String>,
    /// With both outcomes: `success` (reconstructed when the testbed fixes the counts) and
    /// `model_success` (the capture model's).
    pub peg_trials: Option<Vec<PegTrial>>,
}

impl SimulatedDataset {
    /// The same dataset with every trial's `success` replaced by the capture model's own
    /// outcome: what the simulated physics predicts, never forced to the paper's counts.
    pub fn with_model_outcomes(mut self) -> SimulatedDataset {
        for trial in self.peg_trials.iter_mut().flatten() {
            if let Some(model) = trial.model_success {
                trial.success = model;
            }
        }
        self
    }
}

/// The simulated seatings of a testbed and the arms that made them (testbed order).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedSeatings {
    pub sites: Vec<Site>,
    pub seatings: Vec<Seating>,
    pub arms: Vec<TrueArm>,
    /// The robots' names, as `Dataset::robots` holds them.
    pub robots: Vec<String>,
}

/// The controller's model of a testbed robot.
pub fn nominal_arm(robot: &TestbedRobot) -> DhArm {
    match robot.model {
        RobotModel::Ur5 => DhArm::ur5(robot.tool_length_mm),
    }
}

/// The robots' names as a dataset of `testbed` lists them: the `[[robot]]` ids, or the
/// default robot of a dataset without a `robot` column.
pub fn robot_names(testbed: &Testbed) -> Vec<String> {
    testbed.robots.iter().map(|r| r.id.clone().unwrap_or_else(|| crate::data::seatings::DEFAULT_ROBOT.to_string())).collect()
}

/// Draws each true arm and seats it at every site of every phase: robot by robot, in
/// testbed order. The first arm draws from the one-robot streams; every other arm's
/// streams carry its id.
pub fn simulate_seatings(testbed: &Testbed) -> Result<SimulatedSeatings, SimulateError> {
    let mut arms = Vec::with_capacity(testbed.robots.len());
    let mut seatings = Vec::new();
    for (index, robot) in testbed.robots.iter().enumerate() {
        let suffix = match (index, &robot.id) {
            (0, _) | (_, None) => String::new(),
            (_, Some(id)) => format!(",{id}"),
        };
        let sizes = testbed.arm_sizes(robot);
        let arm = TrueArm::draw(&nominal_arm(robot), &robot.base, &sizes, testbed.seed, &suffix);
        // The testbed's loader admits at most a few robots; an index past u16 cannot occur.
        let streams = seating::ArmStreams { robot: u16::try_from(index).unwrap_or(u16::MAX), suffix: &suffix };
        let seated = seating::simulate(&arm, streams, &testbed.sites, &testbed.phases, &testbed.errors, &sizes, testbed.seed).map_err(|e| match e {
            SimulateError::Unreachable { .. } | SimulateError::NotConverged { .. } => {
                SimulateError::AtSite { testbed: testbed.path.clone(), sites: testbed.sites_path.clone(), robot: robot.id.clone(), source: Box::new(e) }
            }
            other => other,
        })?;
        seatings.extend(seated);
        arms.push(arm);
    }
    Ok(SimulatedSeatings { sites: testbed.sites.clone(), seatings, arms, robots: robot_names(testbed) })
}

/// The seatings `testbed` would report without its per-seating noise (where the tip
/// settles in the collimator, the encoders' reading noise), everything else as drawn: the
/// same arm, plate bow, flatness and collimator offsets, from the same seed. The noise
/// terms are the only draws of a seating's own stream, so zeroing their sizes leaves every
/// other draw as it was. Without noise every rep at a site is the same seating, so one rep
/// per phase and site is simulated; it stands for all of them.
pub fn noise_free_seatings(testbed: &Testbed) -> Result<SimulatedSeatings, SimulateError> {
    let mut quiet = testbed.clone();
    quiet.errors.seating_mm = 0.0;
    quiet.errors.encoder_rad = 0.0;
    for robot in &mut quiet.robots {
        (robot.own.seating_mm, robot.own.encoder_rad) = (None, None);
    }
    for phase in &mut quiet.phases {
        phase.reps = phase.reps.min(1);
    }
    simulate_seatings(&quiet)
}

/// The peg trials of the testbed's `[peg]` plan, with the misalignment behind each.
pub fn simulate_peg_trials(testbed: &Testbed, site_errors: &[SiteError]) -> Result<Vec<SimulatedTrial>, SimulateError> {
    let Some(plan) = &testbed.peg else {
        return Err(SimulateError::Peg(format!("{} has no [peg] table, expected one to simulate peg trials", testbed.path.display())));
    };
    peg::simulate(plan, &testbed.sites, site_errors, testbed.seed)
}

/// The peg trials as dataset rows.
pub fn peg_trials(testbed: &Testbed, site_errors: &[SiteError]) -> Result<Vec<PegTrial>, SimulateError> {
    Ok(simulate_peg_trials(testbed, site_errors)?.into_iter().map(|t| t.trial).collect())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use nalgebra::{Point3, Vector3};

    use super::testbed::tests::{SITES, TESTBED, load_text};
    use super::*;

    const TASE2018: &str = "experiments/tase2018-testbed.toml";

    fn tase2018() -> Testbed {
        Testbed::load(Path::new(TASE2018)).unwrap()
    }

    fn without_errors(mut testbed: Testbed) -> Testbed {
        testbed::tests::set_errors(
            &mut testbed,
            testbed::ErrorSizes {
                joint_offset_rad: 0.0,
                link_length_mm: 0.0,
                twist_rad: 0.0,
                tool_offset_mm: 0.0,
                flatness_mm: 0.0,
                collimator_mm: 0.0,
                bow_mm: 0.0,
                seating_mm: 0.0,
                encoder_rad: 0.0,
            },
        );
        testbed
    }

    #[test]
    fn forward_and_inverse_round_trip_over_the_whole_layout() {
        let testbed = tase2018();
        let arm = simulate_seatings(&without_errors(testbed.clone())).unwrap().arms[0].clone();
        let n_to_r = arm.base_in_n.inverse();
        for site in &testbed.sites {
            let tip = (n_to_r * Point3::from(site.position)).coords;
            let q = arm.nominal.solve_vertical(&tip, tip.y.atan2(tip.x)).unwrap();
            assert!((arm.nominal.tip(&q) - tip).norm() < 1e-9, "site {}", site.id);
            let axis = n_to_r.rotation * -Vector3::z();
            let solution = arm.nominal.solve_numeric(&tip, &axis, q).unwrap();
            assert!((arm.nominal.tip(&solution.joints) - tip).norm() < 1e-9, "site {}", site.id);
        }
    }

    #[test]
    fn all_tase2018_and_crpi_sites_are_reachable_with_the_default_errors() {
        let seatings = simulate_seatings(&tase2018()).unwrap();
        assert_eq!(seatings.seatings.len(), 7 * 5 + 16 * 5);
        let crpi = Testbed::load(Path::new("experiments/crpi-ur5-testbed.toml")).unwrap();
        assert_eq!(simulate_seatings(&crpi).unwrap().seatings.len(), 100);
    }

    #[test]
    fn an_unreachable_site_is_an_error_naming_it() {
        let sites = format!("{SITES}FAR,2500,0,0\n");
        let (_, testbed) = load_text(TESTBED, &sites);
        let message = simulate_seatings(&testbed.unwrap()).unwrap_err().to_string();
        assert!(
            message.contains("testbed.toml (site file ") && message.contains("sites.csv): site FAR is unreachable by the nominal arm: shoulder to wrist is"),
            "{message}"
        );
    }

    #[test]
    fn same_seed_gives_identical_seatings() {
        let testbed = tase2018();
        let a = simulate_seatings(&testbed).unwrap();
        assert_eq!(a, simulate_seatings(&testbed).unwrap());
        let mut other = testbed.clone();
        other.seed += 1;
        assert_ne!(a.seatings, simulate_seatings(&other).unwrap().seatings);
    }

    #[test]
    fn without_errors_readings_are_nominal_kinematics_of_the_nominal_inverse() {
        let mut testbed = without_errors(tase2018());
        testbed.robots[0].base.tilt_x_deg = 0.0;
        testbed.robots[0].base.tilt_y_deg = 0.0;
        let simulated = simulate_seatings(&testbed).unwrap();
        let arm = &simulated.arms[0];
        let n_to_r = arm.base_in_n.inverse();
        for seating in &simulated.seatings {
            let site = testbed.sites.iter().find(|s| s.id == seating.site).unwrap();
            let tip = (n_to_r * Point3::from(site.position)).coords;
            let q = arm.nominal.solve_vertical(&tip, tip.y.atan2(tip.x)).unwrap();
            assert_eq!(seating.position, arm.nominal.tip(&q));
            // ... so the readings are a rigid image of N.
            let back = arm.base_in_n * Point3::from(seating.position);
            assert!((back.coords - site.position).norm() < 1e-9);
        }
    }

    #[test]
    fn a_tilted_base_without_errors_still_reads_a_rigid_image() {
        let testbed = without_errors(tase2018());
        assert!(testbed.robots[0].base.tilt_x_deg != 0.0);
        let simulated = simulate_seatings(&testbed).unwrap();
        for seating in &simulated.seatings {
            let site = testbed.sites.iter().find(|s| s.id == seating.site).unwrap();
            let back = simulated.arms[0].base_in_n * Point3::from(seating.position);
            assert!((back.coords - site.position).norm() < 1e-9, "site {}", site.id);
        }
    }

    #[test]
    fn seating_scatter_is_like_the_real_data() {
        // The real crpi-ur5 scatter is 0.04-0.16 mm per axis (sd over 10 reps).
        let crpi = Testbed::load(Path::new("experiments/crpi-ur5-testbed.toml")).unwrap();
        let simulated = simulate_seatings(&crpi).unwrap();
        let mut sds = Vec::new();
        for site in &simulated.sites {
            let readings: Vec<Vector3<f64>> = simulated.seatings.iter().filter(|s| s.site == site.id).map(|s| s.position).collect();
            let mean = readings.iter().sum::<Vector3<f64>>() / readings.len() as f64;
            for axis in 0..3 {
                let variance = readings.iter().map(|p| (p[axis] - mean[axis]).powi(2)).sum::<f64>() / (readings.len() - 1) as f64;
                sds.push(variance.sqrt());
            }
        }
        sds.sort_by(f64::total_cmp);
        let median = sds[sds.len() / 2];
        assert!((0.06..=0.10).contains(&median), "median sd {median}");
        assert!(sds[0] > 0.02 && sds[sds.len() - 1] < 0.2, "sd range {} .. {}", sds[0], sds[sds.len() - 1]);
    }

    #[test]
    fn peg_trials_need_a_peg_plan() {
        let mut testbed = tase2018();
        testbed.peg = None;
        assert!(peg_trials(&testbed, &[]).unwrap_err().to_string().contains("has no [peg] table"));
    }

    #[test]
    fn the_tase2018_peg_plan_reconstructs_the_paper_counts() {
        let testbed = tase2018();
        let counts = testbed.peg.as_ref().unwrap().match_successes.clone().unwrap();
        let errors: Vec<SiteError> = counts
            .iter()
            .enumerate()
            .flat_map(|(v, (variant, _))| {
                testbed.sites.iter().map(move |site| SiteError {
                    variant: variant.as_str().into(),
                    site: site.id.as_str().into(),
                    error_n: Vector3::new(0.1 * v as f64, site.position.x / 1000.0, 0.0),
                })
            })
            .collect();
        let trials = peg_trials(&testbed, &errors).unwrap();
        assert_eq!(trials.len(), 7 * 16 * 2 * 5);
        for (variant, count) in &counts {
            let successes = trials.iter().filter(|t| t.variant == variant && t.success).count();
            assert_eq!(successes, *count as usize, "{variant}");
        }
    }

    /// The tiny testbed's dataset with one variant's trials at a fixed error.
    fn tiny_dataset(testbed: &Testbed) -> SimulatedDataset {
        let simulated = simulate_seatings(testbed).unwrap();
        let errors: Vec<SiteError> = testbed
            .sites
            .iter()
            .map(|s| SiteError { variant: "v".into(), site: s.id.as_str().into(), error_n: Vector3::new(0.3, 0.2 + s.position.x / 200.0, 0.0) })
            .collect();
        SimulatedDataset { peg_trials: Some(peg_trials(testbed, &errors).unwrap()), ..as_written(&simulated) }
    }

    #[test]
    fn a_written_dataset_is_complete_and_byte_stable() {
        let (folder, testbed) = load_text(TESTBED, SITES);
        let testbed = testbed.unwrap();
        let dataset = tiny_dataset(&testbed);
        let out = folder.path().join("dataset");
        write_dataset(&out, &testbed, &dataset).unwrap();
        let read = |name: &str| std::fs::read_to_string(out.join(name)).unwrap();
        let names = ["sites.csv", "seatings.csv", "peg_trials.csv", "dataset.toml", "README.md"];
        let first: Vec<String> = names.map(read).into();
        assert!(first[1].starts_with("phase,site,rep,x_mm,y_mm,z_mm,rx_rad,ry_rad,rz_rad\nregistration,A,1,"));
        assert_eq!(first[1].lines().count(), 1 + 3 * 2 + 4 * 3);
        assert!(first[2].starts_with("variant,site,rotation_deg,rep,success,model_success,peak_force_n\nv,A,0,1,1,1,\n"));
        let provenance: crate::data::model::Provenance = toml::from_str(&first[3]).unwrap();
        assert_eq!(provenance.source, crate::data::model::Source::Simulated);
        assert_eq!(provenance.peg_trials_source, Some(crate::data::model::Source::Simulated));
        assert_eq!(provenance.generator.unwrap().seed, 7);
        assert!(first[4].contains("regpipe simulate"));
        assert!(first[4].contains("`success` and `model_success` are both the outcome the capture model gives"), "{}", first[4]);

        write_dataset(&out, &testbed, &dataset).unwrap();
        let second: Vec<String> = names.map(read).into();
        assert_eq!(first, second);
        let leftovers: Vec<_> =
            std::fs::read_dir(folder.path()).unwrap().map(|e| e.unwrap().file_name()).filter(|n| n.to_string_lossy().starts_with(".dataset")).collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }

    #[test]
    fn the_data_layer_reads_back_exactly_the_dataset_in_memory() {
        let (folder, testbed) = load_text(TESTBED, SITES);
        let testbed = testbed.unwrap();
        let mut dataset = tiny_dataset(&testbed);
        // Some trials fail, so both outcomes are exercised.
        let trials = dataset.peg_trials.as_mut().unwrap();
        assert!(trials.iter().any(|t| !t.success) && trials.iter().any(|t| t.success));
        trials[1].success = !trials[1].success;
        let out = folder.path().join("dataset");
        write_dataset(&out, &testbed, &dataset).unwrap();
        let read = crate::data::Dataset::load(&out, Some("peg_trials.csv")).unwrap();
        assert_eq!(read.sites, dataset.sites);
        assert_eq!(read.seatings, dataset.seatings);
        let trials: Vec<PegTrial> = read.peg_trials.clone().unwrap().into_iter().map(|(t, _)| t).collect();
        assert_eq!(Some(trials), dataset.peg_trials);

        let in_memory = to_dataset(&out, &testbed, &dataset).unwrap();
        assert_eq!(in_memory.dir, read.dir);
        assert_eq!(in_memory.sites, read.sites);
        assert_eq!(in_memory.seatings, read.seatings);
        assert_eq!(in_memory.peg_trials, read.peg_trials);
        assert_eq!(in_memory.peg_trials_file, read.peg_trials_file);
        assert_eq!(in_memory.provenance, read.provenance);
        assert_eq!(in_memory.files, read.files);
        assert!(read.warnings.is_empty());
    }

    #[test]
    fn model_outcomes_replace_the_reconstructed_ones() {
        let (_folder, testbed) = load_text(TESTBED, SITES);
        let mut dataset = tiny_dataset(&testbed.unwrap());
        let trials = dataset.peg_trials.as_mut().unwrap();
        trials[0].success = !trials[0].success;
        let model = dataset.clone().with_model_outcomes();
        let trials = model.peg_trials.unwrap();
        assert!(trials.iter().all(|t| Some(t.success) == t.model_success));
        assert_ne!(Some(trials), dataset.peg_trials);
    }

    #[test]
    fn a_failed_write_leaves_nothing_behind() {
        let (folder, testbed) = load_text(TESTBED, SITES);
        let mut testbed = testbed.unwrap();
        testbed.published = Some(folder.path().join("missing-published.toml"));
        let dataset = as_written(&simulate_seatings(&testbed).unwrap());
        let out = folder.path().join("dataset");
        let message = write_dataset(&out, &testbed, &dataset).unwrap_err().to_string();
        assert!(message.contains("missing-published.toml"), "{message}");
        assert!(!out.exists());
        assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 2);
    }
}
