//! The paper's Section VI takeaways, each judged from the run's own numbers by a stated
//! rule. Variants are found by method and training sites, not by label, so the rules
//! also apply to experiments that name their variants differently.

use serde::Serialize;

use super::format::{fixed, p_equals};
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
        if holds {
            Verdict::Supported
        } else {
            Verdict::NotSupported
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conclusion {
    pub number: usize,
    pub claim: &'static str,
    pub rule: String,
    pub evidence: Vec<String>,
    pub verdict: Verdict,
    pub verdict_text: &'static str,
}

pub fn judge(model: &ReportModel) -> Vec<Conclusion> {
    let alpha = 1.0 - model.experiment.confidence;
    let judged = [
        more_points(model),
        learning_gains(model),
        larger_patterns(model),
        max_error_indicator(model, alpha),
    ];
    judged
        .into_iter()
        .enumerate()
        .map(|(i, (claim, rule, evidence, verdict))| Conclusion {
            number: i + 1,
            claim,
            rule,
            evidence,
            verdict,
            verdict_text: match verdict {
                Verdict::Supported => "supported",
                Verdict::NotSupported => "not supported",
                Verdict::NotAssessable => "not assessable",
            },
        })
        .collect()
}

type Judgement = (&'static str, String, Vec<String>, Verdict);

fn row<'a>(model: &'a ReportModel, variant: &str) -> Option<&'a Table2Row> {
    model.table2.iter().find(|r| r.variant == variant)
}

/// Diagonal of the bounding box of a variant's training sites in N (mm).
fn pattern_extent(model: &ReportModel, variant: &VariantInfo) -> f64 {
    let points: Vec<[f64; 3]> = variant
        .training_sites
        .iter()
        .filter_map(|id| {
            model
                .sites
                .iter()
                .find(|s| &s.id == id)
                .map(|s| s.position_n)
        })
        .collect();
    let span = |axis: usize| {
        let values = points.iter().map(|p| p[axis]);
        let max = values.clone().fold(f64::NEG_INFINITY, f64::max);
        let min = values.fold(f64::INFINITY, f64::min);
        if max >= min { max - min } else { 0.0 }
    };
    (span(0).powi(2) + span(1).powi(2) + span(2).powi(2)).sqrt()
}

fn three_point_by_extent(model: &ReportModel) -> Vec<&VariantInfo> {
    let mut three: Vec<&VariantInfo> = model
        .variants
        .iter()
        .filter(|v| v.method == Method::ThreePoint)
        .collect();
    three.sort_by(|a, b| pattern_extent(model, a).total_cmp(&pattern_extent(model, b)));
    three
}

fn mean_text(label: &str, row: &Table2Row) -> String {
    format!(
        "{label}: mean {} mm, variance {} mm²",
        fixed(row.mean_mm, 3),
        row.variance_mm2.map_or("n/a".into(), |v| fixed(v, 3))
    )
}

