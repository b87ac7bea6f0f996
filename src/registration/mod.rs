//! The registration methods of `docs/methods.md` (paper Section III), one file each, behind one
//! trait, and the evaluation of a fitted registration on scored seatings.

pub mod annealing;
pub mod clustering;
pub mod combinatorial;
pub mod corrected;
pub mod error;
pub mod evaluate;
#[cfg(test)]
mod exact_cases;
pub mod export;
pub mod fitted;
#[cfg(test)]
pub(crate) mod fixture;
pub mod kmeans;
pub mod least_squares;
pub mod orientation;
pub mod parameters;
pub mod residual_field;
pub mod restored;
pub mod rigid_check;
pub mod scale;
pub mod seating_cost;
pub mod three_point;
pub mod training;
pub mod tre;

use nalgebra::{Matrix4, Vector3};

pub use annealing::{Annealing, AnnealingParameters};
pub use clustering::{Clustering, ClusteringParameters, Kernel};
pub use combinatorial::{Combinatorial, CombinatorialParameters, RotationMean};
pub use error::RegistrationError;
pub use evaluate::{ScoredSeating, evaluate};
pub use fitted::{Fitted, FittedKind, Method};
pub use least_squares::LeastSquares;
pub use three_point::ThreePoint;
pub use training::{TrainingPoint, TrainingSeating, mean_per_site};

pub use parameters::{DEFAULT_MIN_ALTITUDE_MM, SweepMethod};

/// A fitted registration: maps robot readings (R) into the breadboard frame (N).
pub trait Registration: Send + Sync {
    /// Map a robot reading `p_r` into N. `target` is the N position being sought:
    /// clustering uses it to choose the nearest kernel, the others ignore it.
    fn map(&self, p_r: &Vector3<f64>, target: &Vector3<f64>) -> Vector3<f64>;

    /// What was fitted, serializable as a `registrations.json` entry (id left empty).
    fn describe(&self) -> Fitted;

    /// The single R to N matrix, for methods that have one (all but clustering); the
    /// base of an annealing variant must have one.
    fn matrix(&self) -> Option<Matrix4<f64>>;
}
