//! Fig. 1: the sites on the breadboard in N, each variant's training sites ringed (one
//! ring radius and marker per distinct training set, so shared sites show concentric
//! rings), and the origin and axes of N.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::*;
use crate::report::model::ReportModel;

/// Variants that train on the same sites share one ring: (labels, site ids).
pub fn training_groups(model: &ReportModel) -> Vec<(Vec<String>, Vec<String>)> {
    let mut groups: Vec<(Vec<String>, Vec<String>)> = Vec::new();
    for v in &model.variants {
        let mut sites = v.training_sites.clone();
        sites.sort();
        match groups.iter_mut().find(|(_, s)| *s == sites) {
            Some((labels, _)) => labels.push(v.label.clone()),
            None => groups.push((vec![v.label.clone()], sites)),
        }
    }
    groups
}

pub fn draw(model: &ReportModel) -> Drawn<String> {
    let xs = model.sites.iter().map(|s| s.position_n[0]).chain([0.0]);
    let ys = model.sites.iter().map(|s| s.position_n[1]).chain([0.0]);
    let (x_min, x_max) = (xs.clone().fold(f64::INFINITY, f64::min), xs.fold(f64::NEG_INFINITY, f64::max));
    let (y_min, y_max) = (ys.clone().fold(f64::INFINITY, f64::min), ys.fold(f64::NEG_INFINITY, f64::max));
    let x_range = padded_range(x_min, x_max, 0.1, 50.0);
    let y_range = padded_range(y_min, y_max, 0.12, 50.0);
    // Equal scales on both axes: the plot's height follows the pattern's aspect.
    let plot_width = 560.0;
    let plot_height = (plot_width * (y_range.end - y_range.start) / (x_range.end - x_range.start)).clamp(220.0, 720.0);
    let height = plot_height as u32 + 80;
    let groups = training_groups(model);
    canvas(860, height.max(330), |root| {
        let (plot, key) = root.split_horizontally(640);
        let mut chart = breadboard_chart(&plot, x_range.clone(), y_range.clone())?;

        // Axes of N at its origin.
        let arrow = 0.12 * (x_range.end - x_range.start);
        for (tip, name) in [((arrow, 0.0), "x"), ((0.0, arrow), "y")] {
            chart.draw_series(std::iter::once(PathElement::new(vec![(0.0, 0.0), tip], BLACK.stroke_width(2))))?;
            chart.draw_series(std::iter::once(marker(Shape::Diamond, tip, 2, BLACK, true)))?;
            chart.draw_series(std::iter::once(Text::new(name.to_string(), tip, text_style(13, HPos::Left, VPos::Bottom))))?;
        }
        // The frame's name sits outside the rings drawn around the origin's site.
        let clear = ring_radius(groups.len().saturating_sub(1)) + 4;
        chart.draw_series(std::iter::once(
            EmptyElement::at((0.0, 0.0)) + Text::new("N".to_string(), (-clear, -clear), bold_text_style(15, HPos::Right, VPos::Bottom)),
        ))?;

        for (g, (_, sites)) in groups.iter().enumerate() {
            let radius = ring_radius(g);
            let (shape, filled) = shape(g);
            for site in model.sites.iter().filter(|s| sites.contains(&s.id)) {
                let at = (site.position_n[0], site.position_n[1]);
                chart.draw_series(std::iter::once(EmptyElement::at(at) + Circle::new((0, 0), radius, colour(g).stroke_width(2))))?;
                // A marker on each ring at its own angle keeps rings apart without colour.
                let angle = marker_angle(g);
                let offset = ((radius as f64 * angle.cos()).round() as i32, (radius as f64 * angle.sin()).round() as i32);
                chart.draw_series(std::iter::once(EmptyElement::at(at) + marker(shape, offset, 3, colour(g), filled)))?;
            }
        }
        for site in &model.sites {
            let at = (site.position_n[0], site.position_n[1]);
            chart.draw_series(std::iter::once(EmptyElement::at(at) + Circle::new((0, 0), 4, WHITE.filled())))?;
            chart.draw_series(std::iter::once(EmptyElement::at(at) + Circle::new((0, 0), 4, BLACK.stroke_width(1))))?;
            let label_offset = ring_radius(groups.len().saturating_sub(1)) / 2 + 6;
            chart.draw_series(std::iter::once(
                EmptyElement::at(at) + Text::new(site.id.clone(), (label_offset, label_offset), text_style(11, HPos::Left, VPos::Top)),
            ))?;
        }

        let mut entries =
            vec![LegendEntry { glyph: Glyph::Marker { shape: Shape::Circle, colour: BLACK, filled: false, size: 4 }, text: "site (test point)".to_string() }];
        for (g, (labels, _)) in groups.iter().enumerate() {
            let (shape, filled) = shape(g);
            entries.push(LegendEntry {
                glyph: Glyph::Ring { shape, colour: colour(g), filled, angle: marker_angle(g) },
                text: format!("{}: {}", ring_name(g, groups.len()), labels.join(", ")),
            });
        }
        legend(&key, "Training sites", &entries)
    })
}

fn ring_radius(group: usize) -> i32 {
    8 + 5 * group as i32
}

/// Where a ring's marker sits on it (radians, clockwise from +x on screen).
fn marker_angle(group: usize) -> f64 {
    -0.6 - 0.75 * group as f64
}

/// A ring named by its place among the rings around one site, innermost first.
fn ring_name(group: usize, groups: usize) -> String {
    match (group, groups) {
        (_, 0 | 1) => "ring".to_string(),
        (0, _) => "ring 1, innermost".to_string(),
        (g, n) if g + 1 == n => format!("ring {}, outermost", g + 1),
        (g, _) => format!("ring {}", g + 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_are_named_by_order_not_by_size() {
        assert_eq!(ring_name(0, 1), "ring");
        assert_eq!(ring_name(0, 4), "ring 1, innermost");
        assert_eq!(ring_name(1, 4), "ring 2");
        assert_eq!(ring_name(3, 4), "ring 4, outermost");
        assert!(ring_radius(1) > ring_radius(0));
    }
}
