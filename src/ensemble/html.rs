//! `index.html` of an ensemble: one self-contained page (inline CSS and SVG, the run
//! report's look and print CSS) with the reproduction rate of every conclusion and paper
//! star with its Clopper-Pearson interval, histograms of each variant's mean error over
//! the members with the paper's value marked, and for a grid the rates per grid point.
//! Text from input files is escaped.

use std::fmt::Write as _;

use super::context::EnsembleContext;
use super::member::MemberRecord;
use super::summary::{Point, Rate, StarSummary, Summary};

const CSS: &str = include_str!("../report/templates/report.css");

const EXTRA_CSS: &str = "
svg.hist { width: 100%; max-width: 330px; height: auto; display: block; }
svg.rate { width: 100%; max-width: 640px; height: auto; display: block; }
.bar { fill: #888; }
.paper-mark { stroke: #c00; stroke-width: 2; }
.axis { stroke: #222; stroke-width: 1; }
svg text { font-family: \"Helvetica Neue\", Arial, sans-serif; font-size: 11px; fill: #111; }
";

pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn percent(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn rate_cells(rate: &Rate) -> String {
    format!(
        "<td class=\"num\">{} of {}</td><td class=\"num\">{}</td><td class=\"num\">{} – {}</td>",
        rate.count,
        rate.of,
        percent(rate.fraction),
        percent(rate.ci[0]),
        percent(rate.ci[1])
    )
}

fn mm(x: f64) -> String {
    if x.is_finite() { format!("{x:.3}") } else { "n/a".into() }
}

fn star_name(s: &StarSummary) -> &'static str {
    match s.field.as_str() {
        "r_significant" => "Table I: error vs distance (r)",
        "ks_significant" => "Table II: distribution (KS)",
        "variance_significant" => "Table II: variance (Levene)",
        "mean_significant" => "Table II: mean (t)",
        _ => "Table III: PS (Conover)",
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
            v.not_assessable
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

/// A histogram of `values` with the paper's value marked.
fn histogram(values: &[f64], paper: Option<f64>) -> String {
    const W: f64 = 320.0;
    const H: f64 = 150.0;
    const BINS: usize = 24;
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let mut lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if let Some(p) = paper {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return String::new();
    }
    if hi - lo < 1e-9 {
        lo -= 0.01;
        hi += 0.01;
    }
    let mut counts = [0usize; BINS];
    for v in &finite {
        let bin = (((v - lo) / (hi - lo)) * BINS as f64).floor() as usize;
        counts[bin.min(BINS - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let (left, bottom, plot_w, plot_h) = (8.0, H - 22.0, W - 16.0, H - 34.0);
    let x = |v: f64| left + (v - lo) / (hi - lo) * plot_w;
    let mut svg = format!("<svg class=\"hist\" viewBox=\"0 0 {W} {H}\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">");
    for (i, &c) in counts.iter().enumerate() {
        let h = c as f64 / top * plot_h;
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
        let _ = write!(svg, "<text x=\"{:.2}\" y=\"9\" text-anchor=\"{anchor}\">paper {}</text>", x(p), mm(p));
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

pub fn render(context: &EnsembleContext, summary: &Summary, records: &[MemberRecord]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<meta name=\"generator\" content=\"regpipe {}\">\n<title>{} · regpipe ensemble</title>\n<style>\n{CSS}{EXTRA_CSS}</style>\n</head>\n<body>\n",
        escape(&context.regpipe_version),
        escape(&context.title)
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
    out.push_str("<nav class=\"toc\" aria-label=\"Contents\"><a href=\"#conclusions\">Conclusions</a> · <a href=\"#stars\">Stars</a> · <a href=\"#errors\">Mean errors</a>");
    if !summary.sweeps.is_empty() {
        out.push_str(" · <a href=\"#sweeps\">Sweeps</a>");
    }
    if !summary.grid_points.is_empty() {
        out.push_str(" · <a href=\"#grid\">Grid</a>");
    }
    out.push_str("</nav>\n");
    out.push_str(
        "<section id=\"conclusions\">\n<h2>How often the paper’s conclusions hold</h2>\n<p>Each member is one simulated testbed (its own draw of the arm’s kinematic errors, \
         the plate and the seating noise) run through the experiment’s whole study, with peg-in-hole outcomes from the capture model. \
         A conclusion is judged on each member by the same rule as in the run report.</p>\n",
    );
    conclusions_table(&mut out, &summary.all, "The Section VI conclusions over every member");
    out.push_str("</section>\n<section id=\"stars\">\n<h2>The paper’s stars</h2>\n");
    stars_table(&mut out, &summary.all);
    out.push_str("</section>\n<section id=\"errors\">\n<h2>Mean error per variant over the members</h2>\n<p>Histograms of each variant’s mean error (Table II) over all members; the red line is the paper’s value.</p>\n<div class=\"cards\">\n");
    for (i, v) in summary.all.variants.iter().enumerate() {
        let values: Vec<f64> = records.iter().filter_map(|r| r.variants.get(i).map(|x| x.mean_mm)).collect();
        let _ = writeln!(
            out,
            "<div class=\"card\"><h3>{} <small>mean error</small></h3>{}<p>5 / 50 / 95 %: {} / {} / {} mm{}</p><p>max error 5 / 50 / 95 %: {} / {} / {} mm{}</p></div>",
            escape(&v.label),
            histogram(&values, v.paper_mean_mm),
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
    sweeps_section(&mut out, summary);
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
    fn text_is_escaped() {
        assert_eq!(escape("<script>alert('x')</script> & \""), "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;");
    }

    #[test]
    fn a_histogram_has_one_bar_per_bin_and_marks_the_paper() {
        let svg = histogram(&[0.1, 0.2, 0.2, 0.3], Some(0.25));
        assert_eq!(svg.matches("<rect").count(), 24);
        assert!(svg.contains("paper 0.250"), "{svg}");
        assert!(histogram(&[], None).is_empty());
    }
}
