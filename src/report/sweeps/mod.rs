//! "How many points, and which?" (SPEC §15): the `[[sweep]]` results for the template.
//! Plain sentences (the knee, the three-point order effect and its ordering rules,
//! whether larger patterns give lower error), a table per sweep, and the best pattern
//! of each size as a `[[variant]]` to paste. The figures are drawn in `figures.rs`.

mod figures;
#[cfg(test)]
mod tests;

use crate::toml_text::toml_string;
use serde::Serialize;

pub use figures::{SweepFigures, render as render_figures};

use super::cells::{Cell, Table, align_headers, header, header_titled, number_cell, text_cell};
use super::evidence::{interval, percent};
use super::model::{ReportModel, SweepInfo};
use crate::format::{fixed, fixed_or_na, p_equals_at};
use crate::tables::sweep::{ILL_CONDITIONED_RULE, OrderEffect, PatternScore, RankReading, SizeSummary, SpearmanSummary, SweepSummary};

/// A median worst / best ratio over the triples from this on reads "the order matters".
pub const ORDER_MATTERS: f64 = 1.1;

/// The orders of one triple a three-point sweep fits.
const ORDERS_PER_TRIPLE: usize = 6;

#[derive(Debug, Serialize)]
pub struct SweepsView {
    /// What a sweep does, in one paragraph.
    pub intro: String,
    /// The findings, one sentence each.
    pub plain: Vec<String>,
    /// Why the honest figure, not the best mean, is the one to expect.
    pub honest: String,
    /// One per sweep of the model, in file order (as `SweepFigures::per_sweep`).
    pub sweeps: Vec<SweepBlock>,
}

#[derive(Debug, Serialize)]
pub struct SweepBlock {
    pub id: String,
    pub heading: String,
    /// Its method, pool, sizes and fits in one sentence.
    pub about: String,
    pub table: Table,
    pub caption: String,
    /// The best pattern of each size as `[[variant]]` tables (TOML text).
    pub snippet: String,
}

/// `None` when the model has no sweeps.
pub fn build(model: &ReportModel) -> Option<SweepsView> {
    if model.sweeps.is_empty() {
        return None;
    }
    let alpha = 1.0 - model.experiment.confidence;
    let mut plain: Vec<String> = model.sweeps.iter().filter_map(|s| knee_sentence(&s.summary)).collect();
    plain.extend(diagonal_sentences(model, alpha));
    for s in &model.sweeps {
        if let Some(effect) = &s.summary.order_effect {
            plain.push(order_sentence(&s.summary, effect));
            plain.extend(rule_sentence(effect));
        }
    }
    let mut intro = "Each sweep fits one method on every subset of a pool of training sites (where a size has more subsets than the \
                     sweep's cap, on a seeded sample of them) and scores each fit only at the evaluation seatings of the sites it did not \
                     train on: every number here is held out. It asks how many sites are worth touching, and which."
        .to_string();
    if model.sweeps.iter().any(|s| is_three_point(&s.summary)) {
        intro += " A three-point sweep fits all six orders of each triple, since the frame of eqs. (1)-(5) puts its origin at the first \
                   point and its x axis toward the second.";
    }
    Some(SweepsView {
        intro,
        plain,
        honest: "The best pattern of a size is the best of many fits scored on the same sites, so its held-out mean flatters it. \
                 The honest figure is what choosing the best pattern this way gives on a site it never saw: each pool site in turn is \
                 left out, the best pattern is chosen without it (by its mean at the other held-out sites) and scored at it (nested \
                 leave-one-site-out). Expect the honest figure, not the best mean; n/a where a size leaves no pattern to choose among."
            .to_string(),
        sweeps: model.sweeps.iter().map(|s| block(s, alpha)).collect(),
    })
}

/// "Least squares", "Three-point", "Combinatorial".
fn method_name(method: &str) -> String {
    match method {
        "least-squares" => "Least squares".to_string(),
        "three-point" => "Three-point".to_string(),
        "combinatorial" => "Combinatorial".to_string(),
        other => other.to_string(),
    }
}

/// The sweep as sentences name it: "Least squares (ls-size)".
fn sweep_name(s: &SweepSummary) -> String {
    format!("{} ({})", method_name(&s.method), s.id)
}

fn is_three_point(s: &SweepSummary) -> bool {
    s.method == "three-point"
}

/// "a", "a and b", "a, b and c".
fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

fn sites_text(n: usize) -> String {
    if n == 1 { "1 site".to_string() } else { format!("{n} sites") }
}

