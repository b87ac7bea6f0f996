//! Robot to robot (`tables/links.json|csv`, SPEC §24): each `[[link]]`'s transform from
//! one robot's base frame to another's, its error at the sites both robots touched (in
//! sample and with each site left out), the error Fitzpatrick's formula predicts, the
//! like-for-like comparisons of links between the same two robots on their common sites,
//! and per robot pair the link to use (`docs/methods.md`, "Robot to robot").
//!
//! Every error is |H p_a − p_b| between the per-site means of the two robots' scored
//! touches: a rigid H keeps distances, so it reads the same whichever way a link runs.

use nalgebra::{Matrix4, Vector3};
use serde::{Deserialize, Serialize};

use super::csv::{float_cell, header, opt_float_cell, row, text_cell};
use super::error::TablesError;
use crate::experiment::LinkMethod;
use crate::geometry::{apply, euler_zyx_from_rotation, rotation_part, row_major, translation_part};
use crate::stats::holm::holm;
use crate::stats::paired::ttest_rel;

/// One end of a link: a robot and the registration of it the link uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkEnd {
    pub variant: String,
    pub label: String,
    pub robot: String,
    pub method: String,
    pub training_sites: Vec<String>,
    /// The robot's localisation error (RMS, mm) the prediction uses, and where it comes from.
    pub fle_rms_mm: Option<f64>,
    pub fle_source: FleSource,
}

/// Where a robot's FLE comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FleSource {
    /// The scatter of repeated touches of a site (`registration::tre::pooled_fle`).
    Repeats,
    /// One touch per site: the residuals of a least-squares fit of the robot's touches
    /// at every site it trained on, FLE² = FRE² N / (N − 2), which also takes in the
    /// plate's and the sites' own errors.
    FitResiduals,
    /// Neither: fewer than three sites and no repeats.
    None,
}

impl FleSource {
    pub fn describe(self) -> &'static str {
        match self {
            FleSource::Repeats => "from repeated touches",
            FleSource::FitResiduals => "from least-squares residuals (one touch per site)",
            FleSource::None => "not estimable",
        }
    }
}

/// Mean and largest of a set of per-site errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorSummary {
    pub mean_mm: f64,
    pub max_mm: f64,
    pub sites: usize,
}

impl ErrorSummary {
    pub fn of(errors: &[f64]) -> Option<ErrorSummary> {
        (!errors.is_empty()).then(|| ErrorSummary {
            mean_mm: errors.iter().sum::<f64>() / errors.len() as f64,
            max_mm: errors.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            sites: errors.len(),
        })
    }
}

/// A link's errors at one common site.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkSite {
    pub site: String,
    /// Which of the link's fits used the site: "from", "to", "both" or "neither".
    pub trained_by: String,
    pub in_sample_mm: f64,
    /// With the site left out of every fit that used it; `None` when a fit cannot do
    /// without it (`loso_note` says why).
    pub loso_mm: Option<f64>,
    /// sqrt(TRE_a² + TRE_b²): the predicted RMS error of the link's map at the site.
    pub predicted_tre_mm: Option<f64>,
    /// That plus the scatter of the per-site means compared here (FLE²/touches each side):
    /// the RMS that `loso_mm` should show.
    pub predicted_rms_mm: Option<f64>,
}

/// One `[[link]]`, computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Link {
    pub id: String,
    pub method: LinkMethod,
    pub from: LinkEnd,
    pub to: LinkEnd,
    /// Maps the `from` robot's base frame to the `to` robot's (4x4, row-major, mm).
    pub matrix: [[f64; 4]; 4],
    pub xyz_mm: [f64; 3],
    /// Euler ZYX of the rotation (roll, pitch, yaw), as `regpipe export` prints it.
    pub rpy_rad: [f64; 3],
    /// The angle of the link's rotation: how far the two base frames are turned apart.
    pub angle_from_identity_rad: f64,
    /// Sites a direct link is fitted to (the two variants' common training sites); empty
    /// for a link through the board.
    pub fit_sites: Vec<String>,
    /// Sites where both robots have scored touches, site-file order.
    pub common_sites: Vec<String>,
    pub in_sample: Option<ErrorSummary>,
    pub loso: Option<ErrorSummary>,
    pub loso_note: Option<String>,
    /// Mean of `predicted_rms_mm` over the sites with a leave-one-site-out error.
    pub predicted: Option<ErrorSummary>,
    /// Both registrations are judged upside down by the same site file: each is mirrored,
    /// their composition is a proper rigid map between the robots all the same.
    pub both_flipped: bool,
    pub sites: Vec<LinkSite>,
    /// `[[link]] sweep`: the link refitted on subsets of the sites both robots train on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<LinkSweep>,
}

