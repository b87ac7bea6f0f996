//! Fig. 8: each variant's success fraction m/n in the peg-in-hole trials against its
//! mean error (left) and its maximum error (right): the values Section V's Pearson r is
//! computed from, with that r and p on each panel and the least-squares line it
//! summarises. A variant keeps the marker and colour it has in Figs. 5 and 6.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::error_distance::{clip_line, trend};
use super::style::*;
use crate::format::{fixed_or_na, p_equals_at};
use crate::report::model::ReportModel;
use crate::tables::Table3Row;

/// A panel: the error it plots, how to read it from a row, and Section V's r and p for it.
type Panel = (&'static str, fn(&Table3Row) -> f64, Option<f64>, Option<f64>);

pub fn draw(model: &ReportModel, rows: &[Table3Row]) -> Drawn<String> {
    let alpha = 1.0 - model.experiment.confidence;
    // The variant's place in the experiment, which picks its marker in every figure.
    let index = |row: &Table3Row| model.variants.iter().position(|v| v.id == row.variant).unwrap_or(model.variants.len());
    let y_min = rows.iter().map(|r| r.success_fraction).fold(1.0, f64::min);
    let y_range = (y_min - 0.06).clamp(0.0, 0.9)..1.03;
    let (r_max, p_max, r_mean, p_mean) =
        model.section5.as_ref().map_or((None, None, None, None), |s| (s.r_max_error, s.p_max_error, s.r_mean_error, s.p_mean_error));
    let panels: [Panel; 2] = [("mean error", |r| r.mean_mm, r_mean, p_mean), ("maximum error", |r| r.max_mm, r_max, p_max)];
    canvas(860, 420, |root| {
        let (plots, key) = root.split_horizontally(650);
        let (left, right) = plots.split_horizontally(325);
        for ((name, error, r, p), area) in panels.iter().zip([left, right]) {
            let points: Vec<(f64, f64)> = rows.iter().map(|row| (error(row), row.success_fraction)).collect();
            let x_max = points.iter().map(|p| p.0).fold(0.0, f64::max);
            let x_range = 0.0..(x_max * 1.12).max(0.1);
            let mut chart = ChartBuilder::on(&area)
                .margin(8)
                .caption(format!("{name}: r = {}, p {}", fixed_or_na(*r, 3), p_equals_at(*p, alpha)), (FONT, 13, FontStyle::Bold))
                .x_label_area_size(38)
                .y_label_area_size(50)
                .build_cartesian_2d(x_range.clone(), y_range.clone())?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .bold_line_style(LIGHT_GREY)
                .x_labels(6)
                .y_label_formatter(&|v: &f64| format!("{v:.1}"))
                .x_desc(format!("{name} e (mm)"))
                .y_desc("success fraction m/n")
                .label_style((FONT, 11))
                .axis_desc_style((FONT, 12))
                .draw()?;
            // Over the errors measured, inside the frame.
            let x_span = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
            let line = trend(&points).and_then(|(a, b)| clip_line(a, b, x_span, (y_range.start, y_range.end)));
            if let Some((from, to)) = line {
                chart.draw_series(std::iter::once(DashedPathElement::new(vec![from, to], 6, 4, GREY.stroke_width(1))))?;
            }
            chart.draw_series(rows.iter().zip(&points).map(|(row, &at)| {
                let i = index(row);
                let (shape, filled) = shape(i);
                marker(shape, at, 5, colour(i), filled)
            }))?;
        }
        let mut entries: Vec<LegendEntry> = rows
            .iter()
            .map(|row| {
                let i = index(row);
                let (shape, filled) = shape(i);
                LegendEntry {
                    glyph: Glyph::Marker { shape, colour: colour(i), filled, size: 5 },
                    text: format!("{}: {}/{}", row.label, row.successes, row.trials),
                }
            })
            .collect();
        entries.push(LegendEntry { glyph: Glyph::Line { colour: GREY, dash: Some((6, 4)) }, text: "least-squares line".into() });
        legend(&key.margin(30, 0, 0, 0), "Variant: m/n", &entries)
    })
}
