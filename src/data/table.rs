//! A CSV file read by polars into text columns, with typed, checked accessors that
//! report the file, line and column of anything that does not parse.
//!
//! Every column is read as text (no schema inference) so that the parsing and its error
//! messages are regpipe's own: polars tokenises, this module validates.
//!
//! Before polars sees a file, `records` scans it once so that every file reads the same
//! whichever editor wrote it: a UTF-8 byte-order mark is dropped, CRLF (and lone CR) line
//! ends count as LF, blank lines (trailing or not) are skipped, and RFC 4180 quoted fields
//! (`"a, b"`, `"say ""hi"""`, line breaks inside quotes) are one field. Invalid UTF-8, an
//! unterminated or stray quote, a row with more or fewer fields than the header and a
//! header naming a column twice are refused with their line.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use polars::prelude::{CsvReadOptions, DataFrame, SerReader};

use super::error::DataError;

/// A CSV table as text columns.
pub struct TextTable {
    pub file: PathBuf,
    pub header: Vec<String>,
    columns: Vec<Vec<Option<String>>>,
    rows: usize,
    /// The file line each data row starts on.
    lines: Vec<usize>,
}

impl TextTable {
    /// Reads `bytes` (the contents of `file`) as a headed, comma-separated table.
    pub fn parse(file: &Path, bytes: &[u8]) -> Result<Self, DataError> {
        let csv_error = |e: polars::prelude::PolarsError| DataError::Csv { file: file.to_path_buf(), message: first_line(&e.to_string()) };
        let text = decode_utf8(bytes).map_err(|at| DataError::InvalidUtf8 { file: file.to_path_buf(), line: at.line, column: at.column })?;
        let scanned = records(text).map_err(|(line, message)| DataError::Csv { file: file.to_path_buf(), message: format!("line {line}: {message}") })?;
        let Some(header) = scanned.first() else {
            return Err(DataError::Csv { file: file.to_path_buf(), message: "the file is empty (expected a header row)".into() });
        };
        let width = header.fields.len();
        let names: Vec<String> = header.fields.iter().map(|f| f.trim().to_string()).collect();
        for (i, name) in names.iter().enumerate() {
            if names[..i].contains(name) {
                return Err(DataError::DuplicateColumn { file: file.to_path_buf(), column: name.clone() });
            }
        }
        if let Some(ragged) = scanned.iter().find(|r| r.fields.len() != width) {
            return Err(DataError::Csv {
                file: file.to_path_buf(),
                message: format!("line {}: {} fields, expected {width} as in the header", ragged.line, ragged.fields.len()),
            });
        }
        let lines: Vec<usize> = scanned[1..].iter().map(|r| r.line).collect();
        let mut clean = String::with_capacity(text.len() + scanned.len());
        for record in &scanned {
            clean.push_str(record.raw);
            clean.push('\n');
        }
        let frame: DataFrame = CsvReadOptions::default()
            .with_has_header(true)
            .with_infer_schema_length(Some(0))
            .with_raise_if_empty(false)
            .into_reader_with_file_handle(Cursor::new(clean.into_bytes()))
            .finish()
            .map_err(csv_error)?;
        // Both scans read RFC 4180; should polars ever split rows differently, refuse the
        // file rather than name wrong lines.
        if frame.height() != lines.len() || frame.width() != width {
            return Err(DataError::Csv { file: file.to_path_buf(), message: "rows or fields that cannot be told apart (check the quoting)".into() });
        }
        let mut columns = Vec::with_capacity(width);
        for column in frame.columns() {
            let text = column.str().map_err(csv_error)?;
            columns.push(text.iter().map(|v| v.map(|s| s.trim().to_string())).collect::<Vec<_>>());
        }
        Ok(TextTable { file: file.to_path_buf(), header: names, columns, rows: frame.height(), lines })
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The file line row `row` starts on (the header is line 1).
    pub fn line(&self, row: usize) -> usize {
        self.lines.get(row).copied().unwrap_or(row + 2)
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Fails with a message naming the first of `required` that the header lacks.
    pub fn require_columns(&self, required: &[&str]) -> Result<(), DataError> {
        for name in required {
            if self.index(name).is_none() {
                return Err(DataError::MissingColumn { file: self.file.clone(), column: name.to_string(), expected: required.join(",") });
            }
        }
        Ok(())
    }

    /// Columns present in the file that no reader asked for.
    pub fn extra_columns(&self, known: &[&str]) -> Vec<String> {
        self.header.iter().filter(|h| !known.contains(&h.as_str())).cloned().collect()
    }

    pub fn has_column(&self, name: &str) -> bool {
        self.index(name).is_some()
    }

    /// The raw text of a cell; empty for a missing value.
    pub fn text(&self, column: &str, row: usize) -> &str {
        self.index(column).and_then(|c| self.columns[c].get(row)).and_then(|v| v.as_deref()).unwrap_or("")
    }

    fn bad(&self, column: &str, row: usize, expected: &str) -> DataError {
        DataError::BadValue {
            file: self.file.clone(),
            line: self.line(row),
            column: column.to_string(),
            expected: expected.to_string(),
            // A quoted cell may hold a line break: shown escaped, the message stays one line.
            found: self.text(column, row).chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect(),
        }
    }

    /// A non-empty identifier.
    pub fn id(&self, column: &str, row: usize) -> Result<String, DataError> {
        let v = self.text(column, row);
        if v.is_empty() { Err(self.bad(column, row, "a non-empty id")) } else { Ok(v.to_string()) }
    }

    /// An id that must name one of `known` (e.g. a site of sites.csv).
    pub fn site_ref(&self, column: &str, row: usize, known: &std::collections::HashSet<&str>) -> Result<String, DataError> {
        let id = self.id(column, row)?;
        if known.contains(id.as_str()) {
            Ok(id)
        } else {
            Err(DataError::UnknownReference {
                file: self.file.clone(),
                line: self.line(row),
                column: column.to_string(),
                what: "site (not in sites.csv)".into(),
                value: id,
            })
        }
    }

    /// A finite decimal number (NaN and infinities are refused).
    pub fn finite(&self, column: &str, row: usize) -> Result<f64, DataError> {
        match self.text(column, row).parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.bad(column, row, "a finite number")),
        }
    }

