//! The data the report is rendered from. The pipeline fills it in; `render` reads nothing
//! else. Plain types only, so it can be written out as JSON and read back for re-rendering.

use serde::{Deserialize, Serialize};

/// Everything one report shows (SPEC §7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportModel {
    pub experiment: ExperimentInfo,
    pub dataset: DatasetInfo,
    /// Every site of the dataset, in dataset order.
    pub sites: Vec<SiteInfo>,
    /// Variants in experiment order.
    pub variants: Vec<VariantInfo>,
    /// Scored seatings, one entry per variant.
    pub errors: Vec<VariantErrors>,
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
    pub trial_count: usize,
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
    /// three-point | combinatorial | annealing | clustering | least-squares
    pub method: String,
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
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusterKernel {
    pub center_n: [f64; 3],
    pub members: Vec<String>,
    pub matrix: [[f64; 4]; 4],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantErrors {
    pub variant: String,
    pub rows: Vec<ErrorRow>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorRow {
    pub site: String,
    pub rep: u32,
    pub e_mm: f64,
    pub distance_mm: f64,
    pub mapped_n: Option<[f64; 3]>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Row {
    pub variant: String,
    pub label: String,
    pub n: usize,
    pub r: Option<f64>,
    pub p: Option<f64>,
    pub significant: bool,
    /// Why `r` or `p` is missing.
    pub reason: Option<String>,
}

/// One Table II row; the comparison fields are `None` on the first row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2Row {
    pub variant: String,
    pub label: String,
    pub n: usize,
    pub mean_mm: f64,
    pub variance_mm2: Option<f64>,
    pub ks_statistic: Option<f64>,
    pub ks_p: Option<f64>,
    pub ks_significant: bool,
    pub levene_statistic: Option<f64>,
    pub levene_p: Option<f64>,
    pub variance_significant: bool,
    /// "student" | "welch"
    pub t_test: Option<String>,
    pub t_statistic: Option<f64>,
    pub t_p: Option<f64>,
    pub mean_significant: bool,
    /// Why a comparison is missing on a row that is not the first.
    pub reason: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table3Row {
    pub variant: String,
    pub label: String,
    pub trials: usize,
    pub successes: usize,
    pub mean_mm: f64,
    pub max_mm: f64,
    /// Unrounded lower confidence bound (eq. 18).
    pub ps: f64,
    /// Rounded up to 3 decimals, as the paper prints it.
    pub ps_display: String,
    pub conover_p: Option<f64>,
    pub significant: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Section5 {
    pub r_max_error: Option<f64>,
    pub p_max_error: Option<f64>,
    pub r_mean_error: Option<f64>,
    pub p_mean_error: Option<f64>,
    pub reason: Option<String>,
}

/// The paper's numbers (`published.toml`), rows keyed by the paper's labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Published {
    pub confidence: f64,
    pub table1: Vec<PublishedTable1Row>,
    pub table2: Vec<PublishedTable2Row>,
    pub table3: Vec<PublishedTable3Row>,
    pub section5: Option<PublishedSection5>,
    pub checks: Vec<PaperCheck>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PublishedTable1Row {
    pub label: String,
    pub r: f64,
    pub p: f64,
    pub significant: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PublishedTable2Row {
    pub label: String,
    /// `None` on the first row (the paper prints "-").
    pub ks_p: Option<f64>,
    pub ks_significant: bool,
    pub mean_mm: f64,
    pub mean_significant: bool,
    pub variance_mm2: f64,
    pub variance_significant: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PublishedTable3Row {
    pub label: String,
    pub mean_mm: f64,
    pub max_mm: f64,
    pub ps: f64,
    pub significant: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PublishedSection5 {
    pub r_max_error: f64,
    pub p_max_error: f64,
    pub r_mean_error: f64,
    pub p_mean_error: f64,
}

/// One number the reproduction is checked against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperCheck {
    pub name: String,
    pub published: String,
    pub computed: String,
    pub ok: bool,
}
