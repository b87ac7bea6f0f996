//! The paper's Section VI takeaways, each judged from the run's own numbers by a stated
//! rule. Variants are found by method and training sites, not by label, so the rules
//! also apply to experiments that name their variants differently.

use serde::Serialize;

use super::format::{fixed, p_equals_at};
use super::like_for_like;
use super::model::{ReportModel, VariantInfo};
use crate::registration::Method;
use crate::tables::Table2Row;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Supported,
    NotSupported,
    NotAssessable,
}

impl Verdict {
    fn from_bool(holds: bool) -> Verdict {
        if holds { Verdict::Supported } else { Verdict::NotSupported }
    }
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::NotSupported => "not supported",
            Verdict::NotAssessable => "not assessable",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conclusion {
    pub number: usize,
    pub claim: &'static str,
    pub rule: String,
    pub evidence: Vec<String>,
    /// The fields the judgement read, as `table.field` (never a field that came from the
    /// paper rather than the run).
    pub cites: Vec<String>,
    pub verdict: Verdict,
    pub verdict_text: &'static str,
    /// The same claim judged on held-out scores, like for like: each contrast on the sites
    /// where both variants have one, paired per site, Holm over the conclusion's contrasts.
    pub held_out: Verdict,
    pub held_out_text: &'static str,
    pub held_out_evidence: Vec<String>,
}

pub fn judge(model: &ReportModel) -> Vec<Conclusion> {
    let alpha = 1.0 - model.experiment.confidence;
    let judged = [more_points(model), learning_gains(model), larger_patterns(model), max_error_indicator(model, alpha)];
    let held_out = [more_points_held_out(model), learning_gains_held_out(model), larger_patterns_held_out(model), max_error_held_out(model)];
    judged
        .into_iter()
        .zip(held_out)
        .enumerate()
        .map(|(i, ((claim, rule, evidence, verdict), (held_out, held_out_evidence)))| Conclusion {
            number: i + 1,
            claim,
            rule,
            cites: cites(i, model),
            evidence,
            verdict,
            verdict_text: verdict.text(),
            held_out,
            held_out_text: held_out.text(),
            held_out_evidence,
        })
        .collect()
}

type Judgement = (&'static str, String, Vec<String>, Verdict);

/// The fields each judgement reads.
fn cites(conclusion: usize, model: &ReportModel) -> Vec<String> {
    let (table3, section5) = validation_source(model);
    let fields: &[&str] = match conclusion {
        0 => &["table2.mean_mm", "table2.variance_mm2"],
        1 => &["table2.mean_mm", "table2.variance_mm2", "table2.mean_significant", "table2.variance_significant", "table2.ks_significant"],
        2 => &["table2.mean_mm", "table2.variance_mm2", "table2.mean_significant", "table2.t_p"],
        _ => &[],
    };
    let mut cited: Vec<String> = fields.iter().map(|f| f.to_string()).collect();
    match conclusion {
        2 => cited.push(format!("{table3}.ps_display")),
        3 => cited.extend(["r_max_error", "p_max_error", "r_mean_error", "p_mean_error", "power_at_paper_r"].map(|f| format!("{section5}.{f}"))),
        _ => {}
    }
    cited
}

/// Which Table III and Section V a judgement may use: the run's own, unless their
/// outcomes came from the paper, in which case the capture model's (when there).
fn validation_source(model: &ReportModel) -> (&'static str, &'static str) {
    if model.table3_inputs.is_empty() { ("table3", "section5") } else { ("table3_model", "section5_model") }
}

fn validation_rows(model: &ReportModel) -> Option<&Vec<crate::tables::Table3Row>> {
    if model.table3_inputs.is_empty() { model.table3.as_ref() } else { model.table3_model.as_ref() }
}

fn validation_section5(model: &ReportModel) -> Option<&crate::tables::Section5> {
    if model.table3_inputs.is_empty() { model.section5.as_ref() } else { model.section5_model.as_ref() }
}

/// "a is lower than b on held-out scores": paired on the sites where both have one,
/// significant after Holm (a family of one contrast here).
fn lower_held_out(model: &ReportModel, a: &VariantInfo, b: &VariantInfo) -> (Verdict, Vec<String>) {
    let Some(c) = like_for_like::family(model, &[(&a.id, &b.id)]).pop().flatten() else {
        return (Verdict::NotAssessable, vec![format!("{} vs {}: no like-for-like comparison", a.label, b.label)]);
    };
    let evidence = like_for_like::evidence(model, &c);
    if !c.pair.assessable {
        return (Verdict::NotAssessable, evidence);
    }
    (Verdict::from_bool(c.lower()), evidence)
}

fn direct_with_most_sites(model: &ReportModel) -> Option<&VariantInfo> {
    model.variants.iter().filter(|v| matches!(v.method, Method::ThreePoint | Method::Combinatorial | Method::LeastSquares)).fold(
        None::<&VariantInfo>,
        |best, v| match best {
            Some(b) if b.training_sites.len() >= v.training_sites.len() => Some(b),
            _ => Some(v),
        },
    )
}

fn more_points_held_out(model: &ReportModel) -> (Verdict, Vec<String>) {
    match (direct_with_most_sites(model), three_point_by_extent(model).last().copied()) {
        (Some(most), Some(three)) if most.training_sites.len() > three.training_sites.len() => lower_held_out(model, most, three),
        _ => (Verdict::NotAssessable, vec!["no direct fit with more training sites than a three-point fit".into()]),
    }
}

/// The in-sample rule's contrasts (each annealing variant against its base, each
/// clustering variant against the best three-point fit), like for like, Holm over them.
fn learning_gains_held_out(model: &ReportModel) -> (Verdict, Vec<String>) {
    let best_three = best_three_point(model);
    let contrasts: Vec<(&str, &str)> = model
        .variants
        .iter()
        .filter_map(|v| match (v.method, v.base.as_deref()) {
            (Method::Annealing, Some(base)) => Some((v.id.as_str(), base)),
            (Method::Clustering, _) => best_three.map(|t| (v.id.as_str(), t.id.as_str())),
            _ => None,
        })
        .collect();
    if contrasts.is_empty() {
        return (Verdict::NotAssessable, vec!["no annealing or clustering variant".into()]);
    }
    let family = like_for_like::family(model, &contrasts);
    let mut evidence = Vec::new();
    for (&(x, y), c) in contrasts.iter().zip(&family) {
        match c {
            Some(c) => evidence.extend(like_for_like::evidence(model, c)),
            None => evidence.push(format!("{} vs {}: no like-for-like comparison", base_label(model, x), base_label(model, y))),
        }
    }
    let assessable: Vec<&like_for_like::Contrast> = family.iter().flatten().filter(|c| c.pair.assessable).collect();
    if assessable.is_empty() {
        return (Verdict::NotAssessable, evidence);
    }
    let all_lower = assessable.iter().all(|c| c.pair.mean_diff_mm.is_some_and(|d| d < 0.0));
    let significant = assessable.iter().any(|c| c.lower());
    evidence.push(format!(
        "every assessable contrast lower: {}; at least one significantly lower after Holm over the {}: {}",
        if all_lower { "yes" } else { "no" },
        contrasts.len(),
        if significant { "yes" } else { "no" }
    ));
    (Verdict::from_bool(all_lower && significant), evidence)
}

/// The three-point fit with the lowest Table II mean.
fn best_three_point(model: &ReportModel) -> Option<&VariantInfo> {
    three_point_by_extent(model)
        .into_iter()
        .filter_map(|v| row(model, &v.id).map(|r| (v, r)))
        .min_by(|a, b| a.1.mean_mm.total_cmp(&b.1.mean_mm))
        .map(|(v, _)| v)
}

fn larger_patterns_held_out(model: &ReportModel) -> (Verdict, Vec<String>) {
    let three = three_point_by_extent(model);
    match (three.first(), three.last()) {
        (Some(small), Some(large)) if pattern_extent(model, small) < pattern_extent(model, large) => lower_held_out(model, large, small),
        _ => (Verdict::NotAssessable, vec!["fewer than two three-point patterns of different size".into()]),
    }
}

fn max_error_held_out(model: &ReportModel) -> (Verdict, Vec<String>) {
    let power = validation_section5(model).and_then(|s| s.power_at_paper_r.map(|p| (p, s.n)));
    let mut evidence = vec!["Section V correlates the variants' errors with their success: held-out scoring does not apply".to_string()];
    if let Some((p, n)) = power {
        evidence.push(format!("with {n} points its test has power {} at the paper's r", fixed(p, 2)));
    }
    (Verdict::NotAssessable, evidence)
}

fn row<'a>(model: &'a ReportModel, variant: &str) -> Option<&'a Table2Row> {
    model.table2.iter().find(|r| r.variant == variant)
}

