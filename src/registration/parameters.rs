//! Each method's options, one type per method, deserialized from the experiment file and
//! recorded with what the method fitted. They depend on nothing but the error type, so the
//! methods and the fitted descriptions can both name them.

use serde::{Deserialize, Serialize};

use super::error::RegistrationError;

/// A triple counts as collinear below this smallest triangle altitude (`docs/methods.md`).
pub const DEFAULT_MIN_ALTITUDE_MM: f64 = 10.0;

/// How the rotations of the triples are averaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RotationMean {
    /// The paper's eq. (6): element-wise mean of the 4x4 matrices (not exactly a rotation).
    #[default]
    Elementwise,
    /// The element-wise mean of the rotations projected onto SO(3) (Moakher 2002);
    /// the translation is the mean translation.
    Chordal,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CombinatorialParameters {
    pub min_altitude_mm: f64,
    pub rotation_mean: RotationMean,
}

impl Default for CombinatorialParameters {
    fn default() -> Self {
        CombinatorialParameters { min_altitude_mm: DEFAULT_MIN_ALTITUDE_MM, rotation_mean: RotationMean::Elementwise }
    }
}

/// The methods a `[[sweep]]` fits on every subset of its pool, with their options: the
/// direct fits, which need no base and no random stream.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SweepMethod {
    LeastSquares,
    /// Every ordering of each triple (eqs. (1)-(5): the origin at the first point, the x
    /// axis toward the second).
    ThreePoint,
    Combinatorial(CombinatorialParameters),
}

impl SweepMethod {
    /// The guard of ill-conditioned patterns: the three-point method's own 10 mm, or a
    /// combinatorial sweep's `min_altitude_mm` (the same rule that skips its triples).
    pub fn min_altitude_mm(&self) -> f64 {
        match self {
            SweepMethod::Combinatorial(parameters) => parameters.min_altitude_mm,
            SweepMethod::LeastSquares | SweepMethod::ThreePoint => super::DEFAULT_MIN_ALTITUDE_MM,
        }
    }

    pub fn as_str(&self) -> &'static str {
        match self {
            SweepMethod::LeastSquares => "least-squares",
            SweepMethod::ThreePoint => "three-point",
            SweepMethod::Combinatorial(_) => "combinatorial",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnnealingParameters {
    pub iterations: u64,
    /// C of the cooling schedule T_τ = 1 / (C ln τ), eq. (15).
    pub cooling_c: f64,
    /// Standard deviation of the Gaussian proposal for x, y, z (mm).
    pub step_mm: f64,
    /// Standard deviation of the Gaussian proposal for α, β, γ (rad).
    pub step_rad: f64,
    /// Which points E of eq. (9) sums over. Left out of the serialised form when it is
    /// the default, so that files and keys written before it existed stay the same.
    #[serde(default, skip_serializing_if = "CostSites::is_base")]
    pub cost_sites: CostSites,
}

impl Default for AnnealingParameters {
    fn default() -> Self {
        AnnealingParameters { iterations: 20_000, cooling_c: 2.0, step_mm: 0.05, step_rad: 0.0002, cost_sites: CostSites::Base }
    }
}

/// The readings of eq. (8)'s "all points measured in N": which training seatings the
/// annealing's cost E (eq. (9)) sums over. Written `"base"`, `"training"` or a list of
/// site ids.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum CostSites {
    /// The seatings at the base variant's own training sites.
    #[default]
    Base,
    /// The seatings at every site of the training selection (`[registration]`).
    Training,
    /// The seatings at these sites, in this order.
    Sites(Vec<String>),
}

impl CostSites {
    pub fn is_base(&self) -> bool {
        *self == CostSites::Base
    }

    /// The sites listed, for `Sites`: the seatings E sums over are these, whatever else
    /// the variant is given.
    pub fn listed(&self) -> Option<&[String]> {
        match self {
            CostSites::Sites(ids) => Some(ids),
            _ => None,
        }
    }

    /// In words, as `check` and the report show it.
    pub fn describe(&self) -> String {
        match self {
            CostSites::Base => "the base's training sites".into(),
            CostSites::Training => "every training site".into(),
            CostSites::Sites(ids) => format!("sites {}", ids.join(",")),
        }
    }
}

impl Serialize for CostSites {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            CostSites::Base => serializer.serialize_str("base"),
            CostSites::Training => serializer.serialize_str("training"),
            CostSites::Sites(ids) => ids.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for CostSites {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Written {
            Keyword(String),
            List(Vec<String>),
        }
        match Written::deserialize(deserializer)? {
            Written::Keyword(k) if k == "base" => Ok(CostSites::Base),
            Written::Keyword(k) if k == "training" => Ok(CostSites::Training),
            Written::Keyword(k) => Err(serde::de::Error::custom(format!("`{k}`: expected \"base\", \"training\" or a list of site ids"))),
            Written::List(ids) if ids.is_empty() => Err(serde::de::Error::custom("an empty list: expected at least one site id")),
            Written::List(ids) => Ok(CostSites::Sites(ids)),
        }
    }
}

impl AnnealingParameters {
    pub(crate) fn check(&self) -> Result<(), RegistrationError> {
        let invalid = |name, value: f64, expected| RegistrationError::InvalidParameter { name, value: value.to_string(), expected };
        if !(self.cooling_c.is_finite() && self.cooling_c > 0.0) {
            return Err(invalid("cooling_c", self.cooling_c, "a finite number > 0"));
        }
        if !(self.step_mm.is_finite() && self.step_mm >= 0.0) {
            return Err(invalid("step_mm", self.step_mm, "a finite length >= 0 mm"));
        }
        if !(self.step_rad.is_finite() && self.step_rad >= 0.0) {
            return Err(invalid("step_rad", self.step_rad, "a finite angle >= 0 rad"));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClusteringParameters {
    /// Number of kernels.
    pub k: usize,
    /// k-means restarts; the partition with the lowest inertia is kept.
    pub restarts: usize,
    /// A (kernel, g, h) triangle counts as collinear below this smallest altitude.
    pub min_altitude_mm: f64,
}

impl ClusteringParameters {
    pub fn with_k(k: usize) -> ClusteringParameters {
        ClusteringParameters { k, restarts: 10, min_altitude_mm: DEFAULT_MIN_ALTITUDE_MM }
    }
}
