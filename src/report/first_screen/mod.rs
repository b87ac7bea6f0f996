//! The first screen: the answer before the explanation. On measured data a "What to use"
//! box comes first (the variant to register with, the error to expect where the robot has
//! not touched, what the predicted/observed ratio says to do next, and the `regpipe
//! export` command). Then one compact table of the paper's conclusions: this run's
//! verdict, the like-for-like held-out verdict and, where the experiment names an
//! ensemble (`[report] ensemble`), in how many of its testbeds the conclusion is true and
//! how often the paper's design detects it in those (an ensemble written before truth was
//! kept gives its one rate "supported");
//! below it, per table, how many of the paper's stars and values this run reproduces, and
//! where the paper's Table II means sit among the testbeds and how often the testbeds reach
//! the paper's gain in each contrast of the conclusions. Every number is a field of
//! `tables/conclusions.json`, `agreement.json`, `like_for_like.json`, `tre.json` or the
//! ensemble's `summary.json`.

#[cfg(test)]
mod tests;

use serde::Serialize;

use super::cells::label_of;
use super::conclusions::{summary, verdict_detail};
use super::model::{EnsembleInfo, ReportModel};
use crate::format::fixed;
use crate::formats::ensemble_summary::{EnsembleSummary, Rate};
use crate::tables::advice::Advice;
use crate::tables::agreement::{Agreement, TableAgreement, ValueAgreement};
use crate::tables::conclusions::{Analysis, Conclusion, Verdict};

#[derive(Debug, Serialize)]
pub struct FirstScreenView {
    pub what_to_use: Option<WhatToUse>,
    pub heading: String,
    /// The data the verdicts rest on, in one line.
    pub data: String,
    /// "True (of 1000 testbeds)" when the ensemble's summary gives truth.
    pub truth_header: Option<String>,
    /// "Detected by the paper’s design (of those)", or without truth "Holds across
    /// 1000 testbeds", when the ensemble's summary is there.
    pub across_header: Option<String>,
    /// The table's columns (the footer spans them).
    pub columns: usize,
    pub rows: Vec<ClaimRow>,
    pub legend: String,
    /// Per table of the paper: its stars and values this run reproduces (with published numbers).
    pub agreement: Vec<String>,
    pub agreement_rule: Option<String>,
    /// Where the paper's Table II means sit among the ensemble's testbeds.
    pub percentiles: Vec<String>,
    /// The paper's gain in each contrast a conclusion compares, among the testbeds.
    pub effects: Vec<String>,
    /// The ensemble the experiment names has no summary: what to run.
    pub ensemble_missing: Option<EnsembleMissing>,
}

/// One conclusion of the paper, one row.
#[derive(Debug, Serialize)]
pub struct ClaimRow {
    pub number: usize,
    /// In a few words; `claim` in full.
    pub short: String,
    pub claim: String,
    pub run: VerdictCell,
    pub held_out: VerdictCell,
    /// The share of testbeds where the claim is true (with truth in the summary).
    pub truth: Option<RateCell>,
    /// The share of those where the verdict is "supported"; without truth, of all testbeds.
    pub across: Option<RateCell>,
}

#[derive(Debug, Serialize)]
pub struct VerdictCell {
    /// CSS class (`supported`, `not-assessable`, ...) and words.
    pub verdict: Verdict,
    pub text: &'static str,
    /// The analysis in one line (effect, interval, sites, test, p), on hover.
    pub title: Option<String>,
    /// Why a verdict could not be reached, in a few words; or the verdict's own detail
    /// (contrast by contrast, or why an exact test could not decide).
    pub why: Option<String>,
}

#[derive(Debug, Serialize)]
pub struct RateCell {
    pub text: String,
    pub title: String,
    /// The members with the other verdicts: "15 contradicted, 983 not assessable".
    pub others: String,
}

#[derive(Debug, Serialize)]
pub struct EnsembleMissing {
    pub text: String,
    pub command: String,
}

/// "What to use" (docs/methods.md): measured data only.
#[derive(Debug, Serialize)]
pub struct WhatToUse {
    pub variant: String,
    pub label: String,
    /// Why this one, by the rule.
    pub why: String,
    /// The error to expect, the alternatives, the outlier seatings and what to do next,
    /// one line each.
    pub lines: Vec<String>,
    /// The fit has the breadboard upside down.
    pub flipped: Option<String>,
    pub command: Option<String>,
    pub command_note: Option<String>,
}

/// The paper's Section VI conclusions in a few words, by the paper's numbering.
fn short_claim(c: &Conclusion) -> String {
    match c.number {
        1 => "Adding registration points reduces error".into(),
        2 => "Clustering or SA gives significant gains".into(),
        3 => "Larger patterns give lower error".into(),
        4 => "Max error indicates performance better than mean error".into(),
        _ => c.claim.trim_end_matches('.').to_string(),
    }
}

