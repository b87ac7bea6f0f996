//! A fitted registration restored from its description (`Fitted`), so a result loaded
//! from the cache maps points exactly as the freshly fitted one did.

use nalgebra::{Matrix4, Vector3};

use super::error::RegistrationError;
use super::kmeans::nearest_centroid;
use super::residual_field::ResidualField;
use super::{Fitted, FittedKind, Registration};
use crate::geometry::apply;

pub struct Restored {
    fitted: Fitted,
    mapping: Mapping,
}

/// The description's matrices, converted once.
enum Mapping {
    Rigid(Matrix4<f64>),
    /// Kernel centroids in N and their matrices, in the description's order.
    Kernels(Vec<Vector3<f64>>, Vec<Matrix4<f64>>),
    Field(Matrix4<f64>, ResidualField),
}

impl Restored {
    pub fn new(fitted: &Fitted) -> Result<Restored, RegistrationError> {
        let mapping = match &fitted.kind {
            FittedKind::Clustering { kernels, .. } if kernels.is_empty() => {
                return Err(RegistrationError::InvalidParameter {
                    name: "fitted",
                    value: fitted.id.clone(),
                    expected: "a clustering with at least one kernel",
                });
            }
            FittedKind::Clustering { kernels, .. } => {
                Mapping::Kernels(kernels.iter().map(|k| Vector3::from(k.center_n)).collect(), kernels.iter().map(|k| k.pose.to_matrix()).collect())
            }
            FittedKind::ResidualField { residual_field } => {
                residual_field.field.check()?;
                Mapping::Field(residual_field.base_pose.to_matrix(), residual_field.field.clone())
            }
            FittedKind::ThreePoint { pose }
            | FittedKind::Combinatorial { pose, .. }
            | FittedKind::Annealing { pose, .. }
            | FittedKind::LeastSquares { pose, .. } => Mapping::Rigid(pose.to_matrix()),
        };
        Ok(Restored { fitted: fitted.clone(), mapping })
    }
}

impl Registration for Restored {
    fn map(&self, p_r: &Vector3<f64>, target: &Vector3<f64>) -> Vector3<f64> {
        match &self.mapping {
            Mapping::Rigid(m) => apply(m, p_r),
            Mapping::Kernels(centers, matrices) => apply(&matrices[nearest_centroid(target, centers)], p_r),
            Mapping::Field(base, field) => field.apply(&apply(base, p_r)),
        }
    }

    fn describe(&self) -> Fitted {
        self.fitted.clone()
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        match self.mapping {
            Mapping::Rigid(m) => Some(m),
            Mapping::Kernels(..) | Mapping::Field(..) => None,
        }
    }
}
