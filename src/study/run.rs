//! `regpipe run`: plan, lock, execute the graph (cached, parallel), write the report
//! folder atomically, and say what happened.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant, SystemTime};

use rayon::prelude::*;

use super::artifact::Artifact;
use super::error::StudyError;
use super::stamp::{self, Request, Stamp};
use super::workspace::{cache_dir, cache_dir_of, worker_pool};
use super::{compute, graph, manifest, outputs};
use crate::experiment::{ReportFormat, load_plan};
use crate::pipeline::cache::Cache;
use crate::pipeline::executor::{Status, execute};
use crate::pipeline::hash::VERSION;
use crate::pipeline::interrupt;
use crate::pipeline::lock::{RunLock, Wait};
use crate::pipeline::progress::Progress;
use crate::pipeline::staging::{Files, StagedDir};

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub force: bool,
    /// Output folder; default `reports/<id>/` under the current directory.
    pub out: Option<PathBuf>,
    pub pdf: bool,
    pub jobs: Option<usize>,
    pub quiet: bool,
    /// Fail at once (exit 2) if another run of the same experiment holds the lock.
    pub no_wait: bool,
    /// Otherwise, how long to wait for it (`None`: until it has finished).
    pub lock_wait: Option<Duration>,
}

#[derive(Debug)]
pub struct RunSummary {
    pub experiment: String,
    pub out_dir: PathBuf,
    pub nodes: usize,
    pub ran: usize,
    pub cached: usize,
    /// Cache entries that failed verification and were recomputed.
    pub recovered: Vec<(String, String)>,
    pub elapsed: Duration,
    /// Slowest computed nodes, longest first.
    pub slowest: Vec<(String, Duration)>,
    /// `Some(false)` when the paper check no longer reproduces the paper.
    pub paper_check_ok: Option<bool>,
    /// The report folder already held these very bytes: nothing was rewritten.
    pub up_to_date: bool,
}

impl RunSummary {
    pub fn line(&self) -> String {
        let slow: Vec<String> = self.slowest.iter().take(3).map(|(id, d)| format!("{id} {:.1} ms", d.as_secs_f64() * 1e3)).collect();
        format!(
            "{}: {} nodes ({} ran, {} cached) in {:.3} s -> {}{}{}",
            self.experiment,
            self.nodes,
            self.ran,
            self.cached,
            self.elapsed.as_secs_f64(),
            self.out_dir.display(),
            if self.up_to_date { " (up to date: nothing rewritten)" } else { "" },
            if slow.is_empty() { String::new() } else { format!("; slowest: {}", slow.join(", ")) }
        )
    }
}

