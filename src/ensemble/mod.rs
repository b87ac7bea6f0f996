//! Ensembles (the README, "Ensembles"): the experiment's whole study on many simulated
//! testbeds, to say how often each star of Tables I-III and each of the paper's
//! Section VI conclusions holds, rather than whether it held on one draw.
//!
//! - [`file`]: the ensemble file; members are grid points x seeds.
//! - [`member`]: one member, simulated and studied in memory by the nodes `regpipe run`
//!   computes, reduced to one record of numbers per variant.
//! - [`shard`]: `--shard K/N` folders and their merge.
//! - [`frame`] (polars), [`summary`], [`html`]: `members.parquet`, `members.csv`,
//!   `summary.json` and `index.html`, written by [`finish`] alone, so a merge of all
//!   shards gives the same bytes as the unsharded run.
//! - [`percentiles`], [`typical`]: where the paper's numbers sit among the members, per
//!   grid point, and which point makes the paper most typical.
//!
//! Members run in parallel and are written in member order: the outputs do not depend on
//! the thread count. Memory is bounded by the members in flight (a member's scored
//! seatings are dropped once its record is made; a record is a few hundred bytes).

pub mod budget;
pub mod context;
pub mod effects;
pub mod error;
pub mod file;
pub mod frame;
pub mod grid_interval;
pub mod html;
pub mod html_budget;
pub mod html_cells;
pub mod html_links;
pub mod links;
pub mod member;
pub mod percentiles;
pub mod shard;
pub mod summary;
pub mod sweeps;
pub mod typical;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

pub use context::EnsembleContext;
pub use error::EnsembleError;
pub use file::{Ensemble, MemberSpec};
pub use member::{BudgetRecord, MemberRecord, MemberStudy};
pub use shard::Shard;

use crate::formats::ensemble_summary::Summary;
use crate::pipeline::staging::StagedDir;
use crate::study::workspace::worker_pool;

#[derive(Debug, Clone, Default)]
pub struct EnsembleOptions {
    /// Output folder (default: `reports/<id>/`, or `reports/<id>-shard-K-of-N/`).
    pub out: Option<PathBuf>,
    pub shard: Option<Shard>,
    pub jobs: Option<usize>,
    pub quiet: bool,
}

/// The outputs of a finished ensemble, as bytes (what [`finish`] writes).
pub struct Outputs {
    pub members_parquet: Vec<u8>,
    pub members_csv: Vec<u8>,
    pub summary_json: Vec<u8>,
    pub index_html: String,
    pub summary: Summary,
}

/// Member `spec`'s study, its failure naming the member.
pub fn study_member(ensemble: &Ensemble, spec: &MemberSpec) -> Result<MemberStudy, EnsembleError> {
    member::study(ensemble, spec).map_err(|source| EnsembleError::Member {
        member: spec.index,
        seed: spec.seed,
        parameters: spec.parameters.iter().map(|(n, v)| format!(", {n} = {v}")).collect(),
        source: Box::new(source),
    })
}

