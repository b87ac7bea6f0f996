//! The like-for-like held-out comparisons as the report reads them: a family of
//! contrasts (x against y, each on the sites where both have a held-out score), Holm over
//! that family, and their table. The table node stores raw p-values; each reader chooses
//! its own family (a conclusion's contrasts, Table II's adjacent rows).

use super::model::ReportModel;
use super::view::{Table, align_headers, header, header_titled, number_cell, text_cell};
use crate::format::{fixed, p_value};
use crate::tables::like_for_like::LikeForLikePair;

/// One contrast of a family: the pair read as x − y, and its Holm-adjusted p's (the
/// difference test's and the equivalence test's, each over the family).
#[derive(Debug, Clone, PartialEq)]
pub struct Contrast {
    pub pair: LikeForLikePair,
    pub holm_p: Option<f64>,
    pub significant: bool,
    pub holm_tost_p: Option<f64>,
}

/// The contrasts x − y of `family`, Holm-adjusted over those with a p-value (assessable
/// ones only); `None` where the model has no comparison of the two.
pub fn family(model: &ReportModel, family: &[(&str, &str)]) -> Vec<Option<Contrast>> {
    let pairs: Vec<Option<LikeForLikePair>> = family.iter().map(|(x, y)| model.like_for_like.as_ref().and_then(|l| l.between(x, y))).collect();
    adjust(pairs, 1.0 - model.experiment.confidence)
}

/// Holm over the p's `p` gives of the assessable pairs; `None` where a pair has none.
fn holm_over(pairs: &[Option<LikeForLikePair>], p: fn(&LikeForLikePair) -> Option<f64>) -> Vec<Option<f64>> {
    let tested: Vec<(usize, f64)> =
        pairs.iter().enumerate().filter_map(|(i, pair)| pair.as_ref().filter(|x| x.assessable).and_then(p).map(|p| (i, p))).collect();
    let raw: Vec<f64> = tested.iter().map(|t| t.1).collect();
    // The p-values come from the tests themselves, in [0, 1]; a failure leaves none significant.
    let adjusted = crate::stats::holm(&raw).unwrap_or_else(|_| vec![1.0; raw.len()]);
    let mut out = vec![None; pairs.len()];
    for (&(i, _), q) in tested.iter().zip(adjusted) {
        out[i] = Some(q);
    }
    out
}

/// A family of pairs, each adjusted with Holm over the family at level `alpha`.
pub fn adjust(pairs: Vec<Option<LikeForLikePair>>, alpha: f64) -> Vec<Option<Contrast>> {
    let holm_p = holm_over(&pairs, |p| p.wilcoxon_p);
    let holm_tost_p = holm_over(&pairs, |p| p.tost_p);
    pairs
        .into_iter()
        .zip(holm_p.into_iter().zip(holm_tost_p))
        .map(|(pair, (holm_p, holm_tost_p))| pair.map(|pair| Contrast { pair, holm_p, significant: holm_p.is_some_and(|p| p < alpha), holm_tost_p }))
        .collect()
}

fn interval(ci: [f64; 2]) -> String {
    format!("[{}, {}]", fixed(ci[0], 3), fixed(ci[1], 3))
}

/// Table II's adjacent rows as a family: (row, previous row).
fn adjacent_rows(model: &ReportModel) -> Vec<(&str, &str)> {
    model.table2.windows(2).map(|w| (w[1].variant.as_str(), w[0].variant.as_str())).collect()
}

