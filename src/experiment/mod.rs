//! The experiment file (`docs/formats.md`): parsed as written (`schema`), then resolved into a
//! checked `Plan` (`resolve`), as flags are parsed into low- then high-level arguments.

pub mod draft;
pub mod error;
pub mod plan;
pub mod resolve;
pub mod schema;

pub use error::ExperimentError;
pub use plan::{EnsembleFolder, LinkMethod, LinkPlan, LinkSweepPlan, MethodPlan, Plan, ReportFormat, Reps, Selection, SweepPlan, VariantPlan};
pub use resolve::{
    DEFAULT_BOOTSTRAP_RESAMPLES, DEFAULT_MIN_EFFECT_MM, DEFAULT_OUTLIER_MAD, ExperimentSource, PlanOptions, load_plan, load_plan_with, read_experiment,
};
