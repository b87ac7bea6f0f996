use super::*;
use crate::formats::ensemble_summary::{PaperEffect, PaperPercentile, Rate, VerdictSummary};
use crate::registration::orientation::FlippedGroup;

/// The example on measured data, with its like-for-like table.
fn measured() -> ReportModel {
    let mut model = ReportModel::example_with_like_for_like();
    model.dataset.source = "measured".into();
    model.judged()
}

/// The first screen of `model` with its readings made afresh from its numbers.
fn render_first_screen(model: &ReportModel) -> FirstScreenView {
    build(&model.clone().judged())
}

/// The variant "What to use" chooses.
fn chosen(model: &ReportModel) -> crate::tables::advice::Choice {
    model.advice.as_ref().unwrap().choice.clone().unwrap()
}

#[test]
fn the_box_names_the_choice_its_expected_error_and_the_export_command() {
    let model = measured();
    let choice = chosen(&model);
    let held = model.like_for_like.as_ref().unwrap().variants.iter().find(|v| v.variant == choice.variant).unwrap();
    assert_eq!((Some(choice.held_out_mean_mm), choice.mean_ci), (held.mean_mm, held.mean_ci));
    let w = render_first_screen(&model).what_to_use.unwrap();
    assert_eq!(w.variant, choice.variant);
    let [lo, hi] = choice.mean_ci.unwrap();
    for number in [choice.held_out_mean_mm, lo, hi] {
        assert!(w.lines[0].contains(&fixed(number, 3)), "{} lacks {number}", w.lines[0]);
    }
    assert_eq!(w.command.as_deref(), Some(format!("regpipe export experiments/example.toml --variant {}", w.variant).as_str()));
    assert!(w.flipped.is_none());
    // Without a TRE table there is no ratio to read.
    let next = w.lines.last().unwrap();
    assert!(next.contains("No predicted error"), "{next}");
    // On simulated data the box is left out.
    assert!(render_first_screen(&ReportModel::example_with_like_for_like()).what_to_use.is_none());
}

#[test]
fn a_flipped_choice_is_said_so_and_its_command_carries_the_warning() {
    let mut model = measured();
    let best = chosen(&model).variant;
    model.flipped = vec![FlippedGroup {
        variants: vec![best.clone()],
        finding: "N's z axis points down".into(),
        mistake: "two axes swapped".into(),
        consequence: String::new(),
    }];
    let w = render_first_screen(&model).what_to_use.unwrap();
    assert_eq!(w.variant, best, "the choice is by error; the flip is said, not hidden");
    assert!(w.flipped.as_deref().unwrap().contains("upside down"));
    assert!(w.command.as_deref().unwrap().ends_with(" --accept-flipped"));
    assert!(w.command_note.as_deref().unwrap().starts_with("Not recommended"));
}

#[test]
fn the_ratio_says_what_to_do_next() {
    let mut model = measured();
    let best = chosen(&model).variant;
    let variant = |ratio: f64| crate::tables::tre::TreVariant {
        variant: best.clone(),
        label: best.clone(),
        method: crate::registration::Method::ThreePoint,
        training_sites: 3,
        reps_per_training_site: 5.0,
        fle_rms_mm: Some(0.1),
        fle_eff_rms_mm: Some(0.05),
        predicted_rms_mm: Some(0.2),
        observed_rms_mm: Some(0.2 * ratio),
        ratio: Some(ratio),
        scored: 80,
        note: None,
    };
    for (ratio, says) in [(1.2, "more touches per site will help"), (2.8, "does not explain the error")] {
        model.tre = Some(crate::tables::tre::TreTable { fle: None, variants: vec![variant(ratio)], rows: Vec::new(), rigid_checks: Vec::new() });
        let next = render_first_screen(&model).what_to_use.unwrap().lines.pop().unwrap();
        assert!(next.contains(says) && next.contains(&fixed(ratio, 2)), "{next}");
    }
}

fn summary_of(model: &ReportModel) -> EnsembleSummary {
    let verdicts = (1..=4)
        .map(|n| VerdictSummary {
            number: n,
            claim: format!("claim {n}"),
            supported: Rate { count: [956, 548, 293, 2][n - 1], of: 1000, fraction: 0.0, ci: [0.1, 0.2] },
            contradicted: [0, 5, 1, 15][n - 1],
            inconclusive: [44, 447, 706, 0][n - 1],
            not_assessable: [0, 0, 0, 983][n - 1],
            true_rate: None,
            detection_rate: None,
            false_support_rate: None,
            contradicted_when_true: None,
        })
        .collect();
    let paper_percentiles = model
        .variants
        .iter()
        .take(3)
        .enumerate()
        .map(|(i, v)| PaperPercentile {
            table: "table2".into(),
            variant: Some(v.id.clone()),
            field: "mean_mm".into(),
            paper: 0.383,
            fraction_at_or_below: [0.013, 0.5, 0.0][i],
            typicality: 0.0,
            outside_central_95: i != 1,
        })
        .chain([PaperPercentile {
            table: "table1".into(),
            variant: Some(model.variants[0].id.clone()),
            field: "r".into(),
            paper: 0.9,
            fraction_at_or_below: 0.5,
            typicality: 1.0,
            outside_central_95: false,
        }])
        .collect();
    let (a, b) = (model.variants[0].id.clone(), model.variants[1].id.clone());
    let effect =
        |source: &str| PaperEffect { a: a.clone(), b: b.clone(), paper_diff_mm: 0.412, fraction_at_least: 0.01, median_diff_mm: 0.0482, source: source.into() };
    let paper_effects = vec![effect("conclusion 2"), effect("table2 star")];
    EnsembleSummary { members: 1000, verdicts, paper_percentiles, paper_effects, tuned: vec!["table2.mean_mm".into()], budget: None }
}

