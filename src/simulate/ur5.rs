//! UR5 kinematics in standard Denavit-Hartenberg form: forward kinematics to a tool
//! point, the analytic inverse for a stylus pointing straight down, and a numerical
//! inverse that also serves arms whose parameters differ from nominal.
//!
//! Link i transforms as `Rz(θ_i + offset_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)`; joint i turns
//! about the z axis of frame i-1. The tool point sits at `tool` in the flange frame.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Isometry3, Matrix3, Matrix5, Rotation3, SMatrix, Translation3, UnitQuaternion, Vector3, Vector5};

/// Joint angles (rad), base to wrist 3.
pub type Joints = [f64; 6];

/// The nominal UR5 parameters (mm, rad).
pub const UR5_D: [f64; 6] = [89.159, 0.0, 0.0, 109.15, 94.65, 82.3];
pub const UR5_A: [f64; 6] = [0.0, -425.0, -392.25, 0.0, 0.0, 0.0];
pub const UR5_ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];

/// Numerical inverse: stop when the tip is within this of the target (mm) ...
const TIP_TOLERANCE_MM: f64 = 1e-10;
/// ... and the stylus axis within this of the wanted axis (rad).
const AXIS_TOLERANCE_RAD: f64 = 1e-12;
/// A solution is accepted when both residuals are below this (mm, rad).
pub const ACCEPT_RESIDUAL: f64 = 1e-9;
pub const MAX_ITERATIONS: usize = 50;

/// One link of a standard DH chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhLink {
    pub theta_offset: f64,
    pub d: f64,
    pub a: f64,
    pub alpha: f64,
}

/// A 6-link serial arm with a tool point on its flange.
#[derive(Debug, Clone, PartialEq)]
pub struct DhArm {
    links: [DhLink; 6],
    /// Each link's (sin α, cos α): the same for every joint vector, so they are computed
    /// once with the links (a numerical inverse evaluates the frames hundreds of times).
    twists: Twists,
    /// Tool point in the flange frame (mm).
    pub tool: Vector3<f64>,
}

/// Why a tip position cannot be reached with the stylus pointing down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unreachable {
    /// The wrist centre lies inside the cylinder of radius d4 around the base axis.
    InsideShoulderOffset { radius_mm: f64, d4_mm: f64 },
    /// Shoulder to wrist 1 is longer than the upper arm and forearm together (or shorter
    /// than their difference).
    OutOfReach { distance_mm: f64, min_mm: f64, max_mm: f64 },
    /// The target has a NaN or infinite coordinate.
    NotFinite,
    /// The numerical inverse did not reach the target from the nominal solution.
    NoConvergence { residual_mm: f64 },
}

impl std::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unreachable::InsideShoulderOffset { radius_mm, d4_mm } => {
                write!(f, "the wrist centre is {radius_mm:.3} mm from the base axis, expected at least d4 = {d4_mm:.3} mm")
            }
            Unreachable::OutOfReach { distance_mm, min_mm, max_mm } => {
                write!(f, "shoulder to wrist is {distance_mm:.3} mm, expected between {min_mm:.3} and {max_mm:.3} mm")
            }
            Unreachable::NotFinite => write!(f, "the target position is not finite"),
            Unreachable::NoConvergence { residual_mm } => {
                write!(f, "no joint solution found (residual {residual_mm:.3e} mm)")
            }
        }
    }
}

/// A converged numerical inverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericSolution {
    pub joints: Joints,
    pub tip_residual_mm: f64,
    pub axis_residual_rad: f64,
    pub iterations: usize,
}

impl DhArm {
    /// The nominal UR5 with a tool point `tool_length_mm` along the flange z axis.
    pub fn ur5(tool_length_mm: f64) -> Self {
        let links = std::array::from_fn(|i| DhLink { theta_offset: 0.0, d: UR5_D[i], a: UR5_A[i], alpha: UR5_ALPHA[i] });
        DhArm::new(links, Vector3::new(0.0, 0.0, tool_length_mm))
    }

