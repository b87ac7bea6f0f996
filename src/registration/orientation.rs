//! Is the fitted breadboard upside down? Coplanar training sites cannot tell a site file
//! with two axes swapped (or one negated) from the true one: the reflection of a planar
//! set is a rotation by π about an axis in its plane, so the mirrored file fits exactly as
//! well, with the board's normal turned over, and no error statistic notices. What can is
//! the robot's stated up (`[cell] board_up`) and, where seatings log the TCP orientation,
//! the stylus, which must point into the board. `check`, `run` and `export` all judge with
//! [`judge`] (`docs/methods.md`, "Mirrored site files").

use nalgebra::{Matrix3, Matrix4, Vector3};
use serde::{Deserialize, Serialize};

use super::{Fitted, FittedKind};
use crate::geometry::symmetric_eigen::symmetric_eigenvalues3;
use crate::geometry::{rotation_from_euler_zyx, rotation_part};

/// Training sites are coplanar when their smallest principal spread (RMS distance along
/// the principal axis) is below this fraction of the largest.
pub const COPLANAR_SPREAD_RATIO: f64 = 0.01;

/// `[cell] board_up`: which way N's z axis points in R.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum BoardUp {
    /// +z of R: a robot standing on the board, or beside it.
    #[default]
    #[serde(rename = "+z")]
    PlusZ,
    /// −z of R: a robot mounted upside down above the board.
    #[serde(rename = "-z")]
    MinusZ,
}

impl BoardUp {
    pub const EXPECTED: &'static str = "\"+z\" (N's z axis along the robot base's +z, the default) or \"-z\" (a robot mounted upside down)";

    pub fn parse(text: &str) -> Option<BoardUp> {
        match text {
            "+z" => Some(BoardUp::PlusZ),
            "-z" => Some(BoardUp::MinusZ),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            BoardUp::PlusZ => "+z",
            BoardUp::MinusZ => "-z",
        }
    }

    /// The stated up as a unit vector of R.
    pub fn vector(self) -> Vector3<f64> {
        match self {
            BoardUp::PlusZ => Vector3::z(),
            BoardUp::MinusZ => -Vector3::z(),
        }
    }
}

/// What the check reads of one variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrientationVariant {
    pub variant: String,
    /// N positions (mm) of its training sites, one per site.
    pub training_n: Vec<[f64; 3]>,
    /// TCP orientation (Euler ZYX rx, ry, rz in R, rad) of each training seating that logs one.
    pub stylus_euler: Vec<[f64; 3]>,
}

/// The input of the `orientation` node: every variant, experiment order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrientationInput {
    pub board_up: BoardUp,
    pub variants: Vec<OrientationVariant>,
}

/// Training seatings whose stylus points out of the fitted board, of those that log an orientation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StylusCount {
    pub out_of_board: usize,
    pub seatings: usize,
}

impl StylusCount {
    /// The rule: a strict majority pointing out (a tie is not flagged).
    pub fn mostly_out(&self) -> bool {
        2 * self.out_of_board > self.seatings
    }
}

/// What most likely went wrong, from which of the two signs disagree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LikelyMistake {
    /// Normal against the stated up and the stylus out of the board: the fit is flipped.
    SiteAxes,
    /// Normal against the stated up, no orientation logged to say which is wrong.
    SiteAxesOrBoardUp,
    /// Normal against the stated up but the stylus into the board: the fit is upright
    /// and the statement wrong.
    BoardUp,
    /// Normal with the stated up but the stylus out of the board: both flipped.
    SiteAxesAndBoardUp,
}

