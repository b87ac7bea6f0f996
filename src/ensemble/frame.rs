//! The members as a polars DataFrame (one row per member x variant), written as
//! `members.parquet` and `members.csv`, and aggregated with polars: per grid point and
//! variant the counts of every star and of agreement with the paper, the 5/50/95 %
//! quantiles (linear interpolation, numpy's default) of mean and max error; per grid
//! point the verdict counts and how they meet each conclusion's truth. The truth columns
//! (`true_mean_mm`, `true_max_mm`, `truth_1..`) come after every earlier column, so those
//! keep their places and bytes.

use polars::prelude::*;

use super::context::EnsembleContext;
use super::error::EnsembleError;
use super::member::{Judged, MemberRecord};
use crate::tables::conclusions::Truth;

/// The star columns of the members table: (table, column).
pub const STAR_COLUMNS: [(&str, &str); 5] = [
    ("table1", "r_significant"),
    ("table2", "ks_significant"),
    ("table2", "variance_significant"),
    ("table2", "mean_significant"),
    ("table3", "ps_significant"),
];

fn table_error(context: &str) -> impl FnOnce(PolarsError) -> EnsembleError {
    EnsembleError::table(context)
}

/// One row per member x variant, members in order, variants in experiment order; with
/// `[[link]]`s, each member's link rows after its variant rows (`variant` empty, `link`
/// set, `mean_mm`/`max_mm` the in-sample figures, `true_*` the link's at the noise-free
/// touches, `loso_mean_mm` its left-out mean), and the columns `link` and `loso_mean_mm`
/// last.
pub fn members_frame(context: &EnsembleContext, records: &[MemberRecord]) -> Result<DataFrame, EnsembleError> {
    let n = records.len() * (context.variants.len() + context.links.len());
    let mut member = Vec::with_capacity(n);
    let mut seed = Vec::with_capacity(n);
    let mut parameters: Vec<Vec<f64>> = vec![Vec::with_capacity(n); context.grid.len()];
    let (mut variant, mut label, mut link) =
        (Vec::<Option<&str>>::with_capacity(n), Vec::<Option<&str>>::with_capacity(n), Vec::<Option<&str>>::with_capacity(n));
    let (mut mean, mut variance, mut max, mut r) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut r_sig, mut ks_sig, mut var_sig, mut mean_sig) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut successes, mut ps, mut ps_sig) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let mut verdicts: Vec<Vec<&'static str>> = vec![Vec::with_capacity(n); context.conclusions.len()];
    let (mut true_mean, mut true_max, mut loso_mean) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let mut truths: Vec<Vec<&'static str>> = vec![Vec::with_capacity(n); context.conclusions.len()];
    for record in records {
        let rows = context.variants.len() + record.links.len().min(context.links.len());
        for _ in 0..rows {
            member.push(record.member);
            seed.push(record.seed);
            for (column, value) in parameters.iter_mut().zip(&record.parameters) {
                column.push(*value);
            }
            for (column, verdict) in verdicts.iter_mut().zip(&record.verdicts) {
                column.push(verdict.as_str());
            }
            // A record without truths (a shard written before truth was kept) has none defined.
            for (c, column) in truths.iter_mut().enumerate() {
                column.push(record.truths.get(c).copied().unwrap_or(Truth::Undefined).as_str());
            }
        }
        for (v, row) in context.variants.iter().zip(&record.variants) {
            variant.push(Some(v.id.as_str()));
            label.push(Some(v.label.as_str()));
            link.push(None);
            mean.push(Some(row.mean_mm));
            variance.push(row.variance_mm2);
            max.push(Some(row.max_mm));
            r.push(row.r);
            r_sig.push(Some(row.r_significant));
            ks_sig.push(row.ks_significant);
            var_sig.push(row.variance_significant);
            mean_sig.push(row.mean_significant);
            successes.push(row.successes);
            ps.push(row.ps);
            ps_sig.push(row.ps_significant);
            true_mean.push(row.true_mean_mm);
            true_max.push(row.true_max_mm);
            loso_mean.push(None);
        }
        for (l, row) in context.links.iter().zip(&record.links) {
            variant.push(None);
            label.push(None);
            link.push(Some(l.id.as_str()));
            mean.push(row.in_sample_mean_mm);
            variance.push(None);
            max.push(row.in_sample_max_mm);
            r.push(None);
            r_sig.push(None);
            ks_sig.push(None);
            var_sig.push(None);
            mean_sig.push(None);
            successes.push(None);
            ps.push(None);
            ps_sig.push(None);
            true_mean.push(row.true_mean_mm);
            true_max.push(row.true_max_mm);
            loso_mean.push(row.loso_mean_mm);
        }
    }
    let height = member.len();
    let mut columns = vec![Column::new("member".into(), member), Column::new("seed".into(), seed)];
    for (g, values) in context.grid.iter().zip(parameters) {
        columns.push(Column::new(g.parameter.as_str().into(), values));
    }
    columns.extend([
        Column::new("variant".into(), variant),
        Column::new("label".into(), label),
        Column::new("mean_mm".into(), mean),
        Column::new("variance_mm2".into(), variance),
        Column::new("max_mm".into(), max),
        Column::new("r".into(), r),
        Column::new("r_significant".into(), r_sig),
        Column::new("ks_significant".into(), ks_sig),
        Column::new("variance_significant".into(), var_sig),
        Column::new("mean_significant".into(), mean_sig),
        Column::new("successes".into(), successes),
        Column::new("ps".into(), ps),
        Column::new("ps_significant".into(), ps_sig),
    ]);
    for (i, values) in verdicts.into_iter().enumerate() {
        columns.push(Column::new(format!("verdict_{}", i + 1).into(), values));
    }
    columns.push(Column::new("true_mean_mm".into(), true_mean));
    columns.push(Column::new("true_max_mm".into(), true_max));
    for (i, values) in truths.into_iter().enumerate() {
        columns.push(Column::new(format!("truth_{}", i + 1).into(), values));
    }
    if !context.links.is_empty() {
        columns.push(Column::new("link".into(), link));
        columns.push(Column::new("loso_mean_mm".into(), loso_mean));
    }
    DataFrame::new(height, columns).map_err(table_error("build the members table"))
}

