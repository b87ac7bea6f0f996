//! The ensemble file (the README, "Ensembles"): which testbed is simulated afresh for every
//! member, which experiment runs on each member's dataset, the seeds and an optional grid
//! over testbed parameters. Unknown keys are errors; every problem names the file, line,
//! column and field.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;

use super::error::EnsembleError;
use crate::data::sha256_hex;
use crate::experiment::{ExperimentSource, read_experiment};
use crate::formats::ensemble_summary::{Seeds, Vary};
use crate::pipeline::hash::KeyHasher;
use crate::simulate::{Testbed, parameter, parameter_names, set_parameter};
use crate::source_location::{line_column, toml_error_location};
use crate::tables::{Published, read_published};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    ensemble: RawEnsemble,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnsemble {
    id: Spanned<String>,
    title: Option<String>,
    testbed: Spanned<String>,
    experiment: Spanned<String>,
    seeds: Spanned<RawSeeds>,
    #[serde(default)]
    vary: Vec<RawVary>,
    /// Caps each member's sweeps (fits per size).
    sweep_max_subsets: Option<Spanned<i64>>,
    /// The published quantities the testbed was tuned to (`table.field`).
    #[serde(default)]
    tuned: Vec<Spanned<String>>,
    /// The testbed's error sources whose share of the error is measured.
    #[serde(default)]
    budget: Vec<RawBudget>,
    /// How many members (the first) the budget re-runs.
    budget_members: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBudget {
    source: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSeeds {
    first: Spanned<i64>,
    count: Spanned<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVary {
    parameter: Spanned<String>,
    values: Spanned<Vec<f64>>,
}

/// A checked ensemble file.
#[derive(Debug, Clone)]
pub struct Ensemble {
    pub file: PathBuf,
    pub id: String,
    pub title: String,
    /// The testbed and experiment as the file names them (relative to the file).
    pub testbed_ref: String,
    pub experiment_ref: String,
    pub testbed: Testbed,
    pub experiment: PathBuf,
    /// The experiment, and the testbed's peg experiment, read and parsed once for all
    /// members.
    pub sources: Sources,
    pub seeds: Seeds,
    /// In file order; the first varies slowest.
    pub grid: Vec<Vary>,
    /// The paper's numbers named by the experiment, when it names them.
    pub published: Option<PathBuf>,
    /// Hash of every input file and the regpipe version: shards merge only when equal.
    pub fingerprint: String,
    /// Each member's sweeps fit at most this many subsets per size (seeded per member).
    pub sweep_max_subsets: usize,
    /// The published quantities the testbed was tuned to make typical (`table.field`).
    pub tuned: Vec<String>,
    /// `[[ensemble.budget]]`: the error sources (testbed parameters, file order) whose
    /// share of each variant's error the first `budget_members` members measure.
    pub budget: Vec<String>,
    /// At most the ensemble's member count.
    pub budget_members: u64,
}

/// The published quantities a testbed can be tuned to (`[ensemble] tuned`).
pub const TUNABLE: [&str; 8] =
    ["table1.r", "table2.mean_mm", "table2.variance_mm2", "table3.max_mm", "table3.successes", "table3.ps", "section5.r_max_error", "section5.r_mean_error"];

/// `[ensemble] budget_members` when not given.
pub const DEFAULT_BUDGET_MEMBERS: u64 = 200;

/// `[ensemble] sweep_max_subsets` when not given.
pub const DEFAULT_SWEEP_MAX_SUBSETS: usize = 50;

#[derive(Debug, Clone)]
pub struct Sources {
    pub experiment: Arc<ExperimentSource>,
    /// The experiment whose fits place the testbed's pegs: `experiment` itself (the same
    /// `Arc`) when it is that file.
    pub peg: Option<Arc<ExperimentSource>>,
    /// The paper's numbers the experiment names.
    pub published: Option<Arc<Published>>,
}

/// Which member: its index, seed and parameter values (in grid order).
#[derive(Debug, Clone, PartialEq)]
pub struct MemberSpec {
    pub index: u64,
    pub seed: u64,
    pub parameters: Vec<(String, f64)>,
}

impl Ensemble {
    pub fn load(path: &Path) -> Result<Ensemble, EnsembleError> {
        let text = match std::fs::read(path) {
            Ok(bytes) => crate::data::decode_utf8(&bytes)
                .map_err(|at| EnsembleError::Toml { file: path.to_path_buf(), line: at.line, column: at.column, message: "expected UTF-8 text".into() })?
                .to_string(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(EnsembleError::MissingFile { path: path.to_path_buf() });
            }
            Err(source) => {
                return Err(EnsembleError::Read { path: path.to_path_buf(), source });
            }
        };
        Ensemble::parse(&text, path)
    }

    /// Checks ensemble text that was read from `path` (other files are relative to it).
    pub fn parse(text: &str, path: &Path) -> Result<Ensemble, EnsembleError> {
        let raw: RawFile = toml::from_str(text).map_err(|e| {
            let (line, column, message) = toml_error_location(text, &e);
            EnsembleError::Toml { file: path.to_path_buf(), line, column, message }
        })?;
        let at = Locator { path, text };
        let e = raw.ensemble;
        let id = e.id.get_ref().clone();
        if id.is_empty() || id.starts_with('.') || !id.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')) {
            return Err(at.invalid(e.id.span(), "ensemble.id", "expected a non-empty folder name of letters, digits, '-', '_' or '.'"));
        }
        let testbed_path = at.relative(e.testbed.get_ref());
        if !testbed_path.is_file() {
            return Err(at.invalid(e.testbed.span(), "ensemble.testbed", format!("testbed file {} not found", testbed_path.display())));
        }
        let experiment = at.relative(e.experiment.get_ref());
        if !experiment.is_file() {
            return Err(at.invalid(e.experiment.span(), "ensemble.experiment", format!("experiment file {} not found", experiment.display())));
        }
        let testbed = Testbed::load(&testbed_path)?;

        let seeds = e.seeds.get_ref();
        let first = *seeds.first.get_ref();
        if first < 0 {
            return Err(at.invalid(seeds.first.span(), "ensemble.seeds.first", format!("{first}: expected a whole number >= 0")));
        }
        let count = *seeds.count.get_ref();
        if count < 1 {
            return Err(at.invalid(seeds.count.span(), "ensemble.seeds.count", format!("{count}: expected a whole number >= 1")));
        }
        let seeds = Seeds { first: first as u64, count: count as u64 };
        if seeds.first.checked_add(seeds.count - 1).is_none() {
            return Err(at.invalid(e.seeds.span(), "ensemble.seeds", "expected first + count - 1 to fit in 64 bits"));
        }

        let mut grid: Vec<Vary> = Vec::new();
        // The parameters this testbed has (the peg ones only with a [peg] table).
        let known: Vec<&str> = parameter_names().into_iter().filter(|n| parameter(&testbed, n).is_ok()).collect();
        for (i, v) in e.vary.iter().enumerate() {
            let field = format!("ensemble.vary[{i}].parameter");
            let name = v.parameter.get_ref();
            if !known.contains(&name.as_str()) {
                let problem = if parameter_names().contains(&name.as_str()) {
                    format!("testbed parameter `{name}` is not in {} (it has no [peg] table)", testbed.path.display())
                } else {
                    format!("unknown testbed parameter `{name}`")
                };
                return Err(at.invalid(
                    v.parameter.span(),
                    &field,
                    format!("{problem}, expected one of {}{}", known.join(", "), crate::suggest::did_you_mean(name, known.iter().copied())),
                ));
            }
            if grid.iter().any(|g| &g.parameter == name) {
                return Err(at.invalid(v.parameter.span(), &field, format!("`{name}` is varied twice, expected each parameter once")));
            }
            let values = v.values.get_ref();
            let values_field = format!("ensemble.vary[{i}].values");
            if values.is_empty() {
                return Err(at.invalid(v.values.span(), &values_field, "an empty grid: expected at least one value"));
            }
            for (k, value) in values.iter().enumerate() {
                // A repeated value would be two grid points with the same parameters.
                if values[..k].contains(value) {
                    return Err(at.invalid(v.values.span(), &values_field, format!("{value} is listed twice, expected each value once")));
                }
                let mut probe = testbed.clone();
                if let Err(problem) = set_parameter(&mut probe, name, *value) {
                    return Err(at.invalid(v.values.span(), &values_field, problem.to_string()));
                }
            }
            grid.push(Vary { parameter: name.clone(), values: values.clone() });
        }
        let points: u64 = grid.iter().try_fold(1u64, |n, g| n.checked_mul(g.values.len() as u64)).unwrap_or(u64::MAX);
        if points.checked_mul(seeds.count).is_none() {
            return Err(at.invalid(e.seeds.span(), "ensemble.seeds.count", "expected grid points x seeds to fit in 64 bits"));
        }

        let sweep_max_subsets = match &e.sweep_max_subsets {
            None => DEFAULT_SWEEP_MAX_SUBSETS,
            Some(m) if *m.get_ref() > 0 && *m.get_ref() <= u32::MAX as i64 => *m.get_ref() as usize,
            Some(m) => return Err(at.invalid(m.span(), "ensemble.sweep_max_subsets", format!("{}: expected a positive whole number", m.get_ref()))),
        };
        let mut tuned = Vec::new();
        for name in &e.tuned {
            if !TUNABLE.contains(&name.get_ref().as_str()) {
                return Err(at.invalid(name.span(), "ensemble.tuned", format!("“{}”: expected one of {}", name.get_ref(), TUNABLE.join(", "))));
            }
            tuned.push(name.get_ref().clone());
        }
        let sources_known = crate::simulate::error_sources();
        let mut budget: Vec<String> = Vec::new();
        for (i, b) in e.budget.iter().enumerate() {
            let field = format!("ensemble.budget[{i}].source");
            let name = b.source.get_ref();
            if !sources_known.contains(&name.as_str()) {
                return Err(at.invalid(
                    b.source.span(),
                    &field,
                    format!(
                        "`{name}` is not an error source of the testbed, expected one of {}{}",
                        sources_known.join(", "),
                        crate::suggest::did_you_mean(name, sources_known.iter().copied())
                    ),
                ));
            }
            if budget.contains(name) {
                return Err(at.invalid(b.source.span(), &field, format!("`{name}` is listed twice, expected each source once")));
            }
            budget.push(name.clone());
        }
        let budget_members = match &e.budget_members {
            None => DEFAULT_BUDGET_MEMBERS,
            Some(m) if *m.get_ref() > 0 => *m.get_ref() as u64,
            Some(m) => return Err(at.invalid(m.span(), "ensemble.budget_members", format!("{}: expected a positive whole number", m.get_ref()))),
        };
        let experiment_source = Arc::new(read_experiment(&experiment)?);
        let published = experiment_source.published();
        let peg = testbed.peg.as_ref().map(|peg| read_experiment(&peg.experiment)).transpose()?;
        let sources = Sources {
            // One source when the pegs are placed by the experiment's own fits: a member
            // then resolves it once (`member::simulate_member`).
            peg: peg.map(|peg| if peg.same_as(&experiment_source) { Arc::clone(&experiment_source) } else { Arc::new(peg) }),
            experiment: experiment_source,
            published: published.as_deref().map(read_published).transpose()?.map(Arc::new),
        };
        let mut ensemble = Ensemble {
            file: path.to_path_buf(),
            id,
            title: e.title.clone().unwrap_or_else(|| format!("Ensemble {}", e.id.get_ref())),
            testbed_ref: e.testbed.get_ref().clone(),
            experiment_ref: e.experiment.get_ref().clone(),
            testbed,
            experiment,
            sources,
            seeds,
            grid,
            published,
            fingerprint: String::new(),
            sweep_max_subsets,
            tuned,
            budget,
            budget_members: 0,
        };
        ensemble.budget_members = if ensemble.budget.is_empty() { 0 } else { budget_members.min(ensemble.members()) };
        ensemble.fingerprint = ensemble.hash_inputs(text)?;
        Ok(ensemble)
    }

    /// The budget's sources, with their sizes in member 0's testbed.
    pub fn budget_sources(&self) -> Vec<crate::formats::ensemble_summary::BudgetSource> {
        let mut first = self.testbed.clone();
        for (name, value) in &self.member(0).parameters {
            // Checked when the file was read.
            let _ = set_parameter(&mut first, name, *value);
        }
        self.budget
            .iter()
            .map(|source| crate::formats::ensemble_summary::BudgetSource {
                source: source.clone(),
                name: crate::simulate::source_name(source),
                size: parameter(&first, source).unwrap_or(f64::NAN),
            })
            .collect()
    }

    /// Grid points x seeds.
    pub fn members(&self) -> u64 {
        self.grid.iter().map(|g| g.values.len() as u64).product::<u64>() * self.seeds.count
    }

    /// Member `index`: grid point `index / count` (the last varied parameter fastest), seed
    /// `first + index % count`.
    pub fn member(&self, index: u64) -> MemberSpec {
        let mut point = index / self.seeds.count;
        let mut parameters = Vec::with_capacity(self.grid.len());
        for g in self.grid.iter().rev() {
            let n = g.values.len() as u64;
            parameters.push((g.parameter.clone(), g.values[(point % n) as usize]));
            point /= n;
        }
        parameters.reverse();
        MemberSpec { index, seed: self.seeds.first + index % self.seeds.count, parameters }
    }

    /// The ensemble file, the testbed and its site file, the experiment (and the one the
    /// testbed's peg trials are fitted with), the paper's numbers, and the version.
    fn hash_inputs(&self, text: &str) -> Result<String, EnsembleError> {
        let mut h = KeyHasher::new();
        h.text("regpipe", crate::pipeline::hash::VERSION);
        h.text("ensemble", &sha256_hex(text.as_bytes()));
        let mut files = vec![self.testbed.path.clone(), self.testbed.sites_path.clone(), self.experiment.clone()];
        files.extend(self.testbed.peg.as_ref().map(|p| p.experiment.clone()));
        files.extend(self.published.clone());
        for file in files {
            let bytes = std::fs::read(&file).map_err(|source| EnsembleError::Read { path: file.clone(), source })?;
            h.text("file", &sha256_hex(&bytes));
        }
        Ok(h.finish())
    }
}

struct Locator<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Locator<'_> {
    fn invalid(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> EnsembleError {
        let (line, column) = line_column(self.text, span.start);
        EnsembleError::Invalid { file: self.path.to_path_buf(), line, column, field: field.to_string(), message: message.into() }
    }

    fn relative(&self, p: &str) -> PathBuf {
        self.path.parent().unwrap_or(Path::new(".")).join(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn experiments() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments")
    }

    const HEAD: &str = "[ensemble]\nid = \"t\"\ntestbed = \"tase2018-testbed.toml\"\nexperiment = \"tase2018.toml\"\n";

    fn parse(body: &str) -> Result<Ensemble, String> {
        Ensemble::parse(body, &experiments().join("probe.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn members_are_grid_points_times_seeds_with_the_last_parameter_fastest() {
        let e = parse(&format!(
            "{HEAD}seeds = {{ first = 10, count = 2 }}\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = [0.5, 0.9]\n[[ensemble.vary]]\nparameter = \"errors.seating_mm\"\nvalues = [0.05, 0.08, 0.1]\n"
        ))
        .unwrap();
        assert_eq!(e.members(), 12);
        let m = e.member(7);
        assert_eq!(m.seed, 11);
        assert_eq!(m.parameters, vec![("errors.bow_mm".to_string(), 0.9), ("errors.seating_mm".to_string(), 0.05)]);
        let m = e.member(4);
        assert_eq!((m.seed, m.parameters[0].1, m.parameters[1].1), (10, 0.5, 0.1));
    }

    #[test]
    fn bad_files_name_the_line_and_field() {
        let zero = parse(&format!("{HEAD}seeds = {{ first = 1, count = 0 }}\n")).unwrap_err();
        assert!(zero.contains("line 5") && zero.contains("`ensemble.seeds.count`: 0: expected a whole number >= 1"), "{zero}");
        let unknown =
            parse(&format!("{HEAD}seeds = {{ first = 1, count = 3 }}\n[[ensemble.vary]]\nparameter = \"errors.nope\"\nvalues = [1.0]\n")).unwrap_err();
        assert!(unknown.contains("line 7") && unknown.contains("unknown testbed parameter `errors.nope`, expected one of"), "{unknown}");
        let empty = parse(&format!("{HEAD}seeds = {{ first = 1, count = 3 }}\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = []\n")).unwrap_err();
        assert!(empty.contains("`ensemble.vary[0].values`: an empty grid"), "{empty}");
        let negative =
            parse(&format!("{HEAD}seeds = {{ first = 1, count = 3 }}\n[[ensemble.vary]]\nparameter = \"errors.bow_mm\"\nvalues = [-1.0]\n")).unwrap_err();
        assert!(negative.contains("`ensemble.vary[0].values`") && negative.contains("-1"), "{negative}");
        let key = parse(&format!("{HEAD}seeds = {{ first = 1, count = 3 }}\nextra = 1\n")).unwrap_err();
        assert!(key.contains("line 6") && key.contains("unknown field `extra`"), "{key}");
        let missing = parse("[ensemble]\nid = \"t\"\ntestbed = \"nope.toml\"\nexperiment = \"tase2018.toml\"\nseeds = { first = 1, count = 1 }\n").unwrap_err();
        assert!(missing.contains("line 3") && missing.contains("testbed file") && missing.contains("nope.toml not found"), "{missing}");
    }

    #[test]
    fn the_fingerprint_follows_the_file() {
        let a = parse(&format!("{HEAD}seeds = {{ first = 1, count = 3 }}\n")).unwrap();
        let again = parse(&format!("{HEAD}seeds = {{ first = 1, count = 3 }}\n")).unwrap();
        let b = parse(&format!("{HEAD}seeds = {{ first = 1, count = 4 }}\n")).unwrap();
        assert_eq!(a.fingerprint, again.fingerprint);
        assert_ne!(a.fingerprint, b.fingerprint);
    }
}
