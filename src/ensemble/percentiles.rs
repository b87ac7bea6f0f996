//! Where the paper sits among the members (SPEC §18, docs/methods.md "Where the paper sits
//! among the testbeds"): for every published number the members compute, the fraction of
//! members at or below it and its two-sided typicality; over a point's Table II means, one
//! joint typicality calibrated by the members themselves.
//!
//! Everything here reads the members' rows (the numbers of `members.csv`), never the
//! polars frame, so a count over `members.csv` gives the same fractions.

use super::context::EnsembleContext;
use super::member::{MemberRecord, VariantRecord};
use crate::formats::ensemble_summary::{MembersWithout, PaperPercentile, SkippedNumber};

/// Below this typicality a published number lies outside the members' central 95 %.
pub const TYPICAL: f64 = 0.05;

/// Which number of a member's rows a published number is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    /// A column of the variant's row (experiment order).
    Row(usize, Column),
    /// Section V: Pearson r over the variants between successes and max (true) or mean
    /// (false) error.
    Section5 { max: bool },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Column {
    R,
    Mean,
    Variance,
    Max,
    Successes,
    Ps,
}

impl Column {
    fn of(self, row: &VariantRecord) -> Option<f64> {
        match self {
            Column::R => row.r,
            Column::Mean => Some(row.mean_mm),
            Column::Variance => row.variance_mm2,
            Column::Max => Some(row.max_mm),
            Column::Successes => row.successes.map(|s| s as f64),
            // As the paper prints PS, rounded up to 3 decimals: a member with 160 of 160
            // has 0.98145.., the paper's 160 of 160 reads 0.982.
            Column::Ps => row.ps.map(|ps| crate::stats::ps_display(ps).parse().unwrap_or(ps)),
        }
    }
}

/// One number the paper publishes, and where the members have it.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperNumber {
    /// `table1`, `table2`, `table3` or `section5`: where the paper prints it.
    pub table: &'static str,
    /// The variant's id; `None` for Section V's correlations, which span the variants.
    pub variant: Option<String>,
    /// The members-table column (or Section V's field).
    pub field: &'static str,
    pub paper: f64,
    quantity: Quantity,
}

impl PaperNumber {
    /// The member's value; `None` where the member has none (no peg trials, an undefined
    /// correlation) or it is not finite.
    pub fn value(&self, record: &MemberRecord) -> Option<f64> {
        let value = match self.quantity {
            Quantity::Row(i, column) => record.variants.get(i).and_then(|row| column.of(row)),
            Quantity::Section5 { max } => section5_r(record, max),
        };
        value.filter(|v| v.is_finite())
    }

    /// Is this one of the Table II means the joint typicality combines?
    pub fn is_table2_mean(&self) -> bool {
        self.table == "table2" && self.field == "mean_mm"
    }
}

/// Section V as the study computes it, from the member's own rows: Pearson r between each
/// variant's success count and its max (or mean) error over the variants with peg trials.
/// The success fraction m/n the study correlates is a rescaling of m, which r ignores.
fn section5_r(record: &MemberRecord, max: bool) -> Option<f64> {
    let rows: Vec<&VariantRecord> = record.variants.iter().filter(|r| r.successes.is_some()).collect();
    if rows.len() < 3 {
        return None;
    }
    let successes: Vec<f64> = rows.iter().filter_map(|r| r.successes).map(|s| s as f64).collect();
    let errors: Vec<f64> = rows.iter().map(|r| if max { r.max_mm } else { r.mean_mm }).collect();
    crate::stats::pearson(&successes, &errors).ok()?.r
}

/// The members' values of one number, sorted, for counting by bisection.
#[derive(Debug, Clone, PartialEq)]
pub struct Sorted(Vec<f64>);

