//! `summary.json` (its types in `formats::ensemble_summary`): for every star of Tables
//! I-III the fraction of members with it and the fraction agreeing with the paper; for
//! every conclusion the fraction "supported" and the counts of the other verdicts, and
//! beside them how often it is true and how often the verdict detects it when it is; for
//! every variant the 5/50/95 % quantiles of mean and max error; the same per grid point.
//! Each fraction comes with its two-sided Clopper-Pearson interval at the experiment's
//! confidence level. Where the paper's numbers sit among the members (SPEC §18) is added
//! from the members' rows by [`place_paper`], with the paper's effects among them
//! (`ensemble::effects`).

use polars::prelude::DataFrame;

use super::context::EnsembleContext;
use super::effects;
use super::error::EnsembleError;
use super::frame::{self, STAR_COLUMNS};
use super::grid_interval;
use super::member::MemberRecord;
use super::percentiles;
use super::typical::{self, PointPlace};
use crate::formats::ensemble_summary::{
    GridPoint, JointBootstrap, ParameterValue, Point, Quantiles, Rate, StarSummary, Summary, VariantSummary, VerdictSummary,
};
use crate::stats::clopper_pearson::clopper_pearson_interval;

/// `count` members of `of` (negative counts as none), with the interval at `confidence`.
pub fn rate(count: i64, of: i64, confidence: f64) -> Rate {
    let (count, of) = (count.max(0) as u64, of.max(0) as u64);
    let ci = clopper_pearson_interval(of as usize, count as usize, confidence).unwrap_or([0.0, 1.0]);
    Rate { count, of, fraction: if of == 0 { 0.0 } else { count as f64 / of as f64 }, ci }
}

/// Is `variant` the first row of Table II (tested against nothing: no stars)?
fn untested(context: &EnsembleContext, table: &str, variant: &str) -> bool {
    table == "table2" && context.table2_order.first().map(String::as_str) == Some(variant)
}

/// Rows `rows` (one per variant, experiment order) of a `by_variant` frame.
fn point(
    context: &EnsembleContext,
    variants: &DataFrame,
    rows: std::ops::Range<usize>,
    verdicts: &DataFrame,
    verdict_row: usize,
) -> Result<Point, EnsembleError> {
    let ids = frame::strings(variants, "variant")?;
    let members = frame::ints(variants, "members")?;
    let conf = context.confidence;
    let mut stars = Vec::new();
    // Without peg trials no member has a Table III: its stars are not there to count.
    for (table, field) in STAR_COLUMNS.into_iter().filter(|(table, _)| context.peg_trials || *table != "table3") {
        let with = frame::ints(variants, &format!("{field}_count"))?;
        let agree = frame::ints(variants, &format!("{field}_agree"))?;
        for i in rows.clone() {
            let id = &ids[i];
            if untested(context, table, id) {
                continue;
            }
            let label = context.label(id).to_string();
            let paper = context.paper_star(table, field, &label);
            stars.push(StarSummary {
                table: table.into(),
                field: field.into(),
                variant: id.clone(),
                with_star: rate(with[i], members[i], conf),
                agree: paper.map(|_| rate(agree[i], members[i], conf)),
                label,
                paper,
            });
        }
    }
    let quantile = |name: &str| frame::floats(variants, name);
    let (m05, m50, m95) = (quantile("mean_q05")?, quantile("mean_q50")?, quantile("mean_q95")?);
    let (x05, x50, x95) = (quantile("max_q05")?, quantile("max_q50")?, quantile("max_q95")?);
    let variant_rows = rows
        .clone()
        .map(|i| {
            let label = context.label(&ids[i]).to_string();
            let (paper_mean_mm, paper_max_mm) = context.paper_errors(&label);
            VariantSummary {
                variant: ids[i].clone(),
                label,
                mean_mm: Quantiles { q05: m05[i], q50: m50[i], q95: m95[i] },
                max_mm: Quantiles { q05: x05[i], q50: x50[i], q95: x95[i] },
                paper_mean_mm,
                paper_max_mm,
            }
        })
        .collect();
    let verdict_members = frame::ints(verdicts, "members")?[verdict_row];
    let mut verdict_rows = Vec::new();
    for c in &context.conclusions {
        let counted = |verdict: &str| -> Result<i64, EnsembleError> { Ok(frame::ints(verdicts, &format!("verdict_{}_{verdict}", c.number))?[verdict_row]) };
        let supported = counted("supported")?;
        let truth = |name: &str| -> Result<i64, EnsembleError> { Ok(frame::ints(verdicts, &format!("truth_{}_{name}", c.number))?[verdict_row]) };
        let (is_true, is_false) = (truth("true")?, truth("false")?);
        // A rate of no members says nothing: left out rather than shown as 0 of 0.
        let among = |count: i64, of: i64| (of > 0).then(|| rate(count, of, conf));
        verdict_rows.push(VerdictSummary {
            number: c.number,
            claim: c.claim.clone(),
            supported: rate(supported, verdict_members, conf),
            contradicted: counted("contradicted")?.max(0) as u64,
            inconclusive: counted("inconclusive")?.max(0) as u64,
            not_assessable: counted("not_assessable")?.max(0) as u64,
            true_rate: among(is_true, is_true + is_false),
            detection_rate: among(truth("supported_true")?, is_true),
            false_support_rate: among(truth("supported_false")?, is_false),
            contradicted_when_true: among(truth("contradicted_true")?, is_true),
        });
    }
    Ok(Point {
        members: verdict_members.max(0) as u64,
        stars,
        verdicts: verdict_rows,
        variants: variant_rows,
        paper_percentiles: Vec::new(),
        joint_typicality: None,
        paper_percentiles_without: Vec::new(),
    })
}

