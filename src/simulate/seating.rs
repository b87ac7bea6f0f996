//! Seatings: the true arm puts the stylus tip into the collimator at a site, stylus
//! perpendicular to the breadboard, and the controller reports the nominal forward
//! kinematics of the joint angles it reads.
//!
//! Where the tip really goes differs from the site's nominal position by errors of the
//! plate, not of the arm, drawn once per site and shared by every seating there: the
//! breadboard's height (flatness) and the collimator's lateral placement in its M6 hole.
//! The plate's smooth bow ([`PlateBow`]) adds to the height.
//! Such per-site, position-independent errors are what a rigid fit on a short baseline
//! turns into a rotation and extrapolates across the pattern, while a wide pattern
//! averages them; the arm's smooth kinematic error field hurts both.

use nalgebra::Vector3;

use super::arm::TrueArm;
use super::error::SimulateError;
use super::plate::PlateBow;
use super::testbed::{ErrorSizes, PhasePlan};
use super::ur5::{self, Unreachable};
use crate::data::model::{Seating, Site};
use crate::random::Stream;

/// The stream of a site's breadboard height error (one draw per site, shared by phases).
pub fn flatness_stream_id(site: &str) -> String {
    format!("simulate/flatness,{site}")
}

/// The stream of a site's collimator placement offset (one draw per site, shared by phases).
pub fn collimator_stream_id(site: &str) -> String {
    format!("simulate/collimator,{site}")
}

/// The stream of one seating's tip placement and encoder noise. Commas separate the parts
/// because ids never contain one, so no two seatings share a stream; `arm` is
/// [`ArmStreams::suffix`] (empty for a testbed's first arm).
pub fn seating_stream_id(phase: &str, site: &str, rep: u32, arm: &str) -> String {
    format!("simulate/seating,{phase},{site},{rep}{arm}")
}

/// Which arm seats: its index in the dataset's robots and the suffix that makes its
/// seating streams its own.
#[derive(Debug, Clone, Copy)]
pub struct ArmStreams<'a> {
    pub robot: u16,
    pub suffix: &'a str,
}

/// Every seating of every phase by one arm, in phase order, then site order, then rep.
/// The plate's draws (bow, flatness, collimator) come from `plate` and the site's own
/// streams, so every arm seats in the same true seat; the seating noise from `sizes`, the arm's.
pub fn simulate(
    arm: &TrueArm,
    streams: ArmStreams,
    sites: &[Site],
    phases: &[PhasePlan],
    plate: &ErrorSizes,
    sizes: &ErrorSizes,
    seed: u64,
) -> Result<Vec<Seating>, SimulateError> {
    let bow = PlateBow::over(sites, plate.bow_mm);
    let mut seatings = Vec::new();
    for phase in phases {
        for site_id in &phase.sites {
            let Some(site) = sites.iter().find(|s| &s.id == site_id) else {
                return Err(SimulateError::UnknownSite { phase: phase.name.clone(), site: site_id.clone() });
            };
            let flatness = Stream::for_node(seed, &flatness_stream_id(&site.id)).gaussian(0.0, plate.flatness_mm);
            let mut collimator = Stream::for_node(seed, &collimator_stream_id(&site.id));
            let (offset_x, offset_y) = (collimator.gaussian(0.0, plate.collimator_mm), collimator.gaussian(0.0, plate.collimator_mm));
            let height = flatness + bow.height(site.position.x, site.position.y);
            let seat = site.position + Vector3::new(offset_x, offset_y, height);
            for rep in 1..=phase.reps {
                seatings.push(seat_once(arm, streams, site, &seat, &phase.name, rep, sizes, seed)?);
            }
        }
    }
    Ok(seatings)
}

