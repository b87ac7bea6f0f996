//! Tail probabilities of the reference distributions, written as regularized
//! incomplete beta functions so that small p-values keep their relative precision
//! (no `1 - cdf` cancellation).

use statrs::function::beta::checked_beta_reg;

use super::error::StatsError;

fn beta_reg(what: &str, a: f64, b: f64, x: f64) -> Result<f64, StatsError> {
    checked_beta_reg(a, b, x.clamp(0.0, 1.0))
        .map_err(|e| StatsError::Numerical { what: what.to_string(), detail: e.to_string() })
}

/// Two-sided p of Student's t: P(|T| >= |t|) = I_{df/(df+t^2)}(df/2, 1/2).
pub fn student_t_two_sided(t: f64, df: f64) -> Result<f64, StatsError> {
    if t.is_infinite() {
        return Ok(0.0);
    }
    let x = df / (df + t * t);
    beta_reg("Student t tail", df / 2.0, 0.5, x)
}

/// Upper tail of Fisher's F: P(F >= f) = I_{d2/(d2+d1 f)}(d2/2, d1/2).
pub fn fisher_f_sf(f: f64, d1: f64, d2: f64) -> Result<f64, StatsError> {
    if f <= 0.0 {
        return Ok(1.0);
    }
    if f.is_infinite() {
        return Ok(0.0);
    }
    let x = d2 / (d2 + d1 * f);
    beta_reg("F tail", d2 / 2.0, d1 / 2.0, x)
}

/// Two-sided p of Pearson's r under the null, as scipy's beta(n/2-1, n/2-1) on [-1, 1]:
/// 2 * I_{(1-|r|)/2}(a, a) with a = n/2 - 1.
pub fn pearson_two_sided(r: f64, n: usize) -> Result<f64, StatsError> {
    let a = n as f64 / 2.0 - 1.0;
    let x = (1.0 - r.abs()) / 2.0;
    if x <= 0.0 {
        return Ok(0.0);
    }
    Ok((2.0 * beta_reg("Pearson r tail", a, a, x)?).min(1.0))
}

/// Regularized incomplete beta I_x(a, b), exposed for the Clopper-Pearson bound.
pub fn regularized_beta(a: f64, b: f64, x: f64) -> Result<f64, StatsError> {
    beta_reg("incomplete beta", a, b, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms() {
        // t with 1 df is Cauchy: P(|T| >= 1) = 1/2.
        assert!((student_t_two_sided(1.0, 1.0).unwrap() - 0.5).abs() < 1e-12);
        // t with 2 df: P(|T| >= t) = 1 - t / sqrt(2 + t^2).
        let t: f64 = 1.7;
        let want = 1.0 - t / (2.0 + t * t).sqrt();
        assert!((student_t_two_sided(t, 2.0).unwrap() - want).abs() < 1e-12);
        // F(2, 2): P(F >= f) = 1 / (1 + f).
        assert!((fisher_f_sf(3.0, 2.0, 2.0).unwrap() - 0.25).abs() < 1e-12);
        // n = 4: r has the uniform distribution on [-1, 1], so p = 1 - |r|.
        assert!((pearson_two_sided(0.3, 4).unwrap() - 0.7).abs() < 1e-12);
        assert_eq!(pearson_two_sided(1.0, 10).unwrap(), 0.0);
    }
}
