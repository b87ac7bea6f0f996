//! A `[[link]]`'s node: the transform from one robot's base frame to another's, through the
//! board (R_a -> N -> R_b, the two registrations composed) or direct (least squares between
//! the robots' touches at their common training sites), scored at every site both robots
//! touched, in sample and with the site left out of every fit that used it
//! (`tables::links`, `docs/methods.md`, "Robot to robot").

use std::collections::BTreeMap;

use nalgebra::{Matrix4, Vector3};

use super::artifact::Artifact;
use super::error::StudyError;
use super::fit::single_matrix;
use super::graph::{LinkEndInput, LinkInput, RegisterInput};
use super::loso::refit_matrix_without;
use crate::data::model::{Seating, Site};
use crate::experiment::{LinkMethod, LinkSweepPlan};
use crate::geometry::{has_wide_triangle, kabsch, rigid_inverse};
use crate::random::Stream;
use crate::registration::DEFAULT_MIN_ALTITUDE_MM;
use crate::registration::RegistrationError;
use crate::registration::orientation::{judge, transforms};
use crate::registration::tre::{TreConfiguration, pooled_fle_of_seatings};
use crate::tables::links::{ErrorSummary, FleSource, Link, LinkEnd, LinkSite, LinkSweep, LinkSweepSize, link_error, pose_parts};
use crate::tables::sweep::subsets::choose;

/// Each site's mean position (R) and its number of seatings, by site id.
type SiteMeans<'a> = BTreeMap<&'a str, (Vector3<f64>, usize)>;

/// Per-site means (R) of `seatings`, by site id. A site's reps are side by side in the
/// file: each run of them looks its site up once, and each sum adds its seatings in file
/// order all the same.
fn site_means(seatings: &[Seating]) -> SiteMeans<'_> {
    let mut sums = SiteMeans::new();
    for run in seatings.chunk_by(|a, b| a.site == b.site) {
        let e = sums.entry(run[0].site.as_str()).or_insert((Vector3::zeros(), 0));
        for s in run {
            e.0 += s.position;
            e.1 += 1;
        }
    }
    sums.values_mut().for_each(|(p, n)| *p /= *n as f64);
    sums
}

/// FLE² (mm²) of one robot: from repeated touches where there are some, else from the
/// residuals of a least-squares fit of its touches at every site: E[FRE²] = (1 − 2/N) FLE².
fn fle_sq(end: &LinkEndInput, sites: &[Site]) -> (Option<f64>, FleSource) {
    if let Some(f) = pooled_fle_of_seatings(&end.robot_training) {
        return (Some(f.fle_sq_mm2), FleSource::Repeats);
    }
    let means = site_means(&end.robot_training);
    let (r, n): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) =
        means.iter().filter_map(|(id, (p, _))| sites.iter().find(|s| s.id == *id).map(|s| (*p, s.position))).unzip();
    if r.len() < 3 {
        return (None, FleSource::None);
    }
    let Ok(t) = kabsch(&r, &n) else { return (None, FleSource::None) };
    let count = r.len() as f64;
    let fre_sq = r.iter().zip(&n).map(|(r, n)| link_error(&t, r, n).powi(2)).sum::<f64>() / count;
    (Some(fre_sq * count / (count - 2.0)), FleSource::FitResiduals)
}

fn matrix(fitted: &Artifact) -> Result<Matrix4<f64>, StudyError> {
    match fitted {
        Artifact::Registration(f) => single_matrix(f),
        _ => Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: "link".into(), dependency: "a registration".into() })),
    }
}

/// Mean training seatings per training site: what FLE_eff² = FLE² / reps divides by.
fn reps_per_site(register: &RegisterInput) -> f64 {
    register.training.len() as f64 / register.sites.len().max(1) as f64
}

