//! The poses of a run's `registrations.json`, compared variant by variant: how far the
//! translation moved (mm) and by what angle the rotation turned (mrad). A rotated or shifted
//! site file moves every pose while the errors, invariant under a rigid motion of the board,
//! barely change, so the tables alone cannot show it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde_json::Value;

use super::{DiffError, DiffKind, Tolerances, read_json};

/// A 3x3 rotation block, row-major.
pub type Rotation = [[f64; 3]; 3];

/// One rigid transform of `registrations.json` (R to N).
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub rotation: Rotation,
    pub translation_mm: [f64; 3],
}

/// A variant's transforms: its own `matrix` (part `None`), each clustering kernel's
/// (`kernel 1`, ...), or a residual-field variant's `base pose`.
#[derive(Debug, Clone, Default)]
pub struct VariantPoses {
    /// Its place in `registrations.json`, which lists the variants in the report's order.
    pub order: usize,
    pub parts: BTreeMap<Option<String>, Pose>,
}

/// The poses of a run folder by variant id; `None` when it has no `registrations.json`.
pub type Poses = Option<BTreeMap<String, VariantPoses>>;

/// One pose that moved beyond the tolerances, or is on one side only.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseChange {
    pub variant: String,
    /// `None` for the variant's own matrix, else `kernel N` or `base pose`.
    pub part: Option<String>,
    pub kind: DiffKind,
    /// |t_new − t_old|, when the pose is on both sides.
    pub translation_mm: Option<f64>,
    /// The angle of R_old^T R_new, when the pose is on both sides.
    pub rotation_mrad: Option<f64>,
}

impl PoseChange {
    /// `variant` or `variant part`, as every output names the pose.
    pub fn location(&self) -> String {
        match &self.part {
            Some(part) => format!("{} {part}", self.variant),
            None => self.variant.clone(),
        }
    }
}

/// The angle (radians, in [0, π]) of the rotation R_oldᵀ R_new. `atan2` of the skew part's
/// norm (2 sin θ) and the trace minus one (2 cos θ) keeps full precision near 0 and near π,
/// where `acos` of the trace alone loses half the digits or leaves its domain.
pub fn rotation_angle(old: &Rotation, new: &Rotation) -> f64 {
    let m = |i: usize, j: usize| (0..3).map(|k| old[k][i] * new[k][j]).sum::<f64>();
    let trace = m(0, 0) + m(1, 1) + m(2, 2);
    let skew = [m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)];
    let two_sin = (skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2]).sqrt();
    two_sin.atan2(trace - 1.0)
}

/// The poses of `dir/registrations.json`, or `None` when the folder has none.
pub fn load(dir: &Path) -> Result<Poses, DiffError> {
    let path = dir.join("registrations.json");
    if !path.is_file() {
        return Ok(None);
    }
    let doc = read_json(&path)?;
    let bad = |field: String, expected: &str| DiffError::BadPose { path: path.clone(), field, expected: expected.to_string() };
    let variants = doc.get("variants").and_then(Value::as_array).ok_or_else(|| bad("variants".into(), "an array of variants"))?;
    let mut poses = BTreeMap::new();
    for (i, variant) in variants.iter().enumerate() {
        let id = variant.get("id").and_then(Value::as_str).ok_or_else(|| bad(format!("variants[{i}].id"), "a string"))?;
        let mut parts = BTreeMap::new();
        if let Some(matrix) = variant.get("matrix") {
            parts.insert(None, pose(matrix).ok_or_else(|| bad(format!("variants[{i}].matrix"), MATRIX))?);
        } else if let Some(kernels) = variant.get("kernels") {
            let kernels = kernels.as_array().ok_or_else(|| bad(format!("variants[{i}].kernels"), "an array of kernels"))?;
            for (k, kernel) in kernels.iter().enumerate() {
                let matrix = kernel.get("matrix").and_then(pose).ok_or_else(|| bad(format!("variants[{i}].kernels[{k}].matrix"), MATRIX))?;
                parts.insert(Some(format!("kernel {}", k + 1)), matrix);
            }
        } else if let Some(field) = variant.get("residual_field") {
            let matrix =
                field.pointer("/base_pose/matrix").and_then(pose).ok_or_else(|| bad(format!("variants[{i}].residual_field.base_pose.matrix"), MATRIX))?;
            parts.insert(Some("base pose".to_string()), matrix);
        } else {
            return Err(bad(format!("variants[{i}]"), "a `matrix`, `kernels` or `residual_field.base_pose.matrix`"));
        }
        if poses.insert(id.to_string(), VariantPoses { order: i, parts }).is_some() {
            return Err(bad(format!("variants[{i}].id"), "an id no other variant has"));
        }
    }
    Ok(Some(poses))
}

const MATRIX: &str = "a 4x4 row-major matrix of finite numbers";

fn pose(matrix: &Value) -> Option<Pose> {
    let rows = matrix.as_array().filter(|rows| rows.len() == 4)?;
    let mut m = [[0.0; 4]; 4];
    for (r, row) in rows.iter().enumerate() {
        let cells = row.as_array().filter(|cells| cells.len() == 4)?;
        for (c, cell) in cells.iter().enumerate() {
            m[r][c] = cell.as_f64().filter(|x| x.is_finite())?;
        }
    }
    let rotation = [[m[0][0], m[0][1], m[0][2]], [m[1][0], m[1][1], m[1][2]], [m[2][0], m[2][1], m[2][2]]];
    Some(Pose { rotation, translation_mm: [m[0][3], m[1][3], m[2][3]] })
}

