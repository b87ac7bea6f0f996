//! The collinearity measure of a point triple: its smallest triangle altitude.

use nalgebra::Vector3;

/// The smallest altitude of the triangle (mm): twice the area over the longest side.
/// Zero for coincident or collinear points.
pub fn smallest_altitude(p1: &Vector3<f64>, p2: &Vector3<f64>, p3: &Vector3<f64>) -> f64 {
    let longest_squared = (p2 - p1).norm_squared().max((p3 - p1).norm_squared()).max((p3 - p2).norm_squared());
    if longest_squared == 0.0 {
        return 0.0;
    }
    (p2 - p1).cross(&(p3 - p1)).norm() / longest_squared.sqrt()
}

/// Whether some three of `points` make a triangle with altitude `min_altitude_mm` or more:
/// a rigid fit to them is determined.
pub fn has_wide_triangle(points: &[Vector3<f64>], min_altitude_mm: f64) -> bool {
    let n = points.len();
    (0..n).any(|a| (a + 1..n).any(|b| (b + 1..n).any(|c| smallest_altitude(&points[a], &points[b], &points[c]) >= min_altitude_mm)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wide_triangle_is_found_among_points_on_a_line_and_one_off_it() {
        let line: Vec<Vector3<f64>> = (0..4).map(|i| Vector3::new(100.0 * f64::from(i), 0.0, 0.0)).collect();
        assert!(!has_wide_triangle(&line, 10.0));
        let off = [line.clone(), vec![Vector3::new(50.0, 20.0, 0.0)]].concat();
        assert!(has_wide_triangle(&off, 10.0) && !has_wide_triangle(&off, 30.0));
    }

    #[test]
    fn right_triangle_altitude_is_onto_the_hypotenuse() {
        let a = smallest_altitude(&Vector3::zeros(), &Vector3::new(3.0, 0.0, 0.0), &Vector3::new(0.0, 4.0, 0.0));
        assert!((a - 12.0 / 5.0).abs() < 1e-15);
    }

    #[test]
    fn collinear_and_coincident_give_zero() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(smallest_altitude(&p, &(p * 2.0), &(p * 3.0)), 0.0);
        assert_eq!(smallest_altitude(&p, &p, &p), 0.0);
    }
}
