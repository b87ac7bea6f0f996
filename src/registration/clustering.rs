//! Clustering registration, eqs. (16)-(17): k-means of the training sites' N positions
//! into registration kernels, each with the mean of the three-point transforms rooted at
//! the kernel; a query uses the kernel nearest to its target.

pub use super::parameters::ClusteringParameters;
use nalgebra::{Matrix4, Vector3};

use super::Registration;
use super::error::{RegistrationError, site_list};
use super::fitted::{ClusteringDetails, Fitted, FittedKernel, FittedKind, Pose};
use super::kmeans::{distinct_count, kmeans, nearest_centroid};
use super::three_point::check_min_altitude;
use super::training::{TrainingPoint, check_points, point_sites};
use crate::geometry::{apply, orthogonality_defect, rotation_part, smallest_altitude, three_point_transform};
use crate::random::Stream;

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
        let partition = kmeans(&positions, parameters.k, parameters.restarts, stream).ok_or(RegistrationError::TooFewDistinctPositions {
            k: parameters.k,
            distinct,
            sites: sites.clone(),
        })?;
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
        &self.kernels[nearest_centroid(target, self.kernels.iter().map(|k| &k.center_n))]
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
fn pair_sum(center_n: &Vector3<f64>, center_r: &Vector3<f64>, indices: &[usize], points: &[TrainingPoint], min_altitude_mm: f64) -> (Matrix4<f64>, usize) {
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
        let kernels = self
            .kernels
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
            .collect();
        Fitted::new(self.sites.clone(), FittedKind::Clustering { kernels, clustering: self.details.clone() })
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rigid_inverse, rotation_from_euler_zyx};
    use crate::registration::fixture::paper_frame;

    fn points(layout: &[(f64, f64)], noise: &[(f64, f64, f64)]) -> Vec<TrainingPoint> {
        let to_r = rigid_inverse(&rigid_from_parts(&rotation_from_euler_zyx(0.01, 0.02, 1.5), &Vector3::new(375.0, -790.0, 10.0)));
        layout
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| {
                let n = Vector3::new(x, y, 0.0);
                let (dx, dy, dz) = noise.get(i).copied().unwrap_or_default();
                TrainingPoint { site: format!("S{i}"), n, r: apply(&to_r, &n) + Vector3::new(dx, dy, dz) }
            })
            .collect()
    }

    const CORNERS: [(f64, f64); 4] = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0)];
    const NOISE: [(f64, f64, f64); 4] = [(0.1, -0.05, 0.02), (-0.08, 0.11, 0.0), (0.03, 0.07, -0.12), (-0.02, -0.09, 0.06)];

    /// Eqs. (16)-(17) written out for the corner layout: both clusters have two members,
    /// so every kernel runs over all pairs of the four sites, less the collinear one.
    fn expected_kernel(points: &[TrainingPoint], members: [usize; 2]) -> Matrix4<f64> {
        let cn = (points[members[0]].n + points[members[1]].n) / 2.0;
        let cr = (points[members[0]].r + points[members[1]].r) / 2.0;
        let mut sum = Matrix4::zeros();
        let mut count = 0;
        for g in 0..4 {
            for h in g + 1..4 {
                if [g, h] == members {
                    continue;
                }
                sum += paper_frame([&cn, &points[g].n, &points[h].n]) * paper_frame([&cr, &points[g].r, &points[h].r]).try_inverse().unwrap();
                count += 1;
            }
        }
        sum / count as f64
    }

    #[test]
    fn corner_kernels_match_the_straight_line_computation() {
        let pts = points(&CORNERS, &NOISE);
        let fit = Clustering::fit(&pts, &ClusteringParameters::with_k(2), &mut Stream::for_node(2018, "clustering")).unwrap();
        let kernels = fit.kernels();
        assert_eq!(kernels[0].members, ["S0", "S2"]);
        assert_eq!(kernels[1].members, ["S1", "S3"]);
        for (kernel, members) in kernels.iter().zip([[0, 2], [1, 3]]) {
            assert!(kernel.pairs_from_all_sites);
            assert_eq!(kernel.transforms_averaged, 5);
            assert!((kernel.matrix - expected_kernel(&pts, members)).norm() < 1e-9);
        }
        // A target near (700, 500) uses the right-hand kernel.
        let reading = pts[3].r;
        assert_eq!(fit.map(&reading, &Vector3::new(700.0, 500.0, 0.0)), apply(&kernels[1].matrix, &reading));
        assert_eq!(fit.map(&reading, &Vector3::new(10.0, 500.0, 0.0)), apply(&kernels[0].matrix, &reading));
        let described = fit.describe();
        assert!(described.pose().is_none());
        assert!(matches!(&described.kind, FittedKind::Clustering { kernels, .. } if kernels.len() == 2));
    }

    #[test]
    fn populous_clusters_use_their_own_pairs() {
        let layout = [(0.0, 0.0), (100.0, 0.0), (0.0, 100.0), (2000.0, 0.0), (2100.0, 0.0), (2000.0, 100.0)];
        let pts = points(&layout, &[]);
        let fit = Clustering::fit(&pts, &ClusteringParameters::with_k(2), &mut Stream::for_node(1, "c")).unwrap();
        for kernel in fit.kernels() {
            assert!(!kernel.pairs_from_all_sites);
            assert_eq!(kernel.transforms_averaged, 3);
            assert!(kernel.members.len() == 3);
        }
    }

    #[test]
    fn the_partition_does_not_depend_on_the_seed() {
        let pts = points(&CORNERS, &NOISE);
        let a = Clustering::fit(&pts, &ClusteringParameters::with_k(2), &mut Stream::for_node(1, "x")).unwrap();
        let b = Clustering::fit(&pts, &ClusteringParameters::with_k(2), &mut Stream::for_node(99, "y")).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn refuses_bad_k_duplicate_positions_and_hopeless_kernels() {
        let pts = points(&CORNERS, &NOISE);
        let mut stream = Stream::for_node(0, "c");
        for k in [0, 5] {
            let err = Clustering::fit(&pts, &ClusteringParameters::with_k(k), &mut stream).unwrap_err();
            assert!(matches!(err, RegistrationError::InvalidClusterCount { .. }));
            assert!(err.to_string().contains("S0, S1, S2, S3"), "{err}");
        }
        let stacked = points(&[(0.0, 0.0), (0.0, 0.0), (500.0, 0.0)], &[]);
        let mut stacked = stacked;
        stacked[1].site = "dup".into();
        let err = Clustering::fit(&stacked, &ClusteringParameters::with_k(3), &mut stream).unwrap_err();
        assert!(matches!(err, RegistrationError::TooFewDistinctPositions { distinct: 2, .. }), "{err}");
        let line = points(&[(0.0, 0.0), (100.0, 0.0), (200.0, 0.0), (300.0, 0.0)], &[]);
        let err = Clustering::fit(&line, &ClusteringParameters::with_k(2), &mut stream).unwrap_err();
        assert!(matches!(err, RegistrationError::NoValidKernelPair { .. }), "{err}");
    }
}
