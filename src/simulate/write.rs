//! Writes a simulated dataset folder in the format the README describes: `sites.csv`,
//! `seatings.csv`, `peg_trials.csv` (when there are trials), `dataset.toml`, `README.md`
//! and a copy of the published numbers when the testbed names them. Numbers have fixed
//! formatting so the files are byte-stable, and [`as_written`] rounds a simulation to
//! exactly what the data layer reads back from them. The folder is staged as a report is
//! and moved into place at the end, so an error never leaves a half-written dataset.

use crate::format::fixed;
use crate::toml_text::toml_string;
use std::fmt::Write as _;
use std::path::Path;

use super::error::SimulateError;
use super::testbed::{Testbed, is_safe_text};
use super::{SimulatedDataset, SimulatedSeatings};
use crate::data::model::{Generator, PegTrial, Provenance, Seating, Site, Source};
use crate::data::{Dataset, InputFile, sha256_hex};
use crate::pipeline::staging::StagedDir;

/// `{:.6}` without a negative zero.
fn mm(value: f64) -> String {
    fixed(value, 6)
}

/// `{:.9}` without a negative zero.
fn rad(value: f64) -> String {
    fixed(value, 9)
}

/// The number the data layer reads back from `fixed(value, decimals)` (it parses the cell
/// with `str::parse`), without the text where that is provably the same number: the
/// printed digits are the whole number R nearest value·10^d, and parsing R·10^-d is
/// correctly rounded, as is the division R / 10^d of two exact integers. The product
/// value·10^d rounds by at most an ulp of its own, so its nearest whole number is R
/// unless it lies within that of a half; then, and for the rare value beyond 2^52, the
/// text decides.
fn read_back(value: f64, decimals: usize) -> f64 {
    if decimals <= 15 {
        let scale = 10f64.powi(decimals as i32);
        let scaled = value * scale;
        let whole = scaled.round();
        if scaled.abs() < TWO_TO_52 && 0.5 - (scaled - whole).abs() > 2.0 * f64::EPSILON * scaled.abs() {
            // "-0.000000" is printed "0.000000".
            return if whole == 0.0 { 0.0 } else { whole / scale };
        }
    }
    read_back_text(value, decimals)
}

/// `read_back` through the text itself.
fn read_back_text(value: f64, decimals: usize) -> f64 {
    // Parsing our own fixed-point text cannot fail; the fallback is never taken.
    fixed(value, decimals).parse().unwrap_or(value)
}

const TWO_TO_52: f64 = 4_503_599_627_370_496.0;

fn read_back_mm(v: nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
    v.map(|x| read_back(x, 6))
}

/// The sites and seatings as the data layer reads them from the files written here
/// (positions to 6 decimals of a mm, angles to 9 of a rad); no peg trials yet.
pub fn as_written(seatings: &SimulatedSeatings) -> SimulatedDataset {
    SimulatedDataset {
        sites: seatings.sites.iter().map(|s| Site { id: s.id.clone(), position: read_back_mm(s.position) }).collect(),
        seatings: seatings
            .seatings
            .iter()
            .map(|s| Seating {
                robot: s.robot,
                phase: s.phase.clone(),
                site: s.site.clone(),
                rep: s.rep,
                position: read_back_mm(s.position),
                orientation: s.orientation.map(|o| o.map(|x| read_back(x, 9))),
            })
            .collect(),
        robots: seatings.robots.clone(),
        peg_trials: None,
    }
}

fn checked<'a>(what: &'static str, value: &'a str) -> Result<&'a str, SimulateError> {
    if is_safe_text(value) { Ok(value) } else { Err(SimulateError::UnsafeText { what, value: value.to_string() }) }
}

pub fn sites_csv(sites: &[Site]) -> Result<String, SimulateError> {
    let mut out = String::from("site,x_mm,y_mm,z_mm\n");
    for site in sites {
        let p = site.position;
        let _ = writeln!(out, "{},{},{},{}", checked("site id", &site.id)?, mm(p.x), mm(p.y), mm(p.z));
    }
    Ok(out)
}

