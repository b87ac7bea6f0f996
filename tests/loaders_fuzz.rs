//! Property tests of every loader: arbitrary bytes and mutations of valid files
//! (truncation, byte flips, inserted bytes, swapped types, huge and odd numbers, duplicated
//! and deleted rows, duplicated columns, BOM, CRLF, blank lines) never panic, and give
//! either a valid result or one bad-input error (exit code 2) on one line naming the file.
//!
//! `PROPTEST_CASES=N` sets the cases per loader (default 500, so a few thousand in all).

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use regpipe::error::Error;
use regpipe::study::StudyError;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(500)
}

fn fixture(rel: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

/// One edit of a file's bytes; positions are fractions of the length, so they fit any file.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(f64),
    Flip(f64, u8),
    Insert(f64, Vec<u8>),
    /// Replaces the token (run of non-separator bytes) at a position by an odd value.
    Token(f64, &'static str),
    DuplicateLine(f64),
    DeleteLine(f64),
    /// Repeats the n-th comma-separated field on every line.
    DuplicateColumn(usize),
    Bom,
    Crlf,
    BlankLines(usize),
}

const ODD: &[&str] = &[
    "",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e309",
    "4.9e-324",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "99999999999999999999999",
    "18446744073709551616",
    "-1",
    "0x10",
    "1_000",
    "1,5",
    "\"",
    "\"\"",
    "\"a,b\"",
    "true",
    "[]",
    "{}",
    "[[x]]",
    "= 1",
    "\u{feff}",
    "\u{e9}\u{65e5}",
    "<script>",
    "=1+1",
    "\t",
    "\\",
    "'",
    "A1",
    "registration",
    "verification",
    "three-point",
    "annealing",
    "clustering",
    "\r",
    "\n",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = 0.0..1.0f64;
    prop_oneof![
        at.clone().prop_map(Mutation::Truncate),
        (at.clone(), 1..=255u8).prop_map(|(p, x)| Mutation::Flip(p, x)),
        (at.clone(), prop::collection::vec(any::<u8>(), 1..8)).prop_map(|(p, b)| Mutation::Insert(p, b)),
        (at.clone(), prop::sample::select(ODD)).prop_map(|(p, t)| Mutation::Token(p, t)),
        (at.clone(), prop::sample::select(ODD)).prop_map(|(p, t)| Mutation::Token(p, t)),
        at.clone().prop_map(Mutation::DuplicateLine),
        at.prop_map(Mutation::DeleteLine),
        (0usize..8).prop_map(Mutation::DuplicateColumn),
        Just(Mutation::Bom),
        Just(Mutation::Crlf),
        (1usize..4).prop_map(Mutation::BlankLines),
    ]
}

fn index(len: usize, at: f64) -> usize {
    ((len as f64) * at).floor().min(len as f64) as usize
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let is_sep = |b: u8| matches!(b, b',' | b'\n' | b'\r' | b' ' | b'=' | b'[' | b']' | b'"');
    match m {
        Mutation::Truncate(at) => bytes.truncate(index(bytes.len(), *at)),
        Mutation::Flip(at, x) => {
            if !bytes.is_empty() {
                let i = index(bytes.len() - 1, *at);
                bytes[i] ^= x;
            }
        }
        Mutation::Insert(at, b) => {
            let i = index(bytes.len(), *at);
            bytes.splice(i..i, b.iter().copied());
        }
        Mutation::Token(at, token) => {
            let i = index(bytes.len(), *at);
            let start = bytes[..i].iter().rposition(|&b| is_sep(b)).map_or(0, |p| p + 1);
            let end = bytes[i..].iter().position(|&b| is_sep(b)).map_or(bytes.len(), |p| i + p);
            bytes.splice(start..end, token.bytes());
        }
        Mutation::DuplicateLine(at) | Mutation::DeleteLine(at) => {
            let mut lines: Vec<Vec<u8>> = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
            let i = index(lines.len().saturating_sub(1), *at);
            if matches!(m, Mutation::DuplicateLine(_)) {
                let line = lines[i].clone();
                lines.insert(i, line);
            } else if lines.len() > 1 {
                lines.remove(i);
            }
            *bytes = lines.join(&b'\n');
        }
        Mutation::DuplicateColumn(n) => {
            let lines: Vec<Vec<u8>> = bytes
                .split(|&b| b == b'\n')
                .map(|line| {
                    let mut fields: Vec<&[u8]> = line.split(|&b| b == b',').collect();
                    if let Some(&f) = fields.get(*n) {
                        fields.insert(*n, f);
                    }
                    fields.join(&b',')
                })
                .collect();
            *bytes = lines.join(&b'\n');
        }
        Mutation::Bom => bytes.splice(0..0, *b"\xef\xbb\xbf").for_each(drop),
        Mutation::Crlf => {
            *bytes = bytes.iter().flat_map(|&b| if b == b'\n' { vec![b'\r', b'\n'] } else { vec![b] }).collect();
        }
        Mutation::BlankLines(n) => bytes.extend(std::iter::repeat_n(b'\n', *n)),
    }
}

/// A valid file with a few mutations, or (one case in eight) arbitrary bytes.
fn input(valid: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        7 => prop::collection::vec(mutation(), 0..4).prop_map(move |ms| {
            let mut bytes = valid.clone();
            for m in &ms {
                apply(&mut bytes, m);
            }
            bytes
        }),
        1 => prop::collection::vec(any::<u8>(), 0..300),
    ]
}

