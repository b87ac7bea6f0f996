//! Conover's (1972) exact Kolmogorov test for a discontinuous (step-function) null
//! distribution, two-sided: P(D >= d_obs) with D = sup_x |S_n(x) - F_0(x)|, computed
//! exactly over the null's sample space (Conover's one-sided method extended to both
//! sides, Gleser 1985). Table III tests each row's n Bernoulli outcomes against
//! Bernoulli(m/n of the previous row).
//!
//! Method: for a null on support points x_1 < ... < x_K with probabilities p_j, S_n and
//! F_0 only change at the x_j, so D = max_j |C_j/n - F_j| with C_j the cumulative
//! counts. C_j is a Markov chain: given C_{j-1} = c, C_j - c ~ Bin(n - c, p_j / (p_j +
//! ... + p_K)). Propagating the chain and collecting the probability of every path at
//! the moment it first reaches a distance >= d_obs gives the p-value as a sum of
//! positive terms (no 1 - x cancellation), O(K n^2).

use serde::Serialize;
use statrs::function::gamma::ln_gamma;

use super::error::StatsError;

/// Distances within this many counts of the observed one count as ties (float noise in F_j).
const TIE_TOLERANCE_COUNTS: f64 = 1e-9;
/// Allowed deviation of the probabilities' sum from 1.
const SUM_TOLERANCE: f64 = 1e-9;

/// A discrete null distribution: increasing support points with their probabilities.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteNull {
    support: Vec<f64>,
    probabilities: Vec<f64>,
}

impl DiscreteNull {
    pub fn new(support: Vec<f64>, probabilities: Vec<f64>) -> Result<Self, StatsError> {
        let bad = |m: String| Err(StatsError::BadNull(m));
        if support.is_empty() {
            return bad("no support points, expected at least one".into());
        }
        if support.len() != probabilities.len() {
            return bad(format!("{} support points but {} probabilities, expected one probability per point", support.len(), probabilities.len()));
        }
        if let Some(i) = support.iter().position(|v| !v.is_finite()) {
            return bad(format!("support point #{i} is {}, expected a finite number", support[i]));
        }
        if let Some(i) = (1..support.len()).find(|&i| support[i] <= support[i - 1]) {
            return bad(format!("support point #{i} ({}) does not increase on the previous one, expected strictly increasing points", support[i]));
        }
        if let Some(i) = probabilities.iter().position(|p| !(0.0..=1.0).contains(p)) {
            return bad(format!("probability #{i} is {}, expected a number in [0, 1]", probabilities[i]));
        }
        let sum: f64 = probabilities.iter().sum();
        if (sum - 1.0).abs() > SUM_TOLERANCE {
            return bad(format!("probabilities sum to {sum}, expected 1"));
        }
        Ok(DiscreteNull { support, probabilities })
    }

    /// Bernoulli(p) on {0, 1}.
    pub fn bernoulli(success_probability: f64) -> Result<Self, StatsError> {
        if !(0.0..=1.0).contains(&success_probability) {
            return Err(StatsError::BadNull(format!("success probability {success_probability} is outside [0, 1]")));
        }
        DiscreteNull::new(vec![0.0, 1.0], vec![1.0 - success_probability, success_probability])
    }

