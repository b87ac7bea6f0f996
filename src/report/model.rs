//! The data the report is rendered from. The pipeline fills it in; `render` reads nothing
//! else. Plain types only, so it can be written out as JSON and read back for re-rendering:
//! the tables' rows, the scored seatings and the paper's numbers are the very types the
//! study writes to `tables/*.json` and `errors.csv`.

use serde::{Deserialize, Serialize};

use crate::formats::ensemble_summary::EnsembleSummary;
use crate::registration::fitted::ResidualFieldDetails;
use crate::registration::orientation::FlippedGroup;
use crate::registration::{Method, ScoredSeating};
use crate::tables::advice::Advice;
use crate::tables::agreement::Agreement;
use crate::tables::conclusions::Conclusions;
use crate::tables::heldout::Heldout;
use crate::tables::like_for_like::LikeForLike;
use crate::tables::paired::Paired;
use crate::tables::sweep::{Sweep, SweepSummary};
use crate::tables::tre::TreTable;
use crate::tables::uncertainty::Uncertainty;
use crate::tables::{PaperCheck, Published, Section5, Table1Row, Table2Row, Table3Row};

/// Everything one report shows (`docs/outputs.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportModel {
    pub experiment: ExperimentInfo,
    pub dataset: DatasetInfo,
    /// Every site of the dataset, in dataset order.
    pub sites: Vec<SiteInfo>,
    /// Variants in experiment order.
    pub variants: Vec<VariantInfo>,
    /// Every scored seating, variant by variant in experiment order.
    pub errors: Vec<ScoredSeating>,
    /// Table I rows in experiment order.
    pub table1: Vec<Table1Row>,
    /// Table II rows in `table2_order`.
    pub table2: Vec<Table2Row>,
    /// Table III rows in table order; `None` when the experiment has no peg trials.
    pub table3: Option<Vec<Table3Row>>,
    /// Section V correlations; `None` when the experiment has no peg trials.
    pub section5: Option<Section5>,
    /// The paper's numbers, when the experiment names a `published` file.
    pub published: Option<Published>,
    /// The paper's numbers recomputed from themselves; shown with `published`.
    pub paper_check: Option<PaperCheck>,
    /// Table III fields that came from the paper rather than from the run.
    #[serde(default)]
    pub table3_inputs: Vec<String>,
    /// Table III and Section V on the capture model's own outcomes (simulated datasets
    /// whose outcomes were reconstructed).
    #[serde(default)]
    pub table3_model: Option<Vec<Table3Row>>,
    #[serde(default)]
    pub section5_model: Option<Section5>,
    /// This run against the paper, when the paper's numbers are given.
    #[serde(default)]
    pub agreement: Option<Agreement>,
    #[serde(default)]
    pub uncertainty: Option<Uncertainty>,
    #[serde(default)]
    pub paired: Option<Paired>,
    #[serde(default)]
    pub heldout: Option<Heldout>,
    /// Held-out scores of every pair of variants on their common sites.
    #[serde(default)]
    pub like_for_like: Option<LikeForLike>,
    /// Predicted versus observed error and the rigid-body check (`tables/tre.json`).
    #[serde(default)]
    pub tre: Option<TreTable>,
    /// The fields of the residual-field variants, experiment order.
    #[serde(default)]
    pub residual_fields: Vec<ResidualFieldInfo>,
    /// The `[[sweep]]` results, in file order.
    #[serde(default)]
    pub sweeps: Vec<SweepInfo>,
    /// Fits judged upside down, grouped by likely mistake: the box at the top.
    #[serde(default)]
    pub flipped: Vec<FlippedGroup>,
    /// The ensemble the experiment names (`[report] ensemble`), for the first screen.
    #[serde(default)]
    pub ensemble: Option<EnsembleInfo>,
    /// The verdicts (`tables/conclusions.json`).
    pub conclusions: Conclusions,
    /// What to use and what the error ratios say (`tables/advice.json`); `None` when the
    /// run has no like-for-like or TRE table.
    #[serde(default)]
    pub advice: Option<Advice>,
    /// Which reading of eq. (8) the two ensembles favour (`tables/eq8_readings.json`);
    /// `None` without `[report] ensemble_cost_training`.
    #[serde(default)]
    pub eq8_readings: Option<crate::tables::eq8_readings::Eq8Readings>,
    /// Robot-to-robot links (`tables/links.json`); `None` without `[[link]]`.
    #[serde(default)]
    pub links: Option<crate::tables::links::LinkTable>,
}

