use super::*;
use crate::report::example::{conclusions_input, judge_model};
use crate::report::model::ReportModel;
use crate::tables::section5::DependentCorrelationsTest;

/// The verdicts on the report example's numbers (its settings in `model.conclusions`).
fn judged(model: &ReportModel) -> Conclusions {
    judge_model(model, &conclusions_input(model))
}

/// `variant`'s errors set to `of`'s plus `shift(k)` at the k-th site (every rep alike),
/// so the per-site difference of the two is exactly `shift(k)`.
fn errors_from(model: &mut ReportModel, variant: &str, of: &str, shift: impl Fn(usize) -> f64) {
    let base: Vec<(String, u32, f64)> = model.errors.iter().filter(|e| e.variant == of).map(|e| (e.site.to_string(), e.rep, e.e_mm)).collect();
    let sites: Vec<String> = model.sites.iter().map(|s| s.id.clone()).collect();
    for e in model.errors.iter_mut().filter(|e| e.variant == variant) {
        let b = base.iter().find(|b| b.0 == e.site && b.1 == e.rep).unwrap().2;
        let k = sites.iter().position(|s| *s == e.site).unwrap();
        e.e_mm = b + shift(k);
    }
}

fn row(model: &ReportModel, number: usize) -> Conclusion {
    judged(model).rows.into_iter().find(|c| c.number == number).unwrap()
}

/// Every number in every row's evidence is a field of that row.
fn assert_numbers_sourced(model: &ReportModel) {
    for c in judged(model).rows {
        let json = serde_json::to_value(&c).unwrap();
        let unsourced = unsourced_numbers(&json);
        assert!(unsourced.is_empty(), "conclusion {}: {unsourced:?}", c.number);
    }
}

#[test]
fn a_significantly_lower_large_pattern_supports_conclusion_three() {
    let mut model = ReportModel::example();
    errors_from(&mut model, "large-3pt", "small-3pt", |k| -0.3 - 0.01 * k as f64);
    let c = row(&model, 3);
    assert_eq!(c.verdict, Verdict::Supported, "{:?}", c.primary.evidence);
    let contrast = &c.primary.contrasts[0];
    assert_eq!((contrast.pair.a.as_str(), contrast.pair.b.as_str()), ("large-3pt", "small-3pt"));
    assert_eq!(contrast.reading, Reading::Lower);
    // Sixteen sites less the five either three-point fit trains on.
    assert_eq!(c.primary.n_sites, Some(11));
    assert!(!contrast.pair.sites.iter().any(|s| ["S01", "S02", "S04", "S05", "S13"].contains(&s.as_str())));
    let effect = c.primary.effect.unwrap();
    let [lo, hi] = c.primary.interval.unwrap();
    assert!(lo <= effect && effect <= hi && hi < 0.0, "{effect} [{lo}, {hi}]");
    // A family of one: Holm leaves the p as it is.
    assert_eq!(c.primary.adjusted_p, contrast.pair.wilcoxon_p);
    assert_eq!(c.primary.holm_family, 1);
    assert_numbers_sourced(&model);
}

#[test]
fn a_significantly_higher_large_pattern_contradicts_conclusion_three() {
    let mut model = ReportModel::example();
    errors_from(&mut model, "large-3pt", "small-3pt", |k| 0.3 + 0.01 * k as f64);
    let c = row(&model, 3);
    assert_eq!(c.verdict, Verdict::Contradicted);
    assert_eq!(c.primary.contrasts[0].reading, Reading::Higher);
    assert_numbers_sourced(&model);
}

#[test]
fn a_difference_shown_below_the_smallest_that_matters_contradicts() {
    let mut model = ReportModel::example();
    // Per-site differences within ±0.016 mm: equivalent at ±0.05 mm.
    errors_from(&mut model, "large-3pt", "small-3pt", |k| 0.002 * (k as f64 - 8.0) + 0.0003 * (k % 3) as f64);
    let c = row(&model, 3);
    let contrast = &c.primary.contrasts[0];
    assert!(contrast.adjusted_equivalence_p.unwrap() < 0.05, "{contrast:?}");
    assert_eq!(contrast.reading, Reading::Equivalent);
    assert_eq!(c.verdict, Verdict::Contradicted);
    // A wider margin is not shown: with it the claim is only not demonstrated.
    model.conclusions.min_effect_mm = 0.001;
    assert_eq!(row(&model, 3).verdict, Verdict::Inconclusive);
    assert_numbers_sourced(&model);
}