pub fn run(experiment: &Path, options: &RunOptions) -> Result<RunSummary, StudyError> {
    let start = Instant::now();
    let started = SystemTime::now();
    // Read once here: the stamp is checked against these bytes, and a stamp is only
    // written for the plan they make.
    let experiment_bytes = std::fs::read(experiment).ok();
    if !options.force
        && let Some(bytes) = &experiment_bytes
        && let Some(summary) = run_by_stamp(experiment, bytes, options, start)?
    {
        return Ok(summary);
    }
    let plan = load_plan(experiment)?;
    let mut warnings = Vec::new();
    let mut warn = |line: String| {
        eprintln!("{line}");
        warnings.push(line);
    };
    for warning in &plan.dataset.warnings {
        warn(format!("warning: {warning}"));
    }
    for outlier in plan.outliers() {
        warn(format!("warning: {}: {}", plan.dataset.dir.display(), outlier.describe(plan.outlier_mad)));
    }
    let want_pdf = options.pdf || plan.formats.contains(&ReportFormat::Pdf);
    if want_pdf && crate::report::find_chromium().is_none() {
        return Err(StudyError::PdfWithoutChromium);
    }
    let out_dir = out_dir_of(options, &plan.id);
    let cache = Cache::new(cache_dir(&plan));
    let lock = lock(cache.dir(), &plan.id, options)?;
    cache.remove_abandoned(&lock);

    let pool = worker_pool(options.jobs)?;
    let threads = pool.current_num_threads();
    let dag = pool.install(|| graph::build(&plan))?;
    let progress = Progress::new(dag.nodes.len(), options.quiet);
    let timings = Mutex::new(Vec::new());
    let index: HashMap<&str, usize> = dag.nodes.iter().enumerate().map(|(i, n)| (n.id.as_str(), i)).collect();
    let made: Vec<OnceLock<Result<Files, StudyError>>> = dag.nodes.iter().map(|_| OnceLock::new()).collect();
    let results = pool.install(|| {
        execute(
            &dag,
            &cache,
            options.force,
            |node, inputs: &[&Artifact]| {
                let t = Instant::now();
                let out = compute::compute(node, inputs);
                if let Ok(mut list) = timings.lock() {
                    list.push((node.id.clone(), t.elapsed()));
                }
                out
            },
            &|node, status, artifact| {
                // Each result's files are made as it arrives, beside the nodes still running
                // (the sweeps' CSV and Parquet beside the report).
                let _ = made[index[node.id.as_str()]].set(outputs::files_of(artifact));
                progress.node_done(&node.id, *status == Status::Cached);
            },
        )
    });
    progress.finish();
    let results = results?;

    let artifacts: Vec<&Artifact> = results.iter().map(|o| &o.value).collect();
    let parts = made.into_iter().zip(&artifacts).map(|(part, artifact)| part.into_inner().unwrap_or_else(|| outputs::files_of(artifact)));
    let mut files = outputs::gather(parts.collect::<Result<_, _>>()?, &artifacts)?;
    let side_inputs = pool.install(|| manifest::side_inputs(&plan));
    let manifest_json = serde_json::to_vec_pretty(&manifest::manifest(&plan, &dag, &side_inputs))
        .map_err(|e| StudyError::Pipeline(crate::pipeline::PipelineError::Serialise { node: "manifest".into(), message: e.to_string() }))?;
    files.put("manifest.json", [manifest_json, b"\n".to_vec()].concat());
    let statuses: Vec<Status> = results.iter().map(|o| o.status.clone()).collect();
    // The files' hashes for the stamp are taken while the report is compared or written
    // (mostly waiting on the disk).
    let (up_to_date, hashes) = pool.install(|| rayon::join(|| write_report(&files, &out_dir, want_pdf), || hashes_of(&files)));
    let up_to_date = up_to_date?;

    for a in &artifacts {
        if let Artifact::Orientation(found) = a {
            for group in crate::registration::orientation::groups(found) {
                warn(format!("warning: {} See the box at the top of {}.", group.sentence(), out_dir.join("index.html").display()));
            }
        }
    }
    let paper_check_ok = artifacts.iter().find_map(|a| match a {
        Artifact::PaperCheck(c) => Some(c.all_ok),
        _ => None,
    });
    let mut slowest = timings.into_inner().unwrap_or_default();
    slowest.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let summary = RunSummary {
        experiment: plan.id.clone(),
        out_dir,
        nodes: dag.nodes.len(),
        ran: statuses.iter().filter(|s| **s == Status::Ran).count(),
        cached: statuses.iter().filter(|s| **s == Status::Cached).count(),
        recovered: results.iter().zip(&dag.nodes).filter_map(|(o, n)| o.recovered.clone().map(|r| (n.id.clone(), r))).collect(),
        elapsed: start.elapsed(),
        slowest,
        paper_check_ok,
        up_to_date,
    };
    let ids: Vec<&str> = dag.nodes.iter().map(|n| n.id.as_str()).collect();
    let made = Made { plan: &plan, dag: &dag, cache: &cache, side_inputs: &side_inputs, hashes: &hashes, want_pdf, warnings, paper_check_ok, started };
    match experiment_bytes.as_deref().and_then(|bytes| stamp_of(experiment, bytes, &summary.out_dir, options, &made)) {
        Some(stamp) => stamp.write(cache.dir()),
        None => Stamp::remove(cache.dir()),
    }
    write_last_run(cache.dir(), &LastRun::new(&summary, &ids, &statuses, options.force, threads));
    Ok(summary)
}

/// Puts `files` in place as the report folder `out_dir`, unless it already holds them byte
/// for byte (`true`: nothing was rewritten).
fn write_report(files: &Files, out_dir: &Path, want_pdf: bool) -> Result<bool, StudyError> {
    // The PDF is printed from index.html: with the same index.html the same report stands.
    if files.match_folder(out_dir, if want_pdf { &["report.pdf"] } else { &[] }) {
        // Nothing to write; what a killed run left beside the report still goes.
        crate::pipeline::staging::remove_abandoned(out_dir)?;
        return Ok(true);
    }
    let staged = StagedDir::begin(out_dir)?;
    staged.write_files(files)?;
    if want_pdf {
        let printed = crate::report::print_pdf(&staged.path().join("index.html"), &staged.path().join("report.pdf"));
        // Ctrl-C reaches Chromium too: report the interrupt, not Chromium's death.
        interrupt::check()?;
        printed?;
    }
    staged.commit()?;
    Ok(false)
}

