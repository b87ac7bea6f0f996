//! The readings of eq. (8) (`cost_sites`): the default reproduces the committed fits bit
//! for bit; `"training"` sums the annealing's cost over every training seating; the
//! experiment behind `experiments/tase2018-sa-training.toml` is tase2018's but for that.

use std::path::{Path, PathBuf};

use regpipe::experiment::{MethodPlan, Plan, load_plan};
use regpipe::registration::parameters::CostSites;
use regpipe::registration::{Fitted, FittedKind};
use regpipe::study::artifact::Artifact;
use regpipe::study::fit::register;
use regpipe::study::graph::register_input;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// `variant` fitted as the study fits it (its base first).
fn fit(plan: &Plan, variant: &str) -> Fitted {
    let v = plan.variants.iter().find(|v| v.id == variant).unwrap();
    let base = v.method.base().map(|b| fit(plan, b)).map(|f| Artifact::Registration(Box::new(f)));
    match register(&register_input(plan, v), base.as_ref()).unwrap() {
        Artifact::Registration(f) => *f,
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_default_reading_reproduces_the_committed_fits_bit_for_bit() {
    let plan = load_plan(&root().join("experiments/tase2018.toml")).unwrap();
    let committed: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("reports/tase2018/registrations.json")).unwrap()).unwrap();
    for id in ["sa-small-3pt", "sa-large-3pt"] {
        let v = plan.variants.iter().find(|v| v.id == id).unwrap();
        let MethodPlan::Annealing { parameters, .. } = &v.method else { panic!("{id} is an annealing variant") };
        assert_eq!(parameters.cost_sites, CostSites::Base);
        let written = committed["variants"].as_array().unwrap().iter().find(|f| f["id"] == id).unwrap();
        // Round-trip decimals: equal numbers are equal bits.
        assert_eq!(&serde_json::to_value(fit(&plan, id)).unwrap(), written, "{id}");
    }
}

#[test]
fn the_training_reading_sums_over_every_training_seating() {
    let plan = load_plan(&root().join("experiments/tase2018-sa-training-study.toml")).unwrap();
    let training: Vec<_> = plan.dataset.seatings.iter().filter(|s| plan.registration.selects(s)).collect();
    let sites = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    // The base's sites first, then the other registration sites in site-file order.
    let v = plan.variants.iter().find(|v| v.id == "sa-small-3pt").unwrap();
    assert_eq!(v.sites, sites(&["S01", "S02", "S05", "S04", "S10", "S13", "S16"]));
    for id in ["sa-small-3pt", "sa-large-3pt", "sa-large-5pt"] {
        let fitted = fit(&plan, id);
        let FittedKind::Annealing { annealing, pose } = &fitted.kind else { panic!("{id}") };
        assert_eq!(annealing.seatings, training.len(), "{id}");
        assert_eq!(annealing.seatings, 35);
        assert_eq!(annealing.parameters.cost_sites, CostSites::Training);
        // E of eq. (9) over the 35 seatings, computed here from the dataset.
        let m = pose.to_matrix();
        let direct: f64 = training
            .iter()
            .map(|s| {
                let n = plan.dataset.site(&s.site).unwrap().position;
                let mapped = m.fixed_view::<3, 3>(0, 0) * s.position + m.fixed_view::<3, 1>(0, 3);
                (mapped - n).norm_squared()
            })
            .sum();
        assert!((annealing.final_cost_mm2 - direct).abs() <= 1e-9 * direct, "{id}: {} vs {direct}", annealing.final_cost_mm2);
        assert!(annealing.final_cost_mm2 <= annealing.initial_cost_mm2);
    }
    // Different points, a different walk's end.
    let base_plan = load_plan(&root().join("experiments/tase2018.toml")).unwrap();
    assert_ne!(fit(&plan, "sa-small-3pt").pose(), fit(&base_plan, "sa-small-3pt").pose());
}

