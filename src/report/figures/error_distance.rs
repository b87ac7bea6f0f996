//! Fig. 5: translation error against the distance from the origin of N as small
//! multiples, one panel per variant on one shared scale, each with its least-squares
//! trend line (clipped where it would go below zero error).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::*;
use crate::report::error_summary::seatings_of;
use crate::report::model::ReportModel;

/// Least-squares line `e = a + b d`; `None` when the distances do not vary.
pub fn trend(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    if sxx <= f64::EPSILON * n * mean_x.abs().max(1.0) {
        return None;
    }
    let slope = sxy / sxx;
    Some((mean_y - slope * mean_x, slope))
}

/// The part of the line `y = a + b x` over `x` that stays inside `y`, as its two end
/// points; `None` when no part of it does. Fig. 5 clips at zero error (an error is
/// never negative), Fig. 8 at its plot's frame.
pub fn clip_line(a: f64, b: f64, x: (f64, f64), y: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (lo, hi) = if b == 0.0 {
        (y.0 <= a && a <= y.1).then_some(x)?
    } else {
        // Where the line meets each bound of y (infinite for an unbounded side).
        let (at_low, at_high) = ((y.0 - a) / b, (y.1 - a) / b);
        (x.0.max(at_low.min(at_high)), x.1.min(at_low.max(at_high)))
    };
    (lo <= hi).then_some(((lo, a + b * lo), (hi, a + b * hi)))
}

/// Panels per row of the small multiples.
const COLUMNS: usize = 4;

pub fn draw(model: &ReportModel) -> Drawn<String> {
    let series: Vec<(String, Vec<(f64, f64)>)> = model
        .variants
        .iter()
        .map(|v| {
            let points = seatings_of(model, &v.id).map(|r| (r.distance_mm, r.e_mm)).collect();
            (v.label.clone(), points)
        })
        .collect();
    let all: Vec<(f64, f64)> = series.iter().flat_map(|(_, p)| p.iter().copied()).collect();
    let x_max = all.iter().map(|p| p.0).fold(0.0, f64::max);
    let y_max = all.iter().map(|p| p.1).fold(0.0, f64::max);
    let x_range = 0.0..(x_max * 1.04).max(1.0);
    let y_range = 0.0..(y_max * 1.08).max(0.1);
    // One panel per variant and one for the key, on one shared scale.
    let cells = series.len() + 1;
    let rows = cells.div_ceil(COLUMNS).max(1);
    let (panel_w, panel_h) = (206u32, 215u32);
    let (left, bottom) = (22u32, 24u32);
    let width = left + panel_w * COLUMNS as u32 + 10;
    let height = panel_h * rows as u32 + bottom;
    canvas(width, height, |root| {
        let (body, x_title) = root.split_vertically(height - bottom);
        let (y_title, grid) = body.split_horizontally(left);
        x_title.draw(&Text::new(
            "distance from the origin of N (mm)",
            ((left + panel_w * COLUMNS as u32 / 2) as i32, 10),
            text_style(13, HPos::Center, VPos::Center),
        ))?;
        y_title.draw(&Text::new(
            "translation error e (mm)",
            (9, ((height - bottom) / 2) as i32),
            text_style(13, HPos::Center, VPos::Center).transform(FontTransform::Rotate270),
        ))?;
        let panels = grid.split_evenly((rows, COLUMNS));
        for (i, ((label, points), panel)) in series.iter().zip(&panels).enumerate() {
            let fit = trend(points);
            let mut chart = ChartBuilder::on(panel)
                .margin(5)
                .caption(label, (FONT, 13, FontStyle::Bold))
                .x_label_area_size(22)
                .y_label_area_size(32)
                .build_cartesian_2d(x_range.clone(), y_range.clone())?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .bold_line_style(LIGHT_GREY)
                .x_labels(5)
                .y_labels(6)
                .x_label_formatter(&|v: &f64| format!("{v:.0}"))
                .y_label_formatter(&|v: &f64| format!("{v:.1}"))
                .label_style((FONT, 10))
                .draw()?;
            // Every other variant's seatings behind, for comparison across panels.
            chart.draw_series(
                series
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .flat_map(|(_, (_, p))| p.iter())
                    .map(|&p| Circle::new(p, 1, RGBColor(200, 200, 200).filled())),
            )?;
            let (shape, filled) = shape(i);
            chart.draw_series(points.iter().map(|&p| marker(shape, p, 2, colour(i), filled)))?;
            let lo_hi = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
            if let Some((from, to)) = fit.and_then(|(a, b)| clip_line(a, b, lo_hi, (0.0, f64::INFINITY))) {
                chart.draw_series(std::iter::once(PathElement::new(vec![from, to], BLACK.stroke_width(2))))?;
            }
            let slope = fit.map_or("trend n/a".to_string(), |(_, b)| format!("trend {:+.2} mm/m", b * 1000.0));
            chart.draw_series(std::iter::once(
                EmptyElement::at((x_range.start, y_range.end)) + Text::new(slope, (6, 5), text_style(11, HPos::Left, VPos::Top)),
            ))?;
        }
        if let Some(key) = panels.get(series.len()) {
            let key = key.margin(24, 0, 12, 0);
            legend(
                &key,
                "In each panel",
                &[
                    LegendEntry {
                        glyph: Glyph::Marker { shape: Shape::Circle, colour: colour(0), filled: true, size: 2 },
                        text: "one seating of the variant named above".into(),
                    },
                    LegendEntry {
                        glyph: Glyph::Marker { shape: Shape::Circle, colour: RGBColor(200, 200, 200), filled: true, size: 2 },
                        text: "the other variants' seatings".into(),
                    },
                    LegendEntry { glyph: Glyph::Line { colour: BLACK, dash: None }, text: "least-squares trend, clipped at e = 0".into() },
                ],
            )?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trend_of_an_exact_line() {
        let (a, b) = trend(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12);
        assert!(trend(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
        assert!(trend(&[(1.0, 1.0)]).is_none());
    }

    #[test]
    fn trend_lines_stop_at_zero_error() {
        let zero_up = (0.0, f64::INFINITY);
        // e = -1 + d over 0..4 crosses zero at d = 1.
        assert_eq!(clip_line(-1.0, 1.0, (0.0, 4.0), zero_up), Some(((1.0, 0.0), (4.0, 3.0))));
        // e = 2 - d over 0..4 reaches zero at d = 2.
        assert_eq!(clip_line(2.0, -1.0, (0.0, 4.0), zero_up), Some(((0.0, 2.0), (2.0, 0.0))));
        assert_eq!(clip_line(1.0, 0.5, (0.0, 2.0), zero_up), Some(((0.0, 1.0), (2.0, 2.0))));
        assert_eq!(clip_line(-1.0, -1.0, (0.0, 2.0), zero_up), None);
        // A frame on both sides; flat lines inside and outside it.
        assert_eq!(clip_line(0.0, 1.0, (-5.0, 5.0), (-1.0, 2.0)), Some(((-1.0, -1.0), (2.0, 2.0))));
        assert_eq!(clip_line(0.5, 0.0, (0.0, 1.0), (0.0, 1.0)), Some(((0.0, 0.5), (1.0, 0.5))));
        assert_eq!(clip_line(1.5, 0.0, (0.0, 1.0), (0.0, 1.0)), None);
    }
}
