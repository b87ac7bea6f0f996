//! The resolved, checked experiment: every reference points at something that exists.

use std::path::PathBuf;

use crate::data::Dataset;
use crate::data::model::{PegTrial, Seating};
use crate::registration::export::FrameNames;
use crate::registration::orientation::BoardUp;
use crate::registration::{AnnealingParameters, ClusteringParameters, CombinatorialParameters, Method, SweepMethod};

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
    /// Site-bootstrap resamples (`[uncertainty] resamples`).
    pub bootstrap_resamples: usize,
    /// The smallest difference in mean error that matters (`[statistics] min_effect_mm`).
    pub min_effect_mm: f64,
    /// `[data] exclude`: the seatings left out of the dataset, in file order.
    pub excluded: Vec<ExcludedSeating>,
    /// `[statistics] outlier_mad`: how many robust SDs make a seating an outlier
    /// ([`Plan::outliers`]).
    pub outlier_mad: f64,
    /// Names of the breadboard (N) and robot base (R) frames, for `regpipe export`.
    pub frames: FrameNames,
    /// `[cell] board_up`: which way N's z axis points in R.
    pub board_up: BoardUp,
    /// `[cell] scale_tolerance`: how far from 1 a training set's similarity scale may be.
    pub scale_tolerance: f64,
    /// Training sets beyond it, kept only when the plan was resolved with
    /// `PlanOptions::accept_scale` (otherwise the first is an error).
    pub scale_mismatches: Vec<crate::registration::scale::ScaleMismatch>,
    /// `[[sweep]]` tables, in file order.
    pub sweeps: Vec<SweepPlan>,
    /// `[check]`: tolerances for `diff --experiment` and `verify`.
    pub check: crate::diff::Tolerances,
    /// `[report] ensemble`: the ensemble folder whose rates the report quotes.
    pub ensemble: Option<EnsembleFolder>,
    /// `[[link]]`: robot-to-robot transforms, in file order.
    pub links: Vec<LinkPlan>,
    /// `[cell.frames] robots`: each robot's base frame name, for `regpipe export --link`.
    pub robot_frames: std::collections::BTreeMap<String, String>,
    /// `[report] ensemble_cost_training`: the same ensemble with the annealing variants'
    /// cost over every training site (`cost_sites = "training"`), the other reading of
    /// eq. (8) the report compares with.
    pub ensemble_cost_training: Option<EnsembleFolder>,
}

/// One `[[link]]`, checked: two single-transform variants of different robots.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LinkPlan {
    pub id: String,
    /// The variants whose registrations it joins: robot `from`'s base frame to `to`'s.
    pub from: String,
    pub to: String,
    pub method: LinkMethod,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<LinkSweepPlan>,
}

/// A link's sweep, checked: both robots train on each subset of `pool` of each size.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LinkSweepPlan {
    /// Sites both robots touch in the registration selection, dataset order.
    pub pool: Vec<String>,
    /// Ascending, each from 3 to the largest that leaves a common scored site outside.
    pub sizes: Vec<usize>,
    /// Per size: every subset when there are at most this many, else a seeded sample.
    pub max_subsets: usize,
}

/// How a link is made (`docs/methods.md`, "Robot to robot").
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinkMethod {
    /// R_a -> N -> R_b: the composition of the two registrations.
    ThroughBoard,
    /// Least squares between the two robots' touches at their common training sites: no
    /// site position enters.
    Direct,
}

impl LinkMethod {
    pub const EXPECTED: &'static str = "\"through-board\" (the two registrations composed) or \"direct\" (least squares between the robots' touches)";

    pub fn parse(text: &str) -> Option<LinkMethod> {
        match text {
            "through-board" => Some(LinkMethod::ThroughBoard),
            "direct" => Some(LinkMethod::Direct),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            LinkMethod::ThroughBoard => "through-board",
            LinkMethod::Direct => "direct",
        }
    }
}

/// A seating `[data] exclude` leaves out, and the line it stood on.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExcludedSeating {
    /// The entry of `[data] exclude` that names it.
    pub entry: String,
    pub phase: String,
    pub site: String,
    pub rep: u32,
    pub line: Option<usize>,
}

/// `[report] ensemble`: where it is, and how the experiment file names it. Not checked
/// to exist: a report whose ensemble has not been run says so.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleFolder {
    /// Resolved against the experiment file's folder.
    pub dir: PathBuf,
    /// As written in the experiment file.
    pub reference: String,
}

/// One `[[sweep]]`, checked: every pool site has training seatings, every size leaves a
/// site to score.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPlan {
    pub id: String,
    pub method: SweepMethod,
    /// Pool sites in file (or dataset) order: a subset lists its sites in this order.
    pub pool: Vec<String>,
    /// Ascending, distinct.
    pub sizes: Vec<usize>,
    /// Per size: every subset when there are at most this many, else a seeded sample.
    pub max_subsets: usize,
    pub training: Selection,
    pub evaluation: Selection,
}

