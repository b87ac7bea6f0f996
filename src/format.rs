//! Number formatting as the paper prints it, for every reading and page: fixed decimals,
//! "<0.001" for tiny p-values, "n/a" for missing values; a p-value beside a significance
//! level gets the digits that keep it on its own side of alpha.

/// What a missing value shows as.
pub const NOT_AVAILABLE: &str = "n/a";

/// `x` with `decimals` fixed decimals; never prints "-0.000".
pub fn fixed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') { text[1..].to_string() } else { text }
}

/// Like [`fixed`], "n/a" for `None`.
pub fn fixed_or_na(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| NOT_AVAILABLE.to_string(), |v| fixed(v, decimals))
}

/// A p-value with 3 decimals; below 0.001 shows as "<0.001".
pub fn p_value(p: Option<f64>) -> String {
    match p {
        None => NOT_AVAILABLE.to_string(),
        Some(p) if p < 0.001 => "<0.001".to_string(),
        Some(p) => fixed(p, 3),
    }
}

/// A p-value after "p" in running text: "= 0.034", "< 0.001", "n/a".
pub fn p_equals(p: Option<f64>) -> String {
    match p {
        None => format!("= {NOT_AVAILABLE}"),
        Some(p) if p < 0.001 => "< 0.001".to_string(),
        Some(p) => format!("= {}", fixed(p, 3)),
    }
}

/// Decimals that keep `p` printed apart from `alpha` printed alike: 3, or more when
/// 3 would show p as alpha (p = 0.0505 at alpha 0.05 shows "0.0505", not "0.050"),
/// so a p printed without a star never reads as alpha itself.
fn p_decimals(p: f64, alpha: f64) -> usize {
    const MOST: usize = 10;
    let mut decimals = 3;
    while decimals < MOST && (p - alpha).abs() > 1e-12 && fixed(p, decimals) == fixed(alpha, decimals) {
        decimals += 1;
    }
    decimals
}

/// A p-value judged against `alpha`: as [`p_value`], with more decimals near alpha.
pub fn p_value_at(p: Option<f64>, alpha: f64) -> String {
    match p {
        Some(p) if p >= 0.001 => fixed(p, p_decimals(p, alpha)),
        other => p_value(other),
    }
}

/// A p-value after "p" in running text judged against `alpha`: as [`p_equals`], with
/// more decimals near alpha.
pub fn p_equals_at(p: Option<f64>, alpha: f64) -> String {
    match p {
        Some(p) if p >= 0.001 => format!("= {}", fixed(p, p_decimals(p, alpha))),
        other => p_equals(other),
    }
}

/// A difference with an explicit sign, 3 decimals: "+0.012", "-0.005", "0.000".
pub fn signed_difference(difference: f64) -> String {
    let text = fixed(difference, 3);
    if text.starts_with('-') || text.chars().all(|c| c == '0' || c == '.') { text } else { format!("+{text}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_rounds_and_drops_negative_zero() {
        assert_eq!(fixed(0.6994, 3), "0.699");
        assert_eq!(fixed(0.6995001, 3), "0.700");
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(fixed(-0.109, 3), "-0.109");
        assert_eq!(fixed_or_na(None, 3), "n/a");
    }

    #[test]
    fn p_values_below_a_thousandth_are_marked() {
        assert_eq!(p_value(Some(0.0)), "<0.001");
        assert_eq!(p_value(Some(0.00099)), "<0.001");
        assert_eq!(p_value(Some(0.001)), "0.001");
        assert_eq!(p_value(Some(0.2143)), "0.214");
        assert_eq!(p_value(None), "n/a");
        assert_eq!(p_equals(Some(0.0002)), "< 0.001");
        assert_eq!(p_equals(Some(0.0342)), "= 0.034");
    }

    #[test]
    fn p_values_near_alpha_get_the_digits_that_separate_them() {
        let alpha = 1.0 - 0.95;
        assert_eq!(p_value_at(Some(0.05049), alpha), "0.0505");
        // 3 decimals already tell it from alpha.
        assert_eq!(p_value_at(Some(0.0506), alpha), "0.051");
        assert_eq!(p_value_at(Some(0.04951), alpha), "0.0495");
        assert_eq!(p_value_at(Some(0.04996), alpha), "0.04996");
        assert_eq!(p_value_at(Some(0.0500004), alpha), "0.0500004");
        assert_eq!(p_value_at(Some(0.05), alpha), "0.050");
        // Away from alpha the style is unchanged.
        assert_eq!(p_value_at(Some(0.2143), alpha), "0.214");
        assert_eq!(p_value_at(Some(0.0342), alpha), "0.034");
        assert_eq!(p_value_at(Some(0.00099), alpha), "<0.001");
        assert_eq!(p_value_at(None, alpha), "n/a");
        assert_eq!(p_equals_at(Some(0.05049), alpha), "= 0.0505");
        assert_eq!(p_equals_at(Some(0.0002), alpha), "< 0.001");
        assert_eq!(p_equals_at(Some(0.570), alpha), "= 0.570");
        // An alpha that 3 decimals cannot show.
        assert_eq!(p_value_at(Some(0.0128), 0.0125), "0.0128");
    }

    #[test]
    fn a_printed_p_never_reads_as_alpha_or_across_it() {
        for alpha in [0.05, 1.0 - 0.95, 0.01, 0.1, 0.0125] {
            let shown_alpha = |d: usize| fixed(alpha, d);
            for k in 1..20_000 {
                let p = 0.001 + 0.15 * k as f64 / 20_000.0;
                if (p - alpha).abs() <= 1e-12 {
                    continue;
                }
                let text = p_value_at(Some(p), alpha);
                let decimals = text.len() - 2;
                assert_ne!(text, shown_alpha(decimals), "p = {p}, alpha = {alpha}");
                let shown: f64 = text.parse().unwrap();
                let alpha_shown: f64 = shown_alpha(decimals).parse().unwrap();
                assert_eq!(shown < alpha_shown, p < alpha, "p = {p} shows as {text}");
            }
        }
    }

    #[test]
    fn differences_carry_their_sign() {
        assert_eq!(signed_difference(0.012), "+0.012");
        assert_eq!(signed_difference(-0.005), "-0.005");
        assert_eq!(signed_difference(-0.0001), "0.000");
        assert_eq!(signed_difference(0.0), "0.000");
    }
}
