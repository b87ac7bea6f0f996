//! Fig. 4: a clustering variant's training sites grouped by cluster, each cluster's
//! kernel as a star, members joined to their kernel.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::*;
use crate::format::fixed;
use crate::report::model::{ReportModel, VariantInfo};

pub fn draw(model: &ReportModel, variant: &VariantInfo) -> Drawn<String> {
    let position = |id: &str| model.sites.iter().find(|s| s.id == id).map(|s| (s.position_n[0], s.position_n[1]));
    let all = model.sites.iter().map(|s| (s.position_n[0], s.position_n[1]));
    let kernels = variant.clusters.iter().map(|k| (k.center_n[0], k.center_n[1]));
    let points: Vec<(f64, f64)> = all.chain(kernels).collect();
    let x_range =
        padded_range(points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min), points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max), 0.1, 50.0);
    let y_range =
        padded_range(points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min), points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max), 0.12, 50.0);
    let plot_height = (560.0 * (y_range.end - y_range.start) / (x_range.end - x_range.start)).clamp(220.0, 720.0);
    canvas(860, (plot_height as u32 + 80).max(330), |root| {
        let (plot, key) = root.split_horizontally(640);
        let mut chart = breadboard_chart(&plot, x_range, y_range)?;
        chart.draw_series(model.sites.iter().map(|s| EmptyElement::at((s.position_n[0], s.position_n[1])) + Circle::new((0, 0), 3, GREY.stroke_width(1))))?;
        let mut entries =
            vec![LegendEntry { glyph: Glyph::Marker { shape: Shape::Circle, colour: GREY, filled: false, size: 3 }, text: "other site".to_string() }];
        for (k, kernel) in variant.clusters.iter().enumerate() {
            let centre = (kernel.center_n[0], kernel.center_n[1]);
            let (shape, filled) = shape(k + 1);
            for member in kernel.members.iter().filter_map(|m| position(m).map(|p| (m, p))) {
                chart.draw_series(std::iter::once(DashedPathElement::new(vec![member.1, centre], 5, 4, colour(k).stroke_width(1))))?;
                chart.draw_series(std::iter::once(marker(shape, member.1, 5, colour(k), filled)))?;
                chart.draw_series(std::iter::once(EmptyElement::at(member.1) + Text::new(member.0.clone(), (8, 6), text_style(11, HPos::Left, VPos::Top))))?;
            }
            chart.draw_series(std::iter::once(marker(Shape::Star, centre, 9, BLACK, true)))?;
            chart.draw_series(std::iter::once(marker(Shape::Star, centre, 7, colour(k), true)))?;
            entries.push(LegendEntry {
                glyph: Glyph::Marker { shape, colour: colour(k), filled, size: 5 },
                text: format!("cluster {} members: {}", k + 1, kernel.members.join(", ")),
            });
            entries.push(LegendEntry {
                glyph: Glyph::Marker { shape: Shape::Star, colour: colour(k), filled: true, size: 7 },
                text: format!("kernel {} at ({}, {}) mm", k + 1, fixed(centre.0, 1), fixed(centre.1, 1)),
            });
        }
        legend(&key, "Clusters", &entries)
    })
}
