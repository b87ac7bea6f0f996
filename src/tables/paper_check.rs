//! Recomputes what the paper's numbers imply from `published.toml` alone: Table III's PS
//! column (exact as displayed) and stars (exact) from the published success counts, and
//! Section V's r and p from the published success fractions and Table III's mean/max
//! errors, by the one agreement rule of `agreement::printed_tolerance`: to the printed
//! digits, widened by how far the rounding of the printed inputs can move the result.
//! And conclusion 4 read from the paper's own Table III alone: whether its success
//! fractions follow max error more closely than mean error (Meng-Rosenthal-Rubin).

use serde::{Deserialize, Serialize};

use super::error::{TablesError, stats_error};
use super::published::Published;
use crate::stats::{conover_bernoulli, meng_rosenthal_rubin, pearson, ps_display, ps_lower_bound};

/// The first-order bound on how far rounding each input to the paper's printed digits
/// (half a unit of the third decimal) can move `f`: Σ |∂f/∂x_i| · 0.0005, the partial
/// derivatives by central differences.
fn input_rounding(f: impl Fn(&[f64]) -> Option<f64>, inputs: &[f64]) -> Option<f64> {
    const STEP: f64 = 1e-6;
    let mut bound = 0.0;
    for i in 0..inputs.len() {
        let at = |delta: f64| {
            let mut moved = inputs.to_vec();
            moved[i] += delta;
            f(&moved)
        };
        bound += ((at(STEP)? - at(-STEP)?) / (2.0 * STEP)).abs() * super::agreement::PRINTED_HALF_UNIT;
    }
    Some(bound)
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CheckValue {
    Number(f64),
    Flag(bool),
    Text(String),
    Missing(Option<()>),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub name: String,
    pub published: CheckValue,
    pub computed: CheckValue,
    pub tolerance: f64,
    pub ok: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperCheck {
    pub checks: Vec<Check>,
    pub all_ok: bool,
    /// Conclusion 4 tested on the paper's published Table III alone; `None` where the
    /// test is undefined. Not one of `checks`: the paper prints no such test to reproduce.
    #[serde(default)]
    pub conclusion4_from_paper_alone: Option<PaperConclusion4>,
}

/// "Max error is the better indicator of insertion success" (conclusion 4) on the
/// paper's own numbers: Pearson r of the success fraction m/n with Table III's max and
/// mean error over its n variants, and whether the two differ in strength.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperConclusion4 {
    /// "meng-rosenthal-rubin"
    pub test: String,
    pub n: usize,
    pub r_max_error: f64,
    pub r_mean_error: f64,
    /// Pearson r of max against mean error over the same variants.
    pub r_max_mean: f64,
    /// Positive when success follows max error more closely (|r| against |r|).
    pub z: f64,
    /// Two-sided.
    pub p: f64,
    /// p < α with z > 0: the paper's numbers show max error to be the better indicator.
    pub max_error_better: bool,
}

pub fn paper_check(published: &Published) -> Result<PaperCheck, TablesError> {
    let t3 = &published.table3;
    let alpha = 1.0 - published.confidence;
    let mut checks = Vec::new();
    for (i, variant) in t3.order.iter().enumerate() {
        let ps = ps_lower_bound(t3.trials, t3.successes[i], published.confidence).map_err(stats_error(variant))?;
        let shown = format!("{:.3}", t3.ps[i]);
        let computed = ps_display(ps);
        checks.push(Check {
            name: format!("Table III PS, {variant}"),
            ok: computed == shown,
            published: CheckValue::Text(shown),
            computed: CheckValue::Text(computed),
            tolerance: 0.0,
        });
        // The first row has nothing to be tested against: no star.
        let star = if i == 0 {
            false
        } else {
            let null_p = t3.successes[i - 1] as f64 / t3.trials as f64;
            conover_bernoulli(t3.trials, t3.successes[i], null_p).map_err(stats_error(variant))?.p < alpha
        };
        checks.push(Check {
            name: format!("Table III star, {variant}"),
            ok: star == t3.ps_significant[i],
            published: CheckValue::Flag(t3.ps_significant[i]),
            computed: CheckValue::Flag(star),
            tolerance: 0.0,
        });
    }
    let fraction: Vec<f64> = t3.successes.iter().map(|&m| m as f64 / t3.trials as f64).collect();
    let s5 = &published.section5;
    for (what, errors, r_pub, p_pub) in [("max", &t3.max_mm, s5.r_max_error, s5.p_max_error), ("mean", &t3.mean_mm, s5.r_mean_error, s5.p_mean_error)] {
        let result = pearson(&fraction, errors).map_err(stats_error("Section V"))?;
        type Read = fn(&crate::stats::PearsonResult) -> Option<f64>;
        let quantities: [(&str, f64, Option<f64>, Read); 2] = [("r", r_pub, result.r, |x| x.r), ("p", p_pub, result.p, |x| x.p)];
        for (quantity, published_value, computed, read) in quantities {
            // The errors the paper printed are rounded: the result may move by that much too.
            let moved = input_rounding(|e| pearson(&fraction, e).ok().as_ref().and_then(read), errors).unwrap_or(0.0);
            let tolerance = super::agreement::printed_tolerance(moved);
            checks.push(Check {
                name: format!("Section V {quantity}, success fraction vs {what} error"),
                ok: computed.is_some_and(|c| (c - published_value).abs() <= tolerance),
                published: CheckValue::Number(published_value),
                computed: computed.map_or(CheckValue::Missing(None), CheckValue::Number),
                tolerance,
            });
        }
    }
    let all_ok = checks.iter().all(|c| c.ok);
    let conclusion4_from_paper_alone = conclusion4(&fraction, &t3.max_mm, &t3.mean_mm, alpha)?;
    Ok(PaperCheck { checks, all_ok, conclusion4_from_paper_alone })
}

/// Meng-Rosenthal-Rubin on |r(success, max)| against |r(success, mean)|, each error
/// variable's sign folded in first (as `section5` does for the run's own Table III).
fn conclusion4(fraction: &[f64], max_mm: &[f64], mean_mm: &[f64], alpha: f64) -> Result<Option<PaperConclusion4>, TablesError> {
    let error = || stats_error("the paper's Table III (conclusion 4)");
    let (with_max, with_mean, between) =
        (pearson(fraction, max_mm).map_err(error())?, pearson(fraction, mean_mm).map_err(error())?, pearson(max_mm, mean_mm).map_err(error())?);
    let (Some(r1), Some(r2), Some(rx)) = (with_max.r, with_mean.r, between.r) else { return Ok(None) };
    let sign = |r: f64| if r < 0.0 { -1.0 } else { 1.0 };
    let Some(test) = meng_rosenthal_rubin(r1.abs(), r2.abs(), sign(r1) * sign(r2) * rx, fraction.len()).map_err(error())? else { return Ok(None) };
    Ok(Some(PaperConclusion4 {
        test: crate::tables::section5::DEPENDENT_CORRELATIONS_TEST.to_string(),
        n: fraction.len(),
        r_max_error: r1,
        r_mean_error: r2,
        r_max_mean: rx,
        z: test.z,
        p: test.p,
        max_error_better: test.p < alpha && test.z > 0.0,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::published::{parse_published, read_published};
    use std::path::Path;

    fn paper() -> Published {
        read_published(&Path::new(env!("CARGO_MANIFEST_DIR")).join("raw-data/tase2018/published.toml")).unwrap()
    }

    #[test]
    fn the_paper_is_reproduced_from_its_own_numbers() {
        let check = paper_check(&paper()).unwrap();
        let failed: Vec<&Check> = check.checks.iter().filter(|c| !c.ok).collect();
        assert!(check.all_ok, "failed: {failed:?}");
        assert_eq!(check.checks.len(), 7 * 2 + 4);
        let json = serde_json::to_value(&check).unwrap();
        assert_eq!(json["checks"][0]["published"], "0.427");
        assert_eq!(json["all_ok"], true);
    }

    #[test]
    fn conclusion_4_on_the_papers_own_table_iii_is_not_shown() {
        // The paper's -0.805 and -0.740 over its 7 variants, whose max and mean errors
        // correlate by 0.980: z = 1.05, p = 0.29 (Meng, Rosenthal & Rubin).
        let c = paper_check(&paper()).unwrap().conclusion4_from_paper_alone.unwrap();
        assert_eq!(c.n, 7);
        assert!((c.z - 1.05).abs() <= 0.01, "z = {}", c.z);
        assert!((c.p - 0.29).abs() <= 0.01, "p = {}", c.p);
        // The paper prints -0.805 and -0.740 (its Table III rounded: -0.7395 here).
        assert!((c.r_max_error + 0.805).abs() < 1e-3 && (c.r_mean_error + 0.740).abs() < 1e-3);
        assert!((c.r_max_mean - 0.980).abs() < 5e-4, "{}", c.r_max_mean);
        assert!(!c.max_error_better);
        // The same numbers straight through the test, nothing folded by hand but the signs.
        let direct = meng_rosenthal_rubin(-c.r_max_error, -c.r_mean_error, c.r_max_mean, 7).unwrap().unwrap();
        assert_eq!((direct.z, direct.p), (c.z, c.p));
    }

    #[test]
    fn a_moved_number_fails() {
        let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("raw-data/tase2018/published.toml")).unwrap();
        let moved = text.replace("ps = [0.427,", "ps = [0.426,").replace("r_max_error = -0.805", "r_max_error = -0.8");
        let check = paper_check(&parse_published(&moved, "moved.toml").unwrap()).unwrap();
        assert!(!check.all_ok);
        let failed: Vec<&str> = check.checks.iter().filter(|c| !c.ok).map(|c| c.name.as_str()).collect();
        assert_eq!(failed, ["Table III PS, Large 3-point", "Section V r, success fraction vs max error"]);
    }
}
