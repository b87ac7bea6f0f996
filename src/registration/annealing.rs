//! Simulated-annealing refinement of a single-matrix registration, eqs. (8)-(15).
//!
//! Θ = (x, y, z, α, β, γ) parameterises the modifier R_H(Θ) = Trans(x,y,z)·Rz(γ)·Ry(β)·Rx(α);
//! a seating maps as N_H_R · R_H(Θ) · p_R (eq. (10)). With σ² integrated out of the
//! posterior (14) under the prior σ⁻², p(Θ | data) ∝ E(Θ)^(−n/2), E of eq. (9).

pub use super::parameters::AnnealingParameters;
use nalgebra::{Matrix4, Vector3};

use super::Registration;
use super::error::{RegistrationError, site_list};
use super::fitted::{AnnealingDetails, AnnealingTheta, Fitted, FittedKind, Method, Pose};
use super::least_squares::LeastSquares;
use super::seating_cost::{ModifierCost, ModifierEnergy, SeatingCost, direct_cost};
use super::training::{TrainingSeating, check_seatings, seating_sites};
use crate::geometry::lanes::Lanes;
use crate::geometry::row_major;
use crate::geometry::{apply, euler_zyx_rows, nearest_rotation, rigid_from_parts, rotation_angle, rotation_from_euler_zyx, rotation_part};
use crate::random::Stream;

#[derive(Debug, Clone, PartialEq)]
pub struct Annealing {
    sites: Vec<String>,
    matrix: Matrix4<f64>,
    details: AnnealingDetails,
}

/// The modifier R_H(Θ) of eq. (10).
fn modifier(theta: &[f64; 6]) -> Matrix4<f64> {
    rigid_from_parts(&rotation_from_euler_zyx(theta[3], theta[4], theta[5]), &Vector3::new(theta[0], theta[1], theta[2]))
}

impl Annealing {
    /// Refines `base` (R to N) over `seatings`: the variant's training seatings, which the
    /// plan chose by `cost_sites` (the base's sites, or every training site), or, when
    /// `cost_sites` lists sites, the seatings at those sites among them. The walk starts
    /// at Θ = 0, so the result is never worse than the base on these seatings.
    pub fn fit(
        base: &Matrix4<f64>,
        seatings: &[TrainingSeating],
        parameters: &AnnealingParameters,
        stream: &mut Stream,
    ) -> Result<Annealing, RegistrationError> {
        parameters.check()?;
        let listed: Vec<TrainingSeating>;
        let seatings = match parameters.cost_sites.listed() {
            Some(ids) => {
                listed = seatings.iter().filter(|s| ids.iter().any(|id| *id == s.site)).cloned().collect();
                &listed[..]
            }
            None => seatings,
        };
        check_seatings(seatings)?;
        if base.iter().any(|v| !v.is_finite()) {
            return Err(RegistrationError::InvalidParameter { name: "base", value: format!("{base:?}"), expected: "a finite 4x4 matrix" });
        }
        let cost = SeatingCost::new(seatings).ok_or(RegistrationError::NoTrainingSeatings { method: Method::Annealing.as_str() })?;
        let walk = anneal(base, &cost, parameters, stream);
        let matrix = base * modifier(&walk.best);
        let least_squares = LeastSquares::fit(seatings)?;
        let ls_matrix = least_squares.matrix().unwrap_or(*base);
        let centroid = cost.mean_r();
        let sites = seating_sites(seatings);
        let proper = nearest_rotation(&rotation_part(&matrix)).map_err(|source| RegistrationError::Geometry {
            context: format!("annealing over the seatings of sites {}", site_list(sites.iter().map(String::as_str))),
            source,
        })?;
        let details = AnnealingDetails {
            base: row_major(base),
            parameters: parameters.clone(),
            seatings: seatings.len(),
            theta: AnnealingTheta {
                x_mm: walk.best[0],
                y_mm: walk.best[1],
                z_mm: walk.best[2],
                alpha_rad: walk.best[3],
                beta_rad: walk.best[4],
                gamma_rad: walk.best[5],
            },
            initial_cost_mm2: direct_cost(base, seatings),
            final_cost_mm2: direct_cost(&matrix, seatings),
            least_squares_cost_mm2: least_squares.details().cost_mm2,
            from_least_squares_translation_mm: (apply(&matrix, centroid) - apply(&ls_matrix, centroid)).norm(),
            from_least_squares_rotation_rad: rotation_angle(&(proper * rotation_part(&ls_matrix).transpose())),
            accepted_moves: walk.accepted,
            iterations: parameters.iterations,
        };
        Ok(Annealing { sites, matrix, details })
    }