/// Tally of one loader's campaign.
#[derive(Default, Debug)]
struct Tally {
    accepted: usize,
    refused: usize,
}

/// A refusal must be bad input (exit 2), one line, naming the file (one of `files`: the
/// experiment file, or a dataset file it names).
fn check_refusal(error: Error, files: &[&str]) -> Result<(), TestCaseError> {
    let message = error.to_string();
    prop_assert_eq!(error.exit_code(), 2, "not bad input: {}", message);
    prop_assert!(!message.contains('\n'), "more than one line: {:?}", message);
    prop_assert!(files.iter().any(|f| message.contains(f)), "names none of {:?}: {}", files, message);
    Ok(())
}

fn campaign(name: &str, valid: Vec<u8>, load: impl Fn(&[u8]) -> Result<(), Error>, files: &[&str]) {
    let mut runner = TestRunner::new(Config { cases: cases(), failure_persistence: None, ..Config::default() });
    let tally = std::cell::RefCell::new(Tally::default());
    let result = runner.run(&input(valid), |bytes| match load(&bytes) {
        Ok(()) => {
            tally.borrow_mut().accepted += 1;
            Ok(())
        }
        Err(e) => {
            tally.borrow_mut().refused += 1;
            check_refusal(e, files)
        }
    });
    let tally = tally.into_inner();
    if let Err(e) = result {
        panic!("{name}: after {} cases: {e}", tally.accepted + tally.refused);
    }
    eprintln!("{name}: {} cases, {} accepted, {} refused with exit 2, 0 panics", tally.accepted + tally.refused, tally.accepted, tally.refused);
}

fn sites() -> Vec<regpipe::data::model::Site> {
    regpipe::data::sites::parse_sites(Path::new("sites.csv"), &fixture("tests/fixtures/mini/sites.csv"), &mut Vec::new()).unwrap()
}

#[test]
fn sites_csv() {
    campaign(
        "sites.csv",
        fixture("tests/fixtures/mini/sites.csv"),
        |b| regpipe::data::sites::parse_sites(Path::new("d/sites.csv"), b, &mut Vec::new()).map(drop).map_err(Error::from),
        &["d/sites.csv"],
    );
}

#[test]
fn seatings_csv() {
    let sites = sites();
    campaign(
        "seatings.csv",
        fixture("tests/fixtures/mini/seatings.csv"),
        |b| regpipe::data::seatings::parse_seatings(Path::new("d/seatings.csv"), b, &sites, "robot", &mut Vec::new()).map(drop).map_err(Error::from),
        &["d/seatings.csv"],
    );
}

#[test]
fn peg_trials_csv() {
    let sites = sites();
    campaign(
        "peg_trials.csv",
        fixture("tests/fixtures/mini/peg_trials.csv"),
        |b| regpipe::data::peg_trials::parse_peg_trials(Path::new("d/peg_trials.csv"), b, &sites, &mut Vec::new()).map(drop).map_err(Error::from),
        &["d/peg_trials.csv"],
    );
}

#[test]
fn dataset_toml() {
    campaign(
        "dataset.toml",
        fixture("tests/fixtures/mini/dataset.toml"),
        |b| regpipe::data::provenance::parse_provenance(Path::new("d/dataset.toml"), b).map(drop).map_err(Error::from),
        &["d/dataset.toml"],
    );
}

/// The experiment file, resolved against the mini dataset (read from disk, as `check` does).
#[test]
fn experiment_toml() {
    let dir = tempfile::tempdir().unwrap();
    common_copy(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mini"), &dir.path().join("mini"));
    let file: PathBuf = dir.path().join("mini.toml");
    campaign(
        "experiment .toml",
        fixture("tests/fixtures/mini.toml"),
        |b| {
            std::fs::write(&file, b).unwrap();
            regpipe::experiment::load_plan(&file).map(drop).map_err(Error::from)
        },
        &["mini.toml", "/mini/"],
    );
}

/// The simulator's inputs: the testbed file (read from disk) and its site file.
#[test]
fn testbed_toml() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tase2018-sites.csv"), fixture("experiments/tase2018-sites.csv")).unwrap();
    let text = String::from_utf8(fixture("experiments/tase2018-testbed.toml")).unwrap();
    let valid: String = text.lines().filter(|l| !l.starts_with("published")).map(|l| format!("{l}\n")).collect();
    let file = dir.path().join("testbed.toml");
    // A refusal names the testbed file or the site file it names, both in `dir`.
    let folder = dir.path().to_string_lossy().into_owned();
    campaign(
        "testbed .toml",
        valid.into_bytes(),
        |b| {
            std::fs::write(&file, b).unwrap();
            regpipe::simulate::Testbed::load(&file).map(drop).map_err(|e| Error::from(StudyError::from(e)))
        },
        &["testbed.toml", &folder],
    );
}

#[test]
fn testbed_sites_csv() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sites.csv");
    campaign(
        "testbed sites .csv",
        fixture("experiments/tase2018-sites.csv"),
        |b| {
            std::fs::write(&file, b).unwrap();
            regpipe::simulate::testbed::read_sites(&file, &mut Vec::new()).map(drop).map_err(|e| Error::from(StudyError::from(e)))
        },
        &["sites.csv"],
    );
}

fn common_copy(src: &Path, dst: &Path) {
    std::fs::create_dir_all(dst).unwrap();
    for entry in std::fs::read_dir(src).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dst.join(entry.file_name())).unwrap();
    }
}
