//! Euler ZYX angles: `R = Rz(γ)·Ry(β)·Rx(α)` (the modifier of eq. (10)), both ways.

use nalgebra::Matrix3;

use super::lanes::{Lanes, Rows};

/// `Rz(yaw)·Ry(pitch)·Rx(roll)` in closed form.
pub fn rotation_from_euler_zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let [(sa, ca), (sb, cb), (sg, cg)] = [roll.sin_cos(), pitch.sin_cos(), yaw.sin_cos()];
    let r = euler_zyx_rows([Lanes([sa]), Lanes([sb]), Lanes([sg])], [Lanes([ca]), Lanes([cb]), Lanes([cg])]);
    Matrix3::from_fn(|i, j| r[i][j].0[0])
}

/// The same rotation as rows from the sines and cosines of roll, pitch and yaw, for `L`
/// rotations at once: for inner loops that have them without calling the trigonometry.
#[inline(always)]
pub fn euler_zyx_rows<const L: usize>(sin: [Lanes<L>; 3], cos: [Lanes<L>; 3]) -> Rows<L> {
    let ([sa, sb, sg], [ca, cb, cg]) = (sin, cos);
    [[cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa], [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa], [-sb, cb * sa, cb * ca]]
}

/// `[roll, pitch, yaw]` with pitch in [-π/2, π/2]. At gimbal lock (|pitch| = π/2) roll
/// is set to 0 and the whole rotation about z is given to yaw.
pub fn euler_zyx_from_rotation(r: &Matrix3<f64>) -> [f64; 3] {
    let cos_pitch = r[(0, 0)].hypot(r[(1, 0)]);
    let pitch = (-r[(2, 0)]).atan2(cos_pitch);
    if cos_pitch > 1e-12 { [r[(2, 1)].atan2(r[(2, 2)]), pitch, r[(1, 0)].atan2(r[(0, 0)])] } else { [0.0, pitch, (-r[(0, 1)]).atan2(r[(1, 1)])] }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn matches_product_of_elementary_rotations() {
        let (a, b, g) = (0.4, -0.7, 2.9);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), g)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), a);
        assert!((rotation_from_euler_zyx(a, b, g) - expected.matrix()).norm() < 1e-15);
    }

    #[test]
    fn round_trips_away_from_gimbal_lock() {
        for &(a, b, g) in &[(0.0, 0.0, 0.0), (3.0, 1.2, -3.0), (-0.2, -1.5, 0.1), (1e-5, 2e-5, -3e-5)] {
            let [ra, rb, rg] = euler_zyx_from_rotation(&rotation_from_euler_zyx(a, b, g));
            assert!((ra - a).abs() < 1e-12 && (rb - b).abs() < 1e-12 && (rg - g).abs() < 1e-12, "{ra} {rb} {rg}");
        }
    }

    #[test]
    fn gimbal_lock_still_reproduces_the_rotation() {
        let r = rotation_from_euler_zyx(0.3, std::f64::consts::FRAC_PI_2, 0.5);
        let [a, b, g] = euler_zyx_from_rotation(&r);
        assert_eq!(a, 0.0);
        assert!((rotation_from_euler_zyx(a, b, g) - r).norm() < 1e-12);
    }
}