    pub fn new(links: [DhLink; 6], tool: Vector3<f64>) -> Self {
        DhArm { links, twists: links.map(|link| link.alpha.sin_cos()), tool }
    }

    pub fn links(&self) -> &[DhLink; 6] {
        &self.links
    }

    /// Frames 1..6 in the base frame (frame 0 is the identity).
    pub fn link_frames(&self, q: &Joints) -> [Isometry3<f64>; 6] {
        self.frames_with(q)
    }

    /// The tool frame: flange orientation, origin at the tool point.
    pub fn tool_pose(&self, q: &Joints) -> Isometry3<f64> {
        self.kinematics(q).tool
    }

    fn frames_with(&self, q: &Joints) -> [Isometry3<f64>; 6] {
        let mut frames = [Isometry3::identity(); 6];
        let mut current = Isometry3::identity();
        for (i, ((link, twist), angle)) in self.links.iter().zip(&self.twists).zip(q).enumerate() {
            current *= link_transform(link, *twist, *angle);
            frames[i] = current;
        }
        frames
    }

    /// The tool point in the base frame (mm).
    pub fn tip(&self, q: &Joints) -> Vector3<f64> {
        self.tool_pose(q).translation.vector
    }

    /// Analytic inverse for the tool pointing straight down (-z of the base) with the
    /// flange x axis at heading `yaw` (rad) about the base z axis. Exact for arms of the
    /// nominal UR5 structure (nominal twists, zero joint offsets); for others it is the
    /// starting point of [`DhArm::solve_numeric`].
    ///
    /// Branch: shoulder facing the target, elbow up, and wrist 1 between the shoulder and
    /// the wrist centre (θ5 = +π/2), which is the branch with the longest reach.
    pub fn solve_vertical(&self, tip: &Vector3<f64>, yaw: f64) -> Result<Joints, Unreachable> {
        if !tip.iter().chain(std::iter::once(&yaw)).all(|v| v.is_finite()) {
            return Err(Unreachable::NotFinite);
        }
        let [l1, l2, l3, l4, l5, l6] = self.links;
        let flange_rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw) * Rotation3::from_axis_angle(&Vector3::x_axis(), PI);
        let z6 = flange_rotation * Vector3::z();
        let p06 = tip - flange_rotation * self.tool;
        let p05 = p06 - l6.d * z6;

        // Frames 1-5 all sit d4 along z1 from the base plane through the shoulder.
        let radius = p05.x.hypot(p05.y);
        if radius < l4.d.abs() || radius == 0.0 {
            return Err(Unreachable::InsideShoulderOffset { radius_mm: radius, d4_mm: l4.d });
        }
        let theta1 = p05.y.atan2(p05.x) + (l4.d / radius).asin();
        let (s1, c1) = theta1.sin_cos();

        // R16 = Rz(θ2+θ3+θ4) · Ry(-θ5) · Rz(θ6): a ZYZ decomposition.
        let r01 = link_transform(&l1, l1.alpha.sin_cos(), theta1).rotation.to_rotation_matrix();
        let m = r01.inverse() * flange_rotation;
        let cos5 = (z6.x * s1 - z6.y * c1).clamp(-1.0, 1.0);
        let theta5 = cos5.acos();
        let sin_beta = -theta5.sin();
        let mm = m.matrix();
        let phi = (mm[(1, 2)] / sin_beta).atan2(mm[(0, 2)] / sin_beta);
        let theta6 = (mm[(2, 1)] / sin_beta).atan2(-mm[(2, 0)] / sin_beta);

