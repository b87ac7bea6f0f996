//! Kernels of the registration engine (`docs/outputs.md`): three-point fits per second,
//! combinatorial averaging over M sites, one 20 000-step annealing, clustering, and the
//! robot-to-robot links of `experiments/crpi-register.toml`.

mod timing;

use std::hint::black_box;

use nalgebra::{Matrix4, Vector3};
use regpipe::geometry::{apply, rigid_from_parts, rigid_inverse, rotation_from_euler_zyx, three_point_transform};
use regpipe::random::Stream;
use regpipe::registration::{
    Annealing, AnnealingParameters, Clustering, ClusteringParameters, Combinatorial, CombinatorialParameters, DEFAULT_MIN_ALTITUDE_MM, Registration,
    ThreePoint, TrainingPoint, TrainingSeating, mean_per_site,
};

fn truth() -> Matrix4<f64> {
    rigid_from_parts(&rotation_from_euler_zyx(0.002, -0.001, 1.58), &Vector3::new(375.0, -790.0, 8.0))
}

fn noise(stream: &mut Stream, sd: f64) -> Vector3<f64> {
    Vector3::new(stream.normal(), stream.normal(), stream.normal()) * sd
}

/// `m` sites scattered over a 1000 x 700 mm plate, R readings with 0.1 mm noise.
fn random_points(m: usize, seed: u64) -> Vec<TrainingPoint> {
    let mut stream = Stream::for_node(seed, "bench-points");
    let to_r = rigid_inverse(&truth());
    (0..m)
        .map(|i| {
            let n = Vector3::new(stream.uniform() * 1000.0, stream.uniform() * 700.0, 0.0);
            TrainingPoint { site: format!("P{i:03}"), n, r: apply(&to_r, &n) + noise(&mut stream, 0.1) }
        })
        .collect()
}

/// `reps` seatings at each of the tase2018 Large 5-point sites.
fn large_five_seatings(reps: usize) -> Vec<TrainingSeating> {
    let mut stream = Stream::for_node(2018, "bench-seatings");
    let to_r = rigid_inverse(&truth());
    let sites = [("S01", 0.0, 0.0), ("S04", 750.0, 0.0), ("S13", 0.0, 525.0), ("S16", 750.0, 525.0), ("S10", 300.0, 400.0)];
    let mut out = Vec::new();
    for &(id, x, y) in &sites {
        let n = Vector3::new(x, y, 0.0);
        for _ in 0..reps {
            out.push(TrainingSeating { site: id.into(), n, r: apply(&to_r, &n) + noise(&mut stream, 0.1) });
        }
    }
    out
}

/// `cargo bench --bench registration -- annealing` runs only the sections whose name
/// contains the word (cargo itself passes `--bench`).
fn selected(section: &str) -> bool {
    std::env::args().skip(1).filter(|a| !a.starts_with("--")).all(|filter| section.contains(filter.as_str()))
}

fn main() {
    println!("registration kernels (median time per call)");
    if selected("three-point") {
        three_point();
    }
    if selected("combinatorial") {
        combinatorial();
    }
    if selected("annealing") {
        annealing();
    }
    if selected("clustering") {
        clustering();
    }
    if selected("links") {
        links();
    }
}

