//! One registration, printed for pasting into a robot program or a ROS launch.
//!
//! The fitted matrix maps robot readings (R, the robot base frame) to the breadboard (N):
//! it is the pose of the robot base in the breadboard frame. A UR program that works in
//! breadboard coordinates needs the opposite, the pose of the breadboard in the robot
//! base (`pose_trans(board_in_base, target_in_board)` is then the target in the base),
//! so the `urscript` form prints the inverse. ROS's `static_transform_publisher` publishes
//! the pose of the child frame in the parent: with the breadboard as parent and the robot
//! base as child that is the fitted matrix itself, printed as the whole `ros2 run` line
//! with named arguments (ROS 2 Humble and later), whose roll, pitch and yaw tf2 composes
//! as Rz(yaw)·Ry(pitch)·Rx(roll), the Euler ZYX angles of `geometry::euler`.
//!
//! Every number is printed in Rust's shortest round-trip form, so each printed form
//! reads back to the same 4x4 matrix to rounding. The rotation exported is the fitted
//! rotation made proper (the nearest rotation), which for every method but the
//! element-wise means of eqs. (6) and (16) is the fitted rotation itself.

use std::fmt::Write;
use std::str::FromStr;

use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};

use super::error::RegistrationError;
use crate::geometry::pose::{MM_PER_M, proper_rotation, quaternion_wxyz_from_rotation, rotation_vector_from_rotation};
use crate::geometry::row_major;
use crate::geometry::{GeometryError, euler_zyx_from_rotation, rigid_from_parts, rigid_inverse, rotation_part, translation_part};

/// Default frame names: the breadboard (N) and the robot base (R).
pub const DEFAULT_BREADBOARD_FRAME: &str = "breadboard";
pub const DEFAULT_ROBOT_BASE_FRAME: &str = "base";

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    Json,
    Urscript,
    Ros,
}

impl ExportFormat {
    pub fn as_str(self) -> &'static str {
        match self {
            ExportFormat::Json => "json",
            ExportFormat::Urscript => "urscript",
            ExportFormat::Ros => "ros",
        }
    }
}

impl FromStr for ExportFormat {
    type Err = RegistrationError;

    fn from_str(s: &str) -> Result<ExportFormat, RegistrationError> {
        match s {
            "json" => Ok(ExportFormat::Json),
            "urscript" => Ok(ExportFormat::Urscript),
            "ros" => Ok(ExportFormat::Ros),
            other => Err(RegistrationError::InvalidParameter { name: "export format", value: other.to_string(), expected: "json, urscript or ros" }),
        }
    }
}

/// The names of the two frames, as ROS and the comments print them.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameNames {
    /// N, the parent frame in ROS.
    pub breadboard: String,
    /// R, the child frame in ROS.
    pub robot_base: String,
}

impl Default for FrameNames {
    fn default() -> FrameNames {
        FrameNames { breadboard: DEFAULT_BREADBOARD_FRAME.into(), robot_base: DEFAULT_ROBOT_BASE_FRAME.into() }
    }
}

/// The controller forms of one transform's rotation and translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerPose {
    /// Unit quaternion [w, x, y, z], w ≥ 0.
    pub quaternion_wxyz: [f64; 4],
    /// [x, y, z, rx, ry, rz]: metres and rotation vector (rad), as a UR `p[...]` takes it.
    pub ur_pose: [f64; 6],
}

impl ControllerPose {
    /// The forms of `m` (translation in mm), its rotation made proper first.
    pub fn of(m: &Matrix4<f64>) -> Result<ControllerPose, GeometryError> {
        check_finite(m)?;
        let rotation = proper_rotation(m)?;
        let t = translation_part(m) / MM_PER_M;
        let v = rotation_vector_from_rotation(&rotation);
        Ok(ControllerPose { quaternion_wxyz: quaternion_wxyz_from_rotation(&rotation), ur_pose: [t.x, t.y, t.z, v.x, v.y, v.z] })
    }
}