#[test]
fn a_noisy_difference_is_inconclusive_not_evidence_against() {
    let mut model = ReportModel::example();
    errors_from(&mut model, "large-3pt", "small-3pt", |k| if k % 2 == 0 { 0.4 } else { -0.4 } + 0.01 * k as f64);
    let c = row(&model, 3);
    assert_eq!(c.primary.contrasts[0].reading, Reading::Undecided);
    assert_eq!(c.verdict, Verdict::Inconclusive);
    assert!(c.primary.evidence[0].contains("no difference shown either way"), "{:?}", c.primary.evidence);
    assert_numbers_sourced(&model);
}

#[test]
fn fewer_than_three_common_sites_are_not_assessable() {
    // Large 3-point scored only at its training sites and two others.
    let mut model = ReportModel::example();
    model.errors.retain(|e| e.variant != "large-3pt" || ["S01", "S04", "S13", "S03", "S06"].contains(&e.site.as_str()));
    let c = row(&model, 3);
    assert_eq!(c.verdict, Verdict::NotAssessable);
    assert_eq!(c.primary.n_sites, Some(2));
    assert_eq!(c.primary.evidence, ["Large 3-point vs Small 3-point: not assessable, only 2 sites that neither variant trained on"]);
    assert_numbers_sourced(&model);
}

#[test]
fn too_few_sites_for_the_exact_test_to_reach_the_level_read_inconclusive_with_the_t_result() {
    // Five sites, every difference negative: the signed-rank test's smallest p is 2/32.
    let mut model = ReportModel::example();
    model.errors.retain(|e| e.variant != "large-3pt" || ["S01", "S04", "S13", "S03", "S06", "S07", "S08", "S09"].contains(&e.site.as_str()));
    errors_from(&mut model, "large-3pt", "small-3pt", |k| -0.3 - 0.01 * k as f64);
    let c = row(&model, 3);
    let contrast = &c.primary.contrasts[0];
    assert_eq!((contrast.pair.n_sites, contrast.smallest_attainable_p), (5, Some(0.0625)));
    assert_eq!(contrast.reading, Reading::Underpowered);
    assert_eq!(c.verdict, Verdict::Inconclusive);
    // The paired t-test on the same five differences decides where the exact test cannot.
    let t_p = contrast.adjusted_t_p.unwrap();
    assert_eq!(contrast.adjusted_t_p, contrast.pair.t_p);
    assert!(t_p < 0.05, "{t_p}");
    let want = format!(
        "inconclusive (with 5 sites no distribution-free test can reach α = 0.050; paired t: p {}, lower)",
        crate::format::p_equals_at(Some(t_p), 0.05)
    );
    assert_eq!(c.primary.verdict_text, want);
    assert!(c.primary.evidence[0].ends_with("the smallest signed-rank p these sites allow is 0.062)"), "{:?}", c.primary.evidence);
    // The interval beside the verdict is the t test's own: it excludes 0 as its p is below a.
    assert_eq!(c.primary.interval, contrast.t_interval);
    assert_eq!(contrast.t_interval_excludes_zero(), Some(true));
    assert_eq!(smallest_attainable_p(6, 1), 2.0 / 64.0);
    assert_eq!(smallest_attainable_p(6, 2), 4.0 / 64.0);
    assert_eq!(smallest_attainable_p(0, 3), 1.0);
    assert_numbers_sourced(&model);
}

