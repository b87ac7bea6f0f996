//! CSV cells and rows shared by every CSV output: full-precision floats (Rust's
//! shortest round-trip formatting), empty cells for null, quoting of cells holding a
//! comma, quote or line break, and text cells that a spreadsheet would evaluate as a
//! formula (leading `=`, `+`, `-`, `@`) prefixed with `'` (`docs/outputs.md`).

/// A text cell: formula-neutralised, then quoted when needed.
pub fn text_cell(text: &str) -> String {
    let neutral = if text.starts_with(['=', '+', '-', '@']) { format!("'{text}") } else { text.to_string() };
    quote_if_needed(&neutral)
}

/// A number cell at full precision (shortest round-trip form, exponent for very small or
/// large magnitudes); non-finite values (never produced) become empty.
pub fn float_cell(value: f64) -> String {
    if value.is_finite() { format!("{value:?}") } else { String::new() }
}

/// A nullable number cell.
pub fn opt_float_cell(value: Option<f64>) -> String {
    value.map(float_cell).unwrap_or_default()
}

pub fn int_cell(value: usize) -> String {
    value.to_string()
}

pub fn bool_cell(value: bool) -> String {
    value.to_string()
}

pub fn opt_bool_cell(value: Option<bool>) -> String {
    value.map(bool_cell).unwrap_or_default()
}

pub fn opt_text_cell(value: Option<&str>) -> String {
    value.map(text_cell).unwrap_or_default()
}

fn quote_if_needed(cell: &str) -> String {
    if cell.contains([',', '"', '\n', '\r']) { format!("\"{}\"", cell.replace('"', "\"\"")) } else { cell.to_string() }
}

/// One CSV line (cells already formatted), ending in `\n`.
pub fn row(cells: &[String]) -> String {
    let mut line = cells.join(",");
    line.push('\n');
    line
}

/// A header line from plain column names.
pub fn header(columns: &[&str]) -> String {
    row(&columns.iter().map(|c| text_cell(c)).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells() {
        assert_eq!(text_cell("Small 3-point"), "Small 3-point");
        assert_eq!(text_cell("=HYPERLINK(\"x\")"), "\"'=HYPERLINK(\"\"x\"\")\"");
        assert_eq!(text_cell("+1"), "'+1");
        assert_eq!(text_cell("-x"), "'-x");
        assert_eq!(text_cell("@SUM"), "'@SUM");
        assert_eq!(text_cell("a,b"), "\"a,b\"");
        assert_eq!(text_cell("two\nlines"), "\"two\nlines\"");
        assert_eq!(float_cell(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(float_cell(-0.109), "-0.109");
        assert_eq!(float_cell(2.5e-7), "2.5e-7");
        assert_eq!(float_cell(2.5e-7).parse::<f64>().unwrap(), 2.5e-7);
        assert_eq!(float_cell(f64::NAN), "");
        assert_eq!(opt_float_cell(None), "");
        assert_eq!(opt_bool_cell(Some(true)), "true");
        assert_eq!(row(&["a".into(), String::new(), "1".into()]), "a,,1\n");
        assert_eq!(header(&["variant", "r"]), "variant,r\n");
    }

    #[test]
    fn floats_round_trip() {
        for v in [0.1, 1.0 / 3.0, 2.0f64.sqrt(), 1e-17, 123456789.125] {
            assert_eq!(float_cell(v).parse::<f64>().unwrap(), v);
        }
    }
}
