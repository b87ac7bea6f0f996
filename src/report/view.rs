//! The template's view of a model: every number already formatted, every table a list of
//! cells, the paper's value matched to each reproduced one by label. The template only
//! lays out and escapes; nothing here writes markup.

use serde::Serialize;

use super::cells::{Cell, PaperValue, Table, align_headers, header, header_titled, label_of, number_cell, text_cell};
use super::conclusions::{self, ConclusionView};
use super::error_summary::{ErrorSummary, errors_of};
use super::model::*;
use crate::format::{NOT_AVAILABLE, fixed, fixed_or_na, p_value_at, signed_difference};
use crate::stats::TTestKind;
use crate::tables::advice::Advice;
use crate::tables::tre::MIN_SITES_FOR_OUTLIERS;
use crate::tables::{CheckValue, PaperCheck, Published, Section5, Table3Row};

#[derive(Debug, Serialize)]
pub struct ReportView {
    pub confidence_percent: String,
    pub alpha: String,
    pub conclusions: Vec<ConclusionView>,
    pub checks_passed: usize,
    pub checks_total: usize,
    pub sites: Table,
    pub variants: Vec<VariantCard>,
    pub table1: Table,
    pub table2: Table,
    pub error_summary: Table,
    pub table3: Option<Table>,
    pub section5: Option<Table>,
    pub checks: Option<Table>,
    /// Conclusion 4 on the paper's own Table III, in one sentence.
    pub paper_conclusion4: Option<String>,
    /// "Predicted versus observed error"; `None` when the model has no TRE table.
    pub tre: Option<TreView>,
}

#[derive(Debug, Serialize)]
pub struct VariantCard {
    pub id: String,
    pub label: String,
    pub method: String,
    pub base_label: Option<String>,
    pub training_sites: String,
    pub matrix: Option<Vec<Vec<String>>>,
    pub translation: Option<String>,
    pub rpy: Option<String>,
    pub kernels: Vec<KernelCard>,
    pub notes: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct KernelCard {
    pub center: String,
    pub members: String,
    pub matrix: Vec<Vec<String>>,
}

/// Whether the rigid check can single a site out: enough training sites for the robust rule.
fn judged(check: &crate::registration::rigid_check::RigidCheck) -> bool {
    check.sites.len() >= MIN_SITES_FOR_OUTLIERS
}

/// Collects the reasons behind "n/a" cells as numbered footnotes.
#[derive(Default)]
struct Footnotes(Vec<String>);

impl Footnotes {
    fn mark(&mut self, reason: &str) -> String {
        let position = self.0.iter().position(|r| r == reason).unwrap_or_else(|| {
            self.0.push(reason.to_string());
            self.0.len() - 1
        });
        (position + 1).to_string()
    }

    fn notes(self) -> Vec<String> {
        self.0.into_iter().enumerate().map(|(i, r)| format!("{}. {r}", i + 1)).collect()
    }
}

/// A numeric cell that shows "n/a" with its reason when the value is missing.
fn optional_cell(text: String, present: bool, star: bool, reason: Option<&str>, notes: &mut Footnotes) -> Cell {
    let mut cell = number_cell(text, star && present);
    if !present {
        let reason = reason.unwrap_or("not computed");
        cell.title = Some(reason.to_string());
        cell.note = Some(notes.mark(reason));
    }
    cell
}

fn paper(text: String, star: bool, ours: Option<f64>, theirs: Option<f64>) -> Option<PaperValue> {
    let difference = match (ours, theirs) {
        (Some(a), Some(b)) => Some(signed_difference(a - b)),
        _ => None,
    };
    Some(PaperValue { text, star, difference })
}

/// The paper's number in row `at` of `values` (with its star from `stars`, if the column
/// has one), shown beside `ours`.
pub(super) fn paper_number(values: &[f64], stars: Option<&[bool]>, at: usize, ours: Option<f64>) -> Option<PaperValue> {
    let theirs = *values.get(at)?;
    let star = stars.and_then(|s| s.get(at).copied()).unwrap_or(false);
    paper(fixed(theirs, 3), star, ours, Some(theirs))
}

fn matrix_rows(m: &[[f64; 4]; 4]) -> Vec<Vec<String>> {
    m.iter().enumerate().map(|(i, row)| row.iter().enumerate().map(|(j, &x)| fixed(x, if i < 3 && j == 3 { 3 } else { 6 })).collect()).collect()
}

fn triple(v: &[f64; 3], decimals: usize) -> String {
    format!("{}, {}, {}", fixed(v[0], decimals), fixed(v[1], decimals), fixed(v[2], decimals))
}

/// Where the paper's table lists `label` (its columns are indexed like `order`).
fn paper_row(order: &[String], label: &str) -> Option<usize> {
    order.iter().position(|l| l == label)
}

/// A star of ours: the test was run and found a difference.
fn starred(significant: Option<bool>) -> bool {
    significant.unwrap_or(false)
}

fn t_test_name(kind: TTestKind) -> &'static str {
    match kind {
        TTestKind::Student => "Student",
        TTestKind::Welch => "Welch",
    }
}