#[test]
fn the_verdict_rule_over_a_family() {
    use Reading::*;
    assert_eq!(verdict_of(&[Lower]), Verdict::Supported);
    // A gain beside a significant loss: not a general gain.
    assert_eq!(verdict_of(&[Undecided, Lower, Higher]), Verdict::Inconclusive);
    assert_eq!(verdict_of(&[Undecided, Lower, Equivalent]), Verdict::Supported);
    assert_eq!(verdict_of(&[Higher, Equivalent]), Verdict::Contradicted);
    assert_eq!(verdict_of(&[Higher, NotAssessable]), Verdict::Inconclusive);
    assert_eq!(verdict_of(&[Undecided]), Verdict::Inconclusive);
    assert_eq!(verdict_of(&[NotAssessable, NotAssessable]), Verdict::NotAssessable);
    assert_eq!(verdict_of(&[Underpowered, NotAssessable]), Verdict::Inconclusive);
    assert_eq!(verdict_of(&[Underpowered, Undecided]), Verdict::Inconclusive);
    assert_eq!(verdict_of(&[]), Verdict::NotAssessable);
}

#[test]
fn a_significant_test_against_the_means_direction_has_no_direction() {
    let model = ReportModel::example_with_like_for_like();
    let mut c = contrasts::family(model.like_for_like.as_ref(), &[("large-3pt", "small-3pt")], 0.05).pop().flatten().unwrap();
    c.significant = true;
    c.holm_tost_p = Some(0.9);
    c.pair.mean_diff_mm = Some(-0.1);
    (c.pair.wilcoxon_r_plus, c.pair.wilcoxon_r_minus) = (Some(50.0), Some(16.0));
    assert_eq!(reading(&c, 0.05, 1), Reading::Undecided);
    (c.pair.wilcoxon_r_plus, c.pair.wilcoxon_r_minus) = (Some(16.0), Some(50.0));
    assert_eq!(reading(&c, 0.05, 1), Reading::Lower);
}

#[test]
fn learning_gains_are_judged_over_their_own_contrasts_with_holm() {
    let mut model = ReportModel::example();
    errors_from(&mut model, "sa-large-3pt", "large-3pt", |k| -0.2 - 0.01 * k as f64);
    let c = row(&model, 2);
    // Three annealing contrasts and one clustering contrast (against the best three-point fit).
    let pairs: Vec<(&str, &str)> = c.primary.contrasts.iter().map(|r| (r.pair.a.as_str(), r.pair.b.as_str())).collect();
    assert_eq!(pairs, [("sa-small-3pt", "small-3pt"), ("sa-large-3pt", "large-3pt"), ("sa-large-5pt", "large-5pt"), ("clustering", "large-3pt")]);
    assert_eq!(c.primary.holm_family, 4);
    let raw: Vec<f64> = c.primary.contrasts.iter().map(|r| r.pair.wilcoxon_p.unwrap()).collect();
    let adjusted: Vec<f64> = c.primary.contrasts.iter().map(|r| r.adjusted_p.unwrap()).collect();
    assert_eq!(adjusted, crate::stats::holm(&raw).unwrap());
    assert_eq!(c.verdict, Verdict::Supported);
    // The headline is the significant gain.
    assert_eq!(c.primary.adjusted_p, c.primary.contrasts[1].adjusted_p);
    assert!(c.primary.evidence.iter().any(|e| e.contains("Holm over this conclusion's 4 contrasts")), "{:?}", c.primary.evidence);
    assert_numbers_sourced(&model);
}

#[test]
fn learning_is_contradicted_only_when_every_contrast_is() {
    let mut model = ReportModel::example();
    for (variant, base) in [("sa-small-3pt", "small-3pt"), ("sa-large-3pt", "large-3pt"), ("sa-large-5pt", "large-5pt"), ("clustering", "large-3pt")] {
        errors_from(&mut model, variant, base, |k| 0.3 + 0.01 * k as f64);
    }
    assert_eq!(row(&model, 2).verdict, Verdict::Contradicted);
    // One contrast undecided: no longer evidence against the claim as a whole.
    errors_from(&mut model, "clustering", "large-3pt", |k| if k % 2 == 0 { 0.4 } else { -0.4 } + 0.01 * k as f64);
    assert_eq!(row(&model, 2).verdict, Verdict::Inconclusive);
    assert_numbers_sourced(&model);
}

