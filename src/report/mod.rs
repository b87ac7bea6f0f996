//! The report: a pure function from a [`ReportModel`] to one self-contained HTML page
//! (inline CSS and SVG, prints to A4) and the figures as SVG files. The caller writes
//! the files; [`print_pdf`] turns the page into a PDF with a headless Chromium.

mod conclusions;
mod error;
mod error_summary;
mod evidence;
#[cfg(test)]
mod example;
mod figures;
mod first_screen;
mod like_for_like;
pub mod model;
mod pdf;
mod sweeps;
mod template;
mod validate;
mod view;

pub use conclusions::{Conclusion, Conclusions, Verdict, judge, unsourced_numbers};
pub use error::ReportError;
pub use figures::Figure;
pub use model::ReportModel;
pub use pdf::{find_chromium, print_pdf};

/// The rendered page and the figures it embeds (also written out as files).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RenderedReport {
    pub index_html: String,
    pub figures: Vec<Figure>,
    /// The verdicts the page shows (`tables/conclusions.json`).
    pub conclusions: Conclusions,
}

/// Renders the report. Same model, same bytes: nothing depends on time or randomness.
pub fn render(model: &ReportModel) -> Result<RenderedReport, ReportError> {
    validate::validate(model)?;
    let conclusions = conclusions::judge(model);
    let view = view::build(model, &conclusions);
    let first_screen = first_screen::build(model, &conclusions);
    let evidence = evidence::build(model);
    let sweeps = sweeps::build(model);
    let figures = figures::render_figures(model)?;
    let index_html = template::render_index(model, &view, &first_screen, &evidence, sweeps.as_ref(), &figures)?;
    Ok(RenderedReport { index_html, figures: figures.into_vec(), conclusions })
}

#[cfg(test)]
mod tests;
