//! Tables as polars DataFrames written to bytes: Parquet (zstd, single-threaded so the
//! bytes do not depend on the thread count) and CSV with spreadsheet-safe text.

use polars::prelude::*;

pub fn parquet_bytes(frame: &mut DataFrame) -> PolarsResult<Vec<u8>> {
    let mut bytes = Vec::new();
    ParquetWriter::new(&mut bytes).with_compression(ParquetCompression::Zstd(None)).set_parallel(false).finish(frame)?;
    Ok(bytes)
}

/// Text cells a spreadsheet would evaluate (leading `=`, `+`, `-`, `@`) get a leading `'`.
fn neutral(text: &str) -> String {
    if text.starts_with(['=', '+', '-', '@']) { format!("'{text}") } else { text.to_string() }
}

/// The frame as CSV with a header, nulls empty, the `text_columns` made safe to open in a
/// spreadsheet.
pub fn csv_bytes(frame: &DataFrame, text_columns: &[&str]) -> PolarsResult<Vec<u8>> {
    let mut safe = frame.clone();
    for &name in text_columns {
        let values: Vec<Option<String>> = safe.column(name)?.str()?.iter().map(|v| v.map(neutral)).collect();
        safe.with_column(Column::new(name.into(), values))?;
    }
    let mut bytes = Vec::new();
    CsvWriter::new(&mut bytes).include_header(true).with_null_value(PlSmallStr::EMPTY).finish(&mut safe)?;
    Ok(bytes)
}
