//! Error maps: the breadboard with each site drawn by its mean error (over reps) for the
//! best and the worst variant, on one shared scale so the two panels compare directly.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::*;
use crate::format::fixed;
use crate::report::error_summary::{mean_error_per_site, seatings_of};
use crate::report::model::{ReportModel, VariantInfo};

/// Viridis stops, dark for large errors: lightness alone orders the scale.
const RAMP: [(u8, u8, u8); 5] = [(253, 231, 37), (94, 201, 98), (33, 145, 140), (59, 82, 139), (68, 1, 84)];

pub fn ramp(fraction: f64) -> RGBColor {
    let t = fraction.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let i = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A site's position in N (x, y), its id and its mean error.
type PlacedMean = ((f64, f64), String, f64);

fn radius(error: f64, scale_max: f64) -> i32 {
    (4.0 + 14.0 * (error / scale_max).clamp(0.0, 1.0)).round() as i32
}

/// `first_title` names the first panel ("recommended" or "best").
pub fn draw(model: &ReportModel, best: &VariantInfo, worst: &VariantInfo, first_title: &str) -> Drawn<String> {
    let maps: Vec<(&VariantInfo, Vec<PlacedMean>)> = [best, worst]
        .into_iter()
        .map(|v| {
            let means = mean_error_per_site(seatings_of(model, &v.id));
            let placed = means
                .into_iter()
                .filter_map(|(site, e)| model.sites.iter().find(|s| s.id == site).map(|s| ((s.position_n[0], s.position_n[1]), site, e)))
                .collect();
            (v, placed)
        })
        .collect();
    let scale_max = maps.iter().flat_map(|(_, m)| m.iter().map(|p| p.2)).fold(0.0, f64::max).max(1e-3);
    let xs = model.sites.iter().map(|s| s.position_n[0]);
    let ys = model.sites.iter().map(|s| s.position_n[1]);
    let x_range = padded_range(xs.clone().fold(f64::INFINITY, f64::min), xs.fold(f64::NEG_INFINITY, f64::max), 0.12, 50.0);
    let y_range = padded_range(ys.clone().fold(f64::INFINITY, f64::min), ys.fold(f64::NEG_INFINITY, f64::max), 0.16, 50.0);
    let panel_height = (330.0 * (y_range.end - y_range.start) / (x_range.end - x_range.start)).clamp(180.0, 520.0) as u32 + 90;
    canvas(960, panel_height + 10, |root| {
        let (panels, key) = root.split_horizontally(780);
        let (left, right) = panels.split_horizontally(390);
        for ((variant, placed), area) in maps.iter().zip([left, right]) {
            let which = if std::ptr::eq(*variant, best) { first_title } else { "worst" };
            let area = area.titled(&format!("{which}: {}", variant.label), (FONT, 13).into_font())?;
            let mut chart =
                ChartBuilder::on(&area).margin(8).x_label_area_size(34).y_label_area_size(46).build_cartesian_2d(x_range.clone(), y_range.clone())?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .bold_line_style(LIGHT_GREY)
                .x_labels(5)
                .y_labels(5)
                .x_label_formatter(&|v: &f64| format!("{v:.0}"))
                .y_label_formatter(&|v: &f64| format!("{v:.0}"))
                .x_desc("x in N (mm)")
                .y_desc("y in N (mm)")
                .label_style((FONT, 11))
                .axis_desc_style((FONT, 12))
                .draw()?;
            for (at, site, e) in placed {
                let r = radius(*e, scale_max);
                chart.draw_series(std::iter::once(EmptyElement::at(*at) + Circle::new((0, 0), r, ramp(e / scale_max).filled())))?;
                let ring = if variant.training_sites.contains(site) { BLACK.stroke_width(3) } else { BLACK.stroke_width(1) };
                chart.draw_series(std::iter::once(EmptyElement::at(*at) + Circle::new((0, 0), r, ring)))?;
                chart.draw_series(std::iter::once(EmptyElement::at(*at) + Text::new(fixed(*e, 2), (0, r + 2), text_style(10, HPos::Center, VPos::Top))))?;
            }
        }
        // Shared scale: reference circles at fractions of the largest site mean.
        key.draw(&Text::new("Mean e (mm)", (8, 14), bold_text_style(13, HPos::Left, VPos::Center)))?;
        let mut y = 44;
        for fraction in [1.0, 0.75, 0.5, 0.25] {
            let e = scale_max * fraction;
            let r = radius(e, scale_max);
            key.draw(&Circle::new((30, y + r), r, ramp(fraction).filled()))?;
            key.draw(&Circle::new((30, y + r), r, BLACK.stroke_width(1)))?;
            key.draw(&Text::new(format!("{} mm", fixed(e, 2)), (56, y + r), text_style(12, HPos::Left, VPos::Center)))?;
            y += 2 * r + 12;
        }
        key.draw(&Circle::new((30, y + 8), 8, BLACK.stroke_width(3)))?;
        key.draw(&Text::new("thick ring:".to_string(), (56, y + 2), text_style(12, HPos::Left, VPos::Center)))?;
        key.draw(&Text::new("training site".to_string(), (56, y + 16), text_style(12, HPos::Left, VPos::Center)))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_at_its_stops_and_darkens() {
        assert_eq!(ramp(0.0), RGBColor(253, 231, 37));
        assert_eq!(ramp(1.0), RGBColor(68, 1, 84));
        let lightness = |c: RGBColor| 0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64;
        let steps: Vec<f64> = (0..=10).map(|i| lightness(ramp(i as f64 / 10.0))).collect();
        assert!(steps.windows(2).all(|w| w[1] < w[0]));
    }
}