impl LikelyMistake {
    pub fn text(self, board_up: BoardUp) -> String {
        const AXES: &str = "two axes of the site file swapped, or one negated";
        match (self, board_up) {
            (LikelyMistake::SiteAxes, _) => AXES.to_string(),
            (LikelyMistake::SiteAxesOrBoardUp, BoardUp::PlusZ) => {
                format!("{AXES} (or, for a robot mounted upside down, `[cell] board_up = \"-z\"` missing from the experiment file)")
            }
            (LikelyMistake::SiteAxesOrBoardUp, BoardUp::MinusZ) => {
                format!("{AXES} (or `[cell] board_up = \"-z\"` stated for a robot that is not mounted upside down)")
            }
            (LikelyMistake::BoardUp, BoardUp::PlusZ) => {
                "`[cell] board_up` missing for a robot mounted upside down: the stylus points into the fitted board, so the fit itself looks upright; \
                 state `board_up = \"-z\"`"
                    .to_string()
            }
            (LikelyMistake::BoardUp, BoardUp::MinusZ) => {
                "`[cell] board_up = \"-z\"` stated for a robot that is not mounted upside down: the stylus points into the fitted board, so the fit \
                 itself looks upright; remove it"
                    .to_string()
            }
            (LikelyMistake::SiteAxesAndBoardUp, _) => {
                format!("{AXES}, with `[cell] board_up` stated the wrong way up as well (or rx_rad, ry_rad, rz_rad that are not the TCP's orientation)")
            }
        }
    }

    /// Whether the fit itself is probably flipped (and so the exported pose wrong).
    pub fn fit_flipped(self) -> bool {
        self != LikelyMistake::BoardUp
    }
}

/// One variant judged upside down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlippedFit {
    pub variant: String,
    pub board_up: BoardUp,
    /// N's z axis in R (the third row of the fitted rotation) dotted with the stated up;
    /// of the variant's worst transform when it has several (clustering).
    pub normal_dot_up: f64,
    /// `None` when no training seating logs an orientation.
    pub stylus: Option<StylusCount>,
    /// Smallest over largest principal spread of the training sites in N.
    pub coplanarity: f64,
    pub mistake: LikelyMistake,
}

/// Smallest over largest principal spread of `points`; `None` for fewer than 3 points or
/// coincident ones (no fit to judge).
pub fn coplanarity(points: &[[f64; 3]]) -> Option<f64> {
    if points.len() < 3 || points.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let points: Vec<Vector3<f64>> = points.iter().map(|p| Vector3::from(*p)).collect();
    let centroid = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let scatter = points.iter().fold(Matrix3::zeros(), |s, p| s + (p - centroid) * (p - centroid).transpose());
    let values = symmetric_eigenvalues3(&scatter).ok()?.map(|v| v.max(0.0));
    (values[0] > 0.0).then(|| (values[2] / values[0]).sqrt())
}

/// The TCP's z axis (the stylus) in R from Euler ZYX angles.
fn stylus_axis(euler: &[f64; 3]) -> Vector3<f64> {
    rotation_from_euler_zyx(euler[0], euler[1], euler[2]).column(2).into_owned()
}

/// N's z axis expressed in R for an R to N transform: Rot⁻¹·e_z, the third row of Rot
/// (normalised, as an element-wise mean is not exactly a rotation).
fn board_normal_in_r(transform: &Matrix4<f64>) -> Option<Vector3<f64>> {
    let row = rotation_part(transform).row(2).transpose();
    let norm = row.norm();
    (norm.is_finite() && norm > 0.0).then(|| row / norm)
}

/// `Some` when `variant`'s training sites are coplanar and one of its transforms (R to N)
/// has N's z axis against `board_up` or the stylus out of the board at most training
/// seatings; `None` when they are not coplanar (a mirrored file would not fit: nothing
/// to judge) or every transform is upright.
pub fn judge(variant: &OrientationVariant, transforms: &[Matrix4<f64>], board_up: BoardUp) -> Option<FlippedFit> {
    let coplanarity = coplanarity(&variant.training_n)?;
    if coplanarity >= COPLANAR_SPREAD_RATIO {
        return None;
    }
    let axes: Vec<Vector3<f64>> = variant.stylus_euler.iter().map(stylus_axis).collect();
    let mut worst: Option<FlippedFit> = None;
    for normal in transforms.iter().filter_map(board_normal_in_r) {
        let normal_dot_up = normal.dot(&board_up.vector());
        let stylus = (!axes.is_empty()).then(|| StylusCount { out_of_board: axes.iter().filter(|a| a.dot(&normal) > 0.0).count(), seatings: axes.len() });
        let stylus_out = stylus.is_some_and(|s| s.mostly_out());
        let mistake = match (normal_dot_up < 0.0, stylus) {
            (false, _) if !stylus_out => continue,
            (false, _) => LikelyMistake::SiteAxesAndBoardUp,
            (true, None) => LikelyMistake::SiteAxesOrBoardUp,
            (true, Some(_)) if stylus_out => LikelyMistake::SiteAxes,
            (true, Some(_)) => LikelyMistake::BoardUp,
        };
        if worst.as_ref().is_none_or(|w| normal_dot_up < w.normal_dot_up) {
            worst = Some(FlippedFit { variant: variant.variant.clone(), board_up, normal_dot_up, stylus, coplanarity, mistake });
        }
    }
    worst
}