impl Sorted {
    /// The finite values, sorted.
    pub fn new(values: impl IntoIterator<Item = f64>) -> Sorted {
        let mut values: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
        values.sort_by(f64::total_cmp);
        Sorted(values)
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn at_or_below(&self, x: f64) -> usize {
        self.0.partition_point(|&v| v <= x)
    }

    pub fn at_or_above(&self, x: f64) -> usize {
        self.0.len() - self.0.partition_point(|&v| v < x)
    }

    /// `(F, typicality)` of `x` among the values; `None` without values.
    pub fn place(&self, x: f64) -> Option<(f64, f64)> {
        if self.is_empty() {
            return None;
        }
        let n = self.len() as f64;
        let below = self.at_or_below(x) as f64 / n;
        let above = self.at_or_above(x) as f64 / n;
        Some((below, typicality(below, above)))
    }
}

/// Two-sided: twice the smaller tail, each tail counting the ties, capped at 1. With no
/// tie the tails are F and 1 - F. With ties (success counts are whole numbers: many
/// members have exactly the paper's 160) the value the members most often take is not
/// called atypical merely because every member is "at or below" it.
pub fn typicality(at_or_below: f64, at_or_above: f64) -> f64 {
    (2.0 * at_or_below.min(at_or_above)).min(1.0)
}

/// A published column: table, field, the members' column, the paper's row labels and values.
type PublishedColumn<'a> = (&'static str, &'static str, Column, &'a [String], &'a [f64]);

/// Every number the paper publishes that a member computes, in table order (Table I r;
/// Table II mean and variance; Table III max, successes and PS; Section V's two r), each
/// table's rows in the experiment's variant order; and the published numbers set aside.
/// Table III's mean column repeats Table II's and is not listed twice. Numbers no member
/// computes are moved to the skipped list by [`comparable`].
pub fn paper_numbers(context: &EnsembleContext) -> (Vec<PaperNumber>, Vec<SkippedNumber>) {
    let (mut numbers, mut skipped) = (Vec::new(), Vec::new());
    let Some(p) = &context.published else {
        return (numbers, skipped);
    };
    let columns: [PublishedColumn; 3] = [
        ("table1", "r", Column::R, &p.table1.order, &p.table1.r),
        ("table2", "mean_mm", Column::Mean, &p.table2.order, &p.table2.mean_mm),
        ("table2", "variance_mm2", Column::Variance, &p.table2.order, &p.table2.variance_mm2),
    ];
    let successes: Vec<f64> = p.table3.successes.iter().map(|&s| s as f64).collect();
    let table3: [PublishedColumn; 3] = [
        ("table3", "max_mm", Column::Max, &p.table3.order, &p.table3.max_mm),
        ("table3", "successes", Column::Successes, &p.table3.order, &successes),
        ("table3", "ps", Column::Ps, &p.table3.order, &p.table3.ps),
    ];
    for (table, field, column, order, values) in columns.into_iter().chain(table3) {
        let mut rows: Vec<(Option<usize>, &String, f64)> =
            order.iter().zip(values).map(|(label, &v)| (context.variants.iter().position(|x| &x.label == label), label, v)).collect();
        // Experiment order; rows the experiment does not have last, in the paper's order.
        rows.sort_by_key(|(i, _, _)| i.unwrap_or(usize::MAX));
        for (i, label, paper) in rows {
            match i {
                Some(i) if paper.is_finite() => {
                    numbers.push(PaperNumber { table, variant: Some(context.variants[i].id.clone()), field, paper, quantity: Quantity::Row(i, column) })
                }
                Some(_) => skipped.push(skip(table, Some(label), field, None, "the paper prints no value")),
                None => skipped.push(skip(table, Some(label), field, Some(paper), &format!("the experiment has no variant labelled “{label}”"))),
            }
        }
    }
    for (field, paper, max) in [("r_max_error", p.section5.r_max_error, true), ("r_mean_error", p.section5.r_mean_error, false)] {
        if paper.is_finite() {
            numbers.push(PaperNumber { table: "section5", variant: None, field, paper, quantity: Quantity::Section5 { max } });
        } else {
            skipped.push(skip("section5", None, field, None, "the paper prints no value"));
        }
    }
    (numbers, skipped)
}

fn skip(table: &str, row: Option<&String>, field: &str, paper: Option<f64>, reason: &str) -> SkippedNumber {
    SkippedNumber { table: table.into(), row: row.cloned(), field: field.into(), paper, reason: reason.into() }
}

/// Keeps the numbers some member computes; the others join `skipped`.
pub fn comparable(context: &EnsembleContext, numbers: Vec<PaperNumber>, records: &[MemberRecord], skipped: &mut Vec<SkippedNumber>) -> Vec<PaperNumber> {
    let (kept, dropped): (Vec<PaperNumber>, Vec<PaperNumber>) = numbers.into_iter().partition(|n| records.iter().any(|r| n.value(r).is_some()));
    for n in dropped {
        let row = n.variant.as_deref().map(|v| context.label(v).to_string());
        let reason = match n.table {
            "table3" | "section5" => "no member has it (the experiment has no peg-in-hole trials, or every member's is undefined)",
            _ => "no member has it (undefined on every member)",
        };
        skipped.push(skip(n.table, row.as_ref(), n.field, Some(n.paper), reason));
    }
    kept
}

/// Each number's place among `records`; a number no one of them has is left out.
pub fn percentiles(numbers: &[PaperNumber], records: &[&MemberRecord]) -> Vec<PaperPercentile> {
    numbers
        .iter()
        .filter_map(|n| {
            let (fraction_at_or_below, typicality) = Sorted::new(records.iter().filter_map(|r| n.value(r))).place(n.paper)?;
            Some(PaperPercentile {
                table: n.table.into(),
                variant: n.variant.clone(),
                field: n.field.into(),
                paper: n.paper,
                fraction_at_or_below,
                typicality,
                outside_central_95: typicality < TYPICAL,
            })
        })
        .collect()
}

/// The numbers some of `records` do not have, with how many and why. Section V's r is
/// undefined where every variant has the same success count (typically all at every
/// trial a success): nothing varies to correlate with.
pub fn without_values(numbers: &[PaperNumber], records: &[&MemberRecord]) -> Vec<MembersWithout> {
    numbers
        .iter()
        .filter_map(|n| {
            let missing: Vec<&&MemberRecord> = records.iter().filter(|r| n.value(r).is_none()).collect();
            if missing.is_empty() {
                return None;
            }
            let reason = match n.quantity {
                Quantity::Section5 { .. } => {
                    let common = |r: &MemberRecord| {
                        let mut s = r.variants.iter().filter_map(|v| v.successes);
                        let first = s.next()?;
                        s.all(|x| x == first).then_some(first)
                    };
                    let equal: Vec<u64> = missing.iter().filter_map(|r| common(r)).collect();
                    let mut values = equal.clone();
                    values.sort_unstable();
                    values.dedup();
                    let at = match values.as_slice() {
                        [one] => format!(", all at {one} successes"),
                        _ => String::new(),
                    };
                    let rest = missing.len() - equal.len();
                    format!(
                        "in {} every variant has the same success count{at}, so r is undefined{}",
                        equal.len(),
                        if rest > 0 { format!("; in {rest} fewer than 3 variants have trials or r is otherwise undefined") } else { String::new() }
                    )
                }
                _ => "undefined for these members".to_string(),
            };
            Some(MembersWithout {
                table: n.table.into(),
                variant: n.variant.clone(),
                field: n.field.into(),
                members: missing.len() as u64,
                of: records.len() as u64,
                reason,
            })
        })
        .collect()
}

/// The joint typicality of the paper's vector `paper` (one value per dimension) among
/// `members` (each a vector of the same length): a conformal p-value of the vector's least
/// typical dimension. Each of the n + 1 vectors (the members and the paper) has a profile,
/// its typicalities against the n others sorted from the least typical; the result is the
/// fraction of the n + 1 whose profile is at most the paper's, compared lexicographically
/// (the least typical dimension first, ties by the next), the paper counting itself. Were
/// the paper one more draw of the point's testbed it would be uniform, whatever the
/// dimensions' correlation: below 0.05 in at most 5 % of draws. `None` without members
/// or dimensions.
pub fn joint_typicality(paper: &[f64], members: &[Vec<f64>]) -> Option<f64> {
    let n = members.len();
    if n == 0 || paper.is_empty() {
        return None;
    }
    let dims = paper.len();
    let sorted: Vec<Sorted> = (0..dims).map(|d| Sorted::new(members.iter().map(|m| m[d]))).collect();
    let others = n as f64;
    let profile = |mut typicalities: Vec<f64>| {
        typicalities.sort_by(f64::total_cmp);
        typicalities
    };
    let paper_profile =
        profile((0..dims).map(|d| typicality(sorted[d].at_or_below(paper[d]) as f64 / others, sorted[d].at_or_above(paper[d]) as f64 / others)).collect());
    let as_atypical = members
        .iter()
        .filter(|m| {
            // A member against the n - 1 other members and the paper.
            let member_profile = profile(
                (0..dims)
                    .map(|d| {
                        let (x, p) = (m[d], paper[d]);
                        let below = sorted[d].at_or_below(x) - 1 + usize::from(p <= x);
                        let above = sorted[d].at_or_above(x) - 1 + usize::from(p >= x);
                        typicality(below as f64 / others, above as f64 / others)
                    })
                    .collect(),
            );
            lexicographic(&member_profile, &paper_profile).is_le()
        })
        .count();
    Some((1 + as_atypical) as f64 / (n + 1) as f64)
}

fn lexicographic(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
}

/// The paper's Table II means and each of `records`' (only members with all of them, all
/// finite), as [`joint_typicality`] takes them.
pub fn table2_means(numbers: &[PaperNumber], records: &[&MemberRecord]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let means: Vec<&PaperNumber> = numbers.iter().filter(|n| n.is_table2_mean()).collect();
    let paper = means.iter().map(|n| n.paper).collect();
    let members = records.iter().filter_map(|r| means.iter().map(|n| n.value(r)).collect::<Option<Vec<f64>>>()).collect();
    (paper, members)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force, by the definition: each vector's typicality in each dimension from a
    /// count over every other vector, its profile sorted, profiles compared in order.
    fn joint_by_definition(paper: &[f64], members: &[Vec<f64>]) -> f64 {
        let mut all: Vec<Vec<f64>> = members.to_vec();
        all.push(paper.to_vec());
        let profile = |i: usize| -> Vec<f64> {
            let mut t: Vec<f64> = (0..paper.len())
                .map(|d| {
                    let others: Vec<f64> = all.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, v)| v[d]).collect();
                    let x = all[i][d];
                    let below = others.iter().filter(|&&v| v <= x).count() as f64 / others.len() as f64;
                    let above = others.iter().filter(|&&v| v >= x).count() as f64 / others.len() as f64;
                    (2.0 * below.min(above)).min(1.0)
                })
                .collect();
            t.sort_by(f64::total_cmp);
            t
        };
        let p = profile(all.len() - 1);
        (0..all.len()).filter(|&i| profile(i) <= p).count() as f64 / all.len() as f64
    }

    fn context(variants: &[(&str, &str)]) -> EnsembleContext {
        let published = crate::tables::read_published(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("paper/published.toml")).unwrap();
        EnsembleContext {
            id: "t".into(),
            title: "t".into(),
            ensemble_file: "t.toml".into(),
            testbed: "t".into(),
            experiment: "t".into(),
            regpipe_version: "0".into(),
            fingerprint: String::new(),
            members: 2,
            seeds: crate::formats::ensemble_summary::Seeds { first: 1, count: 2 },
            grid: Vec::new(),
            confidence: 0.95,
            variants: variants
                .iter()
                .map(|(id, label)| super::super::context::VariantName { id: id.to_string(), label: label.to_string(), method: "three-point".into() })
                .collect(),
            table2_order: variants.iter().map(|(id, _)| id.to_string()).collect(),
            conclusions: Vec::new(),
            published: Some(published),
            sweeps: Vec::new(),
            tuned: Vec::new(),
            budget: Vec::new(),
            budget_members: 0,
            peg_trials: true,
            links: Vec::new(),
        }
    }

    fn record(mean_mm: f64, successes: Option<u64>) -> MemberRecord {
        let row = VariantRecord {
            mean_mm,
            variance_mm2: Some(0.1),
            max_mm: 2.0 * mean_mm,
            r: Some(0.5),
            r_significant: true,
            ks_significant: None,
            variance_significant: None,
            mean_significant: None,
            successes,
            ps: successes.map(|s| s as f64 / 200.0),
            ps_significant: None,
            true_mean_mm: Some(mean_mm),
            true_max_mm: Some(2.0 * mean_mm),
        };
        MemberRecord {
            member: 0,
            seed: 1,
            parameters: Vec::new(),
            variants: vec![row.clone(), row],
            verdicts: Vec::new(),
            sweeps: Vec::new(),
            truths: Vec::new(),
            budget: Vec::new(),
            links: Vec::new(),
        }
    }

    #[test]
    fn the_typicality_at_an_end_is_one_when_every_member_ties_and_zero_when_every_member_is_below() {
        // Every member at the paper's 160: F = G = 100 %.
        assert_eq!(Sorted::new([160.0, 160.0, 160.0]).place(160.0), Some((1.0, 1.0)));
        // Every member below the paper's value: F = 100 %, G = 0.
        assert_eq!(Sorted::new([150.0, 155.0, 159.0]).place(160.0), Some((1.0, 0.0)));
        // Without ties it is 2 min(F, 1 - F).
        let (f, t) = Sorted::new([1.0, 2.0, 3.0, 4.0]).place(1.5).unwrap();
        assert_eq!((f, t), (0.25, 0.5));
    }

    #[test]
    fn members_without_section_v_r_are_counted_with_why() {
        let context = context(&[("a", "Small 3-point"), ("b", "Large 3-point"), ("c", "Large 5-point")]);
        let (numbers, _) = paper_numbers(&context);
        let three = |s: [u64; 3]| {
            let mut r = record(0.5, Some(0));
            r.variants = s
                .iter()
                .enumerate()
                .map(|(i, &k)| VariantRecord { successes: Some(k), mean_mm: 0.5 + 0.1 * i as f64, max_mm: 1.0 + 0.3 * i as f64, ..r.variants[0].clone() })
                .collect();
            r
        };
        let records = [three([160, 160, 160]), three([150, 155, 160]), three([160, 160, 160]), three([120, 155, 160])];
        let refs: Vec<&MemberRecord> = records.iter().collect();
        let without = without_values(&numbers, &refs);
        let r: Vec<&MembersWithout> = without.iter().filter(|w| w.table == "section5").collect();
        assert_eq!(r.len(), 2);
        assert_eq!((r[0].members, r[0].of), (2, 4));
        assert_eq!(r[0].reason, "in 2 every variant has the same success count, all at 160 successes, so r is undefined");
        // A number every member has is not listed.
        assert!(without.iter().all(|w| w.table == "section5"), "{without:?}");
    }

    #[test]
    fn numbers_the_ensemble_cannot_compute_are_listed_and_skipped() {
        // An experiment with one of the paper's variants and one of its own.
        let context = context(&[("own", "Own method"), ("small", "Small 3-point")]);
        let (numbers, mut skipped) = paper_numbers(&context);
        // Small 3-point's six numbers and Section V's two.
        let listed: Vec<(&str, &str)> = numbers.iter().map(|n| (n.table, n.field)).collect();
        assert_eq!(
            listed,
            [
                ("table1", "r"),
                ("table2", "mean_mm"),
                ("table2", "variance_mm2"),
                ("table3", "max_mm"),
                ("table3", "successes"),
                ("table3", "ps"),
                ("section5", "r_max_error"),
                ("section5", "r_mean_error")
            ]
        );
        assert!(numbers.iter().filter(|n| n.table != "section5").all(|n| n.variant.as_deref() == Some("small")));
        assert_eq!(numbers[1].paper, 1.006);
        // The other six rows of each of the six columns.
        assert_eq!(skipped.len(), 36);
        assert!(skipped.iter().all(|s| s.reason.starts_with("the experiment has no variant labelled")), "{skipped:?}");
        assert!(skipped.iter().any(|s| s.row.as_deref() == Some("Clustering") && s.field == "ps" && s.paper == Some(0.982)));
        // Members without peg trials: Table III and Section V join the skipped numbers.
        let records = [record(0.9, None), record(1.1, None)];
        let kept = comparable(&context, numbers, &records, &mut skipped);
        assert_eq!(kept.iter().map(|n| n.field).collect::<Vec<_>>(), ["r", "mean_mm", "variance_mm2", "max_mm"]);
        assert_eq!(skipped.len(), 36 + 4);
        assert!(skipped[36..].iter().all(|s| s.reason.contains("no peg-in-hole trials")), "{:?}", &skipped[36..]);
        let places = percentiles(&kept, &records.iter().collect::<Vec<_>>());
        // Paper 1.006 between the members' 0.9 and 1.1: F = 1/2.
        assert_eq!((places[1].field.as_str(), places[1].fraction_at_or_below, places[1].typicality), ("mean_mm", 0.5, 1.0));
        let json = serde_json::to_string(&places[1]).unwrap();
        assert!(json.starts_with("{\"table\":\"table2\",\"variant\":\"small\",\"field\":\"mean_mm\",\"paper\":1.006,\"fraction_at_or_below\":0.5,\"typicality\":1.0,\"outside_central_95\":false}"), "{json}");
    }

    #[test]
    fn the_median_is_typical_and_below_every_member_is_not() {
        // Even count, the paper between the two middle values: F = 1/2 exactly.
        let even = Sorted::new([0.4, 0.1, 0.3, 0.2]);
        assert_eq!(even.place(0.25), Some((0.5, 1.0)));
        // Odd count, the paper equal to the middle member: both tails hold it, 3/5 each.
        let odd = Sorted::new([0.5, 0.1, 0.3, 0.2, 0.4]);
        assert_eq!(odd.place(0.3), Some((0.6, 1.0)));
        // Below every member: F = 0, typicality 0, outside the central 95 %.
        let (f, t) = odd.place(0.05).unwrap();
        assert_eq!((f, t), (0.0, 0.0));
        assert!(t < TYPICAL);
        // Above every member: F = 1, typicality 0.
        assert_eq!(odd.place(0.9), Some((1.0, 0.0)));
        assert_eq!(Sorted::new([]).place(0.3), None);
        assert_eq!(Sorted::new([f64::NAN, 1.0]).len(), 1);
    }

    #[test]
    fn ties_count_in_both_tails() {
        // 160 successes where most members have 160: typical, not "above 100 %".
        let successes = Sorted::new([158.0, 159.0, 160.0, 160.0, 160.0, 160.0, 160.0, 160.0, 160.0, 160.0]);
        assert_eq!(successes.place(160.0), Some((1.0, 1.0)));
        // Without a tie, 2 min(F, 1 - F).
        let (f, t) = successes.place(159.5).unwrap();
        assert_eq!((f, t), (0.2, 0.4));
        // The central 95 % boundary: F = 0.025 is typicality 0.05, inside; below it, outside.
        let forty: Vec<f64> = (0..40).map(f64::from).collect();
        let s = Sorted::new(forty);
        let (f, t) = s.place(0.5).unwrap();
        assert_eq!((f, t), (0.025, 0.05));
        assert!(t >= TYPICAL);
        let (_, t) = s.place(-0.5).unwrap();
        assert!(t < TYPICAL);
    }

    #[test]
    fn fractions_match_scipy_percentileofscore() {
        let reference: serde_json::Value = serde_json::from_str(include_str!("../../tests/fixtures/stats/reference.json")).unwrap();
        let cases = reference["percentileofscore"].as_array().expect("reference.json has the percentileofscore vectors");
        assert!(cases.len() >= 4);
        for case in cases {
            let x: Vec<f64> = case["x"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let sorted = Sorted::new(x.iter().copied());
            for s in case["scores"].as_array().unwrap() {
                let score = s["score"].as_f64().unwrap();
                let (f, t) = sorted.place(score).unwrap();
                let weak = s["weak"].as_f64().unwrap() / 100.0;
                let at_or_above = 1.0 - s["strict"].as_f64().unwrap() / 100.0;
                assert!((f - weak).abs() <= 1e-12, "{} {score}: F {f}, scipy {weak}", case["name"]);
                assert!((t - (2.0 * weak.min(at_or_above)).min(1.0)).abs() <= 1e-12, "{} {score}", case["name"]);
                assert!((t - s["typicality"].as_f64().unwrap()).abs() <= 1e-12, "{} {score}", case["name"]);
            }
        }
    }

    #[test]
    fn the_joint_typicality_is_its_definition() {
        // A small correlated cloud from a fixed sequence, and papers inside, at the edge
        // and outside it.
        let members: Vec<Vec<f64>> = (0..23)
            .map(|i| {
                let u = ((i as f64 * 0.618_033_988_75) % 1.0) * 2.0 - 1.0;
                let w = ((i as f64 * 0.414_213_562_37) % 1.0) * 2.0 - 1.0;
                vec![0.5 + 0.2 * u, 0.4 + 0.15 * u + 0.05 * w, 0.3 + 0.1 * w]
            })
            .collect();
        for paper in [vec![0.5, 0.4, 0.3], vec![0.69, 0.4, 0.3], members[4].clone(), vec![0.1, 0.4, 0.3], vec![0.5, 0.4, 0.45]] {
            let joint = joint_typicality(&paper, &members).unwrap();
            assert!((joint - joint_by_definition(&paper, &members)).abs() < 1e-15, "{paper:?}: {joint}");
        }
        // Below every member in one dimension, central in the others: as atypical are
        // only the members at an extreme of some dimension (typicality 0 too) whose next
        // typicality is no higher, 3 of them, and the paper: 4 of the 24.
        let outside = joint_typicality(&[0.1, 0.4, 0.3], &members).unwrap();
        assert_eq!(outside, 4.0 / 24.0);
        assert_eq!(joint_typicality(&[0.5, 0.4, 0.3], &members), Some(1.0));
        assert_eq!(joint_typicality(&[0.1], &[]), None);
        assert_eq!(joint_typicality(&[], &members), None);
    }
}
