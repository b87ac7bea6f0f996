//! `index.html` of an ensemble: one self-contained page (inline CSS and SVG, the run
//! report's look and print CSS) with the reproduction rate of every conclusion and paper
//! star with its Clopper-Pearson interval, how often each conclusion is true and detected
//! when true, where each published number sits among the
//! members, the paper's effects among them (and which numbers were tuned), histograms of each variant's mean error over the members with the paper's
//! value and its percentile marked, and for a grid the rates per grid point, the point
//! where the paper is most typical and each parameter's effect. Text from input files is
//! escaped.

use std::fmt::Write as _;

use super::context::EnsembleContext;
use super::html_cells::{mm, percent, rate_cells};
use super::member::MemberRecord;
use crate::formats::ensemble_summary::{GridPoint, PaperPercentile, Point, Rate, StarSummary, Summary};
use crate::html::{REPORT_CSS, escape};

const EXTRA_CSS: &str = "
svg.hist { width: 100%; max-width: 330px; height: auto; display: block; }
svg.rate { width: 100%; max-width: 640px; height: auto; display: block; }
.bar { fill: #888; }
.paper-mark { stroke: #c00; stroke-width: 2; }
.axis { stroke: #222; stroke-width: 1; }
td.outside { font-weight: bold; }
tr.best td { background: #eee; }
svg text { font-family: \"Helvetica Neue\", Arial, sans-serif; font-size: 11px; fill: #111; }
";

fn star_name(s: &StarSummary) -> &'static str {
    match s.field.as_str() {
        "r_significant" => "Table I: error vs distance (r)",
        "ks_significant" => "Table II: distribution (KS)",
        "variance_significant" => "Table II: variance (Levene)",
        "mean_significant" => "Table II: mean (t)",
        _ => "Table III: PS (Conover)",
    }
}

/// A rate of the truth as one cell, its interval on hover; "—" where it is not defined.
fn truth_rate_cell(rate: Option<&Rate>) -> String {
    match rate {
        Some(r) => format!(
            "<td class=\"num\" title=\"interval {} – {}\">{} <small>({} of {})</small></td>",
            percent(r.ci[0]),
            percent(r.ci[1]),
            percent(r.fraction),
            r.count,
            r.of
        ),
        None => "<td class=\"num\">—</td>".into(),
    }
}

fn conclusions_table(out: &mut String, point: &Point, caption: &str) {
    let _ = write!(
        out,
        "<table class=\"data conclusions\"><caption>{}</caption><thead><tr><th>#</th><th>Conclusion (Section VI)</th><th class=\"num\">Supported in</th><th class=\"num\">Rate</th><th class=\"num\">Interval</th><th class=\"num\">Contradicted</th><th class=\"num\">Inconclusive</th><th class=\"num\">Not assessable</th></tr></thead><tbody>",
        escape(caption)
    );
    for v in &point.verdicts {
        let _ = write!(
            out,
            "<tr><td class=\"num\">{}</td><td>{}</td>{}<td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            v.number,
            escape(&v.claim),
            rate_cells(&v.supported),
            v.contradicted,
            v.inconclusive,
            v.not_assessable,
        );
    }
    out.push_str("</tbody></table>\n");
    // The truth beside the verdicts, in a table of its own: one table of twelve columns
    // does not fit the page.
    out.push_str(
        "<table class=\"data conclusions\"><caption>The same conclusions against the testbeds’ noise-free truth</caption><thead><tr><th>#</th>\
         <th class=\"num\">True in</th><th class=\"num\">Detected when true</th><th class=\"num\">Supported when false</th><th class=\"num\">Contradicted when true</th></tr></thead><tbody>",
    );
    for v in &point.verdicts {
        let _ = write!(
            out,
            "<tr><td class=\"num\">{}</td>{}{}{}{}</tr>",
            v.number,
            truth_rate_cell(v.true_rate.as_ref()),
            truth_rate_cell(v.detection_rate.as_ref()),
            truth_rate_cell(v.false_support_rate.as_ref()),
            truth_rate_cell(v.contradicted_when_true.as_ref())
        );
    }
    out.push_str("</tbody></table>\n");
}

fn stars_table(out: &mut String, point: &Point) {
    out.push_str(
        "<table class=\"data\"><caption>Every star of the paper’s Tables I–III: how often a member has it, and how often it agrees with the paper (the reproduction rate)</caption>\
         <thead><tr><th>Test</th><th>Variant</th><th>Paper</th><th class=\"num\">Members with the star</th><th class=\"num\">Agrees with the paper</th><th class=\"num\">Rate</th><th class=\"num\">Interval</th></tr></thead><tbody>",
    );
    for s in &point.stars {
        let paper = match s.paper {
            Some(true) => "<span class=\"star\">*</span>",
            Some(false) => "no star",
            None => "—",
        };
        let agree = match &s.agree {
            Some(rate) => rate_cells(rate),
            None => "<td class=\"num\">—</td><td class=\"num\"></td><td class=\"num\"></td>".into(),
        };
        let _ = write!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{paper}</td><td class=\"num\">{}</td>{agree}</tr>",
            star_name(s),
            escape(&s.label),
            percent(s.with_star.fraction)
        );
    }
    out.push_str("</tbody></table>\n");
}

/// The x range every histogram shares: the members' values of every variant and the
/// paper's; `None` without a finite value.
fn shared_range(values: &[Vec<f64>], papers: &[Option<f64>]) -> Option<(f64, f64)> {
    let all = values.iter().flatten().copied().chain(papers.iter().flatten().copied()).filter(|v| v.is_finite());
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    Some(if hi - lo < 1e-9 { (lo - 0.01, hi + 0.01) } else { (lo, hi) })
}

/// A histogram of `values` over `[lo, hi]` (the range every panel shares) with a count
/// axis, the paper's value marked and labelled with `percentile` (the members at or below
/// it).
fn histogram(values: &[f64], paper: Option<f64>, percentile: Option<f64>, (lo, hi): (f64, f64)) -> String {
    const W: f64 = 320.0;
    const H: f64 = 150.0;
    const BINS: usize = 24;
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return String::new();
    }
    let mut counts = [0usize; BINS];
    for v in &finite {
        let bin = (((v - lo) / (hi - lo)) * BINS as f64).floor().max(0.0) as usize;
        counts[bin.min(BINS - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let (left, bottom, plot_w, plot_h) = (34.0, H - 22.0, W - 42.0, H - 34.0);
    let x = |v: f64| left + (v - lo) / (hi - lo) * plot_w;
    let mut svg = format!("<svg class=\"hist\" viewBox=\"0 0 {W} {H}\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">");
    for (i, &c) in counts.iter().enumerate() {
        let h = c as f64 / top as f64 * plot_h;
        let _ = write!(
            svg,
            "<rect class=\"bar\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/>",
            left + i as f64 * plot_w / BINS as f64,
            bottom - h,
            plot_w / BINS as f64 - 1.0,
            h
        );
    }
    let _ = write!(svg, "<line class=\"axis\" x1=\"{left}\" y1=\"{bottom}\" x2=\"{:.2}\" y2=\"{bottom}\"/>", left + plot_w);
    // The count axis: members per bin, 0 and the tallest bin.
    let _ = write!(svg, "<line class=\"axis\" x1=\"{left}\" y1=\"{:.2}\" x2=\"{left}\" y2=\"{bottom}\"/>", bottom - plot_h);
    for (count, y) in [(0, bottom), (top, bottom - plot_h)] {
        let _ = write!(
            svg,
            "<line class=\"axis\" x1=\"{:.0}\" y1=\"{y:.2}\" x2=\"{left}\" y2=\"{y:.2}\"/><text x=\"{:.0}\" y=\"{:.2}\" text-anchor=\"end\">{count}</text>",
            left - 3.0,
            left - 5.0,
            y + 4.0
        );
    }
    let _ = write!(svg, "<text x=\"2\" y=\"{:.0}\" transform=\"rotate(-90 10 {:.0})\">members</text>", bottom - plot_h / 2.0 + 22.0, bottom - plot_h / 2.0);
    let _ = write!(svg, "<text x=\"{left}\" y=\"{:.0}\">{} mm</text>", H - 6.0, mm(lo));
    let _ = write!(svg, "<text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"end\">{} mm</text>", left + plot_w, H - 6.0, mm(hi));
    if let Some(p) = paper {
        let _ = write!(svg, "<line class=\"paper-mark\" x1=\"{0:.2}\" y1=\"10\" x2=\"{0:.2}\" y2=\"{bottom}\"/>", x(p));
        // Centred on the mark, but kept inside the plot near either end.
        let anchor = match (x(p) - left) / plot_w {
            f if f < 0.15 => "start",
            f if f > 0.85 => "end",
            _ => "middle",
        };
        let place = percentile.map_or(String::new(), |f| format!(" ({})", percent(f)));
        let _ = write!(svg, "<text x=\"{:.2}\" y=\"9\" text-anchor=\"{anchor}\">paper {}{place}</text>", x(p), mm(p));
    }
    svg.push_str("</svg>");
    svg
}

/// Each conclusion's rate against the one varied parameter.
fn rate_plot(summary: &Summary) -> String {
    const W: f64 = 640.0;
    const H: f64 = 220.0;
    let xs: Vec<f64> = summary.grid_points.iter().filter_map(|g| g.parameters.first().map(|p| p.value)).collect();
    let (lo, hi) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    if !(lo.is_finite() && hi.is_finite()) {
        return String::new();
    }
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (left, right, top, bottom) = (40.0, W - 150.0, 10.0, H - 30.0);
    let x = |v: f64| left + (v - lo) / span * (right - left);
    let y = |r: f64| bottom - r * (bottom - top);
    let mut svg = format!("<svg class=\"rate\" viewBox=\"0 0 {W} {H}\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">");
    let _ = write!(
        svg,
        "<line class=\"axis\" x1=\"{left}\" y1=\"{bottom}\" x2=\"{right}\" y2=\"{bottom}\"/><line class=\"axis\" x1=\"{left}\" y1=\"{top}\" x2=\"{left}\" y2=\"{bottom}\"/>"
    );
    let _ = write!(
        svg,
        "<text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"end\">100 %</text><text x=\"{:.0}\" y=\"{bottom:.0}\" text-anchor=\"end\">0 %</text>",
        left - 4.0,
        top + 8.0,
        left - 4.0
    );
    for v in &xs {
        let _ = write!(svg, "<text x=\"{:.1}\" y=\"{:.0}\" text-anchor=\"middle\">{v}</text>", x(*v), H - 12.0);
    }
    let dashes = ["", "6 3", "2 3", "8 3 2 3"];
    let count = summary.grid_points.first().map_or(0, |g| g.point.verdicts.len());
    for k in 0..count {
        let points: Vec<String> = summary
            .grid_points
            .iter()
            .zip(&xs)
            .filter_map(|(g, &v)| g.point.verdicts.get(k).map(|c| format!("{:.1},{:.1}", x(v), y(c.supported.fraction))))
            .collect();
        let _ = write!(
            svg,
            "<polyline fill=\"none\" stroke=\"#222\" stroke-width=\"1.6\" stroke-dasharray=\"{}\" points=\"{}\"/>",
            dashes[k % dashes.len()],
            points.join(" ")
        );
        let ly = top + 14.0 + 16.0 * k as f64;
        let _ = write!(
            svg,
            "<line x1=\"{:.0}\" y1=\"{ly:.0}\" x2=\"{:.0}\" y2=\"{ly:.0}\" stroke=\"#222\" stroke-width=\"1.6\" stroke-dasharray=\"{}\"/><text x=\"{:.0}\" y=\"{:.0}\">conclusion {}</text>",
            right + 12.0,
            right + 40.0,
            dashes[k % dashes.len()],
            right + 46.0,
            ly + 4.0,
            k + 1
        );
    }
    svg.push_str("</svg>");
    svg
}

/// Each sweep's curve across the members: the spread of the members' medians per size,
/// how often one more site lowered it, and where the knee falls.
fn sweeps_section(out: &mut String, summary: &Summary) {
    if summary.sweeps.is_empty() {
        return;
    }
    // The sweeps are summarised over every member: on a grid that pools its points.
    if !summary.grid_points.is_empty() {
        out.push_str(
            "<section id=\"sweeps\">\n<h2>How many points: the sweeps across testbeds</h2>\n<p>Not shown on a grid: the sweeps’ rates are summarised over every member, \
             which here pools the grid’s points (<code>summary.json</code>, <code>sweeps</code>); the ensemble of the committed testbed alone gives them.</p>\n</section>\n",
        );
        return;
    }
    out.push_str(
        "<section id=\"sweeps\">\n<h2>How many points: the sweeps across testbeds</h2>\n<p>Each member fits the experiment’s sweeps on its own testbed, \
         every subset scored only at the sites it did not train on; the table gives, per number of training sites, the spread of the members’ median held-out errors \
         and the share of members whose median fell from the size before.</p>\n",
    );
    for s in &summary.sweeps {
        let _ = writeln!(
            out,
            "<table><caption>Sweep <code>{}</code> ({}, at most {} fits per size and member)</caption>\n<thead><tr><th>sites</th><th class=\"num\">median held-out error 5 / 50 / 95 % (mm)</th><th class=\"num\">lower than one site fewer</th><th class=\"num\">%</th><th class=\"num\">interval</th></tr></thead><tbody>",
            escape(&s.id),
            escape(&s.method),
            s.max_subsets
        );
        for z in &s.sizes {
            let spread = z.median_mm.map_or("n/a".to_string(), |q| format!("{} / {} / {}", mm(q.q05), mm(q.q50), mm(q.q95)));
            let rate = z.fraction_lower.as_ref().map_or("<td class=\"num\">-</td><td class=\"num\">-</td><td class=\"num\">-</td>".to_string(), rate_cells);
            let _ = writeln!(out, "<tr><td>{}</td><td class=\"num\">{spread}</td>{rate}</tr>", z.size);
        }
        out.push_str("</tbody></table>\n");
        if let Some(best) = s.rules.iter().filter_map(|r| r.best_fraction.map(|q| (r, q))).max_by(|a, b| a.1.q50.total_cmp(&b.1.q50)) {
            let (rule, q) = best;
            let consistent = s.rules.iter().filter(|r| r.consistent.count > 0).count();
            let _ = writeln!(
                out,
                "<p>Ordering the three points by the triangle’s shape: the rule most often best across testbeds, “{}”, picks a triple’s best order in a median {} of triples (5–95 %: {} – {}; 1 in 6 by chance); {}.</p>",
                escape(&rule.rule),
                percent(q.q50),
                percent(q.q05),
                percent(q.q95),
                if consistent == 0 {
                    "no rule wins consistently (picks the best order in half the triples or more) on any testbed".to_string()
                } else {
                    format!("{consistent} of the six rules win consistently on some testbeds ({} of members for this one)", percent(rule.consistent.fraction))
                }
            );
        }
        if !s.knee.is_empty() {
            let knees: Vec<String> = s.knee.iter().map(|(size, f)| format!("{size} sites in {}", percent(*f))).collect();
            let _ = writeln!(out, "<p>Knee (the fewest sites whose median is within 5 % of the largest size’s): {} of members.</p>", knees.join(", "));
        }
    }
    out.push_str("</section>\n");
}

/// What a published number is, in the paper's words.
fn number_name(table: &str, field: &str) -> String {
    match (table, field) {
        ("table1", "r") => "Table I r".into(),
        ("table2", "mean_mm") => "Table II mean (mm)".into(),
        ("table2", "variance_mm2") => "Table II variance (mm²)".into(),
        ("table3", "max_mm") => "Table III max (mm)".into(),
        ("table3", "successes") => "Table III successes".into(),
        ("table3", "ps") => "Table III PS".into(),
        ("section5", "r_max_error") => "Section V r, success against max error".into(),
        ("section5", "r_mean_error") => "Section V r, success against mean error".into(),
        _ => format!("{table} {field}"),
    }
}

fn paper_value(field: &str, x: f64) -> String {
    if field == "successes" { format!("{x:.0}") } else { mm(x) }
}

/// Three significant digits, for slopes whose units differ by orders of magnitude.
fn significant(x: f64) -> String {
    if !x.is_finite() {
        return "n/a".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let decimals = (2 - x.abs().log10().floor() as i64).clamp(0, 12) as usize;
    format!("{x:.decimals$}")
}

fn is_mean(p: &PaperPercentile) -> bool {
    p.table == "table2" && p.field == "mean_mm"
}

fn point_name(g: &GridPoint) -> String {
    g.parameters.iter().map(|p| format!("{} = {}", p.parameter, p.value)).collect::<Vec<_>>().join(", ")
}

fn labels(context: &EnsembleContext, ids: &[String]) -> String {
    ids.iter().map(|id| escape(context.label(id))).collect::<Vec<_>>().join(", ")
}

/// `points` (indices into the grid points) in few words: as the values they span when
/// they are every combination of them, else the first few by name.
fn describe_points(context: &EnsembleContext, summary: &Summary, points: &[usize]) -> String {
    let spans: Vec<Vec<f64>> = (0..context.grid.len())
        .map(|j| {
            let mut values: Vec<f64> = Vec::new();
            for &i in points {
                let v = summary.grid_points[i].parameters[j].value;
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            values
        })
        .collect();
    let combinations: usize = spans.iter().map(Vec::len).product();
    if combinations == points.len() {
        let limits: Vec<String> = context
            .grid
            .iter()
            .zip(&spans)
            .filter(|(g, values)| values.len() < g.values.len())
            .map(|(g, values)| format!("{} ∈ {{{}}}", escape(&g.parameter), values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")))
            .collect();
        return if limits.is_empty() { "every grid point".into() } else { format!("every point with {}", limits.join(" and ")) };
    }
    const SHOWN: usize = 4;
    let mut named: Vec<String> = points.iter().take(SHOWN).map(|&i| escape(&point_name(&summary.grid_points[i]))).collect();
    if points.len() > SHOWN {
        named.push(format!("and {} more (summary.json, <code>grid_typicality.all_typical_at</code>)", points.len() - SHOWN));
    }
    named.join("; ")
}

/// Every compared number as a cell of its variant's row (Section V's below the table).
fn percentiles_section(out: &mut String, context: &EnsembleContext, summary: &Summary) {
    let all = &summary.all.paper_percentiles;
    if all.is_empty() && summary.paper_percentiles_skipped.is_empty() {
        return;
    }
    out.push_str(
        "<section id=\"paper-place\">\n<h2>Where the paper sits among the testbeds</h2>\n<p>For every number the paper publishes that a member computes, \
         the share of members at or below the paper’s value (F) and the paper’s value below it. The typicality is 2 min(F, G), capped at 1, where G is the share \
         at or above the paper’s value: ties with the paper count in both tails. Without ties G = 1 − F and the typicality is 2 min(F, 1 − F); with ties the two \
         differ, and F = 100 % is not atypical when the members equal the paper’s value (a success count of 160 of 160 that most members share has F = 100 % \
         and G above 50 %, so typicality 1; such cells are marked “tied”), while it is 0 when every member lies below it. \
         <b>Bold</b> cells lie outside the members’ central 95 % (typicality below 0.05).</p>\n",
    );
    if !summary.grid_points.is_empty() {
        out.push_str(
            "<p>On a grid the members of different points are not one population, so nothing here is pooled over the grid: each point’s place of the paper \
             is in the table of typicality per grid point below, and every number per point in <code>summary.json</code>, <code>grid_points[i].paper_percentiles</code>.</p>\n",
        );
        for k in &summary.paper_percentiles_skipped {
            let row = k.row.as_deref().map_or(String::new(), |r| format!(" {}", escape(r)));
            let paper = k.paper.map_or(String::new(), |v| format!(" (paper {})", paper_value(&k.field, v)));
            let _ = writeln!(out, "<p class=\"note\">Not compared: {}{row}{paper}: {}.</p>", number_name(&k.table, &k.field), escape(&k.reason));
        }
        out.push_str("</section>\n");
        return;
    }
    let mut columns: Vec<(&str, &str)> = Vec::new();
    for p in all.iter().filter(|p| p.variant.is_some()) {
        if !columns.contains(&(p.table.as_str(), p.field.as_str())) {
            columns.push((p.table.as_str(), p.field.as_str()));
        }
    }
    if !columns.is_empty() {
        let over = if summary.grid_points.is_empty() { "" } else { " (every grid point together)" };
        let _ = write!(out, "<table class=\"data percentiles\"><caption>Members at or below the paper’s value{over}</caption><thead><tr><th>Variant</th>");
        for (table, field) in &columns {
            let _ = write!(out, "<th class=\"num\">{}</th>", number_name(table, field));
        }
        out.push_str("</tr></thead><tbody>");
        for v in &context.variants {
            let _ = write!(out, "<tr><td>{}</td>", escape(&v.label));
            for (table, field) in &columns {
                match all.iter().find(|p| p.variant.as_deref() == Some(v.id.as_str()) && p.table == *table && p.field == *field) {
                    Some(p) => {
                        // F at an end with a typical value: the members tie with the paper.
                        let tied = (p.fraction_at_or_below >= 1.0 || p.fraction_at_or_below <= 0.0) && p.typicality >= 0.05;
                        let _ = write!(
                            out,
                            "<td class=\"num{}\">{}{}<br><small>paper {}</small></td>",
                            if p.outside_central_95 { " outside" } else { "" },
                            percent(p.fraction_at_or_below),
                            if tied { format!(" <small>tied, typicality {:.2}</small>", p.typicality) } else { String::new() },
                            paper_value(&p.field, p.paper)
                        );
                    }
                    None => out.push_str("<td class=\"num\">—</td>"),
                }
            }
            out.push_str("</tr>");
        }
        out.push_str("</tbody></table>\n");
    }
    for p in all.iter().filter(|p| p.variant.is_none()) {
        let without = summary.all.paper_percentiles_without.iter().find(|w| w.table == p.table && w.field == p.field && w.variant.is_none());
        let of = without.map_or(String::new(), |w| format!(" of the {} members that have it", w.of - w.members));
        let _ = writeln!(
            out,
            "<p>{}: paper {}, members at or below it {}{of}, typicality {:.3}{}.</p>",
            number_name(&p.table, &p.field),
            paper_value(&p.field, p.paper),
            percent(p.fraction_at_or_below),
            p.typicality,
            if p.outside_central_95 { ", outside the central 95 %" } else { "" }
        );
    }
    for w in &summary.all.paper_percentiles_without {
        let row = w.variant.as_deref().map_or(String::new(), |v| format!(" of {}", escape(context.label(v))));
        let _ = writeln!(
            out,
            "<p class=\"note\">Left out of {}{row}: {} of the {} members ({}): {}.</p>",
            number_name(&w.table, &w.field),
            w.members,
            w.of,
            percent(w.members as f64 / w.of.max(1) as f64),
            escape(&w.reason)
        );
    }
    let outside: Vec<&PaperPercentile> = all.iter().filter(|p| p.outside_central_95).collect();
    let means: Vec<&PaperPercentile> = all.iter().filter(|p| is_mean(p)).collect();
    let means_outside: Vec<String> =
        means.iter().filter(|p| p.outside_central_95).map(|p| escape(context.label(p.variant.as_deref().unwrap_or_default()))).collect();
    let _ = write!(
        out,
        "<p>Outside the members’ central 95 %: {} of the {} numbers compared; of the {} Table II means, {}.",
        outside.len(),
        all.len(),
        means.len(),
        if means_outside.is_empty() { "none".to_string() } else { means_outside.join(", ") }
    );
    if let Some(joint) = summary.all.joint_typicality {
        let _ = write!(
            out,
            " Joint typicality of the Table II means together over every member: {joint:.3} ({}).",
            if joint >= 0.05 { "typical of these testbeds" } else { "below 0.05: together they are not typical of these testbeds" }
        );
    }
    out.push_str("</p>\n");
    for k in &summary.paper_percentiles_skipped {
        let row = k.row.as_deref().map_or(String::new(), |r| format!(" {}", escape(r)));
        let paper = k.paper.map_or(String::new(), |v| format!(" (paper {})", paper_value(&k.field, v)));
        let _ = writeln!(out, "<p class=\"note\">Not compared: {}{row}{paper}: {}.</p>", number_name(&k.table, &k.field), escape(&k.reason));
    }
    out.push_str("</section>\n");
}

/// The joint table, the most typical point, whether any point makes both groups typical,
/// and each parameter's effect on the medians.
fn typicality_section(out: &mut String, context: &EnsembleContext, summary: &Summary) {
    let Some(grid) = &summary.grid_typicality else { return };
    out.push_str("<section id=\"typical\">\n<h2>Which testbeds make the paper typical</h2>\n");
    if let Some(note) = &grid.note {
        let _ = writeln!(out, "<p class=\"note\">{}.</p>", escape(note));
    } else {
        if let (Some(i), Some(joint)) = (grid.most_typical_point, grid.joint_typicality) {
            let g = &summary.grid_points[i];
            let typical = g.point.paper_percentiles.iter().filter(|p| is_mean(p) && !p.outside_central_95).count();
            let means = g.point.paper_percentiles.iter().filter(|p| is_mean(p)).count();
            let _ = writeln!(
                out,
                "<p>The paper is most typical at <b>{}</b>: joint typicality {joint:.3} of its Table II means ({typical} of the {means} typical on their own).</p>",
                escape(&point_name(g))
            );
            if let (Some(ci), Some(b)) = (g.joint_typicality_ci, &grid.bootstrap) {
                let others = &grid.not_distinguishable_from_best;
                let _ = writeln!(
                    out,
                    "<p>With {} members a point, that is a Monte Carlo estimate: its {} bootstrap interval over the members is [{:.3}, {:.3}] ({} resamples of the seeds, \
                     the same resample at every point). {} of the other {} points have an interval that overlaps it: they are <i>not distinguishable</i> from the most \
                     typical point with this many members{}.</p>",
                    g.point.members,
                    percent(b.confidence),
                    ci[0],
                    ci[1],
                    b.resamples,
                    others.len(),
                    summary.grid_points.len().saturating_sub(1),
                    if others.is_empty() { String::new() } else { " (marked “≈ best” in the table)".to_string() }
                );
            }
        }
        let (three, refined) = (labels(context, &grid.three_point), labels(context, &grid.refined));
        let points = summary.grid_points.len();
        if grid.all_typical_at.is_empty() {
            let _ = writeln!(
                out,
                "<p>No grid point makes the three-point results ({three}) and the refined results ({refined}) typical at once: the three-point results are typical at {} of {points} points, the refined results at {}.</p>",
                grid.three_point_typical_at.len(),
                grid.refined_typical_at.len()
            );
        } else {
            let _ = writeln!(
                out,
                "<p>At {} of {points} grid points the three-point results ({three}) and the refined results ({refined}) are all typical at once: {}.</p>",
                grid.all_typical_at.len(),
                describe_points(context, summary, &grid.all_typical_at)
            );
        }
        let means: Vec<&PaperPercentile> = summary.all.paper_percentiles.iter().filter(|p| is_mean(p)).collect();
        out.push_str("<table class=\"data joint\"><caption>Typicality of each Table II mean per grid point, and of the means together (bold: below 0.05)</caption><thead><tr>");
        for g in &context.grid {
            // The parameter's last name only: the full dotted name on hover.
            let short = g.parameter.rsplit('.').next().unwrap_or(&g.parameter);
            let _ = write!(out, "<th class=\"num\" title=\"{}\">{}</th>", escape(&g.parameter), escape(short));
        }
        for p in &means {
            let _ = write!(out, "<th class=\"num\">{}</th>", escape(context.label(p.variant.as_deref().unwrap_or_default())));
        }
        out.push_str("<th class=\"num\">joint <small>(bootstrap interval)</small></th></tr></thead><tbody>");
        for (i, g) in summary.grid_points.iter().enumerate() {
            let _ = write!(out, "<tr{}>", if grid.most_typical_point == Some(i) { " class=\"best\"" } else { "" });
            for p in &g.parameters {
                let _ = write!(out, "<td class=\"num\">{}</td>", p.value);
            }
            for m in &means {
                match g.point.paper_percentiles.iter().find(|p| is_mean(p) && p.variant == m.variant) {
                    Some(p) => {
                        let _ = write!(out, "<td class=\"num{}\">{:.2}</td>", if p.outside_central_95 { " outside" } else { "" }, p.typicality);
                    }
                    None => out.push_str("<td class=\"num\">—</td>"),
                }
            }
            let mark = match (grid.most_typical_point == Some(i), g.not_distinguishable_from_best) {
                (true, _) => " best",
                (false, Some(true)) => " ≈ best",
                _ => "",
            };
            let interval = g.joint_typicality_ci.map_or(String::new(), |ci| format!("<br><small>[{:.2}, {:.2}]{mark}</small>", ci[0], ci[1]));
            match g.point.joint_typicality {
                Some(j) => {
                    let _ = write!(out, "<td class=\"num{}\">{j:.3}{interval}</td>", if j < 0.05 { " outside" } else { "" });
                }
                None => out.push_str("<td class=\"num\">—</td>"),
            }
            out.push_str("</tr>");
        }
        out.push_str("</tbody></table>\n");
    }
    if !summary.sensitivity.is_empty() {
        out.push_str(
            "<table class=\"data sensitivity\"><caption>What moves each variant’s median mean error: the least-squares slope of the grid points’ medians on each parameter \
             (mm per unit), in brackets the change over the grid’s range (mm); bold, the largest change</caption><thead><tr><th>Variant</th>",
        );
        for g in &context.grid {
            let _ = write!(out, "<th class=\"num\">{}</th>", escape(&g.parameter));
        }
        out.push_str("</tr></thead><tbody>");
        for s in &summary.sensitivity {
            let _ = write!(out, "<tr><td>{}</td>", escape(&s.label));
            for p in &s.by_parameter {
                let strongest = s.strongest.as_deref() == Some(p.parameter.as_str());
                let text = match (p.slope_mm_per_unit, p.change_over_grid_mm) {
                    (Some(slope), Some(change)) => format!("{} ({change:+.3})", significant(slope)),
                    _ => "—".into(),
                };
                let _ = write!(out, "<td class=\"num{}\">{text}</td>", if strongest { " outside" } else { "" });
            }
            out.push_str("</tr>");
        }
        out.push_str("</tbody></table>\n");
    }
    out.push_str("</section>\n");
}

/// A tuned quantity (`table.field`) in words, with how many of its numbers the members
/// compute: "the 7 Table II mean (mm) values".
fn tuned_name(summary: &Summary, tuned: &str) -> String {
    let (table, field) = tuned.split_once('.').unwrap_or((tuned, ""));
    let numbers = summary.all.paper_percentiles.iter().filter(|p| p.table == table && p.field == field).count();
    format!("the {numbers} {} values", number_name(table, field))
}

/// The paper's effects among the members, and which numbers were tuned (they were not).
fn effects_section(out: &mut String, context: &EnsembleContext, summary: &Summary) {
    // Pooled over a grid's points the shares would mix testbeds of different sizes.
    if summary.paper_effects.is_empty() || !summary.grid_points.is_empty() {
        return;
    }
    out.push_str(
        "<section id=\"paper-effects\">\n<h2>The paper’s effects among the testbeds</h2>\n<p>For each contrast a conclusion compares and each Table II pair the paper stars, \
         the paper’s gain (its Table II mean of the second variant minus that of the first), the members’ median gain and the share of members whose gain is at least the paper’s.</p>\n",
    );
    let tuned = if summary.tuned.is_empty() {
        "nothing named (the ensemble file has no <code>tuned</code>)".to_string()
    } else {
        summary.tuned.iter().map(|t| tuned_name(summary, t)).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(
        out,
        "<p>Tuned to be typical: {tuned} (the testbed’s sizes were chosen for them); not used in the tuning: the effects below, so where they sit among the members is the testbeds’ own evidence.</p>"
    );
    let over = if summary.grid_points.is_empty() { "" } else { " (every grid point together)" };
    let _ = write!(
        out,
        "<table class=\"data effects\"><caption>The paper’s gains in mean error among the members{over}</caption><thead><tr><th>Contrast</th><th>From</th>\
         <th class=\"num\">Paper’s gain (mm)</th><th class=\"num\">Testbeds’ median gain (mm)</th><th class=\"num\">Members with at least the paper’s gain</th></tr></thead><tbody>"
    );
    for e in &summary.paper_effects {
        let _ = write!(
            out,
            "<tr><td>{} vs {}</td><td>{}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:.3}</td><td class=\"num\">{}</td></tr>",
            escape(context.label(&e.a)),
            escape(context.label(&e.b)),
            escape(&e.source),
            e.paper_diff_mm,
            e.median_diff_mm,
            percent(e.fraction_at_least)
        );
    }
    out.push_str("</tbody></table>\n</section>\n");
}

pub fn render(context: &EnsembleContext, summary: &Summary, records: &[MemberRecord]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<meta name=\"generator\" content=\"regpipe {}\">\n<title>{} · regpipe ensemble</title>\n<style>\n{REPORT_CSS}{EXTRA_CSS}{}</style>\n</head>\n<body>\n",
        escape(&context.regpipe_version),
        escape(&context.title),
        super::html_budget::CSS
    );
    let grid_text = if context.grid.is_empty() {
        "no grid: every member uses the testbed's own parameters".to_string()
    } else {
        context
            .grid
            .iter()
            .map(|g| format!("{} ∈ {{{}}}", escape(&g.parameter), g.values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")))
            .collect::<Vec<_>>()
            .join("; ")
    };
    let _ = write!(
        out,
        "<header>\n<h1>{}</h1>\n<p class=\"meta\">Ensemble <code>{}</code> from <code>{}</code> · testbed <code>{}</code> · experiment <code>{}</code> · regpipe {}</p>\n\
         <p class=\"meta\">{} members: seeds {} to {} ({} per grid point); {grid_text}. Confidence level {} for every interval (two-sided Clopper-Pearson).</p>\n</header>\n",
        escape(&context.title),
        escape(&context.id),
        escape(&context.ensemble_file),
        escape(&context.testbed),
        escape(&context.experiment),
        escape(&context.regpipe_version),
        summary.all.members,
        context.seeds.first,
        context.seeds.first + context.seeds.count.saturating_sub(1),
        context.seeds.count,
        percent(context.confidence)
    );
    // With links, the links are what the ensemble is about: they come first.
    let links_first = if summary.links.is_empty() { "" } else { "<a href=\"#links\">Robot to robot</a> · " };
    let _ = write!(out, "<nav class=\"toc\" aria-label=\"Contents\">{links_first}<a href=\"#conclusions\">Conclusions</a>");
    if summary.grid_points.is_empty() {
        out.push_str(" · <a href=\"#stars\">Stars</a>");
    }
    if !summary.all.paper_percentiles.is_empty() || !summary.paper_percentiles_skipped.is_empty() {
        out.push_str(" · <a href=\"#paper-place\">Where the paper sits</a>");
    }
    if !summary.paper_effects.is_empty() && summary.grid_points.is_empty() {
        out.push_str(" · <a href=\"#paper-effects\">The paper’s effects</a>");
    }
    out.push_str(" · <a href=\"#errors\">Mean errors</a>");
    if summary.budget.is_some() {
        out.push_str(" · <a href=\"#budget\">Error budget</a>");
    }
    if !summary.sweeps.is_empty() {
        out.push_str(" · <a href=\"#sweeps\">Sweeps</a>");
    }
    if summary.grid_typicality.is_some() {
        out.push_str(" · <a href=\"#typical\">Typical testbeds</a>");
    }
    if !summary.grid_points.is_empty() {
        out.push_str(" · <a href=\"#grid\">Grid</a>");
    }
    out.push_str("</nav>\n");
    super::html_links::section(&mut out, summary);
    let _ = write!(
        out,
        "<section id=\"conclusions\">\n<h2>How often the paper’s conclusions hold</h2>\n<p>Each member is one simulated testbed (its own draw of the arm’s kinematic errors, \
         the plate and the seating noise) run through the experiment’s whole study{}. \
         A conclusion is judged on each member by the same rule as in the run report.</p>\n\
         <p id=\"truth\">“True in” counts the members where the claim holds: its own contrasts, on the same sites, compared on the noise-free \
         errors (the member’s fits scored at the seatings its testbed would report without seating noise) by more than the smallest \
         difference that matters; conclusion 4, a correlation with random peg-in-hole outcomes, has no such truth. “Supported” is what the \
         paper’s design (its sites, reps and test) detects, so “detected when true” is that design’s power and “supported when false” its \
         false alarms: neither is how often the claim is true.</p>\n",
        if context.peg_trials { ", with peg-in-hole outcomes from the capture model" } else { "" }
    );
    if summary.grid_points.is_empty() {
        conclusions_table(&mut out, &summary.all, "The Section VI conclusions over every member");
        out.push_str("</section>\n<section id=\"stars\">\n<h2>The paper’s stars</h2>\n");
        stars_table(&mut out, &summary.all);
        out.push_str("</section>\n");
    } else {
        let _ = writeln!(
            out,
            "<p id=\"common-seeds\">Every grid point uses the same {} seeds ({} to {}): member i of each point draws its arm, plate and seating noise from the same \
             random streams, only the varied sizes differ (common random numbers). That makes the differences between points far more precise than independent \
             samples would, but the points are not independent: a rate pooled over the {} points would count each seed {} times, mixing testbeds of different sizes, \
             and one unusual seed moves every point alike. So no rate is pooled over the grid on this page: the conclusions are counted per point \
             (<a href=\"#grid\">below</a>), the stars per point in <code>summary.json</code> (<code>grid_points[i].stars</code>), and each point’s joint typicality \
             comes with a bootstrap interval over its members.</p>",
            context.seeds.count,
            context.seeds.first,
            context.seeds.first + context.seeds.count.saturating_sub(1),
            summary.grid_points.len(),
            summary.grid_points.len()
        );
        out.push_str("</section>\n");
    }
    percentiles_section(&mut out, context, summary);
    effects_section(&mut out, context, summary);
    out.push_str("<section id=\"errors\">\n<h2>Mean error per variant over the members</h2>\n<p>Histograms of each variant’s mean error (Table II) over all members, on one millimetre scale for every panel, the height the members per bin; the red line is the paper’s value");
    if summary.grid_points.is_empty() {
        out.push_str(", labelled in brackets with the share of members at or below it.</p>\n");
    } else {
        out.push_str(". On this grid every point’s members are drawn together (a mixture of the points), so the share below the paper is not shown: it is per point in <code>summary.json</code>.</p>\n");
    }
    out.push_str("<div class=\"cards\">\n");
    let values: Vec<Vec<f64>> =
        (0..summary.all.variants.len()).map(|i| records.iter().filter_map(|r| r.variants.get(i).map(|x| x.mean_mm)).collect()).collect();
    let papers: Vec<Option<f64>> = summary.all.variants.iter().map(|v| v.paper_mean_mm).collect();
    let range = shared_range(&values, &papers).unwrap_or((0.0, 1.0));
    for (i, v) in summary.all.variants.iter().enumerate() {
        // On a grid the members' share below the paper mixes the points: not shown.
        let percentile = summary
            .all
            .paper_percentiles
            .iter()
            .find(|p| is_mean(p) && p.variant.as_deref() == Some(v.variant.as_str()))
            .map(|p| p.fraction_at_or_below)
            .filter(|_| summary.grid_points.is_empty());
        let _ = writeln!(
            out,
            "<div class=\"card\"><h3>{} <small>mean error</small></h3>{}<p>5 / 50 / 95 %: {} / {} / {} mm{}</p><p>max error 5 / 50 / 95 %: {} / {} / {} mm{}</p></div>",
            escape(&v.label),
            histogram(&values[i], v.paper_mean_mm, percentile, range),
            mm(v.mean_mm.q05),
            mm(v.mean_mm.q50),
            mm(v.mean_mm.q95),
            v.paper_mean_mm.map_or(String::new(), |p| format!(" (paper {})", mm(p))),
            mm(v.max_mm.q05),
            mm(v.max_mm.q50),
            mm(v.max_mm.q95),
            v.paper_max_mm.map_or(String::new(), |p| format!(" (paper {})", mm(p))),
        );
    }
    out.push_str("</div>\n</section>\n");
    if let Some(budget) = &summary.budget {
        super::html_budget::section(&mut out, budget);
    }
    sweeps_section(&mut out, summary);
    typicality_section(&mut out, context, summary);
    if !summary.grid_points.is_empty() {
        out.push_str("<section id=\"grid\">\n<h2>Conclusions against the varied parameters</h2>\n");
        if context.grid.len() == 1 {
            let _ = writeln!(
                out,
                "<figure><div class=\"svg\">{}</div><figcaption>Rate of “supported” per conclusion against {}.</figcaption></figure>",
                rate_plot(summary),
                escape(&context.grid[0].parameter)
            );
        }
        for g in &summary.grid_points {
            let caption = g.parameters.iter().map(|p| format!("{} = {}", p.parameter, p.value)).collect::<Vec<_>>().join(", ");
            conclusions_table(&mut out, &g.point, &format!("{caption} ({} members)", g.point.members));
        }
        out.push_str("</section>\n");
    }
    let _ = write!(
        out,
        "<footer><p>regpipe {} · inputs {} · members.parquet and members.csv hold one row per member and variant; summary.json every rate above.</p></footer>\n</body>\n</html>\n",
        escape(&context.regpipe_version),
        escape(&context.fingerprint)
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_histogram_has_one_bar_per_bin_a_count_axis_and_marks_the_paper() {
        let range = shared_range(&[vec![0.1, 0.2, 0.2, 0.3]], &[Some(0.25)]).unwrap();
        assert_eq!(range, (0.1, 0.3));
        let svg = histogram(&[0.1, 0.2, 0.2, 0.3], Some(0.25), Some(0.75), range);
        assert_eq!(svg.matches("<rect").count(), 24);
        assert!(svg.contains("paper 0.250 (75.0 %)"), "{svg}");
        // The tallest bin holds the two 0.2s: the axis reads 0 and 2.
        assert!(svg.contains(">0</text>") && svg.contains(">2</text>") && svg.contains(">members</text>"), "{svg}");
        assert!(histogram(&[0.1], Some(0.25), None, (0.1, 0.25)).contains("paper 0.250</text>"));
        assert!(histogram(&[], None, None, (0.0, 1.0)).is_empty());
    }

    #[test]
    fn every_panel_shares_one_range() {
        let values = [vec![0.4, 0.5], vec![0.9, 1.2]];
        let range = shared_range(&values, &[Some(0.3), None]).unwrap();
        assert_eq!(range, (0.3, 1.2));
        let (a, b) = (histogram(&values[0], Some(0.3), None, range), histogram(&values[1], None, None, range));
        for svg in [a, b] {
            assert!(svg.contains(">0.300 mm</text>") && svg.contains(">1.200 mm</text>"), "{svg}");
        }
        assert_eq!(shared_range(&[vec![f64::NAN]], &[None]), None);
    }
}