/// Diagonal of the bounding box of a variant's training sites in N (mm).
fn pattern_extent(model: &ReportModel, variant: &VariantInfo) -> f64 {
    let points: Vec<[f64; 3]> = variant.training_sites.iter().filter_map(|id| model.sites.iter().find(|s| &s.id == id).map(|s| s.position_n)).collect();
    let span = |axis: usize| {
        let values = points.iter().map(|p| p[axis]);
        let max = values.clone().fold(f64::NEG_INFINITY, f64::max);
        let min = values.fold(f64::INFINITY, f64::min);
        if max >= min { max - min } else { 0.0 }
    };
    (span(0).powi(2) + span(1).powi(2) + span(2).powi(2)).sqrt()
}

fn three_point_by_extent(model: &ReportModel) -> Vec<&VariantInfo> {
    let mut three: Vec<&VariantInfo> = model.variants.iter().filter(|v| v.method == Method::ThreePoint).collect();
    three.sort_by(|a, b| pattern_extent(model, a).total_cmp(&pattern_extent(model, b)));
    three
}

fn mean_text(label: &str, row: &Table2Row) -> String {
    format!("{label}: mean {} mm, variance {} mm²", fixed(row.mean_mm, 3), row.variance_mm2.map_or("n/a".into(), |v| fixed(v, 3)))
}