fn more_points(model: &ReportModel) -> Judgement {
    let claim = "Adding registration data points reduces registration error.";
    let rule = "mean error (Table II) of the direct fit (three-point, combinatorial or least-squares) with the most \
                training sites is below that of the largest-pattern three-point fit"
        .to_string();
    let direct = |v: &&VariantInfo| {
        matches!(
            v.method,
            Method::ThreePoint | Method::Combinatorial | Method::LeastSquares
        )
    };
    let most =
        model
            .variants
            .iter()
            .filter(direct)
            .fold(None::<&VariantInfo>, |best, v| match best {
                Some(b) if b.training_sites.len() >= v.training_sites.len() => Some(b),
                _ => Some(v),
            });
    let largest_three = three_point_by_extent(model).last().copied();
    match (most, largest_three) {
        (Some(most), Some(three)) if most.training_sites.len() > three.training_sites.len() => {
            match (row(model, &most.id), row(model, &three.id)) {
                (Some(m), Some(t)) => (
                    claim,
                    rule,
                    vec![
                        format!(
                            "{} ({} sites)",
                            mean_text(&most.label, m),
                            most.training_sites.len()
                        ),
                        format!(
                            "{} ({} sites)",
                            mean_text(&three.label, t),
                            three.training_sites.len()
                        ),
                    ],
                    Verdict::from_bool(m.mean_mm < t.mean_mm),
                ),
                _ => (
                    claim,
                    rule,
                    vec!["a variant is missing from Table II".into()],
                    Verdict::NotAssessable,
                ),
            }
        }
        _ => (
            claim,
            rule,
            vec!["no direct fit with more training sites than a three-point fit".into()],
            Verdict::NotAssessable,
        ),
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
    let best_three = three_point_by_extent(model)
        .into_iter()
        .filter_map(|v| row(model, &v.id).map(|r| (v, r)))
        .min_by(|a, b| a.1.mean_mm.total_cmp(&b.1.mean_mm));
    for v in &model.variants {
        let Some(r) = row(model, &v.id) else { continue };
        let compared = match (v.method, &v.base) {
            (Method::Annealing, Some(base)) => row(model, base).map(|b| {
                let lower_variance =
                    matches!((r.variance_mm2, b.variance_mm2), (Some(a), Some(b)) if a < b);
                (
                    r.mean_mm < b.mean_mm || lower_variance,
                    b,
                    base_label(model, base),
                )
            }),
            (Method::Clustering, _) => {
                best_three.map(|(t, b)| (r.mean_mm < b.mean_mm, b, t.label.clone()))
            }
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
        let learned = model.variants.iter().any(|v| {
            v.id == current.variant && matches!(v.method, Method::Annealing | Method::Clustering)
        });
        let differs = |significant: Option<bool>| significant == Some(true);
        let lowers_mean = differs(current.mean_significant) && current.mean_mm < previous.mean_mm;
        let lowers_variance = differs(current.variance_significant)
            && matches!((current.variance_mm2, previous.variance_mm2), (Some(a), Some(b)) if a < b);
        let lowers_distribution =
            differs(current.ks_significant) && current.mean_mm < previous.mean_mm;
        learned && (lowers_mean || lowers_variance || lowers_distribution)
    });
    evidence.push(format!(
        "a significant improvement by an annealing or clustering row in Table II: {}",
        if starred { "yes" } else { "no" }
    ));
    if refined == 0 {
        return (
            claim,
            rule,
            vec!["no annealing or clustering variant in Table II".into()],
            Verdict::NotAssessable,
        );
    }
    (
        claim,
        rule,
        evidence,
        Verdict::from_bool(each_improves && starred),
    )
}

fn base_label(model: &ReportModel, id: &str) -> String {
    model
        .variants
        .iter()
        .find(|v| v.id == id)
        .map_or_else(|| id.to_string(), |v| v.label.clone())
}

fn larger_patterns(model: &ReportModel) -> Judgement {
    let claim = "Larger registration patterns result in lower registration error.";
    let rule = "the three-point fit on the largest pattern has a lower mean error than the one on the smallest, and the \
                difference is significant where Table II compares the two directly (adjacent rows)"
        .to_string();
    let three = three_point_by_extent(model);
    let (Some(small), Some(large)) = (three.first(), three.last()) else {
        return (
            claim,
            rule,
            vec!["fewer than two three-point variants".into()],
            Verdict::NotAssessable,
        );
    };
    if pattern_extent(model, small) >= pattern_extent(model, large) {
        return (
            claim,
            rule,
            vec!["the three-point variants share one pattern size".into()],
            Verdict::NotAssessable,
        );
    }
    let (Some(s), Some(l)) = (row(model, &small.id), row(model, &large.id)) else {
        return (
            claim,
            rule,
            vec!["a three-point variant is missing from Table II".into()],
            Verdict::NotAssessable,
        );
    };
    let mut evidence = vec![
        format!(
            "{} (pattern diagonal {} mm)",
            mean_text(&large.label, l),
            fixed(pattern_extent(model, large), 0)
        ),
        format!(
            "{} (pattern diagonal {} mm)",
            mean_text(&small.label, s),
            fixed(pattern_extent(model, small), 0)
        ),
    ];
    let position = |id: &str| model.table2.iter().position(|r| r.variant == id);
    let adjacent_significance = match (position(&small.id), position(&large.id)) {
        (Some(a), Some(b)) if a + 1 == b => Some((l.mean_significant == Some(true), l.t_p)),
        (Some(a), Some(b)) if b + 1 == a => Some((s.mean_significant == Some(true), s.t_p)),
        _ => None,
    };
    let verdict = match adjacent_significance {
        Some((significant, p)) => {
            evidence.push(format!("t-test between the two rows: p {}", p_equals(p)));
            Verdict::from_bool(l.mean_mm < s.mean_mm && significant)
        }
        None => {
            evidence.push("not adjacent in Table II: judged on the means alone".into());
            Verdict::from_bool(l.mean_mm < s.mean_mm)
        }
    };
    if let Some(table3) = &model.table3 {
        let ps = |id: &str| {
            table3
                .iter()
                .find(|r| r.variant == id)
                .map(|r| r.ps_display.clone())
        };
        if let (Some(ps_large), Some(ps_small)) = (ps(&large.id), ps(&small.id)) {
            evidence.push(format!(
                "application level (Table III): PS {} for {} vs {} for {}",
                ps_large, large.label, ps_small, small.label
            ));
        }
    }
    (claim, rule, evidence, verdict)
}

fn max_error_indicator(model: &ReportModel, alpha: f64) -> Judgement {
    let claim = "Maximum registration error is a better performance indicator than mean error.";
    let rule = format!(
        "Section V: |r| of success against max error exceeds |r| against mean error, and p (max) < {}",
        fixed(alpha, 3)
    );
    let Some(s5) = &model.section5 else {
        return (
            claim,
            rule,
            vec!["no peg-in-hole trials (no Section V)".into()],
            Verdict::NotAssessable,
        );
    };
    match (
        s5.r_max_error,
        s5.p_max_error,
        s5.r_mean_error,
        s5.p_mean_error,
    ) {
        (Some(r_max), Some(p_max), Some(r_mean), p_mean) => (
            claim,
            rule,
            vec![
                format!(
                    "max error: r = {}, p {}",
                    fixed(r_max, 3),
                    p_equals(Some(p_max))
                ),
                format!(
                    "mean error: r = {}, p {}",
                    fixed(r_mean, 3),
                    p_equals(p_mean)
                ),
            ],
            Verdict::from_bool(r_max.abs() > r_mean.abs() && p_max < alpha),
        ),
        _ => (
            claim,
            rule,
            vec![
                s5.reason
                    .clone()
                    .unwrap_or_else(|| "a Section V correlation is missing".into()),
            ],
            Verdict::NotAssessable,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_supports_all_four() {
        let verdicts: Vec<Verdict> = judge(&ReportModel::example())
            .iter()
            .map(|c| c.verdict)
            .collect();
        assert_eq!(verdicts, vec![Verdict::Supported; 4]);
    }

    #[test]
    fn a_higher_large_pattern_mean_refutes_conclusion_three() {
        let mut model = ReportModel::example();
        model.table2[1].mean_mm = 1.2;
        assert_eq!(judge(&model)[2].verdict, Verdict::NotSupported);
    }

    #[test]
    fn a_weak_max_error_correlation_refutes_conclusion_four() {
        let mut model = ReportModel::example();
        model.section5.as_mut().unwrap().p_max_error = Some(0.2);
        assert_eq!(judge(&model)[3].verdict, Verdict::NotSupported);
        model.section5 = None;
        assert_eq!(judge(&model)[3].verdict, Verdict::NotAssessable);
    }

    #[test]
    fn without_more_points_conclusion_one_is_not_assessable() {
        let mut model = ReportModel::example();
        model.variants.retain(|v| v.method == Method::ThreePoint);
        assert_eq!(judge(&model)[0].verdict, Verdict::NotAssessable);
    }
}
