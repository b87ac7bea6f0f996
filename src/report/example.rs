//! A hand-made, plausible report model shaped like the paper's study: 16 sites, seven
//! variants, all three tables and the paper's numbers beside them. Used by tests and to
//! look at the report without running the pipeline.

use super::model::*;
use crate::random::Stream;

const SITE_LAYOUT: [(&str, f64, f64); 16] = [
    ("S01", 0.0, 0.0),
    ("S02", 250.0, 0.0),
    ("S03", 500.0, 0.0),
    ("S04", 750.0, 0.0),
    ("S05", 0.0, 175.0),
    ("S06", 250.0, 175.0),
    ("S07", 500.0, 175.0),
    ("S08", 750.0, 175.0),
    ("S09", 0.0, 350.0),
    ("S10", 300.0, 400.0),
    ("S11", 500.0, 350.0),
    ("S12", 750.0, 350.0),
    ("S13", 0.0, 525.0),
    ("S14", 250.0, 525.0),
    ("S15", 500.0, 525.0),
    ("S16", 750.0, 525.0),
];

/// (id, label, method, base, training sites, error at the origin, error growth per metre, noise sd)
type VariantSketch = (
    &'static str,
    &'static str,
    &'static str,
    Option<&'static str>,
    &'static [&'static str],
    f64,
    f64,
    f64,
);

const VARIANTS: [VariantSketch; 7] = [
    (
        "small-3pt",
        "Small 3-point",
        "three-point",
        None,
        &["S01", "S02", "S05"],
        0.35,
        1.25,
        0.20,
    ),
    (
        "large-3pt",
        "Large 3-point",
        "three-point",
        None,
        &["S01", "S04", "S13"],
        0.35,
        0.62,
        0.22,
    ),
    (
        "large-5pt",
        "Large 5-point",
        "combinatorial",
        None,
        &["S01", "S04", "S13", "S16", "S10"],
        0.36,
        0.05,
        0.17,
    ),
    (
        "sa-small-3pt",
        "SA Small 3-point",
        "annealing",
        Some("small-3pt"),
        &["S01", "S02", "S05"],
        0.30,
        0.55,
        0.22,
    ),
    (
        "sa-large-3pt",
        "SA Large 3-point",
        "annealing",
        Some("large-3pt"),
        &["S01", "S04", "S13"],
        0.25,
        0.32,
        0.16,
    ),
    (
        "sa-large-5pt",
        "SA Large 5-point",
        "annealing",
        Some("large-5pt"),
        &["S01", "S04", "S13", "S16", "S10"],
        0.45,
        -0.04,
        0.14,
    ),
    (
        "clustering",
        "Clustering",
        "clustering",
        None,
        &["S01", "S04", "S13", "S16"],
        0.30,
        0.22,
        0.17,
    ),
];

const REPS: u32 = 5;

impl ReportModel {
    /// A complete model with plausible numbers (the tables carry values near the paper's,
    /// not statistics recomputed from the example errors).
    pub fn example() -> ReportModel {
        let sites: Vec<SiteInfo> = SITE_LAYOUT
            .iter()
            .map(|&(id, x, y)| SiteInfo {
                id: id.to_string(),
                position_n: [x, y, 0.0],
            })
            .collect();
        ReportModel {
            experiment: ExperimentInfo {
                id: "example".to_string(),
                title: "Registration strategies on a simulated UR5 testbed".to_string(),
                seed: 2018,
                confidence: 0.95,
                experiment_file: "experiments/example.toml".to_string(),
                regpipe_version: "0.1.0".to_string(),
            },
            dataset: DatasetInfo {
                source: "simulated".to_string(),
                description: "Seatings simulated by the testbed simulator on the paper's 16-site layout."
                    .to_string(),
                notes: vec![
                    "Peg-in-hole outcomes are reconstructed: success counts equal those the paper's PS implies."
                        .to_string(),
                ],
                generator: Some(GeneratorInfo {
                    command: "regpipe simulate testbeds/tase2018.toml --out raw-data/tase2018".to_string(),
                    input: "testbeds/tase2018.toml".to_string(),
                    seed: 2018,
                }),
                peg_trials_source: Some("reconstructed".to_string()),
                site_count: sites.len(),
                seating_count: sites.len() * 2 * REPS as usize,
                trial_count: 1120,
                setup: Some("UR5 (nominal DH), conical stylus in a 3-D printed collimator, 25 mm hole pitch.".to_string()),
            },
            errors: example_errors(&sites),
            variants: VARIANTS.iter().map(example_variant).collect(),
            sites,
            table1: example_table1(),
            table2: example_table2(),
            table3: Some(example_table3()),
            section5: Some(Section5 {
                r_max_error: Some(-0.79),
                p_max_error: Some(0.034),
                r_mean_error: Some(-0.72),
                p_mean_error: Some(0.068),
                reason: None,
            }),
            published: Some(example_published()),
        }
    }
}