/// Each file's SHA-256, by path.
fn hashes_of(files: &Files) -> Vec<(String, String)> {
    let files: Vec<(&str, &[u8])> = files.iter().collect();
    files.par_iter().map(|(path, bytes)| (path.to_string(), stamp::sha256(bytes))).collect()
}

fn out_dir_of(options: &RunOptions, id: &str) -> PathBuf {
    options.out.clone().unwrap_or_else(|| PathBuf::from("reports").join(id))
}

fn lock(cache_dir: &Path, id: &str, options: &RunOptions) -> Result<RunLock, StudyError> {
    let wait = if options.no_wait { Wait::No } else { Wait::Up(options.lock_wait) };
    Ok(RunLock::acquire(&cache_dir.join("run.lock"), wait, |holder| {
        eprintln!("waiting for another regpipe run of {id} ({holder}) to finish...");
    })?)
}

/// A run that the stamp of the last one shows up to date: nothing is loaded, computed or
/// written but `last-run.json` (and the stamp, when an output was touched but is unchanged).
/// `None` when the stamp is missing or anything differs: the run then goes the full way.
fn run_by_stamp(experiment: &Path, bytes: &[u8], options: &RunOptions, start: Instant) -> Result<Option<RunSummary>, StudyError> {
    let Some(id) = crate::data::decode_utf8(bytes).ok().and_then(stamp::experiment_id) else { return Ok(None) };
    let cache_dir = cache_dir_of(experiment, &id);
    let out_dir = out_dir_of(options, &id);
    let (Some(last), Some(request)) = (Stamp::read(&cache_dir), Request::new(experiment, &out_dir, options.pdf)) else { return Ok(None) };
    if last.request != request {
        return Ok(None);
    }
    // Under the lock, as a full run: no other run is writing the report meanwhile.
    let lock = lock(&cache_dir, &id, options)?;
    let Some(kept) = last.still_current(&request, bytes, &cache_dir) else { return Ok(None) };
    if kept.want_pdf && crate::report::find_chromium().is_none() {
        return Err(StudyError::PdfWithoutChromium);
    }
    if kept != last {
        kept.write(&cache_dir);
    }
    Cache::new(cache_dir.clone()).remove_abandoned(&lock);
    crate::pipeline::staging::remove_abandoned(&out_dir)?;
    for line in &kept.warnings {
        eprintln!("{line}");
    }
    let summary = RunSummary {
        experiment: id,
        out_dir,
        nodes: kept.nodes.len(),
        ran: 0,
        cached: kept.nodes.len(),
        recovered: Vec::new(),
        elapsed: start.elapsed(),
        slowest: Vec::new(),
        paper_check_ok: kept.paper_check_ok,
        up_to_date: true,
    };
    let ids: Vec<&str> = kept.nodes.iter().map(|(id, _)| id.as_str()).collect();
    write_last_run(&cache_dir, &LastRun::new(&summary, &ids, &vec![Status::Cached; ids.len()], false, 1));
    Ok(Some(summary))
}

/// What a full run made, for its stamp.
struct Made<'a> {
    plan: &'a crate::experiment::Plan,
    dag: &'a crate::pipeline::dag::Dag<graph::NodeInput>,
    cache: &'a Cache,
    side_inputs: &'a [manifest::SideInput],
    /// The SHA-256 of each file the run made, by path (the PDF is not among them).
    hashes: &'a [(String, String)],
    want_pdf: bool,
    warnings: Vec<String>,
    paper_check_ok: Option<bool>,
    /// When the run began, before it read any input.
    started: SystemTime,
}

