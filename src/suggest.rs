//! "Did you mean …?": the valid name nearest to a misspelt one, for messages about an
//! unknown method, field, site or parameter.

/// Edit distance (insertions, deletions, substitutions and swaps of neighbours), on
/// characters, case-insensitive.
fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.to_lowercase().chars().collect();
    let b: Vec<char> = b.to_lowercase().chars().collect();
    // Three rows of the optimal-string-alignment table.
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        current[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            current[j] = (previous[j] + 1).min(current[j - 1] + 1).min(previous[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                current[j] = current[j].min(before[j - 2] + 1);
            }
        }
        std::mem::swap(&mut before, &mut previous);
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

/// The candidate nearest to `name`, if it is near enough to be a likely misspelling: at
/// most a third of the name's characters changed (at least one). Ties go to the earlier
/// candidate, so the answer does not depend on anything but the list's order.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    let mut best: Option<(usize, &str)> = None;
    for candidate in candidates {
        let d = distance(name, candidate);
        if d <= limit && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// `"; did you mean `x`?"` for the nearest candidate, or nothing.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    nearest(name, candidates).map_or_else(String::new, |c| format!("; did you mean `{c}`?"))
}

/// serde's messages for an unknown key or value ("unknown field `x`, expected one of `a`,
/// `b`" or "expected `a` or `b`") with the nearest expected name appended.
pub fn with_serde_suggestion(message: &str) -> String {
    let unknown = ["unknown field `", "unknown variant `"].iter().find_map(|prefix| message.strip_prefix(prefix));
    let Some(rest) = unknown else { return message.to_string() };
    let Some((name, expected)) = rest.split_once('`') else { return message.to_string() };
    // The expected names are the odd pieces between backticks.
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    format!("{message}{}", did_you_mean(name, candidates))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_count_edits_and_swaps() {
        assert_eq!(distance("least-squares", "least-squares"), 0);
        assert_eq!(distance("least-sqaures", "least-squares"), 1);
        assert_eq!(distance("lest-squares", "least-squares"), 1);
        assert_eq!(distance("three-points", "three-point"), 1);
        assert_eq!(distance("S1", "S01"), 1);
        assert_eq!(distance("", "abc"), 3);
        assert_eq!(distance("Kitten", "sitting"), 3);
    }

    #[test]
    fn suggests_only_near_names() {
        let methods = ["three-point", "combinatorial", "annealing", "least-squares"];
        assert_eq!(nearest("least-sqaures", methods), Some("least-squares"));
        assert_eq!(nearest("anealing", methods), Some("annealing"));
        assert_eq!(nearest("Three-Point", methods), Some("three-point"));
        assert_eq!(nearest("kalman", methods), None);
        assert_eq!(did_you_mean("kalman", methods), "");
        assert_eq!(did_you_mean("S1", ["S01", "S10", "S11"]), "; did you mean `S01`?");
    }

    #[test]
    fn serde_messages_gain_the_nearest_expected_name() {
        let message = "unknown field `confidance`, expected one of `id`, `title`, `confidence`, `seed`";
        assert_eq!(with_serde_suggestion(message), format!("{message}; did you mean `confidence`?"));
        let two = "unknown field `sede`, expected `seed` or `title`";
        assert_eq!(with_serde_suggestion(two), format!("{two}; did you mean `seed`?"));
        let far = "unknown field `zzzzzz`, expected `seed` or `title`";
        assert_eq!(with_serde_suggestion(far), far);
        assert_eq!(with_serde_suggestion("invalid type: integer"), "invalid type: integer");
    }
}
