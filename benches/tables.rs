//! Tables I-III and Section V for the paper's shape: 7 variants x 80 errors, 160-trial
//! peg counts. Budget: under 5 ms. A second series doubles the errors per variant to
//! show how the cost grows. Last, reading the committed 1000-member ensemble's
//! `members.csv` (what a study with ensemble readings does before any node starts).

mod timing;

use regpipe::random::Stream;
use regpipe::registration::ScoredSeating;
use regpipe::tables::{PegCounts, VariantErrors, section5, table1, table2, table3};

const IDS: [&str; 7] = ["small-3pt", "large-3pt", "large-5pt", "sa-small-3pt", "sa-large-3pt", "sa-large-5pt", "clustering"];
const SUCCESSES: [usize; 7] = [105, 79, 150, 149, 139, 160, 160];

/// Each variant's scored seatings (only the error and the distance matter here).
fn scored(errors_per_variant: usize) -> Vec<Vec<ScoredSeating>> {
    IDS.iter()
        .enumerate()
        .map(|(i, id)| {
            let mut stream = Stream::for_node(2018, &format!("bench-tables-{id}"));
            let scale = 1.0 - 0.08 * i as f64;
            let distances: Vec<f64> = (0..errors_per_variant).map(|_| 400.0 * stream.uniform()).collect();
            distances
                .iter()
                .map(|&d| ScoredSeating {
                    variant: (*id).into(),
                    site: Default::default(),
                    rep: 1,
                    phase: Default::default(),
                    e_mm: (scale * (0.3 + 0.001 * d) + 0.1 * stream.normal()).abs(),
                    distance_mm: d,
                    mapped_mm: [0.0; 3],
                    truth_mm: [d, 0.0, 0.0],
                })
                .collect()
        })
        .collect()
}

fn main() {
    let order: Vec<String> = IDS.iter().map(|s| s.to_string()).collect();
    let pegs: Vec<PegCounts> = IDS.iter().zip(SUCCESSES).map(|(id, m)| PegCounts { variant: id.to_string(), trials: 160, successes: m }).collect();
    for n in [80, 160, 320] {
        let seatings = scored(n);
        let v: Vec<VariantErrors> = IDS.iter().zip(&seatings).map(|(id, rows)| VariantErrors::new(id, id, rows)).collect();
        timing::bench(&format!("tables I-III + V, 7 variants x {n} errors"), 20, 31, || {
            let t1 = table1(&v, 0.95).map(|t| t.rows.len());
            let t2 = table2(&v, &order, 0.95).map(|t| t.rows.len());
            let t3 = table3(&v, &pegs, 0.95);
            let s5 = t3.as_ref().ok().map(section5);
            (t1.is_ok(), t2.is_ok(), s5.is_some())
        });
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/tase2018-ensemble/members.csv");
    if let Ok(bytes) = std::fs::read(&path) {
        timing::bench(&format!("members.csv of 1000 members ({} kB), the means", bytes.len() / 1000), 5, 31, || {
            regpipe::tables::ensemble_summary::parse_member_means(&bytes, &path).map(|v| v.len())
        });
    }
}
