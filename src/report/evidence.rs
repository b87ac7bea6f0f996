//! The report's evidence sections, formatted for the template: this run against the
//! paper (kept apart from the paper's self-consistency), Table III on the capture model's
//! own outcomes, and how sure the numbers are (site bootstrap, paired tests, held-out
//! scores, like-for-like held-out comparisons), each led by plain sentences computed from
//! the run.

use serde::Serialize;

use super::cells::{Table, align_headers, header, header_titled, number_cell, text_cell};
use super::model::ReportModel;
use super::view::{section5, table3};
use crate::format::{fixed, fixed_or_na, p_value};
use crate::registration::Method;
use crate::tables::agreement::{Agreement, CellKind, TableAgreement, ValueAgreement};

#[derive(Debug, Serialize)]
pub struct EvidenceView {
    /// The summary's first lines: this run against the paper, per table, then the
    /// paper's self-consistency.
    pub summary: Vec<String>,
    pub agreement: Option<AgreementView>,
    /// Table III and Section V on the capture model's outcomes.
    pub table3_model: Option<Table>,
    pub section5_model: Option<Table>,
    /// Sentences on Table III's inputs and ties.
    pub validation_notes: Vec<String>,
    pub sureness: Option<SurenessView>,
}

#[derive(Debug, Serialize)]
pub struct AgreementView {
    pub counts: Table,
    /// Every compared cell where the run and the paper differ.
    pub differences: Table,
    /// Where they differ most, and the reasons known.
    pub explanations: Vec<String>,
    pub inputs: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct SurenessView {
    pub plain: Vec<String>,
    pub uncertainty: Option<Table>,
    pub heldout: Option<Table>,
    pub paired: Option<Table>,
    /// Table II's adjacent rows again, held-out and paired on their common sites.
    pub like_for_like: Option<Table>,
}

/// How the report names a table of `agreement.json`.
fn table_name(table: &str) -> &'static str {
    match table {
        "table1" => "Table I",
        "table2" => "Table II",
        "table3" => "Table III",
        "section5" => "Section V",
        "table3_model" => "Table III (model)",
        "section5_model" => "Section V (model)",
        _ => "?",
    }
}

fn a_of_b(agree: usize, total: usize) -> String {
    format!("{agree} of {total}")
}

/// What starring every row and starring none would score, to read a star count against:
/// "starring every row scores 5, none 2".
pub(super) fn star_baselines(c: &TableAgreement) -> String {
    format!("starring every row scores {}, none {}", c.stars_if_all_starred, c.stars_if_none_starred)
}

/// "stars 4 of 7 (starring every row scores 5, none 2), values 1 of 7" (parts with
/// nothing to count are left out).
fn counts_text(c: &TableAgreement) -> String {
    let mut parts = Vec::new();
    if c.stars_total > 0 {
        parts.push(format!("stars {} ({})", a_of_b(c.stars_agree, c.stars_total), star_baselines(c)));
    }
    if c.values_total > 0 {
        parts.push(format!("values {}", a_of_b(c.values_agree, c.values_total)));
    }
    parts.join(", ")
}

fn values_only(v: &ValueAgreement) -> TableAgreement {
    TableAgreement { values_agree: v.values_agree, values_total: v.values_total, ..TableAgreement::default() }
}

/// The tables compared, with their names as the report calls them.
fn compared(a: &Agreement) -> Vec<(&'static str, TableAgreement)> {
    let t = &a.tables;
    let mut list = vec![("Table I", t.table1), ("Table II", t.table2)];
    if t.table3.stars_total + t.table3.values_total > 0 {
        list.push(("Table III", t.table3));
        list.push(("Section V", values_only(&t.section5)));
    }
    if let (Some(t3), Some(s5)) = (t.table3_model, t.section5_model) {
        list.push(("Table III, capture model", t3));
        list.push(("Section V, capture model", values_only(&s5)));
    }
    list
}