    /// `fit` with the matrix of a fitted base variant; a base without a single matrix
    /// (clustering) is an error naming it.
    pub fn fit_on(
        base: &dyn Registration,
        base_id: &str,
        seatings: &[TrainingSeating],
        parameters: &AnnealingParameters,
        stream: &mut Stream,
    ) -> Result<Annealing, RegistrationError> {
        let matrix =
            base.matrix().ok_or_else(|| RegistrationError::BaseWithoutMatrix { base: base_id.to_string(), method: base.describe().method().as_str() })?;
        Annealing::fit(&matrix, seatings, parameters, stream)
    }

    pub fn details(&self) -> &AnnealingDetails {
        &self.details
    }
}

struct Walk {
    best: [f64; 6],
    accepted: u64,
}

/// The annealing chain. Log posterior −(n/2)·ln E; acceptance min(1, (p_new/p_old)^(1/T)) =
/// min(1, (E_old/E_new)^((n/2)·C ln τ)) with 1/T_τ = C ln τ, τ = 2, 3, ... so T is finite
/// from the start (eqs. (14), (15)).
fn anneal(base: &Matrix4<f64>, cost: &SeatingCost, parameters: &AnnealingParameters, stream: &mut Stream) -> Walk {
    match cost.after(base) {
        ModifierCost::Rigid(energy) => walk(&energy, cost.count(), parameters, stream),
        ModifierCost::General(energy) => walk(&energy, cost.count(), parameters, stream),
    }
}

/// Proposals evaluated at a time, all from the current state: E of eq. (9) is most of a
/// step and the lanes share its instructions. A proposal after an accepted one is
/// evaluated again from the new state, so the walk is the same for any number of lanes
/// (a test compares 1 and 4).
const LANES: usize = 4;

fn walk<E: ModifierEnergy>(energy: &E, count: usize, parameters: &AnnealingParameters, stream: &mut Stream) -> Walk {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: `walk_avx2` needs AVX2 and nothing else, and the processor has it.
        return unsafe { walk_avx2(energy, count, parameters, stream) };
    }
    walk_in_lanes::<E, LANES>(energy, count, parameters, stream)
}

/// The walk compiled with AVX2, the lanes in one register: the same IEEE operations
/// (AVX2 has no fused multiply-add), so the same walk to the bit, in fewer instructions.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn walk_avx2<E: ModifierEnergy>(energy: &E, count: usize, parameters: &AnnealingParameters, stream: &mut Stream) -> Walk {
    walk_in_lanes::<E, LANES>(energy, count, parameters, stream)
}