fn more_points(model: &ReportModel) -> Judgement {
    let claim = "Adding registration data points reduces registration error.";
    let rule = "mean error (Table II) of the direct fit (three-point, combinatorial or least-squares) with the most \
                training sites is below that of the largest-pattern three-point fit"
        .to_string();
    let most = direct_with_most_sites(model);
    let largest_three = three_point_by_extent(model).last().copied();
    match (most, largest_three) {
        (Some(most), Some(three)) if most.training_sites.len() > three.training_sites.len() => match (row(model, &most.id), row(model, &three.id)) {
            (Some(m), Some(t)) => (
                claim,
                rule,
                vec![
                    format!("{} ({} sites)", mean_text(&most.label, m), most.training_sites.len()),
                    format!("{} ({} sites)", mean_text(&three.label, t), three.training_sites.len()),
                ],
                Verdict::from_bool(m.mean_mm < t.mean_mm),
            ),
            _ => (claim, rule, vec!["a variant is missing from Table II".into()], Verdict::NotAssessable),
        },
        _ => (claim, rule, vec!["no direct fit with more training sites than a three-point fit".into()], Verdict::NotAssessable),
    }
}

fn learning_gains(model: &ReportModel) -> Judgement {
    let claim = "Applying machine learning or optimization (clustering, SA) to the registration data can give significant gains.";
    let rule = "every annealing variant has a lower mean or lower variance than its base, every clustering variant a lower \
                mean than the best three-point fit, and at least one annealing or clustering row of Table II carries a \
                star while lowering the mean or variance of the row before it"
        .to_string();
    let mut evidence = Vec::new();
    let mut each_improves = true;
    let mut refined = 0;
    let best_three =
        three_point_by_extent(model).into_iter().filter_map(|v| row(model, &v.id).map(|r| (v, r))).min_by(|a, b| a.1.mean_mm.total_cmp(&b.1.mean_mm));
    for v in &model.variants {
        let Some(r) = row(model, &v.id) else { continue };
        let compared = match (v.method, &v.base) {
            (Method::Annealing, Some(base)) => row(model, base).map(|b| {
                let lower_variance = matches!((r.variance_mm2, b.variance_mm2), (Some(a), Some(b)) if a < b);
                (r.mean_mm < b.mean_mm || lower_variance, b, base_label(model, base))
            }),
            (Method::Clustering, _) => best_three.map(|(t, b)| (r.mean_mm < b.mean_mm, b, t.label.clone())),
            _ => None,
        };
        if let Some((improves, reference, reference_label)) = compared {
            refined += 1;
            each_improves &= improves;
            evidence.push(format!(
                "{} vs {}: mean {} vs {} mm, variance {} vs {} mm²",
                v.label,
                reference_label,
                fixed(r.mean_mm, 3),
                fixed(reference.mean_mm, 3),
                r.variance_mm2.map_or("n/a".into(), |x| fixed(x, 3)),
                reference.variance_mm2.map_or("n/a".into(), |x| fixed(x, 3)),
            ));
        }
    }
    let starred = model.table2.windows(2).any(|pair| {
        let (previous, current) = (&pair[0], &pair[1]);
        let learned = model.variants.iter().any(|v| v.id == current.variant && matches!(v.method, Method::Annealing | Method::Clustering));
        let differs = |significant: Option<bool>| significant == Some(true);
        let lowers_mean = differs(current.mean_significant) && current.mean_mm < previous.mean_mm;
        let lowers_variance = differs(current.variance_significant) && matches!((current.variance_mm2, previous.variance_mm2), (Some(a), Some(b)) if a < b);
        let lowers_distribution = differs(current.ks_significant) && current.mean_mm < previous.mean_mm;
        learned && (lowers_mean || lowers_variance || lowers_distribution)
    });
    evidence.push(format!("a significant improvement by an annealing or clustering row in Table II: {}", if starred { "yes" } else { "no" }));
    if refined == 0 {
        return (claim, rule, vec!["no annealing or clustering variant in Table II".into()], Verdict::NotAssessable);
    }
    (claim, rule, evidence, Verdict::from_bool(each_improves && starred))
}

