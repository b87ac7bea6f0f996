//! The paper's tables from plain inputs (`docs/methods.md`, `docs/outputs.md`): Table I (error vs distance),
//! Table II (pairwise distribution, variance and mean tests), Table III (peg-in-hole
//! PS), Section V (PS vs error), each as serde structs with the JSON field names of `docs/outputs.md`
//! and as CSV; plus the reader of `published.toml` and the paper self-check.

pub mod advice;
pub mod agreement;
pub mod conclusions;
pub mod contrasts;
pub mod csv;
pub mod ensemble_summary;
pub mod eq8_readings;
pub mod error;
pub mod frame;
pub mod heldout;
pub mod inputs;
pub mod like_for_like;
pub mod links;
pub mod paired;
pub mod paper_check;
pub mod published;
pub mod section5;
pub mod sweep;
pub mod table1;
pub mod table2;
pub mod table3;
pub mod tre;
pub mod uncertainty;

pub use error::TablesError;
pub use inputs::{PegCounts, VariantErrors};
pub use paper_check::{Check, CheckValue, PaperCheck, PaperConclusion4, paper_check};
pub use published::{Published, parse_published, read_published};
pub use section5::{Section5, section5};
pub use table1::{Table1, Table1Row, table1};
pub use table2::{Table2, Table2Row, table2};
pub use table3::{Table3, Table3Row, table3, table3_in_order};