#[test]
fn a_direct_fit_on_every_site_has_no_primary_sample_but_a_held_out_one() {
    // As least squares on every site: nowhere it did not train.
    let mut model = ReportModel::example();
    let every: Vec<String> = model.sites.iter().map(|s| s.id.clone()).collect();
    model.variants.iter_mut().find(|v| v.id == "large-5pt").unwrap().training_sites = every;
    let model = model.with_like_for_like();
    let c = row(&model, 1);
    assert_eq!(c.verdict, Verdict::NotAssessable);
    assert!(c.primary.evidence[0].starts_with("compared: Large 5-point against Large 3-point"), "{:?}", c.primary.evidence);
    assert!(c.primary.evidence[0].ends_with("no direct fit leaves enough sites untouched by both"), "{:?}", c.primary.evidence);
    assert_eq!(c.primary.evidence[1], "Large 5-point vs Large 3-point: not assessable, no site that neither variant trained on");
    // Its refits score every site: 13 held-out sites, the refit named.
    assert_ne!(c.held_out_verdict, Verdict::NotAssessable);
    assert_eq!(c.common_sites, Some(13));
    assert!(c.held_out.evidence.iter().any(|e| e.contains("Large 5-point is scored by its refit")), "{:?}", c.held_out.evidence);
    assert_numbers_sourced(&model);
}

#[test]
fn the_held_out_column_uses_the_like_for_like_pairs_and_the_same_rule() {
    let model = ReportModel::example_with_like_for_like();
    let pair = model.like_for_like.as_ref().unwrap().between("large-3pt", "small-3pt").unwrap();
    let c = row(&model, 3);
    let h = &c.held_out.contrasts[0];
    assert_eq!((h.pair.n_sites, h.pair.mean_diff_mm, h.pair.diff_ci, h.pair.wilcoxon_p), (pair.n_sites, pair.mean_diff_mm, pair.diff_ci, pair.wilcoxon_p));
    assert_eq!(c.common_sites, Some(pair.n_sites));
    assert_eq!(c.held_out_verdict, verdict_of(&[h.reading]));
    let expected = format!("Large 3-point vs Small 3-point, on the {} sites where both have a held-out score:", pair.n_sites);
    assert!(c.held_out.evidence[0].starts_with(&expected), "{:?}", c.held_out.evidence);
    // Without the table: not assessable, and the primary analysis stands alone.
    let mut without = model.clone();
    without.like_for_like = None;
    let rows = judged(&without).rows;
    assert!(rows.iter().all(|c| c.held_out_verdict == Verdict::NotAssessable));
    assert_eq!(rows[2].verdict, c.verdict);
    assert_numbers_sourced(&model);
}

#[test]
fn conclusion_four_compares_the_two_correlations() {
    let mut model = ReportModel::example();
    let set = |model: &mut ReportModel, r_max: f64, r_mean: f64, z: f64, p: f64, _power: f64| {
        let s5 = model.section5.as_mut().unwrap();
        (s5.r_max_error, s5.r_mean_error) = (Some(r_max), Some(r_mean));
        s5.dependent_correlations = Some(DependentCorrelationsTest { test: "meng-rosenthal-rubin".into(), r_max_mean: 0.9, z, p });
    };
    // The example: |r| 0.79 against 0.72, far from significant: inconclusive, the test's
    // power at the paper's r quoted as a design figure, deciding nothing.
    let c = row(&model, 4);
    assert_eq!(c.verdict, Verdict::Inconclusive);
    let corr = c.primary.correlations.as_ref().unwrap();
    assert!(corr.paper_r_max_error.is_some() == corr.mrr_power.is_some());
    if corr.mrr_power.is_some() {
        assert_eq!(corr.mrr_power_draws, Some(correlations::POWER_DRAWS));
        assert!(corr.mrr_power_monte_carlo_se.unwrap() <= 0.005);
        assert!(c.primary.evidence.iter().any(|e| e.contains("as a design figure")), "{:?}", c.primary.evidence);
    }
    assert_eq!(c.primary.test.as_deref(), Some("meng-rosenthal-rubin"));
    assert!((c.primary.effect.unwrap() - 0.07).abs() < 1e-12);
    assert_numbers_sourced(&model);
    set(&mut model, -0.9, -0.5, 2.8, 0.005, 0.6);
    assert_eq!(row(&model, 4).verdict, Verdict::Supported);
    set(&mut model, -0.5, -0.9, -2.8, 0.005, 0.6);
    assert_eq!(row(&model, 4).verdict, Verdict::Contradicted);
    // Not significant with a test able to find the paper's effect: absence of evidence.
    set(&mut model, -0.8, -0.7, 0.6, 0.55, 0.9);
    assert_eq!(row(&model, 4).verdict, Verdict::Inconclusive);
    assert_numbers_sourced(&model);
    model.section5.as_mut().unwrap().dependent_correlations = None;
    assert_eq!(row(&model, 4).verdict, Verdict::NotAssessable);
    model.section5 = None;
    assert_eq!(row(&model, 4).verdict, Verdict::NotAssessable);
    assert_numbers_sourced(&model);
}

