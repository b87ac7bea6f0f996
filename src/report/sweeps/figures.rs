//! The sweeps drawn: per least-squares or combinatorial sweep, held-out error against the
//! number of training sites (every fit a faint dot, the 5-95 % band, the median line, the
//! experiment's own variants marked); and at three sites, held-out error against the
//! pattern's diagonal (the paper's conclusion 3 over every triangle).

use std::collections::BTreeMap;

use plotters::prelude::*;
use serde::Serialize;

use super::{diagonal_source, is_three_point, spearman_text, sweep_name};
use crate::format::fixed;
use crate::report::error::ReportError;
use crate::report::figures::style::*;
use crate::report::figures::{Figure, figure};
use crate::report::model::{ReportModel, SweepInfo};
use crate::stats::descriptive::median;

/// The figures of each sweep, one entry per sweep of the model in file order.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SweepFigures {
    pub per_sweep: Vec<Vec<Figure>>,
}

impl SweepFigures {
    pub fn into_vec(self) -> Vec<Figure> {
        self.per_sweep.into_iter().flatten().collect()
    }
}

/// One fit's dot: dark grey, faint, so that thousands stack into a density.
const DOT: RGBColor = RGBColor(40, 40, 40);
const DOT_ALPHA: f64 = 0.18;
/// The 5-95 % band.
const BAND: RGBColor = RGBColor(205, 219, 232);
/// The diagonal figure's running median: the diagonal's range in this many equal bins.
const BINS: usize = 8;

/// An experiment variant as the sweep figures mark it: its mean error at the sites it did
/// not train on, as "How sure" reports it (the experiment's own evaluation selection).
struct Mark {
    /// Its place in the experiment: its colour and shape, as in the other figures.
    index: usize,
    label: String,
    sites: Vec<String>,
    mean_mm: f64,
}

fn marks(model: &ReportModel) -> Vec<Mark> {
    let Some(h) = &model.heldout else { return Vec::new() };
    model
        .variants
        .iter()
        .enumerate()
        .filter_map(|(index, v)| {
            let row = h.rows.iter().find(|r| r.variant == v.id)?;
            Some(Mark { index, label: v.label.clone(), sites: row.training_sites.clone(), mean_mm: row.held_out_sites?.mean_mm })
        })
        .collect()
}

/// The largest distance between two of `sites` in N.
fn diagonal_of(model: &ReportModel, sites: &[String]) -> Option<f64> {
    let at: Vec<[f64; 3]> = sites.iter().map(|id| model.sites.iter().find(|s| &s.id == id).map(|s| s.position_n)).collect::<Option<_>>()?;
    let distance = |a: &[f64; 3], b: &[f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    at.iter().enumerate().flat_map(|(i, a)| at[i + 1..].iter().map(move |b| distance(a, b))).reduce(f64::max)
}

/// The top of the error axis: a little above `highest`, what the plot must show (the
/// 95th percentiles and the marks); fits beyond it go on the top edge.
fn error_top(highest: f64) -> f64 {
    (highest * 1.15).max(0.05)
}

/// Marks that share an x spread apart by `step`, centred on it, in their order.
fn dodge(xs: &[f64], step: f64) -> Vec<f64> {
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let same: Vec<usize> = (0..xs.len()).filter(|&j| xs[j] == x).collect();
            let rank = same.iter().position(|&j| j == i).unwrap_or(0) as f64;
            x + step * (rank - (same.len() as f64 - 1.0) / 2.0)
        })
        .collect()
}

/// Fits that share a pixel drawn as one element, as dark as their stack; `points` are in
/// the chart's coordinates. Returns how many elements were drawn.
fn faint_dots(chart: &mut PlaneChart, points: impl Iterator<Item = (f64, f64)>) -> Drawn<usize> {
    let mut at: BTreeMap<(i32, i32), ((f64, f64), i32)> = BTreeMap::new();
    for p in points {
        at.entry(chart.backend_coord(&p)).or_insert((p, 0)).1 += 1;
    }
    // Opacity to two decimals, so that each element stays short.
    let alpha = |k: i32| ((1.0 - (1.0 - DOT_ALPHA).powi(k)) * 100.0).round() / 100.0;
    chart.draw_series(at.values().map(|&(p, k)| Circle::new(p, 2, DOT.mix(alpha(k)).filled())))?;
    Ok(at.len())
}

