//! The report's cell vocabulary: a table as headers and cells, each cell's text already
//! formatted, and the variant labels the tables show. Every section builds its tables from
//! these; the template only lays them out.

use serde::Serialize;

use super::model::ReportModel;

#[derive(Debug, Serialize)]
pub struct Table {
    /// The table's HTML id after "tab-".
    pub id: std::borrow::Cow<'static, str>,
    pub headers: Vec<Header>,
    pub rows: Vec<Vec<Cell>>,
    pub notes: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct Header {
    pub text: String,
    pub title: Option<String>,
    /// Right-aligned over a numeric column.
    pub numeric: bool,
}

#[derive(Debug, Default, Serialize)]
pub struct Cell {
    pub text: String,
    pub star: bool,
    pub title: Option<String>,
    /// Footnote mark of the reason a value is missing.
    pub note: Option<String>,
    pub numeric: bool,
    pub class: Option<&'static str>,
    pub paper: Option<PaperValue>,
}

#[derive(Debug, Serialize)]
pub struct PaperValue {
    pub text: String,
    pub star: bool,
    pub difference: Option<String>,
}

pub fn header(text: &str) -> Header {
    Header { text: text.to_string(), title: None, numeric: false }
}

pub fn header_titled(text: &str, title: &str) -> Header {
    Header { text: text.to_string(), title: Some(title.to_string()), numeric: false }
}

/// Marks the headers over columns whose first row holds numbers.
pub fn align_headers(mut table: Table) -> Table {
    if let Some(first) = table.rows.first() {
        for (header, cell) in table.headers.iter_mut().zip(first) {
            header.numeric = cell.numeric;
        }
    }
    table
}

pub fn text_cell(text: impl Into<String>) -> Cell {
    Cell { text: text.into(), ..Cell::default() }
}

pub fn number_cell(text: String, star: bool) -> Cell {
    Cell { text, star, numeric: true, ..Cell::default() }
}

/// The label the tables show for variant `id` (the id itself when unknown).
pub fn label_of(model: &ReportModel, id: &str) -> String {
    model.variants.iter().find(|v| v.id == id).map_or_else(|| id.to_string(), |v| v.label.clone())
}