#[test]
fn the_example_quotes_only_its_own_numbers() {
    assert_numbers_sourced(&ReportModel::example());
    assert_numbers_sourced(&ReportModel::example_with_like_for_like());
    // The checker itself: a number no field has is caught, a label's digits are not.
    let c = row(&ReportModel::example_with_like_for_like(), 3);
    let mut json = serde_json::to_value(&c).unwrap();
    assert!(unsourced_numbers(&json).is_empty());
    json["evidence"][0] = serde_json::Value::String("Large 3-point vs Small 3-point: difference 9.876 mm".into());
    assert_eq!(unsourced_numbers(&json), ["9.876 in \"Large 3-point vs Small 3-point: difference 9.876 mm\""]);
}

#[test]
fn the_json_row_has_the_fields_other_tools_read() {
    let table = judged(&ReportModel::example_with_like_for_like());
    let json = serde_json::to_value(&table).unwrap();
    for key in ["number", "claim", "verdict", "held_out_verdict", "cites", "common_sites", "effect", "interval", "test", "n_sites", "adjusted_p", "held_out"] {
        assert!(json["rows"][2].get(key).is_some(), "{key}");
    }
    let verdicts: Vec<&str> = json["rows"].as_array().unwrap().iter().map(|r| r["verdict"].as_str().unwrap()).collect();
    assert!(verdicts.iter().all(|v| ["supported", "contradicted", "inconclusive", "not-assessable"].contains(v)), "{verdicts:?}");
    // Read back, the same table.
    assert_eq!(serde_json::from_value::<Conclusions>(json).unwrap(), table);
}

#[test]
fn no_verdict_cites_a_field_from_the_paper_or_a_table_two_star() {
    let mut model = ReportModel::example();
    for inputs in [Vec::new(), crate::study::graph::RECONSTRUCTED_FIELDS.map(String::from).to_vec()] {
        model.table3_inputs = inputs.clone();
        model.table3_model = model.table3.clone();
        model.section5_model = model.section5.clone();
        for c in judged(&model).rows {
            for cited in &c.cites {
                let input = inputs.iter().any(|f| cited == &format!("table3.{f}"));
                // Section V of the dataset's outcomes rests on the successes.
                let rests_on_inputs = !inputs.is_empty() && cited.starts_with("section5.");
                assert!(!input && !rests_on_inputs, "conclusion {} cites {cited} with inputs {inputs:?}", c.number);
                // Table II's stars may rest on in-sample scores (residual fields, least squares on every site).
                assert!(!(cited.starts_with("table2.") && cited.ends_with("_significant")), "conclusion {} cites {cited}", c.number);
            }
        }
    }
}

#[test]
fn without_more_points_conclusion_one_is_not_assessable() {
    let mut model = ReportModel::example();
    model.variants.retain(|v| v.method == Method::ThreePoint);
    let c = row(&model, 1);
    assert_eq!((c.verdict, c.held_out_verdict), (Verdict::NotAssessable, Verdict::NotAssessable));
    assert_numbers_sourced(&model);
}

