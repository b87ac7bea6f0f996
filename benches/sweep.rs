//! Sweeps over training sites (`docs/outputs.md`): first as the study runs them (at most
//! 500 subsets a size), their fits alone and with the site-block bootstrap of each size's
//! rank correlation (2000 resamples a size), then every least-squares subset of
//! tase2018's 16 verification sites (sizes 3-15, 65 398 fits, each scored at every
//! held-out seating) and all 3 360 ordered triples, with the per-fit cost.

mod timing;

use std::hint::black_box;
use std::path::Path;

use regpipe::experiment::load_plan;
use regpipe::study::graph::sweep_input;
use regpipe::tables::sweep::{SweepInput, sweep};

fn main() {
    println!("sweeps on tase2018 (median wall time, all cores)");
    let plan = load_plan(&Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/tase2018.toml")).expect("experiments/tase2018.toml resolves");
    for sweep_plan in &plan.sweeps {
        let input = sweep_input(&plan, sweep_plan);
        let fits_only = SweepInput { resamples: 0, ..input.clone() };
        let fits = timing::bench(&format!("{} as studied: fits", sweep_plan.id), 1, 11, || sweep(black_box(&fits_only)));
        let all = timing::bench(&format!("{} as studied: with {} resamples", sweep_plan.id, input.resamples), 1, 11, || sweep(black_box(&input)));
        let replicates: usize =
            sweep(&input).expect("the sweep runs").summary.sizes.iter().filter(|s| s.spearman_diagonal.rho.is_some()).count() * input.resamples;
        println!("  -> bootstrap {:.2} µs a resample", (all.median.as_secs_f64() - fits.median.as_secs_f64()) * 1e6 / replicates.max(1) as f64);
    }
    for (id, samples) in [("ls-size", 5), ("three-point-order", 11)] {
        let sweep_plan = plan.sweeps.iter().find(|s| s.id == id).expect("tase2018 has the sweep");
        // Every subset, not the experiment's sample; the fits alone.
        let mut input = sweep_input(&plan, sweep_plan);
        input.max_subsets = u32::MAX as usize;
        input.resamples = 0;
        let result = sweep(&input).expect("the sweep runs");
        let fits: usize = result.summary.sizes.iter().map(|s| s.subsets).sum();
        let measured = timing::bench(&format!("{id}: {fits} fits"), 1, samples, || sweep(black_box(&input)));
        println!("  -> {:.2} µs a fit", measured.median.as_secs_f64() * 1e6 / fits as f64);
    }
}