/// The study behind the second ensemble is tase2018's, line for line, but for its id,
/// its comments, its cost points and the `[report]` keys naming ensembles.
#[test]
fn the_second_reading_changes_nothing_else() {
    let meaningful = |name: &str| -> Vec<String> {
        std::fs::read_to_string(root().join("experiments").join(name))
            .unwrap()
            .lines()
            .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
            .filter(|l| !l.starts_with("id = ") && !l.starts_with("ensemble") && !l.starts_with("cost_sites = "))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(meaningful("tase2018-sa-training-study.toml"), meaningful("tase2018.toml"));
    let text = std::fs::read_to_string(root().join("experiments/tase2018-sa-training-study.toml")).unwrap();
    assert!(text.contains("\ncost_sites = \"training\"\n"));
    let ensemble = |name: &str| -> Vec<String> {
        std::fs::read_to_string(root().join("experiments").join(name))
            .unwrap()
            .lines()
            .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
            // The error budget is the base reading's alone: the second ensemble places the
            // paper's numbers, which no budget run changes.
            .filter(|l| !l.starts_with("id = ") && !l.starts_with("title = ") && !l.starts_with("experiment = "))
            .filter(|l| !l.starts_with("budget_members = ") && *l != "[[ensemble.budget]]" && !l.starts_with("source = \"errors."))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(ensemble("tase2018-sa-training.toml"), ensemble("tase2018-ensemble.toml"));
}

/// The reading places the paper's numbers as the ensembles do: "typical" is their
/// definition, and every contrast and mean it shares with a committed `summary.json`
/// (`paper_effects`, `paper_percentiles`) has the same fractions and medians there.
#[test]
fn the_reading_places_the_paper_as_the_ensembles_do() {
    assert_eq!(regpipe::tables::eq8_readings::TYPICAL, regpipe::ensemble::percentiles::TYPICAL);
    let plan = load_plan(&root().join("experiments/tase2018.toml")).unwrap();
    let published = regpipe::tables::read_published(plan.published.as_deref().unwrap()).unwrap();
    let info = regpipe::study::report_ensemble::ensemble_info(&plan).unwrap();
    let input = regpipe::study::report_ensemble::eq8_input(&plan, Some(&published), info.as_ref()).unwrap().expect("both ensembles are committed");
    let out = regpipe::tables::eq8_readings::eq8_readings(&input);
    assert_eq!(out.readings.iter().map(|r| r.cost_sites.as_str()).collect::<Vec<_>>(), ["base", "training"]);
    let pairs: Vec<(&str, &str)> = out.effects.iter().map(|e| (e.a.as_str(), e.b.as_str())).collect();
    for pair in [("sa-small-3pt", "small-3pt"), ("sa-large-3pt", "large-3pt"), ("sa-small-3pt", "large-3pt"), ("sa-large-3pt", "sa-small-3pt")] {
        assert!(pairs.contains(&pair), "{pair:?} in {pairs:?}");
    }
    let mut shared = 0;
    for (i, folder) in ["reports/tase2018-ensemble", "reports/tase2018-sa-training"].iter().enumerate() {
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join(folder).join("summary.json")).unwrap()).unwrap();
        assert_eq!(out.readings[i].members, summary["members"].as_u64().unwrap());
        for e in summary["paper_effects"].as_array().unwrap() {
            let Some(row) = out.effects.iter().find(|r| r.a == e["a"] && r.b == e["b"]) else { continue };
            let place = &row.under[i];
            assert!((place.fraction_at_least - e["fraction_at_least"].as_f64().unwrap()).abs() < 1e-12, "{folder} {e}");
            assert!((place.median_mm - e["median_diff_mm"].as_f64().unwrap()).abs() < 1e-12, "{folder} {e}");
            assert!((row.paper_diff_mm - e["paper_diff_mm"].as_f64().unwrap()).abs() < 1e-12, "{folder} {e}");
            shared += 1;
        }
        for p in summary["paper_percentiles"].as_array().unwrap().iter().filter(|p| p["table"] == "table2" && p["field"] == "mean_mm") {
            let Some(row) = out.means.iter().find(|m| p["variant"] == m.variant.as_str()) else { continue };
            let place = &row.under[i];
            assert!((place.fraction_at_or_below - p["fraction_at_or_below"].as_f64().unwrap()).abs() < 1e-12, "{folder} {p}");
            assert!((place.typicality - p["typicality"].as_f64().unwrap()).abs() < 1e-12, "{folder} {p}");
            assert_eq!(place.typical, !p["outside_central_95"].as_bool().unwrap(), "{folder} {p}");
            shared += 1;
        }
    }
    assert!(shared >= 2 * (4 + 3), "{shared}");
}
