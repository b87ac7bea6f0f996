//! `regpipe diff`: compare the numbers of two report folders (SPEC §16). Every leaf of
//! `tables/*.json` (ensemble: `summary.json`) is keyed by table, row and field path, so a
//! reordered table compares equal; a run's input hashes (`manifest.json`) and poses
//! (`registrations.json`, in `poses`) are compared too. The one `Comparison` built here
//! holds the changes in the order every output lists them, most telling first: changed
//! inputs, moved poses, verdicts and advice, numbers outside the run's own uncertainty,
//! then the rest in key order. `text`, `md`, `json` and `html` only render it.

pub mod html;
pub mod json;
pub mod md;
pub mod poses;
pub mod text;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde_json::Value;

pub use poses::PoseChange;

/// Table file stems a run writes; `[check.fields]` keys must name one (or `sweep-<id>`,
/// or `summary` for an ensemble folder).
pub const KNOWN_TABLES: &[&str] = &[
    "advice",
    "agreement",
    "conclusions",
    "heldout",
    "like_for_like",
    "paired",
    "paper_check",
    "section5",
    "section5_model",
    "summary",
    "table1",
    "table2",
    "table3",
    "table3_model",
    "tre",
    "uncertainty",
];

#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    #[error("{}: not a report folder (expected manifest.json of a run or summary.json of an ensemble)", path.display())]
    NotAReport { path: PathBuf },
    #[error("{}: a run report without a tables/ folder", path.display())]
    NoTables { path: PathBuf },
    #[error("{}: cannot read: {source}", path.display())]
    Unreadable { path: PathBuf, source: std::io::Error },
    #[error("{}: malformed JSON at line {line}, column {column}: {message}", path.display())]
    Malformed { path: PathBuf, line: usize, column: usize, message: String },
    #[error("cannot compare {} ({old_kind} report) with {} ({new_kind} report)", old.display(), new.display())]
    KindMismatch { old: PathBuf, new: PathBuf, old_kind: &'static str, new_kind: &'static str },
    #[error("{}: {field}: expected {expected}", path.display())]
    BadPose { path: PathBuf, field: String, expected: String },
    #[error("{name}: expected a non-negative finite tolerance, found {value}")]
    BadTolerance { name: String, value: f64 },
    #[error("{}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

impl DiffError {
    /// Everything but a failed write of the output is bad input (exit code 2).
    pub fn is_input_error(&self) -> bool {
        !matches!(self, DiffError::Write { .. })
    }
}

/// One field's own tolerance; what it leaves out comes from the defaults.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FieldTolerance {
    pub atol: Option<f64>,
    pub rtol: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    pub atol: f64,
    pub rtol: f64,
    /// How far a pose's translation may move (mm) and its rotation turn (mrad).
    pub pose_mm: f64,
    pub pose_mrad: f64,
    /// `"table.field"` (a field path or its first segments) to its override.
    pub fields: BTreeMap<String, FieldTolerance>,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { atol: 1e-9, rtol: 1e-9, pose_mm: 1e-6, pose_mrad: 1e-6, fields: BTreeMap::new() }
    }
}

impl Tolerances {
    pub fn validate(&self) -> Result<(), DiffError> {
        let check = |name: String, v: f64| if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(DiffError::BadTolerance { name, value: v }) };
        check("atol".into(), self.atol)?;
        check("rtol".into(), self.rtol)?;
        check("check.pose_mm".into(), self.pose_mm)?;
        check("check.pose_mrad".into(), self.pose_mrad)?;
        for (key, t) in &self.fields {
            if let Some(a) = t.atol {
                check(format!("check.fields.\"{key}\".atol"), a)?;
            }
            if let Some(r) = t.rtol {
                check(format!("check.fields.\"{key}\".rtol"), r)?;
            }
        }
        Ok(())
    }

    /// The command-line flags win over the file, per-field overrides included: a looser
    /// `--atol` on the command line is meant for every field.
    pub fn with_flags(mut self, atol: Option<f64>, rtol: Option<f64>) -> Self {
        if let Some(a) = atol {
            self.atol = a;
        }
        if let Some(r) = rtol {
            self.rtol = r;
        }
        for t in self.fields.values_mut() {
            if atol.is_some() {
                t.atol = None;
            }
            if rtol.is_some() {
                t.rtol = None;
            }
        }
        self
    }

    /// The most specific override: `table.a.b` before `table.a`.
    fn for_field(&self, table: &str, field: &str) -> (f64, f64) {
        let mut path = format!("{table}.{field}");
        loop {
            if let Some(t) = self.fields.get(&path) {
                return (t.atol.unwrap_or(self.atol), t.rtol.unwrap_or(self.rtol));
            }
            match path.rfind('.') {
                Some(i) if i > table.len() => path.truncate(i),
                _ => return (self.atol, self.rtol),
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Run,
    Ensemble,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Run => "run",
            Kind::Ensemble => "ensemble",
        }
    }
}

