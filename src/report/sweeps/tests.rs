//! The section on a sweep computed by `tables::sweep::sweep` from seatings read through a
//! known transform, with noise and a systematic error per site, on the example's sites.

use nalgebra::Vector3;

use super::*;
use crate::data::model::{Seating, Site};
use crate::format::fixed;
use crate::geometry::{apply, rigid_from_parts, rigid_inverse, rotation_from_euler_zyx};
use crate::random::Stream;
use crate::registration::SweepMethod;
use crate::report::tests::{count_elements, parse};
use crate::report::{ReportModel, render};
use crate::tables::heldout::{Heldout, HeldoutRow, ScoreSummary};
use crate::tables::sweep::{SweepInput, sweep};

const POOL: [&str; 6] = ["S01", "S04", "S13", "S16", "S10", "S07"];

/// A sweep over the example model's sites: trains on 2 reps at the pool sites, scores 3
/// reps at every site.
fn input(model: &ReportModel, id: &str, method: SweepMethod, sizes: Vec<usize>) -> SweepInput {
    let truth = rigid_from_parts(&rotation_from_euler_zyx(0.3, -0.1, 1.8), &Vector3::new(400.0, -650.0, 15.0));
    let to_r = rigid_inverse(&truth);
    let mut stream = Stream::for_node(11, "report-sweep-fixture");
    let sites: Vec<Site> = model.sites.iter().map(|s| Site { id: s.id.clone(), position: Vector3::from(s.position_n) }).collect();
    let (mut training, mut scored) = (Vec::new(), Vec::new());
    for site in &sites {
        let bias = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * 0.3;
        for (phase, reps) in [("registration", 2), ("verification", 3)] {
            for rep in 1..=reps {
                let noise = Vector3::new(stream.normal(), stream.normal(), stream.normal()) * 0.05;
                let seating = Seating {
                    robot: 0,
                    phase: phase.into(),
                    site: site.id.as_str().into(),
                    rep,
                    position: apply(&to_r, &(site.position + bias + noise)),
                    orientation: None,
                };
                if phase == "registration" { training.push(seating) } else { scored.push(seating) }
            }
        }
    }
    SweepInput {
        id: id.into(),
        method,
        pool: sites.iter().filter(|s| POOL.contains(&s.id.as_str())).cloned().collect(),
        training: training.into_iter().filter(|s| POOL.contains(&s.site.as_str())).collect(),
        sites,
        scored,
        sizes,
        max_subsets: 1000,
        seed: 5,
        fle_sq_mm2: None,
        row_details: true,
        resamples: 200,
        confidence: 0.95,
    }
}

fn score(mean_mm: f64) -> ScoreSummary {
    ScoreSummary { n: 10, mean_mm, max_mm: 2.0 * mean_mm }
}

/// The example model with a least-squares and a three-point sweep, and held-out scores
/// of two variants (the figures mark them).
fn model_with_sweeps() -> ReportModel {
    let mut model = ReportModel::example();
    for (id, method, sizes) in [("ls", SweepMethod::LeastSquares, vec![3, 4, 5]), ("order", SweepMethod::ThreePoint, vec![3])] {
        let result = sweep(&input(&model, id, method, sizes)).unwrap();
        model.sweeps.push(SweepInfo::of(&result));
    }
    let row = |variant: &str, held: f64| {
        let v = model.variants.iter().find(|v| v.id == variant).unwrap();
        HeldoutRow {
            variant: v.id.clone(),
            label: v.label.clone(),
            training_sites: v.training_sites.clone(),
            in_sample: score(0.8 * held),
            held_out_sites: Some(score(held)),
            loso: None,
            loso_reason: Some("three-point cannot refit".into()),
            loso_sites: Vec::new(),
        }
    };
    model.heldout = Some(Heldout { rows: vec![row("large-3pt", 0.61), row("large-5pt", 0.43)] });
    model
}

/// Text as the template's escaping writes it.
fn escaped(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&#x27;").replace('/', "&#x2f;")
}

