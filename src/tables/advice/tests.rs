use super::*;
use crate::tables::like_for_like::{HeldOutSite, LikeForLikePair};

/// The choice, how the runner-up and each lower mean at fewer sites compare with it.
struct Chosen<'a> {
    best: &'a VariantHeldOut,
    sites: usize,
    candidates: usize,
    runner_up: Option<(&'a VariantHeldOut, Separation)>,
    fewer_sites: Vec<(&'a VariantHeldOut, Separation)>,
}

fn choose(t: &LikeForLike, alpha: f64) -> Option<Chosen<'_>> {
    let c = candidates(t, &|_| true)?;
    Some(Chosen {
        best: c.best,
        sites: c.sites,
        candidates: c.count,
        runner_up: c.runner_up.map(|r| (r, separation(t, c.best, r, alpha))),
        fewer_sites: c.fewer_sites.iter().map(|v| (*v, separation(t, c.best, v, alpha))).collect(),
    })
}

fn held(id: &str, sites: usize, mean: f64) -> VariantHeldOut {
    VariantHeldOut {
        variant: id.into(),
        label: id.to_uppercase(),
        sites: (0..sites).map(|i| HeldOutSite { site: format!("S{i:02}"), mean_mm: mean, n: 2, refit: false }).collect(),
        mean_mm: Some(mean),
        mean_ci: Some([mean - 0.1, mean + 0.1]),
    }
}

/// a − b on `n` sites, with a signed-rank p and the rank sums.
fn pair(a: &str, b: &str, n: usize, diff: f64, p: f64, r_plus: f64, r_minus: f64) -> LikeForLikePair {
    LikeForLikePair {
        a: a.into(),
        a_label: a.to_uppercase(),
        b: b.into(),
        b_label: b.to_uppercase(),
        n_sites: n,
        sites: (0..n).map(|i| format!("S{i:02}")).collect(),
        a_mean_mm: Some(1.0 + diff),
        b_mean_mm: Some(1.0),
        mean_diff_mm: Some(diff),
        diff_ci: None,
        wilcoxon_statistic: Some(r_plus.min(r_minus)),
        wilcoxon_p: Some(p),
        wilcoxon_method: None,
        wilcoxon_r_plus: Some(r_plus),
        wilcoxon_r_minus: Some(r_minus),
        tost_p: None,
        t_p: None,
        t_se_mm: None,
        t_df: None,
        assessable: n >= 3,
        reason: None,
    }
}

fn table(variants: Vec<VariantHeldOut>, pairs: Vec<LikeForLikePair>) -> LikeForLike {
    LikeForLike { resamples: 0, seed: 1, confidence: 0.95, min_effect_mm: 0.05, variants, pairs }
}

#[test]
fn the_lowest_held_out_mean_among_the_variants_scored_at_the_most_sites_wins() {
    // `few` has the lowest mean but at fewer sites; of the two at 10 sites, `ls` is lower.
    let t = table(
        vec![held("few", 7, 0.50), held("wide", 10, 0.70), held("ls", 10, 0.60)],
        vec![pair("few", "wide", 7, -0.2, 0.01, 0.0, 28.0), pair("few", "ls", 7, -0.1, 0.3, 8.0, 20.0), pair("wide", "ls", 10, 0.1, 0.004, 54.0, 1.0)],
    );
    let c = choose(&t, 0.05).unwrap();
    assert_eq!((c.best.variant.as_str(), c.sites, c.candidates), ("ls", 10, 2));
    // The runner-up's pair is stored as wide − ls: read the other way round, ls is lower.
    let (runner_up, separation) = c.runner_up.as_ref().unwrap();
    assert_eq!(runner_up.variant, "wide");
    assert_eq!(*separation, Separation::Lower { n_sites: 10, p: 0.004 });
    // The lower mean at fewer sites is named, with its test on the common sites.
    assert_eq!(c.fewer_sites.len(), 1);
    assert_eq!(c.fewer_sites[0].0.variant, "few");
    assert_eq!(c.fewer_sites[0].1, Separation::NotDistinguishable { n_sites: 7, p: Some(0.3), reason: None });
}

#[test]
fn a_difference_without_a_significant_test_is_not_distinguishable() {
    let t = table(vec![held("a", 10, 0.60), held("b", 10, 0.61)], vec![pair("a", "b", 10, -0.01, 0.6, 20.0, 35.0)]);
    let c = choose(&t, 0.05).unwrap();
    assert_eq!(c.best.variant, "a");
    assert_eq!(c.runner_up.unwrap().1, Separation::NotDistinguishable { n_sites: 10, p: Some(0.6), reason: None });
    // A significant p whose rank sums lean against the mean has no direction either.
    let t = table(vec![held("a", 10, 0.60), held("b", 10, 0.61)], vec![pair("a", "b", 10, -0.01, 0.01, 40.0, 15.0)]);
    assert!(matches!(choose(&t, 0.05).unwrap().runner_up.unwrap().1, Separation::NotDistinguishable { p: Some(_), .. }));
    // Fewer than 3 common sites: not testable, and said why.
    let mut untested = pair("a", "b", 2, -0.01, 0.5, 0.0, 3.0);
    untested.wilcoxon_p = None;
    untested.reason = Some("only 2 sites that neither variant trained on".into());
    let t = table(vec![held("a", 10, 0.60), held("b", 10, 0.61)], vec![untested]);
    assert_eq!(
        choose(&t, 0.05).unwrap().runner_up.unwrap().1,
        Separation::NotDistinguishable { n_sites: 2, p: None, reason: Some("only 2 sites that neither variant trained on".into()) }
    );
}

