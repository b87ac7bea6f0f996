//! The report: a pure function from a [`ReportModel`] to one self-contained HTML page
//! (inline CSS and SVG, prints to A4) and the figures as SVG files. The caller writes
//! the files; [`print_pdf`] turns the page into a PDF with a headless Chromium.

mod cells;
mod conclusions;
mod eq8_readings;
mod error;
mod error_summary;
mod evidence;
#[cfg(test)]
pub(crate) mod example;
mod figures;
mod first_screen;
mod glossary;
mod like_for_like;
mod links;
pub mod model;
mod pdf;
mod sweeps;
mod template;
mod validate;
mod view;

pub use error::ReportError;
pub use figures::Figure;
pub use model::ReportModel;
pub use pdf::{find_chromium, print_pdf};

/// The rendered page and the figures it embeds (also written out as files).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RenderedReport {
    pub index_html: String,
    pub figures: Vec<Figure>,
}

/// Renders the report. Same model, same bytes: nothing depends on time or randomness.
pub fn render(model: &ReportModel) -> Result<RenderedReport, ReportError> {
    validate::validate(model)?;
    let view = view::build(model);
    let first_screen = first_screen::build(model);
    let evidence = evidence::build(model);
    let sweeps = sweeps::build(model);
    let sections = template::Sections { eq8: eq8_readings::build(model), links: links::build(model) };
    // The figures are drawn while the rest becomes template values: neither reads the other.
    let (figures, context) =
        rayon::join(|| figures::render_figures(model), || template::Context::of(model, &view, &first_screen, &evidence, sweeps.as_ref(), &sections));
    let figures = figures?;
    let index_html = glossary::link_and_append(&template::render_index(context?, &figures)?);
    Ok(RenderedReport { index_html, figures: figures.into_vec() })
}

#[cfg(test)]
mod tests;