/// The plain sentence and the table of Table II's adjacent rows compared like for like.
pub fn adjacent(model: &ReportModel) -> Option<(String, Table)> {
    model.like_for_like.as_ref()?;
    let rows = adjacent_rows(model);
    let contrasts = family(model, &rows);
    let alpha = 1.0 - model.experiment.confidence;
    let assessable: Vec<&Contrast> = contrasts.iter().flatten().filter(|c| c.pair.assessable).collect();
    let significant: Vec<String> = assessable
        .iter()
        .filter(|c| c.significant)
        .map(|c| format!("{} ({})", c.pair.a_label, if c.pair.mean_diff_mm.is_some_and(|d| d < 0.0) { "lower" } else { "higher" }))
        .collect();
    let counts: Vec<String> = contrasts.iter().flatten().map(|c| c.pair.n_sites.to_string()).collect();
    let plain = format!(
        "Held-out and like for like (each pair of adjacent Table II rows on the sites neither trained on, paired per site, Holm over \
         the {} adjacent rows): {} of them have at least 3 common sites ({} sites per pair), {} significant{}.",
        rows.len(),
        assessable.len(),
        counts.join(", "),
        significant.len(),
        if significant.is_empty() { String::new() } else { format!(": {}", significant.join(", ")) }
    );
    let mut notes = Vec::new();
    let dash = || number_cell("-".to_string(), false);
    let table_rows = rows
        .iter()
        .zip(&contrasts)
        .map(|(&(row, previous), c)| {
            let label = super::view::label_of(model, row);
            let against = text_cell(super::view::label_of(model, previous));
            let Some(c) = c else {
                notes.push(format!("{label}: no like-for-like comparison."));
                return vec![text_cell(label), against, dash(), dash(), dash(), dash(), dash(), dash(), dash()];
            };
            let p = &c.pair;
            if let Some(reason) = p.reason.as_ref() {
                notes.push(format!("{label}: {reason}."));
            }
            let mm = |x: Option<f64>| number_cell(x.map_or("-".to_string(), |v| fixed(v, 3)), false);
            vec![
                text_cell(label),
                against,
                number_cell(p.n_sites.to_string(), false),
                mm(p.a_mean_mm),
                mm(p.b_mean_mm),
                mm(p.mean_diff_mm),
                number_cell(p.diff_ci.map_or("-".to_string(), interval), false),
                number_cell(if p.assessable { p_value(p.wilcoxon_p) } else { "-".to_string() }, false),
                number_cell(if p.assessable { crate::format::p_value_at(c.holm_p, alpha) } else { "-".to_string() }, c.significant),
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
            header_titled("site interval", "percentile interval of the difference, sites resampled"),
            header_titled("Wilcoxon p", "signed-rank on the per-site held-out means"),
            header_titled("Holm p", "Wilcoxon p adjusted over the adjacent rows; star: significant"),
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
    fn holm_runs_over_the_family_only() {
        let model = ReportModel::example_with_like_for_like();
        let one = family(&model, &[("large-3pt", "small-3pt")]);
        let c = one[0].as_ref().unwrap();
        // A family of one: Holm leaves p as it is.
        assert_eq!(c.holm_p, c.pair.wilcoxon_p);
        let two = family(&model, &[("large-3pt", "small-3pt"), ("sa-small-3pt", "small-3pt")]);
        let raw: Vec<f64> = two.iter().map(|c| c.as_ref().unwrap().pair.wilcoxon_p.unwrap()).collect();
        let holm = crate::stats::holm(&raw).unwrap();
        assert_eq!(two.iter().map(|c| c.as_ref().unwrap().holm_p.unwrap()).collect::<Vec<_>>(), holm);
        // The equivalence p's are a family of their own.
        let raw_tost: Vec<f64> = two.iter().map(|c| c.as_ref().unwrap().pair.tost_p.unwrap()).collect();
        let holm_tost = crate::stats::holm(&raw_tost).unwrap();
        assert_eq!(two.iter().map(|c| c.as_ref().unwrap().holm_tost_p.unwrap()).collect::<Vec<_>>(), holm_tost);
        assert!(family(&model, &[("large-3pt", "nobody")])[0].is_none());
    }

    #[test]
    fn the_adjacent_rows_table_has_one_row_per_pair_of_rows() {
        let model = ReportModel::example_with_like_for_like();
        let (plain, table) = adjacent(&model).unwrap();
        assert_eq!(table.rows.len(), model.table2.len() - 1);
        assert!(plain.contains("Holm over the 6 adjacent rows"), "{plain}");
        assert!(adjacent(&ReportModel::example()).is_none());
    }
}