/// A verdict, the analysis behind it on hover, and why none could be reached.
fn verdict_cell(v: Verdict, analysis: &Analysis, alpha: f64) -> VerdictCell {
    let title = summary(analysis, alpha).or_else(|| analysis.evidence.first().cloned());
    let why = if v == Verdict::NotAssessable { Some(why_not(analysis)) } else { verdict_detail(v, analysis) };
    VerdictCell { verdict: v, text: v.text(), title, why }
}

/// Why an analysis is not assessable, in a few words.
fn why_not(a: &Analysis) -> String {
    if !a.contrasts.is_empty() {
        let most = a.contrasts.iter().map(|c| c.pair.n_sites).max().unwrap_or(0);
        return if most == 0 {
            "no site that neither trained on".into()
        } else {
            format!("{most} common site{}, the test needs 3", if most == 1 { "" } else { "s" })
        };
    }
    // A reason in words: its last clause ("...: held-out scoring does not apply").
    let reason = a.evidence.first().map_or("no analysis", String::as_str);
    reason.rsplit_once(": ").map_or(reason, |(_, last)| last).to_string()
}

/// "95.6 % (956/1000)": a percentage with one decimal and its count.
pub fn rate_text(count: u64, of: u64) -> String {
    let percent = if of == 0 { 0.0 } else { 100.0 * count as f64 / of as f64 };
    format!("{} % ({count}/{of})", fixed(percent, 1))
}

pub fn build(model: &ReportModel) -> FirstScreenView {
    let conclusions = &model.conclusions;
    let alpha = 1.0 - model.experiment.confidence;
    let summary = model.ensemble.as_ref().and_then(|e| e.summary.as_ref());
    let with_truth = summary.filter(|s| s.verdicts.iter().any(|v| v.true_rate.is_some()));
    let confidence = model.experiment.confidence;
    let rows = conclusions
        .rows
        .iter()
        .map(|c| ClaimRow {
            number: c.number,
            short: short_claim(c),
            claim: c.claim.clone(),
            run: verdict_cell(c.verdict, &c.primary, alpha),
            held_out: verdict_cell(c.held_out_verdict, &c.held_out, alpha),
            truth: with_truth.map(|s| truth_cell(s, c.number, confidence)),
            across: match with_truth {
                Some(s) => Some(detection_cell(s, c.number, confidence)),
                None => summary.map(|s| rate_cell(s, c.number, confidence)),
            },
        })
        .collect();
    let published = model.published.is_some();
    let mut legend = "This run: each variant scored only where none of the compared variants trained. Held out, like for like: the same \
                      contrasts on held-out scores, training sites scored by refits without them. Hover a verdict (in print, the numbered notes under the table) for its effect and test; \
                      the evidence is in the summary below."
        .to_string();
    if let Some(e) = model.ensemble.as_ref().filter(|e| e.summary.is_some()) {
        legend += &match with_truth {
            Some(_) => format!(
                " True: the members of {} where the claim holds on the testbed’s noise-free errors (the same fits scored without seating \
                 noise, by the conclusion’s own contrasts and smallest difference that matters). Detects: of those, the members whose \
                 verdict is “supported”, the power of this experiment’s design, not the truth of the claim.",
                e.folder
            ),
            None => format!(" Across testbeds: the members of {} whose verdict is “supported”.", e.folder),
        };
    }
    let agreement = model.agreement.as_ref().filter(|_| published);
    let mut agreement_rule =
        "A value is within printed tolerance when it equals the paper’s to the digits the paper prints (|run − paper| ≤ 0.0005).".to_string();
    if model.dataset.source == "simulated" {
        agreement_rule += " Simulated seatings are not expected to give the paper’s values to the digit: the stars are the test.";
    }
    FirstScreenView {
        what_to_use: model.advice.as_ref().and_then(what_to_use),
        heading: if published { "The paper’s conclusions: this run’s verdicts".into() } else { "The paper’s claims tested on this data".into() },
        data: data_line(model),
        truth_header: with_truth.map(|s| format!("True (of {} testbeds)", s.members)),
        across_header: match with_truth {
            Some(_) => Some("Detected by the paper’s design (of those)".into()),
            None => summary.map(|s| format!("Holds across {} testbeds", s.members)),
        },
        columns: 4 + usize::from(summary.is_some()) + usize::from(with_truth.is_some()),
        rows,
        legend,
        agreement: agreement.map(agreement_lines).unwrap_or_default(),
        agreement_rule: agreement.map(|_| agreement_rule),
        percentiles: summary.map(|s| percentile_lines(model, s)).unwrap_or_default(),
        effects: summary.map(|s| effect_lines(model, s)).unwrap_or_default(),
        ensemble_missing: model.ensemble.as_ref().and_then(missing),
    }
}

