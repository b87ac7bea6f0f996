//! The paper's effects among the members (SPEC §22, docs/methods.md "The paper's effects
//! among the testbeds"): for each contrast the conclusions compare and each Table II pair
//! the paper stars, the paper's gain in Table II mean error, the members' median gain and
//! the share of members whose gain is at least the paper's. The testbed's sizes were tuned
//! so that the Table II means are typical; these differences were not used in the tuning.
//!
//! Everything here reads the members' rows (the numbers of `members.csv`), so a count over
//! `members.csv` gives the same fractions.

use super::context::EnsembleContext;
use super::member::MemberRecord;
use crate::formats::ensemble_summary::PaperEffect;
use crate::stats::bootstrap::quantile_linear;

/// One contrast to place: `a` claimed lower than `b` (variant ids), and where it comes from.
struct ClaimedContrast {
    a: String,
    b: String,
    source: String,
}

/// The conclusions' contrasts in conclusion order, then the Table II pairs the paper
/// stars (each row tested against the previous one in the paper's order; `a` is the row
/// with the lower published mean).
fn claimed_contrasts(context: &EnsembleContext) -> Vec<ClaimedContrast> {
    let mut contrasts: Vec<ClaimedContrast> = context
        .conclusions
        .iter()
        .flat_map(|c| c.contrasts.iter().map(move |[a, b]| ClaimedContrast { a: a.clone(), b: b.clone(), source: format!("conclusion {}", c.number) }))
        .collect();
    let Some(published) = &context.published else {
        return contrasts;
    };
    let table2 = &published.table2;
    let id_of = |label: &str| context.variants.iter().find(|v| v.label == label).map(|v| v.id.clone());
    for i in 1..table2.order.len() {
        if table2.mean_significant.get(i) != Some(&true) {
            continue;
        }
        let (Some(this), Some(previous)) = (id_of(&table2.order[i]), id_of(&table2.order[i - 1])) else { continue };
        let (Some(&this_mean), Some(&previous_mean)) = (table2.mean_mm.get(i), table2.mean_mm.get(i - 1)) else { continue };
        let (a, b) = if this_mean <= previous_mean { (this, previous) } else { (previous, this) };
        // A pair a conclusion also compares is listed once, with both sources.
        match contrasts.iter_mut().find(|c| c.a == a && c.b == b) {
            Some(c) => c.source.push_str("; table2 star"),
            None => contrasts.push(ClaimedContrast { a, b, source: "table2 star".into() }),
        }
    }
    contrasts
}

/// Each claimed contrast whose two variants have a published Table II mean and whose gain
/// some member has.
pub fn paper_effects(context: &EnsembleContext, records: &[MemberRecord]) -> Vec<PaperEffect> {
    let position = |id: &str| context.variants.iter().position(|v| v.id == id);
    claimed_contrasts(context)
        .into_iter()
        .filter_map(|contrast| {
            let (ia, ib) = (position(&contrast.a)?, position(&contrast.b)?);
            let (paper_a, _) = context.paper_errors(context.label(&contrast.a));
            let (paper_b, _) = context.paper_errors(context.label(&contrast.b));
            let paper_diff_mm = paper_b? - paper_a?;
            let gains: Vec<f64> =
                records.iter().filter_map(|r| Some(r.variants.get(ib)?.mean_mm - r.variants.get(ia)?.mean_mm)).filter(|gain| gain.is_finite()).collect();
            let median_diff_mm = quantile_linear(&gains, 0.5).ok()?;
            let at_least = gains.iter().filter(|&&gain| gain >= paper_diff_mm).count();
            Some(PaperEffect {
                a: contrast.a,
                b: contrast.b,
                paper_diff_mm,
                fraction_at_least: at_least as f64 / gains.len() as f64,
                median_diff_mm,
                source: contrast.source,
            })
        })
        .collect()
}