#[test]
fn the_table_has_a_row_per_conclusion_and_the_ensemble_rates_where_named() {
    let mut model = ReportModel::example_with_like_for_like();
    let conclusions = model.conclusions.clone();
    let view = build(&model);
    assert_eq!(view.rows.len(), conclusions.rows.len());
    assert!(view.across_header.is_none(), "no ensemble named: no ensemble column");
    for (row, c) in view.rows.iter().zip(&conclusions.rows) {
        assert_eq!((row.number, row.run.verdict, row.held_out.verdict), (c.number, c.verdict, c.held_out_verdict));
        // Why where none could be reached; else the verdict's own detail, where it has one.
        assert_eq!(row.run.why.is_some(), c.verdict == Verdict::NotAssessable || c.primary.verdict_text != c.verdict.text());
        assert!(row.across.is_none());
    }
    assert!(view.ensemble_missing.is_none() && view.percentiles.is_empty());

    model.ensemble = Some(EnsembleInfo { folder: "reports/e".into(), summary: Some(summary_of(&model)), command: None });
    let view = build(&model);
    assert_eq!(view.across_header.as_deref(), Some("Holds across 1000 testbeds"));
    let rates: Vec<&str> = view.rows.iter().map(|r| r.across.as_ref().unwrap().text.as_str()).collect();
    assert_eq!(rates, ["95.6 % (956/1000)", "54.8 % (548/1000)", "29.3 % (293/1000)", "0.2 % (2/1000)"]);
    let others: Vec<&str> = view.rows.iter().map(|r| r.across.as_ref().unwrap().others.as_str()).collect();
    assert_eq!(others, ["44 inconclusive", "5 contradicted, 447 inconclusive", "1 contradicted, 706 inconclusive", "15 contradicted, 983 not assessable"]);
    // One line per variant's Table II mean; Table I's r is not a mean.
    assert_eq!(view.percentiles.len(), 3);
    let first = &model.variants[0].label;
    assert_eq!(
        view.percentiles[0],
        format!("{first}: the paper’s 0.383 mm is at percentile 1.3 of the 1000 testbeds’ Table II means (outside the central 95 %)")
    );
    assert!(view.percentiles[1].ends_with("at percentile 50.0 of the 1000 testbeds’ Table II means (inside the central 95 %)"));
    assert!(view.percentiles[2].ends_with("mm is below every one of the 1000 testbeds’ Table II means (outside the central 95 %)"));
    // One line per contrast of the conclusions; the Table II stars' pairs stay on the ensemble's page.
    let second = &model.variants[1].label;
    assert_eq!(view.effects, [format!("{first} vs {second}: the paper’s gain 0.412 mm is reached in 1.0 % of the 1000 testbeds (median 0.048 mm)")]);
    assert!(view.legend.contains("reports/e"));

    model.ensemble =
        Some(EnsembleInfo { folder: "reports/e".into(), summary: None, command: Some("regpipe ensemble experiments/e.toml --out reports/e".into()) });
    let view = build(&model);
    assert!(view.across_header.is_none());
    let missing = view.ensemble_missing.unwrap();
    assert_eq!(missing.text, "The ensemble named in the experiment file, reports/e, has no summary.json: run");
    assert_eq!(missing.command, "regpipe ensemble experiments/e.toml --out reports/e");
}

