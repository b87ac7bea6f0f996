//! k-means (Lloyd) with k-means++ seeding, several restarts, lowest inertia kept.
//! Deterministic for a given stream: ties in assignment go to the lower cluster index,
//! ties in inertia to the earlier restart, and clusters are numbered by their first member.

use nalgebra::Vector3;

use crate::random::Stream;

const MAX_LLOYD_ITERATIONS: usize = 300;

#[derive(Debug, Clone, PartialEq)]
pub struct KMeans {
    /// Cluster of each point, numbered so cluster c's first member precedes cluster c+1's.
    pub assignment: Vec<usize>,
    pub centroids: Vec<Vector3<f64>>,
    /// Σ |p − centroid|² over all points.
    pub inertia: f64,
}

/// Number of distinct positions among the points.
pub fn distinct_count(points: &[Vector3<f64>]) -> usize {
    (0..points.len()).filter(|&i| !points[..i].contains(&points[i])).count()
}

/// `None` when k is 0 or there are fewer than k distinct points (no k non-empty clusters).
pub fn kmeans(points: &[Vector3<f64>], k: usize, restarts: usize, stream: &mut Stream) -> Option<KMeans> {
    if k == 0 || distinct_count(points) < k {
        return None;
    }
    let mut best: Option<KMeans> = None;
    for _ in 0..restarts.max(1) {
        let centroids = plus_plus_seeds(points, k, stream);
        let candidate = lloyd(points, centroids);
        if best.as_ref().is_none_or(|b| candidate.inertia < b.inertia) {
            best = Some(candidate);
        }
    }
    best.map(canonical_order)
}

/// k-means++ (Arthur & Vassilvitskii 2007): each next seed drawn with probability
/// proportional to its squared distance from the nearest seed so far.
fn plus_plus_seeds(points: &[Vector3<f64>], k: usize, stream: &mut Stream) -> Vec<Vector3<f64>> {
    let mut seeds = vec![points[stream.below(points.len() as u64) as usize]];
    let mut nearest: Vec<f64> = points.iter().map(|p| (p - seeds[0]).norm_squared()).collect();
    while seeds.len() < k {
        let total: f64 = nearest.iter().sum();
        let threshold = stream.uniform() * total;
        let mut cumulative = 0.0;
        // The last point with positive weight catches rounding at the top of the range.
        let mut chosen = nearest.iter().rposition(|&d| d > 0.0).unwrap_or(0);
        for (i, &d) in nearest.iter().enumerate() {
            cumulative += d;
            if d > 0.0 && cumulative > threshold {
                chosen = i;
                break;
            }
        }
        let seed = points[chosen];
        for (d, p) in nearest.iter_mut().zip(points) {
            *d = d.min((p - seed).norm_squared());
        }
        seeds.push(seed);
    }
    seeds
}

/// Index of the centroid nearest to `p`, the first on ties (and 0 when the first distance
/// is NaN); k-means assignment and clustering's choice of kernel share it.
pub fn nearest_centroid<'a>(p: &Vector3<f64>, centroids: impl IntoIterator<Item = &'a Vector3<f64>>) -> usize {
    let mut centroids = centroids.into_iter();
    let (mut best, mut best_distance) = (0, centroids.next().map_or(f64::NAN, |c| (p - c).norm_squared()));
    for (c, centroid) in centroids.enumerate() {
        let distance = (p - centroid).norm_squared();
        if distance < best_distance {
            (best, best_distance) = (c + 1, distance);
        }
    }
    best
}

fn lloyd(points: &[Vector3<f64>], mut centroids: Vec<Vector3<f64>>) -> KMeans {
    let k = centroids.len();
    let mut assignment: Vec<usize> = points.iter().map(|p| nearest_centroid(p, &centroids)).collect();
    for _ in 0..MAX_LLOYD_ITERATIONS {
        refill_empty_clusters(points, &centroids, &mut assignment, k);
        centroids = means(points, &assignment, k);
        let next: Vec<usize> = points.iter().map(|p| nearest_centroid(p, &centroids)).collect();
        if next == assignment {
            break;
        }
        assignment = next;
    }
    refill_empty_clusters(points, &centroids, &mut assignment, k);
    let centroids = means(points, &assignment, k);
    let inertia = points.iter().zip(&assignment).map(|(p, &c)| (p - centroids[c]).norm_squared()).sum();
    KMeans { assignment, centroids, inertia }
}

