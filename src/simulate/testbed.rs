//! The testbed file (`experiments/<id>-testbed.toml`): the robot, its drawn error sizes,
//! where it stands, the sites, how often each phase seats at which sites, and the peg
//! trials. Paths are relative to the file; unknown keys are errors; every error names the
//! file, the line and column (or the site file's line), the field and what was expected.
//! The site file is a `sites.csv` and is read as every dataset's is (`crate::data`).

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::error::SimulateError;
use crate::data::model::Site;
use crate::data::sites::parse_sites;
use crate::source_location::{line_column, toml_error_location};

/// The gripper rotations about z at which every site is tried.
pub const ROTATIONS_DEG: [f64; 2] = [0.0, 90.0];

/// The robot models the simulator knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotModel {
    Ur5,
}

impl RobotModel {
    pub fn as_str(self) -> &'static str {
        match self {
            RobotModel::Ur5 => "ur5",
        }
    }
}

/// The true pose of the robot base frame R in N: `Trans(x, y, z) · Rz(yaw) · Ry(tilt_y) · Rx(tilt_x)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasePose {
    pub x_mm: f64,
    pub y_mm: f64,
    pub z_mm: f64,
    pub yaw_deg: f64,
    pub tilt_x_deg: f64,
    pub tilt_y_deg: f64,
}

/// Standard deviations of the drawn errors and noises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSizes {
    /// Joint zero offsets (rad), per joint.
    pub joint_offset_rad: f64,
    /// DH lengths a and d (mm), per link.
    pub link_length_mm: f64,
    /// DH twists α (rad), per link.
    pub twist_rad: f64,
    /// Tool point in the flange frame (mm), per axis.
    pub tool_offset_mm: f64,
    /// Breadboard height error (mm), one draw per site.
    pub flatness_mm: f64,
    /// Breadboard bow (mm): a dome over the plate, centre this far above the corners.
    pub bow_mm: f64,
    /// Lateral offset of the collimator from the hole's nominal centre (mm), per axis in
    /// the plate plane, one draw per site: the 3-D printed collimator sits in an M6 hole
    /// with clearance and is placed once per site, so every seating there shares it.
    pub collimator_mm: f64,
    /// Where the stylus tip settles in the collimator (mm), per axis and seating.
    pub seating_mm: f64,
    /// Joint encoder reading noise (rad), per joint and seating.
    pub encoder_rad: f64,
}

/// The seatings of one phase: `reps` at each of `sites` (in site-file order).
#[derive(Debug, Clone, PartialEq)]
pub struct PhasePlan {
    pub name: String,
    pub reps: u32,
    pub sites: Vec<String>,
}

/// The peg-in-hole trials (Section V): every variant x site x rotation {0, 90} x rep.
#[derive(Debug, Clone, PartialEq)]
pub struct PegPlan {
    /// The experiment whose variants are tried (resolved path; read by the caller).
    pub experiment: PathBuf,
    pub reps: u32,
    /// Capture tolerance along the gripper's actuation axis (the stiff one), mm.
    pub tolerance_actuation_mm: f64,
    /// Capture tolerance across it, mm.
    pub tolerance_orthogonal_mm: f64,
    /// Lateral trial-to-trial misalignment (mm), per axis.
    pub trial_noise_mm: f64,
    /// Fixed success counts per variant, in variant-id order; `None` uses the capture model.
    pub match_successes: Option<Vec<(String, u32)>>,
}

/// One arm of a testbed: what it is, where it stands, and the sizes of its own errors.
#[derive(Debug, Clone, PartialEq)]
pub struct TestbedRobot {
    /// Its name in `seatings.csv`'s `robot` column; `None` for the one robot of a `[robot]`
    /// testbed, whose dataset has no such column.
    pub id: Option<String>,
    pub model: RobotModel,
    /// Nominal tool point along the flange z axis (mm).
    pub tool_length_mm: f64,
    pub base: BasePose,
    /// The robot's own `errors`, each replacing the testbed's `[errors]` value for this
    /// arm ([`Testbed::arm_sizes`]).
    pub own: ArmSizes,
}

/// An arm's own error sizes; `None` takes the testbed's. The plate's bow, flatness and
/// collimator sizes are not among them: one plate.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ArmSizes {
    pub joint_offset_rad: Option<f64>,
    pub link_length_mm: Option<f64>,
    pub twist_rad: Option<f64>,
    pub tool_offset_mm: Option<f64>,
    pub seating_mm: Option<f64>,
    pub encoder_rad: Option<f64>,
}

