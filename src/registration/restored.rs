//! A fitted registration restored from its description (`Fitted`), so a result loaded
//! from the cache maps points exactly as the freshly fitted one did.

use nalgebra::{Matrix4, Vector3};

use super::error::RegistrationError;
use super::residual_field::ResidualField;
use super::{Fitted, Registration};
use crate::geometry::apply;

pub struct Restored {
    fitted: Fitted,
    matrix: Option<Matrix4<f64>>,
    kernels: Vec<(Vector3<f64>, Matrix4<f64>)>,
    /// A residual-field variant: its base's matrix and the field applied after it.
    field: Option<(Matrix4<f64>, ResidualField)>,
}

fn matrix(rows: &[[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| rows[r][c])
}

impl Restored {
    pub fn new(fitted: &Fitted) -> Result<Restored, RegistrationError> {
        let kernels: Vec<(Vector3<f64>, Matrix4<f64>)> = fitted.kernels.iter().flatten().map(|k| (Vector3::from(k.center_n), matrix(&k.pose.matrix))).collect();
        let single = fitted.pose.as_ref().map(|p| matrix(&p.matrix));
        let field = match &fitted.residual_field {
            Some(details) => {
                details.field.check()?;
                Some((matrix(&details.base_pose.matrix), details.field.clone()))
            }
            None => None,
        };
        if single.is_none() && kernels.is_empty() && field.is_none() {
            return Err(RegistrationError::InvalidParameter {
                name: "fitted",
                value: fitted.id.clone(),
                expected: "a description with a matrix, kernels or a residual field",
            });
        }
        Ok(Restored { fitted: fitted.clone(), matrix: single, kernels, field })
    }
}

impl Registration for Restored {
    fn map(&self, p_r: &Vector3<f64>, target: &Vector3<f64>) -> Vector3<f64> {
        if let Some((base, field)) = &self.field {
            return field.apply(&apply(base, p_r));
        }
        if let Some(m) = &self.matrix {
            return apply(m, p_r);
        }
        // Nearest kernel to the target, the first on ties (as `Clustering::nearest_kernel`).
        let mut best = &self.kernels[0];
        for kernel in &self.kernels[1..] {
            if (kernel.0 - target).norm_squared() < (best.0 - target).norm_squared() {
                best = kernel;
            }
        }
        apply(&best.1, p_r)
    }

    fn describe(&self) -> Fitted {
        self.fitted.clone()
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        self.matrix
    }
}
