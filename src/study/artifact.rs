//! What each node produces; cached as JSON between runs.

use serde::{Deserialize, Serialize};

use crate::registration::Fitted;
use crate::tables::{PaperCheck, Section5, Table1, Table2, Table3};

/// The error of one scored seating under one variant (a row of `errors.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoredSeating {
    pub variant: String,
    pub site: String,
    pub rep: u32,
    pub phase: String,
    pub e_mm: f64,
    pub distance_mm: f64,
    pub mapped_mm: [f64; 3],
    pub truth_mm: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Artifact {
    Registration(Box<Fitted>),
    Errors(Vec<ScoredSeating>),
    Table1(Table1),
    Table2(Table2),
    Table3(Table3),
    Section5(Section5),
    PaperCheck(PaperCheck),
    Report(crate::report::RenderedReport),
}