/// A value of the paper check as the checks table prints it.
fn check_text(value: &CheckValue) -> String {
    match value {
        CheckValue::Number(x) => format!("{x:.3}"),
        CheckValue::Flag(b) => if *b { "*" } else { "-" }.to_string(),
        CheckValue::Text(t) => t.clone(),
        CheckValue::Missing(_) => NOT_AVAILABLE.to_string(),
    }
}

/// Labels of the paper's rows that no reproduced row matched.
fn unmatched_note<'a>(published: impl Iterator<Item = &'a str>, reproduced: &[&str]) -> Option<String> {
    let missing: Vec<&str> = published.filter(|label| !reproduced.contains(label)).collect();
    (!missing.is_empty()).then(|| format!("The paper's rows without a reproduced variant of the same label: {}.", missing.join(", ")))
}

pub fn build(model: &ReportModel) -> ReportView {
    let published = model.published.as_ref();
    // The checks belong to the paper's numbers: shown only beside them.
    let paper_check = published.and(model.paper_check.as_ref());
    ReportView {
        confidence_percent: format!("{} %", fixed(model.experiment.confidence * 100.0, 1).trim_end_matches(".0")),
        alpha: fixed(1.0 - model.experiment.confidence, 3),
        conclusions: conclusions::view(&model.conclusions),
        checks_passed: paper_check.map_or(0, |c| c.checks.iter().filter(|c| c.ok).count()),
        checks_total: paper_check.map_or(0, |c| c.checks.len()),
        sites: align_headers(sites_table(model)),
        variants: model.variants.iter().map(|v| variant_card(model, v)).collect(),
        table1: align_headers(table1(model)),
        table2: align_headers(table2(model)),
        error_summary: align_headers(error_summary_table(model)),
        table3: model.table3.as_ref().map(|rows| align_headers(table3(rows, published, &model.table3_inputs, 1.0 - model.experiment.confidence))),
        section5: model.section5.as_ref().map(|s5| align_headers(section5(s5, published, 1.0 - model.experiment.confidence))),
        checks: paper_check.filter(|c| !c.checks.is_empty()).map(|c| align_headers(checks_table(c))),
        paper_conclusion4: paper_check.and_then(|c| c.conclusion4_from_paper_alone.as_ref()).map(|c| paper_conclusion4(c, 1.0 - model.experiment.confidence)),
        tre: model.tre.as_ref().zip(model.advice.as_ref()).map(|(t, advice)| tre_view(model, t, advice)),
    }
}

fn sites_table(model: &ReportModel) -> Table {
    let rows = model
        .sites
        .iter()
        .map(|s| {
            let trained: Vec<&str> = model.variants.iter().filter(|v| v.training_sites.contains(&s.id)).map(|v| v.label.as_str()).collect();
            vec![
                text_cell(s.id.clone()),
                number_cell(fixed(s.position_n[0], 1), false),
                number_cell(fixed(s.position_n[1], 1), false),
                number_cell(fixed(s.position_n[2], 1), false),
                text_cell(if trained.is_empty() { "test only".to_string() } else { trained.join(", ") }),
            ]
        })
        .collect();
    Table {
        id: "sites".into(),
        headers: vec![header("Site"), header("x (mm)"), header("y (mm)"), header("z (mm)"), header("Training site of")],
        rows,
        notes: Vec::new(),
    }
}

