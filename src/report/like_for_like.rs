//! Table II's adjacent rows compared like for like (each pair on the sites where both have
//! a held-out score), Holm over the adjacent rows: the `conclusions` node's
//! `table2_adjacent` rows rendered as a table and a sentence.

use super::cells::{Table, align_headers, header, header_titled, number_cell, text_cell};
use super::model::ReportModel;
use crate::format::{fixed, p_value};
use crate::tables::conclusions::{ContrastRow, Reading};

fn interval(ci: [f64; 2]) -> String {
    format!("[{}, {}]", fixed(ci[0], 3), fixed(ci[1], 3))
}

/// The plain sentence and the table of Table II's adjacent rows compared like for like.
pub fn adjacent(model: &ReportModel) -> Option<(String, Table)> {
    model.like_for_like.as_ref()?;
    let contrasts: &[ContrastRow] = &model.conclusions.table2_adjacent;
    if contrasts.is_empty() {
        return None;
    }
    let alpha = 1.0 - model.experiment.confidence;
    let significant_p = |c: &ContrastRow| c.adjusted_p.is_some_and(|p| p < alpha);
    let assessable: Vec<&ContrastRow> = contrasts.iter().filter(|c| c.pair.assessable).collect();
    let significant: Vec<String> = assessable
        .iter()
        .filter(|c| significant_p(c))
        .map(|c| {
            let lean = match c.reading {
                Reading::Lower => "lower",
                Reading::Higher => "higher",
                _ => "no direction: the rank sums and the mean disagree",
            };
            format!("{} ({lean})", c.pair.a_label)
        })
        .collect();
    let counts: Vec<String> = contrasts.iter().map(|c| c.pair.n_sites.to_string()).collect();
    let plain = format!(
        "Held-out and like for like (each pair of adjacent Table II rows on the sites neither trained on, paired per site, Holm over \
         the {} adjacent rows): {} of them have at least 3 common sites ({} sites per pair), {} significant{}. Beside each \
         signed-rank p, the paired t-test on the same differences with its own interval at the level Holm tests it at.",
        contrasts.len(),
        assessable.len(),
        counts.join(", "),
        significant.len(),
        if significant.is_empty() { String::new() } else { format!(": {}", significant.join(", ")) }
    );
    let mut notes = Vec::new();
    let dash = || number_cell("-".to_string(), false);
    let table_rows = contrasts
        .iter()
        .map(|c| {
            let p = &c.pair;
            let label = super::cells::label_of(model, &p.a);
            let against = text_cell(super::cells::label_of(model, &p.b));
            if let Some(reason) = p.reason.as_ref() {
                notes.push(format!("{label}: {reason}."));
            }
            if p.mean_diff_mm.is_none() {
                return vec![text_cell(label), against, dash(), dash(), dash(), dash(), dash(), dash(), dash(), dash()];
            }
            let mm = |x: Option<f64>| number_cell(x.map_or("-".to_string(), |v| fixed(v, 3)), false);
            let t_significant = c.adjusted_t_p.is_some_and(|q| q < alpha);
            vec![
                text_cell(label),
                against,
                number_cell(p.n_sites.to_string(), false),
                mm(p.a_mean_mm),
                mm(p.b_mean_mm),
                mm(p.mean_diff_mm),
                number_cell(if p.assessable { p_value(p.wilcoxon_p) } else { "-".to_string() }, false),
                number_cell(if p.assessable { crate::format::p_value_at(c.adjusted_p, alpha) } else { "-".to_string() }, significant_p(c)),
                number_cell(if p.assessable { crate::format::p_value_at(c.adjusted_t_p, alpha) } else { "-".to_string() }, t_significant),
                number_cell(c.t_interval.map_or("-".to_string(), interval), false),
            ]
        })
        .collect();
    let table = Table {
        id: "like-for-like".into(),
        headers: vec![
            header("Registration method"),
            header("against"),
            header_titled("common sites", "sites where both have a held-out score: neither trained there, or a refit without the site scored it"),
            header_titled("this row (mm)", "mean over the common sites of its per-site held-out means"),
            header_titled("previous (mm)", "the same for the previous row"),
            header_titled("difference (mm)", "mean over the common sites of this row minus the previous"),
            header_titled("Wilcoxon p", "signed-rank on the per-site held-out means"),
            header_titled("Holm p", "Wilcoxon p adjusted over the adjacent rows; star: significant"),
            header_titled("paired t Holm p", "sensitivity analysis: the paired t-test on the same differences, adjusted over the adjacent rows"),
            header_titled(
                "t interval",
                "the paired t interval of the difference at the level Holm tests the row at (1 − a / (m − j) for the j-th smallest t p while \
                 all smaller ones are significant): it excludes 0 exactly when the t Holm p is below a",
            ),
        ],
        rows: table_rows,
        notes,
    };
    Some((plain, align_headers(table)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_adjacent_rows_table_has_one_row_per_pair_of_rows() {
        let model = ReportModel::example_with_like_for_like();
        let (plain, table) = adjacent(&model).unwrap();
        assert_eq!(table.rows.len(), model.table2.len() - 1);
        assert!(plain.contains("Holm over the 6 adjacent rows"), "{plain}");
        assert!(adjacent(&ReportModel::example()).is_none());
        // Each t interval beside its t Holm p: it excludes 0 exactly when that p is below a.
        for c in &model.conclusions.table2_adjacent {
            if let (Some(excludes), Some(q)) = (c.t_interval_excludes_zero(), c.adjusted_t_p) {
                assert_eq!(excludes, q < 0.05, "{}: {q} {:?}", c.pair.a, c.t_interval);
            }
        }
    }
}
