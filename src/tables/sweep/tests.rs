use nalgebra::Vector3;

use super::*;
use crate::geometry::{apply, rigid_from_parts, rigid_inverse, rotation_from_euler_zyx};
use crate::random::Stream;
use crate::registration::{LeastSquares, TrainingSeating, evaluate};

const LAYOUT: [(f64, f64); 6] = [(0.0, 0.0), (600.0, 0.0), (0.0, 450.0), (600.0, 450.0), (150.0, 300.0), (470.0, 120.0)];

/// Six sites on a plate, seatings read through a known transform plus noise of `sd` mm
/// (per seating) and a systematic error per site (so that sites differ).
fn fixture(sd: f64, systematic: f64) -> SweepInput {
    let truth = rigid_from_parts(&rotation_from_euler_zyx(0.4, -0.1, 2.0), &Vector3::new(350.0, -700.0, 20.0));
    let to_r = rigid_inverse(&truth);
    let mut stream = Stream::for_node(7, "sweep-fixture");
    let sites: Vec<Site> = LAYOUT.iter().enumerate().map(|(i, &(x, y))| Site { id: format!("S{i}"), position: Vector3::new(x, y, 0.0) }).collect();
    let mut training = Vec::new();
    let mut scored = Vec::new();
    for site in &sites {
        let bias = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * systematic;
        for (phase, reps, list) in [("registration", 2, &mut training), ("verification", 3, &mut scored)] {
            for rep in 1..=reps {
                let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * sd;
                let position = apply(&to_r, &(site.position + bias + noise));
                list.push(Seating { robot: 0, phase: phase.into(), site: site.id.as_str().into(), rep, position, orientation: None });
            }
        }
    }
    SweepInput {
        id: "ls".into(),
        method: SweepMethod::LeastSquares,
        pool: sites.clone(),
        sites,
        training,
        scored,
        sizes: vec![3, 4, 5],
        max_subsets: 1000,
        seed: 1,
        fle_sq_mm2: Some(3.0 * sd * sd),
        row_details: true,
        resamples: 200,
        confidence: 0.95,
    }
}

#[test]
fn noise_free_seatings_score_zero_everywhere() {
    for method in [SweepMethod::LeastSquares, SweepMethod::ThreePoint, SweepMethod::Combinatorial(Default::default())] {
        let mut input = fixture(0.0, 0.0);
        input.method = method;
        if method == SweepMethod::ThreePoint {
            input.sizes = vec![3];
        }
        let sweep = sweep(&input).unwrap();
        assert!(!sweep.rows.is_empty());
        assert!(sweep.rows.mean_mm.iter().chain(&sweep.rows.max_mm).all(|&e| e < 1e-9), "{method:?}: {:?}", sweep.rows.max_mm);
        for size in &sweep.summary.sizes {
            assert!(size.median_mm.unwrap() < 1e-9 && size.best.as_ref().unwrap().honest_mean_mm.is_none_or(|h| h < 1e-9));
        }
    }
}

/// Linear percentile (numpy's default), written out again here.
fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (h - lo as f64)
}