#[test]
fn the_section_quotes_the_summary() {
    let model = model_with_sweeps();
    let rendered = render(&model).unwrap();
    let html = &rendered.index_html;
    let quotes = |text: &str| html.contains(&escaped(text));
    assert!(html.contains("<section id=\"sweeps\">") && html.contains("href=\"#sweeps\""));
    // After "How sure" and before what follows it.
    let at = |needle: &str| html.find(needle).unwrap_or_else(|| panic!("{needle} missing"));
    assert!(at("<section id=\"sureness\">") < at("<section id=\"sweeps\">"));
    assert!(at("<section id=\"sweeps\">") < at("<footer>"));

    let ls = &model.sweeps[0].summary;
    let knee = ls.knee.as_ref().unwrap();
    let median = |size: usize| fixed(ls.sizes.iter().find(|z| z.size == size).unwrap().median_mm.unwrap(), 3);
    let largest = ls.sizes.last().unwrap().size;
    if knee.size < largest {
        assert!(
            quotes(&format!(
                "with {} sites the median held-out error ({} mm) is within 5 % of that with {largest} sites ({} mm)",
                knee.size,
                median(knee.size),
                median(largest)
            )),
            "knee"
        );
    } else {
        assert!(quotes(&format!("no smaller training set comes within 5 % of the median with {largest} sites ({} mm", median(largest))), "knee");
    }

    let effect = model.sweeps[1].summary.order_effect.as_ref().unwrap();
    let l = &effect.largest;
    assert!(quotes(&format!(
        "The order of the three points matters{}: over the {} triples",
        if effect.median_ratio < ORDER_MATTERS { " little for most triples" } else { "" },
        effect.sets
    )));
    assert!(quotes(&format!(
        "the worst of the six orders has a median {} times the held-out error of the best, up to {} times for {} \
         (best order {} at {} mm, worst {} at {} mm)",
        fixed(effect.median_ratio, 2),
        fixed(effect.max_ratio, 2),
        l.sites.join(", "),
        l.best.sites.join(", "),
        fixed(l.best.mean_mm, 3),
        l.worst.sites.join(", "),
        fixed(l.worst.mean_mm, 3)
    )));
    match effect.winning_rule() {
        Some(r) => assert!(quotes(&format!("One ordering rule wins consistently: “{}”", r.rule))),
        None => assert!(quotes("No ordering rule by the triangle's shape wins consistently")),
    }
    // Conclusion 3 over every triangle, from the three-point sweep.
    let three = &model.sweeps[1].summary.sizes[0];
    let rank = &three.spearman_diagonal;
    let ci = rank.ci.unwrap();
    assert!(quotes(&format!("Spearman's rho = {} [{}, {}] (site-block bootstrap, p ", fixed(rank.rho.unwrap(), 3), fixed(ci[0], 3), fixed(ci[1], 3))));
    assert!(quotes(&format!("over the {} triples (each triple's orders averaged", rank.patterns)));
    // The least-squares sweep reads its sizes with Holm over them.
    let tested = ls.sizes.iter().filter(|z| z.spearman_diagonal.p_holm.is_some()).count();
    assert!(quotes(&format!("by a site-block bootstrap at α = 0.050, Holm over the {tested} sizes tested")));

    // A table per sweep, its figures, and the snippets.
    assert!(html.contains("id=\"tab-sweep-ls\"") && html.contains("id=\"tab-sweep-order\""));
    let names: Vec<&str> = rendered.figures.iter().map(|f| f.file_name.as_str()).filter(|n| n.starts_with("sweep-")).collect();
    assert_eq!(names, ["sweep-ls-sizes.svg", "sweep-order-diagonal.svg"]);
    let sizes = rendered.figures.iter().find(|f| f.file_name == "sweep-ls-sizes.svg").unwrap();
    assert!(sizes.svg.contains("Large 3-point (3 sites)") && sizes.svg.contains("Large 5-point (5 sites)"), "the variants are marked");
    assert!(sizes.caption.contains("scored on the experiment's own evaluation selection"));
    let best = ls.sizes[0].best.as_ref().unwrap();
    assert!(quotes(&format!("label = \"Best 3-site least squares (honest held-out {} mm)\"", fixed(best.honest_mean_mm.unwrap(), 3))));
    assert!(html.contains("nested leave-one-site-out"));

    let dom = parse(html);
    assert!(dom.errors.borrow().is_empty(), "{:?}", dom.errors.borrow());
    assert_eq!(count_elements(&dom, "svg"), rendered.figures.len());
    assert_eq!(count_elements(&dom, "pre"), 2);
    assert!(!html.contains("NaN") && !html.contains("inf"));
}

