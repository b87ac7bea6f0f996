//! The report's figures as standalone SVG (plotters' SVG backend; text is left to the
//! viewer's fonts, so no font is needed to draw). Each figure is drawn only when the model
//! holds what it shows.

mod clusters;
mod error_distance;
mod error_map;
mod error_range;
mod layout;
mod ps_error;
pub(super) mod style;
mod sureness;
mod tre;

use serde::Serialize;

use super::error::ReportError;
use super::error_summary::{ErrorSummary, errors_of};
use super::model::{ReportModel, VariantInfo};

#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Figure {
    pub file_name: String,
    pub svg: String,
    pub caption: String,
}

/// The figures by their place in the report.
#[derive(Debug, Clone, Default, Serialize)]
pub struct FigureSet {
    pub layout: Option<Figure>,
    pub clusters: Vec<Figure>,
    pub error_distance: Option<Figure>,
    pub error_range: Option<Figure>,
    pub error_map: Option<Figure>,
    pub ps_error: Option<Figure>,
    pub forest: Option<Figure>,
    pub heldout: Option<Figure>,
    /// "How many points, and which?"
    pub sweeps: super::sweeps::SweepFigures,
    /// Predicted against observed error per site.
    pub tre: Option<Figure>,
}

impl FigureSet {
    /// In report order.
    pub fn into_vec(self) -> Vec<Figure> {
        let mut all = Vec::new();
        all.extend(self.layout);
        all.extend(self.clusters);
        all.extend(self.error_distance);
        all.extend(self.error_range);
        all.extend(self.error_map);
        all.extend(self.ps_error);
        all.extend(self.forest);
        all.extend(self.heldout);
        all.extend(self.sweeps.into_vec());
        all.extend(self.tre);
        all
    }
}

pub(super) fn figure(file_name: &str, caption: String, svg: style::Drawn<String>) -> Result<Figure, ReportError> {
    svg.map(|svg| Figure { file_name: file_name.to_string(), svg, caption })
        .map_err(|e| ReportError::Figure { figure: file_name.to_string(), message: e.to_string() })
}

/// Which mean ranks the variants for the error maps: on one's own data (no published
/// numbers) the held-out mean, the figure to act on; beside the paper, Table II's.
fn ranking(model: &ReportModel) -> Option<&crate::tables::like_for_like::LikeForLike> {
    model.like_for_like.as_ref().filter(|_| model.published.is_none())
}

/// The variant to show first and the one with the highest mean error (first in experiment
/// order on ties), held-out where `ranking` says so. The first is the one "What to use"
/// recommends when there is a recommendation (one story per number), else the lowest.
fn best_and_worst(model: &ReportModel) -> Option<(&VariantInfo, &VariantInfo, bool)> {
    let mean_of = |v: &VariantInfo| match ranking(model) {
        Some(l) => l.variants.iter().find(|h| h.variant == v.id).and_then(|h| h.mean_mm),
        None => ErrorSummary::of(&errors_of(model, &v.id)).map(|s| s.mean),
    };
    let means: Vec<(&VariantInfo, f64)> = model.variants.iter().filter_map(|v| mean_of(v).map(|m| (v, m))).collect();
    let lowest = means.iter().fold(None::<(&VariantInfo, f64)>, |acc, &(v, m)| match acc {
        Some((_, best)) if best <= m => acc,
        _ => Some((v, m)),
    })?;
    let chosen = model
        .advice
        .as_ref()
        .and_then(|a| a.choice.as_ref())
        .filter(|_| ranking(model).is_some())
        .and_then(|c| model.variants.iter().find(|v| v.id == c.variant));
    let worst = means.iter().fold(None::<(&VariantInfo, f64)>, |acc, &(v, m)| match acc {
        Some((_, worst)) if worst >= m => acc,
        _ => Some((v, m)),
    })?;
    let best = chosen.unwrap_or(lowest.0);
    (best.id != worst.0.id).then_some((best, worst.0, chosen.is_some()))
}