/// Every R to N transform of a fit: its pose, each clustering kernel's, or a residual
/// field's base.
pub fn transforms(fitted: &Fitted) -> Vec<Matrix4<f64>> {
    match &fitted.kind {
        FittedKind::Clustering { kernels, .. } => kernels.iter().map(|k| k.pose.to_matrix()).collect(),
        FittedKind::ResidualField { residual_field } => vec![residual_field.base_pose.to_matrix()],
        _ => fitted.pose().map(|p| p.to_matrix()).into_iter().collect(),
    }
}

/// The `orientation` node: each variant of `input` judged on its fit in `fitted` (found by id).
pub fn flipped_fits(input: &OrientationInput, fitted: &[&Fitted]) -> Vec<FlippedFit> {
    input.variants.iter().filter_map(|v| fitted.iter().find(|f| f.id == v.variant).and_then(|f| judge(v, &transforms(f), input.board_up))).collect()
}

/// Findings with the same likely mistake, as one warning or one paragraph of the report's box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlippedGroup {
    pub variants: Vec<String>,
    /// What was measured: the normal, the stylus and the coplanarity.
    pub finding: String,
    pub mistake: String,
    /// What the pose would do to a target, when the fit itself is flipped; else empty.
    pub consequence: String,
}

impl FlippedGroup {
    /// One sentence for stderr.
    pub fn sentence(&self) -> String {
        let names: Vec<String> = self.variants.iter().map(|v| format!("`{v}`")).collect();
        let which = if names.len() == 1 { format!("variant {}", names[0]) } else { format!("variants {}", names.join(", ")) };
        let consequence = if self.consequence.is_empty() { String::new() } else { format!(" {}", self.consequence) };
        format!("the breadboard is fitted upside down in {which}: {}. Likely mistake: {}.{consequence}", self.finding, self.mistake)
    }
}

/// The findings grouped by likely mistake, in order of first appearance.
pub fn groups(findings: &[FlippedFit]) -> Vec<FlippedGroup> {
    let mut keys: Vec<(LikelyMistake, BoardUp)> = Vec::new();
    for f in findings {
        if !keys.contains(&(f.mistake, f.board_up)) {
            keys.push((f.mistake, f.board_up));
        }
    }
    keys.into_iter()
        .map(|(mistake, board_up)| {
            let members: Vec<&FlippedFit> = findings.iter().filter(|f| f.mistake == mistake && f.board_up == board_up).collect();
            FlippedGroup {
                variants: members.iter().map(|f| f.variant.clone()).collect(),
                finding: finding(&members, board_up),
                mistake: mistake.text(board_up),
                consequence: if mistake.fit_flipped() {
                    let whose = if members.len() == 1 { "Its pose" } else { "Their poses" };
                    format!("{whose} would send a target 10 mm above the board 10 mm into it.")
                } else {
                    String::new()
                },
            }
        })
        .collect()
}

fn range(values: impl Iterator<Item = f64>, decimals: usize) -> String {
    let values: Vec<f64> = values.collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = (format!("{lo:.decimals$}"), format!("{hi:.decimals$}"));
    if lo == hi { lo } else { format!("{lo} to {hi}") }
}

