//! Line and column of a byte offset in a text file, for messages about TOML input.

/// 1-based (line, column) of `offset` in `text`; the column counts characters.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// Position and message of a TOML deserialisation error; the message is one line.
pub fn toml_error_location(text: &str, error: &toml::de::Error) -> (usize, usize, String) {
    let (line, column) = error.span().map_or((1, 1), |span| line_column(text, span.start));
    let message = crate::suggest::with_serde_suggestion(error.message().lines().next().unwrap_or("invalid TOML").trim());
    (line, column, message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_lines_and_characters() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 9), (2, 3));
    }
}