    /// A finite number, or `None` when the cell is empty.
    pub fn optional_finite(&self, column: &str, row: usize) -> Result<Option<f64>, DataError> {
        if self.text(column, row).is_empty() { Ok(None) } else { self.finite(column, row).map(Some) }
    }

    /// A positive integer (1, 2, ...).
    pub fn positive_int(&self, column: &str, row: usize) -> Result<u32, DataError> {
        match self.text(column, row).parse::<u32>() {
            Ok(v) if v > 0 => Ok(v),
            _ => Err(self.bad(column, row, "a positive integer")),
        }
    }

    /// `0`/`1`/`true`/`false` (case-insensitive).
    pub fn boolean(&self, column: &str, row: usize) -> Result<bool, DataError> {
        match self.text(column, row).to_ascii_lowercase().as_str() {
            "1" | "true" => Ok(true),
            "0" | "false" => Ok(false),
            _ => Err(self.bad(column, row, "0, 1, true or false")),
        }
    }
}

/// Where the first byte that is not UTF-8 is: 1-based line, and column in characters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InvalidUtf8At {
    pub line: usize,
    pub column: usize,
}

/// The text of an input file (CSV or TOML): a leading UTF-8 byte-order mark dropped,
/// anything that is not UTF-8 refused with where it is.
pub fn decode_utf8(bytes: &[u8]) -> Result<&str, InvalidUtf8At> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let good = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
        let line_start = good.rfind('\n').map_or(0, |i| i + 1);
        InvalidUtf8At { line: good.matches('\n').count() + 1, column: good[line_start..].chars().count() + 1 }
    })
}

/// One CSV record: the line it starts on, its text without the line end, its fields
/// (quotes removed, `""` unescaped).
#[derive(Debug, PartialEq)]
struct Record<'a> {
    line: usize,
    raw: &'a str,
    fields: Vec<String>,
}