/// The walk with `L` proposals evaluated at a time. Proposal k is the k-th three normal
/// pairs of `stream` whatever was decided before it; the exponentials of the acceptance test come
/// from a stream split off at the start, so looking ahead never changes what is drawn.
#[inline(always)]
fn walk_in_lanes<E: ModifierEnergy, const L: usize>(energy: &E, count: usize, parameters: &AnnealingParameters, stream: &mut Stream) -> Walk {
    let half_n_c = 0.5 * count as f64 * parameters.cooling_c;
    let ln_tau = ln_tau_table(parameters.iterations);
    let steps = [parameters.step_mm, parameters.step_mm, parameters.step_mm, parameters.step_rad, parameters.step_rad, parameters.step_rad];
    let mut acceptance = stream.split();

    let mut current = [0.0; 6];
    // (sin, cos) of the current angles, exact; a proposal's follow from them by angle
    // addition, so the trigonometry runs only when a move is accepted (a few % of steps).
    let mut current_sin_cos = [(0.0, 1.0); 3];
    let mut current_energy = modified_energies::<E, 1>(energy, &current, current_sin_cos, &[[0.0; 6]]).0[0];
    let mut best = current;
    let mut best_energy = current_energy;
    let mut accepted = 0u64;
    // The drawn proposals not yet decided, in order.
    let mut pending = [[0.0; 6]; L];
    let mut drawn = 0;
    let mut step = 0u64;
    while step < parameters.iterations {
        for delta in &mut pending[drawn..] {
            for (pair, steps) in delta.as_chunks_mut::<2>().0.iter_mut().zip(steps.as_chunks::<2>().0) {
                let (a, b) = stream.ziggurat_normal_pair();
                *pair = [steps[0] * a, steps[1] * b];
            }
        }
        let energies = modified_energies::<E, L>(energy, &current, current_sin_cos, &pending);
        let mut decided = 0;
        for (delta, proposal_energy) in pending.iter().zip(energies.0) {
            if step == parameters.iterations {
                break;
            }
            let accept = proposal_energy <= current_energy || {
                let k = half_n_c * ln_tau.get(step as usize).copied().unwrap_or_else(|| (step as f64 + 2.0).ln());
                worse_move_accepted(k, current_energy, proposal_energy, || acceptance.exponential())
            };
            step += 1;
            decided += 1;
            if accept {
                current = std::array::from_fn(|i| current[i] + delta[i]);
                current_sin_cos = std::array::from_fn(|k| current[3 + k].sin_cos());
                current_energy = proposal_energy;
                accepted += 1;
                if proposal_energy < best_energy {
                    best = current;
                    best_energy = proposal_energy;
                }
                // The rest were evaluated from the old state.
                break;
            }
        }
        pending.copy_within(decided.., 0);
        drawn = L - decided;
    }
    Walk { best, accepted }
}

/// E(Θ) of eq. (9) at current + δ for `L` deltas, the modifier R_H(Θ) of each with its
/// angles' (sin, cos) by angle addition from the current ones. E is zero at an exact fit
/// and may round below it: the floor keeps every ratio finite.
#[inline(always)]
fn modified_energies<E: ModifierEnergy, const L: usize>(energy: &E, current: &[f64; 6], sin_cos: [(f64, f64); 3], deltas: &[[f64; 6]; L]) -> Lanes<L> {
    let (mut sin, mut cos) = ([Lanes::<L>::splat(0.0); 3], [Lanes::<L>::splat(0.0); 3]);
    for k in 0..3 {
        (sin[k], cos[k]) = add_angle(sin_cos[k], Lanes::from_fn(|l| deltas[l][3 + k]));
    }
    let translation: [Lanes<L>; 3] = std::array::from_fn(|i| current[i] + Lanes::from_fn(|l| deltas[l][i]));
    energy.at(&euler_zyx_rows(sin, cos), &translation).max(f64::MIN_POSITIVE)
}

/// Whether a worse move, r = E_new/E_old > 1, is accepted; its probability is r^(−k): when
/// an exponential variate e (−ln u) exceeds k·ln r. The bounds
/// 2(r − 1)/(r + 1) ≤ ln r ≤ (r² − 1)/(2r), written in the energies, decide it without a
/// logarithm or a division but in a band of relative width (r − 1)²/6. A probability below
/// 2⁻⁵³ is taken as zero and draws nothing.
#[inline(always)]
fn worse_move_accepted(k: f64, current: f64, proposal: f64, exponential: impl FnOnce() -> f64) -> bool {
    let (difference, sum) = (proposal - current, proposal + current);
    if 2.0 * k * difference >= -LN_NEGLIGIBLE * sum {
        return false;
    }
    let e = exponential();
    // Margins of 1e-12 cover the rounding of the bounds.
    if e * sum * (1.0 + 1e-12) <= 2.0 * k * difference {
        false
    } else if 2.0 * e * proposal * current > k * difference * sum * (1.0 + 1e-12) {
        true
    } else {
        exactly_accepted(k, current, proposal, e)
    }
}

/// e > k·ln r, out of line for the same reason as `library_sin_cos`.
#[cold]
#[inline(never)]
fn exactly_accepted(k: f64, current: f64, proposal: f64, e: f64) -> bool {
    e > k * (proposal / current).ln()
}

/// ln 2⁻⁵³: a log acceptance probability below it is taken as zero.
const LN_NEGLIGIBLE: f64 = -36.7368005696771;