/// What the first line says about one folder.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Identity {
    pub folder: String,
    pub kind: &'static str,
    pub id: String,
    pub regpipe_version: String,
    /// Run: `path` to sha256 of each input; empty for an ensemble.
    pub inputs: BTreeMap<String, String>,
    /// Ensemble: the members count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub members: Option<u64>,
}

impl Identity {
    pub fn describe(&self) -> String {
        let mut s = format!("{} ({} {}, regpipe {}", self.folder, self.kind, self.id, self.regpipe_version);
        if let Some(m) = self.members {
            s.push_str(&format!(", {m} members"));
        }
        if !self.inputs.is_empty() {
            let hashes: Vec<String> =
                self.inputs.iter().map(|(p, h)| format!("{}={}", p.rsplit('/').next().unwrap_or(p), h.chars().take(12).collect::<String>())).collect();
            s.push_str(&format!(", inputs {}", hashes.join(" ")));
        }
        s.push(')');
        s
    }
}

/// One leaf of a table.
#[derive(Debug, Clone)]
struct Leaf {
    value: Value,
    /// The row's `variant`, for the bootstrap interval of a `mean_mm`.
    variant: Option<String>,
    /// Beside a rate's `fraction`: its Clopper-Pearson `ci`.
    ci: Option<(f64, f64)>,
}

/// A loaded report: table -> row -> field -> leaf.
pub struct Report {
    pub kind: Kind,
    pub dir: PathBuf,
    pub identity: Identity,
    /// A run's poses; `None` for an ensemble or a run without `registrations.json`.
    pub poses: poses::Poses,
    tables: BTreeMap<String, BTreeMap<String, BTreeMap<String, Leaf>>>,
}

impl Report {
    /// The file a table came from, for annotations that point at it.
    pub fn table_file(&self, table: &str) -> PathBuf {
        match self.kind {
            Kind::Ensemble => self.dir.join("summary.json"),
            Kind::Run => self.dir.join("tables").join(format!("{table}.json")),
        }
    }
}

pub(crate) fn read_json(path: &Path) -> Result<Value, DiffError> {
    let bytes = std::fs::read(path).map_err(|source| DiffError::Unreadable { path: path.to_path_buf(), source })?;
    serde_json::from_slice(&bytes).map_err(|e| DiffError::Malformed {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: strip_position(&e.to_string()),
    })
}

/// serde_json appends " at line L column C"; the message names them once already.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

fn text_of(v: Option<&Value>) -> String {
    match v {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Null) | None => String::new(),
        Some(other) => other.to_string(),
    }
}

