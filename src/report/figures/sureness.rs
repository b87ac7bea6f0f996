//! How sure the numbers are, drawn: a forest plot of each variant's mean error with its
//! site-bootstrap interval (the iid interval beneath, the paper's mean marked), and each
//! variant's in-sample mean against its held-out mean. Variants are rows, first on top.

use plotters::prelude::*;

use super::style::*;
use crate::report::model::ReportModel;

/// One row of the forest plot.
struct ForestRow {
    label: String,
    mean: f64,
    site: [f64; 2],
    iid: Option<[f64; 2]>,
    paper: Option<f64>,
}

/// Row i of `count` sits at y = count - 1 - i; this labels the axis with the rows' names.
fn row_labels(labels: Vec<String>) -> impl Fn(&f64) -> String {
    let count = labels.len();
    move |y: &f64| {
        let row = count as f64 - 1.0 - y;
        if (row - row.round()).abs() < 1e-6 && row > -0.5 { labels.get(row.round() as usize).cloned().unwrap_or_default() } else { String::new() }
    }
}

/// One row per label (first on top) over a mean-error axis from 0 to a little past `x_max`.
fn rows_chart<'a, 'b>(plot: &'a Area<'b>, labels: Vec<String>, x_max: f64) -> Drawn<PlaneChart<'a, 'b>> {
    let count = labels.len().max(1);
    let mut chart = ChartBuilder::on(plot)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(150)
        .build_cartesian_2d(0.0..(x_max * 1.1).max(0.1), -0.5..(count as f64 - 0.5))?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(LIGHT_GREY)
        .disable_y_mesh()
        .y_labels(count + 1)
        .y_label_formatter(&row_labels(labels))
        .x_desc("mean translation error (mm)")
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .draw()?;
    Ok(chart)
}

pub fn forest(model: &ReportModel) -> Drawn<String> {
    let paper_mean = |label: &str| {
        let p = model.published.as_ref()?;
        p.table2.order.iter().position(|l| l == label).map(|i| p.table2.mean_mm[i])
    };
    let rows: Vec<ForestRow> = model
        .uncertainty
        .iter()
        .flat_map(|u| &u.rows)
        .map(|r| ForestRow { label: r.label.clone(), mean: r.mean_mm, site: r.mean_ci, iid: r.iid_mean_ci, paper: paper_mean(&r.label) })
        .collect();
    let count = rows.len().max(1);
    let hi = rows.iter().flat_map(|r| [r.site[1], r.paper.unwrap_or(0.0)]).fold(0.0, f64::max);
    canvas(860, 90 + 48 * count as u32, |root| {
        let (plot, key) = root.split_horizontally(680);
        let mut chart = rows_chart(&plot, rows.iter().map(|r| r.label.clone()).collect(), hi)?;
        for (i, r) in rows.iter().enumerate() {
            let y = (count - 1 - i) as f64;
            chart.draw_series(std::iter::once(PathElement::new(vec![(r.site[0], y + 0.08), (r.site[1], y + 0.08)], colour(0).stroke_width(4))))?;
            if let Some(iid) = r.iid {
                chart.draw_series(std::iter::once(PathElement::new(vec![(iid[0], y - 0.16), (iid[1], y - 0.16)], GREY.stroke_width(2))))?;
            }
            chart.draw_series(std::iter::once(marker(Shape::Circle, (r.mean, y + 0.08), 5, BLACK, true)))?;
            if let Some(p) = r.paper {
                chart.draw_series(std::iter::once(marker(Shape::Cross, (p, y + 0.08), 6, RGBColor(200, 30, 30), false)))?;
            }
        }
        let mut entries = vec![
            LegendEntry { glyph: Glyph::Marker { shape: Shape::Circle, colour: BLACK, filled: true, size: 4 }, text: "mean error, this run".into() },
            LegendEntry { glyph: Glyph::Line { colour: colour(0), dash: None }, text: "site-bootstrap interval".into() },
            LegendEntry { glyph: Glyph::Line { colour: GREY, dash: None }, text: "interval treating seatings as independent".into() },
        ];
        if rows.iter().any(|r| r.paper.is_some()) {
            entries.push(LegendEntry {
                glyph: Glyph::Marker { shape: Shape::Cross, colour: RGBColor(200, 30, 30), filled: false, size: 5 },
                text: "the paper's mean".into(),
            });
        }
        legend(&key, "Marks", &entries)
    })
}

pub fn heldout(model: &ReportModel) -> Drawn<String> {
    let rows: Vec<(String, f64, Option<f64>)> =
        model.heldout.iter().flat_map(|h| &h.rows).map(|r| (r.label.clone(), r.in_sample.mean_mm, r.loso.or(r.held_out_sites).map(|s| s.mean_mm))).collect();
    let count = rows.len().max(1);
    let hi = rows.iter().flat_map(|r| [r.1, r.2.unwrap_or(0.0)]).fold(0.0, f64::max);
    canvas(860, 90 + 44 * count as u32, |root| {
        let (plot, key) = root.split_horizontally(680);
        let mut chart = rows_chart(&plot, rows.iter().map(|r| r.0.clone()).collect(), hi)?;
        for (i, (_, inside, outside)) in rows.iter().enumerate() {
            let y = (count - 1 - i) as f64;
            if let Some(out) = outside {
                chart.draw_series(std::iter::once(PathElement::new(vec![(*inside, y), (*out, y)], GREY.stroke_width(2))))?;
                chart.draw_series(std::iter::once(marker(Shape::TriangleUp, (*out, y), 6, colour(1), true)))?;
            }
            chart.draw_series(std::iter::once(marker(Shape::Circle, (*inside, y), 5, colour(0), true)))?;
        }
        let entries = vec![
            LegendEntry {
                glyph: Glyph::Marker { shape: Shape::Circle, colour: colour(0), filled: true, size: 4 },
                text: "in-sample: every scored seating (Table II)".into(),
            },
            LegendEntry {
                glyph: Glyph::Marker { shape: Shape::TriangleUp, colour: colour(1), filled: true, size: 5 },
                text: "held out: leave-one-site-out refits, or the sites not trained on where the method cannot refit".into(),
            },
        ];
        legend(&key, "Marks", &entries)
    })
}
