//! The testbed simulator (SPEC §6): a dataset in the SPEC §2 format from a physical model
//! of a robot cell, deterministically from a seed.
//!
//! `simulate_seatings` produces the sites and seatings. Peg trials need each variant's
//! registration error at each site, which the registration engine computes from those
//! seatings; the caller passes them to `peg_trials` as [`SiteError`]s, then writes the
//! folder with `write_dataset`.

pub mod arm;
pub mod error;
pub mod peg;
pub mod seating;
pub mod testbed;
pub mod ur5;
pub mod write;

pub use arm::TrueArm;
pub use error::SimulateError;
pub use peg::{SimulatedTrial, SiteError};
pub use testbed::Testbed;
pub use write::write_dataset;

use crate::data::model::{PegTrial, Seating, Site};
use testbed::RobotModel;
use ur5::DhArm;

/// The simulated seatings of a testbed and the arm that made them.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedSeatings {
    pub sites: Vec<Site>,
    pub seatings: Vec<Seating>,
    pub arm: TrueArm,
}

/// The controller's model of the testbed's robot.
pub fn nominal_arm(testbed: &Testbed) -> DhArm {
    match testbed.robot {
        RobotModel::Ur5 => DhArm::ur5(testbed.tool_length_mm),
    }
}

/// Draws the true arm and seats it at every site of every phase.
pub fn simulate_seatings(testbed: &Testbed) -> Result<SimulatedSeatings, SimulateError> {
    let arm = TrueArm::draw(&nominal_arm(testbed), &testbed.base, &testbed.errors, testbed.seed);
    let seatings = seating::simulate(&arm, &testbed.sites, &testbed.phases, &testbed.errors, testbed.seed)?;
    Ok(SimulatedSeatings { sites: testbed.sites.clone(), seatings, arm })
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