    pub fn support(&self) -> &[f64] {
        &self.support
    }

    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConoverResult {
    pub n: usize,
    /// D = sup |S_n - F_0|.
    pub statistic: f64,
    /// Exact two-sided P(D >= statistic) under the null.
    pub p: f64,
}

/// Test a sample whose values must all be support points of the null.
pub fn conover_test(sample: &[f64], null: &DiscreteNull) -> Result<ConoverResult, StatsError> {
    let mut counts = vec![0usize; null.support.len()];
    for (index, &value) in sample.iter().enumerate() {
        match null.support.binary_search_by(|s| s.total_cmp(&value)) {
            Ok(j) => counts[j] += 1,
            Err(_) => return Err(StatsError::OutsideSupport { index, value }),
        }
    }
    conover_counts(&counts, null)
}

/// `successes` of `trials` Bernoulli outcomes against Bernoulli(`null_success_probability`).
pub fn conover_bernoulli(trials: usize, successes: usize, null_success_probability: f64) -> Result<ConoverResult, StatsError> {
    if trials == 0 || successes > trials {
        return Err(StatsError::BadCounts { trials, successes });
    }
    let null = DiscreteNull::bernoulli(null_success_probability)?;
    conover_counts(&[trials - successes, successes], &null)
}

/// Test from counts per support point (same order as the null's support).
pub fn conover_counts(counts: &[usize], null: &DiscreteNull) -> Result<ConoverResult, StatsError> {
    if counts.len() != null.support.len() {
        return Err(StatsError::BadNull(format!("{} counts for {} support points, expected one count per point", counts.len(), null.support.len())));
    }
    let n: usize = counts.iter().sum();
    if n == 0 {
        return Err(StatsError::EmptySample { what: "Conover test".into(), needed: 1 });
    }
    let nf = n as f64;
    let k = counts.len();
    let mut cumulative_f = Vec::with_capacity(k);
    let mut acc = 0.0;
    for p in &null.probabilities {
        acc += p;
        cumulative_f.push(acc);
    }
    // Only the first K - 1 points matter: at the last one both CDFs are 1.
    let steps = k - 1;
    let mut observed_counts = 0.0f64;
    let mut c = 0usize;
    for j in 0..steps {
        c += counts[j];
        observed_counts = observed_counts.max((c as f64 - nf * cumulative_f[j]).abs());
    }
    let statistic = (0..steps)
        .scan(0usize, |c, j| {
            *c += counts[j];
            Some((*c as f64 / nf - cumulative_f[j]).abs())
        })
        .fold(0.0f64, f64::max);
    if steps == 0 {
        return Ok(ConoverResult { n, statistic: 0.0, p: 1.0 });
    }
    let ln_factorial: Vec<f64> = (0..=n).map(|i| ln_gamma(i as f64 + 1.0)).collect();
    let mut remaining = vec![0.0; k + 1];
    for j in (0..k).rev() {
        remaining[j] = remaining[j + 1] + null.probabilities[j];
    }
    let threshold = observed_counts - TIE_TOLERANCE_COUNTS;
    let mut mass = vec![0.0f64; n + 1];
    mass[0] = 1.0;
    let mut crossed = 0.0f64;
    for j in 0..steps {
        let q = if remaining[j] > 0.0 { (null.probabilities[j] / remaining[j]).clamp(0.0, 1.0) } else { 0.0 };
        let mut next = vec![0.0f64; n + 1];
        for (c, &weight) in mass.iter().enumerate() {
            if weight == 0.0 {
                continue;
            }
            let r = n - c;
            for add in 0..=r {
                let pmf = binomial_pmf(r, add, q, &ln_factorial);
                if pmf == 0.0 {
                    continue;
                }
                let c_next = c + add;
                if (c_next as f64 - nf * cumulative_f[j]).abs() >= threshold {
                    crossed += weight * pmf;
                } else {
                    next[c_next] += weight * pmf;
                }
            }
        }
        mass = next;
    }
    Ok(ConoverResult { n, statistic, p: crossed.clamp(0.0, 1.0) })
}

/// P(X = k) for X ~ Bin(r, q), from a table of ln(i!).
fn binomial_pmf(r: usize, k: usize, q: f64, ln_factorial: &[f64]) -> f64 {
    if q <= 0.0 {
        return if k == 0 { 1.0 } else { 0.0 };
    }
    if q >= 1.0 {
        return if k == r { 1.0 } else { 0.0 };
    }
    let ln_choose = ln_factorial[r] - ln_factorial[k] - ln_factorial[r - k];
    (ln_choose + k as f64 * q.ln() + (r - k) as f64 * (-q).ln_1p()).exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, STATISTIC_RELATIVE, assert_close, assert_p_close};

    #[test]
    fn matches_enumeration_and_bernoulli_closed_form() {
        for case in &reference::load().conover {
            let null = DiscreteNull::new(case.support.clone(), case.probabilities.clone()).unwrap();
            let got = conover_test(&case.sample, &null).unwrap();
            assert_close(&case.name, got.statistic, case.statistic, STATISTIC_RELATIVE);
            assert_p_close(&case.name, got.p, case.p);
        }
    }

    #[test]
    fn exact_small_cases_and_bad_input() {
        // One fair coin flip: D = 1/2 whatever the outcome, so p = 1.
        let got = conover_bernoulli(1, 1, 0.5).unwrap();
        assert_eq!((got.statistic, got.p), (0.5, 1.0));
        // Two fair flips, both heads: D = 1/2; the sample space {0, 1, 2} heads gives
        // D = 1/2, 0, 1/2, so p = P(0 or 2 heads) = 1/2.
        let got = conover_bernoulli(2, 2, 0.5).unwrap();
        assert!((got.p - 0.5).abs() < 1e-15);
        // A certain null and a matching sample: D = 0, p = 1.
        assert_eq!(conover_bernoulli(160, 160, 1.0).unwrap().p, 1.0);
        let null = DiscreteNull::bernoulli(0.3).unwrap();
        assert!(matches!(conover_test(&[0.5], &null), Err(StatsError::OutsideSupport { index: 0, .. })));
        assert!(DiscreteNull::new(vec![1.0, 0.0], vec![0.5, 0.5]).is_err());
        assert!(DiscreteNull::new(vec![0.0, 1.0], vec![0.5, 0.6]).is_err());
        assert!(DiscreteNull::bernoulli(1.5).is_err());
        assert!(conover_bernoulli(0, 0, 0.5).is_err());
    }
}