fn variant_card(model: &ReportModel, v: &VariantInfo) -> VariantCard {
    VariantCard {
        id: v.id.clone(),
        label: v.label.clone(),
        method: v.method.as_str().to_string(),
        base_label: v.base.as_deref().map(|b| label_of(model, b)),
        training_sites: v.training_sites.join(", "),
        matrix: v.matrix.as_ref().map(matrix_rows),
        translation: v.translation_mm.as_ref().map(|t| triple(t, 3)),
        rpy: v.rpy_rad.as_ref().map(|r| triple(&[r[0] * 1e3, r[1] * 1e3, r[2] * 1e3], 3)),
        kernels: v
            .clusters
            .iter()
            .map(|k| KernelCard { center: triple(&k.center_n, 1), members: k.members.join(", "), matrix: matrix_rows(&k.matrix) })
            .collect(),
        notes: v.notes.clone(),
    }
}

fn table1(model: &ReportModel) -> Table {
    let published = model.published.as_ref();
    let alpha = 1.0 - model.experiment.confidence;
    let mut notes = Footnotes::default();
    // The site-level reading of each row, from the site bootstrap (tables/uncertainty.json).
    let site = |variant: &str| model.uncertainty.as_ref().and_then(|u| u.rows.iter().find(|r| r.variant == variant));
    let rows = model
        .table1
        .iter()
        .map(|row| {
            let theirs = published.and_then(|p| Some((&p.table1, paper_row(&p.table1.order, &row.label)?)));
            let reason = row.reason.as_deref();
            let mut r = optional_cell(fixed_or_na(row.r, 3), row.r.is_some(), false, reason, &mut notes);
            let mut p = optional_cell(p_value_at(row.p, alpha), row.p.is_some(), row.significant, reason, &mut notes);
            if let Some((t, at)) = theirs {
                r.paper = paper_number(&t.r, None, at, row.r);
                p.paper = paper_number(&t.p, Some(&t.significant), at, row.p);
            }
            let u = site(&row.variant);
            let ci = u.and_then(|u| u.r_bootstrap_ci).map_or(NOT_AVAILABLE.to_string(), |[lo, hi]| format!("[{}, {}]", fixed(lo, 3), fixed(hi, 3)));
            let holds = match u.and_then(|u| u.star_holds_at_site_level) {
                Some(true) => "holds",
                Some(false) => "does not hold",
                None => "-",
            };
            vec![text_cell(row.label.clone()), number_cell(row.n.to_string(), false), r, p, number_cell(ci, false), text_cell(holds)]
        })
        .collect();
    let mut notes = notes.notes();
    if let Some(u) = &model.uncertainty {
        let starred: Vec<&crate::tables::uncertainty::UncertaintyRow> = u.rows.iter().filter(|r| r.star_holds_at_site_level.is_some()).collect();
        let hold: Vec<&str> = starred.iter().filter(|r| r.star_holds_at_site_level == Some(true)).map(|r| r.label.as_str()).collect();
        let fail: Vec<&str> = starred.iter().filter(|r| r.star_holds_at_site_level == Some(false)).map(|r| r.label.as_str()).collect();
        let sites = u.rows.iter().map(|r| r.n_sites).max().unwrap_or(0);
        let mut line = format!(
            "r and p are seating-level: every seating counted as independent, as in the paper. The site interval is the {} percentile \
             interval of r over {} resamples of the sites (up to {sites}), each site's seatings together; a star holds at site level \
             when it excludes 0. Of the {} starred row{}, {} {}{}",
            format_args!("{} %", fixed(u.confidence * 100.0, 1).trim_end_matches(".0")),
            u.resamples,
            starred.len(),
            if starred.len() == 1 { "" } else { "s" },
            hold.len(),
            if hold.len() == 1 { "holds" } else { "hold" },
            if hold.is_empty() { String::new() } else { format!(" ({})", hold.join(", ")) }
        );
        if !fail.is_empty() {
            line += &format!("; {} {} not ({})", fail.len(), if fail.len() == 1 { "does" } else { "do" }, fail.join(", "));
        }
        notes.push(line + ".");
    }
    if let Some(p) = published {
        let labels: Vec<&str> = model.table1.iter().map(|r| r.label.as_str()).collect();
        notes.extend(unmatched_note(p.table1.order.iter().map(String::as_str), &labels));
    }
    Table {
        id: "table1".into(),
        headers: vec![
            header("Registration method"),
            header_titled("n", "seatings"),
            header_titled("r (seating-level)", "Pearson correlation of e with the distance from the origin of N, over the seatings"),
            header_titled("p (seating-level)", "two-sided, Student's t with n - 2 degrees of freedom: every seating counted as independent"),
            header_titled("r site interval", "percentile interval of a site bootstrap (sites resampled, their seatings together; tables/uncertainty.json)"),
            header_titled("star at site level", "a star holds at site level when the site interval of r excludes 0"),
        ],
        rows,
        notes,
    }
}

