//! From the experiment file as written to a checked `Plan`: paths resolved against the
//! file's folder, defaults filled in, every cross-reference checked (`docs/formats.md`, `docs/outputs.md`).

use std::collections::{HashMap, HashSet};
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::error::ExperimentError;
use super::plan::{
    EnsembleFolder, ExcludedSeating, LinkMethod, LinkPlan, LinkSweepPlan, MethodPlan, Plan, ReportFormat, Reps, Selection, SweepPlan, VariantPlan,
};
use super::schema::{ExperimentFile, LinkSection, RepsSpec, SelectionSection, SweepSection, VariantSection};
use crate::data::model::Seating;
use crate::data::{Dataset, sha256_hex};
use crate::source_location::{line_column, toml_error_location};
use crate::suggest::did_you_mean;

use crate::geometry::has_wide_triangle;
use crate::registration::export::FrameNames;
use crate::registration::orientation::BoardUp;
use crate::registration::parameters::CostSites;
use crate::registration::scale::{DEFAULT_SCALE_TOLERANCE, ScaleMismatch, training_scale};
use crate::registration::{AnnealingParameters, ClusteringParameters, CombinatorialParameters, DEFAULT_MIN_ALTITUDE_MM, RotationMean, SweepMethod};

/// Fits per size of a `[[sweep]]` when `max_subsets` is not given.
pub const DEFAULT_SWEEP_MAX_SUBSETS: usize = 2000;

/// Site-bootstrap resamples when `[uncertainty] resamples` is not given.
pub const DEFAULT_BOOTSTRAP_RESAMPLES: usize = 2000;
/// `[statistics] outlier_mad` when the file does not set it (SPEC §21).
pub const DEFAULT_OUTLIER_MAD: f64 = 5.0;

/// `[statistics] min_effect_mm` when the file does not set it.
pub const DEFAULT_MIN_EFFECT_MM: f64 = 0.05;

const METHODS: &str = "three-point, combinatorial, annealing, clustering, least-squares or residual-field";
const METHOD_NAMES: [&str; 6] = ["three-point", "combinatorial", "annealing", "clustering", "least-squares", "residual-field"];

/// The sites with a seating in the training selection, in site-file order: what
/// `cost_sites = "training"` reads.
fn trained_sites(dataset: &Dataset, registration: &Selection) -> Vec<String> {
    let trained = registration.sites_in(&dataset.seatings);
    dataset.sites.iter().filter(|site| trained.contains(site.id.as_str())).map(|site| site.id.clone()).collect()
}

/// The robot a refinement without `robot` takes: its base chain's first explicit one.
fn inherited_robot(file: &ExperimentFile, dataset: &Dataset, ids: &HashMap<&str, usize>, mut i: usize) -> Option<u16> {
    for _ in 0..file.variants.len() {
        let v = &file.variants[i];
        if let Some(robot) = &v.robot {
            return dataset.robot_index(robot.get_ref());
        }
        i = *ids.get(v.base.as_ref()?.get_ref().as_str())?;
    }
    None
}

/// An experiment id names its output folder: letters, digits, '-', '_' or '.', not
/// starting with '.'.
pub fn valid_experiment_id(id: &str) -> bool {
    !id.is_empty() && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.') && !id.starts_with('.')
}

/// How a plan may be resolved other than as written: the simulator resolves an
/// experiment against seatings it has just produced, before any peg trial exists.
#[derive(Debug, Clone, Default)]
pub struct PlanOptions {
    /// Read the dataset from here instead of the folder the file names.
    pub dataset_dir: Option<PathBuf>,
    /// Ignore `[validation] trials` and `published`: only the seatings are there yet.
    pub seatings_only: bool,
    /// Resolve against this dataset, already in memory, instead of reading a folder.
    pub dataset: Option<Dataset>,
    /// Keep training sets that fail the unit check in `Plan::scale_mismatches` instead of
    /// refusing the first (`export --accept-scale`).
    pub accept_scale: bool,
}

/// Reads, parses and resolves the experiment file at `path`.
pub fn load_plan(path: &Path) -> Result<Plan, ExperimentError> {
    load_plan_with(path, PlanOptions::default())
}

pub fn load_plan_with(path: &Path, options: PlanOptions) -> Result<Plan, ExperimentError> {
    read_experiment(path)?.resolve(options)
}

/// An experiment file read and parsed once, to be resolved against any number of datasets
/// (an ensemble's members).
#[derive(Debug, Clone)]
pub struct ExperimentSource {
    path: PathBuf,
    text: String,
    file: ExperimentFile,
}

/// Reads and parses the experiment file at `path`.
pub fn read_experiment(path: &Path) -> Result<ExperimentSource, ExperimentError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(ExperimentError::MissingFile { path: path.to_path_buf() });
        }
        Err(source) => return Err(ExperimentError::Io { path: path.to_path_buf(), source }),
    };
    // A byte-order mark is dropped; spans below are in the text without it.
    let text = crate::data::decode_utf8(&bytes)
        .map_err(|at| ExperimentError::Toml {
            file: path.to_path_buf(),
            line: at.line,
            column: at.column,
            message: "not valid UTF-8 text (expected UTF-8; re-save the file as UTF-8)".into(),
        })?
        .to_string();
    let file: ExperimentFile = toml::from_str(&text).map_err(|e| {
        let (line, column, message) = toml_error_location(&text, &e);
        ExperimentError::Toml { file: path.to_path_buf(), line, column, message }
    })?;
    Ok(ExperimentSource { path: path.to_path_buf(), text, file })
}

impl ExperimentSource {
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether `other` resolves as this one does: the same file with the same text.
    pub fn same_as(&self, other: &ExperimentSource) -> bool {
        self.path == other.path && self.text == other.text
    }

    /// The check resolving makes of a dataset's peg trials, for trials added to `plan`'s
    /// dataset after it was resolved: each names one of the plan's variants.
    pub fn check_peg_trials(&self, plan: &Plan) -> Result<(), ExperimentError> {
        self.resolver(&PlanOptions::default()).check_peg_trials(&plan.dataset, &plan.variants)
    }

    /// The plan against `options`; a dataset given there becomes the plan's (less what
    /// the experiment excludes), not a copy of it.
    pub fn resolve(&self, mut options: PlanOptions) -> Result<Plan, ExperimentError> {
        let dataset = options.dataset.take();
        self.resolver(&options).resolve(self.file.clone(), dataset)
    }

    /// The `published` file the experiment names, relative to its folder (checked when it
    /// is resolved).
    pub fn published(&self) -> Option<PathBuf> {
        self.file.experiment.published.as_ref().map(|p| self.resolver(&PlanOptions::default()).relative(p.get_ref()))
    }

    fn resolver<'a>(&'a self, options: &'a PlanOptions) -> Resolver<'a> {
        Resolver { path: &self.path, text: &self.text, options }
    }
}

struct Resolver<'a> {
    path: &'a Path,
    text: &'a str,
    options: &'a PlanOptions,
}

/// What every `[[sweep]]` resolves against.
#[derive(Clone, Copy)]
struct SweepContext<'a> {
    file: &'a ExperimentFile,
    dataset: &'a Dataset,
    registration: &'a Selection,
    evaluation: &'a Selection,
    scale_tolerance: f64,
}

