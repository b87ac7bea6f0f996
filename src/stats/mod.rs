//! Pure statistical tests with scipy.stats reference semantics. No I/O.
//!
//! Degenerate but valid input (zero variance, constant samples, too few points for a
//! p-value) gives results whose values are `None` with a `reason`; input no test can
//! use (empty, non-finite, mismatched) is a [`StatsError`].

pub mod bootstrap;
pub mod clopper_pearson;
pub mod conover;
pub mod descriptive;
pub mod distributions;
mod erf;
pub mod error;
pub mod holm;
pub mod intervals;
pub mod kolmogorov_distribution;
pub mod ks;
pub mod levene;
pub mod paired;
pub mod pearson;
pub mod ttest;
pub mod wilcoxon;

#[cfg(test)]
pub(crate) mod reference;

pub use bootstrap::{quantile_linear, site_bootstrap, PercentileInterval, SampleStatistics, SiteBootstrap, SiteSums};
pub use clopper_pearson::{clopper_pearson_interval, ps_display, ps_lower_bound};
pub use conover::{conover_bernoulli, conover_test, ConoverResult, DiscreteNull};
pub use descriptive::{summarize, Summary};
pub use error::StatsError;
pub use holm::holm;
pub use intervals::{fisher_z_interval, pearson_power, t_interval_mean};
pub use ks::{ks_2samp, KsMethod, KsResult};
pub use levene::{levene_median, LeveneResult};
pub use paired::{ttest_rel, PairedTTestResult};
pub use pearson::{pearson, PearsonResult};
pub use ttest::{ttest_ind, TTestKind, TTestResult};
pub use wilcoxon::{wilcoxon, WilcoxonMethod, WilcoxonResult};