/// One direction of the transform, with what it maps spelled out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectedPose {
    /// E.g. "robot base frame 'base' (R) to breadboard frame 'breadboard' (N)".
    pub maps: String,
    /// 4x4, row-major, mm.
    pub matrix: [[f64; 4]; 4],
    pub translation_mm: [f64; 3],
    #[serde(flatten)]
    pub controller: ControllerPose,
}

/// The `json` form: both directions, named.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformExport {
    pub variant: String,
    pub breadboard_frame: String,
    pub robot_base_frame: String,
    /// The fitted R to N map: the pose of the robot base in the breadboard frame (what
    /// ROS's static_transform_publisher takes with the breadboard as parent).
    pub base_in_breadboard: DirectedPose,
    /// Its inverse, N to R: the pose of the breadboard in the robot base frame (what a UR
    /// program passes to pose_trans).
    pub breadboard_in_base: DirectedPose,
}

impl TransformExport {
    /// Both directions of the fitted R to N matrix `r_to_n` of variant `variant`.
    pub fn of(variant: &str, r_to_n: &Matrix4<f64>, frames: &FrameNames) -> Result<TransformExport, RegistrationError> {
        check_frame_name(&frames.breadboard)?;
        check_frame_name(&frames.robot_base)?;
        let (forward, backward) = both_ways(r_to_n, &format!("exporting variant {variant}"))?;
        let (n, r) = (&frames.breadboard, &frames.robot_base);
        Ok(TransformExport {
            variant: variant.to_string(),
            breadboard_frame: n.clone(),
            robot_base_frame: r.clone(),
            base_in_breadboard: directed(&forward, format!("robot base frame '{r}' (R) to breadboard frame '{n}' (N)"))?,
            breadboard_in_base: directed(&backward, format!("breadboard frame '{n}' (N) to robot base frame '{r}' (R)"))?,
        })
    }
}

/// `m` with its rotation made proper, and its inverse.
fn both_ways(m: &Matrix4<f64>, context: &str) -> Result<(Matrix4<f64>, Matrix4<f64>), RegistrationError> {
    let geometry = |source| RegistrationError::Geometry { context: context.to_string(), source };
    check_finite(m).map_err(geometry)?;
    let forward = rigid_from_parts(&proper_rotation(m).map_err(geometry)?, &translation_part(m));
    Ok((forward, rigid_inverse(&forward)))
}

fn directed(m: &Matrix4<f64>, maps: String) -> Result<DirectedPose, RegistrationError> {
    let t = translation_part(m);
    let controller = ControllerPose::of(m).map_err(|source| RegistrationError::Geometry { context: maps.clone(), source })?;
    Ok(DirectedPose { maps, matrix: row_major(m), translation_mm: [t.x, t.y, t.z], controller })
}

/// The `json` form of a robot-to-robot link: both directions, named.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkExport {
    pub link: String,
    pub from_frame: String,
    pub to_frame: String,
    /// The link itself: the pose of the first robot's base in the second's (a point in
    /// the first robot's base frame, mapped into the second's).
    pub from_in_to: DirectedPose,
    /// Its inverse.
    pub to_in_from: DirectedPose,
}