/// `robots` names each seating's robot; with more than one the file has a `robot` column.
pub fn seatings_csv(seatings: &[Seating], robots: &[String]) -> Result<String, SimulateError> {
    let several = robots.len() > 1;
    let mut out = String::from(if several {
        "robot,phase,site,rep,x_mm,y_mm,z_mm,rx_rad,ry_rad,rz_rad\n"
    } else {
        "phase,site,rep,x_mm,y_mm,z_mm,rx_rad,ry_rad,rz_rad\n"
    });
    for s in seatings {
        if several {
            let robot = robots.get(usize::from(s.robot)).map_or("", String::as_str);
            let _ = write!(out, "{},", checked("robot id", robot)?);
        }
        let p = s.position;
        let angles = match s.orientation {
            Some(o) => format!("{},{},{}", rad(o.x), rad(o.y), rad(o.z)),
            None => ",,".to_string(),
        };
        let _ = writeln!(out, "{},{},{},{},{},{},{}", checked("phase", &s.phase)?, checked("site id", &s.site)?, s.rep, mm(p.x), mm(p.y), mm(p.z), angles);
    }
    Ok(out)
}

/// `success` is the outcome the study uses, `model_success` the capture model's own.
pub fn peg_trials_csv(trials: &[PegTrial]) -> Result<String, SimulateError> {
    let mut out = String::from("variant,site,rotation_deg,rep,success,model_success,peak_force_n\n");
    for t in trials {
        let force = t.peak_force_n.map_or(String::new(), |f| fixed(f, 3));
        let model = t.model_success.map_or(String::new(), |m| u8::from(m).to_string());
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            checked("variant id", &t.variant)?,
            checked("site id", &t.site)?,
            t.rotation_deg,
            t.rep,
            u8::from(t.success),
            model,
            force
        );
    }
    Ok(out)
}