/// "Data: simulated, 16 sites, 80 scored seatings; 1120 peg-in-hole trials, their outcomes reconstructed."
fn data_line(model: &ReportModel) -> String {
    let d = &model.dataset;
    let mut line = format!("Data: {}, {} sites, {} scored seatings", d.source, d.site_count, d.scored_seating_count);
    match (&d.peg_trials_source, d.trial_count) {
        (_, 0) => line += "; no peg-in-hole trials",
        (Some(source), n) => line += &format!("; {n} peg-in-hole trials, their outcomes {source}"),
        (None, n) => line += &format!("; {n} peg-in-hole trials"),
    }
    line + "."
}

fn rate_cell(s: &EnsembleSummary, number: usize, confidence: f64) -> RateCell {
    let Some(v) = s.verdicts.iter().find(|v| v.number == number) else {
        return RateCell { text: "-".into(), title: "the ensemble’s summary has no verdict for this conclusion".into(), others: String::new() };
    };
    let r = &v.supported;
    let level = fixed(100.0 * confidence, 0);
    let others: Vec<String> = [(v.contradicted, "contradicted"), (v.inconclusive, "inconclusive"), (v.not_assessable, "not assessable")]
        .iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, verdict)| format!("{n} {verdict}"))
        .collect();
    RateCell {
        text: rate_text(r.count, r.of),
        title: format!("{level} % Clopper-Pearson interval {} to {} %", fixed(100.0 * r.ci[0], 1), fixed(100.0 * r.ci[1], 1)),
        others: others.join(", "),
    }
}

/// A rate's count and interval, as the hover says it.
fn interval_title(r: &Rate, confidence: f64, of_what: &str) -> String {
    format!(
        "{} of {} {of_what}; {} % Clopper-Pearson interval {} to {} %",
        r.count,
        r.of,
        fixed(100.0 * confidence, 0),
        fixed(100.0 * r.ci[0], 1),
        fixed(100.0 * r.ci[1], 1)
    )
}

/// How many testbeds the claim is true in; "not defined" where the summary has no truth
/// for it (conclusion 4, a conclusion without contrasts).
fn truth_cell(s: &EnsembleSummary, number: usize, confidence: f64) -> RateCell {
    match s.verdicts.iter().find(|v| v.number == number).and_then(|v| v.true_rate.as_ref()) {
        Some(r) => RateCell { text: rate_text(r.count, r.of), title: interval_title(r, confidence, "testbeds where it is defined"), others: String::new() },
        None => RateCell {
            text: "not defined".into(),
            title: "the simulator gives this conclusion no noise-free truth".into(),
            others: "no noise-free definition".into(),
        },
    }
}

/// How often the verdict is "supported" where the claim is true, with the other verdicts
/// among those; where the truth is not defined, the rate over every testbed.
fn detection_cell(s: &EnsembleSummary, number: usize, confidence: f64) -> RateCell {
    let Some(v) = s.verdicts.iter().find(|v| v.number == number) else {
        return rate_cell(s, number, confidence);
    };
    match (&v.detection_rate, &v.true_rate) {
        (Some(d), _) => {
            let mut others = Vec::new();
            if let Some(c) = v.contradicted_when_true.as_ref().filter(|c| c.count > 0) {
                others.push(format!("{} contradicted", c.count));
            }
            if let Some(f) = &v.false_support_rate {
                others.push(format!("supported in {} where false", rate_text(f.count, f.of)));
            }
            RateCell { text: rate_text(d.count, d.of), title: interval_title(d, confidence, "testbeds where it is true"), others: others.join("; ") }
        }
        (None, Some(_)) => RateCell { text: "-".into(), title: "true in no testbed".into(), others: String::new() },
        (None, None) => {
            let cell = rate_cell(s, number, confidence);
            let others = if cell.others.is_empty() { "of all testbeds".to_string() } else { format!("of all testbeds; {}", cell.others) };
            RateCell { others, ..cell }
        }
    }
}

fn missing(e: &EnsembleInfo) -> Option<EnsembleMissing> {
    let command = e.command.clone().filter(|_| e.summary.is_none())?;
    Some(EnsembleMissing { text: format!("The ensemble named in the experiment file, {}, has no summary.json: run", e.folder), command })
}

fn counts(c: &TableAgreement) -> String {
    let mut parts = Vec::new();
    if c.stars_total > 0 {
        parts.push(format!("stars {} of {} agree ({})", c.stars_agree, c.stars_total, super::evidence::star_baselines(c)));
    }
    if c.values_total > 0 {
        parts.push(format!("values {} of {} within printed tolerance", c.values_agree, c.values_total));
    }
    parts.join(", ")
}