/// A link's sweep (SPEC §24): per number of sites both robots train on, the link refitted
/// on every subset of that size of `pool` (or a seeded sample of `max_subsets`), each
/// robot's registration by least squares on the subset (through the board) or the robots'
/// touches fitted to each other there (direct), and scored at every common site outside
/// the subset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkSweep {
    pub pool: Vec<String>,
    pub max_subsets: usize,
    pub sizes: Vec<LinkSweepSize>,
}

/// One size of a link's sweep: the spread of the fits' held-out mean errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkSweepSize {
    pub size: usize,
    /// Subsets fitted (those with a triangle of 10 mm altitude or more).
    pub fits: usize,
    /// Subsets left out: every triangle of their sites degenerate.
    pub degenerate: usize,
    pub sampled: bool,
    /// 5 / 50 / 95 % of the fits' held-out mean errors (numpy's linear quantiles).
    pub q05_mm: Option<f64>,
    pub median_mm: Option<f64>,
    pub q95_mm: Option<f64>,
    /// The subset with the lowest held-out mean (the first in fit order on a tie).
    pub best_sites: Vec<String>,
    pub best_mean_mm: Option<f64>,
}

impl Link {
    pub fn h(&self) -> Matrix4<f64> {
        Matrix4::from_fn(|r, c| self.matrix[r][c])
    }

    /// The error a reading quotes: leave-one-site-out where every site has one, else in sample.
    pub fn expected(&self) -> Option<(ErrorSummary, Basis)> {
        match (self.loso, self.in_sample) {
            (Some(l), Some(i)) if l.sites == i.sites => Some((l, Basis::LeaveOneSiteOut)),
            (_, Some(i)) => Some((i, Basis::InSample)),
            _ => None,
        }
    }
}

/// The transform parts of `h` that `links.json` lists.
pub fn pose_parts(h: &Matrix4<f64>) -> ([[f64; 4]; 4], [f64; 3], [f64; 3], f64) {
    let r = rotation_part(h);
    let t = translation_part(h);
    let cos = ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    (row_major(h), [t.x, t.y, t.z], euler_zyx_from_rotation(&r), cos.acos())
}

/// |H p_a − p_b|.
pub fn link_error(h: &Matrix4<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> f64 {
    (apply(h, from) - to).norm()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Basis {
    LeaveOneSiteOut,
    InSample,
}

impl Basis {
    pub fn describe(self) -> &'static str {
        match self {
            Basis::LeaveOneSiteOut => "with each site left out of the fits",
            Basis::InSample => "in sample (the sites also trained the fits)",
        }
    }
}

/// Two links between the same two robots on the sites where both have a
/// leave-one-site-out error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkComparison {
    pub a: String,
    pub b: String,
    pub sites: Vec<String>,
    /// Mean of a's error minus b's (mm): negative when a lands closer.
    pub mean_difference_mm: f64,
    pub a_lower: usize,
    pub b_lower: usize,
    /// Paired t-test on the per-site errors, the site the unit; Holm over the comparisons
    /// of the same robot pair. `None` with fewer than 3 sites or equal differences.
    pub p: Option<f64>,
    pub holm_p: Option<f64>,
}

/// For one pair of robots, the link to use and the error to expect.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairReading {
    pub robots: [String; 2],
    pub link: String,
    pub mean_mm: f64,
    pub max_mm: f64,
    pub basis: Basis,
    /// The reading as the report's first screen states it.
    pub text: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkTable {
    pub confidence: f64,
    pub links: Vec<Link>,
    pub comparisons: Vec<LinkComparison>,
    pub readings: Vec<PairReading>,
}

/// The two robots of a link, in a fixed order: links between the same two are compared
/// whichever way they run.
fn pair(link: &Link) -> [String; 2] {
    let mut p = [link.from.robot.clone(), link.to.robot.clone()];
    p.sort();
    p
}