pub fn link(input: &LinkInput, deps: &[&Artifact]) -> Result<Artifact, StudyError> {
    let [from_fit, to_fit] = deps else {
        return Err(StudyError::Pipeline(crate::pipeline::PipelineError::MissingInput { node: input.id.clone(), dependency: "both registrations".into() }));
    };
    let (a, b) = (&input.from, &input.to);
    let both_flipped = flipped(input, from_fit, to_fit)?;
    let means_a = site_means(&a.scored);
    let means_b = site_means(&b.scored);
    let common: Vec<&Site> = input.sites.iter().filter(|s| means_a.contains_key(s.id.as_str()) && means_b.contains_key(s.id.as_str())).collect();
    // The training means of each robot at the direct link's sites.
    let train_a = site_means(&a.register.training);
    let train_b = site_means(&b.register.training);
    let fit_sites: Vec<String> = match input.method {
        LinkMethod::ThroughBoard => Vec::new(),
        LinkMethod::Direct => a.register.site_ids().into_iter().filter(|s| train_a.contains_key(s.as_str()) && train_b.contains_key(s.as_str())).collect(),
    };
    let direct = |without: Option<&str>| -> Result<Matrix4<f64>, String> {
        let used: Vec<&String> = fit_sites.iter().filter(|s| Some(s.as_str()) != without).collect();
        if used.len() < 3 {
            return Err(format!("a direct fit needs 3 common sites; without {} {} remain", without.unwrap_or("none"), used.len()));
        }
        let from: Vec<Vector3<f64>> = used.iter().map(|s| train_a[s.as_str()].0).collect();
        let to: Vec<Vector3<f64>> = used.iter().map(|s| train_b[s.as_str()].0).collect();
        kabsch(&from, &to).map_err(|e| format!("the direct fit failed: {e}"))
    };
    let through = |ta: &Matrix4<f64>, tb: &Matrix4<f64>| rigid_inverse(tb) * ta;
    let (ta, tb) = (matrix(from_fit)?, matrix(to_fit)?);
    let h = match input.method {
        LinkMethod::ThroughBoard => through(&ta, &tb),
        LinkMethod::Direct => direct(None)
            .map_err(|reason| StudyError::Registration(RegistrationError::NotOneTransform { variant: input.id.clone(), method: "direct link", reason }))?,
    };

    let trains = |end: &LinkEndInput, site: &str| end.register.sites.iter().any(|s| s.id == site);
    let refit = |end: &LinkEndInput, site: &str, fitted: &Matrix4<f64>| -> Result<Matrix4<f64>, String> {
        if !trains(end, site) {
            return Ok(*fitted);
        }
        refit_matrix_without(&end.register, end.base.as_ref(), site).map_err(|r| format!("variant `{}` {r}", end.register.variant))
    };
    let (fle_a, source_a) = fle_sq(a, &input.sites);
    let (fle_b, source_b) = fle_sq(b, &input.sites);
    let configuration = |ids: &[String]| {
        let n: Vec<Vector3<f64>> = ids.iter().filter_map(|id| input.sites.iter().find(|s| s.id == *id)).map(|s| s.position).collect();
        TreConfiguration::of(&n).ok()
    };
    // The fit patterns, once: through the board each registration's, direct the fit sites.
    let (config_a, config_b) = match input.method {
        LinkMethod::ThroughBoard => (configuration(&a.register.site_ids()), configuration(&b.register.site_ids())),
        LinkMethod::Direct => (configuration(&fit_sites), None),
    };
    let tre_sq = |target: &Vector3<f64>| -> Option<f64> {
        let (fa, fb) = (fle_a? / reps_per_site(&a.register), fle_b? / reps_per_site(&b.register));
        match input.method {
            LinkMethod::ThroughBoard => Some(config_a.as_ref()?.tre_sq_mm2(target, fa) + config_b.as_ref()?.tre_sq_mm2(target, fb)),
            LinkMethod::Direct => Some(config_a.as_ref()?.tre_sq_mm2(target, fa + fb)),
        }
    };

    let mut sites = Vec::with_capacity(common.len());
    let mut notes: Vec<String> = Vec::new();
    for site in &common {
        let id = site.id.as_str();
        let (pa, na) = means_a[id];
        let (pb, nb) = means_b[id];
        let trained_by = match input.method {
            LinkMethod::Direct => if fit_sites.iter().any(|s| s == id) { "both" } else { "neither" }.to_string(),
            LinkMethod::ThroughBoard => match (trains(a, id), trains(b, id)) {
                (true, true) => "both",
                (true, false) => "from",
                (false, true) => "to",
                (false, false) => "neither",
            }
            .to_string(),
        };
        let left_out = match input.method {
            LinkMethod::ThroughBoard => refit(a, id, &ta).and_then(|ta| Ok(through(&ta, &refit(b, id, &tb)?))),
            LinkMethod::Direct if fit_sites.iter().any(|s| s == id) => direct(Some(id)),
            LinkMethod::Direct => Ok(h),
        };
        let loso_mm = match left_out {
            Ok(h) => Some(link_error(&h, &pa, &pb)),
            Err(reason) => {
                notes.push(format!("without {id}: {reason}"));
                None
            }
        };
        let tre = tre_sq(&site.position);
        let scatter = fle_a.zip(fle_b).map(|(fa, fb)| fa / na as f64 + fb / nb as f64);
        sites.push(LinkSite {
            site: id.to_string(),
            trained_by,
            in_sample_mm: link_error(&h, &pa, &pb),
            loso_mm,
            predicted_tre_mm: tre.map(f64::sqrt),
            predicted_rms_mm: tre.zip(scatter).map(|(t, s)| (t + s).sqrt()),
        });
    }
    let loso: Vec<f64> = sites.iter().filter_map(|s| s.loso_mm).collect();
    let predicted: Vec<f64> = sites.iter().filter(|s| s.loso_mm.is_some()).filter_map(|s| s.predicted_rms_mm).collect();
    let (matrix, xyz_mm, rpy_rad, angle_from_identity_rad) = pose_parts(&h);
    let end = |e: &LinkEndInput, fle: Option<f64>, fle_source: FleSource| LinkEnd {
        variant: e.register.variant.clone(),
        label: e.label.clone(),
        robot: e.robot.clone(),
        method: e.register.method.name().to_string(),
        training_sites: e.register.site_ids(),
        fle_rms_mm: fle.map(f64::sqrt),
        fle_source,
    };
    let in_sample: Vec<f64> = sites.iter().map(|s| s.in_sample_mm).collect();
    Ok(Artifact::Link(Box::new(Link {
        id: input.id.clone(),
        method: input.method,
        from: end(a, fle_a, source_a),
        to: end(b, fle_b, source_b),
        matrix,
        xyz_mm,
        rpy_rad,
        angle_from_identity_rad,
        fit_sites,
        common_sites: common.iter().map(|s| s.id.clone()).collect(),
        in_sample: ErrorSummary::of(&in_sample),
        loso: ErrorSummary::of(&loso),
        loso_note: (!notes.is_empty()).then(|| notes.join("; ")),
        predicted: ErrorSummary::of(&predicted),
        both_flipped,
        sites,
        sweep: input.sweep.as_ref().map(|(plan, seed)| sweep(input, plan, *seed, [&means_a, &means_b])),
    })))
}