/// The stamp of a full run that just left `out_dir` as `made` says. `None` (no stamp, so
/// the next run is a full one) when the run's inputs cannot all be named and hashed: the
/// experiment file changed since it was read, or the report depends on more than its
/// files (an ensemble folder without a summary, whose command names the ensemble file
/// found among the experiment's neighbours).
fn stamp_of(experiment: &Path, bytes: &[u8], out_dir: &Path, options: &RunOptions, made: &Made) -> Option<Stamp> {
    let plan = made.plan;
    let text = crate::data::decode_utf8(bytes).ok()?;
    if crate::data::sha256_hex(text.as_bytes()) != plan.file_sha256 {
        return None;
    }
    let settled = |path: &Path| stamp::Seen::settled(path, made.started);
    let mut inputs = vec![stamp::Input { path: experiment.to_path_buf(), sha256: stamp::sha256(bytes), seen: settled(experiment) }];
    inputs.extend(plan.dataset.files.iter().map(|f| stamp::Input { path: f.path.clone(), sha256: f.sha256.clone(), seen: settled(&f.path) }));
    for side in made.side_inputs {
        inputs.push(stamp::Input { path: side.path.clone(), sha256: side.sha256.clone()?, seen: settled(&side.path) });
    }
    let listings = vec![stamp::listing(&plan.dataset.dir)?];
    let nodes: Vec<(String, String)> = made.dag.nodes.iter().zip(&made.dag.keys).map(|(n, k)| (n.id.clone(), k.clone())).collect();
    let cache = nodes.iter().map(|(id, key)| stamp::written(made.cache.dir(), &made.cache.entry_name(id, key), String::new())).collect::<Option<Vec<_>>>()?;
    let mut hashes = made.hashes.to_vec();
    if made.want_pdf {
        hashes.push(("report.pdf".into(), stamp::sha256(&std::fs::read(out_dir.join("report.pdf")).ok()?)));
    }
    let mut outputs = hashes.into_iter().map(|(path, sha256)| stamp::written(out_dir, &path, sha256)).collect::<Option<Vec<_>>>()?;
    outputs.sort_by(|a, b| a.path.cmp(&b.path));
    let mut found = crate::pipeline::staging::list_folder(out_dir)?;
    found.sort();
    if found.len() != outputs.len() || found.iter().zip(&outputs).any(|(f, o)| *f != o.path) {
        return None;
    }
    Some(Stamp {
        request: Request::new(experiment, out_dir, options.pdf)?,
        want_pdf: made.want_pdf,
        inputs,
        listings,
        nodes,
        cache,
        outputs,
        warnings: made.warnings.clone(),
        paper_check_ok: made.paper_check_ok,
    })
}

/// `.regpipe-cache/<id>/last-run.json`: what the last run did and how long it took. Kept
/// beside the cache, never in the report, which must depend on the inputs alone.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct LastRun {
    pub regpipe: String,
    pub experiment: String,
    pub force: bool,
    pub threads: usize,
    pub elapsed_ms: f64,
    pub nodes: Vec<LastRunNode>,
}

#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct LastRunNode {
    pub id: String,
    /// `ran` or `cached`.
    pub status: String,
    /// Compute time; `None` for a node loaded from the cache.
    pub compute_ms: Option<f64>,
    /// Why a cache entry was refused and the node recomputed.
    pub recovered: Option<String>,
}

impl LastRun {
    fn new(summary: &RunSummary, ids: &[&str], statuses: &[Status], force: bool, threads: usize) -> LastRun {
        let ms = |d: &Duration| d.as_secs_f64() * 1e3;
        let nodes = ids
            .iter()
            .zip(statuses)
            .map(|(id, status)| LastRunNode {
                id: id.to_string(),
                status: match status {
                    Status::Ran => "ran",
                    Status::Cached => "cached",
                }
                .into(),
                compute_ms: summary.slowest.iter().find(|(n, _)| n == id).map(|(_, d)| ms(d)),
                recovered: summary.recovered.iter().find(|(n, _)| n == id).map(|(_, r)| r.clone()),
            })
            .collect();
        LastRun { regpipe: VERSION.to_string(), experiment: summary.experiment.clone(), force, threads, elapsed_ms: ms(&summary.elapsed), nodes }
    }
}

/// Best effort (the report is already in place): written aside and renamed, so a reader
/// never sees half a file.
fn write_last_run(dir: &Path, last: &LastRun) {
    let Ok(mut bytes) = serde_json::to_vec_pretty(last) else { return };
    bytes.push(b'\n');
    let tmp = dir.join(format!(".last-run.json.{}", std::process::id()));
    if std::fs::write(&tmp, &bytes).is_ok() && std::fs::rename(&tmp, dir.join("last-run.json")).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
}