pub fn build(model: &ReportModel) -> EvidenceView {
    let agreement = model.agreement.as_ref().zip(model.published.as_ref()).map(|(a, _)| agreement_view(model, a));
    let mut summary = Vec::new();
    if let Some(a) = &model.agreement {
        let per_table: Vec<String> = compared(a).iter().map(|(name, c)| format!("{name}: {}", counts_text(c))).collect();
        summary.push(format!("This run versus the paper: {}.", per_table.join("; ")));
        if !a.inputs.is_empty() {
            summary.push(format!("Not counted, because they come from the paper rather than from this run: {}.", a.inputs.join(", ")));
        }
    }
    if let Some(check) = model.paper_check.as_ref().filter(|_| model.published.is_some()) {
        let ok = check.checks.iter().filter(|c| c.ok).count();
        summary.push(format!(
            "The paper's self-consistency (its own counts imply its PS column, stars and Section V; reads the published numbers alone): {} checks hold.",
            a_of_b(ok, check.checks.len())
        ));
    }
    if let Some(line) = held_out_headline(model) {
        // Without the paper to compare with, what a lab would get comes first.
        if model.published.is_none() {
            summary.insert(0, line);
        } else {
            summary.push(line);
        }
    }
    let alpha = 1.0 - model.experiment.confidence;
    EvidenceView {
        summary,
        agreement,
        table3_model: model.table3_model.as_ref().map(|rows| align_headers(table3(rows, model.published.as_ref(), &[], alpha))),
        section5_model: model.section5_model.as_ref().map(|s| align_headers(section5(s, model.published.as_ref(), alpha))),
        validation_notes: validation_notes(model),
        sureness: sureness(model),
    }
}

fn agreement_view(model: &ReportModel, a: &Agreement) -> AgreementView {
    let counts = Table {
        id: "agreement".into(),
        headers: vec![
            header("Table"),
            header_titled("stars agree", "significance marks that equal the paper's"),
            header_titled("if every row starred", "what a table starring every compared row would score: the paper's star count"),
            header_titled("if no row starred", "what a table starring no row would score: the paper's blanks"),
            header_titled("values agree", "values equal to the paper's to its printed digits (|run − paper| ≤ 0.0005)"),
        ],
        rows: compared(a)
            .iter()
            .map(|(name, c)| {
                let count = |agree, total| if total == 0 { "-".to_string() } else { a_of_b(agree, total) };
                vec![
                    text_cell(*name),
                    number_cell(count(c.stars_agree, c.stars_total), false),
                    number_cell(count(c.stars_if_all_starred, c.stars_total), false),
                    number_cell(count(c.stars_if_none_starred, c.stars_total), false),
                    number_cell(count(c.values_agree, c.values_total), false),
                ]
            })
            .collect(),
        notes: Vec::new(),
    };
    let shown = |kind: CellKind, v: Option<f64>| match (kind, v) {
        (_, None) => "n/a".to_string(),
        (CellKind::Star, Some(x)) => if x > 0.5 { "*" } else { "-" }.to_string(),
        (CellKind::Value, Some(x)) => fixed(x, 3),
    };
    let differences = Table {
        id: "differences".into(),
        headers: vec![header("Table"), header("Row"), header("Field"), header("This run"), header("Paper")],
        rows: a
            .cells
            .iter()
            .filter(|c| !c.agree)
            .map(|c| {
                vec![
                    text_cell(table_name(&c.table)),
                    text_cell(c.row.clone()),
                    text_cell(c.field.replace('_', " ")),
                    number_cell(shown(c.kind, c.run), false),
                    number_cell(shown(c.kind, Some(c.paper)), false),
                ]
            })
            .collect(),
        notes: Vec::new(),
    };
    AgreementView { counts: align_headers(counts), differences: align_headers(differences), explanations: explanations(model, a), inputs: a.inputs.clone() }
}