/// A checked testbed.
#[derive(Debug, Clone, PartialEq)]
pub struct Testbed {
    /// The testbed file as given.
    pub path: PathBuf,
    pub id: String,
    pub description: String,
    /// What of the testbed was tuned toward published numbers, in words (a disclosure the
    /// dataset's README and provenance carry).
    pub tuning: Option<String>,
    pub seed: u64,
    /// The arms, in file order (at least one). The first one's streams are those of a
    /// one-robot testbed, so adding an arm leaves the first arm's draws as they were.
    pub robots: Vec<TestbedRobot>,
    /// The `[errors]` table: the plate's sizes and every arm's default sizes.
    pub errors: ErrorSizes,
    pub sites_path: PathBuf,
    pub sites: Vec<Site>,
    pub phases: Vec<PhasePlan>,
    pub peg: Option<PegPlan>,
    /// The paper's numbers, copied into the dataset when given.
    pub published: Option<PathBuf>,
    /// Non-fatal findings in the site file (ignored extra columns).
    pub warnings: Vec<String>,
}

/// A testbed file: `robot` is one `[robot]` table (with `[base]` beside it) or several
/// `[[robot]]` tables (each with its own `id` and `base`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTestbed<R> {
    testbed: RawHeader,
    robot: R,
    base: Option<RawBase>,
    errors: RawErrors,
    phase: Vec<RawPhase>,
    peg: Option<RawPeg>,
}

/// One of several `[[robot]]` tables.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArm {
    id: Spanned<String>,
    model: Spanned<String>,
    tool_length_mm: Spanned<f64>,
    base: RawBase,
    errors: Option<RawArmErrors>,
}

