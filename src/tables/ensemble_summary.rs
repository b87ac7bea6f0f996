//! What a run report reads of an ensemble's `summary.json` (written by `regpipe ensemble`,
//! `ensemble::summary`, SPEC §13 and §18; its types in `formats::ensemble_summary`): the
//! member count, each conclusion's rate "supported" and, where the ensemble gives them,
//! how often it is true and detected when true (`true_rate`, `detection_rate`, ...), and
//! where the paper's numbers sit among the members (`paper_percentiles`), the paper's
//! effects among them (`paper_effects`) and which published numbers the testbed was tuned
//! to (`tuned`). Read field by
//! field so that a malformed file is refused naming the field, not just a line and column.

use serde_json::Value;

use super::eq8_readings::MemberMeans;
use super::error::TablesError;
use crate::data::table::TextTable;
use crate::formats::ensemble_summary::{EnsembleSummary, PaperEffect, PaperPercentile, Rate, VerdictSummary};

/// Parses `summary.json`'s text; `source` names the file in messages.
pub fn parse_ensemble_summary(text: &str, source: &str) -> Result<EnsembleSummary, TablesError> {
    let root: Value = serde_json::from_str(text).map_err(|e| TablesError::EnsembleSummaryJson {
        path: source.to_string(),
        line: e.line(),
        column: e.column(),
        detail: e.to_string(),
    })?;
    let reader = Reader { source };
    let members = reader.count(reader.get(&root, "", "members")?, "members")?;
    let verdicts = reader
        .array(reader.get(&root, "", "verdicts")?, "verdicts")?
        .iter()
        .enumerate()
        .map(|(i, v)| reader.verdict(v, &format!("verdicts[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    let paper_percentiles = match root.get("paper_percentiles") {
        None | Some(Value::Null) => Vec::new(),
        Some(list) => reader
            .array(list, "paper_percentiles")?
            .iter()
            .enumerate()
            .map(|(i, p)| reader.percentile(p, &format!("paper_percentiles[{i}]")))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let paper_effects = match root.get("paper_effects") {
        None | Some(Value::Null) => Vec::new(),
        Some(list) => reader
            .array(list, "paper_effects")?
            .iter()
            .enumerate()
            .map(|(i, e)| reader.effect(e, &format!("paper_effects[{i}]")))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let tuned = match root.get("tuned") {
        None | Some(Value::Null) => Vec::new(),
        Some(list) => reader.array(list, "tuned")?.iter().enumerate().map(|(i, t)| reader.text(t, &format!("tuned[{i}]"))).collect::<Result<Vec<_>, _>>()?,
    };
    // The error budget, whole: its shape is `formats::ensemble_summary::ErrorBudget`.
    let budget = match root.get("budget") {
        None | Some(Value::Null) => None,
        Some(b) => Some(serde_json::from_value(b.clone()).map_err(|e| reader.bad("budget", &format!("an error budget ({e})"), Some(b)))?),
    };
    Ok(EnsembleSummary { members, verdicts, paper_percentiles, paper_effects, tuned, budget })
}

/// Per variant, every member's Table II mean error from an ensemble's `members.csv`
/// (one row per member and variant, in member order), variants in first-row order. A
/// malformed file is refused naming its line and column.
pub fn parse_member_means(bytes: &[u8], file: &std::path::Path) -> Result<Vec<MemberMeans>, TablesError> {
    if let Some(variants) = plain_member_means(bytes) {
        return Ok(variants);
    }
    let table = TextTable::parse(file, bytes).map_err(TablesError::Data)?;
    table.require_columns(&["member", "variant", "mean_mm"]).map_err(TablesError::Data)?;
    let mut means = MeansByVariant::default();
    for row in 0..table.rows() {
        let variant = table.id("variant", row).map_err(TablesError::Data)?;
        means.push(&variant, table.finite("mean_mm", row).map_err(TablesError::Data)?);
    }
    means.finish(file)
}

/// The means of a `members.csv` as `regpipe ensemble` writes it (no quotes, `\n` line
/// ends, one field per column, every value sound), read line by line: the values
/// `TextTable` gives for it without the cost of a cell each (about 175 000 a file).
/// `None` for anything else, which `TextTable` then reads or refuses with its line.
fn plain_member_means(bytes: &[u8]) -> Option<Vec<MemberMeans>> {
    let text = crate::data::decode_utf8(bytes).ok()?;
    if bytes.iter().any(|&b| b == b'"' || b == b'\r') {
        return None;
    }
    // TextTable skips blank lines.
    let mut lines = text.split('\n').filter(|line| !line.trim().is_empty());
    let header: Vec<&str> = lines.next()?.split(',').map(str::trim).collect();
    if header.iter().enumerate().any(|(i, name)| header[..i].contains(name)) || !header.contains(&"member") {
        return None;
    }
    let (variant, mean) = (header.iter().position(|&h| h == "variant")?, header.iter().position(|&h| h == "mean_mm")?);
    let mut means = MeansByVariant::default();
    for line in lines {
        // One field per column: as many commas as the header's.
        if line.bytes().filter(|&b| b == b',').count() != header.len() - 1 {
            return None;
        }
        let field = |column: usize| line.split(',').nth(column).map(str::trim);
        let name = field(variant).filter(|name| !name.is_empty())?;
        means.push(name, field(mean)?.parse::<f64>().ok().filter(|m| m.is_finite())?);
    }
    means.finish(std::path::Path::new("")).ok()
}

/// The means gathered row by row, variants in first-row order.
#[derive(Default)]
struct MeansByVariant(Vec<MemberMeans>);

impl MeansByVariant {
    fn push(&mut self, variant: &str, mean: f64) {
        match self.0.iter_mut().find(|v| v.variant == variant) {
            Some(v) => v.mean_mm.push(mean),
            None => self.0.push(MemberMeans { variant: variant.to_string(), mean_mm: vec![mean] }),
        }
    }

    /// Every variant with one mean per member.
    fn finish(self, file: &std::path::Path) -> Result<Vec<MemberMeans>, TablesError> {
        let variants = self.0;
        if let Some(short) = variants.iter().find(|v| v.mean_mm.len() != variants[0].mean_mm.len()) {
            return Err(TablesError::EnsembleMembers {
                path: file.display().to_string(),
                detail: format!("variant `{}` has {} rows, expected one per member ({})", short.variant, short.mean_mm.len(), variants[0].mean_mm.len()),
            });
        }
        Ok(variants)
    }
}

struct Reader<'a> {
    source: &'a str,
}

impl Reader<'_> {
    fn bad(&self, field: &str, expected: &str, found: Option<&Value>) -> TablesError {
        let found = match found {
            None => "nothing (the field is missing)".to_string(),
            Some(v) => {
                let text = v.to_string();
                if text.chars().count() > 40 { format!("{}...", text.chars().take(40).collect::<String>()) } else { text }
            }
        };
        TablesError::EnsembleSummary { path: self.source.to_string(), field: field.to_string(), detail: format!("expected {expected}, found {found}") }
    }

    fn get<'v>(&self, object: &'v Value, path: &str, name: &str) -> Result<&'v Value, TablesError> {
        let field = if path.is_empty() { name.to_string() } else { format!("{path}.{name}") };
        match object.get(name) {
            Some(v) => Ok(v),
            None => Err(self.bad(&field, "a value", None)),
        }
    }

    fn array<'v>(&self, value: &'v Value, field: &str) -> Result<&'v Vec<Value>, TablesError> {
        value.as_array().ok_or_else(|| self.bad(field, "an array", Some(value)))
    }

    fn count(&self, value: &Value, field: &str) -> Result<u64, TablesError> {
        value.as_u64().ok_or_else(|| self.bad(field, "a non-negative integer", Some(value)))
    }

    fn text(&self, value: &Value, field: &str) -> Result<String, TablesError> {
        value.as_str().map(str::to_string).ok_or_else(|| self.bad(field, "a string", Some(value)))
    }

    /// A number in [0, 1].
    fn fraction(&self, value: &Value, field: &str) -> Result<f64, TablesError> {
        value.as_f64().filter(|x| (0.0..=1.0).contains(x)).ok_or_else(|| self.bad(field, "a number from 0 to 1", Some(value)))
    }

    fn verdict(&self, v: &Value, path: &str) -> Result<VerdictSummary, TablesError> {
        let number_field = format!("{path}.number");
        let number = self.count(self.get(v, path, "number")?, &number_field)?;
        let number = usize::try_from(number).ok().filter(|n| *n >= 1).ok_or_else(|| self.bad(&number_field, "a conclusion number from 1", v.get("number")))?;
        let claim = self.text(self.get(v, path, "claim")?, &format!("{path}.claim"))?;
        let supported = self.rate(self.get(v, path, "supported")?, &format!("{path}.supported"))?;
        let other = |name: &str| self.count(self.get(v, path, name)?, &format!("{path}.{name}"));
        let (contradicted, inconclusive, not_assessable) = (other("contradicted")?, other("inconclusive")?, other("not_assessable")?);
        // The truth's rates are absent from summaries written before truth was kept.
        let optional = |name: &str| match v.get(name) {
            None | Some(Value::Null) => Ok(None),
            Some(r) => self.rate(r, &format!("{path}.{name}")).map(Some),
        };
        Ok(VerdictSummary {
            number,
            claim,
            supported,
            contradicted,
            inconclusive,
            not_assessable,
            true_rate: optional("true_rate")?,
            detection_rate: optional("detection_rate")?,
            false_support_rate: optional("false_support_rate")?,
            contradicted_when_true: optional("contradicted_when_true")?,
        })
    }

    fn rate(&self, r: &Value, path: &str) -> Result<Rate, TablesError> {
        let field = |name: &str| format!("{path}.{name}");
        let count = self.count(self.get(r, path, "count")?, &field("count"))?;
        let of = self.count(self.get(r, path, "of")?, &field("of"))?;
        if count > of {
            return Err(self.bad(&field("count"), &format!("at most `of` ({of})"), r.get("count")));
        }
        let fraction = self.fraction(self.get(r, path, "fraction")?, &field("fraction"))?;
        // The page shows count / of; a fraction that says otherwise is a broken file.
        let implied = if of == 0 { 0.0 } else { count as f64 / of as f64 };
        if (fraction - implied).abs() > 1e-9 {
            return Err(self.bad(&field("fraction"), &format!("count / of = {implied}"), r.get("fraction")));
        }
        let ci_field = field("ci");
        let ci_value = self.get(r, path, "ci")?;
        let bounds = self.array(ci_value, &ci_field)?;
        let [lo, hi] = bounds.as_slice() else { return Err(self.bad(&ci_field, "two numbers [lo, hi]", Some(ci_value))) };
        let (lo, hi) = (self.fraction(lo, &format!("{ci_field}[0]"))?, self.fraction(hi, &format!("{ci_field}[1]"))?);
        if lo > hi {
            return Err(self.bad(&ci_field, "lo <= hi", Some(ci_value)));
        }
        Ok(Rate { count, of, fraction, ci: [lo, hi] })
    }

    fn percentile(&self, p: &Value, path: &str) -> Result<PaperPercentile, TablesError> {
        let field = |name: &str| format!("{path}.{name}");
        let text = |name: &str| self.text(self.get(p, path, name)?, &field(name));
        let table = text("table")?;
        let variant = match self.get(p, path, "variant")? {
            Value::Null => None,
            v => Some(self.text(v, &field("variant"))?),
        };
        let field_name = text("field")?;
        let paper_value = self.get(p, path, "paper")?;
        let paper = paper_value.as_f64().ok_or_else(|| self.bad(&field("paper"), "a number", Some(paper_value)))?;
        let fraction_at_or_below = self.fraction(self.get(p, path, "fraction_at_or_below")?, &field("fraction_at_or_below"))?;
        let typicality = self.fraction(self.get(p, path, "typicality")?, &field("typicality"))?;
        let outside = self.get(p, path, "outside_central_95")?;
        let outside_central_95 = outside.as_bool().ok_or_else(|| self.bad(&field("outside_central_95"), "true or false", Some(outside)))?;
        Ok(PaperPercentile { table, variant, field: field_name, paper, fraction_at_or_below, typicality, outside_central_95 })
    }

    fn effect(&self, e: &Value, path: &str) -> Result<PaperEffect, TablesError> {
        let field = |name: &str| format!("{path}.{name}");
        let text = |name: &str| self.text(self.get(e, path, name)?, &field(name));
        let millimetres = |name: &str| -> Result<f64, TablesError> {
            let value = self.get(e, path, name)?;
            value.as_f64().ok_or_else(|| self.bad(&field(name), "a number", Some(value)))
        };
        Ok(PaperEffect {
            a: text("a")?,
            b: text("b")?,
            paper_diff_mm: millimetres("paper_diff_mm")?,
            fraction_at_least: self.fraction(self.get(e, path, "fraction_at_least")?, &field("fraction_at_least"))?,
            median_diff_mm: millimetres("median_diff_mm")?,
            source: text("source")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"{"ensemble": "e", "members": 4, "verdicts": [
        {"number": 1, "claim": "More points.", "supported": {"count": 3, "of": 4, "fraction": 0.75, "ci": [0.19, 0.99]},
         "contradicted": 0, "inconclusive": 1, "not_assessable": 0}
    ]}"#;

    fn error(text: &str) -> String {
        parse_ensemble_summary(text, "ens/summary.json").unwrap_err().to_string()
    }

    #[test]
    fn reads_the_rates_and_no_percentiles_when_absent() {
        let s = parse_ensemble_summary(GOOD, "ens/summary.json").unwrap();
        assert_eq!(s.members, 4);
        assert_eq!(s.verdicts[0].number, 1);
        assert_eq!(s.verdicts[0].supported, Rate { count: 3, of: 4, fraction: 0.75, ci: [0.19, 0.99] });
        assert_eq!((s.verdicts[0].contradicted, s.verdicts[0].inconclusive, s.verdicts[0].not_assessable), (0, 1, 0));
        assert!(s.paper_percentiles.is_empty());
    }

    #[test]
    fn reads_the_paper_percentiles_of_spec_18() {
        let text = GOOD.trim_end().trim_end_matches('}').to_string()
            + r#", "paper_percentiles": [{"table": "table2", "variant": "large-5pt", "field": "mean_mm", "paper": 0.383,
               "fraction_at_or_below": 0.013, "typicality": 0.026, "outside_central_95": true}]}"#;
        let s = parse_ensemble_summary(&text, "x").unwrap();
        assert_eq!(
            s.paper_percentiles,
            [PaperPercentile {
                table: "table2".into(),
                variant: Some("large-5pt".into()),
                field: "mean_mm".into(),
                paper: 0.383,
                fraction_at_or_below: 0.013,
                typicality: 0.026,
                outside_central_95: true
            }]
        );
    }

    #[test]
    fn the_committed_summaries_read_as_the_writer_wrote_them() {
        use crate::formats::ensemble_summary::Summary;
        for name in ["tase2018-ensemble", "tase2018-grid"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reports").join(name).join("summary.json");
            let text = std::fs::read_to_string(&path).unwrap();
            let written: Summary = serde_json::from_str(&text).unwrap();
            let read = parse_ensemble_summary(&text, name).unwrap();
            assert_eq!(
                read,
                EnsembleSummary {
                    members: written.all.members,
                    verdicts: written.all.verdicts,
                    paper_percentiles: written.all.paper_percentiles,
                    paper_effects: written.paper_effects,
                    tuned: written.tuned,
                    budget: written.budget,
                }
            );
        }
    }

    #[test]
    fn reads_the_members_means_and_names_a_bad_row() {
        let path = std::path::Path::new("ens/members.csv");
        let text = "member,seed,variant,mean_mm\n0,1,a,0.5\n0,1,sa,0.25\n1,2,a,0.75\n1,2,sa,0.125\n";
        let means = parse_member_means(text.as_bytes(), path).unwrap();
        assert_eq!(means, [MemberMeans { variant: "a".into(), mean_mm: vec![0.5, 0.75] }, MemberMeans { variant: "sa".into(), mean_mm: vec![0.25, 0.125] }]);
        let e = parse_member_means(text.replace("0.125", "x").as_bytes(), path).unwrap_err().to_string();
        assert!(e.contains("ens/members.csv") && e.contains("line 5") && e.contains("mean_mm"), "{e}");
        let e = parse_member_means(text.replace("1,2,sa,0.125\n", "").as_bytes(), path).unwrap_err().to_string();
        assert!(e.contains("ens/members.csv") && e.contains("`sa` has 1 rows"), "{e}");
        let e = parse_member_means(b"member,variant\n0,a\n", path).unwrap_err().to_string();
        assert!(e.contains("mean_mm"), "{e}");
        // Quoted, with CRLF line ends and a blank line: the same means the plain file gives.
        let quoted = "member,\"seed\",variant,mean_mm\r\n0,1,a,0.5\r\n\r\n0,1,\"sa\",0.25\r\n1,2,a,0.75\r\n1,2,sa,0.125\r\n";
        assert_eq!(parse_member_means(quoted.as_bytes(), path).unwrap(), means);
        // A short row or an empty variant: refused with its line, as TextTable refuses it.
        let e = parse_member_means(text.replace("1,2,a,0.75", "1,2,a").as_bytes(), path).unwrap_err().to_string();
        assert!(e.contains("line 4") && e.contains("3 fields"), "{e}");
        let e = parse_member_means(text.replace("1,2,a,0.75", "1,2, ,0.75").as_bytes(), path).unwrap_err().to_string();
        assert!(e.contains("line 4") && e.contains("variant"), "{e}");
    }

    /// The committed ensemble's means, read line by line and through TextTable alike.
    #[test]
    fn the_plain_reading_of_members_csv_is_text_tables() {
        let path = std::path::Path::new("reports/tase2018-ensemble/members.csv");
        let bytes = std::fs::read(path).unwrap();
        let plain = plain_member_means(&bytes).expect("regpipe writes members.csv plain");
        let table = TextTable::parse(path, &bytes).unwrap();
        let mut means = MeansByVariant::default();
        for row in 0..table.rows() {
            means.push(&table.id("variant", row).unwrap(), table.finite("mean_mm", row).unwrap());
        }
        assert_eq!(plain, means.finish(path).unwrap());
        assert_eq!(plain.len(), 7);
    }

    #[test]
    fn a_malformed_summary_names_the_file_and_the_field() {
        let e = error("{\"members\": 4, \"verdicts\": [");
        assert!(e.contains("ens/summary.json") && e.contains("line 1"), "{e}");
        let e = error(&GOOD.replace("\"count\": 3", "\"count\": \"three\""));
        assert!(e.contains("ens/summary.json") && e.contains("`verdicts[0].supported.count`") && e.contains("\"three\""), "{e}");
        let e = error(&GOOD.replace("\"members\": 4,", ""));
        assert!(e.contains("`members`") && e.contains("missing"), "{e}");
        let e = error(&GOOD.replace("\"fraction\": 0.75", "\"fraction\": 0.5"));
        assert!(e.contains("`verdicts[0].supported.fraction`"), "{e}");
        let e = error(&GOOD.replace("\"count\": 3", "\"count\": 5"));
        assert!(e.contains("`verdicts[0].supported.count`") && e.contains("at most"), "{e}");
        let e = error(&GOOD.replace("[0.19, 0.99]", "[0.19]"));
        assert!(e.contains("`verdicts[0].supported.ci`"), "{e}");
        let e = error(&GOOD.replace("\"inconclusive\": 1", "\"inconclusive\": -1"));
        assert!(e.contains("`verdicts[0].inconclusive`"), "{e}");
        let e = error(&GOOD.replace("\"number\": 1", "\"number\": 0"));
        assert!(e.contains("`verdicts[0].number`"), "{e}");
        let with_bad_percentile = GOOD.trim_end().trim_end_matches('}').to_string() + r#", "paper_percentiles": [{"table": "table2", "variant": 3}]}"#;
        let e = error(&with_bad_percentile);
        assert!(e.contains("`paper_percentiles[0].variant`"), "{e}");
        let with_bad_effect = GOOD.trim_end().trim_end_matches('}').to_string()
            + r#", "paper_effects": [{"a": "x", "b": "y", "paper_diff_mm": 0.3, "fraction_at_least": 2, "median_diff_mm": 0.1, "source": "conclusion 1"}]}"#;
        let e = error(&with_bad_effect);
        assert!(e.contains("`paper_effects[0].fraction_at_least`"), "{e}");
    }
}