/// An empty cluster takes the point farthest from its centroid, from a cluster with more
/// than one member (one exists while there are at least k distinct points).
fn refill_empty_clusters(points: &[Vector3<f64>], centroids: &[Vector3<f64>], assignment: &mut [usize], k: usize) {
    for empty in 0..k {
        if assignment.contains(&empty) {
            continue;
        }
        let sizes: Vec<usize> = (0..k).map(|c| assignment.iter().filter(|&&a| a == c).count()).collect();
        let farthest = (0..points.len()).filter(|&i| sizes[assignment[i]] > 1).max_by(|&a, &b| {
            let da = (points[a] - centroids[assignment[a]]).norm_squared();
            let db = (points[b] - centroids[assignment[b]]).norm_squared();
            da.total_cmp(&db).then(b.cmp(&a))
        });
        if let Some(i) = farthest {
            assignment[i] = empty;
        }
    }
}

fn means(points: &[Vector3<f64>], assignment: &[usize], k: usize) -> Vec<Vector3<f64>> {
    (0..k)
        .map(|c| {
            let (sum, count) =
                points.iter().zip(assignment).filter(|&(_, &a)| a == c).fold((Vector3::zeros(), 0usize), |(sum, count), (p, _)| (sum + p, count + 1));
            sum / count.max(1) as f64
        })
        .collect()
}

/// Renumbers clusters in order of their first member, so equal partitions found from
/// different seeds describe themselves identically.
fn canonical_order(result: KMeans) -> KMeans {
    let mut order: Vec<usize> = Vec::new();
    for &c in &result.assignment {
        if !order.contains(&c) {
            order.push(c);
        }
    }
    let renumber = |c: usize| order.iter().position(|&o| o == c).unwrap_or(c);
    KMeans {
        assignment: result.assignment.iter().map(|&c| renumber(c)).collect(),
        centroids: order.iter().map(|&c| result.centroids[c]).collect(),
        inertia: result.inertia,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corners() -> Vec<Vector3<f64>> {
        [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect()
    }

    #[test]
    fn splits_two_separated_groups_and_numbers_them_by_first_member() {
        let group: Vec<_> = [(0.0, 0.0), (10.0, 0.0), (0.0, 10.0), (1000.0, 1000.0), (1010.0, 1000.0)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect();
        let result = kmeans(&group, 2, 10, &mut Stream::for_node(1, "kmeans")).unwrap();
        assert_eq!(result.assignment, [0, 0, 0, 1, 1]);
        assert!((result.centroids[1] - Vector3::new(1005.0, 1000.0, 0.0)).norm() < 1e-12);
        // (200 + 500 + 500)/9 about (10/3, 10/3), plus 25 + 25 about (1005, 1000).
        assert!((result.inertia - (1200.0 / 9.0 + 50.0)).abs() < 1e-9, "{}", result.inertia);
        let again = kmeans(&group, 2, 10, &mut Stream::for_node(1, "kmeans")).unwrap();
        assert_eq!(result, again);
    }

    #[test]
    fn rectangle_corners_pair_along_the_long_side() {
        // 750 x 525: splitting across the long side (x) gives the lower inertia.
        let result = kmeans(&corners(), 2, 10, &mut Stream::for_node(2018, "clustering")).unwrap();
        assert_eq!(result.assignment, [0, 1, 0, 1]);
        assert!((result.inertia - 4.0 * 262.5f64.powi(2)).abs() < 1e-9);
    }

    #[test]
    fn refuses_k_zero_and_too_few_distinct_points() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert!(kmeans(&corners(), 0, 3, &mut Stream::for_node(0, "k")).is_none());
        assert!(kmeans(&[p, p, p], 2, 3, &mut Stream::for_node(0, "k")).is_none());
        let one_each = kmeans(&corners(), 4, 3, &mut Stream::for_node(0, "k")).unwrap();
        assert_eq!(one_each.assignment, [0, 1, 2, 3]);
        assert_eq!(one_each.inertia, 0.0);
    }
}
