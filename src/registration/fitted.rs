//! What a registration fitted, in the shape of the `registrations.json` entries of `docs/outputs.md`:
//! `id`, `method`, `matrix` (4x4 row-major, R to N), the pose as XYZ + roll/pitch/yaw,
//! the controller forms (`quaternion_wxyz`, `ur_pose`), clustering kernels, and each
//! method's own details.

use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};

use super::export::ControllerPose;
use super::residual_field::ResidualField;
use crate::geometry::{euler_zyx_from_rotation, nearest_rotation, rotation_part, row_major, translation_part};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    ThreePoint,
    Combinatorial,
    Annealing,
    Clustering,
    LeastSquares,
    /// A base registration plus a smooth field of its training residuals.
    ResidualField,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::ThreePoint => "three-point",
            Method::Combinatorial => "combinatorial",
            Method::Annealing => "annealing",
            Method::Clustering => "clustering",
            Method::LeastSquares => "least-squares",
            Method::ResidualField => "residual-field",
        }
    }
}

/// A 4x4 transform with its readable pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Row-major, maps R to N.
    pub matrix: [[f64; 4]; 4],
    pub translation_mm: [f64; 3],
    /// Euler ZYX [roll, pitch, yaw] of the nearest rotation (the element-wise means are
    /// not exact rotations; their defect is reported beside them).
    pub rpy_rad: [f64; 3],
    /// `quaternion_wxyz` and `ur_pose` (metres, rotation vector) of the nearest rotation,
    /// as a controller takes them; absent only for a matrix that has no nearest rotation.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerPose>,
}

impl Pose {
    pub fn of(m: &Matrix4<f64>) -> Pose {
        let rotation = rotation_part(m);
        let proper = nearest_rotation(&rotation).unwrap_or(rotation);
        let t = translation_part(m);
        Pose { matrix: row_major(m), translation_mm: [t.x, t.y, t.z], rpy_rad: euler_zyx_from_rotation(&proper), controller: ControllerPose::of(m).ok() }
    }

    pub fn to_matrix(&self) -> Matrix4<f64> {
        Matrix4::from_fn(|r, c| self.matrix[r][c])
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fitted {
    /// The variant id; methods leave it empty and the caller sets it (`with_id`).
    pub id: String,
    /// Training sites in the order used.
    pub sites: Vec<String>,
    /// `method` and that method's own fields.
    #[serde(flatten)]
    pub kind: FittedKind,
}

/// Each method's description, tagged by `method`; a `pose` is the single R to N transform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum FittedKind {
    ThreePoint {
        #[serde(flatten)]
        pose: Pose,
    },
    Combinatorial {
        #[serde(flatten)]
        pose: Pose,
        combinatorial: CombinatorialDetails,
    },
    Annealing {
        #[serde(flatten)]
        pose: Pose,
        annealing: AnnealingDetails,
    },
    /// One transform per kernel, none for the whole.
    Clustering { kernels: Vec<FittedKernel>, clustering: ClusteringDetails },
    LeastSquares {
        #[serde(flatten)]
        pose: Pose,
        least_squares: LeastSquaresDetails,
    },
    /// No single transform: the base's is `residual_field.base_pose`.
    ResidualField { residual_field: ResidualFieldDetails },
}

impl Fitted {
    pub fn new(sites: Vec<String>, kind: FittedKind) -> Fitted {
        Fitted { id: String::new(), sites, kind }
    }

    pub fn with_id(mut self, id: &str) -> Fitted {
        self.id = id.to_string();
        self
    }

    pub fn method(&self) -> Method {
        match self.kind {
            FittedKind::ThreePoint { .. } => Method::ThreePoint,
            FittedKind::Combinatorial { .. } => Method::Combinatorial,
            FittedKind::Annealing { .. } => Method::Annealing,
            FittedKind::Clustering { .. } => Method::Clustering,
            FittedKind::LeastSquares { .. } => Method::LeastSquares,
            FittedKind::ResidualField { .. } => Method::ResidualField,
        }
    }

