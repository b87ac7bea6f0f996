//! The paper's tables from plain inputs (`docs/methods.md`, `docs/outputs.md`): Table I (error vs distance),
//! Table II (pairwise distribution, variance and mean tests), Table III (peg-in-hole
//! PS), Section V (PS vs error), each as serde structs with the JSON field names of `docs/outputs.md`
//! and as CSV; plus the reader of `published.toml` and the paper self-check.

pub mod agreement;
pub mod csv;
pub mod error;
pub mod heldout;
pub mod inputs;
pub mod paired;
pub mod paper_check;
pub mod published;
pub mod section5;
pub mod table1;
pub mod table2;
pub mod table3;
pub mod uncertainty;
pub mod tre;

pub use error::TablesError;
pub use inputs::{PegCounts, VariantErrors};
pub use paper_check::{paper_check, Check, CheckValue, PaperCheck};
pub use published::{parse_published, read_published, Published};
pub use section5::{section5, Section5};
pub use table1::{table1, Table1, Table1Row};
pub use table2::{table2, Table2, Table2Row};
pub use table3::{table3, Table3, Table3Row};
