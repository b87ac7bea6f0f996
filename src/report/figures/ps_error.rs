//! Fig. 8: the probability of a successful insertion (PS, Table III) against each
//! variant's mean and maximum translation error; a line joins a variant's two points.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::*;
use crate::report::format::{fixed_or_na, p_equals};
use crate::report::model::ReportModel;
use crate::tables::Table3Row;

pub fn draw(model: &ReportModel, rows: &[Table3Row]) -> Drawn<String> {
    let x_max = rows
        .iter()
        .map(|r| r.max_mm.max(r.mean_mm))
        .fold(0.0, f64::max);
    let y_min = rows.iter().map(|r| r.ps).fold(1.0, f64::min);
    let y_range = (y_min - 0.08).clamp(0.0, 0.9)..1.02;
    let (r_max, p_max, r_mean, p_mean) = model
        .section5
        .as_ref()
        .map_or((None, None, None, None), |s| {
            (s.r_max_error, s.p_max_error, s.r_mean_error, s.p_mean_error)
        });
    canvas(860, 500, |root| {
        let body = titled(
            root,
            "Fig. 8. Probability of a successful insertion against translation error",
        )?;
        let (plot, key) = body.split_horizontally(640);
        let mut chart = ChartBuilder::on(&plot)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..(x_max * 1.1).max(0.1), y_range)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(LIGHT_GREY)
            .x_desc("translation error (mm)")
            .y_desc("PS (lower bound of the success probability)")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()?;
        for row in rows {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(row.mean_mm, row.ps), (row.max_mm, row.ps)],
                GREY.stroke_width(1),
            )))?;
        }
        chart.draw_series(
            rows.iter()
                .map(|r| marker(Shape::Circle, (r.mean_mm, r.ps), 5, colour(0), true)),
        )?;
        chart.draw_series(
            rows.iter()
                .map(|r| marker(Shape::TriangleUp, (r.max_mm, r.ps), 5, colour(1), false)),
        )?;
        // Number the variants at their points; the legend names them.
        for (i, row) in rows.iter().enumerate() {
            let stacked = rows[..i]
                .iter()
                .filter(|r| (r.ps - row.ps).abs() < 0.015)
                .count() as i32;
            for x in [row.mean_mm, row.max_mm] {
                chart.draw_series(std::iter::once(
                    EmptyElement::at((x, row.ps))
                        + Text::new(
                            (i + 1).to_string(),
                            (6, -8 - 12 * stacked),
                            text_style(11, HPos::Left, VPos::Bottom),
                        ),
                ))?;
            }
        }
        let mut entries = vec![
            LegendEntry {
                glyph: Glyph::Marker {
                    shape: Shape::Circle,
                    colour: colour(0),
                    filled: true,
                    size: 5,
                },
                text: format!(
                    "mean error; with m/n: r = {}, p {}",
                    fixed_or_na(r_mean, 3),
                    p_equals(p_mean)
                ),
            },
            LegendEntry {
                glyph: Glyph::Marker {
                    shape: Shape::TriangleUp,
                    colour: colour(1),
                    filled: false,
                    size: 5,
                },
                text: format!(
                    "max error; with m/n: r = {}, p {}",
                    fixed_or_na(r_max, 3),
                    p_equals(p_max)
                ),
            },
        ];
        entries.extend(rows.iter().enumerate().map(|(i, r)| LegendEntry {
            glyph: Glyph::Line {
                colour: GREY,
                dash: None,
            },
            text: format!("{} {} (PS {})", i + 1, r.label, r.ps_display),
        }));
        legend(&key, "Series and variants", &entries)
    })
}