/// Splits `text` into records (RFC 4180, with CRLF, LF or CR line ends); blank lines are
/// dropped. An error is `(line, message)`.
fn records(text: &str) -> Result<Vec<Record<'_>>, (usize, String)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut line = 1;
    let mut i = 0;
    while i < bytes.len() {
        let (start, start_line) = (i, line);
        let mut fields = Vec::new();
        let mut field = String::new();
        let mut at_field_start = true;
        let mut quoted_field = false;
        let end;
        loop {
            let Some(&b) = bytes.get(i) else {
                end = i;
                break;
            };
            match b {
                b'"' if at_field_start => {
                    // A quoted field: up to the closing quote, `""` is one quote.
                    let open_line = line;
                    i += 1;
                    loop {
                        match bytes.get(i) {
                            None => return Err((open_line, "a quoted field is not closed (expected a closing `\"`)".into())),
                            Some(b'"') if bytes.get(i + 1) == Some(&b'"') => {
                                field.push('"');
                                i += 2;
                            }
                            Some(b'"') => {
                                i += 1;
                                break;
                            }
                            Some(_) => {
                                let ch_len = utf8_len(bytes[i]);
                                let piece = text.get(i..i + ch_len).unwrap_or("");
                                if piece == "\n" {
                                    line += 1;
                                }
                                field.push_str(piece);
                                i += ch_len.max(1);
                            }
                        }
                    }
                    at_field_start = false;
                    quoted_field = true;
                    if !matches!(bytes.get(i), None | Some(b',' | b'\n' | b'\r')) {
                        return Err((line, "text after a closing quote (expected `,` or the end of the line)".into()));
                    }
                }
                b'"' => return Err((line, "a quote inside an unquoted field (quote the whole field and double the quote: `\"a\"\"b\"`)".into())),
                b',' => {
                    fields.push(std::mem::take(&mut field));
                    at_field_start = true;
                    quoted_field = false;
                    i += 1;
                }
                b'\n' | b'\r' => {
                    end = i;
                    i += if b == b'\r' && bytes.get(i + 1) == Some(&b'\n') { 2 } else { 1 };
                    line += 1;
                    break;
                }
                _ => {
                    let ch_len = utf8_len(b).max(1);
                    field.push_str(text.get(i..i + ch_len).unwrap_or(""));
                    at_field_start = false;
                    i += ch_len;
                }
            }
        }
        fields.push(field);
        let raw = &text[start..end];
        let blank = !quoted_field && fields.len() == 1 && fields[0].trim().is_empty();
        if !blank {
            out.push(Record { line: start_line, raw, fields });
        }
    }
    Ok(out)
}

fn utf8_len(first: u8) -> usize {
    match first {
        0xf0..=0xff => 4,
        0xe0..=0xef => 3,
        0xc0..=0xdf => 2,
        _ => 1,
    }
}

