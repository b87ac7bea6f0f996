//! Which training sites a drafted experiment names: the three-point triangle, its order,
//! and the spread sites of the five-point variants (docs/methods.md, "Drafting an
//! experiment"). Pure geometry on site positions, indexed in site order.

use nalgebra::Vector3;

use crate::geometry::smallest_altitude;

/// Two scores within this relative distance of each other count as tied: mirror images
/// of one triangle differ in the last bits, and the earlier sites must win.
const TIE: f64 = 1e-9;

fn at_least(value: f64, best: f64) -> bool {
    value >= best - TIE * best.abs()
}

/// The two singular values of the centred triangle (mm; the third is zero), the smaller
/// first: its spread along its narrowest and its widest direction. The smaller bounds how
/// well the triangle fixes the tilt about its long axis. Zero for collinear points.
pub fn spreads(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> (f64, f64) {
    let (u, v) = (b - a, c - a);
    let normal = u.cross(&v);
    // |ab × ac|² is four times the squared area; the centred scatter's eigenvalues multiply
    // to a third of it.
    let area2 = normal.norm_squared();
    if area2 <= 0.0 {
        let sum = (u.norm_squared() + (c - b).norm_squared() + v.norm_squared()) / 3.0;
        return (0.0, sum.sqrt());
    }
    // The scatter in the triangle's own plane, whose eigenvalues come without the
    // cancellation the 3x3 invariants suffer on a nearly isotropic (equilateral) triangle.
    let e1 = u.normalize();
    let e2 = normal.cross(&u).normalize();
    let centroid = (a + b + c) / 3.0;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in [a, b, c] {
        let (x, y) = ((p - centroid).dot(&e1), (p - centroid).dot(&e2));
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    let larger = (sxx + syy) / 2.0 + ((sxx - syy) / 2.0).hypot(sxy);
    ((area2 / 3.0 / larger).sqrt(), larger.sqrt())
}

/// Of the triangles of `points` whose smallest altitude is at least `min_altitude_mm` (what
/// a three-point fit accepts), the one with the largest smaller `spreads`, then the largest
/// larger one, then the first in site order; as ascending indices with its narrow spread.
/// None when there is no such triangle.
pub fn best_triangle(points: &[Vector3<f64>], min_altitude_mm: f64) -> Option<([usize; 3], f64)> {
    let n = points.len();
    let wide = move |[i, j, k]: [usize; 3]| smallest_altitude(&points[i], &points[j], &points[k]) >= min_altitude_mm;
    let triples = move || (0..n).flat_map(move |i| (i + 1..n).flat_map(move |j| (j + 1..n).map(move |k| [i, j, k]))).filter(move |&t| wide(t));
    let spread = |[i, j, k]: [usize; 3]| spreads(&points[i], &points[j], &points[k]);
    let narrow = triples().map(|t| spread(t).0).reduce(f64::max)?;
    let widest = triples().map(spread).filter(|s| at_least(s.0, narrow)).map(|s| s.1).reduce(f64::max)?;
    triples().find(|&t| at_least(spread(t).0, narrow) && at_least(spread(t).1, widest)).map(|t| (t, spread(t).0))
}

/// The interior angle (radians) of the triangle at `at`, between the sides to `p` and `q`.
pub fn angle(at: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let (u, v) = (p - at, q - at);
    u.cross(&v).norm().atan2(u.dot(&v))
}

/// The three-point order of a triangle: the origin at its widest angle, the x axis toward
/// the farther of the other two vertices, the third vertex last (eqs. 1-5 put the origin
/// at the first point and x toward the second). Ties go to the earlier index.
pub fn three_point_order(points: &[Vector3<f64>], triangle: [usize; 3]) -> [usize; 3] {
    let mut sorted = triangle;
    sorted.sort_unstable();
    let [a, b, c] = sorted;
    let angles =
        [(a, angle(&points[a], &points[b], &points[c])), (b, angle(&points[b], &points[c], &points[a])), (c, angle(&points[c], &points[a], &points[b]))];
    let widest = angles.iter().map(|&(_, w)| w).fold(f64::MIN, f64::max);
    let origin = angles.iter().find(|&&(_, w)| at_least(w, widest)).map_or(a, |&(i, _)| i);
    let others: Vec<usize> = sorted.into_iter().filter(|&i| i != origin).collect();
    let distance = |i: usize| (points[i] - points[origin]).norm();
    let farther = distance(others[0]).max(distance(others[1]));
    let x = if at_least(distance(others[0]), farther) { others[0] } else { others[1] };
    let third = if x == others[0] { others[1] } else { others[0] };
    [origin, x, third]
}

/// `count` spread sites by farthest-point sampling (Gonzalez 1985): the two points
/// farthest apart, then repeatedly the point whose distance to the nearest chosen one is
/// largest, the first in site order among ties. Returns the indices in the order chosen,
/// each with that distance (mm; for the first two, their distance apart).
pub fn spread_sites(points: &[Vector3<f64>], count: usize) -> Vec<(usize, f64)> {
    let n = points.len();
    let pairs = || (0..n).flat_map(move |i| (i + 1..n).map(move |j| (i, j)));
    let apart = |(i, j): (usize, usize)| (points[i] - points[j]).norm();
    let Some(diameter) = pairs().map(apart).reduce(f64::max) else { return Vec::new() };
    let Some((a, b)) = pairs().find(|&p| at_least(apart(p), diameter)) else { return Vec::new() };
    let mut chosen = vec![(a, diameter), (b, diameter)];
    chosen.truncate(count);
    while chosen.len() < count.min(n) {
        let gap = |i: usize| chosen.iter().map(|&(c, _)| (points[i] - points[c]).norm()).fold(f64::INFINITY, f64::min);
        let candidates = || (0..n).filter(|i| !chosen.iter().any(|&(c, _)| c == *i));
        let Some(widest) = candidates().map(gap).reduce(f64::max) else { break };
        let Some(next) = candidates().find(|&i| at_least(gap(i), widest)) else { break };
        chosen.push((next, widest));
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spreads_narrow(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
        spreads(a, b, c).0
    }

    fn grid(columns: usize, rows: usize, pitch: f64) -> Vec<Vector3<f64>> {
        (0..rows).flat_map(|y| (0..columns).map(move |x| Vector3::new(x as f64 * pitch, y as f64 * pitch, 0.0))).collect()
    }

    #[test]
    fn the_narrow_spread_is_the_smaller_singular_value() {
        // (0,0), (200,0), (100,200): centred scatter diag(20000, 80000/3), no cross term.
        let p = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(200.0, 0.0, 0.0), Vector3::new(100.0, 200.0, 0.0)];
        assert!((spreads_narrow(&p[0], &p[1], &p[2]) - 20000f64.sqrt()).abs() < 1e-9);
        // Equilateral with side s: isotropic, both singular values s / sqrt(2).
        let s = 300.0;
        let q = [Vector3::zeros(), Vector3::new(s, 0.0, 0.0), Vector3::new(s / 2.0, s * 3f64.sqrt() / 2.0, 0.0)];
        assert!((spreads_narrow(&q[0], &q[1], &q[2]) - s / 2f64.sqrt()).abs() < 1e-9);
        // Out of the plane z = 0 the measure is the same: it is rotation invariant.
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        assert!((spreads_narrow(&(r * q[0]), &(r * q[1]), &(r * q[2])) - s / 2f64.sqrt()).abs() < 1e-9);
        // The wide spread of the first: sqrt(80000 / 3).
        assert!((spreads(&p[0], &p[1], &p[2]).1 - (80000.0f64 / 3.0).sqrt()).abs() < 1e-9);
        let line = [Vector3::zeros(), Vector3::new(1.0, 1.0, 1.0), Vector3::new(5.0, 5.0, 5.0)];
        assert_eq!(spreads_narrow(&line[0], &line[1], &line[2]), 0.0);
    }

    #[test]
    fn spreads_agree_with_a_general_svd() {
        let triangles = [
            [Vector3::new(0.0, 0.0, 0.0), Vector3::new(750.0, 0.0, 0.0), Vector3::new(0.0, 525.0, 0.0)],
            [Vector3::new(744.3, -366.0, 0.1), Vector3::new(520.2, 70.9, -3.2), Vector3::new(310.0, -810.4, 2.5)],
            [Vector3::new(1.0, 2.0, 3.0), Vector3::new(1.5, 2.1, 2.0), Vector3::new(400.0, -3.0, 77.0)],
        ];
        for [a, b, c] in triangles {
            let centroid = (a + b + c) / 3.0;
            let centred = nalgebra::Matrix3::from_rows(&[(a - centroid).transpose(), (b - centroid).transpose(), (c - centroid).transpose()]);
            let mut singular: Vec<f64> = centred.svd(false, false).singular_values.iter().copied().collect();
            singular.sort_by(|x, y| y.total_cmp(x));
            let (narrow, wide) = spreads(&a, &b, &c);
            assert!((wide - singular[0]).abs() < 1e-9 * singular[0], "{wide} {singular:?}");
            assert!((narrow - singular[1]).abs() < 1e-9 * singular[0], "{narrow} {singular:?}");
        }
    }

    #[test]
    fn on_a_three_by_three_grid_the_best_triangle_is_two_corners_and_the_far_midpoint() {
        // Sites 0..8 row by row on a 100 mm pitch. Corners 0 and 2 with the top middle 7
        // (base 200, height 200) spread 100 sqrt(2) mm along x, their narrower way; the
        // three mirror images tie, and the first in site order wins.
        let points = grid(3, 3, 100.0);
        let (triangle, spread) = best_triangle(&points, 10.0).unwrap();
        assert_eq!(triangle, [0, 2, 7]);
        assert!((spread - 100.0 * 2f64.sqrt()).abs() < 1e-9);
        // Origin at a base corner (63.4°, tied with the other: the first), x toward the
        // apex (223.6 mm, farther than the other corner at 200 mm).
        assert_eq!(three_point_order(&points, triangle), [0, 7, 2]);
    }

    #[test]
    fn on_a_hexagon_the_best_triangle_is_equilateral() {
        let points: Vec<_> = (0..6).map(|k| Vector3::new((k as f64 * 60f64.to_radians()).cos(), (k as f64 * 60f64.to_radians()).sin(), 0.0) * 100.0).collect();
        let (triangle, spread) = best_triangle(&points, 10.0).unwrap();
        assert_eq!(triangle, [0, 2, 4]);
        assert!((spread - 100.0 * 1.5f64.sqrt()).abs() < 1e-9);
        // All angles tie: the origin is the first site; both others tie in distance too.
        assert_eq!(three_point_order(&points, triangle), [0, 2, 4]);
    }

    #[test]
    fn ties_go_to_site_order_and_the_right_angle_is_the_origin() {
        // A square's corners and its centre: the four corner triangles are congruent.
        let points = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::new(100.0, 100.0, 0.0),
            Vector3::new(0.0, 100.0, 0.0),
            Vector3::new(50.0, 50.0, 0.0),
        ];
        assert_eq!(best_triangle(&points, 10.0).unwrap().0, [0, 1, 2]);
        // Right angle at 1; sites 0 and 2 are both 100 mm away: x toward the first.
        assert_eq!(three_point_order(&points, [0, 1, 2]), [1, 0, 2]);
        // A scalene right triangle listed in any order: origin at the right angle, x toward
        // the farther vertex (the paper's Large 3-point: S01, then S04 750 mm away, then S13).
        let paper = vec![Vector3::new(0.0, 525.0, 0.0), Vector3::new(750.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.0)];
        assert_eq!(three_point_order(&paper, [0, 1, 2]), [2, 1, 0]);
    }

    #[test]
    fn fewer_than_three_points_or_only_thin_triangles_have_no_triangle() {
        assert!(best_triangle(&grid(2, 1, 100.0), 10.0).is_none());
        assert!(best_triangle(&[], 10.0).is_none());
        // Four sites on a line and one 5 mm off it: every triangle is thinner than 10 mm.
        let mut points = grid(4, 1, 100.0);
        points.push(Vector3::new(150.0, 5.0, 0.0));
        assert!(best_triangle(&points, 10.0).is_none());
        // With a 20 mm offset, the two ends and the offset site spread as narrowly (16.3 mm)
        // as the two middle sites and it, but wider along the line: they win.
        points[4].y = 20.0;
        assert_eq!(best_triangle(&points, 10.0).unwrap().0, [0, 3, 4]);
    }

    fn chosen(points: &[Vector3<f64>], count: usize) -> Vec<usize> {
        spread_sites(points, count).into_iter().map(|(i, _)| i).collect()
    }

    #[test]
    fn spread_sites_on_a_grid_are_the_corners_and_the_centre() {
        // 3 x 3 on 100 mm: the diagonals tie (the first, 0-8, wins), then corners 2 and 6
        // tie at 200 mm from their nearest (2 first), then 6, then the centre at 141.4 mm.
        let points = grid(3, 3, 100.0);
        let spread = spread_sites(&points, 5);
        assert_eq!(spread.iter().map(|&(i, _)| i).collect::<Vec<_>>(), [0, 8, 2, 6, 4]);
        let distances: Vec<f64> = spread.iter().map(|&(_, d)| d).collect();
        for (d, expected) in distances.iter().zip([200.0 * 2f64.sqrt(), 200.0 * 2f64.sqrt(), 200.0, 200.0, 100.0 * 2f64.sqrt()]) {
            assert!((d - expected).abs() < 1e-9, "{distances:?}");
        }
        // 5 x 5: the same pattern at twice the size, the centre 12 last.
        assert_eq!(chosen(&grid(5, 5, 100.0), 5), [0, 24, 4, 20, 12]);
    }

    #[test]
    fn spread_sites_of_the_paper_layout_are_its_large_five_point_pattern() {
        // tase2018's registration sites S01, S02, S04, S05, S10, S13, S16: the corners S01,
        // S16, S04, S13, then S10 (325 mm from S13), the paper's Large 5-point.
        let points: Vec<_> = [(0.0, 0.0), (250.0, 0.0), (750.0, 0.0), (0.0, 175.0), (300.0, 400.0), (0.0, 525.0), (750.0, 525.0)]
            .into_iter()
            .map(|(x, y)| Vector3::new(x, y, 0.0))
            .collect();
        let spread = spread_sites(&points, 5);
        assert_eq!(spread.iter().map(|&(i, _)| i).collect::<Vec<_>>(), [0, 6, 2, 5, 4]);
        assert!((spread[4].1 - (300f64.powi(2) + 125f64.powi(2)).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn spread_sites_stop_when_the_sites_run_out() {
        let points = grid(2, 2, 100.0);
        assert_eq!(chosen(&points, 5), [0, 3, 1, 2]);
        assert_eq!(chosen(&points, 1), [0]);
        assert!(spread_sites(&points[..1], 5).is_empty());
    }
}
