//! The "true" arm: the nominal UR5 with drawn kinematic errors, a drawn tool-point error,
//! and the base pose of R in N where the robot really stands. The robot controller only
//! knows the nominal arm; the difference is what registration has to live with.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::testbed::{BasePose, ErrorSizes};
use super::ur5::DhArm;
use crate::random::Stream;

/// The node id of the stream the arm's errors are drawn from.
pub const ARM_STREAM: &str = "simulate/true-arm";

#[derive(Debug, Clone, PartialEq)]
pub struct TrueArm {
    /// What the controller believes (its forward kinematics produce the reported positions).
    pub nominal: DhArm,
    /// What the hardware is.
    pub actual: DhArm,
    /// Maps R to N: the true base pose.
    pub base_in_n: Isometry3<f64>,
}

impl TrueArm {
    /// Draws the arm's errors from the seeded stream: per link, in order, the joint offset,
    /// d, a and the twist; then the tool point's x, y, z. `suffix` makes the stream the
    /// arm's own (empty for a testbed's first arm: [`ARM_STREAM`] itself).
    pub fn draw(nominal: &DhArm, base: &BasePose, sizes: &ErrorSizes, seed: u64, suffix: &str) -> TrueArm {
        let mut stream = Stream::for_node(seed, &format!("{ARM_STREAM}{suffix}"));
        let mut links = *nominal.links();
        for link in &mut links {
            link.theta_offset += stream.gaussian(0.0, sizes.joint_offset_rad);
            link.d += stream.gaussian(0.0, sizes.link_length_mm);
            link.a += stream.gaussian(0.0, sizes.link_length_mm);
            link.alpha += stream.gaussian(0.0, sizes.twist_rad);
        }
        let mut tool = nominal.tool;
        for axis in 0..3 {
            tool[axis] += stream.gaussian(0.0, sizes.tool_offset_mm);
        }
        TrueArm { nominal: nominal.clone(), actual: DhArm::new(links, tool), base_in_n: base_pose(base) }
    }
}

/// `Trans(x, y, z) · Rz(yaw) · Ry(tilt_y) · Rx(tilt_x)`.
pub fn base_pose(base: &BasePose) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), base.yaw_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), base.tilt_y_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), base.tilt_x_deg.to_radians());
    Isometry3::from_parts(Translation3::new(base.x_mm, base.y_mm, base.z_mm), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: BasePose = BasePose { x_mm: 375.0, y_mm: 695.0, z_mm: 0.0, yaw_deg: -90.0, tilt_x_deg: 0.0, tilt_y_deg: 0.0 };

    fn sizes(scale: f64) -> ErrorSizes {
        ErrorSizes {
            joint_offset_rad: 0.00035 * scale,
            link_length_mm: 0.2 * scale,
            twist_rad: 0.00035 * scale,
            tool_offset_mm: 0.1 * scale,
            flatness_mm: 0.0,
            collimator_mm: 0.0,
            bow_mm: 0.0,
            seating_mm: 0.0,
            encoder_rad: 0.0,
        }
    }

    #[test]
    fn zero_sizes_give_the_nominal_arm_exactly() {
        let nominal = DhArm::ur5(150.0);
        assert_eq!(TrueArm::draw(&nominal, &BASE, &sizes(0.0), 3, "").actual, nominal);
    }

    #[test]
    fn drawn_errors_are_reproducible_and_of_the_asked_size() {
        let nominal = DhArm::ur5(150.0);
        let a = TrueArm::draw(&nominal, &BASE, &sizes(1.0), 2018, "");
        assert_eq!(a, TrueArm::draw(&nominal, &BASE, &sizes(1.0), 2018, ""));
        assert_ne!(a, TrueArm::draw(&nominal, &BASE, &sizes(1.0), 2019, ""));
        let largest_offset = a.actual.links().iter().map(|l| l.theta_offset.abs()).fold(0.0, f64::max);
        assert!(largest_offset > 0.0 && largest_offset < 5.0 * 0.00035);
    }

    #[test]
    fn base_pose_maps_the_base_origin_and_axes() {
        let pose = base_pose(&BASE);
        let origin = pose * nalgebra::Point3::origin();
        assert!((origin.coords - Vector3::new(375.0, 695.0, 0.0)).norm() < 1e-12);
        // Yaw -90 degrees: the robot's x axis points along -y of N, towards the pattern.
        assert!((pose.rotation * Vector3::x() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    }
}
