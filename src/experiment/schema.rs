//! The experiment file as written (`docs/formats.md`): serde structs that refuse unknown keys.
//! `resolve` turns this into a checked `Plan`.

use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    pub experiment: ExperimentSection,
    #[serde(default = "SelectionSection::registration")]
    pub registration: SelectionSection,
    #[serde(default = "SelectionSection::evaluation")]
    pub evaluation: SelectionSection,
    #[serde(default, rename = "variant")]
    pub variants: Vec<VariantSection>,
    #[serde(default)]
    pub annealing: AnnealingSection,
    #[serde(default)]
    pub combinatorial: CombinatorialSection,
    #[serde(default)]
    pub clustering: ClusteringSection,
    #[serde(default)]
    pub data: DataSection,
    #[serde(default)]
    pub statistics: StatisticsSection,
    #[serde(default)]
    pub validation: ValidationSection,
    #[serde(default)]
    pub report: ReportSection,
    #[serde(default)]
    pub cell: CellSection,
    #[serde(default)]
    pub uncertainty: UncertaintySection,
    #[serde(default, rename = "sweep")]
    pub sweeps: Vec<SweepSection>,
    #[serde(default)]
    pub check: CheckSection,
    #[serde(default, rename = "link")]
    pub links: Vec<LinkSection>,
}

/// `[[link]]`: one robot's base frame to another's, through the plate or directly.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSection {
    pub id: Spanned<String>,
    /// Variant ids: the registrations of the two robots.
    pub from: Spanned<String>,
    pub to: Spanned<String>,
    /// `"through-board"` or `"direct"`.
    pub method: Spanned<String>,
    /// The link's sweep over how many sites both robots train on.
    pub sweep: Option<LinkSweepSection>,
}

/// `[[link]] sweep = { ... }`: the link refitted on every subset of the sites both robots
/// train on, per size, and scored where neither fit trained.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSweepSection {
    pub pool: Option<Spanned<Vec<String>>>,
    /// Inclusive `[lo, hi]`.
    pub sizes: Option<Spanned<Vec<i64>>>,
    pub max_subsets: Option<Spanned<i64>>,
}

/// `[check]`: the tolerances of `regpipe diff --experiment` and `regpipe verify`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckSection {
    pub atol: Option<Spanned<f64>>,
    pub rtol: Option<Spanned<f64>>,
    /// How far a pose of `registrations.json` may move: translation (mm), rotation (mrad).
    pub pose_mm: Option<Spanned<f64>>,
    pub pose_mrad: Option<Spanned<f64>>,
    /// `"table.field" = { atol = ..., rtol = ... }`.
    #[serde(default)]
    pub fields: std::collections::BTreeMap<Spanned<String>, FieldCheckSection>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldCheckSection {
    pub atol: Option<Spanned<f64>>,
    pub rtol: Option<Spanned<f64>>,
}

/// `[[sweep]]`: one method fitted on every subset (or a seeded sample) of a site pool,
/// each subset scored only where it did not train (`docs/formats.md`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    pub id: Spanned<String>,
    pub method: Spanned<String>,
    /// Whose seatings (required when the dataset has several robots).
    pub robot: Option<Spanned<String>>,
    pub pool: Option<Spanned<Vec<String>>>,
    /// Inclusive `[lo, hi]`.
    pub sizes: Option<Spanned<Vec<i64>>>,
    pub sizes_list: Option<Spanned<Vec<i64>>>,
    pub max_subsets: Option<Spanned<i64>>,
    pub training: Option<SelectionSection>,
    pub evaluation: Option<SelectionSection>,
    /// combinatorial
    pub min_altitude_mm: Option<Spanned<f64>>,
    pub rotation_mean: Option<Spanned<String>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySection {
    /// Site-bootstrap resamples.
    pub resamples: Option<Spanned<i64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    pub id: Spanned<String>,
    pub title: String,
    pub dataset: Spanned<String>,
    pub seed: u64,
    #[serde(default = "default_confidence")]
    pub confidence: Spanned<f64>,
    pub published: Option<Spanned<String>>,
    #[serde(default)]
    pub description: Option<String>,
}

fn default_confidence() -> Spanned<f64> {
    Spanned::new(0..0, 0.95)
}