#[test]
fn summaries_equal_a_brute_force_computation() {
    let input = fixture(0.05, 0.3);
    let got = sweep(&input).unwrap();
    let ids: Vec<String> = input.sites.iter().map(|s| s.id.clone()).collect();
    for (size_index, &k) in input.sizes.iter().enumerate() {
        // Every k-subset by bit mask, each fitted by the method itself and scored by the
        // crate's evaluation at the seatings of the other sites.
        struct Fit {
            sites: Vec<String>,
            errors: Vec<(String, f64)>,
        }
        let mut fits = Vec::new();
        for mask in 0u32..(1 << ids.len()) {
            if mask.count_ones() as usize != k {
                continue;
            }
            let subset: Vec<String> = ids.iter().enumerate().filter(|(i, _)| mask & (1 << i) != 0).map(|(_, id)| id.clone()).collect();
            let seatings = TrainingSeating::collect(&subset, &input.sites, &input.training).unwrap();
            let fit = LeastSquares::fit(&seatings).unwrap();
            let held_out: Vec<Seating> = input.scored.iter().filter(|s| !subset.iter().any(|id| *id == s.site)).cloned().collect();
            let errors = evaluate("x", &fit, &input.sites, &held_out).unwrap().into_iter().map(|e| (e.site.to_string(), e.e_mm)).collect();
            fits.push(Fit { sites: subset, errors });
        }
        let mean = |errors: &[(String, f64)], keep: &dyn Fn(&str) -> bool| {
            let kept: Vec<f64> = errors.iter().filter(|e| keep(&e.0)).map(|e| e.1).collect();
            kept.iter().sum::<f64>() / kept.len() as f64
        };
        let means: Vec<f64> = fits.iter().map(|f| mean(&f.errors, &|_| true)).collect();
        let summary = &got.summary.sizes[size_index];
        assert_eq!(summary.size, k);
        assert_eq!(summary.subsets, fits.len());
        assert!(!summary.sampled);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b.abs().max(1.0);
        assert!(close(summary.median_mm.unwrap(), percentile(&means, 0.5)));
        assert!(close(summary.p05_mm.unwrap(), percentile(&means, 0.05)));
        assert!(close(summary.p95_mm.unwrap(), percentile(&means, 0.95)));
        let best = (0..fits.len()).min_by(|&a, &b| means[a].total_cmp(&means[b])).unwrap();
        let best_summary = summary.best.as_ref().unwrap();
        assert_eq!(best_summary.sites, fits[best].sites);
        assert!(close(best_summary.mean_mm, means[best]));
        // Nested leave-one-site-out: per site s, the best fit without s judged at its
        // other held-out sites, scored at s.
        let mut at_s = Vec::new();
        for s in &ids {
            let without: Vec<&Fit> = fits.iter().filter(|f| !f.sites.contains(s) && f.errors.iter().any(|e| &e.0 != s)).collect();
            if let Some(chosen) = without.iter().min_by(|a, b| mean(&a.errors, &|x| x != s).total_cmp(&mean(&b.errors, &|x| x != s))) {
                at_s.push(mean(&chosen.errors, &|x| x == s));
            }
        }
        if at_s.is_empty() {
            // Size 5 of 6: the one subset without s is scored at s alone.
            assert_eq!(best_summary.honest_mean_mm, None);
        } else {
            let honest = at_s.iter().sum::<f64>() / at_s.len() as f64;
            assert!(close(best_summary.honest_mean_mm.unwrap(), honest), "size {k}: {} vs {honest}", best_summary.honest_mean_mm.unwrap());
            assert!(best_summary.honest_mean_mm.unwrap() >= best_summary.mean_mm, "choosing on the same data is optimistic");
        }
        // Each row's mean and the rows' order: lexicographic in pool order, as the bit masks
        // are not, so compare as sets of (sites, mean).
        let mut rows: Vec<(String, f64)> =
            (0..got.rows.len()).filter(|&i| got.rows.size[i] as usize == k).map(|i| (got.rows.sites[i].clone(), got.rows.mean_mm[i])).collect();
        let mut brute: Vec<(String, f64)> = fits.iter().zip(&means).map(|(f, m)| (f.sites.join(" "), *m)).collect();
        rows.sort_by(|a, b| a.0.cmp(&b.0));
        brute.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(rows.len(), brute.len());
        for (r, b) in rows.iter().zip(&brute) {
            assert_eq!(r.0, b.0);
            assert!(close(r.1, b.1));
        }
    }
    let knee = got.summary.knee.as_ref().unwrap();
    let last = got.summary.sizes.last().unwrap().median_mm.unwrap();
    let first_within = got.summary.sizes.iter().find(|s| (s.median_mm.unwrap() - last).abs() <= 0.05 * last).unwrap();
    assert_eq!(knee.size, first_within.size);
}

#[test]
fn three_point_sweeps_fit_all_six_orders_of_each_triple() {
    let mut input = fixture(0.05, 0.3);
    input.method = SweepMethod::ThreePoint;
    input.sizes = vec![3];
    let got = sweep(&input).unwrap();
    assert_eq!(got.summary.sizes[0].subsets, 20 * 6);
    assert_eq!(&got.rows.sites[..6], ["S0 S1 S2", "S0 S2 S1", "S1 S0 S2", "S1 S2 S0", "S2 S0 S1", "S2 S1 S0"]);
    let effect = got.summary.order_effect.as_ref().unwrap();
    assert_eq!(effect.sets, 20, "no three of the six sites are collinear");
    let first: Vec<f64> = got.rows.mean_mm[..6].to_vec();
    let ratio = first.iter().copied().fold(f64::MIN, f64::max) / first.iter().copied().fold(f64::MAX, f64::min);
    assert!(effect.max_ratio >= ratio && effect.median_ratio >= 1.0);
    assert_eq!(effect.rules.len(), 6);
    // The shares of "best" over the six rules add up to one triple each.
    let total: f64 = effect.rules.iter().map(|r| r.best_fraction).sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
}