/// The provenance of the dataset written to `out` from `testbed`.
pub fn provenance(testbed: &Testbed, out: &Path, peg: Option<&[PegTrial]>) -> Provenance {
    let reconstructed = peg.is_some() && testbed.peg.as_ref().is_some_and(|p| p.match_successes.is_some());
    let mut notes: Vec<String> = match testbed.robots.as_slice() {
        [robot] => {
            let sizes = testbed.arm_sizes(robot);
            vec![format!(
                "Seatings simulated: a {} with drawn kinematic errors (sd: joint offsets {} rad, lengths {} mm, twists {} rad, tool point {} mm) seats a stylus at each site; the controller reports nominal forward kinematics (breadboard bow {} mm centre to corners, flatness sd {} mm per site, collimator placement sd {} mm per axis, seating noise sd {} mm, encoder noise sd {} rad).",
                robot.model.as_str(),
                sizes.joint_offset_rad,
                sizes.link_length_mm,
                sizes.twist_rad,
                sizes.tool_offset_mm,
                sizes.bow_mm,
                sizes.flatness_mm,
                sizes.collimator_mm,
                sizes.seating_mm,
                sizes.encoder_rad
            )]
        }
        robots => {
            let mut notes = vec![format!(
                "Seatings simulated: {} arms seat a stylus at each site of one breadboard (bow {} mm centre to corners, flatness sd {} mm per site, collimator placement sd {} mm per axis, the same true seat for every arm); each controller reports its nominal forward kinematics in its own base frame (column `robot`).",
                robots.len(),
                testbed.errors.bow_mm,
                testbed.errors.flatness_mm,
                testbed.errors.collimator_mm
            )];
            for robot in robots {
                let (b, sizes) = (&robot.base, testbed.arm_sizes(robot));
                notes.push(format!(
                    "Robot {}: a {} standing at ({}, {}, {}) mm, yaw {} deg, tilts {} and {} deg in N, with drawn kinematic errors (sd: joint offsets {} rad, lengths {} mm, twists {} rad, tool point {} mm), seating noise sd {} mm, encoder noise sd {} rad.",
                    robot.id.as_deref().unwrap_or(crate::data::seatings::DEFAULT_ROBOT),
                    robot.model.as_str(),
                    b.x_mm,
                    b.y_mm,
                    b.z_mm,
                    b.yaw_deg,
                    b.tilt_x_deg,
                    b.tilt_y_deg,
                    sizes.joint_offset_rad,
                    sizes.link_length_mm,
                    sizes.twist_rad,
                    sizes.tool_offset_mm,
                    sizes.seating_mm,
                    sizes.encoder_rad
                ));
            }
            notes
        }
    };
    if let (Some(plan), Some(_)) = (&testbed.peg, peg) {
        notes.push(format!(
            "Peg trials: misalignment = the variant's registration error at the site + trial noise (sd {} mm), capture tolerance {} mm along the gripper's actuation axis and {} mm across it (0 and 90 degrees swap the axes).",
            plan.trial_noise_mm, plan.tolerance_actuation_mm, plan.tolerance_orthogonal_mm
        ));
        if let Some(counts) = &plan.match_successes {
            let listed: Vec<String> = counts.iter().map(|(v, c)| format!("{v} = {c}")).collect();
            notes.push(format!(
                "Peg outcomes reconstructed: each variant's success count is fixed to the count the paper's Table III PS implies ({}); the trials that fail are the ones with the largest simulated normalised misalignment.",
                listed.join(", ")
            ));
        }
    }
    if let Some(tuning) = &testbed.tuning {
        notes.push(format!("Tuned toward the paper: {tuning}"));
    }
    Provenance {
        source: Source::Simulated,
        robot: None,
        description: testbed.description.clone(),
        peg_trials_source: match (peg, reconstructed) {
            (None, _) => None,
            (Some(_), true) => Some(Source::Reconstructed),
            (Some(_), false) => Some(Source::Simulated),
        },
        generator: Some(Generator {
            command: format!("regpipe simulate {} --out {}", testbed.path.display(), out.display()),
            input: testbed.path.display().to_string(),
            seed: testbed.seed,
            version: Some(env!("CARGO_PKG_VERSION").to_string()),
        }),
        notes,
    }
}

/// `dataset.toml`: the provenance as TOML (read back by `toml::from_str::<Provenance>`).
pub fn provenance_toml(provenance: &Provenance) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "source = {}", toml_string(provenance.source.as_str()));
    let _ = writeln!(out, "description = {}", toml_string(&provenance.description));
    if let Some(source) = provenance.peg_trials_source {
        let _ = writeln!(out, "peg_trials_source = {}", toml_string(source.as_str()));
    }
    if !provenance.notes.is_empty() {
        out.push_str("notes = [\n");
        for note in &provenance.notes {
            let _ = writeln!(out, "    {},", toml_string(note));
        }
        out.push_str("]\n");
    }
    if let Some(generator) = &provenance.generator {
        out.push_str("\n[generator]\n");
        let _ = writeln!(out, "command = {}", toml_string(&generator.command));
        let _ = writeln!(out, "input = {}", toml_string(&generator.input));
        let _ = writeln!(out, "seed = {}", generator.seed);
        if let Some(version) = &generator.version {
            let _ = writeln!(out, "version = {}", toml_string(version));
        }
    }
    out
}

