//! Fig. 5: translation error against the distance from the origin of N, one series per
//! variant with its least-squares trend line.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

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

pub fn draw(model: &ReportModel) -> Drawn<String> {
    let series: Vec<(String, Vec<(f64, f64)>)> = model
        .variants
        .iter()
        .map(|v| {
            let points = seatings_of(model, &v.id)
                .map(|r| (r.distance_mm, r.e_mm))
                .collect();
            (v.label.clone(), points)
        })
        .collect();
    let all = series.iter().flat_map(|(_, p)| p.iter());
    let x_max = all.clone().map(|p| p.0).fold(0.0, f64::max);
    let y_max = all.map(|p| p.1).fold(0.0, f64::max);
    canvas(860, 500, |root| {
        let body = titled(
            root,
            "Fig. 5. Translation error against distance from the origin of N",
        )?;
        let (plot, key) = body.split_horizontally(640);
        let mut chart = ChartBuilder::on(&plot)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..(x_max * 1.04).max(1.0), 0.0..(y_max * 1.06).max(0.1))?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(LIGHT_GREY)
            .x_label_formatter(&|v: &f64| format!("{v:.0}"))
            .x_desc("distance from the origin of N (mm)")
            .y_desc("translation error e (mm)")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()?;
        let mut entries = Vec::new();
        for (i, (label, points)) in series.iter().enumerate() {
            let (shape, filled) = shape(i);
            chart.draw_series(
                points
                    .iter()
                    .map(|&p| marker(shape, p, 3, colour(i), filled)),
            )?;
            let fit = trend(points);
            if let Some((a, b)) = fit {
                let (lo, hi) = points
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        (lo.min(p.0), hi.max(p.0))
                    });
                let line = vec![(lo, a + b * lo), (hi, a + b * hi)];
                let style = colour(i).stroke_width(2);
                match dash(i) {
                    None => chart.draw_series(std::iter::once(PathElement::new(line, style)))?,
                    Some((on, off)) => chart.draw_series(std::iter::once(
                        DashedPathElement::new(line, on, off, style),
                    ))?,
                };
            }
            let slope = fit.map_or(String::new(), |(_, b)| {
                format!(" (trend {:+.2} mm/m)", b * 1000.0)
            });
            entries.push(LegendEntry {
                glyph: Glyph::MarkerLine {
                    shape,
                    colour: colour(i),
                    filled,
                    dash: dash(i),
                },
                text: format!("{label}{slope}"),
            });
        }
        legend(&key, "Variant (least-squares trend)", &entries)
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
}
