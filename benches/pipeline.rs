//! `regpipe run experiments/tase2018.toml` timed as a user runs it: the release binary,
//! cold (no cache, no report folder, `--jobs 2`), up to date (decided from the stamp of the
//! last run), fully cached without the stamp (loaded, rendered and compared byte for byte),
//! and a scaling series with twice the variants and twice the seatings. Peak resident memory
//! from `/usr/bin/time -v` where it is installed.

mod timing;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn copy_dir(src: &Path, dst: &Path) {
    std::fs::create_dir_all(dst).unwrap();
    for entry in std::fs::read_dir(src).unwrap() {
        let entry = entry.unwrap();
        let to = dst.join(entry.file_name());
        if entry.path().is_dir() {
            copy_dir(&entry.path(), &to);
        } else {
            std::fs::copy(entry.path(), to).unwrap();
        }
    }
}

/// A scratch copy of the experiment and its dataset.
fn workspace() -> tempfile::TempDir {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("experiments")).unwrap();
    std::fs::copy(root.join("experiments/tase2018.toml"), dir.path().join("experiments/tase2018.toml")).unwrap();
    copy_dir(&root.join("raw-data/tase2018"), &dir.path().join("raw-data/tase2018"));
    // The ensemble whose rates the report quotes (`[report] ensemble`).
    std::fs::create_dir_all(dir.path().join("reports/tase2018-ensemble")).unwrap();
    std::fs::copy(root.join("reports/tase2018-ensemble/summary.json"), dir.path().join("reports/tase2018-ensemble/summary.json")).unwrap();
    dir
}

fn run(dir: &Path, experiment: &str) -> Duration {
    let start = Instant::now();
    let status = Command::new(env!("CARGO_BIN_EXE_regpipe")).args(["--quiet", "--jobs", "2", "run", experiment]).current_dir(dir).status().unwrap();
    let elapsed = start.elapsed();
    assert!(status.success(), "regpipe run {experiment} failed");
    elapsed
}

fn median(mut xs: Vec<Duration>) -> Duration {
    xs.sort();
    xs[xs.len() / 2]
}

fn cold(dir: &Path, experiment: &str, samples: usize) -> Duration {
    median(
        (0..samples)
            .map(|_| {
                let _ = std::fs::remove_dir_all(dir.join("experiments/.regpipe-cache"));
                let _ = std::fs::remove_dir_all(dir.join("reports").join(Path::new(experiment).file_stem().unwrap()));
                run(dir, experiment)
            })
            .collect(),
    )
}

fn cached(dir: &Path, experiment: &str, samples: usize) -> Duration {
    run(dir, experiment);
    median((0..samples).map(|_| run(dir, experiment)).collect())
}

/// Every node cached but no stamp: the full way, the report rendered and compared.
fn cached_without_stamp(dir: &Path, experiment: &str, samples: usize) -> Duration {
    let stamp = dir.join("experiments/.regpipe-cache").join(Path::new(experiment).file_stem().unwrap()).join("stamp.json");
    run(dir, experiment);
    median(
        (0..samples)
            .map(|_| {
                let _ = std::fs::remove_file(&stamp);
                run(dir, experiment)
            })
            .collect(),
    )
}

/// The experiment with every variant twice (the copies under new ids).
fn double_variants(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("experiments/tase2018.toml")).unwrap();
    let (head, tail) = text.split_once("[annealing]").unwrap();
    let variants = &head[head.find("[[variant]]").unwrap()..];
    let copies = variants.replace("id = \"", "id = \"copy-").replace("base = \"", "base = \"copy-");
    let order = "table2_order = [\"small-3pt\", \"large-3pt\", \"sa-small-3pt\", \"sa-large-3pt\", \"clustering\", \"large-5pt\", \"sa-large-5pt\"";
    let tail = tail.replace(
        order,
        &format!("{order}, \"copy-small-3pt\", \"copy-large-3pt\", \"copy-sa-small-3pt\", \"copy-sa-large-3pt\", \"copy-clustering\", \"copy-large-5pt\", \"copy-sa-large-5pt\""),
    );
    let doubled = format!("{head}{copies}[annealing]{tail}").replace("id = \"tase2018\"", "id = \"tase2018-2v\"");
    std::fs::write(dir.join("experiments/tase2018-2v.toml"), doubled).unwrap();
    "experiments/tase2018-2v.toml".into()
}

