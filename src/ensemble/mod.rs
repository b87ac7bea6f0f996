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
//! Member 0 is studied first, alone, for the context (the probe); its study is kept as
//! its record.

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

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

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
/// (alone, without), in source order.
pub fn budget_member(ensemble: &Ensemble, spec: &MemberSpec) -> Result<Vec<BudgetRecord>, EnsembleError> {
    let runs: Vec<Vec<f64>> = (0..2 * ensemble.budget.len()).map(|run| budget_run(ensemble, spec, run)).collect::<Result<_, _>>()?;
    Ok(budget_records(runs))
}

/// Run `run` of member `spec`'s error budget: source `run / 2`, alone on when `run` is
/// even, off when it is odd. Its failure names the member and the run.
fn budget_run(ensemble: &Ensemble, spec: &MemberSpec, run: usize) -> Result<Vec<f64>, EnsembleError> {
    let (source, alone) = (&ensemble.budget[run / 2], run.is_multiple_of(2));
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
}

/// The runs of one member's budget, in run order, as one record per source.
fn budget_records(runs: Vec<Vec<f64>>) -> Vec<BudgetRecord> {
    let mut runs = runs.into_iter();
    std::iter::from_fn(|| Some(BudgetRecord { alone: runs.next()?, without: runs.next()? })).collect()
}

/// The context of `ensemble`: member 0's study says the variants and conclusions.
pub fn context(ensemble: &Ensemble) -> Result<EnsembleContext, EnsembleError> {
    Ok(probe(ensemble)?.1)
}

/// Member 0's study (the probe) and the context it makes.
fn probe(ensemble: &Ensemble) -> Result<(MemberStudy, EnsembleContext), EnsembleError> {
    let probe = study_member(ensemble, &ensemble.member(0))?;
    let context = EnsembleContext::new(ensemble, &probe);
    Ok((probe, context))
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

/// Computes `members` in parallel, handing each record to `sink` in member order.
pub fn compute_members(
    ensemble: &Ensemble,
    members: &[u64],
    jobs: Option<usize>,
    quiet: bool,
    sink: impl FnMut(MemberRecord) -> Result<(), EnsembleError>,
) -> Result<(), EnsembleError> {
    compute_members_with(ensemble, members, None, jobs, quiet, sink)
}

/// One piece of work of an ensemble: a member's study, or one run of its error budget.
#[derive(Clone, Copy)]
enum Task {
    Study { member: u64 },
    Budget { member: u64, run: usize },
}

/// What a task gives.
enum Done {
    Study(MemberRecord),
    Budget(Vec<f64>),
}

/// `compute_members`, with member 0's study already made (the probe's) when given. Every
/// member's study and each run of its budget is a task; the tasks are laid out in member
/// order and taken one after another by every worker thread (no batches, no barrier), and
/// their results are put back in that order as they come in: only a result that comes in
/// ahead of its turn waits in memory.
fn compute_members_with(
    ensemble: &Ensemble,
    members: &[u64],
    probe: Option<&MemberStudy>,
    jobs: Option<usize>,
    quiet: bool,
    mut sink: impl FnMut(MemberRecord) -> Result<(), EnsembleError>,
) -> Result<(), EnsembleError> {
    let pool = worker_pool(jobs)?;
    let bar = progress(members.len() as u64, quiet);
    let mut tasks = Vec::new();
    for &member in members {
        tasks.push(Task::Study { member });
        if member < ensemble.budget_members {
            tasks.extend((0..2 * ensemble.budget.len()).map(|run| Task::Budget { member, run }));
        }
    }
    let work = |task: Task| -> Result<Done, EnsembleError> {
        match task {
            Task::Study { member } => {
                let spec = ensemble.member(member);
                let record = match probe {
                    Some(study) if member == 0 => study.record(&spec),
                    _ => study_member(ensemble, &spec)?.record(&spec),
                };
                Ok(Done::Study(record))
            }
            Task::Budget { member, run } => Ok(Done::Budget(budget_run(ensemble, &ensemble.member(member), run)?)),
        }
    };
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let (sender, receiver) = mpsc::channel::<(usize, Result<Done, EnsembleError>)>();
    let result = pool.in_place_scope(|scope| {
        for _ in 0..pool.current_num_threads().max(1) {
            let sender = sender.clone();
            let (next, stop, tasks, work) = (&next, &stop, &tasks, &work);
            scope.spawn(move |_| {
                while !stop.load(Ordering::Relaxed) {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&task) = tasks.get(i) else { break };
                    if sender.send((i, work(task))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(sender);
        // The results in task order: a member's record is handed on with its budget.
        let result = (|| -> Result<(), EnsembleError> {
            let mut waiting = BTreeMap::new();
            let mut record: Option<MemberRecord> = None;
            let mut runs = Vec::new();
            for i in 0..tasks.len() {
                let done = match waiting.remove(&i) {
                    Some(done) => done,
                    None => loop {
                        let Ok((j, done)) = receiver.recv() else { return Ok(()) };
                        if j == i {
                            break done;
                        }
                        waiting.insert(j, done);
                    },
                };
                match done? {
                    Done::Study(next_record) => record = Some(next_record),
                    Done::Budget(means) => runs.push(means),
                }
                let member_done = !matches!(tasks.get(i + 1), Some(Task::Budget { .. }));
                if member_done && let Some(mut finished) = record.take() {
                    finished.budget = budget_records(std::mem::take(&mut runs));
                    sink(finished)?;
                    if let Some(bar) = &bar {
                        bar.inc(1);
                    }
                }
            }
            Ok(())
        })();
        stop.store(true, Ordering::Relaxed);
        result
    });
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
    let (probe, context) = probe(&ensemble)?;
    let total = ensemble.members();
    match options.shard {
        None => {
            let out = options.out.clone().unwrap_or_else(|| PathBuf::from("reports").join(&ensemble.id));
            let mut records = Vec::with_capacity(total.min(1 << 20) as usize);
            let members: Vec<u64> = (0..total).collect();
            compute_members_with(&ensemble, &members, Some(&probe), options.jobs, options.quiet, |r| {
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
            compute_members_with(&ensemble, &members, Some(&probe), options.jobs, options.quiet, |r| writer.write(&r))?;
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
