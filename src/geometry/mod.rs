//! Geometry of rigid registration: rigid 4x4 transforms, the three-point frame operator
//! of eqs. (1)-(5), Euler ZYX angles, the least-squares rigid fit and the point moments
//! it reads, the least-squares similarity (whose scale tells units apart), rotation
//! means and the small measures (orthogonality defect, triangle altitude) the methods
//! rely on, and `lanes` of f64 for evaluating several poses at once.

pub mod error;
pub mod euler;
pub mod frame;
pub mod kabsch;
pub mod lanes;
pub mod moments;
pub mod orthogonality;
pub mod pose;
pub mod rigid;
pub mod rotation_mean;
pub mod similarity;
pub mod svd;
pub mod symmetric_eigen;
pub mod triangle;

pub use error::GeometryError;
pub use euler::{euler_zyx_from_rotation, euler_zyx_rows, rotation_from_euler_zyx};
pub use frame::{frame_from_points, three_point_transform};
pub use kabsch::{kabsch, rigid_fit};
pub use moments::PointMoments;
pub use orthogonality::{EXACT_ROTATION_DEFECT, orthogonality_defect};
pub use rigid::{apply, rigid_from_parts, rigid_inverse, rotation_part, row_major, translation_part};
pub use rotation_mean::{chordal_mean, nearest_rotation, rotation_angle};
pub use similarity::{Similarity, umeyama};
pub use triangle::{has_wide_triangle, smallest_altitude};

/// Below this length (mm) two points count as coincident, and a cross product as zero.
pub const DEGENERACY_TOLERANCE_MM: f64 = 1e-9;