/// The table of `links` (file order): comparisons within each robot pair and a reading per pair.
pub fn link_table(links: Vec<Link>, confidence: f64) -> Result<LinkTable, TablesError> {
    let alpha = 1.0 - confidence;
    let mut pairs: Vec<[String; 2]> = Vec::new();
    for l in &links {
        if !pairs.contains(&pair(l)) {
            pairs.push(pair(l));
        }
    }
    let mut comparisons = Vec::new();
    let mut readings = Vec::new();
    for robots in &pairs {
        let of_pair: Vec<&Link> = links.iter().filter(|l| pair(l) == *robots).collect();
        let first = comparisons.len();
        for (i, a) in of_pair.iter().enumerate() {
            for b in &of_pair[i + 1..] {
                comparisons.push(compare(a, b)?);
            }
        }
        let ps: Vec<f64> = comparisons[first..].iter().filter_map(|c| c.p).collect();
        let adjusted = holm(&ps).map_err(|source| TablesError::LinkStats { robots: robots.join(", "), source })?;
        let mut next = adjusted.into_iter();
        for c in &mut comparisons[first..] {
            if c.p.is_some() {
                c.holm_p = next.next();
            }
        }
        if let Some(reading) = reading(&of_pair, &comparisons[first..], alpha) {
            readings.push(reading);
        }
    }
    Ok(LinkTable { confidence, links, comparisons, readings })
}

fn compare(a: &Link, b: &Link) -> Result<LinkComparison, TablesError> {
    let errors = |l: &Link| -> Vec<(String, f64)> { l.sites.iter().filter_map(|s| s.loso_mm.map(|e| (s.site.clone(), e))).collect() };
    let (ea, eb) = (errors(a), errors(b));
    let sites: Vec<String> = ea.iter().filter(|(s, _)| eb.iter().any(|(t, _)| t == s)).map(|(s, _)| s.clone()).collect();
    let at = |e: &[(String, f64)], site: &str| e.iter().find(|(s, _)| s == site).map_or(f64::NAN, |(_, v)| *v);
    let x: Vec<f64> = sites.iter().map(|s| at(&ea, s)).collect();
    let y: Vec<f64> = sites.iter().map(|s| at(&eb, s)).collect();
    let n = sites.len();
    let mean_difference_mm = if n == 0 { 0.0 } else { x.iter().zip(&y).map(|(a, b)| a - b).sum::<f64>() / n as f64 };
    let p = if n >= 3 { ttest_rel(&x, &y).map_err(|source| TablesError::LinkStats { robots: pair(a).join(", "), source })?.p } else { None };
    Ok(LinkComparison {
        a: a.id.clone(),
        b: b.id.clone(),
        a_lower: x.iter().zip(&y).filter(|(a, b)| a < b).count(),
        b_lower: x.iter().zip(&y).filter(|(a, b)| b < a).count(),
        sites,
        mean_difference_mm,
        p,
        holm_p: None,
    })
}

/// Observed over predicted above which a link's reading calls its error systematic.
pub const SYSTEMATIC_RATIO: f64 = 2.0;