/// Member `spec`'s error budget: for each `[[ensemble.budget]]` source, the two runs
/// (alone, without), in parallel on the pool the members run on; in source order.
pub fn budget_member(ensemble: &Ensemble, spec: &MemberSpec) -> Result<Vec<BudgetRecord>, EnsembleError> {
    let runs: Vec<(usize, bool)> = (0..ensemble.budget.len()).flat_map(|k| [(k, true), (k, false)]).collect();
    let means: Vec<Vec<f64>> = runs
        .par_iter()
        .map(|&(k, alone)| {
            let source = &ensemble.budget[k];
            member::budget_means(ensemble, spec, source, alone).map_err(|e| EnsembleError::Member {
                member: spec.index,
                seed: spec.seed,
                parameters: format!(
                    "{}, error budget: {source} {}",
                    spec.parameters.iter().map(|(n, v)| format!(", {n} = {v}")).collect::<String>(),
                    if alone { "alone" } else { "off" }
                ),
                source: Box::new(e),
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(means.chunks(2).map(|pair| BudgetRecord { alone: pair[0].clone(), without: pair[1].clone() }).collect())
}

/// The context of `ensemble`: member 0's study says the variants and conclusions.
pub fn context(ensemble: &Ensemble) -> Result<EnsembleContext, EnsembleError> {
    let published = ensemble.published.as_deref().map(crate::tables::read_published).transpose()?;
    let probe = study_member(ensemble, &ensemble.member(0))?;
    Ok(EnsembleContext::new(ensemble, &probe, published))
}

fn progress(total: u64, quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stdout().is_terminal() {
        return None;
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stdout());
    if let Ok(style) = ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} members, {per_sec}, ETA {eta}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix("ensemble");
    Some(bar)
}

/// Computes `members` in parallel, handing each record to `sink` in member order. At
/// most a few batches of members are in memory at once.
pub fn compute_members(
    ensemble: &Ensemble,
    members: &[u64],
    jobs: Option<usize>,
    quiet: bool,
    mut sink: impl FnMut(MemberRecord) -> Result<(), EnsembleError>,
) -> Result<(), EnsembleError> {
    let pool = worker_pool(jobs)?;
    let bar = progress(members.len() as u64, quiet);
    let batch = 8 * pool.current_num_threads().max(1);
    // The parallel part computes one batch; the records are handed on in order outside it.
    let result = (|| -> Result<(), EnsembleError> {
        for chunk in members.chunks(batch) {
            let records: Vec<Result<MemberRecord, EnsembleError>> = pool.install(|| {
                chunk
                    .par_iter()
                    .map(|&index| {
                        let spec = ensemble.member(index);
                        let mut record = study_member(ensemble, &spec).map(|s| s.record(&spec));
                        // The first `budget_members` members also carry their error budget.
                        if let (Ok(r), true) = (record.as_mut(), index < ensemble.budget_members) {
                            match budget_member(ensemble, &spec) {
                                Ok(budget) => r.budget = budget,
                                Err(e) => record = Err(e),
                            }
                        }
                        if let Some(bar) = &bar {
                            bar.inc(1);
                        }
                        record
                    })
                    .collect()
            });
            for record in records {
                sink(record?)?;
            }
        }
        Ok(())
    })();
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    result
}

/// Every output of the ensemble from its context and all records (member order).
pub fn outputs(context: &EnsembleContext, records: &[MemberRecord]) -> Result<Outputs, EnsembleError> {
    let mut members = frame::members_frame(context, records)?;
    let summary = Summary { sweeps: sweeps::summarize(context, records), ..summary::summarize(context, &members)? };
    let mut summary = summary::place_paper(context, records, summary);
    summary.budget = budget::summarize(context, records);
    (summary.links, summary.link_pairs) = links::summarize(context, records);
    let mut summary_json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    summary_json.push('\n');
    Ok(Outputs {
        members_parquet: frame::parquet_bytes(&mut members)?,
        members_csv: frame::csv_bytes(&members)?,
        summary_json: summary_json.into_bytes(),
        index_html: html::render(context, &summary, records),
        summary,
    })
}

/// Writes the outputs into `out` (staged, then moved into place).
pub fn finish(context: &EnsembleContext, records: &[MemberRecord], out: &Path) -> Result<Summary, EnsembleError> {
    let outputs = outputs(context, records)?;
    let staged = StagedDir::begin(out)?;
    staged.write("members.parquet", &outputs.members_parquet)?;
    staged.write("members.csv", &outputs.members_csv)?;
    staged.write("summary.json", &outputs.summary_json)?;
    staged.write("index.html", outputs.index_html.as_bytes())?;
    staged.commit()?;
    Ok(outputs.summary)
}

/// `regpipe ensemble <file>`: the whole ensemble, or with a shard its part.
pub fn run(path: &Path, options: &EnsembleOptions) -> Result<String, EnsembleError> {
    let ensemble = Ensemble::load(path)?;
    let context = context(&ensemble)?;
    let total = ensemble.members();
    match options.shard {
        None => {
            let out = options.out.clone().unwrap_or_else(|| PathBuf::from("reports").join(&ensemble.id));
            let mut records = Vec::with_capacity(total.min(1 << 20) as usize);
            let members: Vec<u64> = (0..total).collect();
            compute_members(&ensemble, &members, options.jobs, options.quiet, |r| {
                records.push(r);
                Ok(())
            })?;
            let summary = finish(&context, &records, &out)?;
            Ok(report_line(&summary, &out))
        }
        Some(shard) => {
            let out = options.out.clone().unwrap_or_else(|| PathBuf::from("reports").join(format!("{}-shard-{}-of-{}", ensemble.id, shard.k, shard.n)));
            let members: Vec<u64> = shard.members(total).collect();
            let staged = StagedDir::begin(&out)?;
            let mut writer = shard::RecordWriter::create(staged.path())?;
            compute_members(&ensemble, &members, options.jobs, options.quiet, |r| writer.write(&r))?;
            writer.finish()?;
            let header = shard::ShardHeader { format: shard::FORMAT.into(), shard, members_in_shard: members.len() as u64, context };
            staged.write(shard::SHARD_FILE, &shard::header_json(&header))?;
            staged.commit()?;
            Ok(format!(
                "{}: shard {}/{}: {} of {} members -> {} (join the shards with `regpipe ensemble merge`)\n",
                ensemble.id,
                shard.k,
                shard.n,
                members.len(),
                total,
                out.display()
            ))
        }
    }
}

/// `regpipe ensemble merge <DIR>... --out DIR`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<String, EnsembleError> {
    let (context, records) = shard::read_shards(dirs)?;
    let summary = finish(&context, &records, out)?;
    Ok(report_line(&summary, out))
}

fn report_line(summary: &Summary, out: &Path) -> String {
    let mut text = format!("{}: {} members -> {}\n", summary.ensemble, summary.all.members, out.display());
    for v in &summary.all.verdicts {
        text.push_str(&format!(
            "  conclusion {}: supported in {} of {} members ({:.1} %); contradicted {}, inconclusive {}, not assessable {}\n",
            v.number,
            v.supported.count,
            v.supported.of,
            100.0 * v.supported.fraction,
            v.contradicted,
            v.inconclusive,
            v.not_assessable
        ));
    }
    let stars: Vec<_> = summary.all.stars.iter().filter_map(|s| s.agree.as_ref()).collect();
    if !stars.is_empty() {
        let mean = stars.iter().map(|r| r.fraction).sum::<f64>() / stars.len() as f64;
        text.push_str(&format!("  paper stars: {} compared, on average reproduced by {:.1} % of members\n", stars.len(), 100.0 * mean));
    }
    text
}