/// Plain words on where the run and the paper differ most, with the reasons this run's
/// own numbers give.
fn explanations(model: &ReportModel, a: &Agreement) -> Vec<String> {
    let mut out = Vec::new();
    // The largest value difference of each of the run's own tables.
    for table in ["table1", "table2", "table3", "section5"] {
        let name = table_name(table);
        let gap = |c: &&crate::tables::agreement::CellAgreement| c.run.map_or(0.0, |r| (r - c.paper).abs());
        let largest = a.cells.iter().filter(|c| c.table == table && c.kind == CellKind::Value && !c.agree).max_by(|x, y| gap(x).total_cmp(&gap(y)));
        if let Some(c) = largest {
            out.push(format!(
                "{name}: the largest difference is {} of {}, {} here against {} in the paper.",
                c.field.replace('_', " "),
                if c.row.is_empty() { "the correlation" } else { c.row.as_str() },
                c.run.map_or("n/a".into(), |r| fixed(r, 3)),
                fixed(c.paper, 3)
            ));
        }
    }
    // Annealing that barely moves its base.
    for v in model.variants.iter().filter(|v| v.method == Method::Annealing) {
        let (Some(base), Some(from_ls)) = (v.base.as_deref(), v.from_least_squares_mm) else { continue };
        let mean = |id: &str| model.table2.iter().find(|r| r.variant == id).map(|r| r.mean_mm);
        let base_label = super::cells::label_of(model, base);
        let (Some(m), Some(mb)) = (mean(&v.id), mean(base)) else { continue };
        let paper = model.published.as_ref().and_then(|p| {
            let at = |label: &str| p.table2.order.iter().position(|l| l == label).map(|i| p.table2.mean_mm[i]);
            Some((at(&v.label)?, at(&base_label)?))
        });
        if let Some((pm, pb)) = paper.filter(|(pm, pb)| (pb - pm) > 2.0 * (mb - m).abs()) {
            let here = if m <= mb {
                format!("improves on {base_label} by {} mm", fixed(mb - m, 3))
            } else {
                format!("is worse than {base_label} by {} mm", fixed(m - mb, 3))
            };
            out.push(format!(
                "{} {here} here ({} → {} mm); in the paper it improves by {} mm ({} → {} mm). It ends {} mm from the least-squares fit \
                 of the same training seatings, which is the optimum of the cost it anneals (eq. (9)); a fit to the base's own sites cannot \
                 correct the error it makes away from them. The paper's eq. (8) speaks of \"all points\", which may mean more points than the base's.",
                v.label,
                fixed(mb, 3),
                fixed(m, 3),
                fixed(pb - pm, 3),
                fixed(pb, 3),
                fixed(pm, 3),
                fixed(from_ls, 3)
            ));
        }
    }
    // Correlation with distance that the paper finds and the run does not.
    if let Some(p) = &model.published {
        for row in &model.table1 {
            let Some(i) = p.table1.order.iter().position(|l| *l == row.label) else { continue };
            // Far weaker than the paper's.
            let Some(r) = row.r.filter(|r| *r < p.table1.r[i] - 0.2) else { continue };
            let variant = model.variants.iter().find(|v| v.id == row.variant);
            if variant.is_some_and(|v| v.method == Method::ThreePoint) && model.dataset.source == "simulated" {
                out.push(format!(
                    "{}: r = {} here against {} in the paper. In the simulated testbed the plate's bow peaks mid-plate, so a corner-trained \
                     fit errs most in the middle of the pattern rather than in proportion to the distance from the origin of N.",
                    row.label,
                    fixed(r, 3),
                    fixed(p.table1.r[i], 3)
                ));
            }
        }
    }
    if model.dataset.source == "simulated" {
        let seed = model.dataset.generator.as_ref().map_or(String::new(), |g| format!(" with seed {}", g.seed));
        out.push(format!(
            "The testbed model was calibrated toward the paper's magnitudes{seed}: agreement of mean errors is partly by construction; \
             agreement of the stars is the real test."
        ));
    }
    out
}