fn finding(members: &[&FlippedFit], board_up: BoardUp) -> String {
    let dot = range(members.iter().map(|f| f.normal_dot_up), 3);
    let mut parts = vec![if members.iter().all(|f| f.normal_dot_up < 0.0) {
        format!("N's z axis points against the stated up, {} of the robot base (dot product {dot})", board_up.as_str())
    } else {
        format!("N's z axis points along the stated up, {} of the robot base (dot product {dot})", board_up.as_str())
    }];
    let (out, of) = members.iter().filter_map(|f| f.stylus).fold((0, 0), |(o, n), s| (o + s.out_of_board, n + s.seatings));
    if of > 0 {
        parts.push(format!("the stylus points out of the fitted board at {out} of {of} training seatings"));
    }
    let percent = range(members.iter().map(|f| 100.0 * f.coplanarity), 2);
    parts.push(format!(
        "the training sites are coplanar (smallest principal spread {percent} % of the largest), so a mirrored site file fits exactly as well as the true one"
    ));
    parts.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{kabsch, rigid_from_parts, rigid_inverse};

    /// A 750 x 525 mm grid of sites at z = 11 mm in N.
    fn board() -> Vec<Vector3<f64>> {
        [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 400.0), (500.0, 100.0)].iter().map(|&(x, y)| Vector3::new(x, y, 11.0)).collect()
    }

    /// The robot base in N: upright (z up) or hung upside down (a half turn about x).
    fn n_to_r(inverted: bool) -> Matrix4<f64> {
        let flip = if inverted { rotation_from_euler_zyx(std::f64::consts::PI, 0.0, 0.0) } else { Matrix3::identity() };
        rigid_inverse(&rigid_from_parts(&(rotation_from_euler_zyx(0.01, -0.02, 2.36) * flip), &Vector3::new(744.0, -366.0, -11.0)))
    }

    /// The least-squares fit of the robot's readings of `board()` against the site file `file`.
    fn fit(file: &[Vector3<f64>], inverted: bool) -> Matrix4<f64> {
        let to_r = n_to_r(inverted);
        let r: Vec<Vector3<f64>> = board().iter().map(|n| crate::geometry::apply(&to_r, n)).collect();
        kabsch(&r, file).unwrap()
    }

    fn variant(file: &[Vector3<f64>], stylus: Vec<[f64; 3]>) -> OrientationVariant {
        OrientationVariant { variant: "ls".into(), training_n: file.iter().map(|p| [p.x, p.y, p.z]).collect(), stylus_euler: stylus }
    }

    fn swapped() -> Vec<Vector3<f64>> {
        board().iter().map(|p| Vector3::new(p.y, p.x, p.z)).collect()
    }

    fn negated_x() -> Vec<Vector3<f64>> {
        board().iter().map(|p| Vector3::new(-p.x, p.y, p.z)).collect()
    }

    /// The stylus pointing down the robot's -z (into a board below it), or up its +z.
    fn stylus(down: bool, count: usize) -> Vec<[f64; 3]> {
        vec![if down { [-std::f64::consts::PI, 0.0, 0.5] } else { [0.0, 0.0, 0.5] }; count]
    }

    #[test]
    fn a_proper_fit_passes() {
        let m = fit(&board(), false);
        assert!(judge(&variant(&board(), Vec::new()), &[m], BoardUp::PlusZ).is_none());
        assert!(judge(&variant(&board(), stylus(true, 6)), &[m], BoardUp::PlusZ).is_none());
    }

    #[test]
    fn a_mirrored_site_file_fits_as_well_and_is_flagged() {
        for file in [swapped(), negated_x()] {
            let m = fit(&file, false);
            // The mirror is invisible to the residuals...
            let to_r = n_to_r(false);
            for (n, p) in file.iter().zip(board()) {
                assert!((crate::geometry::apply(&m, &crate::geometry::apply(&to_r, &p)) - n).norm() < 1e-9);
            }
            // ...but not to the board's normal.
            let found = judge(&variant(&file, Vec::new()), &[m], BoardUp::PlusZ).expect("flagged");
            // The robot stands tilted by 0.02 rad: the flipped normal is its up turned over.
            assert!(found.normal_dot_up < -0.999, "{}", found.normal_dot_up);
            assert_eq!(found.mistake, LikelyMistake::SiteAxesOrBoardUp);
            assert!(found.coplanarity < 1e-9);
            // With the stylus logged, both signs agree: the site file.
            let found = judge(&variant(&file, stylus(true, 6)), &[m], BoardUp::PlusZ).unwrap();
            assert_eq!(found.mistake, LikelyMistake::SiteAxes);
            assert_eq!(found.stylus, Some(StylusCount { out_of_board: 6, seatings: 6 }));
            assert!(found.mistake.text(BoardUp::PlusZ).starts_with("two axes of the site file swapped, or one negated"));
        }
    }

    #[test]
    fn board_up_minus_z_inverts_the_rule() {
        let inverted = fit(&board(), true);
        assert!(judge(&variant(&board(), Vec::new()), &[inverted], BoardUp::MinusZ).is_none());
        let found = judge(&variant(&board(), Vec::new()), &[inverted], BoardUp::PlusZ).unwrap();
        assert!(found.normal_dot_up < -0.99);
        // The hung robot's stylus points along its +z, toward the board: into the fitted
        // board, so the fit is upright and the statement wrong.
        let found = judge(&variant(&board(), stylus(false, 4)), &[inverted], BoardUp::PlusZ).unwrap();
        assert_eq!(found.mistake, LikelyMistake::BoardUp);
        assert!(judge(&variant(&board(), stylus(false, 4)), &[inverted], BoardUp::MinusZ).is_none());
        // An upright robot stated as inverted.
        assert!(judge(&variant(&board(), Vec::new()), &[fit(&board(), false)], BoardUp::MinusZ).is_some());
        // A mirrored file on the hung robot, stated as such.
        assert!(judge(&variant(&swapped(), Vec::new()), &[fit(&swapped(), true)], BoardUp::MinusZ).is_some());
    }

    #[test]
    fn the_stylus_alone_flags_a_flip_that_board_up_hides() {
        // A mirrored file and board_up stated the other way: the normal agrees, the stylus does not.
        let m = fit(&swapped(), false);
        let found = judge(&variant(&swapped(), stylus(true, 5)), &[m], BoardUp::MinusZ).unwrap();
        assert_eq!(found.mistake, LikelyMistake::SiteAxesAndBoardUp);
        // The majority rule: 2 of 5 out is not flagged, 3 of 5 is.
        let upright = fit(&board(), false);
        let mixed = |out: usize| [stylus(false, out), stylus(true, 5 - out)].concat();
        assert!(judge(&variant(&board(), mixed(2)), &[upright], BoardUp::PlusZ).is_none());
        assert_eq!(judge(&variant(&board(), mixed(3)), &[upright], BoardUp::PlusZ).unwrap().stylus, Some(StylusCount { out_of_board: 3, seatings: 5 }));
    }

    #[test]
    fn non_coplanar_sites_are_not_judged() {
        let raised: Vec<Vector3<f64>> = board().iter().enumerate().map(|(i, p)| Vector3::new(p.x, p.y, p.z + 60.0 * (i % 3) as f64)).collect();
        assert!(coplanarity(&raised.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>()).unwrap() > COPLANAR_SPREAD_RATIO);
        let flipped = fit(&board(), true);
        assert!(judge(&variant(&raised, Vec::new()), &[flipped], BoardUp::PlusZ).is_none());
        // Too few or coincident sites: nothing to judge either.
        assert!(coplanarity(&[[0.0; 3], [1.0, 0.0, 0.0]]).is_none());
        assert!(coplanarity(&[[1.0; 3]; 4]).is_none());
        // Three sites are always coplanar.
        assert!(coplanarity(&[[0.0; 3], [100.0, 0.0, 0.0], [0.0, 50.0, 3.0]]).unwrap() < 1e-9);
    }

    #[test]
    fn findings_group_by_mistake_into_one_sentence() {
        let m = fit(&swapped(), false);
        let mut a = judge(&variant(&swapped(), Vec::new()), &[m], BoardUp::PlusZ).unwrap();
        let mut b = a.clone();
        a.variant = "3pt".into();
        b.variant = "ls".into();
        let groups = groups(&[a, b]);
        assert_eq!(groups.len(), 1);
        let sentence = groups[0].sentence();
        assert!(
            sentence.starts_with("the breadboard is fitted upside down in variants `3pt`, `ls`: N's z axis points against the stated up, +z"),
            "{sentence}"
        );
        assert!(sentence.contains("dot product -1.000"), "{sentence}");
        assert!(sentence.ends_with("Their poses would send a target 10 mm above the board 10 mm into it."), "{sentence}");
        assert!(sentence.contains("Likely mistake: two axes of the site file swapped, or one negated"), "{sentence}");
    }
}
