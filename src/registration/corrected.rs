//! The residual-field method: a base registration with one R to N transform, plus the
//! smooth field of its residuals at the training sites (`residual_field`), fitted on
//! the base's own training sites. A robot reading p maps to
//! `field.apply(base · p)`; the field's smoothing is chosen by leave-one-out on the
//! training sites alone.

use nalgebra::{Matrix4, Vector3};

use super::Registration;
use super::error::RegistrationError;
use super::fitted::{Fitted, FittedKind, Pose, ResidualFieldDetails};
use super::residual_field::{FieldPoint, ResidualField};
use super::training::{TrainingPoint, check_points};
use crate::geometry::apply;

#[derive(Debug, Clone, PartialEq)]
pub struct Corrected {
    base_id: String,
    base: Matrix4<f64>,
    field: ResidualField,
    sites: Vec<String>,
    base_training_rms_mm: f64,
    corrected_training_rms_mm: f64,
}

impl Corrected {
    /// The field of the residuals `base` leaves at `points` (one mean reading per
    /// training site), over the base transform of variant `base_id`.
    pub fn fit(base_id: &str, base: &Matrix4<f64>, points: &[TrainingPoint]) -> Result<Corrected, RegistrationError> {
        check_points(points)?;
        if let Some(index) = base.iter().position(|v| !v.is_finite()) {
            return Err(RegistrationError::InvalidParameter {
                name: "residual-field base",
                value: format!("{base_id} (matrix element {index} is not finite)"),
                expected: "a finite R to N transform",
            });
        }
        let field_points: Vec<FieldPoint> = points.iter().map(|p| FieldPoint { site: p.site.clone(), n: p.n, mapped: apply(base, &p.r) }).collect();
        let field = ResidualField::fit(&field_points)?;
        let rms = |errors: &mut dyn Iterator<Item = f64>| {
            let (sum, count) = errors.fold((0.0, 0usize), |(s, c), e| (s + e * e, c + 1));
            (sum / count.max(1) as f64).sqrt()
        };
        let base_training_rms_mm = rms(&mut field_points.iter().map(|p| p.residual().norm()));
        let corrected_training_rms_mm = rms(&mut field_points.iter().map(|p| (p.n - field.apply(&p.mapped)).norm()));
        Ok(Corrected {
            base_id: base_id.to_string(),
            base: *base,
            field,
            sites: points.iter().map(|p| p.site.clone()).collect(),
            base_training_rms_mm,
            corrected_training_rms_mm,
        })
    }

    pub fn field(&self) -> &ResidualField {
        &self.field
    }

    pub fn details(&self) -> ResidualFieldDetails {
        ResidualFieldDetails {
            base: self.base_id.clone(),
            base_pose: Pose::of(&self.base),
            field: self.field.clone(),
            base_training_rms_mm: self.base_training_rms_mm,
            corrected_training_rms_mm: self.corrected_training_rms_mm,
        }
    }
}

impl Registration for Corrected {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        self.field.apply(&apply(&self.base, p_r))
    }

    fn describe(&self) -> Fitted {
        Fitted::new(self.sites.clone(), FittedKind::ResidualField { residual_field: self.details() })
    }

    /// No single matrix: the field bends the map, so no rigid transform describes it.
    fn matrix(&self) -> Option<Matrix4<f64>> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rigid_inverse, rotation_from_euler_zyx};
    use crate::registration::restored::Restored;

    /// A 4x4 grid over 750 x 525 mm, read through a rigid motion plus a smooth bend of
    /// 0.5 mm amplitude (a systematic robot error) that no rigid fit removes.
    fn bent_grid() -> (Matrix4<f64>, Vec<TrainingPoint>) {
        let n_to_r = rigid_inverse(&rigid_from_parts(&rotation_from_euler_zyx(0.02, -0.01, 1.2), &Vector3::new(300.0, -700.0, 15.0)));
        let points = (0..16)
            .map(|i| {
                let n = Vector3::new((i % 4) as f64 * 250.0, (i / 4) as f64 * 175.0, 0.0);
                let bend = Vector3::new((n.x / 400.0).sin(), (n.y / 300.0).cos(), 0.2 * (n.x / 500.0).cos()) * 0.5;
                TrainingPoint { site: format!("S{i:02}"), n, r: apply(&n_to_r, &(n + bend)) }
            })
            .collect();
        (rigid_inverse(&n_to_r), points)
    }

    #[test]
    fn the_field_reduces_the_training_residuals_and_restores_exactly() {
        let (base, points) = bent_grid();
        let corrected = Corrected::fit("ls", &base, &points).unwrap();
        let details = corrected.details();
        assert!(details.base_training_rms_mm > 0.3, "{}", details.base_training_rms_mm);
        assert!(details.corrected_training_rms_mm < 0.5 * details.base_training_rms_mm, "{details:?}");
        assert!(!details.field.is_zero());
        // Through JSON and back, the description maps every point bit for bit as the fit.
        let json = serde_json::to_string(&corrected.describe().with_id("rf")).unwrap();
        let restored = Restored::new(&serde_json::from_str(&json).unwrap()).unwrap();
        for p in &points {
            let probe = p.r + Vector3::new(3.0, -7.0, 1.0);
            assert_eq!(restored.map(&probe, &p.n), corrected.map(&probe, &p.n));
        }
        assert!(restored.matrix().is_none() && corrected.matrix().is_none());
    }

    #[test]
    fn rigid_data_leaves_the_base_unchanged() {
        // Exactly rigid readings: zero residuals, so the correction is zero everywhere.
        let (base, mut points) = bent_grid();
        let to_r = rigid_inverse(&base);
        for p in &mut points {
            p.r = apply(&to_r, &p.n);
        }
        let corrected = Corrected::fit("ls", &base, &points).unwrap();
        let far = Vector3::new(-2000.0, 5000.0, 30.0);
        let gap = (corrected.map(&far, &far) - apply(&base, &far)).norm();
        assert!(gap < 1e-9, "{gap}");
        assert!(corrected.details().corrected_training_rms_mm < 1e-9);
    }

    #[test]
    fn refuses_a_non_finite_base() {
        let (mut base, points) = bent_grid();
        base[(0, 3)] = f64::NAN;
        assert!(matches!(Corrected::fit("ls", &base, &points), Err(RegistrationError::InvalidParameter { .. })));
    }
}