fn validation_notes(model: &ReportModel) -> Vec<String> {
    let mut notes = Vec::new();
    if !model.table3_inputs.is_empty() {
        notes.push(format!(
            "The dataset's peg outcomes were reconstructed from the paper's counts: Table III's {} are inputs taken from the paper \
             (marked), not results of this run. Only its mean and max errors are computed here. The capture model's own outcomes \
             are shown below.",
            model.table3_inputs.join(", ")
        ));
    }
    // Equal PS in the run's Table III, which the paper may order differently.
    if let (Some(rows), Some(p)) = (&model.table3, &model.published) {
        for pair in rows.windows(2) {
            if pair[0].ps_display != pair[1].ps_display {
                continue;
            }
            let at = |label: &str| p.table3.order.iter().position(|l| l == label);
            if let (Some(a), Some(b)) = (at(&pair[0].label), at(&pair[1].label))
                && a > b
            {
                notes.push(format!(
                    "{} and {} tie at PS {}. Ties keep the experiment's order here, while the paper lists {} first, so the star of \
                     the second of the two sits on another row; stars are compared by variant.",
                    pair[0].label, pair[1].label, pair[0].ps_display, pair[1].label
                ));
            }
        }
    }
    notes
}

/// Each variant's held-out mean against its in-sample mean, in one sentence.
fn held_out_headline(model: &ReportModel) -> Option<String> {
    let h = model.heldout.as_ref()?;
    let parts: Vec<String> = h
        .rows
        .iter()
        .filter_map(|r| {
            let held = r.loso.or(r.held_out_sites)?;
            Some(format!(
                "{} {} mm (in-sample {} mm, {:+.0} %)",
                r.label,
                fixed(held.mean_mm, 3),
                fixed(r.in_sample.mean_mm, 3),
                100.0 * (held.mean_mm / r.in_sample.mean_mm - 1.0)
            ))
        })
        .collect();
    (!parts.is_empty()).then(|| {
        format!(
            "Scored where it did not train (leave-one-site-out refits where the method can refit, else only the sites it did not \
             train on), the mean error is: {}.",
            parts.join("; ")
        )
    })
}

pub(super) fn percent(x: f64) -> String {
    format!("{} %", fixed(100.0 * x, 0))
}

pub(super) fn interval(ci: [f64; 2]) -> String {
    format!("[{}, {}]", fixed(ci[0], 3), fixed(ci[1], 3))
}