/// The link's sweep: per size, each chosen subset of the pool fitted as the link's method
/// fits (each registration by least squares on the subset through the board; the robots'
/// touches to each other, direct) and scored at every common scored site outside it;
/// `scored` is each robot's scored site means, as the link's own scores read them.
fn sweep(input: &LinkInput, plan: &LinkSweepPlan, seed: u64, scored: [&SiteMeans; 2]) -> LinkSweep {
    let (a, b) = (&input.from, &input.to);
    let (train_a, train_b) = (site_means(&a.robot_training), site_means(&b.robot_training));
    let [scored_a, scored_b] = scored;
    // Pool sites (the plan checked both robots train at each).
    struct PoolSite<'a> {
        id: &'a str,
        n: Vector3<f64>,
        a: Vector3<f64>,
        b: Vector3<f64>,
    }
    let pool: Vec<PoolSite> = plan
        .pool
        .iter()
        .filter_map(|id| {
            let n = input.sites.iter().find(|s| s.id == *id)?.position;
            Some(PoolSite { id: id.as_str(), n, a: train_a.get(id.as_str())?.0, b: train_b.get(id.as_str())?.0 })
        })
        .collect();
    let targets: Vec<(&str, Vector3<f64>, Vector3<f64>)> =
        input.sites.iter().filter_map(|s| Some((s.id.as_str(), scored_a.get(s.id.as_str())?.0, scored_b.get(s.id.as_str())?.0))).collect();
    let fit = |subset: &[u16]| -> Option<Matrix4<f64>> {
        let picked: Vec<&PoolSite> = subset.iter().map(|&i| &pool[usize::from(i)]).collect();
        let n: Vec<Vector3<f64>> = picked.iter().map(|p| p.n).collect();
        if !has_wide_triangle(&n, DEFAULT_MIN_ALTITUDE_MM) {
            return None;
        }
        let (ra, rb): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) = picked.iter().map(|p| (p.a, p.b)).unzip();
        match input.method {
            LinkMethod::ThroughBoard => Some(rigid_inverse(&kabsch(&rb, &n).ok()?) * kabsch(&ra, &n).ok()?),
            LinkMethod::Direct => kabsch(&ra, &rb).ok(),
        }
    };
    let sizes = plan
        .sizes
        .iter()
        .map(|&k| {
            let mut stream = Stream::for_node(seed, &format!("link-sweep/{}/size-{k}", input.id));
            let chosen = choose(pool.len(), k, plan.max_subsets, &mut stream);
            let sampled = chosen.sampled();
            let (mut means, mut degenerate) = (Vec::new(), 0);
            let mut best: Option<(f64, Vec<u16>)> = None;
            for subset in chosen.into_subsets() {
                let Some(h) = fit(&subset) else {
                    degenerate += 1;
                    continue;
                };
                let trained = |site: &str| subset.iter().any(|&i| pool[usize::from(i)].id == site);
                let errors: Vec<f64> = targets.iter().filter(|t| !trained(t.0)).map(|t| link_error(&h, &t.1, &t.2)).collect();
                let Some(mean) = crate::stats::descriptive::mean(&errors) else { continue };
                if best.as_ref().is_none_or(|(m, _)| mean < *m) {
                    best = Some((mean, subset.clone()));
                }
                means.push(mean);
            }
            let q = |p| crate::stats::quantile_linear(&means, p).ok();
            LinkSweepSize {
                size: k,
                fits: means.len(),
                degenerate,
                sampled,
                q05_mm: q(0.05),
                median_mm: q(0.5),
                q95_mm: q(0.95),
                best_sites: best.as_ref().map_or_else(Vec::new, |(_, s)| s.iter().map(|&i| pool[usize::from(i)].id.to_string()).collect()),
                best_mean_mm: best.map(|(m, _)| m),
            }
        })
        .collect();
    LinkSweep { pool: plan.pool.clone(), max_subsets: plan.max_subsets, sizes }
}