#[test]
fn a_sampled_size_is_recorded_and_reproducible() {
    let mut input = fixture(0.05, 0.3);
    input.max_subsets = 7;
    let a = sweep(&input).unwrap();
    let b = sweep(&input).unwrap();
    assert_eq!(a, b);
    let three = &a.summary.sizes[0];
    assert!(three.sampled && three.subsets == 7, "C(6, 3) = 20 > 7");
    let rows: Vec<&String> = (0..a.rows.len()).filter(|&i| a.rows.size[i] == 3).map(|i| &a.rows.sites[i]).collect();
    let mut unique = rows.clone();
    unique.dedup();
    assert_eq!(unique.len(), 7);
    assert!(!a.summary.sizes[2].sampled, "C(6, 5) = 6 <= 7");
}

/// A seventh site 1.5 mm off the line through S0 and S1 makes the least-squares triple
/// (S0, S1, S6) ill-conditioned (smallest altitude below 10 mm): its row stays, marked,
/// and it is in none of the statistics; the three-point sweep cannot fit it at all.
#[test]
fn an_ill_conditioned_triple_is_a_row_but_not_a_result() {
    let mut input = fixture(0.05, 0.3);
    let off = Site { id: "S6".into(), position: Vector3::new(300.0, 1.5, 0.0) };
    let truth = rigid_from_parts(&rotation_from_euler_zyx(0.4, -0.1, 2.0), &Vector3::new(350.0, -700.0, 20.0));
    let to_r = rigid_inverse(&truth);
    for (phase, reps) in [("registration", 2u32), ("verification", 3)] {
        for rep in 1..=reps {
            let s = Seating { robot: 0, phase: phase.into(), site: "S6".into(), rep, position: apply(&to_r, &off.position), orientation: None };
            if phase == "registration" { input.training.push(s) } else { input.scored.push(s) }
        }
    }
    input.pool.push(off.clone());
    input.sites.push(off);
    input.sizes = vec![3, 4];
    let got = sweep(&input).unwrap();
    let row = (0..got.rows.len()).find(|&i| got.rows.sites[i] == "S0 S1 S6").unwrap();
    assert!(got.rows.ill_conditioned[row]);
    let ill: Vec<&String> = (0..got.rows.len()).filter(|&i| got.rows.ill_conditioned[i]).map(|i| &got.rows.sites[i]).collect();
    assert_eq!(ill, [&got.rows.sites[row]], "only that triple: every 4-set with S0, S1, S6 has a fourth site far off the line");
    let three = &got.summary.sizes[0];
    assert_eq!((three.subsets, three.degenerate, three.ill_conditioned), (35, 0, 1));
    assert_eq!(three.spearman_diagonal.patterns, 34);
    for p in [&three.best, &three.worst] {
        assert_ne!(p.as_ref().unwrap().sites, ["S0", "S1", "S6"]);
    }
    let used: Vec<f64> = (0..got.rows.len()).filter(|&i| got.rows.size[i] == 3 && i != row).map(|i| got.rows.mean_mm[i]).collect();
    assert!((three.median_mm.unwrap() - percentile(&used, 0.5)).abs() < 1e-12);
    assert_eq!(got.summary.min_altitude_mm, crate::registration::DEFAULT_MIN_ALTITUDE_MM);
    // The CSV carries the column.
    let (csv, _) = frame::sweep_files(&got.rows).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",ill_conditioned"));
    assert_eq!(csv.lines().filter(|l| l.ends_with(",true")).count(), 1);
    // Three-point: the triple is refused by the method's own guard (degenerate), not fitted.
    input.method = SweepMethod::ThreePoint;
    input.sizes = vec![3];
    let tp = sweep(&input).unwrap();
    assert_eq!((tp.summary.sizes[0].degenerate, tp.summary.sizes[0].ill_conditioned), (6, 0));
}