/// The link with the lowest expected mean error between `robots`: among the links with a
/// left-out error at every common site when there are any (an in-sample error is not the
/// error at a new place, so it does not compete with them), and whether its lead over the
/// others is shown.
fn reading(links: &[&Link], comparisons: &[LinkComparison], alpha: f64) -> Option<PairReading> {
    let candidates: Vec<(&Link, (ErrorSummary, Basis))> = links.iter().filter_map(|l| l.expected().map(|e| (*l, e))).collect();
    let held_out = candidates.iter().any(|(_, (_, b))| *b == Basis::LeaveOneSiteOut);
    let (link, (expected, basis)) = candidates
        .into_iter()
        .filter(|(_, (_, b))| !held_out || *b == Basis::LeaveOneSiteOut)
        .min_by(|(_, (a, _)), (_, (b, _))| a.mean_mm.total_cmp(&b.mean_mm))?;
    let mut text = format!(
        "{} to {}: use link {} ({}, {} to {}); expect {:.3} mm mean, {:.3} mm at worst over {} common sites, {}.",
        link.from.robot,
        link.to.robot,
        link.id,
        link.method.as_str(),
        link.from.label,
        link.to.label,
        expected.mean_mm,
        expected.max_mm,
        expected.sites,
        basis.describe()
    );
    let against: Vec<&LinkComparison> = comparisons.iter().filter(|c| c.a == link.id || c.b == link.id).collect();
    let tested: Vec<&&LinkComparison> = against.iter().filter(|c| c.holm_p.is_some()).collect();
    let shown = tested.iter().filter(|c| c.holm_p.is_some_and(|p| p < alpha)).count();
    if !tested.is_empty() && shown == tested.len() {
        text.push_str(&format!(" It lands closer than each other link it was tested against (paired t on the sites, Holm, α = {alpha:.3})."));
    } else if !tested.is_empty() {
        text.push_str(&format!(
            " Its difference from {} of the {} other links tested is not shown at α = {alpha:.3} (paired t on the common sites, Holm): they serve as well on this evidence.",
            tested.len() - shown,
            tested.len()
        ));
    }
    let untested = against.len() - tested.len();
    if untested > 0 {
        text.push_str(&format!(
            " {untested} other {} too few common sites with a left-out error to test (at least 3).",
            if untested == 1 { "link has" } else { "links have" }
        ));
    }
    if link.both_flipped {
        text.push_str(" Both registrations are upside down by the same site file; the link between the robots is proper.");
    }
    // The prediction covers the touches' scatter alone (Fitzpatrick's TRE from FLE).
    if let Some(predicted) = link.predicted.filter(|p| basis == Basis::LeaveOneSiteOut && expected.mean_mm > SYSTEMATIC_RATIO * p.mean_mm) {
        text.push_str(&format!(
            " That is {:.1} times the {:.3} mm predicted from the touches' scatter: most of it is systematic (each robot's own kinematic errors, the plate's and the \
             sites'), which more touches at the same sites do not reduce.",
            expected.mean_mm / predicted.mean_mm,
            predicted.mean_mm
        ));
    }
    Some(PairReading {
        robots: [link.from.robot.clone(), link.to.robot.clone()],
        link: link.id.clone(),
        mean_mm: expected.mean_mm,
        max_mm: expected.max_mm,
        basis,
        text,
    })
}

