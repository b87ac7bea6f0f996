//! Errors of the geometric primitives: degenerate point sets.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    #[error("points {first} and {second} coincide (distance {distance_mm:e} mm); three distinct points are needed")]
    Coincident { first: usize, second: usize, distance_mm: f64 },
    #[error("the three points are collinear (distance of the third from the line {offset_mm:e} mm); a triangle is needed")]
    Collinear { offset_mm: f64 },
    #[error("{got} point pairs given; at least {needed} are needed")]
    TooFewPoints { got: usize, needed: usize },
    #[error("the point set is collinear or coincident (singular values {singular_values:?}); a rigid fit needs three non-collinear points")]
    RankDeficient { singular_values: [f64; 3] },
    #[error("the point sets have different lengths ({left} and {right}); pairs are needed")]
    LengthMismatch { left: usize, right: usize },
    #[error("a coordinate is not finite (point {index}); finite numbers are needed")]
    NonFinite { index: usize },
    #[error("the quaternion has norm {norm:e}; a non-zero quaternion [w, x, y, z] is needed")]
    ZeroQuaternion { norm: f64 },
    #[error("the singular value decomposition did not converge")]
    NoConvergence,
}
