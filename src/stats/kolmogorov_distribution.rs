//! Survival function of the one-sample two-sided Kolmogorov statistic D_n
//! (`scipy.stats.kstwo.sf`), which `ks_2samp` uses on its asymptotic path.
//!
//! The regions follow scipy's `_kolmogn` (Simard & L'Ecuyer 2011) so that the
//! approximations used (Pelz-Good; 2 x Smirnov for large deviations) are the same ones:
//! Ruben-Gambino closed forms at the ends, the exact one-sided Smirnov sum, the
//! Durbin matrix (Marsaglia-Tsang-Wang) for small n*d^2, Pelz-Good for large n.
//! Where scipy uses Pomeranz's recursion (n <= 140, 0.754693 < n d^2 <= 4) the Durbin
//! matrix is used instead: both are exact, and the fixtures check the agreement.

/// Scaling of intermediate products, as 2^128.
const SCALE_EXPONENT: i32 = 128;

/// P(D_n >= d) for a sample of size n >= 1, with scipy's support (0.5/n, 1).
pub fn kstwo_sf(d: f64, n: u64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let nf = n as f64;
    if d <= 0.5 / nf {
        return 1.0;
    }
    if d >= 1.0 {
        return 0.0;
    }
    let t = nf * d;
    if t <= 1.0 {
        // Ruben-Gambino: P(D_n <= d) = n!/n^n (2t - 1)^n for 1/(2n) <= d <= 1/n.
        let cdf = if n <= 140 {
            (1..=n).fold(1.0, |acc, i| acc * (i as f64 * (1.0 / nf) * (2.0 * t - 1.0)))
        } else {
            (log_factorial_over_power(nf) + nf * (2.0 * t - 1.0).ln()).exp()
        };
        return (1.0 - cdf).clamp(0.0, 1.0);
    }
    if t >= nf - 1.0 {
        return (2.0 * (1.0 - d).powf(nf)).clamp(0.0, 1.0);
    }
    if d >= 0.5 {
        return (2.0 * smirnov_sf(n, d)).clamp(0.0, 1.0);
    }
    let n_d_squared = t * d;
    if n <= 140 {
        if n_d_squared <= 4.0 {
            return (1.0 - durbin_cdf(n, d)).clamp(0.0, 1.0);
        }
        return (2.0 * smirnov_sf(n, d)).clamp(0.0, 1.0);
    }
    if n_d_squared >= 370.0 {
        return 0.0;
    }
    if n_d_squared >= 2.2 {
        return (2.0 * smirnov_sf(n, d)).clamp(0.0, 1.0);
    }
    let cdf = if n <= 100_000 && nf * d.powf(1.5) <= 1.4 { durbin_cdf(n, d) } else { pelz_good_cdf(n, d) };
    (1.0 - cdf).clamp(0.0, 1.0)
}

/// log(n!/n^n) by Stirling's series with n log n removed up front.
fn log_factorial_over_power(n: f64) -> f64 {
    // B_2j / (2j (2j - 1)) for j = 8 down to 1 (Bernoulli numbers B_2j).
    const STIRLING: [f64; 8] = [-3617.0 / 122400.0, 1.0 / 156.0, -691.0 / 360360.0, 1.0 / 1188.0, -1.0 / 1680.0, 1.0 / 1260.0, -1.0 / 360.0, 1.0 / 12.0];
    let rn = 1.0 / n;
    let poly = STIRLING.iter().fold(0.0, |acc, c| acc * (rn / n) + c);
    n.ln() / 2.0 - n + (2.0 * std::f64::consts::PI).ln() / 2.0 + rn * poly
}

