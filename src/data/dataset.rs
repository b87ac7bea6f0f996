//! A dataset folder (`docs/formats.md`) loaded, checked and hashed.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::error::DataError;
use super::model::{PegTrial, Provenance, Seating, Site};
use super::{peg_trials, provenance, seatings, sites};

/// One input file with the SHA-256 of its bytes (for provenance and cache keys).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InputFile {
    pub path: PathBuf,
    pub sha256: String,
}

#[derive(Debug, Clone)]
pub struct Dataset {
    pub dir: PathBuf,
    pub sites: Vec<Site>,
    pub seatings: Vec<Seating>,
    /// The robots whose seatings these are, in order of first appearance: a seating's
    /// `robot` indexes this list. One robot unless `seatings.csv` has a `robot` column.
    pub robots: Vec<String>,
    /// The line of `seatings.csv` each seating came from (empty for seatings made in
    /// memory, as an ensemble member's).
    pub seating_lines: Vec<usize>,
    /// Trials with the line of `peg_trials.csv` each came from.
    pub peg_trials: Option<Vec<(PegTrial, usize)>>,
    pub peg_trials_file: Option<PathBuf>,
    /// `dataset.toml`, when the folder has one.
    pub provenance: Option<Provenance>,
    pub files: Vec<InputFile>,
    /// Non-fatal findings (ignored extra columns).
    pub warnings: Vec<String>,
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

fn read_required(path: &Path) -> Result<Vec<u8>, DataError> {
    match std::fs::read(path) {
        Ok(bytes) => Ok(bytes),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(DataError::MissingFile { path: path.to_path_buf() }),
        Err(e) if e.kind() == std::io::ErrorKind::IsADirectory || path.is_dir() => Err(DataError::NotAFile { path: path.to_path_buf() }),
        Err(source) => Err(DataError::Io { path: path.to_path_buf(), source }),
    }
}

impl Dataset {
    /// Sites and seatings made in memory (a simulated member, a test), with no files,
    /// provenance or peg trials.
    pub fn in_memory(dir: PathBuf, sites: Vec<Site>, seatings: Vec<Seating>, robots: Vec<String>) -> Dataset {
        Dataset {
            dir,
            sites,
            seatings,
            robots,
            seating_lines: Vec::new(),
            peg_trials: None,
            peg_trials_file: None,
            provenance: None,
            files: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// Loads `dir`. `trials` names the peg-trial file inside it, when the experiment has one.
    pub fn load(dir: &Path, trials: Option<&str>) -> Result<Dataset, DataError> {
        if !dir.is_dir() {
            return Err(DataError::MissingDir { path: dir.to_path_buf() });
        }
        let mut warnings = Vec::new();
        let mut files = Vec::new();
        let mut read = |name: &str| -> Result<(PathBuf, Vec<u8>), DataError> {
            let path = dir.join(name);
            let bytes = read_required(&path)?;
            files.push(InputFile { path: path.clone(), sha256: sha256_hex(&bytes) });
            Ok((path, bytes))
        };
        let (sites_path, sites_bytes) = read("sites.csv")?;
        let (seatings_path, seatings_bytes) = read("seatings.csv")?;
        let trials_file = trials.map(&mut read).transpose()?;

        let provenance_path = dir.join("dataset.toml");
        let provenance = if provenance_path.is_file() {
            let (path, bytes) = read("dataset.toml")?;
            Some(provenance::parse_provenance(&path, &bytes)?)
        } else {
            None
        };
        let sites = sites::parse_sites(&sites_path, &sites_bytes, &mut warnings)?;
        let default_robot = provenance.as_ref().and_then(|p| p.robot.as_deref()).unwrap_or(seatings::DEFAULT_ROBOT);
        let seatings::ParsedSeatings { seatings, lines: seating_lines, robots } =
            seatings::parse_seatings(&seatings_path, &seatings_bytes, &sites, default_robot, &mut warnings)?;
        let (peg_trials, peg_trials_file) = match trials_file {
            Some((path, bytes)) => (Some(peg_trials::parse_peg_trials(&path, &bytes, &sites, &mut warnings)?), Some(path)),
            None => (None, None),
        };
        Ok(Dataset { dir: dir.to_path_buf(), sites, seatings, robots, seating_lines, peg_trials, peg_trials_file, provenance, files, warnings })
    }

    pub fn site(&self, id: &str) -> Option<&Site> {
        self.sites.iter().find(|s| s.id == id)
    }

    pub fn robot_index(&self, name: &str) -> Option<u16> {
        self.robots.iter().position(|r| r == name).and_then(|i| u16::try_from(i).ok())
    }

    pub fn robot_name(&self, robot: u16) -> &str {
        self.robots.get(robot as usize).map_or(seatings::DEFAULT_ROBOT, String::as_str)
    }

    /// True when the seatings come from more than one robot.
    pub fn multi_robot(&self) -> bool {
        self.robots.len() > 1
    }

    pub fn sites_file(&self) -> PathBuf {
        self.dir.join("sites.csv")
    }
}
