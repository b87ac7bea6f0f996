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
            BudgetVariant { variant: name.id.clone(), label: name.label.clone(), all_mm, alone, without, remainder_mm, largest: largest.map(|(s, _)| s.clone()) }
        })
        .collect();
    Some(ErrorBudget { members: carriers.len() as u64, sources: sources.clone(), variants })
}