fn base_label(model: &ReportModel, id: &str) -> String {
    model.variants.iter().find(|v| v.id == id).map_or_else(|| id.to_string(), |v| v.label.clone())
}

fn larger_patterns(model: &ReportModel) -> Judgement {
    let claim = "Larger registration patterns result in lower registration error.";
    let rule = "the three-point fit on the largest pattern has a lower mean error than the one on the smallest, and the \
                difference is significant where Table II compares the two directly (adjacent rows)"
        .to_string();
    let three = three_point_by_extent(model);
    let (Some(small), Some(large)) = (three.first(), three.last()) else {
        return (claim, rule, vec!["fewer than two three-point variants".into()], Verdict::NotAssessable);
    };
    if pattern_extent(model, small) >= pattern_extent(model, large) {
        return (claim, rule, vec!["the three-point variants share one pattern size".into()], Verdict::NotAssessable);
    }
    let (Some(s), Some(l)) = (row(model, &small.id), row(model, &large.id)) else {
        return (claim, rule, vec!["a three-point variant is missing from Table II".into()], Verdict::NotAssessable);
    };
    let mut evidence = vec![
        format!("{} (pattern diagonal {} mm)", mean_text(&large.label, l), fixed(pattern_extent(model, large), 0)),
        format!("{} (pattern diagonal {} mm)", mean_text(&small.label, s), fixed(pattern_extent(model, small), 0)),
    ];
    let position = |id: &str| model.table2.iter().position(|r| r.variant == id);
    let adjacent_significance = match (position(&small.id), position(&large.id)) {
        (Some(a), Some(b)) if a + 1 == b => Some((l.mean_significant == Some(true), l.t_p)),
        (Some(a), Some(b)) if b + 1 == a => Some((s.mean_significant == Some(true), s.t_p)),
        _ => None,
    };
    let verdict = match adjacent_significance {
        Some((significant, p)) => {
            evidence.push(format!("t-test between the two rows: p {}", p_equals_at(p, 1.0 - model.experiment.confidence)));
            Verdict::from_bool(l.mean_mm < s.mean_mm && significant)
        }
        None => {
            evidence.push("not adjacent in Table II: judged on the means alone".into());
            Verdict::from_bool(l.mean_mm < s.mean_mm)
        }
    };
    if let Some(table3) = validation_rows(model) {
        let source = if model.table3_inputs.is_empty() { "Table III" } else { "capture model's Table III" };
        let ps = |id: &str| table3.iter().find(|r| r.variant == id).map(|r| r.ps_display.clone());
        if let (Some(ps_large), Some(ps_small)) = (ps(&large.id), ps(&small.id)) {
            evidence.push(format!("application level ({source}): PS {} for {} vs {} for {}", ps_large, large.label, ps_small, small.label));
        }
    }
    (claim, rule, evidence, verdict)
}