/// The variant rows of the members table (every row without links).
pub fn variant_rows(frame: &DataFrame) -> Result<DataFrame, EnsembleError> {
    if frame.column("link").is_err() {
        return Ok(frame.clone());
    }
    let rows = || -> PolarsResult<DataFrame> { frame.filter(&frame.column("variant")?.is_not_null()) };
    rows().map_err(table_error("select the variant rows"))
}

pub fn parquet_bytes(frame: &mut DataFrame) -> Result<Vec<u8>, EnsembleError> {
    crate::tables::frame::parquet_bytes(frame).map_err(table_error("write members.parquet"))
}

pub fn csv_bytes(frame: &DataFrame) -> Result<Vec<u8>, EnsembleError> {
    let text: Vec<&str> = ["variant", "label", "link"].into_iter().filter(|c| frame.column(c).is_ok()).collect();
    crate::tables::frame::csv_bytes(frame, &text).map_err(table_error("write members.csv"))
}

/// The rows split by the grid's parameters (member order) and then `inner` columns, or
/// one part of all; with the aggregate's first columns: each key's value and `members`.
fn grouped(context: &EnsembleContext, frame: &DataFrame, per_grid_point: bool, inner: &[&str]) -> PolarsResult<(Vec<DataFrame>, Vec<Column>)> {
    let grid = context.grid.iter().map(|g| g.parameter.as_str()).filter(|_| per_grid_point);
    let keys: Vec<&str> = grid.chain(inner.iter().copied()).collect();
    let parts = if keys.is_empty() { vec![frame.clone()] } else { frame.partition_by_stable(keys.iter().copied(), true)? };
    let mut columns = keys.iter().map(|k| key_column(&parts, k)).collect::<PolarsResult<Vec<_>>>()?;
    columns.push(Column::new("members".into(), parts.iter().map(|p| p.height() as i64).collect::<Vec<_>>()));
    Ok((parts, columns))
}

/// The first value of `name` in each part, as a column of the aggregate.
fn key_column(parts: &[DataFrame], name: &str) -> PolarsResult<Column> {
    let mut values = Vec::with_capacity(parts.len());
    for part in parts {
        values.push(part.column(name)?.get(0)?.into_static());
    }
    Ok(Column::new(name.into(), Series::from_any_values(name.into(), &values, true)?))
}

fn true_count(column: &Column) -> PolarsResult<i64> {
    Ok(column.bool()?.sum().unwrap_or(0) as i64)
}

/// Per (grid point, variant): `members`, `<star>_count` (members with the star; an
/// untested row counts as no star), `<star>_agree` (members whose star equals the paper's),
/// and `mean_q05 .. max_q95`. Rows in member order, variants in experiment order.
pub fn by_variant(context: &EnsembleContext, frame: &DataFrame, per_grid_point: bool) -> Result<DataFrame, EnsembleError> {
    let aggregate = || -> PolarsResult<DataFrame> {
        let (parts, mut columns) = grouped(context, frame, per_grid_point, &["variant"])?;
        for (table, field) in STAR_COLUMNS {
            let (mut with, mut agree) = (Vec::with_capacity(parts.len()), Vec::with_capacity(parts.len()));
            for part in &parts {
                let label = part.column("label")?.str()?.get(0).unwrap_or_default();
                let stars = part.column(field)?;
                with.push(true_count(stars)?);
                agree.push(match context.paper_star(table, field, label) {
                    Some(paper) => stars.bool()?.iter().filter(|star| star.unwrap_or(false) == paper).count() as i64,
                    None => 0,
                });
            }
            columns.push(Column::new(format!("{field}_count").into(), with));
            columns.push(Column::new(format!("{field}_agree").into(), agree));
        }
        for column in ["mean_mm", "max_mm"] {
            let stem = column.trim_end_matches("_mm");
            for (q, name) in [(0.05, "q05"), (0.5, "q50"), (0.95, "q95")] {
                let values = parts.iter().map(|p| p.column(column)?.f64()?.quantile(q, QuantileMethod::Linear)).collect::<PolarsResult<Vec<_>>>()?;
                columns.push(Column::new(format!("{stem}_{name}").into(), values));
            }
        }
        DataFrame::new(parts.len(), columns)
    };
    aggregate().map_err(table_error("aggregate the members by variant"))
}