/// A pattern as the table shows it: its sites in fit order, or for a pattern of most of
/// the pool (whose order does not matter) the pool sites it leaves out.
fn pattern_text(s: &SweepSummary, sites: &[String]) -> String {
    if !is_three_point(s) && 2 * sites.len() > s.pool.len() {
        let left: Vec<&str> = s.pool.iter().filter(|p| !sites.contains(p)).map(String::as_str).collect();
        if !left.is_empty() {
            return format!("all but {}", left.join(", "));
        }
    }
    sites.join(", ")
}

/// Ratios of errors, 2 decimals: "1.26".
fn ratio(x: f64) -> String {
    fixed(x, 2)
}

/// Fits made at a size: those attempted less the degenerate ones.
fn fits_made(z: &SizeSummary) -> usize {
    z.subsets.saturating_sub(z.degenerate)
}

/// The fits a size's statistics use: those made less the ill-conditioned ones.
fn fits_used(z: &SizeSummary) -> usize {
    fits_made(z).saturating_sub(z.ill_conditioned)
}

/// "3 to 9" for a run of sizes, else "3, 5 and 7".
fn sizes_text(sizes: &[usize]) -> String {
    match (sizes.first(), sizes.last()) {
        (Some(lo), Some(hi)) if lo < hi && sizes.windows(2).all(|w| w[1] == w[0] + 1) => format!("{lo} to {hi}"),
        _ => and_list(&sizes.iter().map(usize::to_string).collect::<Vec<_>>()),
    }
}

/// "rho = -0.147 [-0.301, 0.012] (site-block bootstrap, p = 0.071)": the p of the
/// size-wise reading, Holm over the sweep's sizes when it has several.
pub(super) fn spearman_text(s: &SpearmanSummary, alpha: f64, sizes: usize) -> String {
    let ci = s.ci.map_or(String::new(), |ci| format!(" {}", interval(ci)));
    let p = match s.p_holm {
        Some(_) if sizes > 1 => format!(", Holm p over the {sizes} sizes {}", p_equals_at(s.p_holm, alpha)),
        Some(_) => format!(", p {}", p_equals_at(s.p_holm, alpha)),
        None => String::new(),
    };
    format!("rho = {}{ci} (site-block bootstrap{p})", fixed_or_na(s.rho, 3))
}

/// The knee in plain words, for sweeps over more than one size.
fn knee_sentence(s: &SweepSummary) -> Option<String> {
    if is_three_point(s) {
        return None;
    }
    let medians: Vec<(usize, f64)> = s.sizes.iter().filter_map(|z| z.median_mm.map(|m| (z.size, m))).collect();
    let (&(first, first_mm), &(largest, largest_mm)) = (medians.first()?, medians.last()?);
    let knee = s.knee.as_ref()?;
    if medians.len() < 2 {
        return None;
    }
    let within = percent(knee.within);
    let at = |size: usize| medians.iter().find(|m| m.0 == size).map(|m| m.1);
    Some(if knee.size < largest {
        format!(
            "{}: with {} the median held-out error ({} mm) is within {within} of that with {} ({} mm); with {} it is {} mm.",
            sweep_name(s),
            sites_text(knee.size),
            fixed_or_na(at(knee.size), 3),
            sites_text(largest),
            fixed(largest_mm, 3),
            sites_text(first),
            fixed(first_mm, 3)
        )
    } else {
        let before = medians[medians.len() - 2];
        format!(
            "{}: the median held-out error still falls at the largest size: no smaller training set comes within {within} of the \
             median with {} ({} mm; with {} it is {} mm, with {} {} mm).",
            sweep_name(s),
            sites_text(largest),
            fixed(largest_mm, 3),
            sites_text(before.0),
            fixed(before.1, 3),
            sites_text(first),
            fixed(first_mm, 3)
        )
    })
}

/// The sweep and size whose fits the diagonal figure shows: the first three-point
/// sweep, else the first sweep with fits of three sites.
pub(super) fn diagonal_source(model: &ReportModel) -> Option<(usize, &SweepInfo, &SizeSummary)> {
    fn at_three(s: &SweepInfo) -> Option<&SizeSummary> {
        s.summary.sizes.iter().find(|z| z.size == 3 && fits_made(z) > 0)
    }
    let three_point = model.sweeps.iter().position(|s| is_three_point(&s.summary) && at_three(s).is_some());
    let index = three_point.or_else(|| model.sweeps.iter().position(|s| at_three(s).is_some()))?;
    let sweep = &model.sweeps[index];
    Some((index, sweep, at_three(sweep)?))
}