pub fn load(dir: &Path) -> Result<Report, DiffError> {
    let manifest = dir.join("manifest.json");
    let summary = dir.join("summary.json");
    let folder = dir.display().to_string();
    if manifest.is_file() {
        let m = read_json(&manifest)?;
        let tables_dir = dir.join("tables");
        if !tables_dir.is_dir() {
            return Err(DiffError::NoTables { path: dir.to_path_buf() });
        }
        let mut inputs = BTreeMap::new();
        for input in m.get("inputs").and_then(Value::as_array).into_iter().flatten() {
            inputs.insert(text_of(input.get("path")), text_of(input.get("sha256")));
        }
        let identity = Identity {
            folder,
            kind: Kind::Run.name(),
            id: text_of(m.pointer("/experiment/id")),
            regpipe_version: text_of(m.get("regpipe")),
            inputs,
            members: None,
        };
        let entries = std::fs::read_dir(&tables_dir).map_err(|source| DiffError::Unreadable { path: tables_dir.clone(), source })?;
        let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "json")).collect();
        files.sort();
        let mut tables = BTreeMap::new();
        for file in files {
            let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            tables.insert(stem, flatten(&read_json(&file)?));
        }
        let poses = poses::load(dir)?;
        Ok(Report { kind: Kind::Run, dir: dir.to_path_buf(), identity, poses, tables })
    } else if summary.is_file() {
        let s = read_json(&summary)?;
        let identity = Identity {
            folder,
            kind: Kind::Ensemble.name(),
            id: text_of(s.get("ensemble")),
            regpipe_version: text_of(s.get("regpipe_version")),
            inputs: BTreeMap::new(),
            members: s.get("members").and_then(Value::as_u64),
        };
        let tables = BTreeMap::from([("summary".to_string(), flatten(&s))]);
        Ok(Report { kind: Kind::Ensemble, dir: dir.to_path_buf(), identity, poses: None, tables })
    } else {
        Err(DiffError::NotAReport { path: dir.to_path_buf() })
    }
}

/// Rows of a table: the top-level `rows` array's name is left out of the row key, every
/// other array of objects names its path (`stars.small-3pt`); scalars outside any array of
/// objects sit in the row `-`.
fn flatten(v: &Value) -> BTreeMap<String, BTreeMap<String, Leaf>> {
    let mut rows = BTreeMap::new();
    walk_outer(v, &mut Vec::new(), &mut rows);
    rows
}

fn join(path: &[String]) -> String {
    path.join(".")
}

fn is_object_array(items: &[Value]) -> bool {
    !items.is_empty() && items.iter().all(Value::is_object)
}

fn walk_outer(v: &Value, path: &mut Vec<String>, rows: &mut BTreeMap<String, BTreeMap<String, Leaf>>) {
    match v {
        Value::Object(map) if !map.is_empty() => {
            for (k, child) in map {
                path.push(k.clone());
                walk_outer(child, path, rows);
                path.pop();
            }
        }
        Value::Array(items) if is_object_array(items) => {
            let prefix: Vec<String> = if path.len() == 1 && path[0] == "rows" { Vec::new() } else { path.clone() };
            for (key, item) in row_keys(items).into_iter().zip(items) {
                let mut row_path = prefix.clone();
                row_path.push(key);
                let fields = rows.entry(join(&row_path)).or_default();
                let variant = item.get("variant").and_then(Value::as_str).map(str::to_string);
                walk_inner(item, &mut Vec::new(), variant.as_deref(), fields);
            }
        }
        _ => {
            let fields = rows.entry("-".into()).or_default();
            walk_inner(v, path, None, fields);
        }
    }
}

fn walk_inner(v: &Value, path: &mut Vec<String>, variant: Option<&str>, fields: &mut BTreeMap<String, Leaf>) {
    match v {
        Value::Object(map) if !map.is_empty() => {
            let ci = match (map.get("fraction"), map.get("ci").and_then(Value::as_array).map(Vec::as_slice)) {
                (Some(Value::Number(_)), Some([lo, hi])) => lo.as_f64().zip(hi.as_f64()),
                _ => None,
            };
            for (k, child) in map {
                path.push(k.clone());
                if k == "fraction" && ci.is_some() {
                    fields.insert(join(path), Leaf { value: child.clone(), variant: variant.map(str::to_string), ci });
                } else {
                    walk_inner(child, path, variant, fields);
                }
                path.pop();
            }
        }
        Value::Array(items) if !items.is_empty() => {
            let keys = if is_object_array(items) { row_keys(items) } else { (0..items.len()).map(|i| i.to_string()).collect() };
            for (key, item) in keys.into_iter().zip(items) {
                path.push(key);
                walk_inner(item, path, variant, fields);
                path.pop();
            }
        }
        // An empty object or array is a leaf too, so that one side having entries shows.
        _ => {
            fields.insert(join(path), Leaf { value: v.clone(), variant: variant.map(str::to_string), ci: None });
        }
    }
}