/// Per grid point (or overall): `members` and the counts `verdict_<k>_supported`,
/// `verdict_<k>_contradicted`, `verdict_<k>_inconclusive`, `verdict_<k>_not_assessable`;
/// then `truth_<k>_true`, `truth_<k>_false`, `truth_<k>_supported_true`,
/// `truth_<k>_supported_false` and `truth_<k>_contradicted_true`.
pub fn verdicts(context: &EnsembleContext, frame: &DataFrame, per_grid_point: bool) -> Result<DataFrame, EnsembleError> {
    let Some(first) = context.variants.first() else {
        return Err(EnsembleError::Table { context: "aggregate the verdicts".into(), message: "the experiment has no variant".into() });
    };
    let aggregate = || -> PolarsResult<DataFrame> {
        // One row per member: the verdicts repeat on every variant's row.
        let first_rows = frame.filter(&frame.column("variant")?.str()?.equal(first.id.as_str()))?;
        let (parts, mut columns) = grouped(context, &first_rows, per_grid_point, &[])?;
        for k in 1..=context.conclusions.len() {
            let verdict = format!("verdict_{k}");
            for judged in Judged::ALL {
                let name = judged.as_str();
                let counts = parts.iter().map(|p| true_count(&p.column(&verdict)?.str()?.equal(name).into_column())).collect::<PolarsResult<Vec<_>>>()?;
                columns.push(Column::new(format!("{verdict}_{}", name.replace('-', "_")).into(), counts));
            }
        }
        for k in 1..=context.conclusions.len() {
            let (verdict, truth) = (format!("verdict_{k}"), format!("truth_{k}"));
            let is = |part: &DataFrame, column: &str, value: &str| -> PolarsResult<BooleanChunked> { Ok(part.column(column)?.str()?.equal(value)) };
            let count = |mask: BooleanChunked| mask.sum().unwrap_or(0) as i64;
            let mut counted: [Vec<i64>; 5] = Default::default();
            for part in &parts {
                let (is_true, is_false) = (is(part, &truth, Truth::True.as_str())?, is(part, &truth, Truth::False.as_str())?);
                let supported = is(part, &verdict, Judged::Supported.as_str())?;
                let contradicted = is(part, &verdict, Judged::Contradicted.as_str())?;
                counted[0].push(count(is_true.clone()));
                counted[1].push(count(is_false.clone()));
                counted[2].push(count(&supported & &is_true));
                counted[3].push(count(&supported & &is_false));
                counted[4].push(count(&contradicted & &is_true));
            }
            for (name, values) in ["true", "false", "supported_true", "supported_false", "contradicted_true"].into_iter().zip(counted) {
                columns.push(Column::new(format!("{truth}_{name}").into(), values));
            }
        }
        DataFrame::new(parts.len(), columns)
    };
    aggregate().map_err(table_error("aggregate the verdicts"))
}

/// Column `name` of `frame` as i64 values (null as 0).
pub fn ints(frame: &DataFrame, name: &str) -> Result<Vec<i64>, EnsembleError> {
    let column = frame.column(name).map_err(table_error(name))?.cast(&DataType::Int64).map_err(table_error(name))?;
    Ok(column.i64().map_err(table_error(name))?.iter().map(|v| v.unwrap_or(0)).collect())
}

/// Column `name` of `frame` as f64 values (null as NaN, shown as n/a).
pub fn floats(frame: &DataFrame, name: &str) -> Result<Vec<f64>, EnsembleError> {
    let column = frame.column(name).map_err(table_error(name))?.cast(&DataType::Float64).map_err(table_error(name))?;
    Ok(column.f64().map_err(table_error(name))?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

pub fn strings(frame: &DataFrame, name: &str) -> Result<Vec<String>, EnsembleError> {
    let column = frame.column(name).map_err(table_error(name))?;
    Ok(column.str().map_err(table_error(name))?.iter().map(|v| v.unwrap_or_default().to_string()).collect())
}
