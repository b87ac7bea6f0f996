//! What each node produces; cached as JSON between runs.

use serde::{Deserialize, Serialize};

use crate::registration::{Fitted, ScoredSeating};
use crate::tables::agreement::Agreement;
use crate::tables::heldout::Heldout;
use crate::tables::paired::Paired;
use crate::tables::uncertainty::Uncertainty;
use crate::tables::{PaperCheck, Section5, Table1, Table2, Table3};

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
    /// Table III and Section V on the capture model's own outcomes.
    Table3Model(Table3),
    Section5Model(Section5),
    Agreement(Agreement),
    Uncertainty(Uncertainty),
    Paired(Paired),
    Loso(LosoScores),
    Heldout(Heldout),
    LikeForLike(crate::tables::like_for_like::LikeForLike),
    Tre(crate::tables::tre::TreTable),
    Sweep(Box<crate::tables::sweep::Sweep>),
    /// The fits judged upside down (usually none).
    Orientation(Vec<crate::registration::orientation::FlippedFit>),
    Conclusions(crate::tables::conclusions::Conclusions),
    Advice(Box<crate::tables::advice::Advice>),
    Eq8Readings(crate::tables::eq8_readings::Eq8Readings),
    /// One `[[link]]`.
    Link(Box<crate::tables::links::Link>),
    /// Every link with its comparisons and readings (`tables/links.json`).
    Links(Box<crate::tables::links::LinkTable>),
}

/// The refit scores at every training site, or why the method cannot refit without one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LosoScores {
    pub variant: String,
    pub scores: Result<Vec<crate::registration::ScoredSeating>, String>,
}
