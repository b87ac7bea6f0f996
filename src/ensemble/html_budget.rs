//! The error budget on the ensemble page: one stacked bar per variant of its median mean
//! error with each source alone on, the whole (every source on) marked beside it, and the
//! table of every figure, with what the shares do not add up to.

use std::fmt::Write as _;

use super::html_cells::mm;
use crate::formats::ensemble_summary::{BudgetVariant, ErrorBudget};
use crate::html::escape;

/// One colour per source, in file order (repeating past ten).
const COLOURS: [&str; 10] = ["#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"];

pub const CSS: &str = "svg.budget { width: 100%; max-width: 760px; height: auto; display: block; }\n";

/// The stacked bars.
pub fn figure(budget: &ErrorBudget) -> String {
    const W: f64 = 760.0;
    let (left, right, row, top) = (130.0, W - 215.0, 24.0, 8.0);
    let n = budget.variants.len() as f64;
    let legend_rows = budget.sources.len().div_ceil(3) as f64;
    let axis_y = top + n * row + 4.0;
    let h = axis_y + 30.0 + legend_rows * 16.0;
    let sum = |v: &BudgetVariant| v.alone.values().filter(|x| x.is_finite()).sum::<f64>();
    let hi = budget.variants.iter().flat_map(|v| [sum(v), v.all_mm]).filter(|x| x.is_finite()).fold(0.0, f64::max);
    if hi <= 0.0 {
        return String::new();
    }
    // A round upper end: 0.2 mm steps up to 1 mm, 0.5 mm steps above.
    let step = if hi <= 1.0 { 0.2 } else { 0.5 };
    let top_mm = (hi / step).ceil() * step;
    let x = |v: f64| left + v / top_mm * (right - left);
    let mut svg = format!("<svg class=\"budget\" viewBox=\"0 0 {W} {h:.0}\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">");
    for (i, v) in budget.variants.iter().enumerate() {
        let y = top + i as f64 * row;
        let _ = write!(svg, "<text x=\"{:.0}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>", left - 6.0, y + 14.0, escape(&v.label));
        let mut at = 0.0;
        for (k, s) in budget.sources.iter().enumerate() {
            let a = v.alone.get(&s.source).copied().filter(|a| a.is_finite()).unwrap_or(0.0);
            let _ = write!(
                svg,
                "<rect x=\"{:.2}\" y=\"{:.1}\" width=\"{:.2}\" height=\"{:.1}\" fill=\"{}\"><title>{}: {} mm alone</title></rect>",
                x(at),
                y + 3.0,
                (x(at + a) - x(at)).max(0.0),
                row - 8.0,
                COLOURS[k % COLOURS.len()],
                escape(&s.name),
                mm(a)
            );
            at += a;
        }
        let _ = write!(
            svg,
            "<line x1=\"{0:.2}\" y1=\"{1:.1}\" x2=\"{0:.2}\" y2=\"{2:.1}\" stroke=\"#000\" stroke-width=\"1.5\" stroke-dasharray=\"3 2\"/>",
            x(v.quadrature_mm),
            y,
            y + row - 2.0
        );
        let _ =
            write!(svg, "<line x1=\"{0:.2}\" y1=\"{1:.1}\" x2=\"{0:.2}\" y2=\"{2:.1}\" stroke=\"#000\" stroke-width=\"2.5\"/>", x(v.all_mm), y, y + row - 2.0);
        let _ = write!(svg, "<text x=\"{:.0}\" y=\"{:.1}\">all {} · sum alone {} ({:+.3})</text>", right + 6.0, y + 14.0, mm(v.all_mm), mm(at), v.remainder_mm);
    }
    let _ = write!(svg, "<line class=\"axis\" x1=\"{left}\" y1=\"{axis_y:.1}\" x2=\"{right}\" y2=\"{axis_y:.1}\"/>");
    let ticks = (top_mm / step).round() as usize;
    for t in 0..=ticks {
        let v = t as f64 * step;
        let _ = write!(
            svg,
            "<line class=\"axis\" x1=\"{0:.2}\" y1=\"{axis_y:.1}\" x2=\"{0:.2}\" y2=\"{1:.1}\"/><text x=\"{0:.2}\" y=\"{2:.1}\" text-anchor=\"middle\">{v:.1}</text>",
            x(v),
            axis_y + 4.0,
            axis_y + 15.0
        );
    }
    let _ = write!(svg, "<text x=\"{:.0}\" y=\"{:.1}\" text-anchor=\"end\">mm</text>", left - 14.0, axis_y + 15.0);
    for (k, s) in budget.sources.iter().enumerate() {
        let (col, line) = ((k % 3) as f64, (k / 3) as f64);
        let (lx, ly) = (left + col * 200.0, axis_y + 30.0 + line * 16.0);
        let _ = write!(
            svg,
            "<rect x=\"{lx:.0}\" y=\"{:.1}\" width=\"10\" height=\"10\" fill=\"{}\"/><text x=\"{:.0}\" y=\"{ly:.1}\">{}</text>",
            ly - 9.0,
            COLOURS[k % COLOURS.len()],
            lx + 14.0,
            escape(&s.name)
        );
    }
    svg.push_str("</svg>");
    svg
}

/// One figure of a variant's budget.
type Figure = fn(&BudgetVariant) -> f64;

/// The section: the reading, the figure and the table.
pub fn section(out: &mut String, budget: &ErrorBudget) {
    let _ = write!(
        out,
        "<section id=\"budget\">\n<h2>Where the error comes from</h2>\n<p>The first {} members were simulated again with one error source of the testbed alone \
         (every other source zero) and with that source off (every other as set), from the same seeds, so every other draw is the member’s own. Each figure is the \
         median over those members of the variant’s mean error (Table II’s mean). A bar stacks the sources alone; the black tick is the error with every source on, the dashed tick the sources alone added in quadrature.</p>\n\
         <p>The shares do not add up to the whole, and are not meant to: errors in independent directions combine roughly in quadrature, so the sources alone \
         usually sum to more than all of them together (a negative remainder), and a source can also cancel or reinforce another. The remainder is the whole \
         minus the sum of the sources alone; their sum in quadrature (the square root of the sum of squares) is what the whole would be were the sources \
         independent and each as large together as alone, and the gap between it and the whole is their interaction. The whole minus the error without a source \
         is what removing that source alone would save.</p>\n",
        budget.members
    );
    let _ = writeln!(
        out,
        "<figure><div class=\"svg\">{}</div><figcaption>Median mean error per variant with each source alone, stacked; black tick: every source on; dashed: the sources alone in quadrature.</figcaption></figure>",
        figure(budget)
    );
    out.push_str("<table class=\"data budget\"><caption>Median mean error (mm): each source alone / without it</caption><thead><tr><th>Source</th><th class=\"num\">Size</th>");
    for v in &budget.variants {
        let _ = write!(out, "<th class=\"num\">{}</th>", escape(&v.label));
    }
    out.push_str("</tr></thead><tbody>");
    for s in &budget.sources {
        let _ = write!(out, "<tr><td title=\"{}\">{}</td><td class=\"num\">{}</td>", escape(&s.source), escape(&s.name), s.size);
        for v in &budget.variants {
            let (a, w) = (v.alone.get(&s.source).copied().unwrap_or(f64::NAN), v.without.get(&s.source).copied().unwrap_or(f64::NAN));
            let bold = v.largest.as_deref() == Some(s.source.as_str());
            let _ = write!(out, "<td class=\"num{}\">{} / {}</td>", if bold { " outside" } else { "" }, mm(a), mm(w));
        }
        out.push_str("</tr>");
    }
    let rows: [(&str, Figure); 4] = [
        ("Every source on", |v| v.all_mm),
        ("Sum of the sources alone", |v| v.all_mm - v.remainder_mm),
        ("Remainder (all − sum alone)", |v| v.remainder_mm),
        ("Sources alone in quadrature", |v| v.quadrature_mm),
    ];
    for (name, value) in rows {
        let _ = write!(out, "<tr><td>{name}</td><td></td>");
        for v in &budget.variants {
            let _ = write!(out, "<td class=\"num\">{}</td>", mm(value(v)));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>\n<p class=\"note\">Bold: each variant’s largest source alone. Sizes in the parameter’s unit (mm or rad: hover a source for its testbed parameter). <code>summary.json</code>, <code>budget</code>, holds every figure.</p>\n</section>\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::ensemble_summary::BudgetSource;

    #[test]
    fn one_stacked_bar_per_variant_with_its_whole_and_a_legend() {
        let sources: Vec<BudgetSource> =
            ["errors.bow_mm", "errors.seating_mm"].iter().map(|s| BudgetSource { source: s.to_string(), name: format!("<{s}>"), size: 0.1 }).collect();
        let variant = |id: &str, bow: f64, seating: f64, all: f64| BudgetVariant {
            variant: id.into(),
            label: id.into(),
            all_mm: all,
            alone: [("errors.bow_mm".to_string(), bow), ("errors.seating_mm".to_string(), seating)].into(),
            without: [("errors.bow_mm".to_string(), seating), ("errors.seating_mm".to_string(), bow)].into(),
            remainder_mm: all - bow - seating,
            quadrature_mm: (bow * bow + seating * seating).sqrt(),
            largest: Some("errors.bow_mm".into()),
        };
        let budget = ErrorBudget { members: 3, sources, variants: vec![variant("a", 0.5, 0.2, 0.6), variant("b", 0.3, 0.1, 0.35)] };
        let svg = figure(&budget);
        // Two segments per bar and two legend swatches.
        assert_eq!(svg.matches("<rect").count(), 2 * 2 + 2);
        assert!(svg.contains("all 0.600 · sum alone 0.700 (-0.100)"), "{svg}");
        // Names are escaped.
        assert!(svg.contains("&lt;errors.bow_mm&gt;") && !svg.contains("<errors.bow_mm>"), "{svg}");
        let mut page = String::new();
        section(&mut page, &budget);
        assert!(page.contains("The first 3 members") && page.contains("do not add up to the whole"), "{page}");
        assert!(page.contains("<td class=\"num outside\">0.500 / 0.200</td>"), "{page}");
        assert!(figure(&ErrorBudget { members: 0, sources: Vec::new(), variants: Vec::new() }).is_empty());
    }
}