        // Wrist 1 centre, then the planar two-link problem in frame 1.
        let z4 = r01 * Vector3::new(phi.sin(), -phi.cos(), 0.0);
        let p04 = p05 - l5.d * z4;
        let p14 = r01.inverse() * (p04 - Vector3::new(0.0, 0.0, l1.d));
        let (x, y) = (p14.x, p14.y);
        let distance = x.hypot(y);
        let (min_reach, max_reach) = ((l2.a.abs() - l3.a.abs()).abs(), l2.a.abs() + l3.a.abs());
        if distance > max_reach || distance < min_reach {
            return Err(Unreachable::OutOfReach { distance_mm: distance, min_mm: min_reach, max_mm: max_reach });
        }
        let cos3 = ((x * x + y * y - l2.a * l2.a - l3.a * l3.a) / (2.0 * l2.a * l3.a)).clamp(-1.0, 1.0);
        let theta3 = -cos3.acos();
        let theta2 = y.atan2(x) - (l3.a * theta3.sin()).atan2(l2.a + l3.a * theta3.cos());
        let theta4 = phi - theta2 - theta3;
        Ok([theta1, theta2, theta3, theta4, theta5, theta6].map(wrap_angle))
    }

    /// Numerical inverse: joints that put the tool point at `tip` with the tool z axis
    /// along the unit vector `axis`, by Gauss-Newton with Levenberg-Marquardt damping on the
    /// five constraints (position, axis direction), taking the minimum-norm step of the
    /// redundant sixth joint so the solution stays beside `start`. Returns `start` unchanged
    /// when it already satisfies the tolerances.
    pub fn solve_numeric(&self, tip: &Vector3<f64>, axis: &Vector3<f64>, start: Joints) -> Result<NumericSolution, Unreachable> {
        let axis = axis.normalize();
        let (u, v) = perpendicular_pair(&axis);
        let mut q = start;
        // The frames at q serve its residual and then its Jacobian: computed once.
        let mut at_q = self.kinematics(&q);
        let mut residual = at_q.residual(tip, &u, &v);
        let mut size = ResidualSize::of(&residual);
        let mut damping = 0.0;
        for iteration in 0..=MAX_ITERATIONS {
            if size.tip_mm < TIP_TOLERANCE_MM && size.axis_rad < AXIS_TOLERANCE_RAD {
                return Ok(NumericSolution { joints: q, tip_residual_mm: size.tip_mm, axis_residual_rad: size.axis_rad, iterations: iteration });
            }
            if iteration == MAX_ITERATIONS {
                break;
            }
            let jacobian = at_q.jacobian(&u, &v);
            let gram = jacobian * jacobian.transpose();
            let mut improved = false;
            for _ in 0..20 {
                let normal = gram + Matrix5::identity() * damping;
                let Some(inverse) = normal.try_inverse() else {
                    damping = (damping * 10.0).max(1e-9);
                    continue;
                };
                let step = jacobian.transpose() * (inverse * residual);
                let candidate: Joints = std::array::from_fn(|i| q[i] - step[i]);
                let at_candidate = self.kinematics(&candidate);
                let candidate_residual = at_candidate.residual(tip, &u, &v);
                let candidate_size = ResidualSize::of(&candidate_residual);
                if candidate_size.weighted < size.weighted {
                    (q, at_q, residual, size) = (candidate, at_candidate, candidate_residual, candidate_size);
                    damping *= 0.1;
                    improved = true;
                    break;
                }
                damping = (damping * 10.0).max(1e-9);
            }
            if !improved {
                break;
            }
        }
        let (tip_error, axis_error) = (size.tip_mm, size.axis_rad);
        if tip_error < ACCEPT_RESIDUAL && axis_error < ACCEPT_RESIDUAL {
            return Ok(NumericSolution { joints: q, tip_residual_mm: tip_error, axis_residual_rad: axis_error, iterations: MAX_ITERATIONS });
        }
        Err(Unreachable::NoConvergence { residual_mm: tip_error })
    }

    /// The link frames and the tool pose at `q`.
    fn kinematics(&self, q: &Joints) -> Kinematics {
        let frames = self.frames_with(q);
        Kinematics { frames, tool: frames[5] * Translation3::from(self.tool) }
    }
}

/// The link frames and the tool pose at one joint vector: what a residual and its
/// Jacobian read.
struct Kinematics {
    frames: [Isometry3<f64>; 6],
    tool: Isometry3<f64>,
}

