//! Pure statistical tests with scipy.stats reference semantics. No I/O.
//!
//! Degenerate but valid input (zero variance, constant samples, too few points for a
//! p-value) gives results whose values are `None` with a `reason`; input no test can
//! use (empty, non-finite, mismatched) is a [`StatsError`].

pub mod bootstrap;
pub mod clopper_pearson;
pub mod conover;
pub mod dependent_correlations;
pub mod descriptive;
pub mod distributions;
mod erf;
pub mod error;
pub mod holm;
pub mod intervals;
pub mod kolmogorov_distribution;
pub mod ks;
pub mod levene;
mod memo;
pub mod paired;
pub mod pearson;
pub mod spearman;
pub mod tost;
pub mod ttest;
pub mod wilcoxon;

#[cfg(test)]
pub(crate) mod reference;

pub use bootstrap::{PercentileInterval, SampleStatistics, SiteBootstrap, SiteSums, quantile_linear, site_bootstrap};
pub use clopper_pearson::{clopper_pearson_interval, ps_display, ps_lower_bound};
pub use conover::{ConoverResult, DiscreteNull, conover_bernoulli, conover_test};
pub use dependent_correlations::{DependentCorrelations, MrrPower, meng_rosenthal_rubin, mrr_power};
pub use descriptive::{Summary, summarize};
pub use error::StatsError;
pub use holm::{holm, holm_levels};
pub use intervals::{fisher_z_interval, pearson_power, t_interval_mean, t_prediction_interval};
pub use ks::{KsMethod, KsResult, ks_2samp};
pub use levene::{LeveneResult, levene_median};
pub use paired::{PairedTTestResult, t_interval, ttest_rel};
pub use pearson::{PearsonResult, pearson};
pub use spearman::spearman;
pub use tost::{TostResult, tost_paired};
pub use ttest::{TTestKind, TTestResult, ttest_ind};
pub use wilcoxon::{WilcoxonMethod, WilcoxonResult, wilcoxon};