/// One-sided Smirnov P(D_n^+ >= d), Birnbaum-Tingey sum of positive terms in log space:
/// sum_{j=0}^{floor(n(1-d))} C(n,j) d (d + j/n)^(j-1) (1 - d - j/n)^(n-j).
pub fn smirnov_sf(n: u64, d: f64) -> f64 {
    if d <= 0.0 {
        return 1.0;
    }
    if d >= 1.0 {
        return 0.0;
    }
    let nf = n as f64;
    let last = (nf * (1.0 - d)).floor() as u64;
    let mut ln_choose = 0.0;
    let mut total = 0.0;
    for j in 0..=last.min(n) {
        if j > 0 {
            ln_choose += ((n - j + 1) as f64).ln() - (j as f64).ln();
        }
        let jf = j as f64;
        let rest = (n - j) as f64 / nf - d;
        if rest <= 0.0 {
            continue;
        }
        let ln_term = ln_choose + d.ln() + (jf - 1.0) * (d + jf / nf).ln() + (nf - jf) * rest.ln();
        total += ln_term.exp();
    }
    total.clamp(0.0, 1.0)
}

/// P(D_n <= d) by Durbin's matrix (Marsaglia, Tsang & Wang 2003): the (k, k) entry of
/// H^n times n!/n^n, with k = ceil(n d), scaled by powers of 2 to stay in range.
fn durbin_cdf(n: u64, d: f64) -> f64 {
    let nd = n as f64 * d;
    if d >= 1.0 {
        return 1.0;
    }
    if nd <= 0.5 {
        return 0.0;
    }
    let k = nd.ceil() as usize;
    let h = k as f64 - nd;
    let m = 2 * k - 1;
    let mut v: Vec<f64> = (1..=m).map(|j| 1.0 - h.powi(j as i32)).collect();
    let mut w = vec![0.0; m];
    let mut fac = 1.0;
    for j in 1..=m {
        w[j - 1] = fac;
        fac /= j as f64;
        v[j - 1] *= fac;
    }
    let tt = (2.0 * h - 1.0).max(0.0).powi(m as i32) - 2.0 * h.powi(m as i32);
    v[m - 1] = (1.0 + tt) * fac;
    let mut hm = vec![0.0; m * m];
    for col in 1..m {
        for row in (col - 1)..m {
            hm[row * m + col] = w[row + 1 - col];
        }
    }
    for row in 0..m {
        hm[row * m] = v[row];
    }
    for col in 0..m {
        hm[(m - 1) * m + col] = v[m - 1 - col];
    }
    let big = 2f64.powi(SCALE_EXPONENT);
    let mut power = identity(m);
    let mut exponent: i32 = 0;
    let mut h_exponent: i32 = 0;
    let mut remaining = n;
    while remaining > 0 {
        if remaining % 2 == 1 {
            power = matmul(&power, &hm, m);
            exponent += h_exponent;
        }
        hm = matmul(&hm, &hm, m);
        h_exponent *= 2;
        if hm[(k - 1) * m + (k - 1)].abs() > big {
            hm.iter_mut().for_each(|x| *x /= big);
            h_exponent += SCALE_EXPONENT;
        }
        remaining /= 2;
    }
    let mut p = power[(k - 1) * m + (k - 1)];
    for i in 1..=n {
        p = i as f64 * p / n as f64;
        if p.abs() < 1.0 / big {
            p *= big;
            exponent -= SCALE_EXPONENT;
        }
    }
    (p * 2f64.powi(exponent)).clamp(0.0, 1.0)
}

fn identity(m: usize) -> Vec<f64> {
    let mut a = vec![0.0; m * m];
    (0..m).for_each(|i| a[i * m + i] = 1.0);
    a
}

fn matmul(a: &[f64], b: &[f64], m: usize) -> Vec<f64> {
    let mut c = vec![0.0; m * m];
    for i in 0..m {
        for l in 0..m {
            let ail = a[i * m + l];
            if ail == 0.0 {
                continue;
            }
            for j in 0..m {
                c[i * m + j] += ail * b[l * m + j];
            }
        }
    }
    c
}