/// `README.md`: the provenance in words.
pub fn readme(testbed: &Testbed, provenance: &Provenance, dataset: &SimulatedDataset) -> String {
    let mut out = format!("# {}: simulated dataset\n\n", testbed.id);
    let _ = writeln!(out, "{}\n", testbed.description);
    out.push_str(if testbed.robots.len() > 1 {
        "**These numbers are not measurements.** The seatings were produced by regpipe's testbed \
         simulator: robot arms whose true kinematics (joint offsets, link lengths, twists, tool point) \
         differ from nominal by drawn errors, each its own, stand at fixed poses beside one breadboard \
         and each seats its stylus at every site; each robot reports, in its own base frame, the nominal \
         forward kinematics of the joint angles it reads, as a real controller does.\n\n"
    } else {
        "**These numbers are not measurements.** The seatings were produced by regpipe's testbed \
         simulator: a robot arm whose true kinematics (joint offsets, link lengths, twists, tool point) \
         differ from nominal by drawn errors stands at a fixed pose beside the breadboard and seats its \
         stylus at every site; the robot reports the nominal forward kinematics of the joint angles it \
         reads, as a real controller does.\n\n"
    });
    let phases: Vec<String> = testbed.phases.iter().map(|p| format!("`{}` ({} reps at {} sites)", p.name, p.reps, p.sites.len())).collect();
    let _ = writeln!(out, "- `sites.csv`: {} sites (frame N, mm).", dataset.sites.len());
    if dataset.robots.len() > 1 {
        let _ = writeln!(
            out,
            "- `seatings.csv`: {} robot readings (each robot's base frame, mm; orientation Euler ZYX, rad) by the robots {}, each: {}.",
            dataset.seatings.len(),
            dataset.robots.join(", "),
            phases.join(", ")
        );
    } else {
        let _ = writeln!(out, "- `seatings.csv`: {} robot readings (frame R, mm; orientation Euler ZYX, rad): {}.", dataset.seatings.len(), phases.join(", "));
    }
    if let Some(trials) = &dataset.peg_trials {
        let reconstructed = testbed.peg.as_ref().is_some_and(|p| p.match_successes.is_some());
        let outcomes = if reconstructed {
            "`success` is the reconstructed outcome (each variant's count fixed to the paper's, \
             see below); `model_success` is the outcome the capture model itself gives for the \
             trial (misalignment within the capture tolerance), never forced to the paper's counts"
        } else {
            "`success` and `model_success` are both the outcome the capture model gives for the \
             trial (misalignment within the capture tolerance)"
        };
        let _ = writeln!(out, "- `peg_trials.csv`: {} one-shot peg-in-hole trials (peak force not modelled: empty). {outcomes}.", trials.len());
    }
    if testbed.published.is_some() {
        out.push_str("- `published.toml`: the paper's printed numbers, for comparison.\n");
    }
    out.push_str("- `dataset.toml`: the same provenance, machine-readable.\n\n## How it was made\n\n");
    for note in &provenance.notes {
        let _ = writeln!(out, "- {note}");
    }
    if let Some(generator) = &provenance.generator {
        let _ = write!(out, "\nRegenerate it exactly with\n\n```\n{}\n```\n\n(seed {}, input `{}`).\n", generator.command, generator.seed, generator.input);
    }
    out
}