/// Every `[[link]]` of `experiments/crpi-register.toml` (three robots, six links, each
/// scored in sample and with each of five sites left out): what the links add to a study.
fn links() {
    use regpipe::study::artifact::Artifact;
    use regpipe::study::graph;
    let plan = regpipe::experiment::load_plan(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/crpi-register.toml")).unwrap();
    let fits: Vec<(String, Artifact)> = graph::fit_nodes(&plan)
        .iter()
        .filter_map(|n| match &n.input {
            graph::NodeInput::Register(r) => Some((n.id.clone(), regpipe::study::fit::register(r, None).unwrap())),
            _ => None,
        })
        .collect();
    let inputs: Vec<(graph::LinkInput, [&Artifact; 2])> = plan
        .links
        .iter()
        .map(|l| {
            let fit = |v: &str| &fits.iter().find(|(id, _)| *id == graph::register_id(v)).unwrap().1;
            (graph::link_input(&plan, l).unwrap(), [fit(&l.from), fit(&l.to)])
        })
        .collect();
    let all = timing::bench(&format!("{} links of crpi-register, with their left-out refits", inputs.len()), 20, 15, || {
        inputs.iter().map(|(input, deps)| regpipe::study::links::link(black_box(input), deps).unwrap()).collect::<Vec<_>>()
    });
    println!("  -> {:.2} ms for every link of the experiment (target < 5 ms)", all.median.as_secs_f64() * 1e3);
}

fn three_point() {
    let points = random_points(3, 1);
    let (n, r) = ([&points[0].n, &points[1].n, &points[2].n], [&points[0].r, &points[1].r, &points[2].r]);
    let operator = timing::bench("three-point operator H (eq. 1)", 1_000_000, 15, || three_point_transform(black_box(n), black_box(r)));
    println!("  -> {:.1} million three-point transforms per second (target >= 5)", operator.per_second() / 1e6);
    let fit = timing::bench("ThreePoint::fit (checks, site names)", 200_000, 15, || ThreePoint::fit(black_box(&points), DEFAULT_MIN_ALTITUDE_MM));
    println!("  -> {:.1} million fits per second", fit.per_second() / 1e6);
}

fn combinatorial() {
    let parameters = CombinatorialParameters::default();
    for m in [5usize, 20, 50, 100] {
        let points = random_points(m, m as u64);
        let triples = m * (m - 1) * (m - 2) / 6;
        let batch = (200_000 / triples).max(1) as u32;
        let measured = timing::bench(&format!("combinatorial M = {m} ({triples} triples)"), batch, 11, || Combinatorial::fit(black_box(&points), &parameters));
        println!("  -> {:.1} ns per triple{}", measured.median.as_secs_f64() * 1e9 / triples as f64, if m == 100 { " (target < 50 ms)" } else { "" });
    }
}

fn annealing() {
    let parameters = CombinatorialParameters::default();
    let annealing = AnnealingParameters::default();
    // From the three-point base of S01, S04, S13 (a rotation, so E takes the rigid form).
    let seatings = large_five_seatings(5);
    let three: Vec<TrainingSeating> = seatings.iter().filter(|s| ["S01", "S04", "S13"].contains(&s.site.as_str())).cloned().collect();
    let base = mean_per_site(&["S01".to_string(), "S04".to_string(), "S13".to_string()], &three)
        .ok()
        .and_then(|points| ThreePoint::fit(&points, DEFAULT_MIN_ALTITUDE_MM).ok())
        .and_then(|fit| fit.matrix())
        .unwrap_or_else(truth);
    let m = timing::bench("annealing 20000 steps, three-point base", 5, 11, || {
        Annealing::fit(black_box(&base), black_box(&three), &annealing, &mut Stream::for_node(2018, "sa-large-3pt"))
    });
    println!("{:<44} {:>8.1} ns a step", "", m.median.as_secs_f64() * 1e9 / annealing.iterations as f64);
    // From the Large 5-point combinatorial base of the same seatings (eq. (6), not a
    // rotation: the general form), as in the tase2018 study; the series shows the cost
    // grows with the steps, not the seatings.
    for (reps, iterations) in [(5usize, 20_000u64), (10, 20_000), (5, 10_000), (5, 40_000)] {
        let seatings = large_five_seatings(reps);
        let site_ids: Vec<String> = ["S01", "S04", "S13", "S16", "S10"].iter().map(|s| s.to_string()).collect();
        let base = mean_per_site(&site_ids, &seatings)
            .ok()
            .and_then(|points| Combinatorial::fit(&points, &parameters).ok())
            .and_then(|fit| fit.matrix())
            .unwrap_or_else(truth);
        let parameters = AnnealingParameters { iterations, ..annealing.clone() };
        let m = timing::bench(&format!("annealing {iterations} steps, {} seatings", seatings.len()), 5, 11, || {
            let mut stream = Stream::for_node(2018, "sa-large-5pt");
            Annealing::fit(black_box(&base), black_box(&seatings), &parameters, &mut stream)
        });
        println!("{:<44} {:>8.1} ns a step", "", m.median.as_secs_f64() * 1e9 / iterations as f64);
    }
}

fn clustering() {
    let corners: Vec<TrainingPoint> = [(0.0, 0.0), (750.0, 0.0), (0.0, 525.0), (750.0, 525.0)]
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            let n = Vector3::new(x, y, 0.0);
            TrainingPoint { site: format!("C{i}"), n, r: apply(&rigid_inverse(&truth()), &n) }
        })
        .collect();
    let clustering = ClusteringParameters::with_k(2);
    timing::bench("clustering k = 2, 4 sites", 20_000, 11, || Clustering::fit(black_box(&corners), &clustering, &mut Stream::for_node(2018, "clustering")));
    for m in [50usize, 100] {
        let many = random_points(m, 7);
        timing::bench(&format!("clustering k = 2, {m} sites"), 20, 11, || {
            Clustering::fit(black_box(&many), &clustering, &mut Stream::for_node(2018, "clustering"))
        });
    }
}