/// Whether the rank correlation says larger patterns help, in words.
fn reading(s: &SpearmanSummary) -> &'static str {
    match s.reading {
        RankReading::LargerLower => "they give lower held-out error",
        RankReading::LargerHigher => "they give higher held-out error, against the paper",
        RankReading::NotSignificant => "no significant rank correlation of held-out error with the pattern's size is found",
        RankReading::NotTested => "the rank correlation cannot be tested",
    }
}

/// "525 triples (each triple's six orders averaged)" or "120 patterns".
fn patterns_text(sweep: &SweepSummary, s: &SpearmanSummary) -> String {
    if is_three_point(sweep) {
        format!("{} triples (each triple's orders averaged: its fits share their sites)", s.patterns)
    } else {
        format!("{} patterns", s.patterns)
    }
}

/// "s" unless one.
fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// ", 3 ill-conditioned patterns left out" where a size has any.
fn left_out_text(sweep: &SweepSummary, z: &SizeSummary) -> String {
    match z.ill_conditioned {
        0 => String::new(),
        n => format!("; {n} ill-conditioned fit{} left out (sites within {} mm of a line)", if n == 1 { "" } else { "s" }, fixed(sweep.min_altitude_mm, 0)),
    }
}

/// Conclusion 3 over every triangle, and per size for sweeps over several sizes.
fn diagonal_sentences(model: &ReportModel, alpha: f64) -> Vec<String> {
    let mut out = Vec::new();
    if let Some((_, sweep, three)) = diagonal_source(model) {
        let s = &sweep.summary;
        out.push(format!(
            "Larger patterns, the paper's conclusion 3 read over every triangle: at three sites {}; Spearman's {} between the \
             pattern's diagonal and its held-out error over the {} of sweep {}{}. The patterns are scored at the same sites, so \
             the sites are resampled, not the fits.",
            reading(&three.spearman_diagonal),
            spearman_text(&three.spearman_diagonal, alpha, s.sizes.len()),
            patterns_text(s, &three.spearman_diagonal),
            s.id,
            left_out_text(s, three)
        ));
    }
    let level = fixed(alpha, 3);
    for s in model.sweeps.iter().map(|s| &s.summary).filter(|s| s.sizes.len() > 1) {
        let rhos: Vec<(usize, f64, RankReading)> =
            s.sizes.iter().filter_map(|z| Some((z.size, z.spearman_diagonal.rho?, z.spearman_diagonal.reading))).collect();
        let (Some(lowest), Some(highest)) = (rhos.iter().min_by(|a, b| a.1.total_cmp(&b.1)), rhos.iter().max_by(|a, b| a.1.total_cmp(&b.1))) else {
            continue;
        };
        let group = |keep: RankReading| -> Vec<String> { rhos.iter().filter(|r| r.2 == keep).map(|r| r.0.to_string()).collect() };
        let mut parts = Vec::new();
        for (sizes, what) in [
            (group(RankReading::LargerLower), "lower error for larger patterns"),
            (group(RankReading::LargerHigher), "higher error for larger patterns"),
            (group(RankReading::NotSignificant), "no significant correlation"),
        ] {
            if !sizes.is_empty() {
                parts.push(format!("{what} at {} sites", and_list(&sizes)));
            }
        }
        let tested = rhos.iter().filter(|r| r.2 != RankReading::NotTested).count();
        let ill: usize = s.sizes.iter().map(|z| z.ill_conditioned).sum();
        let left_out = if ill > 0 {
            format!(" ({ill} ill-conditioned fit{}, sites within {} mm of a line, left out)", plural(ill), fixed(s.min_altitude_mm, 0))
        } else {
            String::new()
        };
        out.push(format!(
            "{}, per size: Spearman's rho over the patterns{left_out} runs from {} ({}) to {} ({}); by a site-block bootstrap at α = \
             {level}, Holm over the {tested} sizes tested, {}.",
            sweep_name(s),
            fixed(lowest.1, 3),
            sites_text(lowest.0),
            fixed(highest.1, 3),
            sites_text(highest.0),
            if parts.is_empty() { "nothing can be read".to_string() } else { parts.join("; ") }
        ));
    }
    out
}

fn order_sentence(s: &SweepSummary, e: &OrderEffect) -> String {
    let lead =
        if e.median_ratio >= ORDER_MATTERS { "The order of the three points matters" } else { "The order of the three points matters little for most triples" };
    let triples = s.sizes.first().map_or(0, |z| z.subsets / ORDERS_PER_TRIPLE);
    let left_out = if triples > e.sets { format!(" ({} collinear triples left out)", triples - e.sets) } else { String::new() };
    let l = &e.largest;
    format!(
        "{lead}: over the {} triples{left_out} the worst of the six orders has a median {} times the held-out error of the best, up to {} \
         times for {} (best order {} at {} mm, worst {} at {} mm).",
        e.sets,
        ratio(e.median_ratio),
        ratio(e.max_ratio),
        l.sites.join(", "),
        l.best.sites.join(", "),
        fixed(l.best.mean_mm, 3),
        l.worst.sites.join(", "),
        fixed(l.worst.mean_mm, 3)
    )
}