fn example_variant(sketch: &VariantSketch) -> VariantInfo {
    let &(id, label, method, base, training, ..) = sketch;
    let angle: f64 = 0.004 * (id.len() as f64);
    let (s, c) = angle.sin_cos();
    let translation = [790.0 + angle, -120.0 - angle, 5.0];
    let matrix = [
        [c, -s, 0.0, translation[0]],
        [s, c, 0.0, translation[1]],
        [0.0, 0.0, 1.0, translation[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let clustering = method == "clustering";
    let clusters = if clustering {
        vec![
            ClusterKernel {
                center_n: [0.0, 262.5, 0.0],
                members: vec!["S01".into(), "S13".into()],
                matrix,
            },
            ClusterKernel {
                center_n: [750.0, 262.5, 0.0],
                members: vec!["S04".into(), "S16".into()],
                matrix,
            },
        ]
    } else {
        Vec::new()
    };
    let notes = match method {
        "combinatorial" => vec![
            "10 triples, 0 skipped as collinear (min altitude 10 mm)".to_string(),
            "orthogonality defect of the element-wise mean: 2.1e-7".to_string(),
        ],
        "annealing" => vec![
            "cost E: initial 0.412 mm², final 0.097 mm²".to_string(),
            "distance from the least-squares fit: 0.018 mm, 0.04 mrad".to_string(),
        ],
        _ => Vec::new(),
    };
    VariantInfo {
        id: id.to_string(),
        label: label.to_string(),
        method: method.to_string(),
        base: base.map(str::to_string),
        training_sites: training.iter().map(|s| s.to_string()).collect(),
        clusters,
        matrix: (!clustering).then_some(matrix),
        translation_mm: (!clustering).then_some(translation),
        rpy_rad: (!clustering).then_some([0.0, 0.0, angle]),
        notes,
    }
}

fn example_errors(sites: &[SiteInfo]) -> Vec<VariantErrors> {
    VARIANTS
        .iter()
        .map(|&(id, _, _, _, _, offset, growth_per_m, sd)| {
            let mut noise = Stream::for_node(2018, id);
            let rows = sites
                .iter()
                .flat_map(|site| {
                    let [x, y, z] = site.position_n;
                    let distance = (x * x + y * y + z * z).sqrt();
                    (1..=REPS).map(move |rep| (site, distance, rep))
                })
                .map(|(site, distance, rep)| {
                    let e =
                        (offset + growth_per_m * distance / 1000.0 + noise.gaussian(0.0, sd)).abs();
                    ErrorRow {
                        site: site.id.clone(),
                        rep,
                        e_mm: e,
                        distance_mm: distance,
                        mapped_n: None,
                    }
                })
                .collect();
            VariantErrors {
                variant: id.to_string(),
                rows,
            }
        })
        .collect()
}

fn example_table1() -> Vec<Table1Row> {
    let values = [
        (0.861, 1e-12),
        (0.672, 1e-9),
        (0.122, 0.281),
        (0.561, 1e-7),
        (0.498, 2e-6),
        (-0.094, 0.407),
        (0.331, 0.0027),
    ];
    VARIANTS
        .iter()
        .zip(values)
        .map(|(v, (r, p))| Table1Row {
            variant: v.0.to_string(),
            label: v.1.to_string(),
            n: 80,
            r: Some(r),
            p: Some(p),
            significant: p < 0.05,
            reason: None,
        })
        .collect()
}

fn example_table2() -> Vec<Table2Row> {
    // (id, label, mean, variance, ks D, ks p, levene W, levene p, t, t p)
    let rows = [
        (
            "small-3pt",
            "Small 3-point",
            1.012,
            0.197,
            None,
            None,
            None,
            None,
            None,
            None,
        ),
        (
            "large-3pt",
            "Large 3-point",
            0.703,
            0.109,
            Some(0.375),
            Some(2.1e-5),
            Some(9.8),
            Some(0.0021),
            Some(5.01),
            Some(1.6e-6),
        ),
        (
            "sa-small-3pt",
            "SA Small 3-point",
            0.601,
            0.091,
            Some(0.175),
            Some(0.172),
            Some(0.61),
            Some(0.437),
            Some(2.03),
            Some(0.044),
        ),
        (
            "sa-large-3pt",
            "SA Large 3-point",
            0.431,
            0.049,
            Some(0.35),
            Some(1.0e-4),
            Some(7.4),
            Some(0.0072),
            Some(4.12),
            Some(6.4e-5),
        ),
        (
            "clustering",
            "Clustering",
            0.414,
            0.036,
            Some(0.088),
            Some(0.921),
            Some(1.3),
            Some(0.256),
            Some(0.51),
            Some(0.611),
        ),
        (
            "large-5pt",
            "Large 5-point",
            0.386,
            0.030,
            Some(0.188),
            Some(0.117),
            Some(0.42),
            Some(0.518),
            Some(0.93),
            Some(0.354),
        ),
        (
            "sa-large-5pt",
            "SA Large 5-point",
            0.419,
            0.020,
            Some(0.35),
            Some(9.1e-5),
            Some(4.9),
            Some(0.028),
            Some(-1.35),
            Some(0.18),
        ),
    ];
    rows.iter()
        .map(|&(id, label, mean, variance, ks_d, ks_p, w, w_p, t, t_p)| {
            let ks_significant = ks_p.is_some_and(|p| p < 0.05);
            let variance_significant = w_p.is_some_and(|p| p < 0.05);
            Table2Row {
                variant: id.to_string(),
                label: label.to_string(),
                n: 80,
                mean_mm: mean,
                variance_mm2: Some(variance),
                ks_statistic: ks_d,
                ks_p,
                ks_significant,
                levene_statistic: w,
                levene_p: w_p,
                variance_significant,
                t_test: t.map(|_| {
                    if variance_significant {
                        "welch"
                    } else {
                        "student"
                    }
                    .to_string()
                }),
                t_statistic: t,
                t_p,
                mean_significant: t_p.is_some_and(|p| p < 0.05),
                reason: None,
            }
        })
        .collect()
}

fn example_table3() -> Vec<Table3Row> {
    let rows = [
        (
            "large-3pt",
            "Large 3-point",
            79,
            0.703,
            1.52,
            0.42726,
            "0.428",
            None,
            false,
        ),
        (
            "small-3pt",
            "Small 3-point",
            105,
            1.012,
            1.94,
            0.58931,
            "0.590",
            Some(3.1e-4),
            true,
        ),
        (
            "sa-large-3pt",
            "SA Large 3-point",
            139,
            0.431,
            0.97,
            0.81636,
            "0.817",
            Some(1.2e-6),
            true,
        ),
        (
            "sa-small-3pt",
            "SA Small 3-point",
            149,
            0.601,
            1.25,
            0.88854,
            "0.889",
            Some(0.021),
            true,
        ),
        (
            "large-5pt",
            "Large 5-point",
            150,
            0.386,
            0.86,
            0.89609,
            "0.897",
            Some(0.999),
            false,
        ),
        (
            "clustering",
            "Clustering",
            160,
            0.414,
            0.82,
            0.98145,
            "0.982",
            Some(0.0016),
            true,
        ),
        (
            "sa-large-5pt",
            "SA Large 5-point",
            160,
            0.419,
            0.77,
            0.98145,
            "0.982",
            Some(1.0),
            false,
        ),
    ];
    rows.iter()
        .map(
            |&(id, label, successes, mean, max, ps, display, conover_p, significant)| Table3Row {
                variant: id.to_string(),
                label: label.to_string(),
                trials: 160,
                successes,
                mean_mm: mean,
                max_mm: max,
                ps,
                ps_display: display.to_string(),
                conover_p,
                significant,
            },
        )
        .collect()
}

/// The paper's values, transcribed as in `paper/published.toml`.
fn example_published() -> Published {
    let t1 = [
        ("Small 3-point", 0.855, 0.000, true),
        ("Large 3-point", 0.687, 0.000, true),
        ("Large 5-point", 0.141, 0.214, false),
        ("SA Small 3-point", 0.546, 0.000, true),
        ("SA Large 3-point", 0.513, 0.000, true),
        ("SA Large 5-point", -0.109, 0.337, false),
        ("Clustering", 0.316, 0.004, true),
    ];
    let t2 = [
        ("Small 3-point", None, false, 1.006, false, 0.201, false),
        ("Large 3-point", Some(0.000), true, 0.699, true, 0.113, true),
        (
            "SA Small 3-point",
            Some(0.155),
            false,
            0.594,
            false,
            0.087,
            false,
        ),
        (
            "SA Large 3-point",
            Some(0.000),
            true,
            0.435,
            true,
            0.046,
            true,
        ),
        ("Clustering", Some(0.907), false, 0.410, false, 0.035, false),
        (
            "Large 5-point",
            Some(0.106),
            false,
            0.383,
            false,
            0.031,
            false,
        ),
        (
            "SA Large 5-point",
            Some(0.000),
            true,
            0.422,
            false,
            0.019,
            true,
        ),
    ];
    let t3 = [
        ("Large 3-point", 0.699, 1.493, 0.427, false),
        ("Small 3-point", 1.006, 1.911, 0.590, true),
        ("SA Large 3-point", 0.435, 0.987, 0.817, true),
        ("SA Small 3-point", 0.594, 1.271, 0.889, true),
        ("Large 5-point", 0.383, 0.851, 0.897, false),
        ("Clustering", 0.410, 0.813, 0.982, true),
        ("SA Large 5-point", 0.422, 0.758, 0.982, false),
    ];
    Published {
        confidence: 0.95,
        table1: t1
            .iter()
            .map(|&(label, r, p, significant)| PublishedTable1Row {
                label: label.into(),
                r,
                p,
                significant,
            })
            .collect(),
        table2: t2
            .iter()
            .map(
                |&(
                    label,
                    ks_p,
                    ks_significant,
                    mean_mm,
                    mean_significant,
                    variance_mm2,
                    variance_significant,
                )| {
                    PublishedTable2Row {
                        label: label.into(),
                        ks_p,
                        ks_significant,
                        mean_mm,
                        mean_significant,
                        variance_mm2,
                        variance_significant,
                    }
                },
            )
            .collect(),
        table3: t3
            .iter()
            .map(
                |&(label, mean_mm, max_mm, ps, significant)| PublishedTable3Row {
                    label: label.into(),
                    mean_mm,
                    max_mm,
                    ps,
                    significant,
                },
            )
            .collect(),
        section5: Some(PublishedSection5 {
            r_max_error: -0.805,
            p_max_error: 0.029,
            r_mean_error: -0.740,
            p_mean_error: 0.057,
        }),
        checks: vec![
            PaperCheck {
                name: "Table III PS display, Small 3-point".into(),
                published: "0.590".into(),
                computed: "0.590".into(),
                ok: true,
            },
            PaperCheck {
                name: "Table III PS display, Large 3-point".into(),
                published: "0.427".into(),
                computed: "0.428".into(),
                ok: false,
            },
            PaperCheck {
                name: "Table III stars".into(),
                published: "-*** *-".into(),
                computed: "-*** *-".into(),
                ok: true,
            },
        ],
    }
}