fn table2(model: &ReportModel) -> Table {
    let published = model.published.as_ref();
    let alpha = 1.0 - model.experiment.confidence;
    let mut notes = Footnotes::default();
    let rows = model
        .table2
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let theirs = published.and_then(|p| Some((&p.table2, paper_row(&p.table2.order, &row.label)?)));
            let reason = row.reason.as_deref();
            // The first row has nothing to be compared with: the paper prints "-".
            let comparison = |value: Option<f64>, text: String, star: bool, notes: &mut Footnotes| {
                if i == 0 && value.is_none() {
                    Cell { title: Some("first row: no previous row to compare with".into()), ..number_cell("-".into(), false) }
                } else {
                    optional_cell(text, value.is_some(), star, reason, notes)
                }
            };
            let ks_d = comparison(row.ks_statistic, fixed_or_na(row.ks_statistic, 3), false, &mut notes);
            let mut ks_p = comparison(row.ks_p, p_value_at(row.ks_p, alpha), starred(row.ks_significant), &mut notes);
            let mut mean = number_cell(fixed(row.mean_mm, 3), starred(row.mean_significant));
            let t_test = match row.t_test {
                None if i == 0 => text_cell("-"),
                None => text_cell(NOT_AVAILABLE),
                Some(kind) => text_cell(t_test_name(kind)),
            };
            let t = comparison(row.t_statistic, fixed_or_na(row.t_statistic, 3), false, &mut notes);
            let t_p = comparison(row.t_p, p_value_at(row.t_p, alpha), false, &mut notes);
            let mut variance = optional_cell(
                fixed_or_na(row.variance_mm2, 3),
                row.variance_mm2.is_some(),
                starred(row.variance_significant),
                Some(reason.unwrap_or("fewer than two errors")),
                &mut notes,
            );
            let levene = comparison(row.levene_statistic, fixed_or_na(row.levene_statistic, 3), false, &mut notes);
            let levene_p = comparison(row.levene_p, p_value_at(row.levene_p, alpha), false, &mut notes);
            if let Some((t, at)) = theirs {
                if let (Some(&their_ks_p), Some(&star)) = (t.ks_p.get(at), t.ks_significant.get(at)) {
                    ks_p.paper = paper(their_ks_p.map_or("-".into(), |p| fixed(p, 3)), star, row.ks_p, their_ks_p);
                }
                mean.paper = paper_number(&t.mean_mm, Some(&t.mean_significant), at, Some(row.mean_mm));
                variance.paper = paper_number(&t.variance_mm2, Some(&t.variance_significant), at, row.variance_mm2);
            }
            if let Some(reason) = in_sample_reason(model, i) {
                for cell in [&mut ks_p, &mut mean, &mut variance].into_iter().filter(|c| c.star) {
                    cell.note = Some(notes.mark(&reason));
                    cell.title = Some(reason.clone());
                    cell.class = Some("in-sample");
                }
            }
            vec![text_cell(row.label.clone()), number_cell(row.n.to_string(), false), ks_d, ks_p, mean, t_test, t, t_p, variance, levene, levene_p]
        })
        .collect();
    let mut notes = notes.notes();
    if let Some(p) = published {
        let labels: Vec<&str> = model.table2.iter().map(|r| r.label.as_str()).collect();
        notes.extend(unmatched_note(p.table2.order.iter().map(String::as_str), &labels));
    }
    Table {
        id: "table2".into(),
        headers: vec![
            header("Registration method"),
            header("n"),
            header_titled("KS D", "two-sample Kolmogorov-Smirnov statistic against the previous row"),
            header_titled("KS p", "star: the distributions differ"),
            header_titled("mean e (mm)", "star: the t-test finds the means differ"),
            header_titled("t-test", "Student's pooled when Levene is not significant, Welch's when it is"),
            header("t"),
            header("t p"),
            header_titled("s² (mm²)", "sample variance (ddof 1); star: Levene finds the variances differ"),
            header_titled("Levene W", "Brown-Forsythe (median-centred) Levene statistic"),
            header("Levene p"),
        ],
        rows,
        notes,
    }
}

