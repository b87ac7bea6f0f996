//! `regpipe ensemble` timed as a user runs it: the release binary on tase2018 ensembles of
//! 100, 300 and 1000 members (wall, all cores), the cost per member (linear in members
//! when the per-member figure stays flat), peak resident memory from `/usr/bin/time -v`
//! where it is installed (bounded by members in flight, not by count), and one member's
//! study in process, single-threaded.

mod timing;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn ensemble_file(dir: &Path, count: u64) -> PathBuf {
    let experiments = root().join("experiments");
    let path = dir.join(format!("bench-{count}.toml"));
    let text = format!(
        "[ensemble]\nid = \"bench-{count}\"\ntestbed = \"{}\"\nexperiment = \"{}\"\nseeds = {{ first = 2018, count = {count} }}\n",
        experiments.join("tase2018-testbed.toml").display(),
        experiments.join("tase2018.toml").display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn run(dir: &Path, file: &Path) -> Duration {
    let start = Instant::now();
    let status = Command::new(env!("CARGO_BIN_EXE_regpipe"))
        .args(["--quiet", "ensemble", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()])
        .current_dir(dir)
        .status()
        .unwrap();
    let elapsed = start.elapsed();
    assert!(status.success(), "regpipe ensemble {} failed", file.display());
    elapsed
}

fn median(mut xs: Vec<Duration>) -> Duration {
    xs.sort();
    xs[xs.len() / 2]
}

fn peak_rss_mb(dir: &Path, file: &Path) -> Option<f64> {
    let time: PathBuf = "/usr/bin/time".into();
    if !time.exists() {
        return None;
    }
    let out = Command::new(time)
        .arg("-v")
        .arg(env!("CARGO_BIN_EXE_regpipe"))
        .args(["--quiet", "ensemble", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()])
        .current_dir(dir)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stderr);
    text.lines().find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):").and_then(|v| v.trim().parse::<f64>().ok())).map(|kb| kb / 1024.0)
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let ensemble = regpipe::ensemble::Ensemble::load(&root().join("experiments/tase2018-ensemble.toml")).unwrap();
    let mut index = 0;
    timing::bench("one member's study (in process, 1 thread)", 1, 21, || {
        index = (index + 1) % 50;
        regpipe::ensemble::study_member(&ensemble, &ensemble.member(index)).unwrap()
    });

    let mut series = Vec::new();
    for (count, samples) in [(100u64, 5usize), (300, 3), (1000, 3)] {
        let file = ensemble_file(dir.path(), count);
        let wall = median((0..samples).map(|_| run(dir.path(), &file)).collect());
        let per_member = wall / count as u32;
        println!(
            "{:<44} median {:>12}  ({samples} runs, release binary, wall; {} per member)",
            format!("ensemble of {count} tase2018 members"),
            timing::format_duration(wall),
            timing::format_duration(per_member)
        );
        if let Some(mb) = peak_rss_mb(dir.path(), &file) {
            println!("{:<44} {:>12}", format!("ensemble of {count}, peak resident memory"), format!("{mb:.1} MB"));
        }
        series.push((count, wall));
    }
    let (base_count, base) = series[0];
    let line: Vec<String> = series
        .iter()
        .map(|(n, d)| {
            format!(
                "{n}: {} ({:.2}x time for {:.0}x members)",
                timing::format_duration(*d),
                d.as_secs_f64() / base.as_secs_f64(),
                *n as f64 / base_count as f64
            )
        })
        .collect();
    println!("scaling: {}", line.join(" | "));
}
