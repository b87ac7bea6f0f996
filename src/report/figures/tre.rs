//! Predicted against observed error: one point per variant and scored site, the RMS error
//! eq. (46) predicts from the touches' repeatability (x) against the RMS error observed
//! there (y). Points on the diagonal are explained by localisation noise; points far
//! above it carry the robot's systematic error.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::style::*;
use crate::report::model::ReportModel;
use crate::tables::advice::RATIO_NEAR_ONE;
use crate::tables::tre::TreTable;

/// A variant's colour index, legend text and points (predicted, observed).
pub type Series = (usize, String, Vec<(f64, f64)>);

/// The series: each variant with TRE rows, its colour index the variant's place in the
/// experiment (as in the other figures), its points (predicted, observed) in site order.
pub fn series(model: &ReportModel, table: &TreTable) -> Vec<Series> {
    model
        .variants
        .iter()
        .enumerate()
        .filter_map(|(i, v)| {
            let points: Vec<(f64, f64)> = table.rows.iter().filter(|r| r.variant == v.id).map(|r| (r.predicted_rms_mm, r.observed_rms_mm)).collect();
            let ratio = table.variants.iter().find(|t| t.variant == v.id).and_then(|t| t.ratio);
            let label = match ratio {
                Some(r) => format!("{} (ratio {r:.2})", v.label),
                None => v.label.clone(),
            };
            (!points.is_empty()).then_some((i, label, points))
        })
        .collect()
}

pub fn draw(model: &ReportModel, table: &TreTable) -> Drawn<String> {
    let series = series(model, table);
    // Each axis to its own data: the prediction varies far less than the observation.
    let points = || series.iter().flat_map(|(_, _, p)| p.iter());
    let x_top = (points().map(|p| p.0).fold(0.0, f64::max) * 1.15).max(0.05);
    let y_top = (points().map(|p| p.1).fold(0.0, f64::max) * 1.08).max(0.05);
    // The reference lines y = x and y = 1.5 x, cut where they leave the plot.
    let diagonal = |slope: f64| {
        let end = x_top.min(y_top / slope);
        vec![(0.0, 0.0), (end, end * slope)]
    };
    canvas(860, 520, |root| {
        let (plot, key) = root.split_horizontally(600);
        let mut chart = ChartBuilder::on(&plot).margin(10).x_label_area_size(40).y_label_area_size(56).build_cartesian_2d(0.0..x_top, 0.0..y_top)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(LIGHT_GREY)
            .x_desc("predicted RMS error, eq. (46) + FLE (mm)")
            .y_desc("observed RMS error (mm)")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(diagonal(1.0), BLACK.stroke_width(1))))?;
        chart.draw_series(std::iter::once(DashedPathElement::new(diagonal(RATIO_NEAR_ONE), 6, 4, GREY.stroke_width(1))))?;
        let mut entries = vec![
            LegendEntry { glyph: Glyph::Line { colour: BLACK, dash: None }, text: "observed = predicted".to_string() },
            LegendEntry { glyph: Glyph::Line { colour: GREY, dash: Some((6, 4)) }, text: format!("observed = {RATIO_NEAR_ONE} × predicted") },
        ];
        for (i, label, points) in &series {
            let (shape, filled) = shape(*i);
            chart.draw_series(points.iter().map(|&p| marker(shape, p, 4, colour(*i), filled)))?;
            entries.push(LegendEntry { glyph: Glyph::Marker { shape, colour: colour(*i), filled, size: 4 }, text: label.clone() });
        }
        legend(&key, "Variant (observed / predicted)", &entries)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::tre::{TreRow, TreVariant};

    fn row(variant: &str, site: &str, predicted: f64, observed: f64) -> TreRow {
        TreRow {
            variant: variant.into(),
            site: site.into(),
            training: false,
            tre_mm: predicted / 2.0,
            predicted_rms_mm: predicted,
            observed_rms_mm: observed,
            ratio: observed / predicted,
            scored: 5,
        }
    }

    #[test]
    fn one_series_per_variant_with_rows_in_experiment_colours() {
        let model = ReportModel::example();
        let (a, b) = (model.variants[0].id.clone(), model.variants[2].id.clone());
        let table = TreTable {
            fle: None,
            variants: vec![TreVariant {
                variant: b.clone(),
                label: "x".into(),
                method: crate::registration::Method::ThreePoint,
                training_sites: 3,
                reps_per_training_site: 5.0,
                fle_rms_mm: Some(0.1),
                fle_eff_rms_mm: Some(0.05),
                predicted_rms_mm: Some(0.2),
                observed_rms_mm: Some(0.5),
                ratio: Some(2.5),
                scored: 10,
                note: None,
            }],
            rows: vec![row(&a, "S01", 0.1, 0.2), row(&b, "S01", 0.2, 0.5), row(&b, "S02", 0.2, 0.5)],
            rigid_checks: Vec::new(),
        };
        let s = series(&model, &table);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].0, s[1].0), (0, 2));
        assert_eq!(s[1].2, vec![(0.2, 0.5), (0.2, 0.5)]);
        assert!(s[1].1.ends_with("(ratio 2.50)"), "{}", s[1].1);
        let svg = draw(&model, &table).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("observed = predicted"));
    }
}