pub fn summarize(context: &EnsembleContext, members: &DataFrame) -> Result<Summary, EnsembleError> {
    let n = context.variants.len();
    let members = &frame::variant_rows(members)?;
    let overall = frame::by_variant(context, members, false)?;
    let overall_verdicts = frame::verdicts(context, members, false)?;
    let all = point(context, &overall, 0..n, &overall_verdicts, 0)?;
    let mut grid_points = Vec::new();
    if !context.grid.is_empty() {
        let per_point = frame::by_variant(context, members, true)?;
        let per_point_verdicts = frame::verdicts(context, members, true)?;
        let values: Vec<Vec<f64>> = context.grid.iter().map(|g| frame::floats(&per_point_verdicts, &g.parameter)).collect::<Result<_, _>>()?;
        for k in 0..per_point_verdicts.height() {
            grid_points.push(GridPoint {
                parameters: context.grid.iter().zip(&values).map(|(g, v)| ParameterValue { parameter: g.parameter.clone(), value: v[k] }).collect(),
                point: point(context, &per_point, k * n..(k + 1) * n, &per_point_verdicts, k)?,
                joint_typicality_ci: None,
                not_distinguishable_from_best: None,
            });
        }
    }
    Ok(Summary {
        ensemble: context.id.clone(),
        title: context.title.clone(),
        regpipe_version: context.regpipe_version.clone(),
        seeds: context.seeds,
        grid: context.grid.clone(),
        confidence: context.confidence,
        all,
        grid_points,
        sweeps: Vec::new(),
        paper_percentiles_skipped: Vec::new(),
        grid_typicality: None,
        sensitivity: Vec::new(),
        paper_effects: Vec::new(),
        tuned: context.tuned.clone(),
        budget: None,
        links: Vec::new(),
        link_pairs: Vec::new(),
    })
}

/// Adds where the paper sits: over every member, per grid point (members `k * count ..
/// (k + 1) * count` are point k, as `grid_points` lists them), the grid's most typical
/// point and the parameters' effects.
pub fn place_paper(context: &EnsembleContext, records: &[MemberRecord], mut summary: Summary) -> Summary {
    let (numbers, mut skipped) = percentiles::paper_numbers(context);
    let numbers = percentiles::comparable(context, numbers, records, &mut skipped);
    let place = |point: &mut Point, members: &[&MemberRecord], joint: bool| {
        point.paper_percentiles = percentiles::percentiles(&numbers, members);
        point.paper_percentiles_without = percentiles::without_values(&numbers, members);
        let (paper, means) = percentiles::table2_means(&numbers, members);
        point.joint_typicality = if joint { percentiles::joint_typicality(&paper, &means) } else { None };
    };
    let all: Vec<&MemberRecord> = records.iter().collect();
    place(&mut summary.all, &all, true);
    summary.paper_percentiles_skipped = skipped;
    summary.paper_effects = effects::paper_effects(context, records);
    if summary.grid_points.is_empty() {
        return summary;
    }
    let per_point = context.seeds.count.max(1);
    let joint = typical::too_many_parameters(context.grid.len()).is_none();
    for (k, g) in summary.grid_points.iter_mut().enumerate() {
        let members: Vec<&MemberRecord> = records.iter().filter(|r| r.member / per_point == k as u64).collect();
        place(&mut g.point, &members, joint);
    }
    let group =
        |three_point: bool| -> Vec<String> { context.variants.iter().filter(|v| (v.method == "three-point") == three_point).map(|v| v.id.clone()).collect() };
    let places: Vec<PointPlace> = summary
        .grid_points
        .iter()
        .map(|g| PointPlace { parameters: &g.parameters, percentiles: &g.point.paper_percentiles, joint_typicality: g.point.joint_typicality })
        .collect();
    let mut grid = typical::grid_typicality(&places, group(true), group(false));
    // Monte Carlo intervals of each point's joint typicality, the same seeds resampled at
    // every point.
    if joint {
        let draws = grid_interval::resamples(per_point as usize);
        for (k, g) in summary.grid_points.iter_mut().enumerate() {
            let members: Vec<&MemberRecord> = records.iter().filter(|r| r.member / per_point == k as u64).collect();
            g.joint_typicality_ci = g.point.joint_typicality.and_then(|_| grid_interval::interval(&numbers, &members, &draws, context.confidence));
        }
        grid.bootstrap = Some(JointBootstrap {
            resamples: grid_interval::RESAMPLES,
            confidence: context.confidence,
            seed: grid_interval::SEED,
            stream: grid_interval::STREAM.to_string(),
            common_seeds: true,
        });
        if let Some(best) = grid.most_typical_point.and_then(|b| summary.grid_points[b].joint_typicality_ci.map(|ci| (b, ci))) {
            for (k, g) in summary.grid_points.iter_mut().enumerate() {
                if k == best.0 {
                    continue;
                }
                g.not_distinguishable_from_best = g.joint_typicality_ci.map(|ci| grid_interval::overlap(ci, best.1));
                if g.not_distinguishable_from_best == Some(true) {
                    grid.not_distinguishable_from_best.push(k);
                }
            }
        }
    }
    let values: Vec<Vec<f64>> = summary.grid_points.iter().map(|g| g.parameters.iter().map(|p| p.value).collect()).collect();
    let medians: Vec<Vec<f64>> = summary.grid_points.iter().map(|g| g.point.variants.iter().map(|v| v.mean_mm.q50).collect()).collect();
    let variants: Vec<(String, String)> = summary.all.variants.iter().map(|v| (v.variant.clone(), v.label.clone())).collect();
    summary.sensitivity = typical::sensitivity(&context.grid, &values, &medians, &variants);
    summary.grid_typicality = Some(grid);
    summary
}
