//! Pure statistical tests with scipy.stats reference semantics (SPEC §5). No I/O.
//!
//! Degenerate but valid input (zero variance, constant samples, too few points for a
//! p-value) gives results whose values are `None` with a `reason`; input no test can
//! use (empty, non-finite, mismatched) is a [`StatsError`].

pub mod clopper_pearson;
pub mod conover;
pub mod descriptive;
pub mod distributions;
pub mod error;
pub mod kolmogorov_distribution;
pub mod ks;
pub mod levene;
pub mod pearson;
pub mod ttest;

#[cfg(test)]
pub(crate) mod reference;

pub use clopper_pearson::{ps_display, ps_lower_bound};
pub use conover::{conover_bernoulli, conover_test, ConoverResult, DiscreteNull};
pub use descriptive::{summarize, Summary};
pub use error::StatsError;
pub use ks::{ks_2samp, KsMethod, KsResult};
pub use levene::{levene_median, LeveneResult};
pub use pearson::{pearson, PearsonResult};
pub use ttest::{ttest_ind, TTestKind, TTestResult};
