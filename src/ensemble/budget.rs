//! The error budget (SPEC §22, docs/methods.md "Error budget"): from the budget runs the
//! first `budget_members` members carry, per variant the median over those members of the
//! mean error with every source, with each source alone and without it.

use std::collections::BTreeMap;

use super::context::EnsembleContext;
use super::member::MemberRecord;
use crate::formats::ensemble_summary::{BudgetVariant, ErrorBudget};
use crate::stats::bootstrap::quantile_linear;

/// `None` without budget sources or without a member that carries the budget.
pub fn summarize(context: &EnsembleContext, records: &[MemberRecord]) -> Option<ErrorBudget> {
    let sources = &context.budget;
    let carriers: Vec<&MemberRecord> = records.iter().filter(|r| r.budget.len() == sources.len() && !r.budget.is_empty()).collect();
    if carriers.is_empty() {
        return None;
    }
    let median = |values: Vec<f64>| quantile_linear(&values, 0.5).unwrap_or(f64::NAN);
    let variants = context
        .variants
        .iter()
        .enumerate()
        .map(|(v, name)| {
            let all_mm = median(carriers.iter().filter_map(|r| r.variants.get(v).map(|x| x.mean_mm)).collect());
            let mut alone = BTreeMap::new();
            let mut without = BTreeMap::new();
            let mut largest: Option<(&String, f64)> = None;
            for (k, source) in sources.iter().map(|s| &s.source).enumerate() {
                let a = median(carriers.iter().filter_map(|r| r.budget[k].alone.get(v).copied()).collect());
                let w = median(carriers.iter().filter_map(|r| r.budget[k].without.get(v).copied()).collect());
                if largest.is_none_or(|(_, best)| a > best) {
                    largest = Some((source, a));
                }
                alone.insert(source.clone(), a);
                without.insert(source.clone(), w);
            }
            let remainder_mm = all_mm - sources.iter().map(|s| alone[&s.source]).sum::<f64>();
            let quadrature_mm = sources.iter().map(|s| alone[&s.source].powi(2)).sum::<f64>().sqrt();
            BudgetVariant {
                variant: name.id.clone(),
                label: name.label.clone(),
                all_mm,
                alone,
                without,
                remainder_mm,
                quadrature_mm,
                largest: largest.map(|(s, _)| s.clone()),
            }
        })
        .collect();
    Some(ErrorBudget { members: carriers.len() as u64, sources: sources.clone(), variants })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::context::VariantName;
    use crate::ensemble::member::{BudgetRecord, VariantRecord};
    use crate::formats::ensemble_summary::{BudgetSource, Seeds};

    fn context() -> EnsembleContext {
        let source = |s: &str| BudgetSource { source: s.into(), name: s.into(), size: 1.0 };
        EnsembleContext {
            id: "t".into(),
            title: "t".into(),
            ensemble_file: "t.toml".into(),
            testbed: "t".into(),
            experiment: "t".into(),
            regpipe_version: "0".into(),
            fingerprint: String::new(),
            members: 3,
            seeds: Seeds { first: 1, count: 3 },
            grid: Vec::new(),
            confidence: 0.95,
            variants: vec![VariantName { id: "v".into(), label: "V".into(), method: "three-point".into() }],
            table2_order: vec!["v".into()],
            conclusions: Vec::new(),
            published: None,
            sweeps: Vec::new(),
            tuned: Vec::new(),
            budget: vec![source("errors.bow_mm"), source("errors.seating_mm")],
            budget_members: 2,
            peg_trials: true,
            links: Vec::new(),
        }
    }

    fn record(member: u64, mean_mm: f64, budget: Vec<BudgetRecord>) -> MemberRecord {
        let row = VariantRecord {
            mean_mm,
            variance_mm2: None,
            max_mm: mean_mm,
            r: None,
            r_significant: false,
            ks_significant: None,
            variance_significant: None,
            mean_significant: None,
            successes: None,
            ps: None,
            ps_significant: None,
            true_mean_mm: None,
            true_max_mm: None,
        };
        MemberRecord {
            member,
            seed: member,
            parameters: Vec::new(),
            variants: vec![row],
            verdicts: Vec::new(),
            sweeps: Vec::new(),
            truths: Vec::new(),
            budget,
            links: Vec::new(),
        }
    }

    #[test]
    fn medians_over_the_members_that_carry_the_budget() {
        let b = |alone: f64, without: f64| BudgetRecord { alone: vec![alone], without: vec![without] };
        let records = [
            record(0, 0.6, vec![b(0.4, 0.3), b(0.1, 0.5)]),
            record(1, 0.8, vec![b(0.6, 0.5), b(0.1, 0.7)]),
            // Beyond `budget_members`: its mean is not among "all".
            record(2, 5.0, Vec::new()),
        ];
        let budget = summarize(&context(), &records).unwrap();
        assert_eq!(budget.members, 2);
        let v = &budget.variants[0];
        assert!((v.all_mm - 0.7).abs() < 1e-12);
        assert!((v.alone["errors.bow_mm"] - 0.5).abs() < 1e-12 && (v.without["errors.bow_mm"] - 0.4).abs() < 1e-12);
        assert!((v.alone["errors.seating_mm"] - 0.1).abs() < 1e-12 && (v.without["errors.seating_mm"] - 0.6).abs() < 1e-12);
        assert!((v.remainder_mm - (0.7 - 0.6)).abs() < 1e-12);
        assert!((v.quadrature_mm - (0.5f64.powi(2) + 0.1f64.powi(2)).sqrt()).abs() < 1e-12);
        assert_eq!(v.largest.as_deref(), Some("errors.bow_mm"));
        assert_eq!(summarize(&context(), &records[2..]), None);
    }
}