#[test]
fn a_model_without_sweeps_renders_no_section() {
    let rendered = render(&ReportModel::example()).unwrap();
    assert!(!rendered.index_html.contains("<section id=\"sweeps\">") && !rendered.index_html.contains("href=\"#sweeps\""));
    assert!(!rendered.figures.iter().any(|f| f.file_name.starts_with("sweep-")));
    assert!(build(&ReportModel::example()).is_none());
}

#[test]
fn the_knee_reads_as_the_summary_says() {
    let mut model = model_with_sweeps();
    let s = &mut model.sweeps[0].summary;
    for (z, median) in s.sizes.iter_mut().zip([0.9, 0.62, 0.6]) {
        z.median_mm = Some(median);
    }
    s.knee.as_mut().unwrap().size = 4;
    let view = build(&model).unwrap();
    assert!(
        view.plain.contains(&"Least squares (ls): with 4 sites the median held-out error (0.620 mm) is within 5 % of that with 5 sites (0.600 mm); with 3 sites it is 0.900 mm.".to_string()),
        "{:?}",
        view.plain
    );
    model.sweeps[0].summary.knee.as_mut().unwrap().size = 5;
    let view = build(&model).unwrap();
    assert!(
        view.plain[0].contains(
            "still falls at the largest size: no smaller training set comes within 5 % of the median with 5 sites (0.600 mm; with 4 sites it is 0.620 mm"
        ),
        "{}",
        view.plain[0]
    );
}

#[test]
fn a_rule_that_wins_is_named_with_its_share() {
    let mut model = model_with_sweeps();
    let effect = model.sweeps[1].summary.order_effect.as_mut().unwrap();
    effect.rules[2].best_fraction = 0.62;
    effect.rules[2].median_ratio_to_best = 1.001;
    let rule = effect.rules[2].rule.clone();
    let view = build(&model).unwrap();
    let expected = format!("One ordering rule wins consistently: “{rule}” picks the best of the six orders in 62 % of the triples (1 in 6, 17 %, by chance)");
    assert!(view.plain.iter().any(|l| l.starts_with(&expected)), "{:?}", view.plain);
}

#[test]
fn the_snippets_read_back_as_variants_in_fit_order() {
    #[derive(serde::Deserialize)]
    struct File {
        variant: Vec<Variant>,
    }
    #[derive(serde::Deserialize)]
    struct Variant {
        id: String,
        label: String,
        method: String,
        sites: Vec<String>,
    }
    let model = model_with_sweeps();
    let view = build(&model).unwrap();
    for (block, sweep) in view.sweeps.iter().zip(&model.sweeps) {
        let file: File = toml::from_str(&block.snippet).unwrap();
        assert_eq!(file.variant.len(), sweep.summary.sizes.len());
        for (v, z) in file.variant.iter().zip(&sweep.summary.sizes) {
            let best = z.best.as_ref().unwrap();
            assert_eq!(v.sites, best.sites);
            assert_eq!(v.method, sweep.summary.method);
            assert_eq!(v.id, format!("{}-best-{}", sweep.summary.id, z.size));
            match best.honest_mean_mm {
                Some(h) => assert!(v.label.ends_with(&format!("(honest held-out {} mm)", fixed(h, 3))), "{}", v.label),
                None => assert!(v.label.contains("no honest figure")),
            }
        }
    }
    assert_eq!(toml_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
}

#[test]
fn a_nan_in_a_sweep_is_an_error() {
    let mut model = model_with_sweeps();
    model.sweeps[0].points[2].mean_mm = f64::NAN;
    let message = render(&model).unwrap_err().to_string();
    assert!(message.contains("sweep `ls`"), "{message}");
    let mut model = model_with_sweeps();
    model.sweeps[0].summary.pool.push("S99".into());
    assert!(matches!(render(&model), Err(crate::report::ReportError::UnknownReference { .. })));
}