/// Fits beyond the top of the scale as open triangles on the top edge, one per pixel.
fn beyond_top(chart: &mut PlaneChart, xs: impl Iterator<Item = f64>, top: f64) -> Drawn<()> {
    let mut at: BTreeMap<i32, f64> = BTreeMap::new();
    for x in xs {
        at.entry(chart.backend_coord(&(x, top)).0).or_insert(x);
    }
    chart.draw_series(at.values().map(|&x| marker(Shape::TriangleUp, (x, top), 3, DOT, false)))?;
    Ok(())
}

fn axis_chart<'a, 'b>(plot: &'a Area<'b>, x: std::ops::Range<f64>, top: f64, x_desc: &str, integer_x: bool) -> Drawn<PlaneChart<'a, 'b>> {
    let labels = (x.end - x.start).round().max(1.0) as usize + 1;
    let mut chart = ChartBuilder::on(plot).margin(12).x_label_area_size(40).y_label_area_size(56).build_cartesian_2d(x, 0.0..top)?;
    let integer = |v: &f64| if (v - v.round()).abs() < 1e-6 { format!("{v:.0}") } else { String::new() };
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(WHITE)
        .bold_line_style(LIGHT_GREY)
        .x_desc(x_desc)
        .y_desc("held-out mean error (mm)")
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13));
    if integer_x {
        mesh.disable_x_mesh().x_labels(labels).x_label_formatter(&integer);
    } else {
        mesh.x_label_formatter(&|v: &f64| format!("{v:.0}"));
    }
    mesh.draw()?;
    Ok(chart)
}

fn dot_entries(beyond: usize, top: f64) -> Vec<LegendEntry> {
    let mut entries = vec![LegendEntry { glyph: Glyph::Marker { shape: Shape::Circle, colour: DOT, filled: true, size: 2 }, text: "one fit".to_string() }];
    if beyond > 0 {
        entries.push(LegendEntry {
            glyph: Glyph::Marker { shape: Shape::TriangleUp, colour: DOT, filled: false, size: 3 },
            text: format!("{beyond} fits above {} mm", fixed(top, 2)),
        });
    }
    entries
}

/// The marks at their x (dodged where they share one), each with its legend entry.
fn draw_marks(chart: &mut PlaneChart, marks: &[(&Mark, f64)], step: f64, entries: &mut Vec<LegendEntry>, text: impl Fn(&Mark) -> String) -> Drawn<()> {
    let xs: Vec<f64> = marks.iter().map(|m| m.1).collect();
    for ((m, _), x) in marks.iter().zip(dodge(&xs, step)) {
        let (shape, filled) = shape(m.index);
        chart.draw_series(std::iter::once(marker(shape, (x, m.mean_mm), 5, colour(m.index), filled)))?;
        entries.push(LegendEntry { glyph: Glyph::Marker { shape, colour: colour(m.index), filled, size: 4 }, text: text(m) });
    }
    Ok(())
}

fn marks_sentence(marks: &[&Mark], at: &str) -> String {
    if marks.is_empty() {
        return String::new();
    }
    let labels: Vec<String> = marks.iter().map(|m| m.label.clone()).collect();
    format!(
        " Marked: the experiment's own variants ({}) at {at}, with their mean error at the sites they did not train on, scored on \
         the experiment's own evaluation selection (which need not be the sweep's).",
        labels.join("; ")
    )
}

fn beyond_sentence(beyond: usize, top: f64) -> String {
    if beyond == 0 { String::new() } else { format!(" {beyond} fits above {} mm sit on the top edge as open triangles.", fixed(top, 2)) }
}