/// The text of link `link` (the map from base frame `from` to base frame `to`) in `format`.
///
/// - `json`: [`LinkExport`].
/// - `urscript`: `from_in_to = p[...]`: a target taught on the first robot,
///   `pose_trans(from_in_to, target_in_from)`, is the target for the second.
/// - `ros`: `static_transform_publisher` with the second robot's base as parent and the
///   first's as child.
pub fn render_link(link: &str, from_to: &Matrix4<f64>, format: ExportFormat, from: &str, to: &str) -> Result<String, RegistrationError> {
    check_frame_name(from)?;
    check_frame_name(to)?;
    let (forward, backward) = both_ways(from_to, &format!("exporting link {link}"))?;
    let export = LinkExport {
        link: link.to_string(),
        from_frame: from.to_string(),
        to_frame: to.to_string(),
        from_in_to: directed(&forward, format!("robot base frame '{from}' to robot base frame '{to}'"))?,
        to_in_from: directed(&backward, format!("robot base frame '{to}' to robot base frame '{from}'"))?,
    };
    let link = printable(link);
    let mut out = String::new();
    match format {
        ExportFormat::Json => {
            out = serde_json::to_string_pretty(&export).map_err(|e| RegistrationError::InvalidParameter {
                name: "exported link",
                value: e.to_string(),
                expected: "a transform that serializes to JSON",
            })?;
            out.push('\n');
        }
        ExportFormat::Urscript => {
            let _ = writeln!(out, "# Link {link}: the pose of robot base frame {from} in robot base frame {to}. Metres and rotation vector (rad).");
            let _ = writeln!(out, "# A target taught on {from}, for {to}: pose_trans(from_in_to, target_in_from).");
            let _ = writeln!(out, "from_in_to = {}", ur_literal(&export.from_in_to.controller.ur_pose));
            let _ = writeln!(out, "# The other way: to_in_from = {}", ur_literal(&export.to_in_from.controller.ur_pose));
        }
        ExportFormat::Ros => {
            let [x, y, z] = export.from_in_to.translation_mm.map(|v| v / MM_PER_M + 0.0);
            let [roll, pitch, yaw] = euler_zyx_from_rotation(&rotation_part(&forward)).map(|v| v + 0.0);
            let _ = writeln!(out, "# Link {link}: robot base frame {from} (the child) in robot base frame {to} (the parent);");
            let _ = writeln!(out, "# metres and radians (roll, pitch, yaw about fixed x, y, z). ROS 2 Humble or later:");
            let _ = writeln!(
                out,
                "ros2 run tf2_ros static_transform_publisher --x {x} --y {y} --z {z} --roll {roll} --pitch {pitch} --yaw {yaw} --frame-id {to} --child-frame-id {from}"
            );
        }
    }
    Ok(out)
}

/// The text of one transform in `format`, ending in a newline.
///
/// - `json`: [`TransformExport`], pretty-printed.
/// - `urscript`: `board_in_base = p[x, y, z, rx, ry, rz]`, the breadboard's pose in the
///   robot base (the inverse of R to N), with the base's pose in the breadboard as a
///   comment.
/// - `ros`: a comment naming the parent and child frames, then `ros2 run tf2_ros
///   static_transform_publisher --x .. --y .. --z .. --roll .. --pitch .. --yaw ..
///   --frame-id <breadboard> --child-frame-id <base>` (metres, radians): the robot base's
///   pose in the breadboard.
pub fn render(variant: &str, r_to_n: &Matrix4<f64>, format: ExportFormat, frames: &FrameNames) -> Result<String, RegistrationError> {
    let export = TransformExport::of(variant, r_to_n, frames)?;
    let variant = printable(variant);
    let (n, r) = (&export.breadboard_frame, &export.robot_base_frame);
    let mut out = String::new();
    // Writing to a String cannot fail; the results are ignored for that reason.
    match format {
        ExportFormat::Json => {
            out = serde_json::to_string_pretty(&export).map_err(|e| RegistrationError::InvalidParameter {
                name: "exported transform",
                value: e.to_string(),
                expected: "a transform that serializes to JSON",
            })?;
            out.push('\n');
        }
        ExportFormat::Urscript => {
            let _ = writeln!(out, "# Variant {variant}: the pose of the breadboard frame {n} (N) in the robot base frame {r} (R),");
            let _ = writeln!(out, "# the inverse of the fitted R to N registration. Metres and rotation vector (rad).");
            let _ = writeln!(out, "# A target given in the breadboard frame: pose_trans(board_in_base, target_in_board).");
            let _ = writeln!(out, "board_in_base = {}", ur_literal(&export.breadboard_in_base.controller.ur_pose));
            let _ = writeln!(out, "# The robot base in the breadboard frame (the R to N registration itself):");
            let _ = writeln!(out, "# base_in_board = {}", ur_literal(&export.base_in_breadboard.controller.ur_pose));
        }
        ExportFormat::Ros => {
            // `+ 0.0` turns a negative zero into 0: `--pitch -0` reads as a typo.
            let [x, y, z] = export.base_in_breadboard.translation_mm.map(|v| v / MM_PER_M + 0.0);
            let [roll, pitch, yaw] = euler_zyx_from_rotation(&rotation_part(&matrix_from_rows(&export.base_in_breadboard.matrix))).map(|v| v + 0.0);
            let _ = writeln!(out, "# Variant {variant}: the robot base frame {r} (R, the child) in the breadboard frame {n} (N, the parent);");
            let _ = writeln!(out, "# metres and radians (roll, pitch, yaw about fixed x, y, z). ROS 2 Humble or later:");
            let _ = writeln!(
                out,
                "ros2 run tf2_ros static_transform_publisher --x {x} --y {y} --z {z} --roll {roll} --pitch {pitch} --yaw {yaw} --frame-id {n} --child-frame-id {r}"
            );
        }
    }
    Ok(out)
}

