//! The resolved, checked experiment: every reference points at something that exists.

use std::path::PathBuf;

use crate::data::Dataset;
use crate::data::model::{PegTrial, Seating};

#[derive(Debug, Clone)]
pub struct Plan {
    pub file: PathBuf,
    pub file_sha256: String,
    pub id: String,
    pub title: String,
    pub description: Option<String>,
    pub seed: u64,
    pub confidence: f64,
    pub dataset: Dataset,
    /// The dataset folder as the experiment file names it (relative to the file).
    pub dataset_ref: String,
    pub published: Option<PathBuf>,
    /// The published file as the experiment file names it.
    pub published_ref: Option<String>,
    pub registration: Selection,
    pub evaluation: Selection,
    /// In experiment-file order.
    pub variants: Vec<VariantPlan>,
    /// Variant ids in Table II order.
    pub table2_order: Vec<String>,
    pub formats: Vec<ReportFormat>,
}

/// A phase and which of its reps a stage uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    pub phase: String,
    pub reps: Reps,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Reps {
    All,
    Only(Vec<u32>),
}

impl Reps {
    pub fn contains(&self, rep: u32) -> bool {
        match self {
            Reps::All => true,
            Reps::Only(reps) => reps.contains(&rep),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Reps::All => "all".into(),
            Reps::Only(reps) => reps.iter().map(|r| r.to_string()).collect::<Vec<_>>().join(","),
        }
    }
}

impl Selection {
    pub fn selects(&self, seating: &Seating) -> bool {
        seating.phase == self.phase && self.reps.contains(seating.rep)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct VariantPlan {
    pub id: String,
    pub label: String,
    /// Training sites in listed order (an annealing variant trains on its base's sites).
    pub sites: Vec<String>,
    pub method: MethodPlan,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RotationMean {
    /// Element-wise mean of the 4x4 matrices, the paper's eq. 6.
    Elementwise,
    /// Mean rotation projected back onto SO(3) (Moakher 2002).
    Chordal,
}

#[derive(Debug, Clone, PartialEq)]
pub enum MethodPlan {
    ThreePoint,
    Combinatorial { min_altitude_mm: f64, rotation_mean: RotationMean },
    Annealing { base: String, iterations: u32, cooling_c: f64, step_mm: f64, step_rad: f64 },
    Clustering { clusters: usize, restarts: u32 },
    LeastSquares,
}

impl MethodPlan {
    pub fn name(&self) -> &'static str {
        match self {
            MethodPlan::ThreePoint => "three-point",
            MethodPlan::Combinatorial { .. } => "combinatorial",
            MethodPlan::Annealing { .. } => "annealing",
            MethodPlan::Clustering { .. } => "clustering",
            MethodPlan::LeastSquares => "least-squares",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportFormat {
    Html,
    Pdf,
}

impl Plan {
    /// The seatings that train `variant` (its training sites, registration selection).
    pub fn training_seatings<'a>(&'a self, variant: &'a VariantPlan) -> impl Iterator<Item = &'a Seating> + 'a {
        self.dataset
            .seatings
            .iter()
            .filter(move |s| self.registration.selects(s) && variant.sites.contains(&s.site))
    }

    /// Every scored seating (evaluation selection), in file order.
    pub fn scored_seatings(&self) -> impl Iterator<Item = &Seating> + '_ {
        self.dataset.seatings.iter().filter(move |s| self.evaluation.selects(s))
    }

    pub fn peg_trials(&self) -> Option<impl Iterator<Item = &PegTrial> + '_> {
        self.dataset.peg_trials.as_ref().map(|t| t.iter().map(|(trial, _)| trial))
    }
}
