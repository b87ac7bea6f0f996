//! `regpipe run`: plan, lock, execute the graph (cached, parallel), write the report
//! folder atomically, and say what happened.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::artifact::Artifact;
use super::error::StudyError;
use super::workspace::{cache_dir, worker_pool};
use super::{compute, graph, manifest, outputs};
use crate::experiment::{ReportFormat, load_plan};
use crate::pipeline::cache::Cache;
use crate::pipeline::executor::{Status, execute};
use crate::pipeline::hash::VERSION;
use crate::pipeline::interrupt;
use crate::pipeline::lock::{RunLock, Wait};
use crate::pipeline::progress::Progress;
use crate::pipeline::staging::StagedDir;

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
    let plan = load_plan(experiment)?;
    for warning in &plan.dataset.warnings {
        eprintln!("warning: {warning}");
    }
    for outlier in &plan.outliers {
        eprintln!("warning: {}: {}", plan.dataset.dir.display(), outlier.describe(plan.outlier_mad));
    }
    let want_pdf = options.pdf || plan.formats.contains(&ReportFormat::Pdf);
    if want_pdf && crate::report::find_chromium().is_none() {
        return Err(StudyError::PdfWithoutChromium);
    }
    let out_dir = options.out.clone().unwrap_or_else(|| PathBuf::from("reports").join(&plan.id));
    let cache = Cache::new(cache_dir(&plan));
    let wait = if options.no_wait { Wait::No } else { Wait::Up(options.lock_wait) };
    let lock = RunLock::acquire(&cache.dir().join("run.lock"), wait, |holder| {
        eprintln!("waiting for another regpipe run of {} ({holder}) to finish...", plan.id);
    })?;
    cache.remove_abandoned(&lock);

    let dag = graph::build(&plan)?;
    let progress = Progress::new(dag.nodes.len(), options.quiet);
    let timings = Mutex::new(Vec::new());
    let pool = worker_pool(options.jobs)?;
    let threads = pool.current_num_threads();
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
            &|node, status| progress.node_done(&node.id, *status == Status::Cached),
        )
    });
    progress.finish();
    let results = results?;

    let artifacts: Vec<&Artifact> = results.iter().map(|o| &o.value).collect();
    let mut files = outputs::files(&artifacts)?;
    let manifest_json = serde_json::to_vec_pretty(&manifest::manifest(&plan, &dag))
        .map_err(|e| StudyError::Pipeline(crate::pipeline::PipelineError::Serialise { node: "manifest".into(), message: e.to_string() }))?;
    files.put("manifest.json", [manifest_json, b"\n".to_vec()].concat());
    let statuses: Vec<Status> = results.iter().map(|o| o.status.clone()).collect();
    // The PDF is printed from index.html: with the same index.html the same report stands.
    let up_to_date = files.match_folder(&out_dir, if want_pdf { &["report.pdf"] } else { &[] });
    if up_to_date {
        // Nothing to write; what a killed run left beside the report still goes.
        crate::pipeline::staging::remove_abandoned(&out_dir)?;
    } else {
        let staged = StagedDir::begin(&out_dir)?;
        staged.write_files(&files)?;
        if want_pdf {
            let printed = crate::report::print_pdf(&staged.path().join("index.html"), &staged.path().join("report.pdf"));
            // Ctrl-C reaches Chromium too: report the interrupt, not Chromium's death.
            interrupt::check()?;
            printed?;
        }
        staged.commit()?;
    }

    for a in &artifacts {
        if let Artifact::Orientation(found) = a {
            for group in crate::registration::orientation::groups(found) {
                eprintln!("warning: {} See the box at the top of {}.", group.sentence(), out_dir.join("index.html").display());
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
    write_last_run(cache.dir(), &LastRun::new(&summary, &ids, &statuses, options.force, threads));
    Ok(summary)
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
