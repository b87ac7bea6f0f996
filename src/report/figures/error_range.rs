//! Fig. 6: per variant, the range of its errors as a bar from min to max with the mean
//! and the median marked, and the raw errors beside the bar. Variants are rows so their
//! labels read horizontally, in Table II's row order (one order per table and figure);
//! each keeps its experiment-order colour.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::*;
use crate::report::error_summary::{ErrorSummary, errors_of};
use crate::report::model::ReportModel;

pub fn draw(model: &ReportModel) -> Drawn<String> {
    let rows: Vec<(usize, String, Vec<f64>)> = table2_order(model)
        .into_iter()
        .filter_map(|id| model.variants.iter().position(|v| v.id == id))
        .map(|k| (k, model.variants[k].label.clone(), errors_of(model, &model.variants[k].id)))
        .collect();
    let count = rows.len().max(1);
    let x_max = rows.iter().flat_map(|(_, _, e)| e.iter().copied()).fold(0.0, f64::max);
    let height = 100 + 62 * count as u32;
    canvas(860, height, |root| {
        let (plot, key) = root.split_horizontally(680);
        let mut chart = ChartBuilder::on(&plot)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(130)
            .build_cartesian_2d(0.0..(x_max * 1.12).max(0.1), -0.5..(count as f64 - 0.5))?;
        let labels: Vec<String> = rows.iter().map(|(_, l, _)| l.clone()).collect();
        // Row i sits at y = count - 1 - i so the first variant is on top.
        let label_at = move |y: &f64| {
            let row = count as f64 - 1.0 - y;
            if (row - row.round()).abs() < 1e-6 && row >= -0.5 { labels.get(row.round() as usize).cloned().unwrap_or_default() } else { String::new() }
        };
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(LIGHT_GREY)
            .disable_y_mesh()
            .y_labels(count + 1)
            .y_label_formatter(&label_at)
            .x_desc("translation error e (mm)")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()?;
        for (i, &(k, _, ref errors)) in rows.iter().enumerate() {
            let Some(summary) = ErrorSummary::of(errors) else {
                continue;
            };
            let y = (count - 1 - i) as f64;
            chart.draw_series(std::iter::once(Rectangle::new([(summary.min, y + 0.06), (summary.max, y + 0.26)], colour(k).mix(0.35).filled())))?;
            chart.draw_series(std::iter::once(Rectangle::new([(summary.min, y + 0.06), (summary.max, y + 0.26)], BLACK.stroke_width(1))))?;
            chart.draw_series(std::iter::once(PathElement::new(vec![(summary.median, y - 0.02), (summary.median, y + 0.34)], BLACK.stroke_width(3))))?;
            chart.draw_series(std::iter::once(marker(Shape::Diamond, (summary.mean, y + 0.16), 5, BLACK, true)))?;
            chart.draw_series(std::iter::once(marker(Shape::Diamond, (summary.mean, y + 0.16), 3, WHITE, true)))?;
            // Raw errors in a band below the bar, spread by rank so none hide behind another.
            let mut sorted: Vec<f64> = errors.clone();
            sorted.sort_by(f64::total_cmp);
            chart.draw_series(sorted.iter().enumerate().map(|(k, &e)| {
                let jitter = 0.07 * ((k % 4) as f64 - 1.5);
                marker(Shape::Circle, (e, y - 0.2 + jitter), 2, colour(k), false)
            }))?;
            // Clear of the bar's end and its outline.
            chart.draw_series(std::iter::once(
                EmptyElement::at((summary.max, y + 0.16)) + Text::new(format!("n = {}", summary.n), (7, 0), text_style(11, HPos::Left, VPos::Center)),
            ))?;
        }
        let entries = vec![
            LegendEntry { glyph: Glyph::Bar { fill: RGBColor(170, 170, 170) }, text: "range: min to max".into() },
            LegendEntry { glyph: Glyph::Marker { shape: Shape::Diamond, colour: BLACK, filled: false, size: 4 }, text: "mean".into() },
            LegendEntry { glyph: Glyph::Tick, text: "median".into() },
            LegendEntry { glyph: Glyph::Marker { shape: Shape::Circle, colour: GREY, filled: false, size: 2 }, text: "raw errors (below the bar)".into() },
        ];
        legend(&key, "Marks", &entries)
    })
}

/// Table II's variants in its row order, then any variant it does not list in experiment order.
fn table2_order(model: &ReportModel) -> Vec<&str> {
    let mut ids: Vec<&str> = model.table2.iter().map(|r| r.variant.as_str()).collect();
    ids.extend(model.variants.iter().map(|v| v.id.as_str()).filter(|id| !model.table2.iter().any(|r| r.variant == *id)));
    ids
}
