//! Truth in every member (SPEC §22): the same fits scored without seating noise. Without
//! seating noise the truth is the study's own errors; on a testbed where the large pattern
//! is better by construction conclusion 3 is true in every member; and the summary's
//! detection and false-support rates are the counts of `members.csv`.

use std::collections::BTreeMap;
use std::path::Path;

use regpipe::ensemble::{self, Ensemble, MemberRecord, study_member};
use regpipe::formats::ensemble_summary::{Rate, Summary};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tase2018() -> Ensemble {
    Ensemble::load(&root().join("experiments/tase2018-ensemble.toml")).unwrap()
}

#[test]
fn without_seating_noise_the_truth_is_the_study_itself() {
    let mut ensemble = tase2018();
    ensemble.testbed.errors.seating_mm = 0.0;
    ensemble.testbed.errors.encoder_rad = 0.0;
    let spec = ensemble.member(0);
    let record = study_member(&ensemble, &spec).unwrap().record(&spec);
    assert_eq!(record.variants.len(), 7);
    for (i, v) in record.variants.iter().enumerate() {
        let (true_mean, true_max) = (v.true_mean_mm.unwrap(), v.true_max_mm.unwrap());
        assert!((true_mean - v.mean_mm).abs() < 1e-12, "variant {i}: true {true_mean} against {}", v.mean_mm);
        assert!((true_max - v.max_mm).abs() < 1e-12, "variant {i}: true max {true_max} against {}", v.max_mm);
    }
    assert_eq!(record.truths.len(), 4);
}

/// The summary of `ensemble`'s first `count` members, computed in memory.
fn summary_of(mut ensemble: Ensemble, count: u64) -> (Summary, Vec<MemberRecord>) {
    ensemble.seeds.count = count;
    let context = ensemble::context(&ensemble).unwrap();
    let members: Vec<u64> = (0..ensemble.members()).collect();
    let mut records = Vec::new();
    ensemble::compute_members(&ensemble, &members, Some(2), true, |r| {
        records.push(r);
        Ok(())
    })
    .unwrap();
    (ensemble::outputs(&context, &records).unwrap().summary, records)
}

#[test]
fn where_the_large_pattern_is_better_by_construction_conclusion_3_is_always_true() {
    // No bow and no arm error: the only systematic errors are each site's own collimator
    // and height offsets, which a three-point fit on the small corner triangle turns into
    // a rotation and extrapolates across the plate, and the wide triangle averages.
    let mut ensemble = tase2018();
    let e = &mut ensemble.testbed.errors;
    (e.bow_mm, e.joint_offset_rad, e.link_length_mm, e.twist_rad, e.tool_offset_mm) = (0.0, 0.0, 0.0, 0.0, 0.0);
    (e.collimator_mm, e.flatness_mm) = (0.3, 0.3);
    let (summary, records) = summary_of(ensemble, 3);
    let three = &summary.all.verdicts[2];
    assert_eq!(three.number, 3);
    let true_rate = three.true_rate.as_ref().unwrap();
    assert_eq!((true_rate.count, true_rate.of), (3, 3), "{three:?}");
    assert!(three.false_support_rate.is_none(), "false in no member: no rate");
    let detected = three.detection_rate.as_ref().unwrap();
    assert_eq!(detected.of, 3);
    // Conclusion 4 has no noise-free truth: none of its truth rates is given.
    let four = &summary.all.verdicts[3];
    assert!(four.true_rate.is_none() && four.detection_rate.is_none() && four.false_support_rate.is_none() && four.contradicted_when_true.is_none());
    for r in &records {
        // Small 3-point (first) is worse than Large 3-point (second) without noise too.
        assert!(r.variants[0].true_mean_mm.unwrap() > r.variants[1].true_mean_mm.unwrap(), "member {}", r.member);
    }
}

/// `count` of `of`, as the summary writes it.
fn assert_rate(rate: Option<&Rate>, count: u64, of: u64, what: &str) {
    match rate {
        Some(r) => assert_eq!((r.count, r.of), (count, of), "{what}"),
        None => assert_eq!(of, 0, "{what}: no rate, but {of} members to count"),
    }
}

#[test]
fn the_committed_rates_are_the_counts_of_members_csv() {
    let report = root().join("reports/tase2018-ensemble");
    let csv = std::fs::read_to_string(report.join("members.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    // One (verdict, truth) per member and conclusion: every variant's row repeats them.
    let mut per_member: BTreeMap<&str, Vec<(&str, &str)>> = BTreeMap::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        per_member
            .entry(cells[column("member")])
            .or_insert_with(|| (1..=4).map(|k| (cells[column(&format!("verdict_{k}"))], cells[column(&format!("truth_{k}"))])).collect());
    }
    assert_eq!(per_member.len(), 1000);
    let summary: Summary = serde_json::from_str(&std::fs::read_to_string(report.join("summary.json")).unwrap()).unwrap();
    for (k, v) in summary.all.verdicts.iter().enumerate() {
        let count = |keep: &dyn Fn(&str, &str) -> bool| per_member.values().filter(|c| keep(c[k].0, c[k].1)).count() as u64;
        let is_true = count(&|_, t| t == "true");
        let is_false = count(&|_, t| t == "false");
        assert_eq!(is_true + is_false + count(&|_, t| t == "undefined"), 1000, "conclusion {}: truth cells", v.number);
        assert_rate(v.true_rate.as_ref(), is_true, is_true + is_false, "true_rate");
        assert_rate(v.detection_rate.as_ref(), count(&|s, t| s == "supported" && t == "true"), is_true, "detection_rate");
        assert_rate(v.false_support_rate.as_ref(), count(&|s, t| s == "supported" && t == "false"), is_false, "false_support_rate");
        assert_rate(v.contradicted_when_true.as_ref(), count(&|s, t| s == "contradicted" && t == "true"), is_true, "contradicted_when_true");
    }
    // Conclusions 1-3 have a truth in every member; conclusion 4 in none.
    assert!(summary.all.verdicts[..3].iter().all(|v| v.true_rate.as_ref().is_some_and(|r| r.of == 1000)));
    assert!(summary.all.verdicts[3].true_rate.is_none());
}