#[test]
fn same_model_same_verdicts() {
    let model = ReportModel::example_with_like_for_like();
    assert_eq!(serde_json::to_string(&judged(&model)).unwrap(), serde_json::to_string(&judged(&model.clone())).unwrap());
}

/// The committed reports: every interval beside a verdict is its own test's, adjusted like
/// its p (the t interval excludes 0 exactly when the Holm-adjusted t p is below a), and
/// the exact floor reads inconclusive with the t result.
#[test]
fn the_committed_reports_intervals_agree_with_their_adjusted_p() {
    for id in ["tase2018", "crpi-ur5"] {
        let path = format!("{}/reports/{id}/tables/conclusions.json", env!("CARGO_MANIFEST_DIR"));
        let table: Conclusions = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let alpha = 1.0 - table.confidence;
        let analyses = table.rows.iter().flat_map(|c| [&c.primary, &c.held_out]);
        let contrasts: Vec<&ContrastRow> = analyses.clone().flat_map(|a| a.contrasts.iter()).chain(&table.table2_adjacent).collect();
        assert!(contrasts.iter().filter(|c| c.t_interval.is_some()).count() >= 8, "{id}");
        for c in contrasts {
            if let (Some(excludes), Some(q)) = (c.t_interval_excludes_zero(), c.adjusted_t_p) {
                assert_eq!(excludes, q < alpha, "{id} {} vs {}: adjusted t p {q}, {:?}", c.pair.a, c.pair.b, c.t_interval);
            }
        }
        for a in analyses {
            let top = a.contrasts.iter().find(|c| c.t_interval == a.interval && a.interval.is_some());
            assert!(a.interval.is_none() || top.is_some_and(|c| c.adjusted_t_p == a.adjusted_t_p), "{id}: {:?}", a.interval);
        }
    }
    let crpi = format!("{}/reports/crpi-ur5/tables/conclusions.json", env!("CARGO_MANIFEST_DIR"));
    let crpi: Conclusions = serde_json::from_str(&std::fs::read_to_string(crpi).unwrap()).unwrap();
    let three = &crpi.rows[2];
    assert_eq!(three.verdict, Verdict::Inconclusive);
    assert!(
        three.primary.verdict_text.starts_with("inconclusive (with 5 sites no distribution-free test can reach α = 0.050; paired t: p = 0.021"),
        "{}",
        three.primary.verdict_text
    );
    // Conclusion 1 compares a fit that leaves common held-out sites.
    assert_eq!(crpi.rows[0].primary.n_sites, Some(5));
    // Clustering significantly worse than least squares held out: no "supported".
    assert_ne!(crpi.rows[1].held_out_verdict, Verdict::Supported);
    assert!(
        crpi.rows[1].held_out.verdict_text.contains("significantly higher for Clustering k = 2 against Least squares"),
        "{}",
        crpi.rows[1].held_out.verdict_text
    );
}

/// tase2018's conclusion 4 power: the Meng-Rosenthal-Rubin test's by simulation, within
/// Monte Carlo error of the fixture script's numpy simulation at the same r (r_x 0.988).
#[test]
fn the_committed_power_is_the_dependent_correlation_tests() {
    let path = format!("{}/reports/tase2018/tables/conclusions.json", env!("CARGO_MANIFEST_DIR"));
    let table: Conclusions = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let c = table.rows[3].primary.correlations.as_ref().unwrap();
    let reference = crate::stats::reference::load();
    let want = reference.mrr_power.iter().find(|c| c.name == "paper_tase2018_7").unwrap();
    assert_eq!((c.paper_r_max_error, c.paper_r_mean_error, c.n_variants), (Some(want.r1), Some(want.r2), want.n));
    assert!((c.r_max_mean.unwrap() - want.r_x).abs() < 0.001);
    let (got, se) = (c.mrr_power.unwrap(), c.mrr_power_monte_carlo_se.unwrap());
    let p = want.power.unwrap();
    let both = (se * se + p * (1.0 - p) / want.draws as f64).sqrt();
    assert!((got - p).abs() < 4.0 * both, "{got} vs {p} ({both})");
    assert_eq!(table.rows[3].verdict, Verdict::Inconclusive);
}