fn first_line(message: &str) -> String {
    message.lines().next().unwrap_or("").trim().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn parse(bytes: &[u8]) -> Result<TextTable, DataError> {
        TextTable::parse(Path::new("t.csv"), bytes)
    }

    fn cells(t: &TextTable) -> Vec<Vec<String>> {
        (0..t.rows()).map(|r| t.header.iter().map(|h| t.text(h, r).to_string()).collect()).collect()
    }

    #[test]
    fn bom_crlf_cr_blank_lines_and_quotes_read_the_same() {
        let plain = parse(b"site,x\nA,1\nB b,2\n").unwrap();
        for variant in [
            &b"\xef\xbb\xbfsite,x\nA,1\nB b,2\n"[..],
            b"site,x\r\nA,1\r\nB b,2\r\n",
            b"site,x\rA,1\rB b,2",
            b"site,x\nA,1\nB b,2\n\n\n  \n",
            b"site,x\r\nA,1\r\nB b,2\r\n\r\n\r\n",
            b"\"site\",\"x\"\n\"A\",\"1\"\n\"B b\",2",
        ] {
            let t = parse(variant).unwrap_or_else(|e| panic!("{:?}: {e}", String::from_utf8_lossy(variant)));
            assert_eq!((&t.header, cells(&t)), (&plain.header, cells(&plain)), "{:?}", String::from_utf8_lossy(variant));
            assert_eq!((t.line(0), t.line(1)), (2, 3));
        }
    }

    #[test]
    fn quoted_fields_keep_commas_quotes_and_line_breaks_and_lines_stay_right() {
        let t = parse(b"site,label\n\"A, a\",\"say \"\"hi\"\"\"\n\n\"B\nb\",x\nC,y\n").unwrap();
        assert_eq!(cells(&t), vec![vec!["A, a", "say \"hi\""], vec!["B\nb", "x"], vec!["C", "y"]]);
        assert_eq!((t.line(0), t.line(1), t.line(2)), (2, 4, 6));
        let t = parse("site,label\nS\u{e9}1,\u{65e5}\u{672c}\n".as_bytes()).unwrap();
        assert_eq!(cells(&t), vec![vec!["S\u{e9}1", "\u{65e5}\u{672c}"]]);
    }

    #[test]
    fn a_bad_value_holding_a_line_break_is_named_on_one_line() {
        let t = parse(b"id,x_mm\nS01,\"1\n2\"\n").unwrap();
        let message = t.finite("x_mm", 0).unwrap_err().to_string();
        assert!(message.ends_with("line 2, column `x_mm`: expected a finite number, found `1\\n2`"), "{message}");
        assert!(!message.contains('\n'));
    }

    #[test]
    fn malformed_files_are_refused_with_their_line() {
        let message = |bytes: &[u8]| parse(bytes).err().map(|e| e.to_string()).unwrap_or_default();
        assert_eq!(message(b"site,x\nA,1\n\xff,2\n"), "t.csv: line 3, column 1: not valid UTF-8 text (expected UTF-8; re-save the file as UTF-8)");
        assert!(message(b"site,x\nA\xc3\xa9,1\xc3\n").contains("line 2, column 5: not valid UTF-8"));
        assert_eq!(message(b"site,x\nA,1\nB,2,3\n"), "t.csv: not a readable CSV table: line 3: 3 fields, expected 2 as in the header");
        assert!(message(b"site,x\nA,1\nB\n").contains("line 3: 1 fields, expected 2"));
        assert!(message(b"site,x\nA,1\n\"B,2\nC,3\n").contains("line 3: a quoted field is not closed"));
        assert!(message(b"site,x\nA\"a,1\n").contains("line 2: a quote inside an unquoted field"));
        assert!(message(b"site,x\n\"A\"a,1\n").contains("line 2: text after a closing quote"));
        assert_eq!(message(b"site,x, site \nA,1,2\n"), "t.csv: line 1 (header): column `site` appears more than once (expected each column once)");
        assert!(message(b"").contains("the file is empty"));
        assert!(message(b"\xef\xbb\xbf\r\n\n").contains("the file is empty"));
    }

    #[test]
    fn decode_drops_one_bom_and_locates_bad_bytes() {
        assert_eq!(decode_utf8(b"\xef\xbb\xbfa = 1"), Ok("a = 1"));
        assert_eq!(decode_utf8(b"a\nbc\xfe"), Err(InvalidUtf8At { line: 2, column: 3 }));
        assert_eq!(decode_utf8(b"\xef\xbb"), Err(InvalidUtf8At { line: 1, column: 1 }));
    }

    fn field() -> impl Strategy<Value = String> {
        prop::string::string_regex("[a-zA-Z0-9 ,\"\n\u{e9}\u{65e5}.+-]{0,6}").unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Any table written with quoting where needed, any line ends, a BOM or not and
        /// trailing blank lines reads back to the same trimmed cells on the right lines.
        #[test]
        fn written_tables_read_back(
            rows in prop::collection::vec(prop::collection::vec(field(), 3), 0..6),
            crlf in any::<bool>(),
            bom in any::<bool>(),
            quote_all in any::<bool>(),
            trailing in 0usize..3,
        ) {
            let end = if crlf { "\r\n" } else { "\n" };
            let quote = |f: &str| if quote_all || f.contains([',', '"', '\n']) || f.trim().is_empty() { format!("\"{}\"", f.replace('"', "\"\"")) } else { f.to_string() };
            let mut text = String::from(if bom { "\u{feff}" } else { "" });
            text.push_str(&format!("a,b,c{end}"));
            let mut lines = Vec::new();
            let mut line = 2;
            for row in &rows {
                lines.push(line);
                line += row.iter().map(|f| f.matches('\n').count()).sum::<usize>() + 1;
                text.push_str(&row.iter().map(|f| quote(f)).collect::<Vec<_>>().join(","));
                text.push_str(end);
            }
            text.push_str(&end.repeat(trailing));
            let t = parse(text.as_bytes()).map_err(|e| TestCaseError::fail(format!("{e}\n{text:?}")))?;
            let expected: Vec<Vec<String>> = rows.iter().map(|r| r.iter().map(|f| f.trim().to_string()).collect()).collect();
            prop_assert_eq!(cells(&t), expected);
            prop_assert_eq!((0..t.rows()).map(|r| t.line(r)).collect::<Vec<_>>(), lines);
        }
    }
}