/// An ensemble of this experiment, as the experiment file names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleInfo {
    /// The folder, as the report names it.
    pub folder: String,
    /// Its `summary.json`; `None` when the folder has none that can be read.
    pub summary: Option<EnsembleSummary>,
    /// Without a summary: the command that writes the folder.
    pub command: Option<String>,
}

/// One sweep as the report shows it: its summary (`tables/sweep-<id>.json`) and each
/// fit's size, pattern diagonal and held-out mean (the figures' dots).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    pub summary: SweepSummary,
    pub points: Vec<SweepPoint>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    pub size: u32,
    pub diagonal_mm: f64,
    pub mean_mm: f64,
}

impl SweepInfo {
    pub fn of(sweep: &Sweep) -> SweepInfo {
        let r = &sweep.rows;
        // Ill-conditioned fits are rows, not results: the figures show what the statistics use.
        let points = (0..r.len())
            .filter(|&i| !r.ill_conditioned.get(i).copied().unwrap_or(false))
            .map(|i| SweepPoint { size: r.size[i], diagonal_mm: r.diagonal_mm[i], mean_mm: r.mean_mm[i] })
            .collect();
        SweepInfo { summary: sweep.summary.clone(), points }
    }
}

/// One residual-field variant's field, as `registrations.json` carries it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualFieldInfo {
    pub variant: String,
    pub details: ResidualFieldDetails,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentInfo {
    pub id: String,
    pub title: String,
    pub seed: u64,
    pub confidence: f64,
    /// The experiment file as given on the command line (relative path as text).
    pub experiment_file: String,
    pub regpipe_version: String,
}

impl ReportModel {
    /// The variant is scored only at sites it trained on: its scores are all in-sample.
    pub fn scored_only_where_trained(&self, variant: &str) -> bool {
        let Some(v) = self.variants.iter().find(|v| v.id == variant) else { return false };
        let mut scored = self.errors.iter().filter(|e| e.variant == variant).peekable();
        scored.peek().is_some() && scored.all(|e| v.training_sites.iter().any(|id| *id == e.site))
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetInfo {
    /// "measured" | "simulated" | "reconstructed"
    pub source: String,
    pub description: String,
    pub notes: Vec<String>,
    pub generator: Option<GeneratorInfo>,
    /// Provenance of the peg trials when it differs from that of the seatings.
    pub peg_trials_source: Option<String>,
    pub site_count: usize,
    pub seating_count: usize,
    /// Seatings of the training selection (`[registration]`) and of the scored one
    /// (`[evaluation]`): what the tables' n count.
    #[serde(default)]
    pub training_seating_count: usize,
    #[serde(default)]
    pub scored_seating_count: usize,
    pub trial_count: usize,
    /// `[data] exclude`: each seating left out, in words.
    #[serde(default)]
    pub excluded: Vec<String>,
    /// Free text about the robot and the cell.
    pub setup: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeneratorInfo {
    pub command: String,
    pub input: String,
    pub seed: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiteInfo {
    pub id: String,
    /// Position in N, mm.
    pub position_n: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantInfo {
    pub id: String,
    pub label: String,
    pub method: Method,
    /// The refined variant of an annealing variant.
    pub base: Option<String>,
    pub training_sites: Vec<String>,
    /// Kernels of a clustering variant (empty otherwise).
    pub clusters: Vec<ClusterKernel>,
    /// The fitted transform mapping R to N, row-major; `None` for clustering.
    pub matrix: Option<[[f64; 4]; 4]>,
    pub translation_mm: Option<[f64; 3]>,
    /// Roll, pitch, yaw (Euler ZYX) in radians.
    pub rpy_rad: Option<[f64; 3]>,
    /// Free text lines: skipped triples, orthogonality defect, annealing costs, ...
    pub notes: Vec<String>,
    /// An annealing variant's distance from the least-squares fit of the same seatings
    /// (translation at their centroid, mm).
    #[serde(default)]
    pub from_least_squares_mm: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusterKernel {
    pub center_n: [f64; 3],
    pub members: Vec<String>,
    pub matrix: [[f64; 4]; 4],
}