/// Each object's key: `variant`, else `site`, `id`, `number`, `member`, else its index. Rows
/// that share a key (the ensemble's stars: one per table and field of a variant) add their
/// `table` and `field`, then an occurrence number, so each key is unique.
fn row_keys(items: &[Value]) -> Vec<String> {
    let base: Vec<String> = items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            ["variant", "site", "id", "number", "member"]
                .iter()
                .find_map(|k| match item.get(*k) {
                    Some(Value::String(s)) => Some(s.clone()),
                    Some(Value::Number(n)) => Some(n.to_string()),
                    _ => None,
                })
                .unwrap_or_else(|| i.to_string())
        })
        .collect();
    let count = |keys: &[String], k: &String| keys.iter().filter(|x| *x == k).count();
    let composite: Vec<String> = base
        .iter()
        .zip(items)
        .map(|(k, item)| {
            if count(&base, k) == 1 {
                return k.clone();
            }
            let mut parts = vec![k.clone()];
            for extra in ["table", "field"] {
                if let Some(Value::String(s)) = item.get(extra) {
                    parts.push(s.clone());
                }
            }
            parts.join("/")
        })
        .collect();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    composite
        .iter()
        .map(|k| {
            if count(&composite, k) == 1 {
                return k.clone();
            }
            let n = seen.entry(k.clone()).or_insert(0);
            *n += 1;
            format!("{k}#{n}")
        })
        .collect()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DiffKind {
    Changed,
    Added,
    Removed,
}

/// What the old run's own uncertainty says about a change.
#[derive(Debug, Clone, PartialEq)]
pub enum Uncertainty {
    /// A `mean_mm`: |Δ| against the half-width of the old site-bootstrap interval.
    Bootstrap { half_width: f64, within: bool },
    /// An ensemble rate's `fraction`: the new value against the old Clopper-Pearson `ci`.
    Rate { lo: f64, hi: f64, within: bool },
}

impl Uncertainty {
    pub fn within(&self) -> bool {
        match self {
            Uncertainty::Bootstrap { within, .. } | Uncertainty::Rate { within, .. } => *within,
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Uncertainty::Bootstrap { half_width, within: true } => format!("within the run's own uncertainty, bootstrap half-width {half_width:.6}"),
            Uncertainty::Bootstrap { half_width, within: false } => format!("outside the run's own uncertainty, bootstrap half-width {half_width:.6}"),
            Uncertainty::Rate { lo, hi, within: true } => format!("inside the old Clopper-Pearson interval [{lo:.6}, {hi:.6}]"),
            Uncertainty::Rate { lo, hi, within: false } => format!("outside the old Clopper-Pearson interval [{lo:.6}, {hi:.6}]"),
        }
    }
}

/// Where a number's change is listed: verdicts and advice first, then numbers that moved
/// outside the run's own uncertainty, then the rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    VerdictOrAdvice,
    OutsideUncertainty,
    Other,
}

impl Group {
    /// The heading of the group in the Markdown and HTML outputs.
    pub fn heading(self) -> &'static str {
        match self {
            Group::VerdictOrAdvice => "Verdicts and advice",
            Group::OutsideUncertainty => "Outside the run's own uncertainty",
            Group::Other => "Other changes",
        }
    }
}

/// The tables whose fields are conclusions a reader acts on.
const VERDICT_TABLES: &[&str] = &["conclusions", "advice"];

#[derive(Debug, Clone)]
pub struct Difference {
    pub table: String,
    /// `None` when a whole table is on one side only.
    pub row: Option<String>,
    /// `None` when a whole row (or table) is on one side only.
    pub field: Option<String>,
    pub kind: DiffKind,
    pub old: Option<Value>,
    pub new: Option<Value>,
    pub uncertainty: Option<Uncertainty>,
}

impl Difference {
    /// `table row field`, as the text output and the CI annotations name it.
    pub fn location(&self) -> String {
        [Some(self.table.as_str()), self.row.as_deref(), self.field.as_deref()].into_iter().flatten().collect::<Vec<_>>().join(" ")
    }

    /// The numeric change, when both sides are numbers.
    pub fn delta(&self) -> Option<f64> {
        Some(self.new.as_ref()?.as_f64()? - self.old.as_ref()?.as_f64()?)
    }

    pub fn outside_uncertainty(&self) -> bool {
        self.uncertainty.as_ref().is_some_and(|u| !u.within())
    }

