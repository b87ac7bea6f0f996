//! Testbed simulator timings: the tase2018 seatings (115 numerical inverses), a single
//! numerical inverse, and the peg trials, with a seatings series showing linear cost.

mod timing;

use std::path::Path;

use nalgebra::Vector3;
use regpipe::simulate::{self, SiteError, Testbed};

fn main() {
    let testbed = Testbed::load(Path::new("experiments/tase2018-testbed.toml")).expect("the tase2018 testbed loads");
    timing::bench("simulate tase2018 seatings (115)", 5, 21, || simulate::simulate_seatings(&testbed).expect("seatings"));

    for reps in [5, 10, 20] {
        let mut scaled = testbed.clone();
        for phase in &mut scaled.phases {
            phase.reps = reps;
        }
        let count = scaled.phases.iter().map(|p| p.sites.len() as u32 * reps).sum::<u32>();
        timing::bench(&format!("simulate seatings series: {count} seatings"), 3, 11, || simulate::simulate_seatings(&scaled).expect("seatings"));
    }

    let simulated = simulate::simulate_seatings(&testbed).expect("seatings");
    let arm = &simulated.arms[0];
    let tip = Vector3::new(500.0, -150.0, 0.0);
    let start = arm.nominal.solve_vertical(&tip, tip.y.atan2(tip.x)).expect("reachable");
    timing::bench("ur5 analytic inverse", 10_000, 21, || arm.nominal.solve_vertical(&tip, 0.3));
    let inverse = timing::bench("true-arm numerical inverse", 1_000, 21, || arm.actual.solve_numeric(&tip, &-Vector3::z(), start));
    println!("{:<44} {:.0} per second", "true-arm numerical inverse rate", inverse.per_second());

    let variants = ["large-3pt", "small-3pt", "sa-large-3pt", "sa-small-3pt", "large-5pt", "clustering", "sa-large-5pt"];
    let errors: Vec<SiteError> = variants
        .iter()
        .enumerate()
        .flat_map(|(v, variant)| {
            testbed.sites.iter().map(move |site| SiteError {
                variant: (*variant).into(),
                site: site.id.as_str().into(),
                error_n: Vector3::new(0.1 * v as f64, site.position.y / 800.0, 0.0),
            })
        })
        .collect();
    timing::bench("peg trials tase2018 (1120, matched counts)", 5, 21, || simulate::peg_trials(&testbed, &errors).expect("trials"));
}