/// Which ordering rule by the triangle's shape picks the best order, if one does.
fn rule_sentence(e: &OrderEffect) -> Option<String> {
    const CHANCE: &str = "1 in 6, 17 %, by chance";
    if let Some(r) = e.winning_rule() {
        return Some(format!(
            "One ordering rule wins consistently: “{}” picks the best of the six orders in {} of the triples ({CHANCE}); the order it \
             picks has a median {} times the best order's held-out error.",
            r.rule,
            percent(r.best_fraction),
            ratio(r.median_ratio_to_best)
        ));
    }
    let closest = e.rules.iter().min_by(|a, b| a.median_ratio_to_best.total_cmp(&b.median_ratio_to_best))?;
    let most = e.rules.iter().max_by(|a, b| a.best_fraction.total_cmp(&b.best_fraction))?;
    let mut line = format!(
        "No ordering rule by the triangle's shape wins consistently: the closest, “{}”, picks an order with a median {} times the \
         best order's held-out error, and the best order itself in {} of the triples ({CHANCE})",
        closest.rule,
        ratio(closest.median_ratio_to_best),
        percent(closest.best_fraction)
    );
    if most.rule != closest.rule {
        line += &format!("; “{}” picks the best order most often, in {}", most.rule, percent(most.best_fraction));
    }
    Some(line + ".")
}

fn block(sweep: &SweepInfo, alpha: f64) -> SweepBlock {
    let s = &sweep.summary;
    let fits: usize = s.sizes.iter().map(fits_made).sum();
    let degenerate: usize = s.sizes.iter().map(|z| z.degenerate).sum();
    let sampled: Vec<&SizeSummary> = s.sizes.iter().filter(|z| z.sampled).collect();
    let what = if is_three_point(s) {
        format!("every ordered triple of the {} pool sites ({})", s.pool.len(), s.pool.join(", "))
    } else {
        let sizes: Vec<usize> = s.sizes.iter().map(|z| z.size).collect();
        format!("every subset of {} of the {} pool sites ({})", sizes_text(&sizes), s.pool.len(), s.pool.join(", "))
    };
    let mut about = format!("{} on {what}", method_name(&s.method));
    if let Some(first) = sampled.first() {
        let sizes: Vec<usize> = sampled.iter().map(|z| z.size).collect();
        let each = if sampled.iter().all(|z| z.subsets == first.subsets) { format!(" of {} subsets each", first.subsets) } else { String::new() };
        about += &format!("; at {} sites a seeded sample{each} (seed {})", sizes_text(&sizes), s.seed);
    }
    let ill: usize = s.sizes.iter().map(|z| z.ill_conditioned).sum();
    about += &format!(": {fits} fits");
    if degenerate > 0 {
        about += &format!(", and {degenerate} degenerate (collinear sites) skipped");
    }
    if ill > 0 {
        about += &format!(
            "; {ill} of the fits {} ill-conditioned (sites within {} mm of a line: {}), kept in tables/sweep-{}.csv but left out of \
             every statistic here",
            if ill == 1 { "is" } else { "are" },
            fixed(s.min_altitude_mm, 0),
            ILL_CONDITIONED_RULE,
            s.id
        );
    }
    about += ".";
    SweepBlock {
        id: s.id.clone(),
        heading: format!("{}: {}", sweep_name(s), if is_three_point(s) { "which three points, in which order" } else { "how many sites" }),
        about,
        table: align_headers(table(s, alpha)),
        caption: format!(
            "{}: held-out error {} (tables/sweep-{}.json)",
            sweep_name(s),
            if is_three_point(s) { "of the ordered triples" } else { "per number of training sites" },
            s.id
        ),
        snippet: snippet(s),
    }
}