fn sureness(model: &ReportModel) -> Option<SurenessView> {
    let (u, h, p) = (model.uncertainty.as_ref(), model.heldout.as_ref(), model.paired.as_ref());
    if u.is_none() && h.is_none() && p.is_none() && model.like_for_like.is_none() {
        return None;
    }
    let level = percent(model.experiment.confidence);
    let mut plain = Vec::new();
    if let Some(u) = u {
        for r in &u.rows {
            let mut line = format!(
                "{}: mean error {} mm, {level} site-bootstrap interval {} mm (from {} sites",
                r.label,
                fixed(r.mean_mm, 3),
                interval(r.mean_ci),
                r.n_sites
            );
            if let Some(w) = r.width_ratio() {
                line += &format!("; {}× the width of the interval that treats the {} seatings as independent", fixed(w, 1), r.n);
            }
            line += ")";
            if let Some(hr) = h.and_then(|h| h.rows.iter().find(|x| x.variant == r.variant)) {
                // The figure to act on, with its own site-bootstrap interval (like_for_like).
                let held_ci = model
                    .like_for_like
                    .as_ref()
                    .and_then(|l| l.variants.iter().find(|v| v.variant == r.variant))
                    .and_then(|v| v.mean_ci)
                    .map_or(String::new(), |ci| format!(" (interval {} mm)", interval(ci)));
                match (hr.loso, hr.held_out_sites) {
                    (Some(l), _) => {
                        line += &format!(
                            "; scored at each training site by a refit without it, {} mm{held_ci}, {} above its in-sample figure",
                            fixed(l.mean_mm, 3),
                            percent(hr.loso_increase().unwrap_or(0.0))
                        )
                    }
                    (None, Some(o)) => {
                        line += &format!(
                            "; scored only where it did not train, {} mm{held_ci}, {} above its in-sample figure",
                            fixed(o.mean_mm, 3),
                            percent(o.mean_mm / hr.in_sample.mean_mm - 1.0)
                        )
                    }
                    (None, None) => {}
                }
            }
            plain.push(line + ".");
        }
    }
    if let (Some(p), Some(published)) = (p, &model.published) {
        let stars: Vec<(&str, bool, bool)> = p
            .rows
            .iter()
            .filter_map(|r| {
                let i = published.table2.order.iter().position(|l| *l == r.label)?;
                Some((r.label.as_str(), published.table2.mean_significant[i], r.significant))
            })
            .collect();
        let paper_stars: Vec<&str> = stars.iter().filter(|s| s.1).map(|s| s.0).collect();
        let survive: Vec<&str> = stars.iter().filter(|s| s.1 && s.2).map(|s| s.0).collect();
        plain.push(format!(
            "Of the paper's {} Table II mean stars ({}), {} survive a paired test on per-site means with Holm's adjustment{}.",
            paper_stars.len(),
            paper_stars.join(", "),
            survive.len(),
            if survive.is_empty() { String::new() } else { format!(": {}", survive.join(", ")) }
        ));
        let own: Vec<&str> = p
            .rows
            .iter()
            .filter(|r| model.table2.iter().any(|t| t.variant == r.variant && t.mean_significant == Some(true)))
            .map(|r| r.label.as_str())
            .collect();
        let own_survive: Vec<&str> = p.rows.iter().filter(|r| r.significant && own.contains(&r.label.as_str())).map(|r| r.label.as_str()).collect();
        plain.push(format!(
            "Of this run's {} Table II mean stars ({}), {} survive pairing and Holm{}.",
            own.len(),
            own.join(", "),
            own_survive.len(),
            if own_survive.is_empty() { String::new() } else { format!(": {}", own_survive.join(", ")) }
        ));
    }
    let like_for_like = super::like_for_like::adjacent(model).map(|(line, table)| {
        plain.push(line);
        table
    });
    // Conclusion 4's test is the comparison of the two correlations: its power (the node's, by simulation) is the one quoted.
    let c4 = model.conclusions.rows.iter().find_map(|c| c.primary.correlations.as_ref());
    if let Some((c, power, [paper_max, paper_mean])) = c4.and_then(|c| Some((c, c.mrr_power?, [c.paper_r_max_error?, c.paper_r_mean_error?]))) {
        plain.push(format!(
            "Section V compares two correlations over {} variants (Meng, Rosenthal & Rubin). As a design figure: were they the \
             paper's (r = {} with max error, {} with mean error), with max and mean error as correlated as here, the comparison \
             would be significant in the paper's direction with probability {} (by simulation).",
            c.n_variants,
            fixed(paper_max, 3),
            fixed(paper_mean, 3),
            fixed(power, 3)
        ));
    }
    Some(SurenessView {
        plain,
        uncertainty: u.map(|u| align_headers(uncertainty_table(model, u))),
        heldout: h.map(|h| align_headers(heldout_table(h))),
        paired: p.map(|p| align_headers(paired_table(model, p))),
        like_for_like,
    })
}

fn uncertainty_table(model: &ReportModel, u: &crate::tables::uncertainty::Uncertainty) -> Table {
    let paper_mean = |label: &str| {
        let p = model.published.as_ref()?;
        p.table2.order.iter().position(|l| l == label).map(|i| p.table2.mean_mm[i])
    };
    Table {
        id: "uncertainty".into(),
        headers: vec![
            header("Registration method"),
            header("sites"),
            header("mean e (mm)"),
            header_titled("site interval", "percentile interval of a site bootstrap (sites resampled, their seatings together)"),
            header_titled("iid interval", "t interval treating every seating as independent"),
            header("paper mean"),
            header_titled("max e (mm)", "no bootstrap interval: a resample only repeats observed sites, so its max cannot exceed the observed one"),
            header_titled("r", "Table I's r, over the seatings"),
            header_titled("r site interval", "percentile interval of the same site bootstrap"),
            header_titled("r seating interval", "Fisher's z interval, treating every seating as independent"),
        ],
        rows: u
            .rows
            .iter()
            .map(|r| {
                vec![
                    text_cell(r.label.clone()),
                    number_cell(r.n_sites.to_string(), false),
                    number_cell(fixed(r.mean_mm, 3), false),
                    number_cell(interval(r.mean_ci), false),
                    number_cell(r.iid_mean_ci.map_or("n/a".into(), interval), false),
                    number_cell(paper_mean(&r.label).map_or("-".into(), |m| fixed(m, 3)), false),
                    number_cell(fixed(r.max_mm, 3), false),
                    number_cell(fixed_or_na(r.r, 3), false),
                    number_cell(r.r_bootstrap_ci.map_or("n/a".into(), interval), false),
                    number_cell(r.r_ci.map_or("n/a".into(), interval), false),
                ]
            })
            .collect(),
        notes: vec![
            format!("{} resamples, seeded from the experiment seed {}.", u.resamples, u.seed),
            "The max has no bootstrap interval: a resample only repeats observed sites, so its max can never exceed the observed max, and an interval would read as a bound on the error, which it is not.".to_string(),
        ],
    }
}