/// Both fits upside down (one site file mirrored for both: the composition is proper), or
/// neither; one of each would mirror every point handed across, and is refused.
fn flipped(input: &LinkInput, from: &Artifact, to: &Artifact) -> Result<bool, StudyError> {
    let judged = |end: &LinkEndInput, fitted: &Artifact| match fitted {
        Artifact::Registration(f) => judge(&end.orientation, &transforms(f), input.board_up),
        _ => None,
    };
    match (judged(&input.from, from), judged(&input.to, to)) {
        (Some(_), Some(_)) => Ok(true),
        (None, None) => Ok(false),
        (Some(f), None) | (None, Some(f)) => Err(StudyError::Registration(RegistrationError::LinkHalfFlipped {
            link: input.id.clone(),
            flipped: f.variant.clone(),
            upright: if f.variant == input.from.register.variant { input.to.register.variant.clone() } else { input.from.register.variant.clone() },
        })),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    use crate::experiment::MethodPlan;
    use crate::geometry::{apply, rigid_from_parts, rotation_from_euler_zyx};
    use crate::random::Stream;
    use crate::registration::orientation::{BoardUp, OrientationVariant};
    use crate::study::fit::register;

    /// Two robots on one plate with known base poses; `noise` mm of seating scatter.
    fn two_arms(noise: f64, reps: u32) -> (LinkInput, Matrix4<f64>, [Matrix4<f64>; 2]) {
        let n_to_a = rigid_from_parts(&rotation_from_euler_zyx(0.01, -0.02, 0.6), &Vector3::new(650.0, -300.0, 5.0));
        let n_to_b = rigid_from_parts(&rotation_from_euler_zyx(-0.015, 0.01, -2.3), &Vector3::new(-400.0, 900.0, -12.0));
        let xy = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0), (300.0, 250.0), (500.0, 100.0)];
        let sites: Vec<Site> = xy.iter().enumerate().map(|(i, &(x, y))| Site { id: format!("S{i}"), position: Vector3::new(x, y, 0.0) }).collect();
        let mut stream = Stream::for_node(7, "two-arms");
        let mut touches = |robot: u16, to_r: &Matrix4<f64>| -> Vec<Seating> {
            let mut out = Vec::new();
            for s in &sites {
                for rep in 1..=reps {
                    let e = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * noise;
                    out.push(Seating { robot, phase: "p".into(), site: s.id.as_str().into(), rep, position: apply(to_r, &s.position) + e, orientation: None });
                }
            }
            out
        };
        let (ta, tb) = (touches(0, &n_to_a), touches(1, &n_to_b));
        let end = |robot: &str, touches: Vec<Seating>| LinkEndInput {
            label: robot.into(),
            robot: robot.into(),
            register: RegisterInput {
                variant: format!("{robot}-ls"),
                method: MethodPlan::LeastSquares,
                sites: sites[..5].to_vec(),
                training: touches.iter().filter(|s| s.site != "S5").cloned().collect(),
                seed: None,
            },
            base: None,
            scored: touches.clone(),
            robot_training: touches,
            orientation: OrientationVariant { variant: format!("{robot}-ls"), training_n: Vec::new(), stylus_euler: Vec::new() },
        };
        let input = LinkInput {
            id: "a-b".into(),
            method: LinkMethod::ThroughBoard,
            from: Arc::new(end("a", ta)),
            to: Arc::new(end("b", tb)),
            sites,
            board_up: BoardUp::PlusZ,
            sweep: None,
        };
        // A point of R_a is n_to_a⁻¹ of it in N, then n_to_b in R_b.
        (input, n_to_b * rigid_inverse(&n_to_a), [n_to_a, n_to_b])
    }

    fn run(input: &LinkInput) -> Link {
        let fits: Vec<Artifact> = [&input.from, &input.to].iter().map(|e| register(&e.register, None).unwrap()).collect();
        match link(input, &[&fits[0], &fits[1]]).unwrap() {
            Artifact::Link(l) => *l,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn exact_touches_give_the_true_base_to_base_transform_both_ways() {
        let (input, truth, _) = two_arms(0.0, 1);
        for method in [LinkMethod::ThroughBoard, LinkMethod::Direct] {
            let l = run(&LinkInput { method, ..input.clone() });
            let h = l.h();
            assert!((h - truth).abs().max() < 1e-9, "{method:?}: {h}");
            assert!(l.sites.iter().all(|s| s.in_sample_mm < 1e-9 && s.loso_mm.unwrap() < 1e-9), "{method:?}");
            assert_eq!(l.common_sites.len(), 6);
            assert_eq!(l.sites[5].trained_by, "neither");
            let angle = nalgebra::Rotation3::from_matrix_unchecked(truth.fixed_view::<3, 3>(0, 0).into_owned()).angle();
            assert!((l.angle_from_identity_rad - angle).abs() < 1e-9);
        }
    }

    #[test]
    fn noisy_touches_land_within_the_predicted_error() {
        let (input, truth, _) = two_arms(0.05, 5);
        for method in [LinkMethod::ThroughBoard, LinkMethod::Direct] {
            let l = run(&LinkInput { method, ..input.clone() });
            assert_eq!(l.from.fle_source, FleSource::Repeats);
            // FLE comes back near the 3-D RMS of the noise, sqrt(3) x 0.05.
            assert!((l.from.fle_rms_mm.unwrap() - 0.0866).abs() < 0.02, "{:?}", l.from.fle_rms_mm);
            let loso = l.loso.unwrap().mean_mm;
            let predicted = l.predicted.unwrap().mean_mm;
            assert!(loso < 3.0 * predicted && loso > predicted / 3.0, "{method:?}: observed {loso}, predicted {predicted}");
            // The map itself is within a few TRE of the truth at the plate's middle.
            let p = Vector3::new(1000.0, -100.0, 20.0);
            assert!((apply(&l.h(), &p) - apply(&truth, &p)).norm() < 0.3, "{method:?}");
        }
    }

    #[test]
    fn a_sweep_refits_the_link_on_every_chosen_subset_and_scores_it_where_neither_trained() {
        let (input, _, _) = two_arms(0.0, 1);
        let pool: Vec<String> = (0..6).map(|i| format!("S{i}")).collect();
        let plan = LinkSweepPlan { pool, sizes: vec![3, 5], max_subsets: 8 };
        for method in [LinkMethod::ThroughBoard, LinkMethod::Direct] {
            let l = run(&LinkInput { method, sweep: Some((plan.clone(), 11)), ..input.clone() });
            let sweep = l.sweep.unwrap();
            let [three, five] = &sweep.sizes[..] else { panic!("{sweep:?}") };
            // C(6, 3) = 20 triples, 8 of them drawn; C(6, 5) = 6, all fitted.
            assert_eq!((three.fits, three.sampled, five.fits, five.sampled), (8, true, 6, false), "{method:?}");
            assert!(three.q95_mm.unwrap() < 1e-9 && five.q95_mm.unwrap() < 1e-9, "{method:?}: exact touches give the exact link");
            assert_eq!(five.best_sites.len(), 5);
            // The sample is the seed's: the same seed, the same subsets.
            let again = run(&LinkInput { method, sweep: Some((plan.clone(), 11)), ..input.clone() }).sweep.unwrap();
            assert_eq!(again, sweep);
        }
        let (noisy, _, _) = two_arms(0.05, 5);
        let sweep = run(&LinkInput { sweep: Some((plan, 11)), ..noisy }).sweep.unwrap();
        let (three, five) = (&sweep.sizes[0], &sweep.sizes[1]);
        assert!(three.median_mm.unwrap() > 0.0 && three.q05_mm <= three.median_mm && three.median_mm <= three.q95_mm);
        assert!(five.best_mean_mm.unwrap() <= five.median_mm.unwrap());
    }

    #[test]
    fn site_means_add_each_sites_seatings_in_order_wherever_they_stand() {
        let (input, _, _) = two_arms(0.05, 3);
        // The sites' reps split into runs and interleaved: S0 S1 ... S0 S1 ...
        let mut shuffled = input.from.scored.clone();
        shuffled.sort_by_key(|s| s.rep);
        let means = site_means(&shuffled);
        for (site, (mean, n)) in &means {
            let mut sum = Vector3::zeros();
            let at: Vec<&Seating> = shuffled.iter().filter(|s| s.site == *site).collect();
            at.iter().for_each(|s| sum += s.position);
            assert_eq!((*mean, *n), (sum / at.len() as f64, 3), "{site}");
        }
        assert_eq!(means.len(), 6);
    }

    #[test]
    fn one_touch_per_site_estimates_fle_from_the_residuals() {
        let (input, _, _) = two_arms(0.05, 1);
        let l = run(&input);
        assert_eq!(l.from.fle_source, FleSource::FitResiduals);
        assert!(l.from.fle_rms_mm.unwrap() > 0.0);
    }

    #[test]
    fn a_three_point_end_cannot_leave_its_own_sites_out() {
        let (mut input, _, _) = two_arms(0.0, 1);
        let from = Arc::make_mut(&mut input.from);
        from.register.method = MethodPlan::ThreePoint;
        from.register.sites.truncate(3);
        from.register.training.retain(|s| ["S0", "S1", "S2"].contains(&s.site.as_str()));
        let l = run(&input);
        assert_eq!(l.sites.iter().filter(|s| s.loso_mm.is_none()).count(), 3);
        assert!(l.loso_note.as_deref().unwrap().contains("three"));
        assert_eq!(l.expected().unwrap().1, crate::tables::links::Basis::InSample);
    }
}
