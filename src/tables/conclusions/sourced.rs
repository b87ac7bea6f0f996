//! Every number the evidence quotes is a field of its row: the check, run on every row
//! the node writes by the tests and on every committed report.

use crate::format::fixed;

/// The numbers in a row's evidence (`evidence` and `held_out.evidence` of a
/// `tables/conclusions.json` row) that are not one of the row's JSON numbers printed at
/// the digits shown ("< 0.001" stands for a p below it). Variant labels are left out
/// first: their digits ("3-point") are names, not numbers.
pub fn unsourced_numbers(row: &serde_json::Value) -> Vec<String> {
    let mut numbers = Vec::new();
    let mut labels = Vec::new();
    collect(row, &mut numbers, &mut labels);
    labels.sort_by_key(|l: &String| std::cmp::Reverse(l.len()));
    let texts = [&row["evidence"], &row["held_out"]["evidence"]];
    let lines: Vec<&str> = texts.iter().filter_map(|t| t.as_array()).flatten().filter_map(|l| l.as_str()).collect();
    let mut unsourced = Vec::new();
    for line in lines {
        let mut text = line.to_string();
        for label in &labels {
            text = text.replace(label.as_str(), " ");
        }
        for token in number_tokens(&text) {
            let decimals = token.split_once('.').map_or(0, |(_, d)| d.len());
            let sourced = numbers.iter().any(|&x| if decimals == 0 { x.fract() == 0.0 && fixed(x, 0) == token } else { fixed(x, decimals) == token })
                || (token == "0.001" && text.contains("< 0.001") && numbers.iter().any(|&x| x < 0.001));
            if !sourced {
                unsourced.push(format!("{token} in \"{line}\""));
            }
        }
    }
    unsourced
}

fn collect(value: &serde_json::Value, numbers: &mut Vec<f64>, labels: &mut Vec<String>) {
    match value {
        serde_json::Value::Number(n) => numbers.extend(n.as_f64()),
        serde_json::Value::Array(items) => items.iter().for_each(|v| collect(v, numbers, labels)),
        serde_json::Value::Object(map) => {
            for (key, v) in map {
                match (key.as_str(), v) {
                    ("a_label" | "b_label", serde_json::Value::String(s)) => labels.push(s.clone()),
                    ("refit", serde_json::Value::Array(items)) => labels.extend(items.iter().filter_map(|l| l.as_str().map(str::to_string))),
                    _ => collect(v, numbers, labels),
                }
            }
        }
        _ => {}
    }
}

/// "-0.364", "11", "0.05": a digit run with at most one decimal point, its sign when the
/// minus does not end a word.
fn number_tokens(text: &str) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts_word = i == 0 || !chars[i - 1].is_alphanumeric();
        let signed = chars[i] == '-' && starts_word && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit());
        if !(signed || chars[i].is_ascii_digit() && starts_word) {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        let mut point = false;
        while i < chars.len() && (chars[i].is_ascii_digit() || (chars[i] == '.' && !point && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit()))) {
            point |= chars[i] == '.';
            i += 1;
        }
        tokens.push(chars[start..i].iter().collect());
    }
    tokens
}