fn values_only(v: &ValueAgreement) -> TableAgreement {
    TableAgreement { values_agree: v.values_agree, values_total: v.values_total, ..TableAgreement::default() }
}

/// How the first screen names a field that came from the paper.
fn input_name(field: &str) -> &str {
    match field.split_once('.').map_or(field, |(_, f)| f) {
        "successes" => "successes",
        "ps" => "PS",
        "significant" => "stars",
        other => other,
    }
}

/// One line per table of the paper: "Table II: stars 11 of 18 agree, values 0 of 14 within printed tolerance".
fn agreement_lines(a: &Agreement) -> Vec<String> {
    let t = &a.tables;
    let mut lines = vec![format!("Table I: {}", counts(&t.table1)), format!("Table II: {}", counts(&t.table2))];
    if t.table3.stars_total + t.table3.values_total > 0 {
        let mut line = format!("Table III: {}", counts(&t.table3));
        let inputs: Vec<&str> = a.inputs.iter().filter(|f| f.starts_with("table3.")).map(|f| input_name(f)).collect();
        if !inputs.is_empty() {
            line += &format!(" (its {} are the paper’s, not counted)", join_and(&inputs));
        }
        if let Some(m) = t.table3_model {
            line += &format!("; on the capture model’s own outcomes, {}", counts(&m));
        }
        lines.push(line);
        let mut line = format!("Section V: {}", counts(&values_only(&t.section5)));
        if let Some(m) = t.section5_model {
            line += &format!("; on the capture model’s own outcomes, {}", counts(&values_only(&m)));
        }
        lines.push(line);
    }
    lines
}

fn join_and(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// "Large 5-point: the paper’s 0.383 mm is at percentile 1.3 of the 1000 testbeds’ means (outside the central 95 %)".
fn percentile_lines(model: &ReportModel, s: &EnsembleSummary) -> Vec<String> {
    s.paper_percentiles
        .iter()
        .filter(|p| p.table == "table2" && p.field == "mean_mm")
        .filter_map(|p| Some((p, p.variant.as_deref()?)))
        .map(|(p, variant)| {
            let members = s.members;
            // At either end "percentile 0.0" would hide that no testbed is as far out.
            let place = match p.fraction_at_or_below {
                f if f <= 0.0 => format!("is below every one of the {members} testbeds’ Table II means"),
                f if f >= 1.0 => format!("is at or above every one of the {members} testbeds’ Table II means"),
                f => format!("is at percentile {} of the {members} testbeds’ Table II means", fixed(100.0 * f, 1)),
            };
            format!(
                "{}: the paper’s {} mm {place} ({} the central 95 %)",
                label_of(model, variant),
                fixed(p.paper, 3),
                if p.outside_central_95 { "outside" } else { "inside" }
            )
        })
        .collect()
}

/// "SA Small 3-point vs Small 3-point: the paper’s gain 0.412 mm is reached in 1.0 % of the
/// 1000 testbeds (median 0.048 mm)", one line per contrast of the conclusions (the Table II
/// stars' pairs are on the ensemble's page).
fn effect_lines(model: &ReportModel, s: &EnsembleSummary) -> Vec<String> {
    s.paper_effects
        .iter()
        .filter(|e| e.source.starts_with("conclusion"))
        .map(|e| {
            format!(
                "{} vs {}: the paper’s gain {} mm is reached in {} % of the {} testbeds (median {} mm)",
                label_of(model, &e.a),
                label_of(model, &e.b),
                fixed(e.paper_diff_mm, 3),
                fixed(100.0 * e.fraction_at_least, 1),
                s.members,
                fixed(e.median_diff_mm, 3)
            )
        })
        .collect()
}

/// The "What to use" box: `tables/advice.json`'s choice as the box says it.
fn what_to_use(advice: &Advice) -> Option<WhatToUse> {
    let c = advice.choice.as_ref()?;
    let alternatives = advice.runner_up.iter().chain(&advice.fewer_sites).chain(&advice.cheaper).chain(&advice.not_exportable).map(|a| a.text.clone());
    let outliers = advice.outliers.iter().map(|o| o.describe(advice.outlier_mad));
    Some(WhatToUse {
        variant: c.variant.clone(),
        label: c.label.clone(),
        why: c.why.clone(),
        lines: c.expect.iter().cloned().chain(alternatives).chain(outliers).chain([c.next.clone()]).collect(),
        flipped: c.flipped_warning.clone(),
        command: advice.export_command.clone(),
        command_note: advice.export_note.clone(),
    })
}