    pub fn group(&self) -> Group {
        if VERDICT_TABLES.contains(&self.table.as_str()) {
            Group::VerdictOrAdvice
        } else if self.outside_uncertainty() {
            Group::OutsideUncertainty
        } else {
            Group::Other
        }
    }
}

/// An input file of the run (`manifest.json` `inputs`) whose hash differs, or that one side
/// only lists.
#[derive(Debug, Clone, PartialEq)]
pub struct InputChange {
    pub path: String,
    pub old_sha256: Option<String>,
    pub new_sha256: Option<String>,
}

impl InputChange {
    pub fn kind(&self) -> DiffKind {
        match (&self.old_sha256, &self.new_sha256) {
            (Some(_), Some(_)) => DiffKind::Changed,
            (Some(_), None) => DiffKind::Removed,
            (None, _) => DiffKind::Added,
        }
    }
}

/// One change of any kind, in the order the outputs list them.
#[derive(Debug, Clone, Copy)]
pub enum Change<'a> {
    Input(&'a InputChange),
    Pose(&'a PoseChange),
    Value(&'a Difference),
}

/// What the count line says.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counts {
    /// Tables with any change, rows with any change (a whole row on one side counts), and
    /// changed, added or removed fields.
    pub tables: usize,
    pub rows: usize,
    pub fields: usize,
    /// Changes the old run's own uncertainty (bootstrap half-width, Clopper-Pearson) does
    /// not cover.
    pub outside_uncertainty: usize,
    pub poses: usize,
    pub inputs: usize,
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

pub struct Comparison {
    pub old: Identity,
    pub new: Identity,
    pub inputs: Vec<InputChange>,
    pub poses: Vec<PoseChange>,
    /// In their groups' order, key order within a group.
    pub differences: Vec<Difference>,
}

impl Comparison {
    pub fn header(&self) -> String {
        format!("old {} | new {}", self.old.describe(), self.new.describe())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many changes the outputs list (each a line of the text form).
    pub fn len(&self) -> usize {
        self.inputs.len() + self.poses.len() + self.differences.len()
    }

    /// Every change, in the order every output lists them.
    pub fn changes(&self) -> impl Iterator<Item = Change<'_>> {
        self.inputs.iter().map(Change::Input).chain(self.poses.iter().map(Change::Pose)).chain(self.differences.iter().map(Change::Value))
    }

    pub fn counts(&self) -> Counts {
        let tables: BTreeSet<&str> = self.differences.iter().map(|d| d.table.as_str()).collect();
        let rows: BTreeSet<(&str, &str)> = self.differences.iter().filter_map(|d| Some((d.table.as_str(), d.row.as_deref()?))).collect();
        Counts {
            tables: tables.len(),
            rows: rows.len(),
            fields: self.differences.iter().filter(|d| d.field.is_some()).count(),
            outside_uncertainty: self.differences.iter().filter(|d| d.outside_uncertainty()).count(),
            poses: self.poses.len(),
            inputs: self.inputs.len(),
        }
    }

    /// The line every output starts its list with: how much changed, or `no differences`.
    pub fn count_line(&self) -> String {
        if self.is_empty() {
            return "no differences".into();
        }
        let c = self.counts();
        format!(
            "changed: {}, {}, {} ({} outside the run's own uncertainty), {}, {}",
            plural(c.tables, "table", "tables"),
            plural(c.rows, "row", "rows"),
            plural(c.fields, "field", "fields"),
            c.outside_uncertainty,
            plural(c.poses, "pose", "poses"),
            plural(c.inputs, "input file", "input files"),
        )
    }
}

/// A pose change's size as printed: fixed decimals down to a micrometre or microradian,
/// below that three significant digits, so a change just over the tolerance still shows.
pub fn amount(x: f64) -> String {
    if x == 0.0 || x.abs() >= 1e-3 { format!("{x:.6}") } else { format!("{x:.3e}") }
}

/// The value as printed: strings without quotes, numbers as serde_json writes them.
pub fn show(v: Option<&Value>) -> String {
    match v {
        None => "(none)".into(),
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    }
}

/// Load both folders and compare them.
pub fn diff_folders(old: &Path, new: &Path, tol: &Tolerances) -> Result<Comparison, DiffError> {
    tol.validate()?;
    let a = load(old)?;
    let b = load(new)?;
    if a.kind != b.kind {
        return Err(DiffError::KindMismatch { old: old.to_path_buf(), new: new.to_path_buf(), old_kind: a.kind.name(), new_kind: b.kind.name() });
    }
    Ok(compare(&a, &b, tol))
}

/// Inputs matched by their path in the manifest (relative to the experiment file, so the
/// same for a run written anywhere).
fn compare_inputs(old: &Identity, new: &Identity) -> Vec<InputChange> {
    let paths: BTreeSet<&String> = old.inputs.keys().chain(new.inputs.keys()).collect();
    paths
        .into_iter()
        .filter_map(|path| {
            let (o, n) = (old.inputs.get(path), new.inputs.get(path));
            (o != n).then(|| InputChange { path: path.clone(), old_sha256: o.cloned(), new_sha256: n.cloned() })
        })
        .collect()
}

/// Half-widths of the old run's site-bootstrap intervals of the mean, by variant.
fn bootstrap_half_widths(report: &Report) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    let Some(rows) = report.tables.get("uncertainty") else { return out };
    for fields in rows.values() {
        let lo = fields.get("mean_ci.0").and_then(|l| l.value.as_f64());
        let hi = fields.get("mean_ci.1").and_then(|l| l.value.as_f64());
        let variant = fields.values().find_map(|l| l.variant.clone());
        if let (Some(lo), Some(hi), Some(v)) = (lo, hi, variant) {
            out.insert(v, (hi - lo).abs() / 2.0);
        }
    }
    out
}

pub fn compare(a: &Report, b: &Report, tol: &Tolerances) -> Comparison {
    let half_widths = bootstrap_half_widths(a);
    let mut differences = Vec::new();
    let tables: BTreeSet<&String> = a.tables.keys().chain(b.tables.keys()).collect();
    for table in tables {
        let (old_rows, new_rows) = match (a.tables.get(table), b.tables.get(table)) {
            (Some(o), Some(n)) => (o, n),
            (o, _) => {
                let kind = if o.is_some() { DiffKind::Removed } else { DiffKind::Added };
                differences.push(Difference { table: table.clone(), row: None, field: None, kind, old: None, new: None, uncertainty: None });
                continue;
            }
        };
        let rows: BTreeSet<&String> = old_rows.keys().chain(new_rows.keys()).collect();
        for row in rows {
            let (old_fields, new_fields) = match (old_rows.get(row), new_rows.get(row)) {
                (Some(o), Some(n)) => (o, n),
                (o, _) => {
                    let kind = if o.is_some() { DiffKind::Removed } else { DiffKind::Added };
                    differences.push(Difference { table: table.clone(), row: Some(row.clone()), field: None, kind, old: None, new: None, uncertainty: None });
                    continue;
                }
            };
            let fields: BTreeSet<&String> = old_fields.keys().chain(new_fields.keys()).collect();
            for field in fields {
                let (o, n) = (old_fields.get(field), new_fields.get(field));
                let kind = match (o, n) {
                    (Some(o), Some(n)) if same(&o.value, &n.value, tol.for_field(table, field)) => continue,
                    (Some(_), Some(_)) => DiffKind::Changed,
                    (Some(_), None) => DiffKind::Removed,
                    (None, _) => DiffKind::Added,
                };
                let uncertainty = match (kind, o, n) {
                    (DiffKind::Changed, Some(o), Some(n)) => judge(field, o, n, &half_widths),
                    _ => None,
                };
                differences.push(Difference {
                    table: table.clone(),
                    row: Some(row.clone()),
                    field: Some(field.clone()),
                    kind,
                    old: o.map(|l| l.value.clone()),
                    new: n.map(|l| l.value.clone()),
                    uncertainty,
                });
            }
        }
    }
    // A stable sort: key order within each group.
    differences.sort_by_key(Difference::group);
    Comparison {
        old: a.identity.clone(),
        new: b.identity.clone(),
        inputs: compare_inputs(&a.identity, &b.identity),
        poses: poses::compare(&a.poses, &b.poses, tol),
        differences,
    }
}

fn judge(field: &str, o: &Leaf, n: &Leaf, half_widths: &BTreeMap<String, f64>) -> Option<Uncertainty> {
    let (old, new) = (o.value.as_f64()?, n.value.as_f64()?);
    let leaf = field.rsplit('.').next().unwrap_or(field);
    if leaf == "mean_mm" {
        let half_width = *half_widths.get(o.variant.as_ref()?)?;
        return Some(Uncertainty::Bootstrap { half_width, within: (new - old).abs() <= half_width });
    }
    let (lo, hi) = o.ci?;
    Some(Uncertainty::Rate { lo, hi, within: (lo..=hi).contains(&new) })
}

/// Integers, booleans, strings and nulls compare exactly; two numbers of which either is
/// a float compare within `atol + rtol |old|`.
fn same(old: &Value, new: &Value, (atol, rtol): (f64, f64)) -> bool {
    match (old, new) {
        (Value::Number(o), Value::Number(n)) => {
            if !o.is_f64() && !n.is_f64() {
                return o == n;
            }
            match (o.as_f64(), n.as_f64()) {
                (Some(o), Some(n)) => (n - o).abs() <= atol + rtol * o.abs(),
                _ => false,
            }
        }
        _ => old == new,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(v: Value) -> Vec<(String, String)> {
        flatten(&v).into_iter().flat_map(|(row, fields)| fields.into_keys().map(move |f| (row.clone(), f))).collect()
    }

    #[test]
    fn rows_are_keyed_by_their_identifying_field_else_their_index() {
        let v = serde_json::json!({"rows": [{"variant": "a", "x": 1}, {"site": "P01", "x": 2}, {"x": 3}], "resamples": 5});
        let expected = [("-", "resamples"), ("2", "x"), ("P01", "site"), ("P01", "x"), ("a", "variant"), ("a", "x")];
        assert_eq!(keys(v), expected.map(|(r, f)| (r.to_string(), f.to_string())));
    }

    #[test]
    fn shared_keys_add_table_and_field_then_an_occurrence() {
        let items = serde_json::json!([
            {"variant": "a", "table": "table1", "field": "r"},
            {"variant": "a", "table": "table2", "field": "r"},
            {"variant": "b"}, {"variant": "b"}
        ]);
        assert_eq!(row_keys(items.as_array().unwrap()), ["a/table1/r", "a/table2/r", "b#1", "b#2"]);
    }

    #[test]
    fn nested_arrays_and_empty_containers_are_fields() {
        let v = serde_json::json!({"rows": [{"variant": "a", "ci": [1.0, 2.0], "subsets": [{"id": "s1", "m": 0.5}], "notes": []}]});
        let fields: Vec<String> = keys(v).into_iter().map(|(_, f)| f).collect();
        assert_eq!(fields, ["ci.0", "ci.1", "notes", "subsets.s1.id", "subsets.s1.m", "variant"]);
    }

    #[test]
    fn integers_compare_exactly_and_floats_within_tolerance() {
        let tol = (0.5, 0.0);
        assert!(!same(&serde_json::json!(3), &serde_json::json!(4), tol));
        assert!(same(&serde_json::json!(3.0), &serde_json::json!(3.4), tol));
        assert!(!same(&serde_json::json!(true), &serde_json::json!(false), (1e9, 1e9)));
        assert!(!same(&serde_json::json!(null), &serde_json::json!(0.0), tol));
    }

    #[test]
    fn the_most_specific_override_applies() {
        let mut t = Tolerances::default();
        t.fields.insert("table2.mean_mm".into(), FieldTolerance { atol: Some(0.1), rtol: None });
        t.fields.insert("uncertainty.mean_ci".into(), FieldTolerance { atol: None, rtol: Some(0.2) });
        assert_eq!(t.for_field("table2", "mean_mm"), (0.1, 1e-9));
        assert_eq!(t.for_field("uncertainty", "mean_ci.0"), (1e-9, 0.2));
        assert_eq!(t.for_field("table1", "mean_mm"), (1e-9, 1e-9));
        assert_eq!(t.with_flags(Some(0.3), None).for_field("table2", "mean_mm"), (0.3, 1e-9));
    }
}