fn max_error_indicator(model: &ReportModel, alpha: f64) -> Judgement {
    let claim = "Maximum registration error is a better performance indicator than mean error.";
    let rule = format!("Section V: |r| of success against max error exceeds |r| against mean error, and p (max) < {}", fixed(alpha, 3));
    let Some(s5) = validation_section5(model) else {
        return (claim, rule, vec!["no peg-in-hole trials (no Section V)".into()], Verdict::NotAssessable);
    };
    match (s5.r_max_error, s5.p_max_error, s5.r_mean_error, s5.p_mean_error) {
        (Some(r_max), Some(p_max), Some(r_mean), p_mean) => {
            let mut evidence = vec![
                format!("max error: r = {}, p {}", fixed(r_max, 3), p_equals_at(Some(p_max), alpha)),
                format!("mean error: r = {}, p {}", fixed(r_mean, 3), p_equals_at(p_mean, alpha)),
            ];
            if !model.table3_inputs.is_empty() {
                evidence.push("on the capture model's own outcomes (the dataset's outcomes come from the paper's counts)".into());
            }
            let holds = r_max.abs() > r_mean.abs() && p_max < alpha;
            // A test too weak to find the paper's effect cannot count against the claim.
            let weak = s5.power_at_paper_r.filter(|power| *power < crate::tables::section5::DECISIVE_POWER && p_max >= alpha);
            let verdict = match weak {
                Some(power) if !holds => {
                    evidence.push(format!(
                        "not assessable: with {} points the test's power at the paper's r is {} (below {})",
                        s5.n,
                        fixed(power, 2),
                        fixed(crate::tables::section5::DECISIVE_POWER, 1)
                    ));
                    Verdict::NotAssessable
                }
                _ => Verdict::from_bool(holds),
            };
            (claim, rule, evidence, verdict)
        }
        _ => (claim, rule, vec![s5.reason.clone().unwrap_or_else(|| "a Section V correlation is missing".into())], Verdict::NotAssessable),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_supports_all_four() {
        let verdicts: Vec<Verdict> = judge(&ReportModel::example()).iter().map(|c| c.verdict).collect();
        assert_eq!(verdicts, vec![Verdict::Supported; 4]);
    }

    #[test]
    fn a_higher_large_pattern_mean_refutes_conclusion_three() {
        let mut model = ReportModel::example();
        model.table2[1].mean_mm = 1.2;
        assert_eq!(judge(&model)[2].verdict, Verdict::NotSupported);
    }

    #[test]
    fn a_weak_max_error_correlation_refutes_conclusion_four_only_when_the_test_can_decide() {
        let mut model = ReportModel::example();
        let s5 = model.section5.as_mut().unwrap();
        s5.p_max_error = Some(0.2);
        s5.power_at_paper_r = Some(0.9);
        assert_eq!(judge(&model)[3].verdict, Verdict::NotSupported);
        // Too weak a test to find the paper's effect: not evidence against it.
        model.section5.as_mut().unwrap().power_at_paper_r = Some(0.6);
        let c = &judge(&model)[3];
        assert_eq!(c.verdict, Verdict::NotAssessable);
        assert!(c.evidence.iter().any(|e| e.contains("power")), "{:?}", c.evidence);
        model.section5 = None;
        assert_eq!(judge(&model)[3].verdict, Verdict::NotAssessable);
    }

    #[test]
    fn no_verdict_cites_a_field_that_came_from_the_paper() {
        let mut model = ReportModel::example();
        for inputs in [Vec::new(), crate::study::graph::RECONSTRUCTED_FIELDS.map(String::from).to_vec()] {
            model.table3_inputs = inputs.clone();
            model.table3_model = model.table3.clone();
            model.section5_model = model.section5.clone();
            for c in judge(&model) {
                for cited in &c.cites {
                    let input = inputs.iter().any(|f| cited == &format!("table3.{f}"));
                    // Section V of the dataset's outcomes rests on the successes.
                    let rests_on_inputs = !inputs.is_empty() && cited.starts_with("section5.");
                    assert!(!input && !rests_on_inputs, "conclusion {} cites {cited} with inputs {inputs:?}", c.number);
                }
            }
        }
    }

    #[test]
    fn the_held_out_verdict_quotes_the_like_for_like_numbers() {
        let model = ReportModel::example_with_like_for_like();
        let pair = model.like_for_like.as_ref().unwrap().between("large-3pt", "small-3pt").unwrap();
        // Sixteen sites less the five either three-point fit trains on.
        assert_eq!(pair.n_sites, 11);
        assert!(!pair.sites.iter().any(|s| ["S01", "S02", "S04", "S05", "S13"].contains(&s.as_str())));
        let c = &judge(&model)[2];
        let [lo, hi] = pair.diff_ci.unwrap();
        let expected = format!(
            "on the 11 sites neither trained on: Large 3-point {} mm vs Small 3-point {} mm, difference {} mm [{}, {}], Wilcoxon p (Holm over \
             this conclusion's contrasts) {}",
            fixed(pair.a_mean_mm.unwrap(), 3),
            fixed(pair.b_mean_mm.unwrap(), 3),
            fixed(pair.mean_diff_mm.unwrap(), 3),
            fixed(lo, 3),
            fixed(hi, 3),
            p_equals_at(pair.wilcoxon_p, 0.05)
        );
        assert!(c.held_out_evidence[0].starts_with(&expected), "{:?}\n{expected}", c.held_out_evidence);
        let lower = pair.mean_diff_mm.unwrap() < 0.0 && pair.wilcoxon_p.unwrap() < 0.05;
        assert_eq!(c.held_out, Verdict::from_bool(lower));
        // Conclusion 1: Large 5-point refits, so its training sites count too.
        let c1 = &judge(&model)[0];
        assert!(c1.held_out_evidence[0].starts_with("on the 13 sites neither trained on: Large 5-point"), "{:?}", c1.held_out_evidence);
        assert!(c1.held_out_evidence.iter().any(|e| e.contains("Large 5-point is scored by its refit")), "{:?}", c1.held_out_evidence);
    }

    #[test]
    fn fewer_than_three_common_sites_make_the_held_out_column_not_assessable() {
        let mut model = ReportModel::example_with_like_for_like();
        let l = model.like_for_like.as_mut().unwrap();
        let pair = l.pairs.iter_mut().find(|p| p.a == "small-3pt" && p.b == "large-3pt").unwrap();
        pair.n_sites = 2;
        pair.sites.truncate(2);
        pair.assessable = false;
        pair.reason = Some("only 2 sites that neither variant trained on".into());
        let c = &judge(&model)[2];
        assert_eq!(c.held_out, Verdict::NotAssessable);
        assert_eq!(c.held_out_evidence, ["Large 3-point vs Small 3-point: not assessable, only 2 sites that neither variant trained on"]);
        // Without the table, nothing to compare.
        model.like_for_like = None;
        assert!(judge(&model).iter().all(|c| c.held_out == Verdict::NotAssessable));
    }

    #[test]
    fn learning_gains_are_judged_over_their_own_contrasts_with_holm() {
        let model = ReportModel::example_with_like_for_like();
        let c = &judge(&model)[1];
        // Three annealing contrasts and one clustering contrast.
        let quoted = c.held_out_evidence.iter().filter(|e| e.starts_with("on the ")).count();
        assert_eq!(quoted, 4, "{:?}", c.held_out_evidence);
        assert!(c.held_out_evidence.last().unwrap().contains("after Holm over the 4"), "{:?}", c.held_out_evidence);
    }

    #[test]
    fn without_more_points_conclusion_one_is_not_assessable() {
        let mut model = ReportModel::example();
        model.variants.retain(|v| v.method == Method::ThreePoint);
        assert_eq!(judge(&model)[0].verdict, Verdict::NotAssessable);
    }
}