/// The dataset with every seating twice (reps shifted past the last one).
fn double_seatings(dir: &Path) -> String {
    let data = dir.join("raw-data/tase2018");
    let doubled = dir.join("raw-data/tase2018-2s");
    copy_dir(&data, &doubled);
    let text = std::fs::read_to_string(data.join("seatings.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let extra: Vec<String> = lines[1..]
        .iter()
        .map(|l| {
            let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
            cells[2] = (cells[2].parse::<u32>().unwrap() + 100).to_string();
            cells.join(",")
        })
        .collect();
    lines.extend(extra);
    std::fs::write(doubled.join("seatings.csv"), lines.join("\n") + "\n").unwrap();
    let exp = std::fs::read_to_string(dir.join("experiments/tase2018.toml"))
        .unwrap()
        .replace("../raw-data/tase2018\"", "../raw-data/tase2018-2s\"")
        .replace("id = \"tase2018\"", "id = \"tase2018-2s\"");
    std::fs::write(dir.join("experiments/tase2018-2s.toml"), exp).unwrap();
    "experiments/tase2018-2s.toml".into()
}

fn peak_rss_kb(dir: &Path, experiment: &str) -> Option<u64> {
    let time: PathBuf = "/usr/bin/time".into();
    if !time.exists() {
        return None;
    }
    let _ = std::fs::remove_dir_all(dir.join("experiments/.regpipe-cache"));
    let out = Command::new(time).arg("-v").arg(env!("CARGO_BIN_EXE_regpipe")).args(["--quiet", "run", experiment]).current_dir(dir).output().ok()?;
    let text = String::from_utf8_lossy(&out.stderr);
    text.lines().find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):").and_then(|v| v.trim().parse().ok()))
}

fn main() {
    let samples = 9;
    let dir = workspace();
    let base = "experiments/tase2018.toml";
    let cold_1 = cold(dir.path(), base, samples);
    let cached_1 = cached(dir.path(), base, samples);
    let full_way = cached_without_stamp(dir.path(), base, samples);
    println!(
        "{:<44} median {:>12}  ({samples} runs, release binary, --jobs 2, wall)",
        "run tase2018 cold (no cache, no report)",
        timing::format_duration(cold_1)
    );
    println!("{:<44} median {:>12}  ({samples} runs)", "run tase2018 up to date (stamp)", timing::format_duration(cached_1));
    println!("{:<44} median {:>12}  ({samples} runs)", "run tase2018 fully cached, no stamp", timing::format_duration(full_way));
    if let Some(kb) = peak_rss_kb(dir.path(), base) {
        println!("{:<44} {:>12}", "run tase2018 cold, peak resident memory", format!("{:.1} MB", kb as f64 / 1024.0));
    }
    let two_variants = double_variants(dir.path());
    let cold_2v = cold(dir.path(), &two_variants, samples);
    let two_seatings = double_seatings(dir.path());
    let cold_2s = cold(dir.path(), &two_seatings, samples);
    let ratio = |d: Duration| d.as_secs_f64() / cold_1.as_secs_f64();
    println!(
        "scaling (cold, same run): 1x {} | 2x variants {} ({:.2}x) | 2x seatings {} ({:.2}x)",
        timing::format_duration(cold_1),
        timing::format_duration(cold_2v),
        ratio(cold_2v),
        timing::format_duration(cold_2s),
        ratio(cold_2s)
    );
}
