//! Number formatting as the paper prints it: fixed decimals, "<0.001" for tiny p-values,
//! "n/a" for missing values.

/// What a missing value shows as.
pub const NOT_AVAILABLE: &str = "n/a";

/// `x` with `decimals` fixed decimals; never prints "-0.000".
pub fn fixed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
        text[1..].to_string()
    } else {
        text
    }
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

/// A difference with an explicit sign, 3 decimals: "+0.012", "-0.005", "0.000".
pub fn signed_difference(difference: f64) -> String {
    let text = fixed(difference, 3);
    if text.starts_with('-') || text.chars().all(|c| c == '0' || c == '.') {
        text
    } else {
        format!("+{text}")
    }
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
    fn differences_carry_their_sign() {
        assert_eq!(signed_difference(0.012), "+0.012");
        assert_eq!(signed_difference(-0.005), "-0.005");
        assert_eq!(signed_difference(-0.0001), "0.000");
        assert_eq!(signed_difference(0.0), "0.000");
    }
}
