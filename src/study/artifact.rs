//! What each node produces; cached as JSON between runs.

use serde::{Deserialize, Serialize};

use crate::registration::{Fitted, ScoredSeating};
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
    Tre(crate::tables::tre::TreTable),
}