pub fn render_figures(model: &ReportModel) -> Result<FigureSet, ReportError> {
    let mut set = FigureSet::default();
    if !model.sites.is_empty() {
        set.layout = Some(figure(
            "fig1-layout.svg",
            format!(
                "Fig. 1. Location of the {} sites in N. Rings mark the training sites of each variant; concentric rings \
                 mark sites shared by several training sets. Plain dots are test sites only. The arrows are the axes of N at its origin.",
                model.sites.len()
            ),
            layout::draw(model),
        )?);
    }
    for (i, v) in model.variants.iter().filter(|v| !v.clusters.is_empty()).enumerate() {
        set.clusters.push(figure(
            &format!("fig4-clusters-{}.svg", i + 1),
            format!(
                "Fig. 4. The {} clusters of {}: members by cluster (marker and colour), each kernel as a star at the \
                 cluster's centroid in N; dashed lines join members to their kernel.",
                v.clusters.len(),
                v.label
            ),
            clusters::draw(model, v),
        )?);
    }
    if !model.errors.is_empty() {
        set.error_distance = Some(figure(
            "fig5-error-distance.svg",
            "Fig. 5. Registration error as a function of distance from the origin of N, every scored seating, \
             one panel per variant on one shared scale (the other variants' seatings in grey behind), each with \
             its least-squares trend line and slope, the line stopped where it would fall below zero error."
                .to_string(),
            error_distance::draw(model),
        )?);
        set.error_range = Some(figure(
            "fig6-error-range.svg",
            "Fig. 6. Range of registration errors per variant, in Table II's row order: the bar runs from the minimum to the maximum error, \
             the diamond marks the mean and the bold tick the median; the raw errors are shown below each bar and their number n after it."
                .to_string(),
            error_range::draw(model),
        )?);
    }
    if let Some((best, worst, recommended)) = best_and_worst(model) {
        let first = match (recommended, ranking(model).is_some()) {
            (true, _) => format!("the variant “What to use” recommends ({})", best.label),
            (false, true) => format!("the variant with the lowest held-out mean error, scored where it did not train ({})", best.label),
            (false, false) => format!("the variant with the lowest mean error ({})", best.label),
        };
        let measure = if ranking(model).is_some() { "held-out mean error" } else { "mean error" };
        set.error_map = Some(figure(
            "error-maps.svg",
            format!(
                "Error maps. Mean translation error per site (over reps) for {first} and the variant with the highest {measure} ({}), \
                 on one shared scale: larger and darker is worse; thick rings are training sites.",
                worst.label
            ),
            error_map::draw(model, best, worst, if recommended { "recommended" } else { "best" }),
        )?);
    }
    if let Some(rows) = model.table3.as_ref().filter(|rows| !rows.is_empty()) {
        set.ps_error = Some(figure(
            "fig8-ps-error.svg",
            "Fig. 8. Success fraction m/n of each variant's peg-in-hole trials against its mean (left) and \
             maximum (right) translation error: the values Section V's Pearson r is computed from, with that r and p \
             above each panel and the least-squares line it summarises (dashed). Table III's PS is the one-sided lower \
             confidence bound on this fraction. Markers name the variants as in Figs. 5 and 6."
                .to_string(),
            ps_error::draw(model, rows),
        )?);
    }
    if model.uncertainty.as_ref().is_some_and(|u| !u.rows.is_empty()) {
        set.forest = Some(figure(
            "uncertainty-forest.svg",
            format!(
                "Mean translation error per variant with its site-bootstrap interval (thick) and the interval that treats every \
                 seating as independent (thin, below){}.",
                if model.published.is_some() { "; a cross marks the paper's mean" } else { "" }
            ),
            sureness::forest(model),
        )?);
    }
    if model.heldout.as_ref().is_some_and(|h| !h.rows.is_empty()) {
        set.heldout = Some(figure(
            "heldout.svg",
            "Mean translation error per variant in-sample (every scored seating, as Table II) and held out (each training site \
             scored by a refit without it; the sites not trained on where the method cannot refit)."
                .to_string(),
            sureness::heldout(model),
        )?);
    }
    set.sweeps = super::sweeps::render_figures(model)?;
    if let Some(table) = model.tre.as_ref().filter(|t| !t.rows.is_empty()) {
        set.tre = Some(figure(
            "tre-predicted-observed.svg",
            "Predicted against observed error. Each point is one variant at one scored site: the RMS error eq. (46) \
             predicts from the training layout and the seatings' repeatability (x), against the RMS error observed there (y). \
             On the solid diagonal localisation noise explains the error; far above it systematic error (robot, plate or sites) dominates."
                .to_string(),
            tre::draw(model, table),
        )?);
    }
    Ok(set)
}