/// Held-out error against the number of training sites.
fn by_size(sweep: &SweepInfo, marks: &[Mark]) -> (String, Drawn<String>) {
    let s = &sweep.summary;
    // (size, p05, median, p95) of the sizes with fits.
    let band: Vec<(f64, f64, f64, f64)> = s.sizes.iter().filter_map(|z| Some((z.size as f64, z.p05_mm?, z.median_mm?, z.p95_mm?))).collect();
    let placed: Vec<(&Mark, f64)> = marks.iter().map(|m| (m, m.sites.len() as f64)).collect();
    let top = error_top(band.iter().map(|b| b.3).chain(placed.iter().map(|m| m.0.mean_mm)).fold(0.0, f64::max));
    let xs = || band.iter().map(|b| b.0).chain(placed.iter().map(|m| m.1));
    let (lo, hi) = (xs().fold(f64::INFINITY, f64::min), xs().fold(f64::NEG_INFINITY, f64::max));
    let x = if lo.is_finite() { (lo - 0.5)..(hi + 0.5) } else { 0.0..1.0 };
    let beyond = sweep.points.iter().filter(|p| p.mean_mm > top).count();
    let caption = format!(
        "{}: the held-out mean error of every fit (faint dots; each fit scored only at the evaluation seatings of the sites it did not \
         train on) against its number of training sites, with the median of each size (line) and the band holding 5-95 % of its fits.{}{}",
        sweep_name(s),
        marks_sentence(&placed.iter().map(|m| m.0).collect::<Vec<_>>(), "their number of training sites"),
        beyond_sentence(beyond, top)
    );
    let svg = canvas(860, 480, |root| {
        let (plot, key) = root.split_horizontally(600);
        let step = 0.015 * (x.end - x.start);
        let mut chart = axis_chart(&plot, x.clone(), top, "number of training sites", true)?;
        let mut outline: Vec<(f64, f64)> = band.iter().map(|b| (b.0, b.1)).collect();
        outline.extend(band.iter().rev().map(|b| (b.0, b.3)));
        chart.draw_series(std::iter::once(Polygon::new(outline, BAND.filled())))?;
        faint_dots(&mut chart, sweep.points.iter().filter(|p| p.mean_mm <= top).map(|p| (p.size as f64, p.mean_mm)))?;
        beyond_top(&mut chart, sweep.points.iter().filter(|p| p.mean_mm > top).map(|p| p.size as f64), top)?;
        chart.draw_series(std::iter::once(PathElement::new(band.iter().map(|b| (b.0, b.2)).collect::<Vec<_>>(), BLACK.stroke_width(2))))?;
        chart.draw_series(band.iter().map(|b| Circle::new((b.0, b.2), 3, BLACK.filled())))?;
        let mut entries = dot_entries(beyond, top);
        entries.push(LegendEntry { glyph: Glyph::Bar { fill: BAND }, text: "5-95 % of the fits".to_string() });
        entries.push(LegendEntry { glyph: Glyph::Line { colour: BLACK, dash: None }, text: "median of each size".to_string() });
        draw_marks(&mut chart, &placed, step, &mut entries, |m| format!("{} ({} sites)", m.label, m.sites.len()))?;
        legend(&key, "Held-out mean error", &entries)
    });
    (caption, svg)
}

/// Held-out error against the pattern's diagonal, the fits of three sites.
fn by_diagonal(model: &ReportModel, sweep: &SweepInfo, three: &crate::tables::sweep::SizeSummary, marks: &[Mark]) -> (String, Drawn<String>) {
    let s = &sweep.summary;
    let mut points: Vec<(f64, f64)> = sweep.points.iter().filter(|p| p.size == 3).map(|p| (p.diagonal_mm, p.mean_mm)).collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let placed: Vec<(&Mark, f64)> = marks.iter().filter(|m| m.sites.len() == 3).filter_map(|m| Some((m, diagonal_of(model, &m.sites)?))).collect();
    let top = error_top(three.p95_mm.into_iter().chain(placed.iter().map(|m| m.0.mean_mm)).fold(0.0, f64::max));
    let xs = || points.iter().map(|p| p.0).chain(placed.iter().map(|m| m.1));
    let x = padded_range(xs().fold(f64::INFINITY, f64::min), xs().fold(f64::NEG_INFINITY, f64::max), 0.06, 1.0);
    let beyond = points.iter().filter(|p| p.1 > top).count();
    // The running median: the fits' diagonals in equal bins (many fits share one diagonal,
    // so bins of equal count would split them), each bin's median at its median diagonal.
    let (first, last) = (points.first().map_or(0.0, |p| p.0), points.last().map_or(0.0, |p| p.0));
    let width = ((last - first) / BINS as f64).max(f64::MIN_POSITIVE);
    let bin_of = |d: f64| (((d - first) / width) as usize).min(BINS - 1);
    let medians: Vec<(f64, f64)> = (0..BINS)
        .filter_map(|b| {
            let (d, e): (Vec<f64>, Vec<f64>) = points.iter().filter(|p| bin_of(p.0) == b).copied().unzip();
            Some((median(&d)?, median(&e)?))
        })
        .collect();
    let alpha = 1.0 - model.experiment.confidence;
    let caption = format!(
        "Three training sites: the held-out mean error of every fit of sweep {}{} against its pattern's diagonal (the largest \
         distance between its sites), with the median error of each eighth of the diagonal's range (line){}. Spearman's {} over \
         the {} patterns: the paper's conclusion 3, larger patterns give lower error, read over every triangle.{}{}",
        s.id,
        if is_three_point(s) { " (all six orders of each triple)" } else { "" },
        if three.ill_conditioned > 0 { format!("; {} ill-conditioned fits left out", three.ill_conditioned) } else { String::new() },
        spearman_text(&three.spearman_diagonal, alpha, s.sizes.len()),
        three.spearman_diagonal.patterns,
        marks_sentence(&placed.iter().map(|m| m.0).collect::<Vec<_>>(), "their pattern's diagonal"),
        beyond_sentence(beyond, top)
    );
    let svg = canvas(860, 480, |root| {
        let (plot, key) = root.split_horizontally(600);
        let step = 0.015 * (x.end - x.start);
        let mut chart = axis_chart(&plot, x.clone(), top, "pattern diagonal: largest distance between its sites (mm)", false)?;
        faint_dots(&mut chart, points.iter().copied().filter(|p| p.1 <= top))?;
        beyond_top(&mut chart, points.iter().filter(|p| p.1 > top).map(|p| p.0), top)?;
        chart.draw_series(std::iter::once(PathElement::new(medians.iter().map(|&(d, e)| (d, e.min(top))).collect::<Vec<_>>(), BLACK.stroke_width(2))))?;
        let mut entries = dot_entries(beyond, top);
        entries.push(LegendEntry { glyph: Glyph::Line { colour: BLACK, dash: None }, text: "median of each eighth of the diagonal's range".to_string() });
        draw_marks(&mut chart, &placed, step, &mut entries, |m| m.label.clone())?;
        legend(&key, "Held-out mean error", &entries)
    });
    (caption, svg)
}