/// An arm's own error sizes, each replacing the `[errors]` value for that arm.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArmErrors {
    joint_offset_rad: Option<Spanned<f64>>,
    link_length_mm: Option<Spanned<f64>>,
    twist_rad: Option<Spanned<f64>>,
    tool_offset_mm: Option<Spanned<f64>>,
    seating_mm: Option<Spanned<f64>>,
    encoder_rad: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    id: Spanned<String>,
    description: String,
    tuning: Option<String>,
    seed: u64,
    sites: Spanned<String>,
    published: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    model: Spanned<String>,
    tool_length_mm: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBase {
    x_mm: Spanned<f64>,
    y_mm: Spanned<f64>,
    z_mm: Spanned<f64>,
    yaw_deg: Spanned<f64>,
    tilt_x_deg: Option<Spanned<f64>>,
    tilt_y_deg: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawErrors {
    joint_offset_rad: Spanned<f64>,
    link_length_mm: Spanned<f64>,
    twist_rad: Spanned<f64>,
    tool_offset_mm: Spanned<f64>,
    flatness_mm: Spanned<f64>,
    bow_mm: Spanned<f64>,
    collimator_mm: Spanned<f64>,
    seating_mm: Spanned<f64>,
    encoder_rad: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPhase {
    name: Spanned<String>,
    reps: Spanned<u32>,
    sites: Option<Vec<Spanned<String>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPeg {
    experiment: Spanned<String>,
    reps: Spanned<u32>,
    tolerance_actuation_mm: Spanned<f64>,
    tolerance_orthogonal_mm: Spanned<f64>,
    trial_noise_mm: Spanned<f64>,
    match_successes: Option<BTreeMap<String, Spanned<u32>>>,
}

/// Builds errors that point into the testbed text.
struct Locator<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Locator<'_> {
    fn field(&self, span: Range<usize>, field: &str, expected: impl Into<String>) -> SimulateError {
        let (line, column) = line_column(self.text, span.start);
        SimulateError::Field { path: self.path.to_path_buf(), line, column, field: field.to_string(), expected: expected.into() }
    }

    /// A table the file lacks has no place of its own: the message points at line 1.
    fn absent(&self, field: &str, expected: &str) -> SimulateError {
        self.field(0..0, field, expected)
    }

    fn finite(&self, value: &Spanned<f64>, field: &str) -> Result<f64, SimulateError> {
        let v = *value.get_ref();
        if v.is_finite() { Ok(v) } else { Err(self.field(value.span(), field, format!("a finite number, found {v}"))) }
    }

    fn non_negative(&self, value: &Spanned<f64>, field: &str) -> Result<f64, SimulateError> {
        let v = self.finite(value, field)?;
        if v >= 0.0 { Ok(v) } else { Err(self.field(value.span(), field, format!("a standard deviation >= 0, found {v}"))) }
    }

    fn positive(&self, value: &Spanned<f64>, field: &str) -> Result<f64, SimulateError> {
        let v = self.finite(value, field)?;
        if v > 0.0 { Ok(v) } else { Err(self.field(value.span(), field, format!("a number > 0, found {v}"))) }
    }

    fn model(&self, model: &Spanned<String>) -> Result<RobotModel, SimulateError> {
        match model.get_ref().as_str() {
            "ur5" => Ok(RobotModel::Ur5),
            other => Err(self.field(model.span(), "robot.model", format!("one of \"ur5\", found {other:?}"))),
        }
    }

    /// A base pose; `table` prefixes the field names (`base`, `robot.base`).
    fn base(&self, base: &RawBase, table: &str) -> Result<BasePose, SimulateError> {
        let finite = |value: &Spanned<f64>, key: &str| self.finite(value, &format!("{table}.{key}"));
        let optional = |value: &Option<Spanned<f64>>, key: &str| value.as_ref().map_or(Ok(0.0), |v| finite(v, key));
        Ok(BasePose {
            x_mm: finite(&base.x_mm, "x_mm")?,
            y_mm: finite(&base.y_mm, "y_mm")?,
            z_mm: finite(&base.z_mm, "z_mm")?,
            yaw_deg: finite(&base.yaw_deg, "yaw_deg")?,
            tilt_x_deg: optional(&base.tilt_x_deg, "tilt_x_deg")?,
            tilt_y_deg: optional(&base.tilt_y_deg, "tilt_y_deg")?,
        })
    }

    fn safe_text(&self, value: &Spanned<String>, field: &str) -> Result<String, SimulateError> {
        let text = value.get_ref();
        if is_safe_text(text) {
            Ok(text.clone())
        } else {
            Err(self.field(value.span(), field, format!("a non-empty name without comma, quote or line break, not starting with = + - @, found {text:?}")))
        }
    }
}

/// Whether `text` can be a CSV cell as it is: non-empty, nothing to quote, nothing a
/// spreadsheet would evaluate.
pub fn is_safe_text(text: &str) -> bool {
    !text.is_empty() && text.trim() == text && !text.chars().any(|c| matches!(c, ',' | '"' | '\n' | '\r')) && !text.starts_with(['=', '+', '-', '@'])
}

impl Testbed {
    /// The sizes `robot`'s draws use: the testbed's `[errors]` with the robot's own over them.
    pub fn arm_sizes(&self, robot: &TestbedRobot) -> ErrorSizes {
        let (e, own) = (&self.errors, &robot.own);
        ErrorSizes {
            joint_offset_rad: own.joint_offset_rad.unwrap_or(e.joint_offset_rad),
            link_length_mm: own.link_length_mm.unwrap_or(e.link_length_mm),
            twist_rad: own.twist_rad.unwrap_or(e.twist_rad),
            tool_offset_mm: own.tool_offset_mm.unwrap_or(e.tool_offset_mm),
            seating_mm: own.seating_mm.unwrap_or(e.seating_mm),
            encoder_rad: own.encoder_rad.unwrap_or(e.encoder_rad),
            ..*e
        }
    }

    /// Reads and checks a testbed file and its site file.
    pub fn load(path: &Path) -> Result<Testbed, SimulateError> {
        let bytes = read(path)?;
        let text = std::str::from_utf8(&bytes).map_err(|e| not_utf8_toml(path, &bytes, e))?;
        Testbed::parse(text, path)
    }

    /// Checks testbed text that was read from `path` (the site file is read relative to it).
    pub fn parse(text: &str, path: &Path) -> Result<Testbed, SimulateError> {
        let toml_error = |error: toml::de::Error| {
            let (line, column, message) = toml_error_location(text, &error);
            SimulateError::Toml { path: path.to_path_buf(), line, column, message }
        };
        // `[[robot]]` makes an array: peek at the shape, then read the file as that shape.
        let several = matches!(toml::from_str::<toml::Table>(text).map_err(toml_error)?.get("robot"), Some(toml::Value::Array(_)));
        if several {
            let raw: RawTestbed<Vec<RawArm>> = toml::from_str(text).map_err(toml_error)?;
            Testbed::check(raw, text, path, |at, raw| {
                if let Some(base) = &raw.base {
                    return Err(at.field(base.x_mm.span(), "base", "no [base] table when the testbed has [[robot]] tables (each has its own `base`)"));
                }
                if raw.robot.is_empty() {
                    return Err(at.absent("robot", "at least one [[robot]] table"));
                }
                let mut robots: Vec<TestbedRobot> = Vec::new();
                for arm in &raw.robot {
                    let id = at.safe_text(&arm.id, "robot.id")?;
                    if robots.iter().any(|r| r.id.as_deref() == Some(id.as_str())) {
                        return Err(at.field(arm.id.span(), "robot.id", format!("a robot id used once, found {id:?} twice")));
                    }
                    let mut own = ArmSizes::default();
                    if let Some(sizes) = &arm.errors {
                        let size = |value: &Option<Spanned<f64>>, field: &str| value.as_ref().map(|v| at.non_negative(v, field)).transpose();
                        own = ArmSizes {
                            joint_offset_rad: size(&sizes.joint_offset_rad, "robot.errors.joint_offset_rad")?,
                            link_length_mm: size(&sizes.link_length_mm, "robot.errors.link_length_mm")?,
                            twist_rad: size(&sizes.twist_rad, "robot.errors.twist_rad")?,
                            tool_offset_mm: size(&sizes.tool_offset_mm, "robot.errors.tool_offset_mm")?,
                            seating_mm: size(&sizes.seating_mm, "robot.errors.seating_mm")?,
                            encoder_rad: size(&sizes.encoder_rad, "robot.errors.encoder_rad")?,
                        };
                    }
                    robots.push(TestbedRobot {
                        id: Some(id),
                        model: at.model(&arm.model)?,
                        tool_length_mm: at.finite(&arm.tool_length_mm, "robot.tool_length_mm")?,
                        base: at.base(&arm.base, "robot.base")?,
                        own,
                    });
                }
                Ok(robots)
            })
        } else {
            let raw: RawTestbed<RawRobot> = toml::from_str(text).map_err(toml_error)?;
            Testbed::check(raw, text, path, |at, raw| {
                let Some(base) = &raw.base else {
                    return Err(at.absent("base", "a [base] table beside [robot]"));
                };
                Ok(vec![TestbedRobot {
                    id: None,
                    model: at.model(&raw.robot.model)?,
                    tool_length_mm: at.finite(&raw.robot.tool_length_mm, "robot.tool_length_mm")?,
                    base: at.base(base, "base")?,
                    own: ArmSizes::default(),
                }])
            })
        }
    }

    /// Checks the parts common to both shapes; `robots` checks the arms.
    fn check<R>(
        raw: RawTestbed<R>,
        text: &str,
        path: &Path,
        robots: impl FnOnce(&Locator, &RawTestbed<R>) -> Result<Vec<TestbedRobot>, SimulateError>,
    ) -> Result<Testbed, SimulateError> {
        let at = Locator { path, text };
        let folder = path.parent().unwrap_or_else(|| Path::new(""));

        let id = at.safe_text(&raw.testbed.id, "testbed.id")?;
        let e = &raw.errors;
        let errors = ErrorSizes {
            joint_offset_rad: at.non_negative(&e.joint_offset_rad, "errors.joint_offset_rad")?,
            link_length_mm: at.non_negative(&e.link_length_mm, "errors.link_length_mm")?,
            twist_rad: at.non_negative(&e.twist_rad, "errors.twist_rad")?,
            tool_offset_mm: at.non_negative(&e.tool_offset_mm, "errors.tool_offset_mm")?,
            flatness_mm: at.non_negative(&e.flatness_mm, "errors.flatness_mm")?,
            bow_mm: at.non_negative(&e.bow_mm, "errors.bow_mm")?,
            collimator_mm: at.non_negative(&e.collimator_mm, "errors.collimator_mm")?,
            seating_mm: at.non_negative(&e.seating_mm, "errors.seating_mm")?,
            encoder_rad: at.non_negative(&e.encoder_rad, "errors.encoder_rad")?,
        };
        let robots = robots(&at, &raw)?;

        let sites_path = folder.join(raw.testbed.sites.get_ref());
        let mut warnings = Vec::new();
        let sites = read_sites(&sites_path, &mut warnings)?;
        let site_ids: BTreeSet<&str> = sites.iter().map(|s| s.id.as_str()).collect();

        if raw.phase.is_empty() {
            return Err(at.absent("phase", "at least one [[phase]] table"));
        }
        let mut phases: Vec<PhasePlan> = Vec::new();
        for phase in &raw.phase {
            let name = at.safe_text(&phase.name, "phase.name")?;
            if phases.iter().any(|p| p.name == name) {
                return Err(at.field(phase.name.span(), "phase.name", format!("a phase name used once, found {name:?} twice")));
            }
            let reps = *phase.reps.get_ref();
            if reps == 0 {
                return Err(at.field(phase.reps.span(), "phase.reps", "a positive number of reps"));
            }
            let chosen = match &phase.sites {
                None => sites.iter().map(|s| s.id.clone()).collect(),
                Some(listed) => {
                    let mut chosen = BTreeSet::new();
                    for site in listed {
                        if !site_ids.contains(site.get_ref().as_str()) {
                            return Err(at.field(site.span(), "phase.sites", format!("a site of {}, found {:?}", sites_path.display(), site.get_ref())));
                        }
                        if !chosen.insert(site.get_ref().as_str()) {
                            return Err(at.field(site.span(), "phase.sites", format!("each site once, found {:?} twice", site.get_ref())));
                        }
                    }
                    if chosen.is_empty() {
                        return Err(at.field(phase.name.span(), "phase.sites", "at least one site (omit `sites` for all)"));
                    }
                    sites.iter().filter(|s| chosen.contains(s.id.as_str())).map(|s| s.id.clone()).collect()
                }
            };
            phases.push(PhasePlan { name, reps, sites: chosen });
        }

        if let (Some(peg), true) = (&raw.peg, robots.len() > 1) {
            // A peg trial names a variant and a site, not a robot.
            return Err(at.field(peg.experiment.span(), "peg", "no [peg] table in a testbed with several robots (peg trials are of one robot)"));
        }
        let peg = raw.peg.as_ref().map(|peg| check_peg(&at, peg, folder, sites.len())).transpose()?;
        Ok(Testbed {
            path: path.to_path_buf(),
            id,
            description: raw.testbed.description.clone(),
            tuning: raw.testbed.tuning.clone(),
            seed: raw.testbed.seed,
            robots,
            errors,
            sites_path,
            sites,
            phases,
            peg,
            published: raw.testbed.published.as_ref().map(|p| folder.join(p.get_ref())),
            warnings,
        })
    }
}

fn check_peg(at: &Locator, peg: &RawPeg, folder: &Path, site_count: usize) -> Result<PegPlan, SimulateError> {
    let reps = *peg.reps.get_ref();
    if reps == 0 {
        return Err(at.field(peg.reps.span(), "peg.reps", "a positive number of reps"));
    }
    let trials = site_count as u64 * ROTATIONS_DEG.len() as u64 * u64::from(reps);
    let match_successes = match &peg.match_successes {
        None => None,
        Some(counts) => {
            let mut checked = Vec::new();
            for (variant, count) in counts {
                if !is_safe_text(variant) {
                    return Err(at.field(
                        count.span(),
                        "peg.match_successes",
                        format!("a variant id without comma, quote or line break, not starting with = + - @, found {variant:?}"),
                    ));
                }
                if u64::from(*count.get_ref()) > trials {
                    return Err(at.field(
                        count.span(),
                        &format!("peg.match_successes.{variant}"),
                        format!("at most {trials} successes (sites x 2 rotations x reps), found {}", count.get_ref()),
                    ));
                }
                checked.push((variant.clone(), *count.get_ref()));
            }
            Some(checked)
        }
    };
    Ok(PegPlan {
        experiment: folder.join(peg.experiment.get_ref()),
        reps,
        tolerance_actuation_mm: at.positive(&peg.tolerance_actuation_mm, "peg.tolerance_actuation_mm")?,
        tolerance_orthogonal_mm: at.positive(&peg.tolerance_orthogonal_mm, "peg.tolerance_orthogonal_mm")?,
        trial_noise_mm: at.non_negative(&peg.trial_noise_mm, "peg.trial_noise_mm")?,
        match_successes,
    })
}

/// Reads a site file as the data layer reads a dataset's `sites.csv`; its ids also become
/// CSV cells of the simulated files, so they must be safe as they are.
pub fn read_sites(path: &Path, warnings: &mut Vec<String>) -> Result<Vec<Site>, SimulateError> {
    let bytes = read(path)?;
    if let Err(e) = std::str::from_utf8(&bytes) {
        return Err(not_utf8_csv(path, &bytes, e));
    }
    let sites = parse_sites(path, &bytes, warnings)?;
    for (row, site) in sites.iter().enumerate() {
        if !is_safe_text(&site.id) {
            return Err(SimulateError::SiteFile {
                path: path.to_path_buf(),
                // The header is line 1 and each site is one row.
                line: row + 2,
                field: "site".into(),
                expected: format!("an id without comma, quote or line break, not starting with = + - @, found {:?}", site.id),
            });
        }
    }
    Ok(sites)
}

fn read(path: &Path) -> Result<Vec<u8>, SimulateError> {
    std::fs::read(path).map_err(|source| SimulateError::Read { path: path.to_path_buf(), source })
}

/// The text before the first byte that is not UTF-8, and that byte.
fn valid_prefix(bytes: &[u8], error: std::str::Utf8Error) -> (&str, u8) {
    let valid = &bytes[..error.valid_up_to()];
    // `valid_up_to` marks where valid UTF-8 ends, so the prefix always decodes.
    let prefix = std::str::from_utf8(valid).unwrap_or_default();
    (prefix, bytes.get(error.valid_up_to()).copied().unwrap_or(0))
}

/// A testbed file that is not UTF-8: the line and column of the first bad byte and the
/// key it belongs to (`table.key` as far as the text before it tells).
fn not_utf8_toml(path: &Path, bytes: &[u8], error: std::str::Utf8Error) -> SimulateError {
    let (prefix, byte) = valid_prefix(bytes, error);
    let (line, column) = line_column(prefix, prefix.len());
    let line_start = prefix.rfind('\n').map_or(0, |i| i + 1);
    let key = prefix[line_start..].split_once('=').map(|(key, _)| key.trim().trim_matches('"')).filter(|key| !key.is_empty() && !key.starts_with('#'));
    let table = prefix[..line_start].lines().rev().map(str::trim).find(|l| l.starts_with('[')).map(|l| l.trim_matches(|c| c == '[' || c == ']').trim());
    let field = match (table, key) {
        (Some(table), Some(key)) => format!("{table}.{key}"),
        (None, Some(key)) => key.to_string(),
        (Some(table), None) => table.to_string(),
        (None, None) => "(file)".to_string(),
    };
    SimulateError::Field { path: path.to_path_buf(), line, column, field, expected: format!("UTF-8 text, found the byte 0x{byte:02x}") }
}

/// A site file that is not UTF-8: the line of the first bad byte and its column's name.
fn not_utf8_csv(path: &Path, bytes: &[u8], error: std::str::Utf8Error) -> SimulateError {
    let (prefix, byte) = valid_prefix(bytes, error);
    let line = prefix.matches('\n').count() + 1;
    let line_start = prefix.rfind('\n').map_or(0, |i| i + 1);
    let cell = prefix[line_start..].matches(',').count();
    let field = if line == 1 {
        "header".to_string()
    } else {
        prefix.lines().next().and_then(|header| header.split(',').nth(cell)).map_or_else(|| format!("column {}", cell + 1), |name| name.trim().to_string())
    };
    SimulateError::SiteFile { path: path.to_path_buf(), line, field, expected: format!("UTF-8 text, found the byte 0x{byte:02x}") }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Every error size of the testbed and of each of its arms set to `sizes`.
    pub fn set_errors(testbed: &mut Testbed, sizes: ErrorSizes) {
        testbed.errors = sizes;
        for robot in &mut testbed.robots {
            robot.own = ArmSizes::default();
        }
    }

    pub const SITES: &str = "site,x_mm,y_mm,z_mm\nA,0,0,0\nB,200,0,0\nC,0,150,0\nD,200,150,0\n";

    pub const TESTBED: &str = r#"
[testbed]
id = "tiny"
description = "four sites"
seed = 7
sites = "sites.csv"

[robot]
model = "ur5"
tool_length_mm = 150.0

[base]
x_mm = 100.0
y_mm = 650.0
z_mm = 0.0
yaw_deg = -90.0

[errors]
joint_offset_rad = 0.00035
link_length_mm = 0.2
twist_rad = 0.00035
tool_offset_mm = 0.1
flatness_mm = 0.03
bow_mm = 0.05
collimator_mm = 0.05
seating_mm = 0.08
encoder_rad = 0.00002

[[phase]]
name = "registration"
reps = 2
sites = ["C", "A", "B"]

[[phase]]
name = "verification"
reps = 3

[peg]
experiment = "tiny.toml"
reps = 2
tolerance_actuation_mm = 0.8
tolerance_orthogonal_mm = 1.2
trial_noise_mm = 0.1
"#;

    /// Writes a testbed and its site file into a fresh folder and loads it.
    pub fn load_text(testbed: &str, sites: &str) -> (tempfile::TempDir, Result<Testbed, SimulateError>) {
        let folder = tempfile::tempdir().unwrap();
        std::fs::write(folder.path().join("sites.csv"), sites).unwrap();
        let path = folder.path().join("testbed.toml");
        std::fs::write(&path, testbed).unwrap();
        let loaded = Testbed::load(&path);
        (folder, loaded)
    }

    fn error_of(testbed: &str) -> String {
        load_text(testbed, SITES).1.unwrap_err().to_string()
    }

    #[test]
    fn a_valid_testbed_loads_with_phases_in_site_order() {
        let (folder, testbed) = load_text(TESTBED, SITES);
        let testbed = testbed.unwrap();
        assert_eq!(testbed.robots.len(), 1);
        assert_eq!((testbed.robots[0].model, testbed.robots[0].id.as_deref()), (RobotModel::Ur5, None));
        assert_eq!(testbed.robots[0].own, ArmSizes::default());
        assert_eq!(testbed.sites.len(), 4);
        assert_eq!(testbed.phases[0].sites, ["A", "B", "C"]);
        assert_eq!(testbed.phases[1].sites, ["A", "B", "C", "D"]);
        assert_eq!(testbed.robots[0].base.tilt_x_deg, 0.0);
        let peg = testbed.peg.unwrap();
        assert_eq!(peg.experiment, folder.path().join("tiny.toml"));
        assert_eq!(peg.match_successes, None);
    }

    #[test]
    fn unknown_robot_is_an_error_with_position() {
        let message = error_of(&TESTBED.replace("model = \"ur5\"", "model = \"ur10\""));
        assert!(message.contains("testbed.toml:9:9: field `robot.model`: expected one of \"ur5\", found \"ur10\""), "{message}");
    }

    #[test]
    fn negative_noise_is_an_error() {
        let message = error_of(&TESTBED.replace("seating_mm = 0.08", "seating_mm = -0.08"));
        assert!(message.contains("field `errors.seating_mm`: expected a standard deviation >= 0, found -0.08"), "{message}");
        assert!(message.contains(":26:14:"), "{message}");
    }

    #[test]
    fn nan_is_an_error() {
        let message = error_of(&TESTBED.replace("x_mm = 100.0", "x_mm = nan"));
        assert!(message.contains("field `base.x_mm`: expected a finite number"), "{message}");
    }

    #[test]
    fn unknown_key_is_an_error_with_line() {
        let message = error_of(&TESTBED.replace("yaw_deg = -90.0", "yaw_deg = -90.0\nroll_deg = 1.0"));
        assert!(message.contains("testbed.toml:17:1: unknown field `roll_deg`"), "{message}");
    }

    #[test]
    fn unknown_and_repeated_sites_are_errors() {
        let message = error_of(&TESTBED.replace("[\"C\", \"A\", \"B\"]", "[\"C\", \"Z\"]"));
        assert!(message.contains("field `phase.sites`: expected a site of") && message.contains("found \"Z\""), "{message}");
        let message = error_of(&TESTBED.replace("[\"C\", \"A\", \"B\"]", "[\"C\", \"C\"]"));
        assert!(message.contains("each site once, found \"C\" twice"), "{message}");
    }

    #[test]
    fn match_count_above_the_trials_is_an_error() {
        let text = format!("{TESTBED}match_successes = {{ small-3pt = 16, large-3pt = 17 }}\n");
        let message = error_of(&text);
        assert!(message.contains("field `peg.match_successes.large-3pt`: expected at most 16 successes"), "{message}");
    }

    #[test]
    fn site_file_errors_name_the_line_and_field() {
        let error = |sites: &str| load_text(TESTBED, sites).1.unwrap_err().to_string();
        let message = error("site,x_mm,y_mm,z_mm\nA,0,0,0\nB,abc,0,0\n");
        assert!(message.ends_with("sites.csv: line 3, column `x_mm`: expected a finite number, found `abc`"), "{message}");
        let message = error("site,x_mm,y_mm\nA,0,0\n");
        assert!(message.ends_with("sites.csv: line 1 (header): missing column `z_mm` (expected columns: site,x_mm,y_mm,z_mm)"), "{message}");
        let message = error("site,x_mm,y_mm,z_mm\nA,0,0,0\nA,1,0,0\n");
        assert!(message.ends_with("sites.csv: line 3: duplicate site A (first on line 2)"), "{message}");
        let message = error("site,x_mm,y_mm,z_mm\nA,0,0,0\n=cmd,0,0,0\n");
        assert!(
            message.ends_with("sites.csv: line 3: field `site`: expected an id without comma, quote or line break, not starting with = + - @, found \"=cmd\""),
            "{message}"
        );
    }

    #[test]
    fn a_site_file_with_extra_columns_loads_with_a_warning() {
        let (_, loaded) = load_text(TESTBED, "site,x_mm,y_mm,z_mm,note\nA,0,0,0,corner\nB,200,0,0,\nC,0,150,0,\n");
        let testbed = loaded.unwrap();
        assert_eq!(testbed.sites.len(), 3);
        assert_eq!(testbed.warnings.len(), 1);
        assert!(testbed.warnings[0].ends_with("sites.csv: ignoring unknown column(s) note"), "{:?}", testbed.warnings);
    }

    #[test]
    fn text_that_is_not_utf8_names_the_line_and_field() {
        let folder = tempfile::tempdir().unwrap();
        let sites = folder.path().join("sites.csv");
        std::fs::write(&sites, b"site,x_mm,y_mm,z_mm\nA,0,0,0\nB,1\xff,0,0\n").unwrap();
        let testbed = folder.path().join("testbed.toml");
        std::fs::write(&testbed, TESTBED).unwrap();
        let error = Testbed::load(&testbed).unwrap_err();
        assert!(error.is_input_error());
        assert!(error.to_string().ends_with("sites.csv: line 3: field `x_mm`: expected UTF-8 text, found the byte 0xff"), "{error}");

        let mut bytes = TESTBED.replace("four sites", "four sites \u{1}").into_bytes();
        let at = bytes.iter().position(|&b| b == 1).unwrap();
        bytes[at] = 0xfe;
        std::fs::write(&testbed, bytes).unwrap();
        let error = Testbed::load(&testbed).unwrap_err();
        assert!(error.is_input_error());
        assert!(error.to_string().ends_with("testbed.toml:4:27: field `testbed.description`: expected UTF-8 text, found the byte 0xfe"), "{error}");
    }

    /// The tiny testbed with its `[robot]` and `[base]` as the first of two `[[robot]]`s.
    pub fn two_arms() -> String {
        let one = TESTBED.split("[robot]").next().unwrap();
        let rest = TESTBED.split("[errors]").nth(1).unwrap();
        format!(
            "{one}[[robot]]\nid = \"a\"\nmodel = \"ur5\"\ntool_length_mm = 150.0\nbase = {{ x_mm = 100.0, y_mm = 650.0, z_mm = 0.0, yaw_deg = -90.0 }}\n\n\
             [[robot]]\nid = \"b\"\nmodel = \"ur5\"\ntool_length_mm = 150.0\nbase = {{ x_mm = 100.0, y_mm = -500.0, z_mm = 0.0, yaw_deg = 90.0 }}\nerrors = {{ seating_mm = 0.02 }}\n\n[errors]{rest}"
        )
        .replace("[peg]", "[unused]")
        .split("[unused]")
        .next()
        .unwrap()
        .to_string()
    }

    #[test]
    fn several_robots_load_with_their_own_bases_and_sizes() {
        let (_, testbed) = load_text(&two_arms(), SITES);
        let testbed = testbed.unwrap();
        let ids: Vec<Option<&str>> = testbed.robots.iter().map(|r| r.id.as_deref()).collect();
        assert_eq!(ids, [Some("a"), Some("b")]);
        assert_eq!(testbed.arm_sizes(&testbed.robots[0]), testbed.errors);
        assert_eq!(testbed.arm_sizes(&testbed.robots[1]).seating_mm, 0.02);
        assert_eq!(testbed.arm_sizes(&testbed.robots[1]).bow_mm, testbed.errors.bow_mm);
        assert_eq!(testbed.robots[1].base.y_mm, -500.0);
        assert!(testbed.peg.is_none());
        // A size set by name is every arm's, the arm's own replaced.
        let mut varied = testbed.clone();
        crate::simulate::set_parameter(&mut varied, "errors.seating_mm", 0.3).unwrap();
        assert!(varied.robots.iter().all(|r| varied.arm_sizes(r).seating_mm == 0.3));
    }

    #[test]
    fn bad_robot_tables_are_errors_naming_the_field() {
        let message = error_of(&two_arms().replace("id = \"b\"", "id = \"a\""));
        assert!(message.contains("field `robot.id`: expected a robot id used once, found \"a\" twice"), "{message}");
        let message = error_of(&two_arms().replace("seating_mm = 0.02", "seating_mm = -0.02"));
        assert!(message.contains("field `robot.errors.seating_mm`: expected a standard deviation >= 0"), "{message}");
        let message = error_of(&two_arms().replace("seating_mm = 0.02", "bow_mm = 0.02"));
        assert!(message.contains("unknown field `bow_mm`"), "{message}");
        let message = error_of(&format!("{}\n[base]\nx_mm = 1.0\ny_mm = 1.0\nz_mm = 0.0\nyaw_deg = 0.0\n", two_arms()));
        assert!(message.contains("field `base`: expected no [base] table when the testbed has [[robot]] tables"), "{message}");
        let peg = TESTBED.split("[peg]").nth(1).unwrap();
        let message = error_of(&format!("{}\n[peg]{peg}", two_arms()));
        assert!(message.contains("field `peg`: expected no [peg] table in a testbed with several robots"), "{message}");
        let message = error_of(&TESTBED.replace("[base]\nx_mm = 100.0\ny_mm = 650.0\nz_mm = 0.0\nyaw_deg = -90.0\n", ""));
        assert!(message.contains("field `base`: expected a [base] table beside [robot]"), "{message}");
    }

    #[test]
    fn a_missing_site_file_names_the_path() {
        let message = error_of(&TESTBED.replace("sites = \"sites.csv\"", "sites = \"nowhere.csv\""));
        assert!(message.starts_with("cannot read ") && message.contains("nowhere.csv"), "{message}");
    }
}