/// A three-point sweep's rho is over triples, each the mean of its orders' held-out
/// means, and its bootstrap is the same whatever the thread count.
#[test]
fn the_rank_correlation_is_per_triple_and_deterministic() {
    let mut input = fixture(0.05, 0.3);
    input.method = SweepMethod::ThreePoint;
    input.sizes = vec![3];
    let got = sweep(&input).unwrap();
    let rank = &got.summary.sizes[0].spearman_diagonal;
    assert_eq!(rank.patterns, 20);
    let (diagonals, means): (Vec<f64>, Vec<f64>) =
        got.rows.mean_mm.chunks(6).zip(got.rows.diagonal_mm.chunks(6)).map(|(m, d)| (d[0], m.iter().sum::<f64>() / 6.0)).unzip();
    let direct = crate::stats::spearman(&diagonals, &means).unwrap().r.unwrap();
    assert!((rank.rho.unwrap() - direct).abs() < 1e-12, "{:?} against {direct}", rank.rho);
    let ci = rank.ci.unwrap();
    assert!(ci[0] <= ci[1] && rank.p_holm == rank.p_bootstrap, "one size: Holm over one");
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| sweep(&input).unwrap());
    assert_eq!(one, got);
    // A member (no row details) keeps each size's spread and patterns, not the readings
    // over patterns.
    input.row_details = false;
    let member = sweep(&input).unwrap();
    assert_eq!(member.summary.sizes[0].spearman_diagonal, SpearmanSummary::default());
    assert_eq!(member.summary.sizes[0].median_mm, got.summary.sizes[0].median_mm);
    assert_eq!(member.summary.sizes[0].best.as_ref().map(|b| (&b.sites, b.mean_mm)), got.summary.sizes[0].best.as_ref().map(|b| (&b.sites, b.mean_mm)));
    assert_eq!(member.summary.sizes[0].best.as_ref().and_then(|b| b.honest_mean_mm), None);
    assert_eq!(member.summary.order_effect, got.summary.order_effect);
    assert_eq!(member.rows.mean_mm, got.rows.mean_mm);
}

/// The committed crpi-ur5 least-squares sweep: P03, P06 and P08 lie 1.531 mm from a line
/// in N and 1.476 mm in R (the combinatorial fit's skipped triple), so that triple is a marked row and no longer its
/// size's worst pattern, and every count of the JSON is the CSV's.
#[test]
fn the_committed_crpi_ur5_sweep_leaves_out_the_nearly_collinear_triple() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let sites = std::fs::read_to_string(root.join("raw-data/crpi-ur5/sites.csv")).unwrap();
    let at = |id: &str| {
        let line = sites.lines().find(|l| l.starts_with(&format!("{id},"))).unwrap();
        let v: Vec<f64> = line.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
        Vector3::new(v[0], v[1], v[2])
    };
    let altitude = crate::geometry::smallest_altitude(&at("P03"), &at("P06"), &at("P08"));
    assert!(altitude < 10.0 && (altitude - 1.531).abs() < 5e-4, "{altitude}");
    let summary: SweepSummary = serde_json::from_str(&std::fs::read_to_string(root.join("reports/crpi-ur5/tables/sweep-ls-size.json")).unwrap()).unwrap();
    assert_eq!(summary.min_altitude_mm, 10.0);
    let three = &summary.sizes[0];
    assert_eq!(three.size, 3);
    assert!(three.ill_conditioned >= 1);
    for p in [&three.best, &three.worst] {
        let mut sites = p.as_ref().unwrap().sites.clone();
        sites.sort();
        assert_ne!(sites, ["P03", "P06", "P08"]);
    }
    let csv = std::fs::read_to_string(root.join("reports/crpi-ur5/tables/sweep-ls-size.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (size, sites, ill) = (column("size"), column("sites"), column("ill_conditioned"));
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let triple = rows.iter().find(|r| r[sites] == "P03 P06 P08").expect("the triple's row is kept");
    assert_eq!(triple[ill], "true");
    for z in &summary.sizes {
        let marked = rows.iter().filter(|r| r[size] == z.size.to_string() && r[ill] == "true").count();
        assert_eq!(marked, z.ill_conditioned, "size {}", z.size);
    }
}