/// Files of a dataset folder: `(name, bytes)`.
pub type Files = Vec<(&'static str, Vec<u8>)>;

/// The files the data layer reads (`sites.csv`, `seatings.csv`, `peg_trials.csv` when
/// there are trials, `dataset.toml`) with the provenance they record.
fn data_files(out: &Path, testbed: &Testbed, dataset: &SimulatedDataset) -> Result<(Files, Provenance), SimulateError> {
    let peg = dataset.peg_trials.as_deref();
    let provenance = provenance(testbed, out, peg);
    let mut files: Files =
        vec![("sites.csv", sites_csv(&dataset.sites)?.into_bytes()), ("seatings.csv", seatings_csv(&dataset.seatings, &dataset.robots)?.into_bytes())];
    if let Some(trials) = peg {
        files.push(("peg_trials.csv", peg_trials_csv(trials)?.into_bytes()));
    }
    files.push(("dataset.toml", provenance_toml(&provenance).into_bytes()));
    Ok((files, provenance))
}

/// The files of the dataset folder `out`, in writing order: `(name, bytes)`.
pub fn dataset_files(out: &Path, testbed: &Testbed, dataset: &SimulatedDataset) -> Result<Files, SimulateError> {
    let (mut files, provenance) = data_files(out, testbed, dataset)?;
    files.push(("README.md", readme(testbed, &provenance, dataset).into_bytes()));
    if let Some(published) = &testbed.published {
        let bytes = std::fs::read(published).map_err(|source| SimulateError::Read { path: published.clone(), source })?;
        files.push(("published.toml", bytes));
    }
    Ok(files)
}

/// Writes the dataset into `out`, replacing a previous one only once everything is written.
pub fn write_dataset(out: &Path, testbed: &Testbed, dataset: &SimulatedDataset) -> Result<(), SimulateError> {
    let files = dataset_files(out, testbed, dataset)?;
    let staged = StagedDir::begin(out)?;
    for (name, bytes) in &files {
        staged.write(name, bytes)?;
    }
    staged.commit()?;
    Ok(())
}

/// The dataset the data layer would load from `out` after [`write_dataset`] (with the peg
/// trials as `peg_trials.csv`), without writing anything: the same records, file hashes
/// and provenance.
pub fn to_dataset(out: &Path, testbed: &Testbed, dataset: &SimulatedDataset) -> Result<Dataset, SimulateError> {
    let (files, provenance) = data_files(out, testbed, dataset)?;
    Ok(Dataset {
        dir: out.to_path_buf(),
        sites: dataset.sites.clone(),
        seatings: dataset.seatings.clone(),
        robots: dataset.robots.clone(),
        // The header is line 1, each seating and each trial one line after it.
        seating_lines: (2..).take(dataset.seatings.len()).collect(),
        peg_trials: dataset.peg_trials.as_ref().map(|t| t.iter().cloned().zip(2..).collect()),
        peg_trials_file: dataset.peg_trials.as_ref().map(|_| out.join("peg_trials.csv")),
        provenance: Some(provenance),
        files: files.iter().map(|(name, bytes)| InputFile { path: out.join(name), sha256: sha256_hex(bytes) }).collect(),
        warnings: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_formatting_has_no_negative_zero() {
        assert_eq!(mm(-0.0000001), "0.000000");
        assert_eq!(mm(-1.5), "-1.500000");
        assert_eq!(rad(std::f64::consts::PI), "3.141592654");
    }

    #[test]
    fn reading_back_without_the_text_is_the_text_to_the_bit() {
        let mut stream = crate::random::Stream::for_node(7, "read-back");
        let mut values = vec![0.0, -0.0, 1e-7, -1e-7, 5e-7, -5e-7, 0.5e-9, 2e15, -3e9, f64::NAN, f64::INFINITY, f64::MIN_POSITIVE];
        for _ in 0..100_000 {
            let magnitude = 10f64.powf(stream.uniform() * 12.0 - 8.0);
            values.push((stream.uniform() - 0.5) * magnitude);
        }
        // Half-way points of both precisions and their neighbours, where only the text decides.
        for _ in 0..10_000 {
            for decimals in [6, 9] {
                let half = ((stream.below(4_000_000_000) as f64) - 2e9 + 0.5) / 10f64.powi(decimals);
                values.extend([half, half.next_up(), half.next_down(), half.next_up().next_up(), half.next_down().next_down()]);
            }
        }
        for value in values {
            for decimals in [6, 9] {
                let (fast, text) = (read_back(value, decimals), read_back_text(value, decimals));
                assert!(fast.to_bits() == text.to_bits() || (fast.is_nan() && text.is_nan()), "{value:e} to {decimals}: {fast:e} against {text:e}");
            }
        }
    }

    #[test]
    fn provenance_toml_reads_back_equal() {
        let provenance = Provenance {
            source: Source::Simulated,
            robot: None,
            description: "quote \" backslash \\ newline \n tab \t".into(),
            peg_trials_source: Some(Source::Reconstructed),
            generator: Some(Generator { command: "regpipe simulate a.toml --out b".into(), input: "a.toml".into(), seed: 2018, version: Some("0.1.0".into()) }),
            notes: vec!["one".into(), "two \u{1}".into()],
        };
        let back: Provenance = toml::from_str(&provenance_toml(&provenance)).unwrap();
        assert_eq!(back, provenance);
    }
}