/// One seating at `seat` (the site's true seat in N, flatness and collimator offset included).
#[allow(clippy::too_many_arguments)]
fn seat_once(
    arm: &TrueArm,
    streams: ArmStreams,
    site: &Site,
    seat: &Vector3<f64>,
    phase: &str,
    rep: u32,
    sizes: &ErrorSizes,
    seed: u64,
) -> Result<Seating, SimulateError> {
    let mut stream = Stream::for_node(seed, &seating_stream_id(phase, &site.id, rep, streams.suffix));
    let settle = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * sizes.seating_mm;
    let encoder: [f64; 6] = std::array::from_fn(|_| stream.gaussian(0.0, sizes.encoder_rad));

    let n_to_r = arm.base_in_n.inverse();
    let tip_r = n_to_r * nalgebra::Point3::from(seat + settle);
    let axis_r = n_to_r.rotation * -Vector3::z();
    // The flange x axis faces away from the base, so the wrist keeps its attitude from
    // site to site and a tool-point error does not cancel as a fixed shift.
    let heading = tip_r.y.atan2(tip_r.x);
    let unreachable = |arm_name: &'static str, reason: Unreachable| SimulateError::Unreachable { site: site.id.clone(), arm: arm_name, reason };
    let start = arm.nominal.solve_vertical(&tip_r.coords, heading).map_err(|reason| unreachable("nominal", reason))?;
    let solution = arm.actual.solve_numeric(&tip_r.coords, &axis_r, start).map_err(|reason| match reason {
        Unreachable::NoConvergence { residual_mm } => {
            SimulateError::NotConverged { site: site.id.clone(), phase: phase.to_string(), rep, residual_mm, iterations: ur5::MAX_ITERATIONS }
        }
        other => unreachable("true", other),
    })?;

    let read: ur5::Joints = std::array::from_fn(|i| solution.joints[i] + encoder[i]);
    let reported = arm.nominal.tool_pose(&read);
    Ok(Seating {
        robot: streams.robot,
        phase: phase.into(),
        site: site.id.as_str().into(),
        rep,
        position: reported.translation.vector,
        orientation: Some(ur5::euler_zyx(&reported.rotation)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::testbed::tests::{SITES, TESTBED, load_text};
    use crate::simulate::{SimulatedSeatings, simulate_seatings};

    #[test]
    fn seatings_come_in_phase_site_rep_order_and_share_a_site_flatness() {
        let (_, testbed) = load_text(TESTBED, SITES);
        let testbed = testbed.unwrap();
        let SimulatedSeatings { seatings, .. } = simulate_seatings(&testbed).unwrap();
        let keys: Vec<(&str, &str, u32)> = seatings.iter().map(|s| (s.phase.as_str(), s.site.as_str(), s.rep)).collect();
        assert_eq!(&keys[..3], &[("registration", "A", 1), ("registration", "A", 2), ("registration", "B", 1)]);
        assert_eq!(keys[6], ("verification", "A", 1));
        assert_ne!(seatings[0].position, seatings[1].position);
        assert_ne!(seating_stream_id("a", "b/c", 1, ""), seating_stream_id("a/b", "c", 1, ""));
    }

    #[test]
    fn the_first_of_several_arms_seats_as_the_one_arm_testbed_and_the_others_on_their_own_streams() {
        let (_, one) = load_text(TESTBED, SITES);
        let (_, two) = load_text(&crate::simulate::testbed::tests::two_arms(), SITES);
        let (one, two) = (simulate_seatings(&one.unwrap()).unwrap(), simulate_seatings(&two.unwrap()).unwrap());
        assert_eq!(two.robots, ["a", "b"]);
        let (a, b): (Vec<_>, Vec<_>) = two.seatings.iter().partition(|s| s.robot == 0);
        assert_eq!(a.len(), one.seatings.len());
        assert!(a.iter().zip(&one.seatings).all(|(x, y)| *x == y));
        assert_eq!(b.len(), a.len());
        assert_ne!(two.arms[0].actual, two.arms[1].actual);
        // Both arms seat in the same true seat: back in N, the two arms' readings at a site
        // differ only by their own arm errors and noise.
        for (x, y) in a.iter().zip(&b) {
            assert_eq!((&x.phase, &x.site, x.rep), (&y.phase, &y.site, y.rep));
            let (nx, ny) = (two.arms[0].base_in_n * nalgebra::Point3::from(x.position), two.arms[1].base_in_n * nalgebra::Point3::from(y.position));
            assert!((nx - ny).norm() < 3.0, "{} {}", x.site, (nx - ny).norm());
        }
    }

    #[test]
    fn a_phase_naming_an_unknown_site_is_an_error() {
        let (_, testbed) = load_text(TESTBED, SITES);
        let mut testbed = testbed.unwrap();
        testbed.phases[0].sites.push("Q".into());
        let message = simulate_seatings(&testbed).unwrap_err().to_string();
        assert_eq!(message, "phase registration names site Q, expected one of the site list");
    }

    #[test]
    fn plate_errors_are_drawn_once_per_site_and_shared_by_every_seating_there() {
        let (_, testbed) = load_text(TESTBED, SITES);
        let mut testbed = testbed.unwrap();
        crate::simulate::testbed::tests::set_errors(
            &mut testbed,
            ErrorSizes {
                joint_offset_rad: 0.0,
                link_length_mm: 0.0,
                twist_rad: 0.0,
                tool_offset_mm: 0.0,
                flatness_mm: 0.0,
                bow_mm: 0.4,
                collimator_mm: 0.2,
                seating_mm: 0.0,
                encoder_rad: 0.0,
            },
        );
        let SimulatedSeatings { seatings, arms, .. } = simulate_seatings(&testbed).unwrap();
        let arm = &arms[0];
        let bow = PlateBow::over(&testbed.sites, 0.4);
        for site in &testbed.sites {
            let seats: Vec<Vector3<f64>> =
                seatings.iter().filter(|s| s.site == site.id).map(|s| (arm.base_in_n * nalgebra::Point3::from(s.position)).coords).collect();
            assert!(seats.len() > 1, "site {}", site.id);
            for seat in &seats {
                assert!((seat - seats[0]).norm() < 1e-9, "site {}", site.id);
            }
            let offset = seats[0] - site.position;
            let height = bow.height(site.position.x, site.position.y);
            assert!((offset.z - height).abs() < 1e-9, "site {}", site.id);
            let lateral = offset.x.hypot(offset.y);
            assert!(lateral > 1e-6 && lateral < 1.5, "site {}: {lateral}", site.id);
        }
    }
}