/// Why the stars of Table II's row `i` compare training-site errors: the row's variant,
/// or the row before it, is scored only where it trained. No verdict cites such a star.
pub(super) fn in_sample_reason(model: &ReportModel, i: usize) -> Option<String> {
    let rows = &model.table2;
    let in_sample: Vec<String> = [(rows.get(i), ""), (i.checked_sub(1).and_then(|j| rows.get(j)), " (the row before)")]
        .into_iter()
        .filter_map(|(r, which)| r.filter(|r| model.scored_only_where_trained(&r.variant)).map(|r| format!("{}{which}", r.label)))
        .collect();
    let (verb, own) = if in_sample.len() > 1 { ("are", "they") } else { ("is", "it") };
    (!in_sample.is_empty()).then(|| format!("in-sample star: {} {verb} scored only at sites {own} trained on", in_sample.join(" and ")))
}

fn error_summary_table(model: &ReportModel) -> Table {
    let rows = model
        .variants
        .iter()
        .map(|v| {
            let errors = errors_of(model, &v.id);
            let summary = ErrorSummary::of(&errors);
            let value = |f: fn(&ErrorSummary) -> f64| number_cell(summary.as_ref().map_or(NOT_AVAILABLE.into(), |s| fixed(f(s), 3)), false);
            vec![
                text_cell(v.label.clone()),
                number_cell(errors.len().to_string(), false),
                value(|s| s.min),
                value(|s| s.median),
                value(|s| s.mean),
                value(|s| s.max),
                value(|s| s.rms),
            ]
        })
        .collect();
    Table {
        id: "error-summary".into(),
        headers: ["Registration method", "n", "min (mm)", "median (mm)", "mean (mm)", "max (mm)", "RMS (mm)"].iter().map(|h| header(h)).collect(),
        rows,
        notes: Vec::new(),
    }
}

/// Table III; cells of the fields in `inputs` came from the paper and are marked so.
pub(super) fn table3(rows: &[Table3Row], published: Option<&Published>, inputs: &[String], alpha: f64) -> Table {
    let is_input = |field: &str| inputs.iter().any(|f| f == field);
    let mark = |mut cell: Cell, field: &str| {
        if is_input(field) {
            cell.class = Some("input");
            cell.title = Some("input: taken from the paper's counts, not computed by this run".into());
        }
        cell
    };
    let mut notes = Footnotes::default();
    let table_rows = rows
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let theirs = published.and_then(|p| Some((&p.table3, paper_row(&p.table3.order, &row.label)?)));
            let mut mean = number_cell(fixed(row.mean_mm, 3), false);
            let mut max = number_cell(fixed(row.max_mm, 3), false);
            let mut ps = number_cell(row.ps_display.clone(), starred(row.significant));
            ps.title = Some(format!("unrounded {}", fixed(row.ps, 6)));
            let conover = if i == 0 && row.conover_p.is_none() {
                Cell { title: Some("first row: no previous row to compare with".into()), ..number_cell("-".into(), false) }
            } else {
                optional_cell(p_value_at(row.conover_p, alpha), row.conover_p.is_some(), false, Some("not computed"), &mut notes)
            };
            if let Some((t, at)) = theirs {
                mean.paper = paper_number(&t.mean_mm, None, at, Some(row.mean_mm));
                max.paper = paper_number(&t.max_mm, None, at, Some(row.max_mm));
                // Compared as displayed: the paper prints PS rounded up.
                let shown = row.ps_display.parse::<f64>().ok().filter(|x| x.is_finite()).unwrap_or(row.ps);
                ps.paper = paper_number(&t.ps, Some(&t.ps_significant), at, Some(shown));
            }
            vec![
                text_cell(row.label.clone()),
                number_cell(row.trials.to_string(), false),
                mark(number_cell(row.successes.to_string(), false), "successes"),
                mean,
                max,
                mark(ps, "ps"),
                mark(conover, "conover_p"),
            ]
        })
        .collect();
    let mut notes = notes.notes();
    if !inputs.is_empty() {
        notes.insert(0, "Shaded cells are inputs: they come from the paper's counts, not from this run.".into());
    }
    if let Some(p) = published {
        let labels: Vec<&str> = rows.iter().map(|r| r.label.as_str()).collect();
        notes.extend(unmatched_note(p.table3.order.iter().map(String::as_str), &labels));
    }
    Table {
        id: "table3".into(),
        headers: vec![
            header("Registration method"),
            header("trials n"),
            header("successes m"),
            header("mean e (mm)"),
            header("max e (mm)"),
            header_titled("PS", "one-sided Clopper-Pearson lower bound (eq. (18)), rounded up; star: differs from the previous row"),
            header_titled("Conover p", "one-sample Kolmogorov test, Conover's exact p for a Bernoulli null, against the previous row"),
        ],
        rows: table_rows,
        notes,
    }
}