impl Kinematics {
    /// Tip error (mm, 3) and the tool axis's components across the wanted axis (2).
    fn residual(&self, tip: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Vector5<f64> {
        let position_error = self.tool.translation.vector - tip;
        let tool_axis = self.tool.rotation * Vector3::z();
        Vector5::new(position_error.x, position_error.y, position_error.z, tool_axis.dot(u), tool_axis.dot(v))
    }

    /// Geometric Jacobian of [`Self::residual`]: joint i turns about z_{i-1} through o_{i-1}.
    fn jacobian(&self, u: &Vector3<f64>, v: &Vector3<f64>) -> SMatrix<f64, 5, 6> {
        let frames = &self.frames;
        let tip = self.tool.translation.vector;
        let tool_axis = self.tool.rotation * Vector3::z();
        let mut jacobian = SMatrix::<f64, 5, 6>::zeros();
        for i in 0..6 {
            let (origin, joint_axis) =
                if i == 0 { (Vector3::zeros(), Vector3::z()) } else { (frames[i - 1].translation.vector, frames[i - 1].rotation * Vector3::z()) };
            let d_tip = joint_axis.cross(&(tip - origin));
            let d_axis = joint_axis.cross(&tool_axis);
            jacobian.set_column(i, &Vector5::new(d_tip.x, d_tip.y, d_tip.z, d_axis.dot(u), d_axis.dot(v)));
        }
        jacobian
    }
}

/// (sin α, cos α) of each link.
type Twists = [(f64, f64); 6];

/// `Rz(θ + offset) · Tz(d) · Tx(a) · Rx(α)`, with (sin α, cos α).
fn link_transform(link: &DhLink, (sa, ca): (f64, f64), angle: f64) -> Isometry3<f64> {
    let (st, ct) = (angle + link.theta_offset).sin_cos();
    let rotation = Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
    let translation = Vector3::new(link.a * ct, link.a * st, link.d);
    Isometry3::from_parts(Translation3::from(translation), UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation)))
}

/// Two unit vectors that complete `axis` to a right-handed orthonormal frame.
fn perpendicular_pair(axis: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = axis.cross(&helper).normalize();
    (u, axis.cross(&u))
}

/// A residual's tip error and axis error, and its size with the axis error scaled to a
/// lever of 1 m, so neither part dominates: computed once per residual.
#[derive(Clone, Copy)]
struct ResidualSize {
    tip_mm: f64,
    axis_rad: f64,
    weighted: f64,
}

impl ResidualSize {
    fn of(residual: &Vector5<f64>) -> ResidualSize {
        let (tip_mm, axis_rad) = (residual.fixed_rows::<3>(0).norm(), residual.fixed_rows::<2>(3).norm());
        ResidualSize { tip_mm, axis_rad, weighted: tip_mm.hypot(1000.0 * axis_rad) }
    }
}

/// Angle in (-π, π].
fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(2.0 * PI);
    if wrapped > PI { wrapped - 2.0 * PI } else { wrapped }
}

