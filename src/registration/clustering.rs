//! Clustering registration, eqs. (16)-(17): k-means of the training sites' N positions
//! into registration kernels, each with the mean of the three-point transforms rooted at
//! the kernel; a query uses the kernel nearest to its target.

use nalgebra::{Matrix4, Vector3};

use super::error::{RegistrationError, site_list};
use super::fitted::{ClusteringDetails, Fitted, FittedKernel, Method, Pose};
use super::kmeans::{distinct_count, kmeans};
use super::three_point::check_min_altitude;
use super::training::{TrainingPoint, check_points, point_sites};
use super::{DEFAULT_MIN_ALTITUDE_MM, Registration};
use crate::geometry::{apply, orthogonality_defect, rotation_part, smallest_altitude, three_point_transform};
use crate::random::Stream;

#[derive(Debug, Clone, Copy, PartialEq)]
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

/// One registration kernel: centroid in N, mean reading in R, and eq. (16)'s matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel {
    pub center_n: Vector3<f64>,
    pub center_r: Vector3<f64>,
    pub matrix: Matrix4<f64>,
    pub members: Vec<String>,
    pub transforms_averaged: usize,
    pub pairs_from_all_sites: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    sites: Vec<String>,
    kernels: Vec<Kernel>,
    details: ClusteringDetails,
}

impl Clustering {
    pub fn fit(points: &[TrainingPoint], parameters: &ClusteringParameters, stream: &mut Stream) -> Result<Clustering, RegistrationError> {
        let sites = point_sites(points);
        if parameters.k == 0 || parameters.k > points.len() {
            return Err(RegistrationError::InvalidClusterCount { k: parameters.k, count: points.len(), sites });
        }
        check_min_altitude(parameters.min_altitude_mm)?;
        check_points(points)?;
        let positions: Vec<Vector3<f64>> = points.iter().map(|p| p.n).collect();
        let distinct = distinct_count(&positions);
        let partition = kmeans(&positions, parameters.k, parameters.restarts, stream)
            .ok_or(RegistrationError::TooFewDistinctPositions { k: parameters.k, distinct, sites: sites.clone() })?;
        let kernels = (0..parameters.k)
            .map(|c| {
                let members: Vec<usize> = (0..points.len()).filter(|&i| partition.assignment[i] == c).collect();
                kernel(c, &members, points, parameters.min_altitude_mm)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Clustering {
            sites: points.iter().map(|p| p.site.clone()).collect(),
            kernels,
            details: ClusteringDetails {
                k: parameters.k,
                restarts: parameters.restarts.max(1),
                min_altitude_mm: parameters.min_altitude_mm,
                inertia_mm2: partition.inertia,
            },
        })
    }

    pub fn kernels(&self) -> &[Kernel] {
        &self.kernels
    }

    /// The kernel whose N centroid is nearest to `target` (ties: the lower index).
    pub fn nearest_kernel(&self, target: &Vector3<f64>) -> &Kernel {
        let mut best = &self.kernels[0];
        for kernel in &self.kernels[1..] {
            if (kernel.center_n - target).norm_squared() < (best.center_n - target).norm_squared() {
                best = kernel;
            }
        }
        best
    }
}

/// Eqs. (16)-(17) for one cluster. The pairs g < h run over the members; when none of
/// them forms a usable triangle with the kernel (a cluster of one or two sites always
/// fails, the centroid being on their line) they run over all training sites.
fn kernel(index: usize, members: &[usize], points: &[TrainingPoint], min_altitude_mm: f64) -> Result<Kernel, RegistrationError> {
    let count = members.len() as f64;
    let center_n = members.iter().map(|&i| points[i].n).sum::<Vector3<f64>>() / count;
    let center_r = members.iter().map(|&i| points[i].r).sum::<Vector3<f64>>() / count;
    let everyone: Vec<usize> = (0..points.len()).collect();
    let (sum, used, pairs_from_all_sites) = match pair_sum(&center_n, &center_r, members, points, min_altitude_mm) {
        (_, 0) => {
            let (sum, used) = pair_sum(&center_n, &center_r, &everyone, points, min_altitude_mm);
            (sum, used, true)
        }
        (sum, used) => (sum, used, false),
    };
    if used == 0 {
        return Err(RegistrationError::NoValidKernelPair {
            kernel: index,
            members: site_list(members.iter().map(|&i| points[i].site.as_str())),
            sites: point_sites(points),
            min_altitude_mm,
        });
    }
    Ok(Kernel {
        center_n,
        center_r,
        matrix: sum / used as f64,
        members: members.iter().map(|&i| points[i].site.clone()).collect(),
        transforms_averaged: used,
        pairs_from_all_sites,
    })
}

/// Σ of H({kernel, p_g, p_h}) over usable pairs g < h of `indices`, and their number.
fn pair_sum(
    center_n: &Vector3<f64>,
    center_r: &Vector3<f64>,
    indices: &[usize],
    points: &[TrainingPoint],
    min_altitude_mm: f64,
) -> (Matrix4<f64>, usize) {
    let mut sum = Matrix4::zeros();
    let mut used = 0;
    for (a, &g) in indices.iter().enumerate() {
        for &h in &indices[a + 1..] {
            let (pg, ph) = (&points[g], &points[h]);
            if smallest_altitude(center_n, &pg.n, &ph.n) < min_altitude_mm || smallest_altitude(center_r, &pg.r, &ph.r) < min_altitude_mm {
                continue;
            }
            if let Ok(transform) = three_point_transform([center_n, &pg.n, &ph.n], [center_r, &pg.r, &ph.r]) {
                sum += transform;
                used += 1;
            }
        }
    }
    (sum, used)
}

impl Registration for Clustering {
    fn map(&self, p_r: &Vector3<f64>, target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.nearest_kernel(target).matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        let mut fitted = Fitted::new(Method::Clustering, self.sites.clone(), None);
        fitted.kernels = Some(
            self.kernels
                .iter()
                .map(|k| FittedKernel {
                    center_n: k.center_n.into(),
                    center_r: k.center_r.into(),
                    pose: Pose::of(&k.matrix),
                    members: k.members.clone(),
                    transforms_averaged: k.transforms_averaged,
                    pairs_from_all_sites: k.pairs_from_all_sites,
                    orthogonality_defect: orthogonality_defect(&rotation_part(&k.matrix)),
                })
                .collect(),
        );
        fitted.clustering = Some(self.details.clone());
        fitted
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        None
    }
}