/// The 4x4 matrix of its row-major form.
fn matrix_from_rows(rows: &[[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| rows[i][j])
}

/// `p[x, y, z, rx, ry, rz]` with shortest round-trip numbers.
fn ur_literal(pose: &[f64; 6]) -> String {
    format!("p[{}]", pose.map(|v| v.to_string()).join(", "))
}

/// The variant id without control characters, so it cannot end a comment line early.
fn printable(text: &str) -> String {
    text.chars().filter(|c| !c.is_control()).collect()
}

fn check_finite(m: &Matrix4<f64>) -> Result<(), GeometryError> {
    match m.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(GeometryError::NonFinite { index }),
        None => Ok(()),
    }
}

/// A frame name is one shell word: ROS takes it as a positional argument.
fn check_frame_name(name: &str) -> Result<(), RegistrationError> {
    if name.is_empty() || name.chars().any(|c| c.is_whitespace() || c.is_control()) {
        return Err(RegistrationError::InvalidParameter { name: "frame name", value: format!("{name:?}"), expected: "a non-empty name without spaces" });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::pose::{matrix_from_quaternion_wxyz, matrix_from_ur_pose};
    use crate::geometry::{rotation_from_euler_zyx, translation_part};
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    fn transforms() -> Vec<Matrix4<f64>> {
        crate::geometry::pose::tests::rigid_transforms(13, "export-round-trip", &[0.0, 1e-12, PI - 1e-12, PI], 200)
    }

    fn numbers(text: &str) -> Vec<f64> {
        text.split(|c: char| c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect()
    }

    fn close(a: &Matrix4<f64>, b: &Matrix4<f64>) -> bool {
        (a - b).abs().max() < 1e-12
    }

    /// `backward · forward = I`, translations to rounding of their own size: inverting
    /// twice costs a few ulps of |t|, more than 1e-12 mm at 2 m.
    fn inverse_pair(forward: &Matrix4<f64>, backward: &Matrix4<f64>) -> bool {
        let scale = translation_part(forward).norm().max(1.0);
        let product = backward * forward - Matrix4::identity();
        product.fixed_view::<3, 3>(0, 0).abs().max() < 1e-15 && product.fixed_view::<3, 1>(0, 3).abs().max() < 1e-15 * scale
    }

    #[test]
    fn a_link_reads_back_to_its_matrix_in_every_form() {
        for m in transforms() {
            let json = render_link("a-b", &m, ExportFormat::Json, "a_base", "b_base").unwrap();
            let back: LinkExport = serde_json::from_str(&json).unwrap();
            assert!(close(&Matrix4::from_fn(|i, j| back.from_in_to.matrix[i][j]), &m));
            let ur = render_link("a-b", &m, ExportFormat::Urscript, "a_base", "b_base").unwrap();
            let line = ur.lines().find(|l| l.starts_with("from_in_to = p[")).unwrap();
            let pose: [f64; 6] = numbers(line.trim_start_matches("from_in_to = p[").trim_end_matches(']')).try_into().unwrap();
            assert!(close(&matrix_from_ur_pose(&pose).unwrap(), &m));
            let ros = render_link("a-b", &m, ExportFormat::Ros, "a_base", "b_base").unwrap();
            assert!(ros.contains("--frame-id b_base --child-frame-id a_base"), "{ros}");
        }
        assert!(render_link("a-b", &Matrix4::identity(), ExportFormat::Ros, "a base", "b").is_err());
    }

    #[test]
    fn json_reads_back_to_the_matrix() {
        for m in transforms() {
            let text = render("ls-all", &m, ExportFormat::Json, &FrameNames::default()).unwrap();
            let back: TransformExport = serde_json::from_str(&text).unwrap();
            let forward = Matrix4::from_fn(|i, j| back.base_in_breadboard.matrix[i][j]);
            let backward = Matrix4::from_fn(|i, j| back.breadboard_in_base.matrix[i][j]);
            // Every printed form of each direction reads back to that direction's matrix.
            let inverse = rigid_inverse(&m);
            assert_eq!(forward, m);
            assert!(close(&backward, &inverse) && inverse_pair(&forward, &backward));
            for (pose, expected) in [(&back.base_in_breadboard, &m), (&back.breadboard_in_base, &inverse)] {
                let t = Vector3::from(pose.translation_mm);
                assert!(close(&matrix_from_quaternion_wxyz(&pose.controller.quaternion_wxyz, &t).unwrap(), expected));
                assert!(close(&matrix_from_ur_pose(&pose.controller.ur_pose).unwrap(), expected));
            }
        }
    }

    #[test]
    fn urscript_reads_back_to_the_inverse_and_the_matrix() {
        for m in transforms() {
            let text = render("ls-all", &m, ExportFormat::Urscript, &FrameNames::default()).unwrap();
            let line = |prefix: &str| {
                let line = text.lines().find(|l| l.starts_with(prefix)).unwrap();
                let inside = line.trim_start_matches(prefix).trim_end_matches(']');
                let p: [f64; 6] = numbers(inside).try_into().unwrap();
                matrix_from_ur_pose(&p).unwrap()
            };
            // The live line is the breadboard in the base: the inverse of R to N.
            let live = line("board_in_base = p[");
            assert!(close(&live, &rigid_inverse(&m)) && inverse_pair(&m, &live), "{text}");
            assert!(close(&line("# base_in_board = p["), &m), "{text}");
            assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 1, "{text}");
        }
    }

    /// The `--name value` pairs of the `ros2 run` line of a ROS export.
    pub(crate) fn ros_arguments(text: &str) -> Vec<(String, String)> {
        let line = text.lines().find(|l| !l.starts_with('#')).unwrap();
        let rest = line.strip_prefix("ros2 run tf2_ros static_transform_publisher ").unwrap();
        let words: Vec<&str> = rest.split_whitespace().collect();
        words.chunks(2).map(|pair| (pair[0].trim_start_matches("--").to_string(), pair[1].to_string())).collect()
    }

    /// The transform a ROS export publishes, from its named arguments.
    pub(crate) fn ros_matrix(text: &str) -> Matrix4<f64> {
        let arguments = ros_arguments(text);
        let value = |name: &str| arguments.iter().find(|(n, _)| n == name).unwrap().1.parse::<f64>().unwrap();
        let rotation = rotation_from_euler_zyx(value("roll"), value("pitch"), value("yaw"));
        rigid_from_parts(&rotation, &(Vector3::new(value("x"), value("y"), value("z")) * MM_PER_M))
    }

    #[test]
    fn ros_reads_back_to_the_matrix_with_its_frames() {
        let frames = FrameNames { breadboard: "table".into(), robot_base: "ur5_base_link".into() };
        for m in transforms() {
            let text = render("ls-all", &m, ExportFormat::Ros, &frames).unwrap();
            let arguments = ros_arguments(&text);
            let names: Vec<&str> = arguments.iter().map(|(n, _)| n.as_str()).collect();
            assert_eq!(names, ["x", "y", "z", "roll", "pitch", "yaw", "frame-id", "child-frame-id"], "{text}");
            assert_eq!((arguments[6].1.as_str(), arguments[7].1.as_str()), ("table", "ur5_base_link"));
            assert!(text.lines().next().unwrap().contains("breadboard frame table (N, the parent)"), "{text}");
            // Euler angles lose digits as the pitch nears ±90° (gimbal lock): ε / cos(pitch).
            let r = rotation_part(&m);
            let cos_pitch = r[(0, 0)].hypot(r[(1, 0)]).max(1e-6);
            assert!((ros_matrix(&text) - m).abs().max() < 1e-12 / cos_pitch.min(1.0) * 10.0, "{text}");
        }
        let text = render("ls-all", &Matrix4::identity(), ExportFormat::Ros, &FrameNames::default()).unwrap();
        assert!(
            text.ends_with(
                "\nros2 run tf2_ros static_transform_publisher --x 0 --y 0 --z 0 --roll 0 --pitch 0 --yaw 0 --frame-id breadboard --child-frame-id base\n"
            ),
            "{text}"
        );
    }

    #[test]
    fn a_known_transform_prints_in_metres_with_the_right_direction() {
        // Base 1 m along x of the board, turned 90° about z: a board point at the
        // base's origin (1000, 0, 0) mm is (0, 0, 0) in R, so in R the board origin is at
        // (0, 1, 0) m and the board is turned −90° about z.
        let m = rigid_from_parts(&rotation_from_euler_zyx(0.0, 0.0, PI / 2.0), &Vector3::new(1000.0, 0.0, 0.0));
        let text = render("v", &m, ExportFormat::Urscript, &FrameNames::default()).unwrap();
        let live = text.lines().find(|l| l.starts_with("board_in_base")).unwrap();
        let p: [f64; 6] = numbers(live.trim_start_matches("board_in_base = p[").trim_end_matches(']')).try_into().unwrap();
        let expected = [0.0, 1.0, 0.0, 0.0, 0.0, -PI / 2.0];
        assert!(p.iter().zip(&expected).all(|(a, b)| (a - b).abs() < 1e-15), "{live}");
        let json: serde_json::Value = serde_json::from_str(&render("v", &m, ExportFormat::Json, &FrameNames::default()).unwrap()).unwrap();
        assert_eq!(json["base_in_breadboard"]["translation_mm"], serde_json::json!([1000.0, 0.0, 0.0]));
        assert!(json["breadboard_in_base"]["maps"].as_str().unwrap().starts_with("breadboard frame 'breadboard' (N)"));
    }

    #[test]
    fn refuses_bad_frames_formats_and_matrices() {
        let spaced = FrameNames { breadboard: "my board".into(), robot_base: "base".into() };
        assert!(matches!(render("v", &Matrix4::identity(), ExportFormat::Ros, &spaced), Err(RegistrationError::InvalidParameter { .. })));
        assert!("yaml".parse::<ExportFormat>().is_err());
        assert_eq!("urscript".parse::<ExportFormat>().unwrap(), ExportFormat::Urscript);
        let mut m = Matrix4::identity();
        m[(1, 3)] = f64::NAN;
        let err = render("v1", &m, ExportFormat::Json, &FrameNames::default()).unwrap_err();
        assert!(err.to_string().contains("v1"), "{err}");
    }
}