/// ln τ for τ = 2, 3, ... up to `iterations` + 1 (at most 2²⁰ values; beyond, the walk
/// computes them): the same for every chain, so computed once and shared between the
/// walks and threads of a process.
fn ln_tau_table(iterations: u64) -> std::sync::Arc<[f64]> {
    static TABLE: std::sync::Mutex<Option<std::sync::Arc<[f64]>>> = std::sync::Mutex::new(None);
    let wanted = iterations.min(1 << 20) as usize;
    let mut table = TABLE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    match &*table {
        Some(t) if t.len() >= wanted => t.clone(),
        _ => {
            let t: std::sync::Arc<[f64]> = (0..wanted).map(|step| (step as f64 + 2.0).ln()).collect();
            *table = Some(t.clone());
            t
        }
    }
}

/// (sin, cos) of a + d from (sin a, cos a), lane by lane.
#[inline(always)]
fn add_angle<const L: usize>((sin_a, cos_a): (f64, f64), d: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let (mut sin_d, mut cos_d) = small_sin_cos(d);
    for l in 0..L {
        if d.0[l].abs() > SMALL_ANGLE {
            (sin_d.0[l], cos_d.0[l]) = library_sin_cos(d.0[l]);
        }
    }
    (sin_a * cos_d + cos_a * sin_d, cos_a * cos_d - sin_a * sin_d)
}

/// Out of line, so the rare call is not made on every step in place of a branch.
#[cold]
#[inline(never)]
fn library_sin_cos(d: f64) -> (f64, f64) {
    d.sin_cos()
}

/// |d| up to which `small_sin_cos` is used: ten proposal standard deviations at the
/// default step.
const SMALL_ANGLE: f64 = 1.0 / 512.0;

/// sin and cos by their Taylor series to d⁵ and d⁴, for |d| ≤ `SMALL_ANGLE` (the
/// remainders are below 1e-19 relative, far under rounding).
#[inline(always)]
fn small_sin_cos<const L: usize>(d: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let d2 = d * d;
    // Grouped so the terms are computed side by side rather than one after another.
    let sin = d + (d * d2) * (d2 * (1.0 / 120.0) - 1.0 / 6.0);
    let cos = 1.0 + d2 * (d2 * (1.0 / 24.0) - 0.5);
    (sin, cos)
}

impl Registration for Annealing {
    fn map(&self, p_r: &Vector3<f64>, _target: &Vector3<f64>) -> Vector3<f64> {
        apply(&self.matrix, p_r)
    }

    fn describe(&self) -> Fitted {
        Fitted::new(self.sites.clone(), FittedKind::Annealing { pose: Pose::of(&self.matrix), annealing: self.details.clone() })
    }