fn heldout_table(h: &crate::tables::heldout::Heldout) -> Table {
    let summary = |s: Option<crate::tables::heldout::ScoreSummary>| s.map_or("-".to_string(), |s| format!("{} (n {})", fixed(s.mean_mm, 3), s.n));
    let mut notes = Vec::new();
    let rows = h
        .rows
        .iter()
        .map(|r| {
            let worse = match (r.loso, r.held_out_sites) {
                (Some(_), _) => r.loso_increase(),
                (None, Some(o)) => Some(o.mean_mm / r.in_sample.mean_mm - 1.0),
                _ => None,
            };
            if let Some(reason) = &r.loso_reason {
                notes.push(format!("{}: no leave-one-site-out refit ({reason}).", r.label));
            }
            vec![
                text_cell(r.label.clone()),
                number_cell(summary(Some(r.in_sample)), false),
                number_cell(summary(r.held_out_sites), false),
                number_cell(summary(r.loso), false),
                number_cell(worse.map_or("-".into(), |w| format!("{:+.0} %", 100.0 * w)), false),
            ]
        })
        .collect();
    Table {
        id: "heldout".into(),
        headers: vec![
            header("Registration method"),
            header_titled("in-sample mean (mm)", "every scored seating, as Table II"),
            header_titled("held-out sites (mm)", "only the sites the variant did not train on"),
            header_titled("leave-one-site-out (mm)", "each training site scored by a refit without it"),
            header_titled("held-out vs in-sample", "leave-one-site-out where available, else held-out sites"),
        ],
        rows,
        notes,
    }
}

fn paired_table(model: &ReportModel, p: &crate::tables::paired::Paired) -> Table {
    let table2_star = |id: &str| model.table2.iter().find(|r| r.variant == id).and_then(|r| r.mean_significant);
    Table {
        id: "paired".into(),
        headers: vec![
            header("Registration method"),
            header("against"),
            header("sites"),
            header_titled("difference (mm)", "mean over sites of this row minus the previous"),
            header_titled("paired t p", "scipy ttest_rel on per-site means"),
            header_titled("Wilcoxon p", "signed-rank on per-site means"),
            header_titled("Holm p", "Wilcoxon p adjusted over the rows; star: significant"),
            header_titled("Table II mean star", "the unpaired t-test of Table II (80 seatings as independent)"),
        ],
        rows: p
            .rows
            .iter()
            .map(|r| {
                vec![
                    text_cell(r.label.clone()),
                    text_cell(super::cells::label_of(model, &r.previous)),
                    number_cell(r.n_sites.to_string(), false),
                    number_cell(fixed(r.mean_diff_mm, 3), false),
                    number_cell(p_value(r.t_p), false),
                    number_cell(p_value(r.wilcoxon_p), false),
                    number_cell(p_value(r.holm_p), r.significant),
                    text_cell(match table2_star(&r.variant) {
                        Some(true) => "*",
                        Some(false) => "-",
                        None => "n/a",
                    }),
                ]
            })
            .collect(),
        notes: Vec::new(),
    }
}
