//! Plain inputs of the tables: per-variant scored seatings and peg-in-hole counts.

use super::error::TablesError;
use crate::registration::ScoredSeating;

/// One variant's scored seatings, in experiment order, as the tables read them: a view
/// of the evaluation's rows under the variant's id and label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariantErrors<'a> {
    pub id: &'a str,
    pub label: &'a str,
    pub seatings: &'a [ScoredSeating],
}

impl<'a> VariantErrors<'a> {
    pub fn new(id: &'a str, label: &'a str, seatings: &'a [ScoredSeating]) -> Self {
        VariantErrors { id, label, seatings }
    }

    /// The translation errors e (mm), one per seating.
    pub fn errors(&self) -> Vec<f64> {
        self.seatings.iter().map(|s| s.e_mm).collect()
    }

    /// The distance of each seating's site from the origin of N (mm).
    pub fn distances(&self) -> Vec<f64> {
        self.seatings.iter().map(|s| s.distance_mm).collect()
    }
}

/// One variant's peg-in-hole validation counts (Section V).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PegCounts {
    pub variant: String,
    pub trials: usize,
    pub successes: usize,
}

/// `1 - confidence`, the significance level; rejects confidences outside (0, 1).
pub(crate) fn alpha(confidence: f64) -> Result<f64, TablesError> {
    if confidence > 0.0 && confidence < 1.0 { Ok(1.0 - confidence) } else { Err(TablesError::BadConfidence(confidence)) }
}

/// A star: the p-value exists and is below alpha.
pub(crate) fn is_significant(p: Option<f64>, alpha: f64) -> bool {
    p.is_some_and(|p| p < alpha)
}

/// Rejects variants without errors.
pub(crate) fn check_errors(v: &VariantErrors) -> Result<(), TablesError> {
    if v.seatings.is_empty() {
        return Err(TablesError::NoErrors(v.id.to_string()));
    }
    Ok(())
}

/// Scored seatings of one variant with the given errors and distances, for the tables'
/// tests.
#[cfg(test)]
pub(crate) fn seatings(variant: &str, errors: &[f64], distances: &[f64]) -> Vec<ScoredSeating> {
    assert_eq!(errors.len(), distances.len(), "one distance per error");
    errors
        .iter()
        .zip(distances)
        .enumerate()
        .map(|(i, (&e_mm, &distance_mm))| ScoredSeating {
            variant: variant.into(),
            site: format!("S{:02}", i + 1).into(),
            rep: 1,
            phase: "verification".into(),
            e_mm,
            distance_mm,
            mapped_mm: [distance_mm + e_mm, 0.0, 0.0],
            truth_mm: [distance_mm, 0.0, 0.0],
        })
        .collect()
}