impl Resolver<'_> {
    fn invalid(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> ExperimentError {
        let (line, column) = line_column(self.text, span.start);
        ExperimentError::Invalid { file: self.path.to_path_buf(), line, column, field: field.to_string(), message: message.into() }
    }

    fn relative(&self, p: &str) -> PathBuf {
        normalize(&self.path.parent().unwrap_or(Path::new(".")).join(p))
    }

    fn resolve(&self, file: ExperimentFile, dataset: Option<Dataset>) -> Result<Plan, ExperimentError> {
        let e = &file.experiment;
        let id = e.id.get_ref().clone();
        if !valid_experiment_id(&id) {
            return Err(self.invalid(e.id.span(), "experiment.id", "expected a non-empty folder name of letters, digits, '-', '_' or '.'"));
        }
        let confidence = *e.confidence.get_ref();
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(self.invalid(e.confidence.span(), "experiment.confidence", "expected a number strictly between 0 and 1"));
        }
        let trials = file.validation.trials.as_ref().map(|t| t.get_ref().as_str()).filter(|_| !self.options.seatings_only);
        let dataset = match dataset {
            Some(dataset) => dataset,
            None => {
                let dataset_dir = self.options.dataset_dir.clone().unwrap_or_else(|| self.relative(e.dataset.get_ref()));
                if !dataset_dir.is_dir() {
                    return Err(self.invalid(e.dataset.span(), "experiment.dataset", format!("dataset folder {} not found", dataset_dir.display())));
                }
                Dataset::load(&dataset_dir, trials)?
            }
        };
        let (dataset, excluded) = self.exclude(&file, dataset)?;
        let published = match e.published.as_ref().filter(|_| !self.options.seatings_only) {
            Some(p) => {
                let path = self.relative(p.get_ref());
                if !path.is_file() {
                    return Err(self.invalid(p.span(), "experiment.published", format!("file {} not found", path.display())));
                }
                Some(path)
            }
            None => None,
        };

        let registration = self.selection(&file.registration, &|key| format!("registration.{key}"))?;
        let evaluation = self.selection(&file.evaluation, &|key| format!("evaluation.{key}"))?;
        self.known_phase(&dataset, &file.registration, "registration.phase")?;
        self.known_phase(&dataset, &file.evaluation, "evaluation.phase")?;
        if !dataset.seatings.iter().any(|s| evaluation.selects(s)) {
            return Err(self.invalid(
                file.evaluation.phase.span(),
                "evaluation.phase",
                format!(
                    "no seating in {} has phase `{}` and reps {}",
                    dataset.dir.join("seatings.csv").display(),
                    evaluation.phase,
                    evaluation.reps.describe()
                ),
            ));
        }

        let variants = self.variants(&file, &dataset, &registration)?;
        // Before anything fits or judges a triangle: seatings in another unit than the
        // sites make every later message misleading (a "collinear" triangle, a far pose).
        let scale_tolerance = self.scale_tolerance(&file)?;
        let mut scale_mismatches = self.variant_scales(&dataset, &registration, &variants, scale_tolerance)?;
        let table2_order = self.table2_order(&file, &variants)?;
        self.check_peg_trials(&dataset, &variants)?;
        let formats = self.formats(&file)?;
        let bootstrap_resamples = self.positive(file.uncertainty.resamples.as_ref(), "uncertainty.resamples", DEFAULT_BOOTSTRAP_RESAMPLES as i64)? as usize;
        let min_effect_mm = self.positive_f64(file.statistics.min_effect_mm.as_ref(), "statistics.min_effect_mm", DEFAULT_MIN_EFFECT_MM)?;
        let outlier_mad = self.positive_f64(file.statistics.outlier_mad.as_ref(), "statistics.outlier_mad", DEFAULT_OUTLIER_MAD)?;
        let frames = self.frames(&file)?;
        let board_up = self.board_up(&file)?;
        let sweeps = self.sweeps(&file, &dataset, &registration, &evaluation, scale_tolerance, &mut scale_mismatches)?;
        let check = self.check(&file)?;
        let links = self.links(&file, &dataset, [&registration, &evaluation], &variants)?;
        let robot_frames = self.robot_frames(&file, &dataset)?;
        let folder = |value: &Option<Spanned<String>>, field: &str| match value {
            Some(folder) if folder.get_ref().trim().is_empty() => {
                Err(self.invalid(folder.span(), field, "expected the path of an ensemble's output folder, relative to the experiment file"))
            }
            Some(folder) => Ok(Some(EnsembleFolder { dir: self.relative(folder.get_ref()), reference: folder.get_ref().clone() })),
            None => Ok(None),
        };
        let ensemble = folder(&file.report.ensemble, "report.ensemble")?;
        let ensemble_cost_training = folder(&file.report.ensemble_cost_training, "report.ensemble_cost_training")?;
        if let (None, Some(other)) = (&ensemble, &file.report.ensemble_cost_training) {
            return Err(self.invalid(other.span(), "report.ensemble_cost_training", "compares with `[report] ensemble`: expected that key too"));
        }

        Ok(Plan {
            file: self.path.to_path_buf(),
            file_sha256: sha256_hex(self.text.as_bytes()),
            id,
            title: e.title.clone(),
            description: e.description.clone(),
            seed: e.seed,
            confidence,
            dataset,
            dataset_ref: e.dataset.get_ref().clone(),
            published,
            published_ref: e.published.as_ref().map(|p| p.get_ref().clone()),
            registration,
            evaluation,
            variants,
            table2_order,
            formats,
            bootstrap_resamples,
            min_effect_mm,
            excluded,
            outlier_mad,
            frames,
            board_up,
            scale_tolerance,
            scale_mismatches,
            sweeps,
            check,
            ensemble,
            links,
            robot_frames,
            ensemble_cost_training,
        })
    }

    /// `[cell.frames] robots = { <robot> = "<frame>" }`: known robots, one-word names.
    fn robot_frames(&self, file: &ExperimentFile, dataset: &Dataset) -> Result<std::collections::BTreeMap<String, String>, ExperimentError> {
        let Some(robots) = file.cell.frames.as_ref().and_then(|f| f.robots.as_ref()) else { return Ok(Default::default()) };
        for (robot, frame) in robots.get_ref() {
            if dataset.robot_index(robot).is_none() {
                return Err(self.invalid(
                    robots.span(),
                    "cell.frames.robots",
                    format!("unknown robot `{robot}` (the robots of {}: {})", dataset.dir.join("seatings.csv").display(), dataset.robots.join(", ")),
                ));
            }
            if frame.is_empty() || frame.chars().any(|c| c.is_whitespace() || c.is_control()) {
                return Err(self.invalid(
                    robots.span(),
                    "cell.frames.robots",
                    format!("robot `{robot}`: expected a non-empty frame name without spaces, found {frame:?}"),
                ));
            }
        }
        Ok(robots.get_ref().clone())
    }

    /// `robot = "..."` of a variant or sweep: required, and known, when the dataset has
    /// several robots; refused when it has one (there is nothing to choose). A variant
    /// that refines a base may leave it out (`inherit`) and takes the base's.
    fn robot(&self, value: Option<&Spanned<String>>, field: &str, dataset: &Dataset, at: Range<usize>, inherit: bool) -> Result<Option<u16>, ExperimentError> {
        let seatings_file = || dataset.dir.join("seatings.csv").display().to_string();
        match value {
            None if dataset.multi_robot() && !inherit => Err(self.invalid(
                at,
                field,
                format!("{} has seatings of several robots ({}): expected `robot = \"<one of them>\"`", seatings_file(), dataset.robots.join(", ")),
            )),
            None => Ok(None),
            Some(name) if !dataset.multi_robot() => Err(self.invalid(
                name.span(),
                field,
                format!("{} has no `robot` column (every seating is robot `{}`'s): remove `robot`", seatings_file(), dataset.robots[0]),
            )),
            Some(name) => dataset.robot_index(name.get_ref()).map(Some).ok_or_else(|| {
                self.invalid(
                    name.span(),
                    field,
                    format!(
                        "unknown robot `{}` (the robots of {}: {}){}",
                        name.get_ref(),
                        seatings_file(),
                        dataset.robots.join(", "),
                        did_you_mean(name.get_ref(), dataset.robots.iter().map(String::as_str))
                    ),
                )
            }),
        }
    }

    /// `[[link]]`: each joins two single-transform variants of different robots; a direct
    /// link needs three common training sites (a rigid fit's minimum).
    fn links(&self, file: &ExperimentFile, dataset: &Dataset, selections: [&Selection; 2], variants: &[VariantPlan]) -> Result<Vec<LinkPlan>, ExperimentError> {
        let mut links: Vec<LinkPlan> = Vec::new();
        for l in &file.links {
            let link = self.link(l, dataset, selections, variants)?;
            if links.iter().any(|k| k.id == link.id) {
                return Err(self.invalid(l.id.span(), "link.id", format!("duplicate link id `{}`", link.id)));
            }
            links.push(link);
        }
        Ok(links)
    }

    /// `selections`: the experiment's registration and evaluation selections.
    fn link(&self, l: &LinkSection, dataset: &Dataset, selections: [&Selection; 2], variants: &[VariantPlan]) -> Result<LinkPlan, ExperimentError> {
        let [registration, evaluation] = selections;
        let id = l.id.get_ref().clone();
        if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(self.invalid(l.id.span(), "link.id", format!("`{id}`: expected a non-empty name of letters, digits, '-' or '_'")));
        }
        let field = |name: &str| format!("{name}` of link `{id}");
        let Some(method) = LinkMethod::parse(l.method.get_ref()) else {
            return Err(self.invalid(
                l.method.span(),
                &field("method"),
                format!(
                    "unknown link method `{}` (expected {}){}",
                    l.method.get_ref(),
                    LinkMethod::EXPECTED,
                    did_you_mean(l.method.get_ref(), ["through-board", "direct"])
                ),
            ));
        };
        let variant = |end: &Spanned<String>, name: &str| -> Result<&VariantPlan, ExperimentError> {
            let Some(v) = variants.iter().find(|v| v.id == *end.get_ref()) else {
                return Err(self.invalid(
                    end.span(),
                    &field(name),
                    format!(
                        "unknown variant `{}` (expected a variant id){}",
                        end.get_ref(),
                        did_you_mean(end.get_ref(), variants.iter().map(|v| v.id.as_str()))
                    ),
                ));
            };
            if !v.method.single_transform() {
                return Err(self.invalid(
                    end.span(),
                    &field(name),
                    format!("variant `{}` is a {} variant; a link composes single transforms", v.id, v.method.name()),
                ));
            }
            Ok(v)
        };
        let (from, to) = (variant(&l.from, "from")?, variant(&l.to, "to")?);
        if from.robot == to.robot {
            let robot = from.robot.as_deref().unwrap_or(&dataset.robots[0]);
            return Err(self.invalid(
                l.to.span(),
                &field("to"),
                format!("variants `{}` and `{}` are both robot `{robot}`'s: a link joins two robots (expected a variant of another robot)", from.id, to.id),
            ));
        }
        let robot = |v: &VariantPlan| v.robot.as_deref().and_then(|r| dataset.robot_index(r));
        // The sites both ends' robots have seatings at in `selection`, from one pass over
        // the seatings for each end.
        let touched_by_both = |selection: &Selection| -> HashSet<&str> {
            let [a, b] = [from, to].map(|v| selection.of_robot(robot(v)).sites_in(&dataset.seatings));
            a.intersection(&b).copied().collect()
        };
        // Only a direct link and a sweep read it.
        let trained_by_both = std::cell::LazyCell::new(|| touched_by_both(registration));
        if method == LinkMethod::Direct {
            let common: Vec<&String> = from.sites.iter().filter(|s| to.sites.contains(s) && trained_by_both.contains(s.as_str())).collect();
            if common.len() < 3 {
                return Err(self.invalid(
                    l.method.span(),
                    &field("method"),
                    format!(
                        "a direct link fits the two robots' touches at their common training sites: variants `{}` and `{}` share {} ({}), expected at least 3",
                        from.id,
                        to.id,
                        common.len(),
                        if common.is_empty() { "none".to_string() } else { common.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ") }
                    ),
                ));
            }
        }
        let sweep = match &l.sweep {
            None => None,
            Some(sweep) => {
                let scored_by_both = touched_by_both(evaluation);
                Some(self.link_sweep(sweep, &id, dataset, &|site| trained_by_both.contains(site), &|site| scored_by_both.contains(site), l.id.span())?)
            }
        };
        Ok(LinkPlan { id, from: from.id.clone(), to: to.id.clone(), method, sweep })
    }

    /// A link's sweep: `trained` says whether both robots train at a site, `scored` whether
    /// both are scored there.
    fn link_sweep(
        &self,
        s: &crate::experiment::schema::LinkSweepSection,
        id: &str,
        dataset: &Dataset,
        trained: &dyn Fn(&str) -> bool,
        scored: &dyn Fn(&str) -> bool,
        at: Range<usize>,
    ) -> Result<LinkSweepPlan, ExperimentError> {
        let field = |name: &str| format!("sweep.{name}` of link `{id}");
        let (pool, span) = match &s.pool {
            Some(pool) => (pool.get_ref().clone(), pool.span()),
            None => (dataset.sites.iter().filter(|site| trained(&site.id)).map(|site| site.id.clone()).collect(), at.clone()),
        };
        let mut unique = HashSet::new();
        for site in &pool {
            if !unique.insert(site.as_str()) {
                return Err(self.invalid(span.clone(), &field("pool"), format!("site `{site}` is listed twice")));
            }
            if !trained(site) {
                return Err(self.invalid(
                    span.clone(),
                    &field("pool"),
                    format!("site `{site}` is not touched by both robots in the registration selection (expected a site both train on)"),
                ));
            }
        }
        // The largest size that still leaves a common scored site outside every subset.
        let outside = dataset.sites.iter().any(|site| scored(&site.id) && !pool.contains(&site.id));
        let largest = if outside { pool.len() } else { pool.len().saturating_sub(1) };
        if largest < 3 {
            return Err(self.invalid(
                span,
                &field("pool"),
                format!(
                    "{} sites both robots train on ({}), leaving at most {largest} to train on with a common scored site outside: expected at least 3",
                    pool.len(),
                    if pool.is_empty() { "none".to_string() } else { pool.join(", ") }
                ),
            ));
        }
        let sizes = match &s.sizes {
            None => (3..=largest).collect(),
            Some(sizes) => match sizes.get_ref().as_slice() {
                [lo, hi] if 3 <= *lo && lo <= hi && *hi as usize <= largest => (*lo as usize..=*hi as usize).collect(),
                other => {
                    return Err(self.invalid(sizes.span(), &field("sizes"), format!("expected [lo, hi] with 3 <= lo <= hi <= {largest}, found {other:?}")));
                }
            },
        };
        let max_subsets = self.positive(s.max_subsets.as_ref(), &field("max_subsets"), DEFAULT_SWEEP_MAX_SUBSETS as i64)? as usize;
        Ok(LinkSweepPlan { pool, sizes, max_subsets })
    }

    /// `[data] exclude`: each entry `SITE/REP` or `PHASE/SITE/REP` names at least one
    /// seating; those are dropped from the dataset (and their lines with them).
    fn exclude(&self, file: &ExperimentFile, mut dataset: Dataset) -> Result<(Dataset, Vec<ExcludedSeating>), ExperimentError> {
        let Some(entries) = &file.data.exclude else { return Ok((dataset, Vec::new())) };
        let mut drop = vec![false; dataset.seatings.len()];
        let mut excluded = Vec::new();
        for entry in entries.get_ref() {
            let parts: Vec<&str> = entry.split('/').collect();
            let (phase, site, rep) = match parts.as_slice() {
                [site, rep] => (None, *site, *rep),
                [phase, site, rep] => (Some(*phase), *site, *rep),
                _ => return Err(self.invalid(entries.span(), "data.exclude", format!("`{entry}`: expected \"SITE/REP\" or \"PHASE/SITE/REP\""))),
            };
            let Ok(rep) = rep.parse::<u32>() else {
                return Err(self.invalid(entries.span(), "data.exclude", format!("`{entry}`: the rep `{rep}` is not a positive whole number")));
            };
            let mut matched = false;
            for (i, s) in dataset.seatings.iter().enumerate() {
                if s.site == site && s.rep == rep && phase.is_none_or(|p| p == s.phase) {
                    matched = true;
                    if !drop[i] {
                        drop[i] = true;
                        excluded.push(ExcludedSeating {
                            entry: entry.clone(),
                            phase: s.phase.to_string(),
                            site: s.site.to_string(),
                            rep,
                            line: dataset.seating_lines.get(i).copied(),
                        });
                    }
                }
            }
            if !matched {
                return Err(self.invalid(
                    entries.span(),
                    "data.exclude",
                    format!("`{entry}` names no seating of {}", dataset.dir.join("seatings.csv").display()),
                ));
            }
        }
        excluded.sort_by_key(|e| e.line);
        let keep = |i: usize| !drop[i];
        let lines = std::mem::take(&mut dataset.seating_lines);
        dataset.seating_lines = lines.into_iter().enumerate().filter(|(i, _)| keep(*i)).map(|(_, l)| l).collect();
        let seatings = std::mem::take(&mut dataset.seatings);
        dataset.seatings = seatings.into_iter().enumerate().filter(|(i, _)| keep(*i)).map(|(_, s)| s).collect();
        Ok((dataset, excluded))
    }

    /// `[check]`: tolerances (numbers and poses) non-negative and finite; each override key `table.field`
    /// naming a table file stem a report has.
    fn check(&self, file: &ExperimentFile) -> Result<crate::diff::Tolerances, ExperimentError> {
        let c = &file.check;
        let defaults = crate::diff::Tolerances::default();
        let tolerance = |v: Option<&Spanned<f64>>, field: &str| -> Result<Option<f64>, ExperimentError> {
            match v {
                None => Ok(None),
                Some(v) if v.get_ref().is_finite() && *v.get_ref() >= 0.0 => Ok(Some(*v.get_ref())),
                Some(v) => Err(self.invalid(v.span(), field, format!("expected a non-negative finite tolerance, found {}", v.get_ref()))),
            }
        };
        let mut fields = std::collections::BTreeMap::new();
        for (key, t) in &c.fields {
            let name = key.get_ref();
            let (table, field) = name.split_once('.').unwrap_or((name.as_str(), ""));
            let known = crate::diff::KNOWN_TABLES.contains(&table) || table.strip_prefix("sweep-").is_some_and(|id| !id.is_empty());
            let looks_like_field = !field.is_empty()
                && field.split('.').all(|part| !part.is_empty() && part.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-' || ch == '#'));
            if !known || !looks_like_field {
                return Err(self.invalid(
                    key.span(),
                    "check.fields",
                    format!("`{name}`: expected `table.field` with table one of {} or sweep-<id>", crate::diff::KNOWN_TABLES.join(", ")),
                ));
            }
            let atol = tolerance(t.atol.as_ref(), &format!("check.fields.\"{name}\".atol"))?;
            let rtol = tolerance(t.rtol.as_ref(), &format!("check.fields.\"{name}\".rtol"))?;
            fields.insert(name.clone(), crate::diff::FieldTolerance { atol, rtol });
        }
        Ok(crate::diff::Tolerances {
            atol: tolerance(c.atol.as_ref(), "check.atol")?.unwrap_or(defaults.atol),
            rtol: tolerance(c.rtol.as_ref(), "check.rtol")?.unwrap_or(defaults.rtol),
            pose_mm: tolerance(c.pose_mm.as_ref(), "check.pose_mm")?.unwrap_or(defaults.pose_mm),
            pose_mrad: tolerance(c.pose_mrad.as_ref(), "check.pose_mrad")?.unwrap_or(defaults.pose_mrad),
            fields,
        })
    }

    fn sweeps(
        &self,
        file: &ExperimentFile,
        dataset: &Dataset,
        registration: &Selection,
        evaluation: &Selection,
        scale_tolerance: f64,
        scale_mismatches: &mut Vec<ScaleMismatch>,
    ) -> Result<Vec<SweepPlan>, ExperimentError> {
        let mut plans: Vec<SweepPlan> = Vec::new();
        for sweep in &file.sweeps {
            let context = SweepContext { file, dataset, registration, evaluation, scale_tolerance };
            let plan = self.sweep(sweep, &context, scale_mismatches)?;
            if plans.iter().any(|p| p.id == plan.id) {
                return Err(self.invalid(sweep.id.span(), &format!("id` of sweep `{}", plan.id), format!("duplicate sweep id `{}`", plan.id)));
            }
            plans.push(plan);
        }
        Ok(plans)
    }

    fn sweep(&self, s: &SweepSection, context: &SweepContext, scale_mismatches: &mut Vec<ScaleMismatch>) -> Result<SweepPlan, ExperimentError> {
        let SweepContext { file, dataset, registration, evaluation, scale_tolerance } = *context;
        let id = s.id.get_ref().clone();
        let robot = self.robot(s.robot.as_ref(), &format!("robot` of sweep `{id}"), dataset, s.id.span(), false)?;
        // Fields are named as the file has them, the sweep by its id: `sizes` of sweep `ls-size`.
        let field = |name: &str| format!("{name}` of sweep `{id}");
        if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(self.invalid(
                s.id.span(),
                "sweep.id",
                format!("`{id}`: expected a non-empty name of letters, digits, '-' or '_' (it names tables/sweep-<id>.json)"),
            ));
        }
        let method_name = s.method.get_ref().as_str();
        if method_name != "combinatorial" {
            for (present, name) in
                [(s.min_altitude_mm.as_ref().map(Spanned::span), "min_altitude_mm"), (s.rotation_mean.as_ref().map(Spanned::span), "rotation_mean")]
            {
                if let Some(span) = present {
                    return Err(self.invalid(span, &field(name), format!("applies only to method combinatorial, not {method_name}")));
                }
            }
        }
        let method = match method_name {
            "least-squares" => SweepMethod::LeastSquares,
            "three-point" => SweepMethod::ThreePoint,
            "combinatorial" => {
                let d = CombinatorialParameters::default();
                let c = &file.combinatorial;
                let min_altitude_mm =
                    self.positive_f64(s.min_altitude_mm.as_ref().or(c.min_altitude_mm.as_ref()), &field("min_altitude_mm"), d.min_altitude_mm)?;
                let rotation_mean = self.rotation_mean(s.rotation_mean.as_ref().or(c.rotation_mean.as_ref()), &field("rotation_mean"))?;
                SweepMethod::Combinatorial(CombinatorialParameters { min_altitude_mm, rotation_mean })
            }
            other => {
                return Err(self.invalid(
                    s.method.span(),
                    &field("method"),
                    format!(
                        "unknown sweep method \"{other}\" (expected least-squares, three-point or combinatorial){}",
                        did_you_mean(other, ["least-squares", "three-point", "combinatorial"])
                    ),
                ));
            }
        };
        let training = match &s.training {
            Some(t) => {
                let name = |key: &str| format!("training.{key}` of sweep `{id}");
                self.known_phase(dataset, t, &name("phase"))?;
                self.selection(t, &name)?
            }
            None => registration.clone(),
        }
        .of_robot(robot);
        let evaluation = match &s.evaluation {
            Some(e) => {
                let name = |key: &str| format!("evaluation.{key}` of sweep `{id}");
                self.known_phase(dataset, e, &name("phase"))?;
                self.selection(e, &name)?
            }
            None => evaluation.clone(),
        }
        .of_robot(robot);
        let seatings_file = || dataset.dir.join("seatings.csv").display().to_string();
        let training_sites = training.sites_in(&dataset.seatings);
        let trains = |site: &str| training_sites.contains(site);
        // Without `pool`, the file has no such key to point at: messages say what the pool
        // defaulted to, at the sweep's id.
        let (pool, pool_span, pool_field) = match &s.pool {
            Some(pool) => (pool.get_ref().clone(), pool.span(), field("pool")),
            None => (
                dataset.sites.iter().filter(|site| trains(&site.id)).map(|site| site.id.clone()).collect::<Vec<_>>(),
                s.id.span(),
                format!("id` of sweep `{id}"),
            ),
        };
        let pool_name = || match &s.pool {
            Some(_) => "the pool".to_string(),
            None => format!(
                "the pool (no `pool` given: every site with training seatings, phase `{}` reps {}: {})",
                training.phase,
                training.reps.describe(),
                if pool.is_empty() { "none".to_string() } else { pool.join(", ") }
            ),
        };
        let mut unique = HashSet::new();
        for site in &pool {
            if !unique.insert(site.as_str()) {
                return Err(self.invalid(pool_span.clone(), &pool_field, format!("site `{site}` is listed twice")));
            }
            if dataset.site(site).is_none() {
                return Err(self.invalid(
                    pool_span.clone(),
                    &pool_field,
                    format!(
                        "unknown site `{site}` (not in {}){}",
                        dataset.sites_file().display(),
                        did_you_mean(site, dataset.sites.iter().map(|s| s.id.as_str()))
                    ),
                ));
            }
            if !trains(site) {
                return Err(self.invalid(
                    pool_span.clone(),
                    &pool_field,
                    format!(
                        "site `{site}` has no training seating with phase `{}` and reps {} in {}",
                        training.phase,
                        training.reps.describe(),
                        seatings_file()
                    ),
                ));
            }
        }
        if pool.len() < 3 {
            return Err(self.invalid(
                pool_span,
                &pool_field,
                format!("{}: expected at least 3 sites with training seatings, found {}", pool_name(), pool.len()),
            ));
        }
        let scored_sites = evaluation.sites_in(&dataset.seatings);
        let scored: Vec<&str> = dataset.sites.iter().filter(|site| scored_sites.contains(site.id.as_str())).map(|site| site.id.as_str()).collect();
        if scored.is_empty() {
            let span = s.evaluation.as_ref().map_or(s.id.span(), |e| e.phase.span());
            return Err(self.invalid(
                span,
                &field("evaluation"),
                format!("no seating in {} has phase `{}` and reps {}", seatings_file(), evaluation.phase, evaluation.reps.describe()),
            ));
        }
        // The largest size that still leaves a scored site outside every subset.
        let outside = scored.iter().filter(|site| !pool.iter().any(|p| p == *site)).count();
        let largest = if outside > 0 { pool.len() } else { pool.len() - 1 };
        let sizes = self.sweep_sizes(s, &field, method, largest)?;
        let max_subsets = self.positive(s.max_subsets.as_ref(), &field("max_subsets"), DEFAULT_SWEEP_MAX_SUBSETS as i64)? as usize;
        // The unit check of the pool's training set, before its triangles are judged.
        let pool_training: Vec<&Seating> = dataset.seatings.iter().filter(|x| training.selects(x) && pool.iter().any(|id| *id == x.site)).collect();
        if let Some(scale) = training_scale(&pool, &dataset.sites, &pool_training) {
            let whose = format!("sweep `{id}` ({} pool sites)", pool.len());
            if let Some(mismatch) = ScaleMismatch::check(scale, scale_tolerance, whose, dataset.dir.join("seatings.csv"), dataset.sites_file()) {
                if !self.options.accept_scale {
                    return Err(mismatch.into());
                }
                scale_mismatches.push(mismatch);
            }
        }
        let min_altitude_mm = match method {
            SweepMethod::Combinatorial(p) => p.min_altitude_mm,
            _ => DEFAULT_MIN_ALTITUDE_MM,
        };
        let positions: Vec<_> = pool.iter().filter_map(|id| dataset.site(id)).map(|site| site.position).collect();
        if !has_wide_triangle(&positions, min_altitude_mm) {
            return Err(self.invalid(
                pool_span,
                &pool_field,
                format!(
                    "{}: every triangle of its sites is degenerate (smallest altitude below {min_altitude_mm} mm): no subset can be fitted; expected a pool with three sites off one line",
                    pool_name()
                ),
            ));
        }
        Ok(SweepPlan { id, method, pool, sizes, max_subsets, training, evaluation })
    }

    /// `sizes = [lo, hi]` or `sizes_list = [...]`; three-point sweeps fit triples only.
    fn sweep_sizes(&self, s: &SweepSection, field: &dyn Fn(&str) -> String, method: SweepMethod, largest: usize) -> Result<Vec<usize>, ExperimentError> {
        let (mut sizes, span, name) = match (&s.sizes, &s.sizes_list) {
            (Some(a), Some(_)) => return Err(self.invalid(a.span(), &field("sizes"), "give `sizes = [lo, hi]` or `sizes_list`, not both")),
            (Some(range), None) => match range.get_ref().as_slice() {
                &[lo, hi] if lo <= hi => ((lo..=hi).collect::<Vec<i64>>(), range.span(), "sizes"),
                _ => return Err(self.invalid(range.span(), &field("sizes"), "expected an inclusive range `[lo, hi]` with lo <= hi")),
            },
            (None, Some(list)) if !list.get_ref().is_empty() => (list.get_ref().clone(), list.span(), "sizes_list"),
            (None, Some(list)) => return Err(self.invalid(list.span(), &field("sizes_list"), "expected a non-empty list of sizes")),
            (None, None) => match method {
                SweepMethod::ThreePoint => (vec![3], s.method.span(), "sizes"),
                _ => ((3..=largest as i64).collect(), s.id.span(), "sizes"),
            },
        };
        sizes.sort_unstable();
        sizes.dedup();
        if method == SweepMethod::ThreePoint && sizes != [3] {
            return Err(self.invalid(span, &field(name), "a three-point sweep fits triples only: expected size 3"));
        }
        for &size in &sizes {
            if size < 3 || size as usize > largest {
                return Err(self.invalid(
                    span,
                    &field(name),
                    format!("size {size} is out of range: expected 3 to {largest} (the pool's size, less one when every scored site is in the pool, so that each subset has a site to score)"),
                ));
            }
        }
        Ok(sizes.into_iter().map(|k| k as usize).collect())
    }

    /// A phase label no seating has: refused with the phases the dataset has and their
    /// seating counts (an empty label is left to `selection`).
    fn known_phase(&self, dataset: &Dataset, s: &SelectionSection, field: &str) -> Result<(), ExperimentError> {
        let phase = s.phase.get_ref();
        if phase.is_empty() || dataset.seatings.iter().any(|x| x.phase == phase) {
            return Ok(());
        }
        let mut census: Vec<(&str, usize)> = Vec::new();
        for x in &dataset.seatings {
            match census.iter_mut().find(|(p, _)| *p == x.phase) {
                Some((_, count)) => *count += 1,
                None => census.push((&x.phase, 1)),
            }
        }
        let listed: Vec<String> = census.iter().map(|(p, n)| format!("`{p}` ({n} seatings)")).collect();
        Err(self.invalid(
            s.phase.span(),
            field,
            format!(
                "unknown phase `{phase}`: {} has {} {}{}",
                dataset.dir.join("seatings.csv").display(),
                if listed.len() == 1 { "phase" } else { "phases" },
                if listed.is_empty() { "none".to_string() } else { listed.join(", ") },
                did_you_mean(phase, census.iter().map(|(p, _)| *p))
            ),
        ))
    }

    /// `[cell] scale_tolerance`: non-negative and finite; default `DEFAULT_SCALE_TOLERANCE`.
    fn scale_tolerance(&self, file: &ExperimentFile) -> Result<f64, ExperimentError> {
        match &file.cell.scale_tolerance {
            None => Ok(DEFAULT_SCALE_TOLERANCE),
            Some(v) if v.get_ref().is_finite() && *v.get_ref() >= 0.0 => Ok(*v.get_ref()),
            Some(v) => Err(self.invalid(
                v.span(),
                "cell.scale_tolerance",
                format!("expected a non-negative finite number (how far from 1 the seatings' scale may be), found {}", v.get_ref()),
            )),
        }
    }

    /// The unit check of every variant's training set (each distinct set of sites once):
    /// the first beyond the tolerance is an error naming how many more are, unless the
    /// options accept them, when all are returned.
    fn variant_scales(
        &self,
        dataset: &Dataset,
        registration: &Selection,
        variants: &[VariantPlan],
        tolerance: f64,
    ) -> Result<Vec<ScaleMismatch>, ExperimentError> {
        let mut checked: Vec<(Option<&str>, &[String])> = Vec::new();
        let mut mismatches = Vec::new();
        for v in variants {
            if checked.contains(&(v.robot.as_deref(), v.sites.as_slice())) {
                continue;
            }
            checked.push((v.robot.as_deref(), &v.sites));
            let selection = registration.of_robot(v.robot.as_deref().and_then(|r| dataset.robot_index(r)));
            let training: Vec<&Seating> = dataset.seatings.iter().filter(|s| selection.selects(s) && v.sites.iter().any(|id| *id == s.site)).collect();
            let Some(scale) = training_scale(&v.sites, &dataset.sites, &training) else { continue };
            let whose = format!("variant `{}`", v.id);
            if let Some(mismatch) = ScaleMismatch::check(scale, tolerance, whose, dataset.dir.join("seatings.csv"), dataset.sites_file()) {
                mismatches.push(mismatch);
            }
        }
        if !self.options.accept_scale
            && let Some(first) = mismatches.first()
        {
            return Err(ScaleMismatch { others: mismatches.len() - 1, ..first.clone() }.into());
        }
        Ok(mismatches)
    }

    /// `[registration]`, `[evaluation]` or a sweep's `training` / `evaluation`, its keys
    /// named by `name` ("registration.phase").
    fn selection(&self, s: &SelectionSection, name: &dyn Fn(&str) -> String) -> Result<Selection, ExperimentError> {
        let phase = s.phase.get_ref().clone();
        if phase.is_empty() {
            return Err(self.invalid(s.phase.span(), &name("phase"), "expected a non-empty phase label"));
        }
        let reps = match &s.reps {
            None => Reps::All,
            Some(r) => match r.get_ref() {
                RepsSpec::Keyword(k) if k == "all" => Reps::All,
                RepsSpec::List(list) if !list.is_empty() && list.iter().all(|&n| n > 0 && n <= u32::MAX as i64) => {
                    let mut reps: Vec<u32> = list.iter().map(|&n| n as u32).collect();
                    reps.sort_unstable();
                    reps.dedup();
                    Reps::Only(reps)
                }
                _ => {
                    return Err(self.invalid(r.span(), &name("reps"), "expected \"all\" or a non-empty list of positive integers"));
                }
            },
        };
        Ok(Selection { phase, reps, robot: None })
    }

    fn variants(&self, file: &ExperimentFile, dataset: &Dataset, registration: &Selection) -> Result<Vec<VariantPlan>, ExperimentError> {
        if file.variants.is_empty() {
            return Err(self.invalid(0..0, "variant", "expected at least one [[variant]]"));
        }
        let mut seen: HashMap<&str, usize> = HashMap::new();
        for (i, v) in file.variants.iter().enumerate() {
            let id = v.id.get_ref().as_str();
            if id.is_empty() {
                return Err(self.invalid(v.id.span(), "variant.id", "expected a non-empty variant id"));
            }
            if seen.insert(id, i).is_some() {
                return Err(self.invalid(v.id.span(), "variant.id", format!("duplicate variant id `{id}`")));
            }
        }
        let mut plans: Vec<VariantPlan> = Vec::with_capacity(file.variants.len());
        for (i, v) in file.variants.iter().enumerate() {
            let robot = self.robot(v.robot.as_ref(), &format!("robot` of variant `{}", v.id.get_ref()), dataset, v.id.span(), v.base.is_some())?;
            // A refinement without its own `robot` trains on its base chain's.
            let robot = robot.or_else(|| inherited_robot(file, dataset, &seen, i));
            let plan = self.variant(file, v, dataset, &registration.of_robot(robot))?;
            plans.push(VariantPlan { robot: robot.map(|r| dataset.robot_name(r).to_string()), ..plan });
        }
        // Annealing and residual-field variants train on their base's sites: follow each
        // chain to a base that has its own sites, refusing unknown bases, cycles and bases
        // with more than one transform.
        for i in 0..plans.len() {
            let mut visited = vec![i];
            let mut current = i;
            while let Some(base) = plans[current].method.base() {
                let refining = plans[current].method.name();
                let span = file.variants[current].base.as_ref().map_or(file.variants[current].id.span(), |b| b.span());
                let Some(&next) = seen.get(base) else {
                    return Err(self.invalid(
                        span,
                        "variant.base",
                        format!(
                            "unknown variant `{base}` (expected the id of another variant){}",
                            did_you_mean(base, file.variants.iter().map(|v| v.id.get_ref().as_str()))
                        ),
                    ));
                };
                if visited.contains(&next) {
                    let chain: Vec<&str> = visited.iter().chain(std::iter::once(&next)).map(|&k| plans[k].id.as_str()).collect();
                    return Err(self.invalid(span, "variant.base", format!("{refining} bases form a cycle: {}", chain.join(" -> "))));
                }
                if !plans[next].method.single_transform() {
                    let kind = plans[next].method.name();
                    return Err(self.invalid(span, "variant.base", format!("base `{base}` is a {kind} variant; {refining} refines a single transform")));
                }
                if plans[next].robot != plans[current].robot {
                    let name = |r: &Option<String>| r.clone().unwrap_or_default();
                    return Err(self.invalid(
                        span,
                        "variant.base",
                        format!(
                            "base `{base}` is robot `{}`'s, this variant robot `{}`'s: a {refining} variant refines its own robot's registration",
                            name(&plans[next].robot),
                            name(&plans[current].robot)
                        ),
                    ));
                }
                visited.push(next);
                current = next;
            }
            if current != i {
                plans[i].sites = plans[current].sites.clone();
            }
            // An annealing variant trains on its base's sites and on the sites its cost
            // reads (eq. (8)): the base's first, then the others in their order.
            if let MethodPlan::Annealing { parameters, .. } = &plans[i].method {
                let cost: Vec<String> = match &parameters.cost_sites {
                    CostSites::Base => Vec::new(),
                    CostSites::Training => trained_sites(dataset, &registration.of_robot(plans[i].robot.as_deref().and_then(|r| dataset.robot_index(r)))),
                    CostSites::Sites(ids) => ids.clone(),
                };
                let extra: Vec<String> = cost.into_iter().filter(|id| !plans[i].sites.contains(id)).collect();
                plans[i].sites.extend(extra);
            }
        }
        Ok(plans)
    }

    fn variant(&self, file: &ExperimentFile, v: &VariantSection, dataset: &Dataset, registration: &Selection) -> Result<VariantPlan, ExperimentError> {
        let id = v.id.get_ref().clone();
        let field = |name: &str| format!("{name}` of variant `{id}");
        let method_name = v.method.get_ref().as_str();
        // A misspelt method is the mistake to name, before any key it makes look misplaced.
        if !METHOD_NAMES.contains(&method_name) {
            return Err(self.invalid(
                v.method.span(),
                &field("method"),
                format!("unknown method `{method_name}` (expected {METHODS}){}", did_you_mean(method_name, METHOD_NAMES)),
            ));
        }
        let not_for =
            |span: Range<usize>, name: &str, method: &str| self.invalid(span, &field(name), format!("applies only to method {method}, not {method_name}"));
        // Method-specific keys on the wrong method are mistakes worth reporting.
        let only = |present: Option<Range<usize>>, name: &str, method: &str| -> Result<(), ExperimentError> {
            if let Some(span) = present.filter(|_| method_name != method) {
                return Err(not_for(span, name, method));
            }
            Ok(())
        };
        if method_name != "residual-field" {
            only(v.base.as_ref().map(Spanned::span), "base", "annealing")?;
        }
        only(v.iterations.as_ref().map(Spanned::span), "iterations", "annealing")?;
        only(v.cooling_c.as_ref().map(Spanned::span), "cooling_c", "annealing")?;
        only(v.step_mm.as_ref().map(Spanned::span), "step_mm", "annealing")?;
        only(v.step_rad.as_ref().map(Spanned::span), "step_rad", "annealing")?;
        only(v.cost_sites.as_ref().map(Spanned::span), "cost_sites", "annealing")?;
        only(v.clusters.as_ref().map(Spanned::span), "clusters", "clustering")?;
        only(v.restarts.as_ref().map(Spanned::span), "restarts", "clustering")?;
        only(v.min_altitude_mm.as_ref().map(Spanned::span), "min_altitude_mm", "combinatorial")?;
        only(v.rotation_mean.as_ref().map(Spanned::span), "rotation_mean", "combinatorial")?;

        let label = v.label.clone().unwrap_or_else(|| id.clone());
        if method_name == "annealing" {
            if let Some(sites) = &v.sites {
                return Err(self.invalid(sites.span(), &field("sites"), "an annealing variant trains on its base's sites; remove `sites`"));
            }
            let Some(base) = &v.base else {
                return Err(self.invalid(v.method.span(), &field("base"), "method annealing needs `base = \"<variant id>\"`"));
            };
            let a = &file.annealing;
            let d = AnnealingParameters::default();
            let parameters = AnnealingParameters {
                iterations: self.positive(v.iterations.as_ref().or(a.iterations.as_ref()), &field("iterations"), d.iterations as i64)? as u64,
                cooling_c: self.positive_f64(v.cooling_c.as_ref().or(a.cooling_c.as_ref()), &field("cooling_c"), d.cooling_c)?,
                step_mm: self.positive_f64(v.step_mm.as_ref().or(a.step_mm.as_ref()), &field("step_mm"), d.step_mm)?,
                step_rad: self.positive_f64(v.step_rad.as_ref().or(a.step_rad.as_ref()), &field("step_rad"), d.step_rad)?,
                cost_sites: self.cost_sites(v.cost_sites.as_ref().or(a.cost_sites.as_ref()), &field("cost_sites"), dataset, registration)?,
            };
            let method = MethodPlan::Annealing { base: base.get_ref().clone(), parameters };
            return Ok(VariantPlan { id, label, robot: None, sites: Vec::new(), method });
        }

        if method_name == "residual-field" {
            if let Some(sites) = &v.sites {
                return Err(self.invalid(sites.span(), &field("sites"), "a residual-field variant trains on its base's sites; remove `sites`"));
            }
            let Some(base) = &v.base else {
                return Err(self.invalid(v.method.span(), &field("base"), "method residual-field needs `base = \"<variant id>\"`"));
            };
            let method = MethodPlan::ResidualField { base: base.get_ref().clone() };
            return Ok(VariantPlan { id, label, robot: None, sites: Vec::new(), method });
        }

        let Some(sites) = &v.sites else {
            return Err(self.invalid(v.id.span(), &field("sites"), format!("method {method_name} needs `sites = [...]`")));
        };
        let site_list = sites.get_ref().clone();
        let mut unique = HashSet::new();
        for site in &site_list {
            if !unique.insert(site.as_str()) {
                return Err(self.invalid(sites.span(), &field("sites"), format!("site `{site}` is listed twice")));
            }
            if dataset.site(site).is_none() {
                return Err(self.invalid(
                    sites.span(),
                    &field("sites"),
                    format!(
                        "unknown site `{site}` (not in {}){}",
                        dataset.sites_file().display(),
                        did_you_mean(site, dataset.sites.iter().map(|s| s.id.as_str()))
                    ),
                ));
            }
            let trained = dataset.seatings.iter().any(|s| s.site == *site && registration.selects(s));
            if !trained {
                return Err(self.invalid(
                    sites.span(),
                    &field("sites"),
                    format!(
                        "site `{site}` has no seating with phase `{}` and reps {} in {}",
                        registration.phase,
                        registration.reps.describe(),
                        dataset.dir.join("seatings.csv").display()
                    ),
                ));
            }
        }
        let need = |n: usize, what: &str| -> Result<(), ExperimentError> {
            if site_list.len() < n {
                Err(self.invalid(sites.span(), &field("sites"), format!("method {method_name} needs {what}, found {}", site_list.len())))
            } else {
                Ok(())
            }
        };
        let method = match method_name {
            "three-point" => {
                if site_list.len() != 3 {
                    return Err(self.invalid(sites.span(), &field("sites"), format!("method three-point needs exactly 3 sites, found {}", site_list.len())));
                }
                MethodPlan::ThreePoint
            }
            "combinatorial" => {
                need(3, "at least 3 sites")?;
                let c = &file.combinatorial;
                let d = CombinatorialParameters::default();
                let min_altitude_mm =
                    self.positive_f64(v.min_altitude_mm.as_ref().or(c.min_altitude_mm.as_ref()), &field("min_altitude_mm"), d.min_altitude_mm)?;
                let rotation_mean = self.rotation_mean(v.rotation_mean.as_ref().or(c.rotation_mean.as_ref()), &field("rotation_mean"))?;
                MethodPlan::Combinatorial(CombinatorialParameters { min_altitude_mm, rotation_mean })
            }
            "clustering" => {
                need(3, "at least 3 sites")?;
                let Some(clusters) = &v.clusters else {
                    return Err(self.invalid(v.method.span(), &field("clusters"), "method clustering needs `clusters = k`"));
                };
                let k = *clusters.get_ref();
                if k < 1 || k as usize > site_list.len() {
                    return Err(self.invalid(
                        clusters.span(),
                        &field("clusters"),
                        format!("expected between 1 and the number of training sites ({}), found {k}", site_list.len()),
                    ));
                }
                let d = ClusteringParameters::with_k(k as usize);
                let restarts = self.positive(v.restarts.as_ref().or(file.clustering.restarts.as_ref()), &field("restarts"), d.restarts as i64)?;
                MethodPlan::Clustering(ClusteringParameters { restarts: restarts as usize, ..d })
            }
            "least-squares" => {
                need(3, "at least 3 sites")?;
                MethodPlan::LeastSquares
            }
            other => {
                return Err(self.invalid(
                    v.method.span(),
                    &field("method"),
                    format!("unknown method \"{other}\" (expected {METHODS}){}", did_you_mean(other, METHOD_NAMES)),
                ));
            }
        };
        Ok(VariantPlan { id, label, robot: None, sites: site_list, method })
    }

    fn rotation_mean(&self, value: Option<&Spanned<String>>, field: &str) -> Result<RotationMean, ExperimentError> {
        match value {
            None => Ok(CombinatorialParameters::default().rotation_mean),
            Some(s) => match s.get_ref().as_str() {
                "elementwise" => Ok(RotationMean::Elementwise),
                "chordal" => Ok(RotationMean::Chordal),
                other => Err(self.invalid(s.span(), field, format!("expected \"elementwise\" or \"chordal\", found \"{other}\""))),
            },
        }
    }

    /// `[cell] frames`: each name one word (ROS takes it as an argument); defaults
    /// `breadboard` and `base`.
    fn frames(&self, file: &ExperimentFile) -> Result<FrameNames, ExperimentError> {
        let mut frames = FrameNames::default();
        let Some(section) = &file.cell.frames else { return Ok(frames) };
        for (value, field, target) in
            [(&section.breadboard, "cell.frames.breadboard", &mut frames.breadboard), (&section.robot_base, "cell.frames.robot_base", &mut frames.robot_base)]
        {
            if let Some(name) = value {
                let text = name.get_ref();
                if text.is_empty() || text.chars().any(|c| c.is_whitespace() || c.is_control()) {
                    return Err(self.invalid(name.span(), field, format!("expected a non-empty frame name without spaces, found {text:?}")));
                }
                *target = text.clone();
            }
        }
        Ok(frames)
    }

    /// An annealing variant's `cost_sites` (or `[annealing] cost_sites`): `"base"`
    /// (default), `"training"`, or a non-empty list of distinct sites that have training
    /// seatings.
    fn cost_sites(&self, value: Option<&Spanned<toml::Value>>, field: &str, dataset: &Dataset, registration: &Selection) -> Result<CostSites, ExperimentError> {
        let Some(value) = value else { return Ok(CostSites::Base) };
        let cost = CostSites::deserialize(value.get_ref().clone()).map_err(|e| {
            let detail = e.message().trim().to_string();
            let detail = if detail.contains("expected") {
                detail
            } else {
                format!("expected \"base\", \"training\" or a list of site ids, found a {}", value.get_ref().type_str())
            };
            self.invalid(value.span(), field, detail)
        })?;
        for (i, site) in cost.listed().unwrap_or_default().iter().enumerate() {
            let listed = cost.listed().unwrap_or_default();
            if listed[..i].contains(site) {
                return Err(self.invalid(value.span(), field, format!("site `{site}` is listed twice, expected each site once")));
            }
            if dataset.site(site).is_none() {
                return Err(self.invalid(
                    value.span(),
                    field,
                    format!(
                        "unknown site `{site}` (expected a site of {}){}",
                        dataset.sites_file().display(),
                        did_you_mean(site, dataset.sites.iter().map(|s| s.id.as_str()))
                    ),
                ));
            }
            if !dataset.seatings.iter().any(|s| s.site == *site && registration.selects(s)) {
                return Err(self.invalid(
                    value.span(),
                    field,
                    format!(
                        "site `{site}` has no seating with phase `{}` and reps {} in {} (expected a training site)",
                        registration.phase,
                        registration.reps.describe(),
                        dataset.dir.join("seatings.csv").display()
                    ),
                ));
            }
        }
        Ok(cost)
    }

    /// `[cell] board_up`: `"+z"` (default) or `"-z"`.
    fn board_up(&self, file: &ExperimentFile) -> Result<BoardUp, ExperimentError> {
        let Some(value) = &file.cell.board_up else { return Ok(BoardUp::default()) };
        let found = match value.get_ref() {
            toml::Value::String(text) => match BoardUp::parse(text) {
                Some(up) => return Ok(up),
                None => format!("{text:?}"),
            },
            other => format!("{} value (not a string)", other.type_str()),
        };
        Err(self.invalid(value.span(), "cell.board_up", format!("expected {}, found {found}", BoardUp::EXPECTED)))
    }

    fn positive(&self, value: Option<&Spanned<i64>>, field: &str, default: i64) -> Result<i64, ExperimentError> {
        match value {
            None => Ok(default),
            Some(v) if *v.get_ref() > 0 && *v.get_ref() <= u32::MAX as i64 => Ok(*v.get_ref()),
            Some(v) => Err(self.invalid(v.span(), field, format!("expected a positive integer, found {}", v.get_ref()))),
        }
    }

    fn positive_f64(&self, value: Option<&Spanned<f64>>, field: &str, default: f64) -> Result<f64, ExperimentError> {
        match value {
            None => Ok(default),
            Some(v) if v.get_ref().is_finite() && *v.get_ref() > 0.0 => Ok(*v.get_ref()),
            Some(v) => Err(self.invalid(v.span(), field, format!("expected a positive finite number, found {}", v.get_ref()))),
        }
    }

    fn table2_order(&self, file: &ExperimentFile, variants: &[VariantPlan]) -> Result<Vec<String>, ExperimentError> {
        let Some(order) = &file.statistics.table2_order else {
            return Ok(variants.iter().map(|v| v.id.clone()).collect());
        };
        let field = "statistics.table2_order";
        let mut seen = HashSet::new();
        for id in order.get_ref() {
            if !variants.iter().any(|v| &v.id == id) {
                return Err(self.invalid(order.span(), field, format!("unknown variant `{id}`{}", did_you_mean(id, variants.iter().map(|v| v.id.as_str())))));
            }
            if !seen.insert(id.as_str()) {
                return Err(self.invalid(order.span(), field, format!("variant `{id}` is listed twice")));
            }
        }
        if let Some(missing) = variants.iter().find(|v| !seen.contains(v.id.as_str())) {
            return Err(self.invalid(order.span(), field, format!("variant `{}` is missing (expected every variant exactly once)", missing.id)));
        }
        Ok(order.get_ref().clone())
    }

    fn check_peg_trials(&self, dataset: &Dataset, variants: &[VariantPlan]) -> Result<(), ExperimentError> {
        let (Some(trials), Some(path)) = (&dataset.peg_trials, &dataset.peg_trials_file) else { return Ok(()) };
        // Trials come in runs of one variant: a run's first trial decides for the run.
        let mut known: Option<&str> = None;
        for (trial, line) in trials {
            if known == Some(trial.variant.as_str()) {
                continue;
            }
            if !variants.iter().any(|v| v.id == trial.variant) {
                return Err(ExperimentError::Data(crate::data::DataError::UnknownReference {
                    file: path.clone(),
                    line: *line,
                    column: "variant".into(),
                    what: format!("variant (not a variant of {})", self.path.display()),
                    value: trial.variant.to_string(),
                }));
            }
            known = Some(trial.variant.as_str());
        }
        Ok(())
    }

    fn formats(&self, file: &ExperimentFile) -> Result<Vec<ReportFormat>, ExperimentError> {
        let mut formats = vec![ReportFormat::Html];
        if let Some(list) = &file.report.formats {
            for f in list.get_ref() {
                match f.as_str() {
                    "html" => {}
                    "pdf" => {
                        if !formats.contains(&ReportFormat::Pdf) {
                            formats.push(ReportFormat::Pdf);
                        }
                    }
                    other => return Err(self.invalid(list.span(), "report.formats", format!("unknown format \"{other}\" (expected \"html\" or \"pdf\")"))),
                }
            }
        }
        Ok(formats)
    }
}

/// `a/b/../c` -> `a/c`, lexically (no file-system access), so paths in messages read well.
fn normalize(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.is_empty() { PathBuf::from(".") } else { out.iter().collect() }
}