pub(super) fn section5(s5: &Section5, published: Option<&Published>, alpha: f64) -> Table {
    let mut notes = Footnotes::default();
    let theirs = published.map(|p| &p.section5);
    let reason = s5.reason.as_deref();
    let mut line = |name: &str, r: Option<f64>, p: Option<f64>, paper_rp: Option<(f64, f64)>| {
        let significant = p.is_some_and(|p| p < alpha);
        let mut r_cell = optional_cell(fixed_or_na(r, 3), r.is_some(), false, reason, &mut notes);
        let mut p_cell = optional_cell(p_value_at(p, alpha), p.is_some(), significant, reason, &mut notes);
        if let Some((pr, pp)) = paper_rp {
            r_cell.paper = paper(fixed(pr, 3), false, r, Some(pr));
            p_cell.paper = paper(fixed(pp, 3), pp < alpha, p, Some(pp));
        }
        vec![text_cell(name), r_cell, p_cell]
    };
    let rows = vec![
        line("success against max error", s5.r_max_error, s5.p_max_error, theirs.map(|t| (t.r_max_error, t.p_max_error))),
        line("success against mean error", s5.r_mean_error, s5.p_mean_error, theirs.map(|t| (t.r_mean_error, t.p_mean_error))),
    ];
    Table {
        id: "section5".into(),
        headers: vec![header("Correlation (over the variants)"), header_titled("r", "Pearson r between the success fraction m/n and the error"), header("p")],
        rows,
        notes: notes.notes(),
    }
}

/// Conclusion 4 read from the paper's Table III alone.
fn paper_conclusion4(c: &crate::tables::PaperConclusion4, alpha: f64) -> String {
    format!(
        "Conclusion 4 on the paper's own Table III (its numbers alone): over its {} variants success follows max error with r = {} \
         and mean error with r = {}, and max and mean error correlate by {}; Meng, Rosenthal & Rubin's test of the two \
         correlations gives z = {}, p {}, so the paper's own numbers {} max error to be the better indicator.",
        c.n,
        fixed(c.r_max_error, 3),
        fixed(c.r_mean_error, 3),
        fixed(c.r_max_mean, 3),
        fixed(c.z, 2),
        crate::format::p_equals_at(Some(c.p), alpha),
        if c.max_error_better { "show" } else { "do not show" }
    )
}

fn checks_table(check: &PaperCheck) -> Table {
    let rows = check
        .checks
        .iter()
        .map(|c| {
            vec![
                text_cell(c.name.clone()),
                number_cell(check_text(&c.published), false),
                number_cell(check_text(&c.computed), false),
                Cell { class: Some(if c.ok { "ok" } else { "fail" }), ..text_cell(if c.ok { "yes" } else { "NO" }) },
            ]
        })
        .collect();
    Table { id: "checks".into(), headers: vec![header("Check"), header("Paper"), header("Implied by its counts"), header("Matches")], rows, notes: Vec::new() }
}

/// The "Predicted versus observed error" section: the ratio per variant, what it means,
/// the rigid-body check and the residual fields.
#[derive(Debug, Serialize)]
pub struct TreView {
    /// What FLE was estimated from, in words.
    pub fle: String,
    /// What the ratio means, in one sentence.
    pub meaning: String,
    /// This run's ratios, in one sentence.
    pub finding: String,
    pub ratios: Table,
    pub rigid: Table,
    /// The sites beyond 3 robust SDs, in words.
    pub rigid_finding: String,
    pub fields: Vec<FieldCard>,
}

#[derive(Debug, Serialize)]
pub struct FieldCard {
    pub label: String,
    pub base_label: String,
    pub lines: Vec<String>,
}

