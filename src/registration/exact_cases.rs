//! Exact cases across all methods: for many random proper rigid transforms (any rotation,
//! translation up to 2 m) and noise-free seatings on the tase2018 layout, every method
//! reproduces every site to 1e-9 mm.

use super::fixture::{ids, random_rigid, seatings, tase2018_sites, training};
use super::*;
use crate::random::Stream;

const SEEDS: u64 = 60;
const TOLERANCE_MM: f64 = 1e-9;

fn worst_error(registration: &dyn Registration, sites: &[crate::data::model::Site], scored: &[crate::data::model::Seating]) -> f64 {
    evaluate("exact", registration, sites, scored).unwrap().iter().map(|row| row.e_mm).fold(0.0, f64::max)
}

#[test]
fn every_method_is_exact_on_noise_free_seatings() {
    let sites = tase2018_sites();
    let small = ids(&["S01", "S02", "S05"]);
    let large = ids(&["S01", "S04", "S13"]);
    let five = ids(&["S01", "S04", "S13", "S16", "S10"]);
    let corners = ids(&["S01", "S04", "S13", "S16"]);
    let everything: Vec<String> = sites.iter().map(|s| s.id.clone()).collect();
    for seed in 0..SEEDS {
        let mut stream = Stream::for_node(seed, "exact-cases");
        let truth = random_rigid(&mut stream, 2000.0);
        let all = seatings(&sites, &truth, "registration", 5, 0.0, &mut stream);
        let check = |name: &str, registration: &dyn Registration| {
            let worst = worst_error(registration, &sites, &all);
            assert!(worst < TOLERANCE_MM, "seed {seed}: {name} worst error {worst:e} mm");
        };

        for list in [&small, &large] {
            let (_, points) = training(list, &sites, &all);
            check("three-point", &ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).unwrap());
        }
        let (five_seatings, five_points) = training(&five, &sites, &all);
        for rotation_mean in [RotationMean::Elementwise, RotationMean::Chordal] {
            let parameters = CombinatorialParameters { rotation_mean, ..Default::default() };
            check("combinatorial", &Combinatorial::fit(&five_points, &parameters).unwrap());
        }
        let (all_seatings, _) = training(&everything, &sites, &all);
        check("least-squares", &LeastSquares::fit(&all_seatings).unwrap());
        let (_, corner_points) = training(&corners, &sites, &all);
        let mut cluster_stream = Stream::for_node(seed, "clustering");
        check("clustering", &Clustering::fit(&corner_points, &ClusteringParameters::with_k(2), &mut cluster_stream).unwrap());

        // Annealing from the exact base: no proposal can beat the optimum, so the best state
        // is the start (Θ = 0 exactly) and the result is the base itself. 2 000 proposals
        // per seed keep the debug-build test short; 120 000 proposals are tried in all.
        let base = Combinatorial::fit(&five_points, &CombinatorialParameters::default()).unwrap().matrix().unwrap();
        let mut anneal_stream = Stream::for_node(seed, "sa-large-5pt");
        let annealed = Annealing::fit(&base, &five_seatings, &AnnealingParameters { iterations: 2_000, ..Default::default() }, &mut anneal_stream).unwrap();
        let theta = &annealed.details().theta;
        assert_eq!([theta.x_mm, theta.y_mm, theta.z_mm, theta.alpha_rad, theta.beta_rad, theta.gamma_rad], [0.0; 6], "seed {seed}");
        assert_eq!(annealed.matrix().unwrap(), base);
        check("annealing", &annealed);
    }
}

/// Every method's description reads back equal from its JSON and, restored, maps every
/// seating bit for bit as the fit itself.
#[test]
fn descriptions_round_trip_through_json() {
    let sites = tase2018_sites();
    let mut stream = Stream::for_node(5, "describe");
    let truth = random_rigid(&mut stream, 1000.0);
    let all = seatings(&sites, &truth, "registration", 2, 0.05, &mut stream);
    let everything: Vec<String> = sites.iter().map(|s| s.id.clone()).collect();
    let (_, small_points) = training(&ids(&["S01", "S02", "S05"]), &sites, &all);
    let (_, corner_points) = training(&ids(&["S01", "S04", "S13", "S16"]), &sites, &all);
    let (five_seatings, five_points) = training(&ids(&["S01", "S04", "S13", "S16", "S10"]), &sites, &all);
    let (all_seatings, _) = training(&everything, &sites, &all);
    let combinatorial = Combinatorial::fit(&five_points, &CombinatorialParameters::default()).unwrap();
    let base = combinatorial.matrix().unwrap();
    let fits: Vec<(&str, Box<dyn Registration>)> = vec![
        ("three-point", Box::new(ThreePoint::fit(&small_points, DEFAULT_MIN_ALTITUDE_MM).unwrap())),
        ("clustering", Box::new(Clustering::fit(&corner_points, &ClusteringParameters::with_k(2), &mut stream).unwrap())),
        ("annealing", Box::new(Annealing::fit(&base, &five_seatings, &AnnealingParameters { iterations: 500, ..Default::default() }, &mut stream).unwrap())),
        ("least-squares", Box::new(LeastSquares::fit(&all_seatings).unwrap())),
        ("residual-field", Box::new(corrected::Corrected::fit("large-5pt", &base, &five_points).unwrap())),
        ("combinatorial", Box::new(combinatorial)),
    ];
    for (method, fit) in &fits {
        let fitted = fit.describe().with_id(method);
        let json = serde_json::to_value(&fitted).unwrap();
        assert_eq!((json["id"].as_str(), json["method"].as_str()), (Some(*method), Some(*method)));
        assert_eq!(fitted.method().as_str(), *method);
        let back: Fitted = serde_json::from_value(json.clone()).unwrap();
        assert_eq!(back, fitted);
        let restored = restored::Restored::new(&back).unwrap();
        assert_eq!(restored.matrix(), fit.matrix(), "{method}");
        assert_eq!(json.get("matrix").is_some(), fit.matrix().is_some(), "{method}");
        for seating in &all {
            let target = sites.iter().find(|s| s.id == seating.site).unwrap().position;
            assert_eq!(restored.map(&seating.position, &target), fit.map(&seating.position, &target), "{method}");
        }
        match fitted.method() {
            Method::Clustering => {
                let kernel = &json["kernels"][0];
                assert_eq!(kernel["members"], serde_json::json!(["S01", "S13"]));
                assert_eq!(kernel["matrix"].as_array().map(Vec::len), Some(4));
                assert_eq!(kernel["center_n"], serde_json::json!([0.0, 262.5, 0.0]));
            }
            Method::Combinatorial => {
                assert_eq!(json["combinatorial"]["triples_used"], 10);
                assert_eq!(json["combinatorial"]["rotation_mean"], "elementwise");
            }
            Method::Annealing => assert_eq!(json["annealing"]["iterations"], 500),
            Method::LeastSquares => assert_eq!(json["least_squares"]["seatings"], 32),
            Method::ResidualField => assert_eq!(json["residual_field"]["base"], "large-5pt"),
            Method::ThreePoint => assert_eq!(json["sites"], serde_json::json!(["S01", "S02", "S05"])),
        }
    }
}
