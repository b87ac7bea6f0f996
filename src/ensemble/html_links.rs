//! Robot to robot on the ensemble page: each link's mean inter-robot error across the
//! testbeds (in sample, left out, true), and for every two links between the same two
//! robots how often the first is the lower, testbed by testbed.

use std::fmt::Write as _;

use super::html_cells::{mm, rate_cells};
use crate::formats::ensemble_summary::{Quantiles, Summary};
use crate::html::escape;

fn spread(q: &Option<Quantiles>) -> String {
    q.as_ref().map_or("n/a".to_string(), |q| format!("{} / {} / {}", mm(q.q05), mm(q.q50), mm(q.q95)))
}

pub fn section(out: &mut String, summary: &Summary) {
    if summary.links.is_empty() {
        return;
    }
    out.push_str(
        "<section id=\"links\">\n<h2>Robot to robot: the links across testbeds</h2>\n<p>Each member registers every arm on its own testbed and links them as the \
         experiment’s <code>[[link]]</code>s say. A link’s error at a site is |H p<sub>a</sub> − p<sub>b</sub>| between the two robots’ mean touches there; \
         <em>left out</em> refits every registration (or the direct fit) without the site, the figure to expect at a new place; <em>true</em> scores the same \
         link at the touches the robots would report without seating noise.</p>\n\
         <table><caption>Mean inter-robot error at the common sites, 5 / 50 / 95 % over the members (mm)</caption>\n\
         <thead><tr><th>link</th><th>method</th><th>robots</th><th class=\"num\">in sample</th><th class=\"num\">left out</th><th class=\"num\">true</th></tr></thead><tbody>\n",
    );
    for l in &summary.links {
        let _ = writeln!(
            out,
            "<tr><td><code>{}</code></td><td>{}</td><td>{} → {}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            escape(&l.link),
            escape(&l.method),
            escape(&l.from_robot),
            escape(&l.to_robot),
            spread(&l.in_sample_mean_mm),
            spread(&l.loso_mean_mm),
            spread(&l.true_mean_mm)
        );
    }
    out.push_str("</tbody></table>\n");
    if !summary.link_pairs.is_empty() {
        out.push_str(
            "<table><caption>Two links between the same robots, testbed by testbed: how often the first has the lower mean error</caption>\n\
             <thead><tr><th>first, second</th><th class=\"num\">left out: lower in</th><th class=\"num\">%</th><th class=\"num\">interval</th>\
             <th class=\"num\">median difference (mm)</th><th class=\"num\">true: lower in</th><th class=\"num\">%</th><th class=\"num\">interval</th>\
             <th class=\"num\">median difference (mm)</th></tr></thead><tbody>\n",
        );
        for p in &summary.link_pairs {
            let median = |d: Option<f64>| d.map_or("n/a".to_string(), mm);
            let _ = writeln!(
                out,
                "<tr><td style=\"white-space: nowrap\"><code>{}</code><br><code>{}</code></td>{}<td class=\"num\">{}</td>{}<td class=\"num\">{}</td></tr>",
                escape(&p.a),
                escape(&p.b),
                rate_cells(&p.a_lower_loso),
                median(p.median_loso_difference_mm),
                rate_cells(&p.a_lower_true),
                median(p.median_true_difference_mm)
            );
        }
        out.push_str("</tbody></table>\n");
    }
    out.push_str("</section>\n");
}