/// Each pose beyond `pose_mm` or `pose_mrad`, or on one side only: the old file's variants
/// in its order, then those only the new one has; within a variant, by part.
pub fn compare(old: &Poses, new: &Poses, tol: &Tolerances) -> Vec<PoseChange> {
    let empty = BTreeMap::new();
    let (old, new) = (old.as_ref().unwrap_or(&empty), new.as_ref().unwrap_or(&empty));
    let mut changes = Vec::new();
    let only_new = in_order(new).into_iter().filter(|id| !old.contains_key(*id));
    for id in in_order(old).into_iter().chain(only_new) {
        let no_parts = BTreeMap::new();
        let old_parts = old.get(id).map_or(&no_parts, |v| &v.parts);
        let new_parts = new.get(id).map_or(&no_parts, |v| &v.parts);
        let parts: BTreeSet<&Option<String>> = old_parts.keys().chain(new_parts.keys()).collect();
        for part in parts {
            let one_sided = |kind| PoseChange { variant: id.clone(), part: part.clone(), kind, translation_mm: None, rotation_mrad: None };
            match (old_parts.get(part), new_parts.get(part)) {
                (Some(o), Some(n)) => {
                    let t = (0..3).map(|k| (n.translation_mm[k] - o.translation_mm[k]).powi(2)).sum::<f64>().sqrt();
                    let r = rotation_angle(&o.rotation, &n.rotation) * 1e3;
                    if t > tol.pose_mm || r > tol.pose_mrad {
                        changes.push(PoseChange { translation_mm: Some(t), rotation_mrad: Some(r), ..one_sided(DiffKind::Changed) });
                    }
                }
                (Some(_), None) => changes.push(one_sided(DiffKind::Removed)),
                (None, _) => changes.push(one_sided(DiffKind::Added)),
            }
        }
    }
    changes
}

/// Variant ids in their file's order.
fn in_order(poses: &BTreeMap<String, VariantPoses>) -> Vec<&String> {
    let mut ids: Vec<(&String, usize)> = poses.iter().map(|(id, v)| (id, v.order)).collect();
    ids.sort_by_key(|(_, order)| *order);
    ids.into_iter().map(|(id, _)| id).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rotation by `angle` about the unit `axis` (Rodrigues).
    fn rotation(axis: [f64; 3], angle: f64) -> Rotation {
        let (s, c) = angle.sin_cos();
        let [x, y, z] = axis;
        let v = 1.0 - c;
        [
            [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
        ]
    }

    fn product(a: &Rotation, b: &Rotation) -> Rotation {
        let mut m = [[0.0; 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        m
    }

    #[test]
    fn known_rotations_give_their_angle() {
        let identity = rotation([0.0, 0.0, 1.0], 0.0);
        let tilted = rotation([0.6, 0.0, 0.8], 0.7);
        let axis = [2.0_f64 / 3.0, -1.0 / 3.0, 2.0 / 3.0];
        for angle in [0.0, 1e-9, 3e-9, 1e-6, std::f64::consts::FRAC_PI_2, 3.0, std::f64::consts::PI] {
            for old in [identity, tilted] {
                let new = product(&old, &rotation(axis, angle));
                let got = rotation_angle(&old, &new);
                let error = (got - angle).abs();
                assert!(error <= 1e-12 * angle.max(1.0), "angle {angle}: got {got}, error {error}");
            }
        }
        // About a coordinate axis from the identity, a tiny angle keeps its relative precision.
        let got = rotation_angle(&identity, &rotation([0.0, 0.0, 1.0], 1e-9));
        assert!((got - 1e-9).abs() <= 1e-12 * 1e-9, "{got}");
    }

    #[test]
    fn a_pose_beyond_either_tolerance_is_a_change() {
        let pose = |angle: f64, x: f64| Pose { rotation: rotation([0.0, 0.0, 1.0], angle), translation_mm: [x, 2.0, 3.0] };
        let side = |p: Pose| -> Poses { Some(BTreeMap::from([("ls".to_string(), VariantPoses { order: 0, parts: BTreeMap::from([(None, p)]) })])) };
        let tol = Tolerances::default();
        assert!(compare(&side(pose(0.1, 1.0)), &side(pose(0.1, 1.0 + 5e-7)), &tol).is_empty());
        let moved = compare(&side(pose(0.1, 1.0)), &side(pose(0.1, 2.0)), &tol);
        assert_eq!(moved.len(), 1);
        assert!((moved[0].translation_mm.unwrap_or(0.0) - 1.0).abs() < 1e-12 && moved[0].rotation_mrad.unwrap_or(1.0) < 1e-12);
        let turned = compare(&side(pose(0.1, 1.0)), &side(pose(0.1 + 2e-9, 1.0)), &tol);
        assert_eq!(turned.len(), 1, "2e-6 mrad is beyond the default 1e-6");
        let gone = compare(&side(pose(0.1, 1.0)), &None, &tol);
        assert_eq!((gone[0].kind, gone[0].location()), (DiffKind::Removed, "ls".to_string()));
    }

    #[test]
    fn a_malformed_matrix_names_its_field() {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let write = |text: &str| std::fs::write(dir.path().join("registrations.json"), text).unwrap_or_else(|e| panic!("{e}"));
        write(r#"{"variants": [{"id": "c", "method": "clustering", "kernels": [{"matrix": [[1, 0, 0, 0]]}]}]}"#);
        let message = load(dir.path()).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(message.contains("registrations.json") && message.contains("variants[0].kernels[0].matrix") && message.contains("4x4"), "{message}");
        write(r#"{"variants": [{"id": "r", "method": "residual-field", "residual_field": {}}]}"#);
        let message = load(dir.path()).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(message.contains("variants[0].residual_field.base_pose.matrix"), "{message}");
    }
}