#[test]
fn with_truth_the_ensemble_column_becomes_true_in_and_detected_in() {
    let mut model = ReportModel::example_with_like_for_like();
    let mut summary = summary_of(&model);
    let rate = |count: u64, of: u64| Rate { count, of, fraction: count as f64 / of as f64, ci: [0.1, 0.2] };
    for v in summary.verdicts.iter_mut().take(3) {
        v.true_rate = Some(rate(965, 1000));
        v.detection_rate = Some(rate(406, 965));
        v.false_support_rate = Some(rate(0, 35));
        v.contradicted_when_true = Some(rate(2, 965));
    }
    model.ensemble = Some(EnsembleInfo { folder: "reports/e".into(), summary: Some(summary), command: None });
    let view = build(&model);
    assert_eq!(view.truth_header.as_deref(), Some("True (of 1000 testbeds)"));
    assert_eq!(view.across_header.as_deref(), Some("Detected by the paper’s design (of those)"));
    assert_eq!(view.columns, 6);
    let truth: Vec<&str> = view.rows.iter().map(|r| r.truth.as_ref().unwrap().text.as_str()).collect();
    assert_eq!(truth, ["96.5 % (965/1000)", "96.5 % (965/1000)", "96.5 % (965/1000)", "not defined"]);
    let detected: Vec<&RateCell> = view.rows.iter().map(|r| r.across.as_ref().unwrap()).collect();
    assert_eq!(detected[0].text, "42.1 % (406/965)");
    assert_eq!(detected[0].others, "2 contradicted; supported in 0.0 % (0/35) where false");
    assert!(detected[0].title.contains("406 of 965 testbeds where it is true") && detected[0].title.contains("10.0 to 20.0 %"), "{}", detected[0].title);
    // Conclusion 4 has no truth: its rate over every testbed, said so.
    assert_eq!(detected[3].text, "0.2 % (2/1000)");
    assert!(detected[3].others.starts_with("of all testbeds"), "{}", detected[3].others);
    assert!(view.legend.contains("the power of this experiment’s design, not the truth of the claim"), "{}", view.legend);
    let html = crate::report::render(&model).unwrap().index_html;
    assert!(html.contains("True (of 1000 testbeds)") && html.contains("colspan=\"6\""));
}

#[test]
fn the_agreement_lines_are_the_counts_as_numbers() {
    let mut model = ReportModel::example();
    let view = render_first_screen(&model);
    assert!(view.agreement.is_empty() && view.agreement_rule.is_none(), "no agreement table, no lines");
    let t = |stars_agree, stars_total, values_agree, values_total, (stars_if_all_starred, stars_if_none_starred)| TableAgreement {
        stars_agree,
        stars_total,
        values_agree,
        values_total,
        stars_if_all_starred,
        stars_if_none_starred,
    };
    model.agreement = Some(Agreement {
        tables: crate::tables::agreement::AgreementTables {
            table1: t(5, 7, 0, 7, (5, 2)),
            table2: t(12, 14, 18, 21, (8, 6)),
            table3: t(0, 0, 3, 14, (0, 0)),
            section5: ValueAgreement { values_agree: 1, values_total: 2 },
            table3_model: Some(t(3, 7, 2, 21, (4, 3))),
            section5_model: Some(ValueAgreement { values_agree: 0, values_total: 2 }),
        },
        inputs: vec!["table3.successes".into(), "table3.ps".into(), "table3.significant".into()],
        cells: Vec::new(),
    });
    let view = render_first_screen(&model);
    assert_eq!(
        view.agreement,
        [
            "Table I: stars 5 of 7 agree (starring every row scores 5, none 2), values 0 of 7 within printed tolerance",
            "Table II: stars 12 of 14 agree (starring every row scores 8, none 6), values 18 of 21 within printed tolerance",
            "Table III: values 3 of 14 within printed tolerance (its successes, PS and stars are the paper’s, not counted); on the capture model’s own \
             outcomes, stars 3 of 7 agree (starring every row scores 4, none 3), values 2 of 21 within printed tolerance",
            "Section V: values 1 of 2 within printed tolerance; on the capture model’s own outcomes, values 0 of 2 within printed tolerance",
        ]
    );
    // Without the paper's numbers there is nothing to agree with.
    model.published = None;
    assert!(render_first_screen(&model).agreement.is_empty());
}

#[test]
fn the_first_screen_comes_before_the_summary_and_the_page_stays_valid() {
    let mut model = measured();
    model.ensemble = Some(EnsembleInfo { folder: "reports/e".into(), summary: None, command: Some("regpipe ensemble <ensemble file> --out reports/e".into()) });
    let html = crate::report::render(&model).unwrap().index_html;
    let at = |needle: &str| html.find(needle).unwrap_or_else(|| panic!("{needle} missing"));
    assert!(at("id=\"what-to-use\"") < at("id=\"tab-first-screen\""));
    assert!(at("id=\"tab-first-screen\"") < at("<section id=\"summary\">"));
    assert!(html.contains("<code>regpipe ensemble &lt;ensemble file&gt; --out reports&#x2f;e</code>"));
    let dom = crate::report::tests::parse(&html);
    assert!(dom.errors.borrow().is_empty(), "{:?}", dom.errors.borrow());
}

#[test]
fn a_verdict_that_could_not_be_reached_says_why_in_a_few_words() {
    let mut model = ReportModel::example_with_like_for_like();
    model.table3 = None;
    model.section5 = None;
    let view = render_first_screen(&model);
    let four = view.rows.iter().find(|r| r.number == 4).unwrap();
    assert_eq!(four.run.why.as_deref(), Some("no peg-in-hole trials (no Section V)"));
    assert_eq!(four.held_out.why.as_deref(), Some("held-out scoring does not apply"));
    // With Section V but too little power at the paper's r.
    let view = render_first_screen(&ReportModel::example_with_like_for_like());
    let four = view.rows.iter().find(|r| r.number == 4).unwrap();
    if four.run.verdict == Verdict::NotAssessable {
        assert_eq!(four.run.why.as_deref(), Some("power 0.72 at the paper’s r, below 0.8"));
    }
}