/// The mean scored error of `variant` and its count (`stats::descriptive`, as Table II's).
fn mean_error(model: &ReportModel, variant: &str) -> Option<(f64, usize)> {
    let errors: Vec<f64> = model.errors.iter().filter(|e| e.variant == variant).map(|e| e.e_mm).collect();
    crate::stats::descriptive::mean(&errors).map(|m| (m, errors.len()))
}

fn tre_view(model: &ReportModel, t: &crate::tables::tre::TreTable, advice: &Advice) -> TreView {
    let near_one = advice.thresholds.near_one;
    let fle = match &t.fle {
        Some(f) => format!(
            "Localisation error (FLE) of one seating: {} mm RMS in 3-D, pooled over {} (phase, site) groups of repeated seatings ({} seatings, {} degrees of freedom), each group about its own mean.",
            fixed(f.fle_rms_mm, 4),
            f.groups,
            f.seatings,
            f.degrees_of_freedom
        ),
        None => "No site has two seatings in one phase: the localisation error, and so the prediction, cannot be estimated.".to_string(),
    };
    let meaning = format!(
        "The ratio is the observed RMS error over the RMS error predicted from the seatings' own repeatability alone \
         (Fitzpatrick, West & Maurer 1998, eq. 46, plus the scored seating's own localisation error). \
         Near 1 (below {near_one}), localisation noise dominates: more touches per site, or training sites spread wider, reduce the error. \
         Far above 1, systematic error (of the robot, the plate or the sites' positions) dominates: no choice of touch points removes it, \
         only removing its cause (a kinematic calibration of the robot, a flatter plate, re-measured sites) or a local correction (such as a residual field) does."
    );
    let mut notes = Footnotes::default();
    let rows = t
        .variants
        .iter()
        .map(|v| {
            let reason = v.note.as_deref();
            let mut cells = vec![
                text_cell(v.label.clone()),
                number_cell(v.training_sites.to_string(), false),
                number_cell(fixed(v.reps_per_training_site, 2), false),
                optional_cell(fixed_or_na(v.fle_eff_rms_mm, 4), v.fle_eff_rms_mm.is_some(), false, reason, &mut notes),
                optional_cell(fixed_or_na(v.predicted_rms_mm, 4), v.predicted_rms_mm.is_some(), false, reason, &mut notes),
                optional_cell(fixed_or_na(v.observed_rms_mm, 4), v.observed_rms_mm.is_some(), false, Some("no scored seating"), &mut notes),
                optional_cell(fixed_or_na(v.ratio, 2), v.ratio.is_some(), false, reason, &mut notes),
            ];
            let reading = advice.tre_reading.iter().find(|r| r.variant == v.variant).and_then(|r| r.text.clone());
            cells.push(text_cell(reading.unwrap_or_else(|| NOT_AVAILABLE.to_string())));
            cells
        })
        .collect();
    let ratios = Table {
        id: "tre".into(),
        headers: vec![
            header("Variant"),
            header_titled("N", "training sites"),
            header_titled("reps", "training seatings averaged per training site"),
            header_titled("FLE_eff (mm)", "FLE / sqrt(reps): the localisation error of a training site's mean"),
            header_titled("predicted (mm)", "RMS over the scored seatings of sqrt(TRE² + FLE²)"),
            header_titled("observed (mm)", "RMS of the scored errors"),
            header_titled("ratio", "observed / predicted"),
            header("Reading"),
        ],
        rows,
        notes: notes.notes(),
    };
    let rigid_rows = t
        .rigid_checks
        .iter()
        .map(|r| match &r.check {
            Some(c) => {
                let largest = c.sites.iter().max_by(|a, b| a.residual_mm.total_cmp(&b.residual_mm));
                vec![
                    text_cell(r.label.clone()),
                    number_cell(c.sites.len().to_string(), false),
                    number_cell(fixed(c.median_mm, 4), false),
                    number_cell(fixed(c.mad_mm, 4), false),
                    // Below the rule's minimum the robust z of 3 or 4 residuals means nothing.
                    text_cell(largest.map_or(NOT_AVAILABLE.to_string(), |s| {
                        if judged(c) {
                            format!("{} ({} mm, robust z {})", s.site, fixed(s.residual_mm, 4), fixed(s.robust_z, 2))
                        } else {
                            format!("{} ({} mm)", s.site, fixed(s.residual_mm, 4))
                        }
                    })),
                    text_cell(match (judged(c), c.outliers.is_empty()) {
                        (false, _) => format!("cannot decide: {} training sites, the rule needs {MIN_SITES_FOR_OUTLIERS}", c.sites.len()),
                        (true, true) => "none".to_string(),
                        (true, false) => c.outliers.join(", "),
                    }),
                    text_cell(largest.and_then(|s| left_out_change(model, &r.variant, &s.site)).unwrap_or_else(|| "-".into())),
                ]
            }
            None => vec![
                text_cell(r.label.clone()),
                text_cell(NOT_AVAILABLE),
                text_cell(NOT_AVAILABLE),
                text_cell(NOT_AVAILABLE),
                text_cell(r.note.clone().unwrap_or_default()),
                text_cell(NOT_AVAILABLE),
                text_cell("-"),
            ],
        })
        .collect();
    let rigid = Table {
        id: "rigid-check".into(),
        headers: vec![
            header("Variant"),
            header_titled("sites", "training sites"),
            header_titled("median (mm)", "median least-squares residual over the training sites"),
            header_titled("MAD (mm)", "median absolute deviation of the residuals"),
            header("Largest residual"),
            header_titled("Beyond 3 robust SD", "sites whose residual exceeds the median by more than 3 × 1.4826 MAD"),
            header_titled("Leaving it out", "the mean error at the largest-residual site, fitted with it and refitted without it"),
        ],
        rows: rigid_rows,
        notes: Vec::new(),
    };
    let fields = model
        .residual_fields
        .iter()
        .map(|f| {
            let d = &f.details;
            let no_field = d.field.candidates.first().and_then(|c| c.loo_rms_mm);
            let mut lines = vec![match (d.field.length_scale_mm, d.field.noise_ratio) {
                (Some(length), Some(ratio)) => format!(
                    "Squared-exponential field over {} training sites: length scale {} mm ({} × the median site spacing {} mm), noise ratio λ = {}.",
                    d.field.sites.len(),
                    fixed(length, 1),
                    fixed(length / d.field.median_spacing_mm, 2),
                    fixed(d.field.median_spacing_mm, 1),
                    format_ratio(ratio)
                ),
                _ => "Leave-one-out chose no field: the correction is zero and the variant is its base.".to_string(),
            }];
            lines.push(format!(
                "Leave-one-out on the training sites: {} mm RMS with the field, {} mm without (the base alone).",
                fixed(d.field.loo_rms_mm, 4),
                fixed_or_na(no_field, 4)
            ));
            lines.push(format!(
                "Training-site residual in sample: {} mm RMS before, {} mm after the field.",
                fixed(d.base_training_rms_mm, 4),
                fixed(d.corrected_training_rms_mm, 4)
            ));
            if let (Some((corrected, n)), Some((base, _))) = (mean_error(model, &f.variant), mean_error(model, &d.base)) {
                lines.push(format!(
                    "Mean scored error: {} mm with the field, {} mm for the base ({n} seatings). Scored sites that are also training sites are in-sample for the field; \
                     the leave-one-out numbers above are the honest estimate of what it gains away from them.",
                    fixed(corrected, 4),
                    fixed(base, 4)
                ));
            }
            lines.push("registrations.json carries the field (training points, weights, kernel, length scale) and its formula, so another program can apply it.".to_string());
            FieldCard { label: label_of(model, &f.variant), base_label: label_of(model, &d.base), lines }
        })
        .collect();
    TreView {
        fle,
        meaning,
        finding: advice.tre_finding.clone(),
        ratios: align_headers(ratios),
        rigid: align_headers(rigid),
        rigid_finding: advice.rigid_finding.clone(),
        fields,
    }
}

fn format_ratio(ratio: f64) -> String {
    if (1e-3..1e3).contains(&ratio) { fixed(ratio, 3).trim_end_matches('0').trim_end_matches('.').to_string() } else { format!("{ratio:e}") }
}

/// "0.41 → 0.63 mm": the mean error at `site`, fitted with it and refitted without it
/// (the leave-one-site-out refits), where the variant has them.
fn left_out_change(model: &ReportModel, variant: &str, site: &str) -> Option<String> {
    let row = model.heldout.as_ref()?.rows.iter().find(|r| r.variant == variant)?;
    let at = row.loso_sites.iter().find(|s| s.site == site)?;
    Some(format!("{} → {} mm at {site}", fixed(at.in_sample_mean_mm, 3), fixed(at.loso_mean_mm, 3)))
}
