//! Reader of `paper/published.toml`: the numbers the paper prints in Tables I-III and
//! Section V. Table II's first KS p is `nan` in the file (no previous row): read as null.

use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};

use super::error::TablesError;

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Published {
    pub confidence: f64,
    pub table1: PublishedTable1,
    pub table2: PublishedTable2,
    pub table3: PublishedTable3,
    pub section5: PublishedSection5,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PublishedTable1 {
    pub order: Vec<String>,
    pub r: Vec<f64>,
    pub p: Vec<f64>,
    pub significant: Vec<bool>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PublishedTable2 {
    pub order: Vec<String>,
    #[serde(deserialize_with = "nan_as_null")]
    pub ks_p: Vec<Option<f64>>,
    pub ks_significant: Vec<bool>,
    pub mean_mm: Vec<f64>,
    pub mean_significant: Vec<bool>,
    pub variance_mm2: Vec<f64>,
    pub variance_significant: Vec<bool>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PublishedTable3 {
    pub order: Vec<String>,
    pub mean_mm: Vec<f64>,
    pub max_mm: Vec<f64>,
    pub ps: Vec<f64>,
    pub ps_significant: Vec<bool>,
    pub trials: usize,
    pub successes: Vec<usize>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PublishedSection5 {
    pub r_max_error: f64,
    pub p_max_error: f64,
    pub r_mean_error: f64,
    pub p_mean_error: f64,
}

/// `nan` (TOML has no null) and null (JSON, as this type is written back) both read as null.
fn nan_as_null<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Option<f64>>, D::Error> {
    let values = Vec::<Option<f64>>::deserialize(d)?;
    Ok(values.into_iter().map(|v| v.filter(|v| !v.is_nan())).collect())
}

impl Published {
    /// Checks what the types cannot: one value per row in every column, successes
    /// within the trials, a confidence inside (0, 1). Says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        let t1 = &self.table1;
        let t2 = &self.table2;
        let t3 = &self.table3;
        let lengths = [
            ("table1", t1.order.len(), [t1.r.len(), t1.p.len(), t1.significant.len()].to_vec()),
            (
                "table2",
                t2.order.len(),
                [t2.ks_p.len(), t2.ks_significant.len(), t2.mean_mm.len(), t2.mean_significant.len(), t2.variance_mm2.len(), t2.variance_significant.len()]
                    .to_vec(),
            ),
            ("table3", t3.order.len(), [t3.mean_mm.len(), t3.max_mm.len(), t3.ps.len(), t3.ps_significant.len(), t3.successes.len()].to_vec()),
        ];
        for (table, rows, columns) in lengths {
            if let Some(len) = columns.iter().find(|&&len| len != rows) {
                return Err(format!("[{table}] has a column of {len} values for {rows} rows in `order`, expected one value per row"));
            }
        }
        if let Some(&m) = t3.successes.iter().find(|&&m| m > t3.trials) {
            return Err(format!("[table3] successes {m} exceed trials {}, expected 0..={}", t3.trials, t3.trials));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(format!("confidence {} is outside (0, 1)", self.confidence));
        }
        Ok(())
    }
}

/// Reads and checks a published file.
pub fn read_published(path: &Path) -> Result<Published, TablesError> {
    let text = std::fs::read_to_string(path).map_err(|source| TablesError::Io { path: path.display().to_string(), source })?;
    parse_published(&text, &path.display().to_string())
}

/// Parses a published file's text; `source` names it in messages.
pub fn parse_published(text: &str, source: &str) -> Result<Published, TablesError> {
    let bad = |detail: String| TablesError::Published { path: source.to_string(), detail };
    let published: Published = toml::from_str(text).map_err(|e| bad(e.to_string().trim_end().replace('\n', " ")))?;
    published.check().map_err(bad)?;
    Ok(published)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn paper_file() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("raw-data/tase2018/published.toml")
    }

    #[test]
    fn reads_the_paper_file() {
        let p = read_published(&paper_file()).unwrap();
        assert_eq!(p.confidence, 0.95);
        assert_eq!(p.table1.order.len(), 7);
        assert_eq!(p.table2.ks_p[0], None);
        assert_eq!(p.table2.ks_p[2], Some(0.155));
        assert_eq!(p.table3.successes, [79, 105, 139, 149, 150, 160, 160]);
        assert_eq!(p.section5.r_max_error, -0.805);
    }

    #[test]
    fn round_trips_through_json_with_null_for_the_missing_ks_p() {
        let p = read_published(&paper_file()).unwrap();
        let json = serde_json::to_string(&p).unwrap();
        assert!(json.contains("\"ks_p\":[null,0.0,0.155"), "{json}");
        assert_eq!(serde_json::from_str::<Published>(&json).unwrap(), p);
    }

    #[test]
    fn rejects_bad_files() {
        let text = std::fs::read_to_string(paper_file()).unwrap();
        let unknown = text.replace("confidence = 0.95", "confidence = 0.95\ncolour = 1");
        assert!(parse_published(&unknown, "x.toml").unwrap_err().to_string().contains("colour"));
        let short = text.replace("r = [0.855, 0.687,", "r = [0.687,");
        let err = parse_published(&short, "x.toml").unwrap_err().to_string();
        assert!(err.contains("[table1]"), "{err}");
        assert!(parse_published("confidence = ", "x.toml").is_err());
        let excess = text.replace("successes = [79,", "successes = [161,");
        assert!(parse_published(&excess, "x.toml").unwrap_err().to_string().contains("exceed trials 160"));
        assert!(matches!(read_published(Path::new("/nonexistent/p.toml")), Err(TablesError::Io { .. })));
    }
}