    fn matrix(&self) -> Option<Matrix4<f64>> {
        Some(self.matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::fixture::{ids, seatings, tase2018_sites, training};
    use crate::registration::{Combinatorial, CombinatorialParameters, DEFAULT_MIN_ALTITUDE_MM, ThreePoint};

    /// tase2018-style: the layout of `docs/formats.md`, a known transform with the robot base about
    /// 790 mm beside the pattern, 0.1 mm seating noise per axis, 5 reps.
    fn noisy_training(list: &[&str], seed: u64) -> (Matrix4<f64>, Vec<TrainingSeating>) {
        let sites = tase2018_sites();
        let truth = rigid_from_parts(&rotation_from_euler_zyx(0.002, -0.001, std::f64::consts::FRAC_PI_2 + 0.01), &Vector3::new(375.0, -790.0, 8.0));
        let all = seatings(&sites, &truth, "registration", 5, 0.1, &mut Stream::for_node(seed, "sa-fixture"));
        let (training_seatings, points) = training(&ids(list), &sites, &all);
        let base = if list.len() == 3 {
            ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).unwrap().matrix().unwrap()
        } else {
            Combinatorial::fit(&points, &CombinatorialParameters::default()).unwrap().matrix().unwrap()
        };
        (base, training_seatings)
    }

    #[test]
    fn identical_results_in_pools_of_one_and_two_threads() {
        use rayon::prelude::*;
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 11);
        let parameters = AnnealingParameters { iterations: 3_000, ..Default::default() };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                (0..6)
                    .into_par_iter()
                    .map(|variant| {
                        let mut stream = Stream::for_node(2018, &format!("sa-{variant}"));
                        let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut stream).unwrap();
                        serde_json::to_string(&fit.describe()).unwrap()
                    })
                    .collect::<Vec<_>>()
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one, two);
        assert_ne!(one[0], one[1], "distinct streams give distinct walks");
    }

    #[test]
    fn never_ends_worse_than_the_base_and_records_the_walk() {
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 3);
        let parameters = AnnealingParameters { iterations: 5_000, ..Default::default() };
        let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut Stream::for_node(3, "sa")).unwrap();
        let d = fit.details();
        assert!(d.final_cost_mm2 <= d.initial_cost_mm2);
        assert!(d.least_squares_cost_mm2 <= d.final_cost_mm2 * (1.0 + 1e-12));
        assert!(d.accepted_moves > 0 && d.accepted_moves <= 5_000, "{}", d.accepted_moves);
        assert_eq!((d.iterations, d.seatings), (5_000, 15));
        let matrix = fit.matrix().unwrap();
        let theta = [d.theta.x_mm, d.theta.y_mm, d.theta.z_mm, d.theta.alpha_rad, d.theta.beta_rad, d.theta.gamma_rad];
        assert!((matrix - base * modifier(&theta)).norm() < 1e-12);
        assert!((d.final_cost_mm2 - direct_cost(&matrix, &training_seatings)).abs() < 1e-12);
    }

    #[test]
    fn a_clustering_base_is_refused_by_name() {
        use crate::registration::{Clustering, ClusteringParameters, TrainingPoint};
        let (_, training_seatings) = noisy_training(&["S01", "S02", "S05"], 1);
        let corners: Vec<TrainingPoint> = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0)]
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| TrainingPoint { site: format!("C{i}"), n: Vector3::new(x, y, 0.0), r: Vector3::new(y, -x, 0.0) })
            .collect();
        let mut stream = Stream::for_node(1, "c");
        let clustering = Clustering::fit(&corners, &ClusteringParameters::with_k(2), &mut stream).unwrap();
        let err = Annealing::fit_on(&clustering, "clustering", &training_seatings, &AnnealingParameters::default(), &mut stream).unwrap_err();
        assert!(err.to_string().contains("clustering"), "{err}");
    }

    #[test]
    fn angle_addition_matches_the_library() {
        for i in -200..=200 {
            let d = f64::from(i) * 1.1e-5;
            let (s, c) = small_sin_cos(Lanes([d]));
            assert!((s.0[0] - d.sin()).abs() <= 2.0 * f64::EPSILON * d.abs() && (c.0[0] - d.cos()).abs() <= f64::EPSILON, "{d}");
            for a in [0.0, 0.3, -1.2, 3.0] {
                let (s, c) = add_angle(f64::sin_cos(a), Lanes([d, -d]));
                for (sign, l) in [(1.0, 0), (-1.0, 1)] {
                    let sum = a + sign * d;
                    assert!((s.0[l] - sum.sin()).abs() < 4e-16 && (c.0[l] - sum.cos()).abs() < 4e-16, "{a} + {}", sign * d);
                }
            }
        }
        // Beyond the series' range, the library's.
        assert_eq!(add_angle((0.0, 1.0), Lanes([0.5, 1e-4])).0.0[0], 0.5f64.sin());
    }

    /// Looking ahead changes nothing: four proposals at a time walk as one at a time do,
    /// in the rigid form and the general one, and so does the walk the processor runs
    /// (with AVX2 where it has it).
    #[test]
    fn the_walk_does_not_depend_on_the_lanes() {
        for (list, seed) in [(&["S01", "S02", "S05"][..], 4), (&["S01", "S04", "S13", "S16", "S10"][..], 5)] {
            let (base, training_seatings) = noisy_training(list, seed);
            let cost = SeatingCost::new(&training_seatings).unwrap();
            // Small steps, so that many moves are accepted and the lanes after them redone.
            let parameters = AnnealingParameters { iterations: 4_001, step_mm: 0.005, step_rad: 0.00002, ..Default::default() };
            let walks = |lanes: usize| {
                let mut stream = Stream::for_node(seed, "sa");
                let walk = match (cost.after(&base), lanes) {
                    (ModifierCost::Rigid(e), 1) => walk_in_lanes::<_, 1>(&e, cost.count(), &parameters, &mut stream),
                    (ModifierCost::Rigid(e), 4) => walk_in_lanes::<_, 4>(&e, cost.count(), &parameters, &mut stream),
                    (ModifierCost::General(e), 1) => walk_in_lanes::<_, 1>(&e, cost.count(), &parameters, &mut stream),
                    (ModifierCost::General(e), 4) => walk_in_lanes::<_, 4>(&e, cost.count(), &parameters, &mut stream),
                    (ModifierCost::Rigid(e), _) => walk(&e, cost.count(), &parameters, &mut stream),
                    (ModifierCost::General(e), _) => walk(&e, cost.count(), &parameters, &mut stream),
                };
                (walk.best, walk.accepted)
            };
            let one = walks(1);
            assert!(one.1 > 400, "{one:?}");
            assert_eq!(one, walks(4), "{list:?}");
            // Any other count: the walk `anneal` runs.
            assert_eq!(one, walks(0), "{list:?}");
        }
    }

    /// The bounds decide as e > k·ln r does, over energies from 1e-300 to 1e6 mm² and
    /// ratios from 1 + 1e-15 to 100.
    #[test]
    fn worse_moves_are_accepted_exactly_when_e_exceeds_k_ln_r() {
        let mut stream = Stream::for_node(5, "acceptance");
        let mut decided = [0u32; 2];
        for _ in 0..200_000 {
            let current = 10f64.powf(stream.uniform() * 306.0 - 300.0);
            let proposal = current * (1.0 + 10f64.powf(stream.uniform() * 17.0 - 15.0));
            let k = 10f64.powf(stream.uniform() * 4.0 - 1.0);
            let e = stream.exponential();
            let exact = k * (proposal / current).ln();
            if proposal <= current || (exact - e).abs() < 1e-9 * exact {
                continue;
            }
            let accepted = worse_move_accepted(k, current, proposal, || e);
            assert_eq!(accepted, e > exact && exact < -LN_NEGLIGIBLE, "E {current} -> {proposal}, k {k}, e {e}");
            decided[usize::from(accepted)] += 1;
        }
        assert!(decided[0] > 1000 && decided[1] > 1000, "{decided:?}");
    }

    /// `cost_sites` listing sites: E sums over the seatings at those sites only, exactly
    /// as a fit given only those seatings; the default reads every seating given.
    #[test]
    fn a_listed_cost_reads_only_the_listed_sites() {
        use crate::registration::parameters::CostSites;
        let (base, small) = noisy_training(&["S01", "S02", "S05"], 6);
        let (_, wide) = noisy_training(&["S01", "S02", "S05", "S04", "S13"], 6);
        assert_eq!(&wide[..15], &small[..], "the same seatings at the shared sites");
        let parameters = AnnealingParameters { iterations: 3_000, ..Default::default() };
        let on_small = Annealing::fit(&base, &small, &parameters, &mut Stream::for_node(6, "sa")).unwrap();
        let listed = AnnealingParameters { cost_sites: CostSites::Sites(ids(&["S01", "S02", "S05"])), ..parameters.clone() };
        let on_listed = Annealing::fit(&base, &wide, &listed, &mut Stream::for_node(6, "sa")).unwrap();
        assert_eq!(on_listed.matrix, on_small.matrix);
        assert_eq!((on_listed.details.seatings, on_listed.sites.clone()), (15, ids(&["S01", "S02", "S05"])));
        // The default, given all 25 seatings, reads them all: its cost is E over all 25.
        let on_wide = Annealing::fit(&base, &wide, &parameters, &mut Stream::for_node(6, "sa")).unwrap();
        let direct: f64 = wide.iter().map(|s| (apply(&on_wide.matrix, &s.r) - s.n).norm_squared()).sum();
        assert_eq!(on_wide.details.seatings, 25);
        assert!((on_wide.details.final_cost_mm2 - direct).abs() <= 1e-12 * direct, "{} vs {direct}", on_wide.details.final_cost_mm2);
        assert_ne!(on_wide.matrix, on_small.matrix);
        let none = AnnealingParameters { cost_sites: CostSites::Sites(ids(&["S16"])), ..parameters };
        let err = Annealing::fit(&base, &wide, &none, &mut Stream::for_node(6, "sa")).unwrap_err();
        assert!(matches!(err, RegistrationError::NoTrainingSeatings { .. }), "{err}");
    }

    #[test]
    fn cost_sites_are_written_as_the_experiment_file_writes_them() {
        use crate::registration::parameters::CostSites;
        let read = |text: &str| serde_json::from_str::<CostSites>(text).map_err(|e| e.to_string());
        assert_eq!(read("\"base\"").unwrap(), CostSites::Base);
        assert_eq!(read("\"training\"").unwrap(), CostSites::Training);
        assert_eq!(read("[\"S01\", \"S04\"]").unwrap(), CostSites::Sites(ids(&["S01", "S04"])));
        assert!(read("\"all\"").unwrap_err().contains("`all`: expected"));
        assert!(read("[]").unwrap_err().contains("an empty list"));
        for cost in [CostSites::Training, CostSites::Sites(ids(&["S01"]))] {
            assert_eq!(read(&serde_json::to_string(&cost).unwrap()).unwrap(), cost);
        }
        // The default is left out, so parameters written before it existed read the same.
        let default = serde_json::to_string(&AnnealingParameters::default()).unwrap();
        assert_eq!(default, r#"{"iterations":20000,"cooling_c":2.0,"step_mm":0.05,"step_rad":0.0002}"#);
        assert_eq!(serde_json::from_str::<AnnealingParameters>(&default).unwrap(), AnnealingParameters::default());
    }

    #[test]
    fn zero_iterations_return_the_base() {
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 1);
        let parameters = AnnealingParameters { iterations: 0, ..Default::default() };
        let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut Stream::for_node(1, "sa")).unwrap();
        assert_eq!(fit.matrix().unwrap(), base);
        assert_eq!(fit.details().accepted_moves, 0);
    }

    #[test]
    fn refuses_bad_parameters_and_empty_seatings() {
        let (base, training_seatings) = noisy_training(&["S01", "S02", "S05"], 1);
        let mut stream = Stream::for_node(1, "sa");
        for parameters in [
            AnnealingParameters { cooling_c: 0.0, ..Default::default() },
            AnnealingParameters { step_mm: -1.0, ..Default::default() },
            AnnealingParameters { step_rad: f64::NAN, ..Default::default() },
        ] {
            let err = Annealing::fit(&base, &training_seatings, &parameters, &mut stream).unwrap_err();
            assert!(matches!(err, RegistrationError::InvalidParameter { .. }), "{err}");
        }
        let err = Annealing::fit(&base, &[], &AnnealingParameters::default(), &mut stream).unwrap_err();
        assert!(matches!(err, RegistrationError::NoTrainingSeatings { .. }));
    }

    /// With the default steps (0.05 mm, 0.0002 rad, C = 2) the walk accepts well under 1 %
    /// of proposals near the optimum, so how long it needs depends on the base's lever
    /// arm. Over 20 seeds, 20 000 steps bring a Small 3-point base to a median 0.9 % above
    /// the least-squares optimum (worst 2.4 %) but Large 3-point only to 2.0 % (worst
    /// 3.7 %); Large 5-point and Large 3-point need 200 000 and 400 000 steps to come
    /// within 2 % (two seeds each).
    #[test]
    fn final_cost_approaches_the_least_squares_optimum() {
        let ratio = |list: &[&str], iterations: u64, seed: u64| {
            let (base, training_seatings) = noisy_training(list, seed);
            let parameters = AnnealingParameters { iterations, ..Default::default() };
            let fit = Annealing::fit(&base, &training_seatings, &parameters, &mut Stream::for_node(seed, "sa")).unwrap();
            let d = fit.details();
            assert!(d.from_least_squares_translation_mm < 0.05 && d.from_least_squares_rotation_rad < 1e-3, "{d:?}");
            d.final_cost_mm2 / d.least_squares_cost_mm2
        };
        let mut small: Vec<f64> = (0..20).map(|seed| ratio(&["S01", "S02", "S05"], 20_000, seed)).collect();
        small.sort_by(f64::total_cmp);
        assert!(small[0] >= 1.0 && small[10] < 1.015 && small[19] < 1.03, "Small 3-point, 20 000 steps: {small:?}");
        for (list, iterations) in [(&["S01", "S04", "S13", "S16", "S10"][..], 200_000u64), (&["S01", "S04", "S13"][..], 400_000)] {
            for seed in 0..2 {
                let r = ratio(list, iterations, seed);
                assert!((1.0..1.02).contains(&r), "{list:?} seed {seed}: E/E_ls = {r} after {iterations} steps");
            }
        }
    }
}
