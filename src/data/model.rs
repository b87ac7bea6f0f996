//! The typed, checked records of a dataset (`docs/formats.md`). Nothing outside `src/data/`
//! sees the CSV layer; everything downstream works with these.

use nalgebra::Vector3;

/// A name in the data: a site, phase or variant id. Every row that carries one clones it,
/// so it is kept inline up to 24 bytes (no allocation); it compares, hashes, sorts and
/// serializes as its text.
pub type Name = compact_str::CompactString;

/// A seat on the breadboard with its known position in N (mm).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Site {
    pub id: String,
    pub position: Vector3<f64>,
}

/// One robot-reported TCP reading (frame R, mm) while seated at a site.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Seating {
    /// Which robot took it: an index into `Dataset::robots` (0 in a one-robot dataset,
    /// where it is not serialized, so one-robot cache keys are unchanged).
    #[serde(skip_serializing_if = "is_first_robot")]
    pub robot: u16,
    pub phase: Name,
    pub site: Name,
    pub rep: u32,
    pub position: Vector3<f64>,
    /// TCP orientation, Euler ZYX (rx, ry, rz) in radians, frame R, when logged.
    pub orientation: Option<Vector3<f64>>,
}

fn is_first_robot(robot: &u16) -> bool {
    *robot == 0
}

/// One one-shot peg-in-hole insertion (Section V).
#[derive(Debug, Clone, PartialEq)]
pub struct PegTrial {
    pub variant: Name,
    pub site: Name,
    pub rotation_deg: f64,
    pub rep: u32,
    /// The outcome the study uses (for a reconstructed dataset, the reconstructed one).
    pub success: bool,
    /// The outcome the testbed model itself gave, when the dataset keeps it beside a
    /// reconstructed `success` (column `model_success`).
    pub model_success: Option<bool>,
    pub peak_force_n: Option<f64>,
}

/// Where the numbers of a dataset come from (`dataset.toml`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// "measured" | "simulated" | "reconstructed"
    pub source: Source,
    pub description: String,
    /// Provenance of the peg trials when it differs from that of the seatings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peg_trials_source: Option<Source>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<Generator>,
    /// The robot of a dataset whose `seatings.csv` has no `robot` column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// Free-form notes for the reader (e.g. how peg outcomes were reconstructed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    Measured,
    Simulated,
    Reconstructed,
}

/// The command that generated a simulated dataset.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generator {
    pub command: String,
    pub input: String,
    pub seed: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
}

impl Source {
    pub fn as_str(self) -> &'static str {
        match self {
            Source::Measured => "measured",
            Source::Simulated => "simulated",
            Source::Reconstructed => "reconstructed",
        }
    }
}