/// Pelz-Good (1976) asymptotic series for P(D_n <= d), as scipy evaluates it.
fn pelz_good_cdf(n: u64, d: f64) -> f64 {
    use std::f64::consts::PI;
    if d <= 0.0 {
        return 0.0;
    }
    if d >= 1.0 {
        return 1.0;
    }
    let nf = n as f64;
    let z = nf.sqrt() * d;
    let (z2, z3, z4, z6) = (z * z, z.powi(3), z.powi(4), z.powi(6));
    let pi2 = PI * PI;
    let pi4 = pi2 * pi2;
    let pi6 = pi4 * pi2;
    let qlog = -pi2 / 8.0 / z2;
    if qlog < -708.0 {
        return 0.0;
    }
    let q = qlog.exp();
    let k1a = -z2;
    let k1b = pi2 / 4.0;
    let k2a = 6.0 * z6 + 2.0 * z4;
    let k2b = (2.0 * z4 - 5.0 * z2) * pi2 / 4.0;
    let k2c = pi4 * (1.0 - 2.0 * z2) / 16.0;
    let k3d = pi6 * (5.0 - 30.0 * z2) / 64.0;
    let k3c = pi4 * (-60.0 * z2 + 212.0 * z4) / 16.0;
    let k3b = pi2 * (135.0 * z4 - 96.0 * z6) / 4.0;
    let k3a = -30.0 * z6 - 90.0 * z.powi(8);
    let mut k = [0.0f64; 4];
    let maxk = (16.0 * z / PI).ceil() as i64;
    for kk in (1..=maxk).rev() {
        let mm = (2 * kk - 1) as f64;
        let (m2, m4, m6) = (mm * mm, mm.powi(4), mm.powi(6));
        let qpower = q.powf(8.0 * kk as f64);
        let coeffs = [1.0, k1a + k1b * m2, k2a + k2b * m2 + k2c * m4, k3a + k3b * m2 + k3c * m4 + k3d * m6];
        for (acc, c) in k.iter_mut().zip(coeffs) {
            *acc = *acc * qpower + c;
        }
    }
    let sqrt2pi = (2.0 * PI).sqrt();
    let denominators = [z, 6.0 * z4, 72.0 * z.powi(7), 6480.0 * z.powi(10)];
    for (acc, den) in k.iter_mut().zip(denominators) {
        *acc = *acc * q * sqrt2pi / den;
    }
    let q2 = (-pi2 / 2.0 / z2).exp();
    let mut k2extra = 0.0;
    let mut k3extra = 0.0;
    let sqrt3z = 3f64.sqrt() * z;
    for kk in (1..=maxk).rev() {
        let ks = kk as f64;
        let qp = q2.powf(ks * ks);
        k2extra += ks * ks * qp;
        let kspi = PI * ks;
        k3extra += (sqrt3z + kspi) * (sqrt3z - kspi) * ks * ks * qp;
    }
    k[2] += k2extra * pi2 * sqrt2pi / (-36.0 * z3);
    k[3] += k3extra * pi2 * sqrt2pi / (216.0 * z6);
    (0..4).map(|i| k[i] / nf.powf(i as f64 / 2.0)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::reference::{self, assert_p_close};

    #[test]
    fn matches_scipy_kstwo_sf_in_every_region() {
        for case in &reference::load().kstwo_sf {
            let got = kstwo_sf(case.d, case.n);
            assert_p_close(&format!("kstwo.sf({}, n={})", case.d, case.n), got, case.sf);
        }
    }

    #[test]
    fn closed_forms() {
        // n = 1: D_1 = max(U, 1 - U) >= d with probability 2(1 - d) for d in [1/2, 1].
        assert!((kstwo_sf(0.7, 1) - 0.6).abs() < 1e-15);
        // Smirnov n = 1: P(D+ >= d) = 1 - d.
        assert!((smirnov_sf(1, 0.3) - 0.7).abs() < 1e-15);
        assert_eq!(kstwo_sf(0.0, 10), 1.0);
        assert_eq!(kstwo_sf(1.0, 10), 0.0);
    }
}