fn table(s: &SweepSummary, alpha: f64) -> Table {
    let pattern = |p: &Option<PatternScore>| p.as_ref().map_or("-".to_string(), |p| pattern_text(s, &p.sites));
    let mean = |p: &Option<PatternScore>| number_cell(p.as_ref().map_or("-".to_string(), |p| fixed(p.mean_mm, 3)), false);
    let rows = s
        .sizes
        .iter()
        .map(|z| {
            let mut fits = number_cell(if z.sampled { format!("{} sampled", z.subsets) } else { z.subsets.to_string() }, false);
            if z.sampled {
                fits.title = Some("a seeded sample of this size's subsets, capped by max_subsets".to_string());
            }
            let band = match (z.p05_mm, z.p95_mm) {
                (Some(lo), Some(hi)) => interval([lo, hi]),
                _ => "-".to_string(),
            };
            let rank = &z.spearman_diagonal;
            let rho = match rank.rho {
                Some(rho) => format!(
                    "{}{}{}",
                    fixed(rho, 3),
                    rank.ci.map_or(String::new(), |ci| format!(" {}", interval(ci))),
                    rank.p_holm.map_or(String::new(), |_| format!(" (p {})", p_equals_at(rank.p_holm, alpha)))
                ),
                None => "n/a".to_string(),
            };
            vec![
                number_cell(z.size.to_string(), false),
                fits,
                number_cell(z.degenerate.to_string(), false),
                number_cell(z.ill_conditioned.to_string(), false),
                number_cell(fixed_or_na(z.median_mm, 3), false),
                number_cell(band, false),
                // A long cell: it may wrap, so the table keeps to the page.
                Cell { class: Some("wrap"), ..number_cell(rho, rank.reading == RankReading::LargerLower || rank.reading == RankReading::LargerHigher) },
                text_cell(pattern(&z.best)),
                mean(&z.best),
                number_cell(fixed_or_na(z.best.as_ref().and_then(|b| b.honest_mean_mm), 3), false),
                text_cell(pattern(&z.worst)),
                mean(&z.worst),
            ]
        })
        .collect();
    Table {
        id: format!("sweep-{}", s.id).into(),
        headers: vec![
            header("training sites"),
            header_titled("fits", "fits attempted (three-point: ordered triples)"),
            header_titled("degenerate", "fits skipped: collinear sites"),
            header_titled("ill-conditioned", "fits kept in the rows but left out of every statistic: sites within min_altitude_mm of a line"),
            header_titled("median (mm)", "median over the well-conditioned fits of their held-out mean error"),
            header_titled("5-95 % (mm)", "5th and 95th percentiles of those fits' held-out means"),
            header_titled(
                "rho [site interval] (p)",
                "Spearman's rho of the patterns' held-out means (a three-point triple's orders averaged) against their diagonals, the \
                 percentile interval of a site-block bootstrap, and its two-sided bootstrap p, Holm-adjusted over the sweep's sizes",
            ),
            header(if is_three_point(s) { "best order" } else { "best pattern" }),
            header_titled("best mean (mm)", "its held-out mean: the best of many on the same data, optimistic"),
            header_titled("honest (mm)", "nested leave-one-site-out: the figure to expect"),
            header(if is_three_point(s) { "worst order" } else { "worst pattern" }),
            header("worst mean (mm)"),
        ],
        rows,
        notes: Vec::new(),
    }
}

/// The best pattern of each size as a `[[variant]]`, its label giving the honest figure.
fn snippet(s: &SweepSummary) -> String {
    let mut out = Vec::new();
    for z in &s.sizes {
        let Some(best) = &z.best else { continue };
        let what = if is_three_point(s) { "three-point order".to_string() } else { format!("{}-site {}", z.size, method_name(&s.method).to_lowercase()) };
        let (comment, label) = match best.honest_mean_mm {
            Some(h) => (
                format!("# {}: held-out mean {} mm, the best of {} fits; honest {} mm", sites_text(z.size), fixed(best.mean_mm, 3), fits_used(z), fixed(h, 3)),
                format!("Best {what} (honest held-out {} mm)", fixed(h, 3)),
            ),
            None => (
                format!("# {}: held-out mean {} mm, the best of {} fits; no honest figure", sites_text(z.size), fixed(best.mean_mm, 3), fits_used(z)),
                format!("Best {what} (held-out {} mm, best of {}; no honest figure)", fixed(best.mean_mm, 3), fits_used(z)),
            ),
        };
        let mut lines = vec![
            comment,
            "[[variant]]".to_string(),
            format!("id = {}", toml_string(&format!("{}-best-{}", s.id, z.size))),
            format!("label = {}", toml_string(&label)),
            format!("method = {}", toml_string(&s.method)),
            format!("sites = [{}]", best.sites.iter().map(|site| toml_string(site)).collect::<Vec<_>>().join(", ")),
        ];
        if s.method == "combinatorial" {
            lines.push("# and the sweep's min_altitude_mm and rotation_mean, where it sets them".to_string());
        }
        out.push(lines.join("\n"));
    }
    out.join("\n\n")
}