impl LinkTable {
    /// `tables/links.csv`: one row per link and common site.
    pub fn to_csv(&self) -> String {
        let mut out = header(&[
            "link",
            "method",
            "from_variant",
            "from_robot",
            "to_variant",
            "to_robot",
            "site",
            "trained_by",
            "in_sample_mm",
            "loso_mm",
            "predicted_tre_mm",
            "predicted_rms_mm",
            "angle_from_identity_rad",
        ]);
        for l in &self.links {
            for s in &l.sites {
                out.push_str(&row(&[
                    text_cell(&l.id),
                    text_cell(l.method.as_str()),
                    text_cell(&l.from.variant),
                    text_cell(&l.from.robot),
                    text_cell(&l.to.variant),
                    text_cell(&l.to.robot),
                    text_cell(&s.site),
                    text_cell(&s.trained_by),
                    float_cell(s.in_sample_mm),
                    opt_float_cell(s.loso_mm),
                    opt_float_cell(s.predicted_tre_mm),
                    opt_float_cell(s.predicted_rms_mm),
                    float_cell(l.angle_from_identity_rad),
                ]));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{rigid_from_parts, rotation_from_euler_zyx};

    fn link(id: &str, method: LinkMethod, loso: &[f64]) -> Link {
        let end = |robot: &str| LinkEnd {
            variant: format!("{robot}-v"),
            label: robot.into(),
            robot: robot.into(),
            method: "least-squares".into(),
            training_sites: Vec::new(),
            fle_rms_mm: None,
            fle_source: FleSource::None,
        };
        let sites: Vec<LinkSite> = loso
            .iter()
            .enumerate()
            .map(|(i, &e)| LinkSite {
                site: format!("S{i}"),
                trained_by: "both".into(),
                in_sample_mm: e / 2.0,
                loso_mm: Some(e),
                predicted_tre_mm: None,
                predicted_rms_mm: None,
            })
            .collect();
        let errors: Vec<f64> = loso.to_vec();
        let (matrix, xyz_mm, rpy_rad, angle_from_identity_rad) = pose_parts(&Matrix4::identity());
        Link {
            id: id.into(),
            method,
            from: end("a"),
            to: end("b"),
            matrix,
            xyz_mm,
            rpy_rad,
            angle_from_identity_rad,
            fit_sites: Vec::new(),
            common_sites: sites.iter().map(|s| s.site.clone()).collect(),
            in_sample: ErrorSummary::of(&errors.iter().map(|e| e / 2.0).collect::<Vec<_>>()),
            loso: ErrorSummary::of(&errors),
            loso_note: None,
            predicted: None,
            both_flipped: false,
            sites,
            sweep: None,
        }
    }

    #[test]
    fn the_angle_of_a_known_rotation_comes_back() {
        let h = rigid_from_parts(&rotation_from_euler_zyx(0.0, 0.0, 0.3), &Vector3::new(1.0, 2.0, 3.0));
        let (_, xyz, rpy, angle) = pose_parts(&h);
        assert!((angle - 0.3).abs() < 1e-12);
        assert!((rpy[2] - 0.3).abs() < 1e-12);
        assert_eq!(xyz, [1.0, 2.0, 3.0]);
        // Distances are kept: the error reads the same either way.
        let (p, q) = (Vector3::new(10.0, -4.0, 2.0), Vector3::new(3.0, 8.0, 1.0));
        let inverse = crate::geometry::rigid_inverse(&h);
        assert!((link_error(&h, &p, &q) - link_error(&inverse, &q, &p)).abs() < 1e-12);
    }

    #[test]
    fn the_reading_names_the_closer_link_and_whether_the_lead_is_shown() {
        let close = link("close", LinkMethod::Direct, &[0.10, 0.12, 0.11, 0.09, 0.10]);
        let far = link("far", LinkMethod::ThroughBoard, &[0.90, 1.10, 1.00, 0.95, 1.05]);
        let table = link_table(vec![far, close], 0.95).unwrap();
        let c = &table.comparisons[0];
        assert_eq!((c.a.as_str(), c.b.as_str(), c.a_lower, c.b_lower), ("far", "close", 0, 5));
        assert!(c.mean_difference_mm > 0.8 && c.holm_p.unwrap() < 0.001);
        let r = &table.readings[0];
        assert_eq!((r.link.as_str(), r.basis), ("close", Basis::LeaveOneSiteOut));
        assert!(r.text.starts_with("a to b: use link close ") && r.text.contains("lands closer than each other link"), "{}", r.text);

        let same = link("same", LinkMethod::ThroughBoard, &[0.11, 0.10, 0.12, 0.08, 0.10]);
        let close = link("close", LinkMethod::Direct, &[0.10, 0.12, 0.11, 0.09, 0.10]);
        let table = link_table(vec![same, close], 0.95).unwrap();
        assert!(table.readings[0].text.contains("not shown"), "{}", table.readings[0].text);
    }

    #[test]
    fn an_error_far_above_the_prediction_is_read_as_systematic() {
        let mut l = link("l", LinkMethod::ThroughBoard, &[0.6, 0.7, 0.8]);
        l.predicted = ErrorSummary::of(&[0.1, 0.1, 0.1]);
        let text = &link_table(vec![l.clone()], 0.95).unwrap().readings[0].text;
        assert!(text.contains("That is 7.0 times the 0.100 mm predicted from the touches' scatter: most of it is systematic"), "{text}");
        l.predicted = ErrorSummary::of(&[0.4, 0.4, 0.4]);
        assert!(!link_table(vec![l], 0.95).unwrap().readings[0].text.contains("systematic"));
    }

    #[test]
    fn an_in_sample_error_does_not_compete_with_left_out_ones() {
        let mut in_sample = link("in-sample", LinkMethod::ThroughBoard, &[0.2, 0.2, 0.2]);
        in_sample.sites[0].loso_mm = None;
        in_sample.loso = ErrorSummary::of(&[0.2, 0.2]);
        let held_out = link("held-out", LinkMethod::ThroughBoard, &[0.5, 0.6, 0.7]);
        let table = link_table(vec![in_sample, held_out], 0.95).unwrap();
        let r = &table.readings[0];
        assert_eq!((r.link.as_str(), r.basis), ("held-out", Basis::LeaveOneSiteOut), "{}", r.text);
        assert!(r.text.contains("1 other link has too few common sites"), "{}", r.text);
    }

    #[test]
    fn a_link_without_every_leave_one_out_error_is_read_in_sample() {
        let mut l = link("l", LinkMethod::ThroughBoard, &[0.2, 0.4, 0.3]);
        l.sites[0].loso_mm = None;
        l.loso = ErrorSummary::of(&[0.4, 0.3]);
        let (summary, basis) = l.expected().unwrap();
        assert_eq!(basis, Basis::InSample);
        assert!((summary.mean_mm - 0.15).abs() < 1e-12);
    }
}