/// Which seatings a stage uses: a phase label and its reps.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelectionSection {
    pub phase: Spanned<String>,
    #[serde(default)]
    pub reps: Option<Spanned<RepsSpec>>,
}

impl SelectionSection {
    fn registration() -> Self {
        SelectionSection { phase: Spanned::new(0..0, "registration".into()), reps: None }
    }
    fn evaluation() -> Self {
        SelectionSection { phase: Spanned::new(0..0, "verification".into()), reps: None }
    }
}

/// `reps = "all"` or `reps = [1, 2, ...]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RepsSpec {
    Keyword(String),
    List(Vec<i64>),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantSection {
    pub id: Spanned<String>,
    pub label: Option<String>,
    pub method: Spanned<String>,
    /// Whose seatings it trains on and is scored with (required when the dataset has
    /// several robots; a refinement takes its base's).
    pub robot: Option<Spanned<String>>,
    pub sites: Option<Spanned<Vec<String>>>,
    pub base: Option<Spanned<String>>,
    /// clustering
    pub clusters: Option<Spanned<i64>>,
    pub restarts: Option<Spanned<i64>>,
    /// combinatorial
    pub min_altitude_mm: Option<Spanned<f64>>,
    pub rotation_mean: Option<Spanned<String>>,
    /// annealing overrides
    pub iterations: Option<Spanned<i64>>,
    pub cooling_c: Option<Spanned<f64>>,
    pub step_mm: Option<Spanned<f64>>,
    pub step_rad: Option<Spanned<f64>>,
    /// `"base"`, `"training"` or a list of site ids: any TOML value, so that a wrong
    /// one is refused naming the field.
    pub cost_sites: Option<Spanned<toml::Value>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnnealingSection {
    pub iterations: Option<Spanned<i64>>,
    pub cooling_c: Option<Spanned<f64>>,
    pub step_mm: Option<Spanned<f64>>,
    pub step_rad: Option<Spanned<f64>>,
    pub cost_sites: Option<Spanned<toml::Value>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CombinatorialSection {
    pub min_altitude_mm: Option<Spanned<f64>>,
    pub rotation_mean: Option<Spanned<String>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusteringSection {
    pub restarts: Option<Spanned<i64>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatisticsSection {
    pub table2_order: Option<Spanned<Vec<String>>>,
    /// The smallest difference in mean error (mm) that matters: an equivalence test at
    /// ±this shows a conclusion's effect is smaller.
    pub min_effect_mm: Option<Spanned<f64>>,
    /// A seating this many robust SDs from its site's other reps is named (default 5).
    pub outlier_mad: Option<Spanned<f64>>,
}

/// `[data]`: what of the dataset the study leaves out.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSection {
    /// Seatings to drop, as `"SITE/REP"` (every phase) or `"PHASE/SITE/REP"`.
    pub exclude: Option<Spanned<Vec<String>>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationSection {
    pub trials: Option<Spanned<String>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSection {
    pub formats: Option<Spanned<Vec<String>>>,
    /// The folder of an ensemble of this experiment (relative to the experiment file), whose
    /// `summary.json` the report's first screen quotes.
    pub ensemble: Option<Spanned<String>>,
    /// The folder of the same ensemble with `cost_sites = "training"` on the annealing
    /// variants: which reading of eq. (8) makes the paper's annealing results typical.
    pub ensemble_cost_training: Option<Spanned<String>>,
}

/// `[cell]`: the robot cell: the frames' names, as exported transforms name them, which
/// way the board faces the robot, and how far the unit check lets a scale stray from 1.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSection {
    pub frames: Option<FramesSection>,
    /// `"+z"` or `"-z"`: which way N's z axis points in R. Any TOML value, so that a
    /// number or a table is refused naming the field.
    pub board_up: Option<Spanned<toml::Value>>,
    /// How far from 1 the similarity scale of a training set may be (the unit check).
    pub scale_tolerance: Option<Spanned<f64>>,
}

/// `frames = { breadboard = "...", robot_base = "..." }`: frame names for `regpipe export`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FramesSection {
    pub breadboard: Option<Spanned<String>>,
    pub robot_base: Option<Spanned<String>>,
    /// Each robot's base frame, by robot id, for `regpipe export --link` (default `<robot>_base`).
    pub robots: Option<Spanned<std::collections::BTreeMap<String, String>>>,
}
