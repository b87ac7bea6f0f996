//! Plain inputs of the tables: per-variant errors and peg-in-hole counts.

use super::error::TablesError;

/// One variant's scored seatings, in experiment order: translation errors e (mm) and
/// the distance of each seating's site from the origin of N (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct VariantErrors {
    pub id: String,
    pub label: String,
    pub errors: Vec<f64>,
    pub distances: Vec<f64>,
}

/// One variant's peg-in-hole validation counts (Section V).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PegCounts {
    pub variant: String,
    pub trials: usize,
    pub successes: usize,
}

/// `1 - confidence`, the significance level; rejects confidences outside (0, 1).
pub fn alpha(confidence: f64) -> Result<f64, TablesError> {
    if confidence > 0.0 && confidence < 1.0 {
        Ok(1.0 - confidence)
    } else {
        Err(TablesError::BadConfidence(confidence))
    }
}

/// A star: the p-value exists and is below alpha.
pub fn is_significant(p: Option<f64>, alpha: f64) -> bool {
    p.is_some_and(|p| p < alpha)
}

/// Rejects variants without errors.
pub fn check_errors(v: &VariantErrors) -> Result<(), TablesError> {
    if v.errors.is_empty() {
        return Err(TablesError::NoErrors(v.id.clone()));
    }
    Ok(())
}