/// Euler ZYX angles (rx, ry, rz) of a rotation, `R = Rz(rz) · Ry(ry) · Rx(rx)`.
pub fn euler_zyx(rotation: &UnitQuaternion<f64>) -> Vector3<f64> {
    let m = rotation.to_rotation_matrix();
    let m = m.matrix();
    let ry = (-m[(2, 0)]).atan2(m[(0, 0)].hypot(m[(1, 0)]));
    let rz = m[(1, 0)].atan2(m[(0, 0)]);
    let rx = m[(2, 1)].atan2(m[(2, 2)]);
    Vector3::new(rx, ry, rz)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> DhArm {
        DhArm::ur5(150.0)
    }

    #[test]
    fn zero_joints_put_the_flange_where_the_dh_table_says() {
        // At q = 0 the UR5 lies stretched along -x: x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
        let flange = DhArm::ur5(0.0).tip(&[0.0; 6]);
        let expected = Vector3::new(-425.0 - 392.25, -(109.15 + 82.3), 89.159 - 94.65);
        assert!((flange - expected).norm() < 1e-9, "{flange}");
    }

    #[test]
    fn analytic_inverse_round_trips_with_the_stylus_down() {
        let arm = arm();
        for &(x, y, z) in &[(400.0_f64, -300.0, 0.0), (700.0, 100.0, 10.0), (250.0, 250.0, -20.0), (-300.0, -600.0, 0.0)] {
            let target = Vector3::new(x, y, z);
            let yaw = y.atan2(x);
            let q = arm.solve_vertical(&target, yaw).unwrap();
            let pose = arm.tool_pose(&q);
            assert!((pose.translation.vector - target).norm() < 1e-9, "tip at {target}");
            assert!((pose.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
            let heading = pose.rotation * Vector3::x();
            assert!((heading.y.atan2(heading.x) - yaw).abs() < 1e-12);
        }
    }

    #[test]
    fn chosen_branch_is_elbow_up_and_wrist_inside() {
        let arm = arm();
        let target = Vector3::new(600.0, -200.0, 0.0);
        let q = arm.solve_vertical(&target, target.y.atan2(target.x)).unwrap();
        let frames = arm.link_frames(&q);
        let shoulder = frames[0].translation.vector;
        let elbow = frames[1].translation.vector;
        let wrist2 = frames[4].translation.vector;
        assert!(elbow.z > shoulder.z && elbow.z > wrist2.z, "elbow {elbow}");
        assert!(frames[3].translation.vector.xy().norm() < wrist2.xy().norm());
    }

    #[test]
    fn too_close_and_too_far_are_unreachable() {
        let arm = arm();
        assert!(matches!(arm.solve_vertical(&Vector3::new(20.0, 0.0, 0.0), 0.0), Err(Unreachable::InsideShoulderOffset { .. })));
        assert!(matches!(arm.solve_vertical(&Vector3::new(1200.0, 0.0, 0.0), 0.0), Err(Unreachable::OutOfReach { .. })));
        assert_eq!(arm.solve_vertical(&Vector3::new(f64::NAN, 0.0, 0.0), 0.0), Err(Unreachable::NotFinite));
        let start = arm.solve_vertical(&Vector3::new(400.0, 0.0, 0.0), 0.0).unwrap();
        assert!(matches!(arm.solve_numeric(&Vector3::new(f64::NAN, 0.0, 0.0), &-Vector3::z(), start), Err(Unreachable::NoConvergence { .. })));
    }

    #[test]
    fn numeric_inverse_converges_on_a_perturbed_arm() {
        let nominal = arm();
        let mut links = *nominal.links();
        for (i, link) in links.iter_mut().enumerate() {
            link.theta_offset += 4e-4 * (i as f64 - 2.5);
            link.alpha += 3e-4 * (1.0 - i as f64 * 0.4);
            link.a += 0.2;
            link.d -= 0.15;
        }
        let perturbed = DhArm::new(links, nominal.tool + Vector3::new(0.1, -0.2, 0.3));
        let target = Vector3::new(500.0, -350.0, 1.0);
        let axis = Vector3::new(0.001, -0.002, -1.0).normalize();
        let start = nominal.solve_vertical(&target, target.y.atan2(target.x)).unwrap();
        let solution = perturbed.solve_numeric(&target, &axis, start).unwrap();
        assert!(solution.iterations > 0);
        let pose = perturbed.tool_pose(&solution.joints);
        assert!((pose.translation.vector - target).norm() < 1e-9);
        assert!((pose.rotation * Vector3::z() - axis).norm() < 1e-9);
    }

    #[test]
    fn numeric_inverse_keeps_an_exact_start() {
        let arm = arm();
        let target = Vector3::new(450.0, 200.0, 0.0);
        let start = arm.solve_vertical(&target, 0.3).unwrap();
        let solution = arm.solve_numeric(&target, &-Vector3::z(), start).unwrap();
        assert_eq!(solution.iterations, 0);
        assert_eq!(solution.joints, start);
    }

    #[test]
    fn euler_zyx_inverts_its_definition() {
        let (rx, ry, rz) = (0.3, -0.4, 2.0);
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rz)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), ry)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rx);
        let angles = euler_zyx(&rotation);
        assert!((angles - Vector3::new(rx, ry, rz)).norm() < 1e-12);
    }
}