pub fn render(model: &ReportModel) -> Result<SweepFigures, ReportError> {
    let marks = marks(model);
    let diagonal = diagonal_source(model);
    let mut per_sweep = Vec::with_capacity(model.sweeps.len());
    for (i, sweep) in model.sweeps.iter().enumerate() {
        let id = &sweep.summary.id;
        let mut figures = Vec::new();
        if !is_three_point(&sweep.summary) && !sweep.points.is_empty() {
            let (caption, svg) = by_size(sweep, &marks);
            figures.push(figure(&format!("sweep-{id}-sizes.svg"), caption, svg)?);
        }
        if let Some((_, _, three)) = diagonal.filter(|d| d.0 == i) {
            let (caption, svg) = by_diagonal(model, sweep, three, &marks);
            figures.push(figure(&format!("sweep-{id}-diagonal.svg"), caption, svg)?);
        }
        per_sweep.push(figures);
    }
    Ok(SweepFigures { per_sweep })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_that_share_an_x_are_spread_around_it() {
        assert_eq!(dodge(&[3.0, 5.0, 3.0], 0.2), vec![2.9, 5.0, 3.1]);
        assert_eq!(dodge(&[4.0], 0.2), vec![4.0]);
    }

    #[test]
    fn fits_on_one_pixel_are_one_element() {
        let svg = canvas(200, 200, |root| {
            let mut chart = ChartBuilder::on(root).build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
            let drawn = faint_dots(&mut chart, [(0.5, 0.5), (0.5, 0.5001), (0.5, 0.5), (0.1, 0.9)].into_iter())?;
            assert_eq!(drawn, 2);
            Ok(())
        })
        .unwrap();
        assert_eq!(svg.matches("<circle").count(), 2);
        // Three stacked fits: 1 - 0.82³, to two decimals.
        assert!(svg.contains("opacity=\"0.45\""), "{svg}");
    }

    #[test]
    fn the_diagonal_is_the_largest_distance_between_the_sites() {
        let model = ReportModel::example();
        let ids: Vec<String> = ["S01", "S04", "S13"].iter().map(|s| s.to_string()).collect();
        let at = |id: &String| model.sites.iter().find(|s| &s.id == id).unwrap().position_n;
        let distance = |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let expected = [(0, 1), (0, 2), (1, 2)].iter().map(|&(i, j)| distance(at(&ids[i]), at(&ids[j]))).fold(0.0, f64::max);
        assert!((diagonal_of(&model, &ids).unwrap() - expected).abs() < 1e-9);
        assert_eq!(diagonal_of(&model, &["S99".to_string()]), None);
    }
}