/// A phase and which of its reps a stage uses, and in a dataset of several robots whose.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    pub phase: String,
    pub reps: Reps,
    /// An index into `Dataset::robots`; `None`: every seating (a one-robot dataset).
    pub robot: Option<u16>,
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
        // The robot and rep before the phase's text: the cheaper tests first.
        self.robot.is_none_or(|r| r == seating.robot) && self.reps.contains(seating.rep) && seating.phase == self.phase
    }

    /// The sites where `seatings` has a seating this selection selects.
    pub fn sites_in<'a>(&self, seatings: &'a [Seating]) -> std::collections::HashSet<&'a str> {
        seatings.iter().filter(|s| self.selects(s)).map(|s| s.site.as_str()).collect()
    }

    /// The same selection of one robot's seatings.
    pub fn of_robot(&self, robot: Option<u16>) -> Selection {
        Selection { robot, ..self.clone() }
    }
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VariantPlan {
    pub id: String,
    pub label: String,
    /// Whose seatings it trains on and is scored with, in a dataset of several robots.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// Training sites in listed order (an annealing variant trains on its base's sites).
    pub sites: Vec<String>,
    pub method: MethodPlan,
}

/// A variant's method with its options: each method's own parameter type.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MethodPlan {
    ThreePoint,
    Combinatorial(CombinatorialParameters),
    /// Refines the registration of the variant `base`.
    Annealing {
        base: String,
        parameters: AnnealingParameters,
    },
    Clustering(ClusteringParameters),
    LeastSquares,
    /// The registration of the variant `base` plus a residual field over its training sites.
    ResidualField {
        base: String,
    },
}

impl MethodPlan {
    pub fn method(&self) -> Method {
        match self {
            MethodPlan::ThreePoint => Method::ThreePoint,
            MethodPlan::Combinatorial(_) => Method::Combinatorial,
            MethodPlan::Annealing { .. } => Method::Annealing,
            MethodPlan::Clustering(_) => Method::Clustering,
            MethodPlan::LeastSquares => Method::LeastSquares,
            MethodPlan::ResidualField { .. } => Method::ResidualField,
        }
    }

    pub fn name(&self) -> &'static str {
        self.method().as_str()
    }

    /// The variant this one refines, if any.
    pub fn base(&self) -> Option<&str> {
        match self {
            MethodPlan::Annealing { base, .. } | MethodPlan::ResidualField { base } => Some(base),
            _ => None,
        }
    }

    /// True when the variant is one R to N transform (what a controller takes): not a
    /// clustering variant (one per kernel), not a residual field (a transform plus a field).
    pub fn single_transform(&self) -> bool {
        !matches!(self, MethodPlan::Clustering(_) | MethodPlan::ResidualField { .. })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportFormat {
    Html,
    Pdf,
}

impl Plan {
    /// The seatings beyond `outlier_mad` robust SDs from their site's other reps (after the
    /// exclusions), read when asked for: a run warns of them and its advice names them; an
    /// ensemble member reads neither.
    pub fn outliers(&self) -> Vec<crate::data::outliers::OutlierSeating> {
        crate::data::outliers::outlier_seatings(&self.dataset, self.outlier_mad)
    }

    /// The files outside the dataset that the study reads, each as (its path on disk, its
    /// name in `manifest.json`): the published numbers, the ensemble's summary the first
    /// screen quotes, and both ensembles' members the eq. (8) readings compare.
    pub fn side_inputs(&self) -> Vec<(PathBuf, String)> {
        let in_folder = |f: &EnsembleFolder, name: &str| (f.dir.join(name), format!("{}/{name}", f.reference.trim_end_matches('/')));
        let mut out: Vec<(PathBuf, String)> = self.published.iter().zip(&self.published_ref).map(|(p, r)| (p.clone(), r.clone())).collect();
        out.extend(self.ensemble.iter().map(|f| in_folder(f, "summary.json")));
        if let (Some(own), Some(other)) = (&self.ensemble, &self.ensemble_cost_training) {
            out.extend([own, other].map(|f| in_folder(f, "members.csv")));
        }
        out
    }

    /// `variant`'s robot as an index into `Dataset::robots` (`None` in a one-robot dataset).
    pub fn robot_of(&self, variant: &VariantPlan) -> Option<u16> {
        variant.robot.as_deref().and_then(|r| self.dataset.robot_index(r))
    }

    /// The seatings that train `variant` (its robot's, at its training sites, registration selection).
    pub fn training_seatings<'a>(&'a self, variant: &'a VariantPlan) -> impl Iterator<Item = &'a Seating> + 'a {
        let selection = self.registration.of_robot(self.robot_of(variant));
        self.dataset.seatings.iter().filter(move |s| selection.selects(s) && variant.sites.iter().any(|id| *id == s.site))
    }

    /// Every scored seating (evaluation selection), every robot's, in file order.
    pub fn scored_seatings(&self) -> impl Iterator<Item = &Seating> + '_ {
        self.dataset.seatings.iter().filter(move |s| self.evaluation.selects(s))
    }

    /// The seatings that score `variant`: its robot's, evaluation selection, file order.
    pub fn scored_seatings_of<'a>(&'a self, variant: &'a VariantPlan) -> impl Iterator<Item = &'a Seating> + 'a {
        let selection = self.evaluation.of_robot(self.robot_of(variant));
        self.dataset.seatings.iter().filter(move |s| selection.selects(s))
    }

    /// The base frame name of `robot` (`[cell.frames] robots`, default `<robot>_base`).
    pub fn robot_frame(&self, robot: &str) -> String {
        self.robot_frames.get(robot).cloned().unwrap_or_else(|| format!("{robot}_base"))
    }

    pub fn variant(&self, id: &str) -> Option<&VariantPlan> {
        self.variants.iter().find(|v| v.id == id)
    }

    pub fn peg_trials(&self) -> Option<impl Iterator<Item = &PegTrial> + '_> {
        self.dataset.peg_trials.as_ref().map(|t| t.iter().map(|(trial, _)| trial))
    }
}