#[test]
fn equal_means_go_to_the_first_variant_in_experiment_order() {
    let t = table(vec![held("first", 10, 0.6), held("second", 10, 0.6)], vec![pair("first", "second", 10, 0.0, 1.0, 0.0, 0.0)]);
    let c = choose(&t, 0.05).unwrap();
    assert_eq!(c.best.variant, "first");
    assert_eq!(c.runner_up.unwrap().0.variant, "second");
    let t = table(vec![held("second", 10, 0.6), held("first", 10, 0.6)], vec![pair("second", "first", 10, 0.0, 1.0, 0.0, 0.0)]);
    assert_eq!(choose(&t, 0.05).unwrap().best.variant, "second");
}

#[test]
fn no_held_out_mean_no_choice() {
    let mut v = held("a", 0, 0.0);
    v.mean_mm = None;
    assert!(choose(&table(vec![v], Vec::new()), 0.05).is_none());
}

#[test]
fn words_a_shell_would_split_are_quoted() {
    assert_eq!(shell_word("experiments/crpi-ur5.toml"), "experiments/crpi-ur5.toml");
    assert_eq!(shell_word("my experiments/x.toml"), "'my experiments/x.toml'");
    assert_eq!(shell_word("it's.toml"), "'it'\\''s.toml'");
}

fn budget() -> ErrorBudget {
    use crate::formats::ensemble_summary::{BudgetSource, BudgetVariant};
    let source = |s: &str, name: &str| BudgetSource { source: s.into(), name: name.into(), size: 0.1 };
    let variant = |id: &str, bow: f64, joints: f64| BudgetVariant {
        variant: id.into(),
        label: id.to_uppercase(),
        all_mm: 0.71,
        alone: [("errors.bow_mm".to_string(), bow), ("errors.joint_offset_rad".to_string(), joints)].into(),
        without: [("errors.bow_mm".to_string(), 0.5), ("errors.joint_offset_rad".to_string(), 0.7)].into(),
        remainder_mm: 0.71 - bow - joints,
        quadrature_mm: (bow * bow + joints * joints).sqrt(),
        largest: Some(if bow >= joints { "errors.bow_mm" } else { "errors.joint_offset_rad" }.into()),
    };
    ErrorBudget {
        members: 200,
        sources: vec![source("errors.bow_mm", "the plate's bow"), source("errors.joint_offset_rad", "the arm's joint offsets")],
        variants: vec![variant("a", 0.36, 0.05), variant("b", 0.1, 0.2)],
    }
}

#[test]
fn a_systematic_reading_names_the_budgets_largest_source() {
    let b = budget();
    let largest = largest_source(Some(&b), "a").unwrap();
    assert_eq!((largest.source.as_str(), largest.alone_mm, largest.members), ("errors.bow_mm", 0.36, 200));
    assert_eq!(
        reading_text(RatioReading::Systematic, Some(&largest)),
        "systematic error (robot, plate or sites) dominates; in the testbed ensemble the largest source is the plate's bow: 0.36 of 0.71 mm alone"
    );
    assert_eq!(largest_source(Some(&b), "b").unwrap().name, "the arm's joint offsets");
    assert_eq!(largest_source(Some(&b), "c"), None);
    assert_eq!(largest_source(None, "a"), None);
    // Without a budget the reading names no source, and never the robot alone.
    assert_eq!(reading_text(RatioReading::Systematic, None), "systematic error (robot, plate or sites) dominates");
    assert_eq!(reading_text(RatioReading::Noise, Some(&largest)), "localisation noise dominates");
}

/// One story per number: on the committed crpi-ur5 report the rigid-body check quotes the
/// observed-over-predicted ratio of the variant "What to use" names, not another's.
#[test]
fn the_rigid_check_quotes_the_chosen_variants_ratio() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/crpi-ur5/tables");
    let read = |name: &str| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap() };
    let (advice, tre) = (read("advice.json"), read("tre.json"));
    let chosen = advice["choice"]["variant"].as_str().unwrap();
    let ratio_of = |id: &str| tre["variants"].as_array().unwrap().iter().find(|v| v["variant"] == id).and_then(|v| v["ratio"].as_f64()).unwrap();
    let finding = advice["rigid_finding"].as_str().unwrap();
    assert!(finding.contains(&format!("is {} times the predicted", fixed(ratio_of(chosen), 2))), "{finding}");
    let largest = tre["variants"].as_array().unwrap().iter().filter_map(|v| v["ratio"].as_f64()).fold(0.0, f64::max);
    assert!(largest > ratio_of(chosen) && !finding.contains(&fixed(largest, 2)), "{finding}");
}