    /// The single R to N transform, for every method but clustering and residual field.
    pub fn pose(&self) -> Option<&Pose> {
        match &self.kind {
            FittedKind::ThreePoint { pose }
            | FittedKind::Combinatorial { pose, .. }
            | FittedKind::Annealing { pose, .. }
            | FittedKind::LeastSquares { pose, .. } => Some(pose),
            FittedKind::Clustering { .. } | FittedKind::ResidualField { .. } => None,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedKernel {
    pub center_n: [f64; 3],
    pub center_r: [f64; 3],
    #[serde(flatten)]
    pub pose: Pose,
    pub members: Vec<String>,
    /// Number of three-point transforms averaged by eq. (16).
    pub transforms_averaged: usize,
    /// True when the cluster's own pairs were all collinear (or too few) and the pairs
    /// ran over all training sites (the paper's M ≤ 3k case).
    pub pairs_from_all_sites: bool,
    pub orthogonality_defect: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkippedTriple {
    pub sites: [String; 3],
    pub altitude_n_mm: f64,
    pub altitude_r_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CombinatorialDetails {
    pub rotation_mean: super::parameters::RotationMean,
    pub min_altitude_mm: f64,
    pub triples_used: usize,
    pub skipped_triples: Vec<SkippedTriple>,
    /// ‖RᵀR − I‖_F of the element-wise mean (eq. (6)), whichever mean is used.
    pub orthogonality_defect: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnnealingTheta {
    pub x_mm: f64,
    pub y_mm: f64,
    pub z_mm: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub gamma_rad: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnnealingDetails {
    pub base: [[f64; 4]; 4],
    pub parameters: super::parameters::AnnealingParameters,
    pub seatings: usize,
    /// The best modifier Θ found (eq. (10)).
    pub theta: AnnealingTheta,
    pub initial_cost_mm2: f64,
    pub final_cost_mm2: f64,
    /// E at the closed-form least-squares fit of the same seatings: the optimum.
    pub least_squares_cost_mm2: f64,
    /// Distance of the result from that fit: translation at the seatings' R centroid.
    pub from_least_squares_translation_mm: f64,
    pub from_least_squares_rotation_rad: f64,
    pub accepted_moves: u64,
    pub iterations: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusteringDetails {
    pub k: usize,
    pub restarts: usize,
    pub min_altitude_mm: f64,
    /// Sum of squared N distances of the sites from their kernel.
    pub inertia_mm2: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeastSquaresDetails {
    pub seatings: usize,
    pub cost_mm2: f64,
}

/// A residual-field variant: its base's single R to N transform and the field added to
/// it in N. Everything another program needs to apply it: `corrected(p) = field.apply(
/// base.matrix · p)`, the field's formula spelled out in `field.formula`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualFieldDetails {
    /// The base variant's id.
    pub base: String,
    /// The base's transform (R to N), as fitted.
    pub base_pose: Pose,
    pub field: ResidualField,
    /// RMS over the training sites of |truth − base map| (mm): what the field starts from.
    pub base_training_rms_mm: f64,
    /// RMS over the training sites of |truth − corrected map| (mm), in sample.
    pub corrected_training_rms_mm: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rotation_from_euler_zyx};
    use nalgebra::Vector3;

    #[test]
    fn serializes_the_spec_field_names() {
        let m = rigid_from_parts(&rotation_from_euler_zyx(0.1, 0.2, 0.3), &Vector3::new(1.0, 2.0, 3.0));
        let fitted = Fitted::new(vec!["S01".into()], FittedKind::ThreePoint { pose: Pose::of(&m) }).with_id("small-3pt");
        let json: serde_json::Value = serde_json::to_value(&fitted).unwrap();
        assert_eq!(json["id"], "small-3pt");
        assert_eq!(json["method"], "three-point");
        assert_eq!(json["matrix"][0][3], 1.0);
        assert_eq!(json["matrix"][3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
        assert_eq!(json["translation_mm"], serde_json::json!([1.0, 2.0, 3.0]));
        let rpy = json["rpy_rad"].as_array().unwrap();
        assert!((rpy[0].as_f64().unwrap() - 0.1).abs() < 1e-12 && (rpy[2].as_f64().unwrap() - 0.3).abs() < 1e-12);
        assert!(json.get("kernels").is_none() && json.get("annealing").is_none());
        let controller = ControllerPose::of(&m).unwrap();
        assert_eq!(json["quaternion_wxyz"], serde_json::json!(controller.quaternion_wxyz));
        assert_eq!(json["ur_pose"], serde_json::json!(controller.ur_pose));
        assert_eq!(json["ur_pose"][0], 0.001);
        let back: Fitted = serde_json::from_value(json).unwrap();
        assert_eq!(back, fitted);
    }

    #[test]
    fn controller_forms_read_back_to_the_matrix() {
        use crate::geometry::pose::{matrix_from_quaternion_wxyz, matrix_from_ur_pose};
        let m = rigid_from_parts(&rotation_from_euler_zyx(-2.0, 0.4, 3.0), &Vector3::new(-812.5, 40.25, 11.0));
        let pose = Pose::of(&m);
        let c = pose.controller.clone().unwrap();
        let t = Vector3::from(pose.translation_mm);
        assert!((matrix_from_quaternion_wxyz(&c.quaternion_wxyz, &t).unwrap() - m).abs().max() < 1e-12);
        assert!((matrix_from_ur_pose(&c.ur_pose).unwrap() - m).abs().max() < 1e-12);
        // A description written before the controller forms existed still reads back.
        let mut json = serde_json::to_value(&pose).unwrap();
        let object = json.as_object_mut().unwrap();
        object.remove("quaternion_wxyz");
        object.remove("ur_pose");
        let old: Pose = serde_json::from_value(json.clone()).unwrap();
        assert!(old.controller.is_none() && old.matrix == pose.matrix);
        // And so does a whole description, its pose flattened twice over.
        let object = json.as_object_mut().unwrap();
        object.insert("id".into(), "old".into());
        object.insert("sites".into(), serde_json::json!([]));
        object.insert("method".into(), "three-point".into());
        let fitted: Fitted = serde_json::from_value(json).unwrap();
        assert_eq!(fitted.pose(), Some(&old));
    }
}
