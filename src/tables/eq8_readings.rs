//! Which reading of eq. (8) makes the paper's annealing results typical (docs/methods.md,
//! "Readings of eq. (8)"). The same study run on the same testbeds twice, once with each
//! annealing variant's cost over its base's training sites and once over every training
//! site (`cost_sites`): for each contrast involving an annealing variant, where the
//! paper's difference in Table II mean error sits among the members' differences, and
//! for each annealing variant, where the paper's mean sits among the members' means.
//!
//! "Typical" is the ensembles' own definition (`ensemble::percentiles`): the paper's value
//! is inside the central 95 % of the members', typicality 2 min(F≤, F≥) ≥ 0.05.

use serde::{Deserialize, Serialize};

use crate::experiment::{MethodPlan, VariantPlan};
use crate::formats::ensemble_summary::PaperEffect;
use crate::stats::bootstrap::quantile_linear;
use crate::tables::Published;

/// Typicality at or above this is "inside the central 95 %" (the ensembles' `TYPICAL`).
pub const TYPICAL: f64 = 0.05;

/// What the node computes from: each ensemble's per-member Table II means and the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Eq8ReadingsInput {
    /// The experiment's own reading (`[report] ensemble`) first, then the other.
    pub readings: Vec<ReadingMembers>,
    /// Each contrast to place: `a` an annealing variant, `b` the variant it is compared with.
    pub contrasts: Vec<SaContrast>,
    /// The annealing variants and the paper's Table II means.
    pub means: Vec<SaMean>,
}

/// One ensemble: its reading of eq. (8) and its members' mean errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadingMembers {
    /// `"base"` or `"training"` (`cost_sites`).
    pub cost_sites: String,
    /// The folder, as the report names it.
    pub folder: String,
    /// Per variant, every member's Table II mean error (mm), in member order.
    pub variants: Vec<MemberMeans>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberMeans {
    pub variant: String,
    pub mean_mm: Vec<f64>,
}

/// The paper's gain of `a` over `b`: b's published mean minus a's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SaContrast {
    pub a: String,
    pub a_label: String,
    pub b: String,
    pub b_label: String,
    pub paper_diff_mm: f64,
    /// Why it is compared: "the annealing's gain on its base", "against a plain fit of as
    /// many sites", "table2 star".
    pub source: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SaMean {
    pub variant: String,
    pub label: String,
    pub paper_mm: f64,
}

/// `tables/eq8_readings.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Eq8Readings {
    pub readings: Vec<ReadingCount>,
    pub effects: Vec<EffectRow>,
    pub means: Vec<MeanRow>,
    /// The reading under which more of the paper's numbers above are typical; `None`
    /// when the two make as many typical.
    pub favoured: Option<String>,
    /// The reading in one sentence, as the report shows it.
    pub reading: String,
}

/// How many of the paper's annealing numbers one reading makes typical.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadingCount {
    pub cost_sites: String,
    pub folder: String,
    pub members: u64,
    pub typical_effects: usize,
    pub effects: usize,
    pub typical_means: usize,
    pub means: usize,
    /// The numbers outside the central 95 % under this reading, as the table names them.
    pub outside: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectRow {
    pub a: String,
    pub a_label: String,
    pub b: String,
    pub b_label: String,
    pub paper_diff_mm: f64,
    pub source: String,
    /// One per reading, in the readings' order.
    pub under: Vec<Place>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeanRow {
    pub variant: String,
    pub label: String,
    pub paper_mm: f64,
    pub under: Vec<Place>,
}

/// Where the paper's value sits among one reading's members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Place {
    pub cost_sites: String,
    /// Members with a value (difference or mean).
    pub members: u64,
    /// Share of members whose value is at least the paper's.
    pub fraction_at_least: f64,
    pub fraction_at_or_below: f64,
    /// The members' median (linear interpolation, as `paper_effects`).
    pub median_mm: f64,
    /// 2 min(F≤, F≥), at most 1.
    pub typicality: f64,
    /// typicality ≥ `TYPICAL`: inside the central 95 % of the members.
    pub typical: bool,
}

/// The contrasts and means to place, from the experiment's variants and the paper's
/// Table II: each annealing variant against every plain variant (neither annealing nor a
/// refinement) with as many training sites as its base, its base first; then the pairs
/// the paper stars that involve an annealing variant (`star_effects`, the first
/// ensemble's `paper_effects`); each annealing variant's mean. Pairs without a published
/// mean are left out.
pub fn to_place(variants: &[VariantPlan], published: &Published, star_effects: &[PaperEffect]) -> (Vec<SaContrast>, Vec<SaMean>) {
    let label = |id: &str| variants.iter().find(|v| v.id == id).map_or_else(|| id.to_string(), |v| v.label.clone());
    let paper = |id: &str| {
        let l = label(id);
        published.table2.order.iter().position(|o| *o == l).and_then(|i| published.table2.mean_mm.get(i).copied())
    };
    let annealing = |id: &str| variants.iter().any(|v| v.id == id && matches!(v.method, MethodPlan::Annealing { .. }));
    let mut contrasts: Vec<SaContrast> = Vec::new();
    let mut push = |a: &str, b: &str, source: &str| {
        if contrasts.iter().any(|c| c.a == a && c.b == b) {
            return;
        }
        if let (Some(pa), Some(pb)) = (paper(a), paper(b)) {
            contrasts.push(SaContrast { a: a.into(), a_label: label(a), b: b.into(), b_label: label(b), paper_diff_mm: pb - pa, source: source.into() });
        }
    };
    for v in variants {
        let MethodPlan::Annealing { base, .. } = &v.method else { continue };
        let Some(base_plan) = variants.iter().find(|b| b.id == *base) else { continue };
        push(&v.id, base, "the annealing’s gain on its base");
        for other in variants.iter().filter(|o| o.method.base().is_none() && o.id != *base && o.sites.len() == base_plan.sites.len()) {
            push(&v.id, &other.id, "against the other plain fit of as many sites");
        }
    }
    for e in star_effects.iter().filter(|e| e.source.split("; ").any(|s| s == "table2 star") && (annealing(&e.a) || annealing(&e.b))) {
        push(&e.a, &e.b, "a Table II pair the paper stars");
    }
    let means = variants
        .iter()
        .filter(|v| matches!(v.method, MethodPlan::Annealing { .. }))
        .filter_map(|v| Some(SaMean { variant: v.id.clone(), label: v.label.clone(), paper_mm: paper(&v.id)? }))
        .collect();
    (contrasts, means)
}

/// The place of `paper` among `values` (finite ones); `None` without any.
fn place(cost_sites: &str, values: &[f64], paper: f64) -> Option<Place> {
    let values: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let median_mm = quantile_linear(&values, 0.5).ok()?;
    let n = values.len() as f64;
    let at_least = values.iter().filter(|&&v| v >= paper).count() as f64 / n;
    let at_or_below = values.iter().filter(|&&v| v <= paper).count() as f64 / n;
    let typicality = (2.0 * at_or_below.min(at_least)).min(1.0);
    Some(Place {
        cost_sites: cost_sites.to_string(),
        members: values.len() as u64,
        fraction_at_least: at_least,
        fraction_at_or_below: at_or_below,
        median_mm,
        typicality,
        typical: typicality >= TYPICAL,
    })
}

impl ReadingMembers {
    fn means(&self, variant: &str) -> Option<&[f64]> {
        self.variants.iter().find(|v| v.variant == variant).map(|v| v.mean_mm.as_slice())
    }

    /// b − a per member: a's gain over b.
    fn gains(&self, a: &str, b: &str) -> Option<Vec<f64>> {
        let (a, b) = (self.means(a)?, self.means(b)?);
        Some(a.iter().zip(b).map(|(a, b)| b - a).collect())
    }

    fn members(&self) -> u64 {
        self.variants.first().map_or(0, |v| v.mean_mm.len() as u64)
    }
}

/// The node: every contrast and mean placed under every reading, counted, and the reading
/// named under which more of them are typical.
pub fn eq8_readings(input: &Eq8ReadingsInput) -> Eq8Readings {
    let effects: Vec<EffectRow> = input
        .contrasts
        .iter()
        .filter_map(|c| {
            let under: Option<Vec<Place>> = input.readings.iter().map(|r| place(&r.cost_sites, &r.gains(&c.a, &c.b)?, c.paper_diff_mm)).collect();
            Some(EffectRow {
                a: c.a.clone(),
                a_label: c.a_label.clone(),
                b: c.b.clone(),
                b_label: c.b_label.clone(),
                paper_diff_mm: c.paper_diff_mm,
                source: c.source.clone(),
                under: under?,
            })
        })
        .collect();
    let means: Vec<MeanRow> = input
        .means
        .iter()
        .filter_map(|m| {
            let under: Option<Vec<Place>> = input.readings.iter().map(|r| place(&r.cost_sites, r.means(&m.variant)?, m.paper_mm)).collect();
            Some(MeanRow { variant: m.variant.clone(), label: m.label.clone(), paper_mm: m.paper_mm, under: under? })
        })
        .collect();
    let readings: Vec<ReadingCount> = input
        .readings
        .iter()
        .enumerate()
        .map(|(i, r)| ReadingCount {
            cost_sites: r.cost_sites.clone(),
            folder: r.folder.clone(),
            members: r.members(),
            typical_effects: effects.iter().filter(|e| e.under[i].typical).count(),
            effects: effects.len(),
            typical_means: means.iter().filter(|m| m.under[i].typical).count(),
            means: means.len(),
            outside: effects
                .iter()
                .filter(|e| !e.under[i].typical)
                .map(|e| format!("{} over {}", e.a_label, e.b_label))
                .chain(means.iter().filter(|m| !m.under[i].typical).map(|m| format!("{} mean", m.label)))
                .collect(),
        })
        .collect();
    let score = |r: &ReadingCount| r.typical_effects + r.typical_means;
    let best = readings.iter().map(score).max().unwrap_or(0);
    let favoured = match readings.iter().filter(|r| score(r) == best).collect::<Vec<_>>().as_slice() {
        [one] if readings.len() > 1 => Some(one.cost_sites.clone()),
        _ => None,
    };
    let reading = sentence(&readings, favoured.as_deref());
    Eq8Readings { readings, effects, means, favoured, reading }
}

/// The cost points of a reading, in words.
pub fn reading_words(cost_sites: &str) -> &'static str {
    match cost_sites {
        "training" => "over every training site",
        _ => "over its base’s training sites",
    }
}

fn sentence(readings: &[ReadingCount], favoured: Option<&str>) -> String {
    let counts: Vec<String> = readings
        .iter()
        .map(|r| {
            let outside = if r.outside.is_empty() { String::new() } else { format!(" (outside: {})", r.outside.join(", ")) };
            format!(
                "with the annealing’s cost {} ({}), {} of the paper’s {} differences and {} of its {} means are typical{outside}",
                reading_words(&r.cost_sites),
                r.folder,
                r.typical_effects,
                r.effects,
                r.typical_means,
                r.means
            )
        })
        .collect();
    let verdict = match favoured {
        Some(f) => format!("the testbeds favour the cost {}", reading_words(f)),
        None => "neither reading makes more of them typical".to_string(),
    };
    let mut text = counts.join("; ");
    if let Some(first) = text.get(..1) {
        text = first.to_uppercase() + &text[1..];
    }
    format!("{text}: {verdict} (typical: inside the central 95 % of the testbeds).")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(cost_sites: &str, base: &[f64], sa: &[f64]) -> ReadingMembers {
        ReadingMembers {
            cost_sites: cost_sites.into(),
            folder: format!("reports/{cost_sites}"),
            variants: vec![MemberMeans { variant: "b".into(), mean_mm: base.to_vec() }, MemberMeans { variant: "sa".into(), mean_mm: sa.to_vec() }],
        }
    }

    fn input(readings: Vec<ReadingMembers>) -> Eq8ReadingsInput {
        Eq8ReadingsInput {
            readings,
            contrasts: vec![SaContrast { a: "sa".into(), a_label: "SA".into(), b: "b".into(), b_label: "B".into(), paper_diff_mm: 0.4, source: "gain".into() }],
            means: vec![SaMean { variant: "sa".into(), label: "SA".into(), paper_mm: 0.605 }],
        }
    }

    /// 100 members: base 1.0 each; SA gains 0.00..0.99 under one reading (the paper's 0.4
    /// typical), 0.000..0.099 under the other (0.4 beyond every member).
    fn pair() -> (ReadingMembers, ReadingMembers) {
        let base = vec![1.0; 100];
        let wide: Vec<f64> = (0..100).map(|i| 1.0 - f64::from(i) / 100.0).collect();
        let narrow: Vec<f64> = (0..100).map(|i| 1.0 - f64::from(i) / 1000.0).collect();
        (reading("base", &base, &narrow), reading("training", &base, &wide))
    }

    #[test]
    fn names_the_reading_that_makes_the_paper_typical() {
        let (narrow, wide) = pair();
        let out = eq8_readings(&input(vec![narrow.clone(), wide.clone()]));
        let e = &out.effects[0];
        // Under the base reading no member gains 0.4 mm; under the other, gains 0.40..0.99 do.
        assert_eq!((e.under[0].fraction_at_least, e.under[0].typical), (0.0, false));
        assert!((e.under[1].fraction_at_least - 0.6).abs() < 1e-12 && e.under[1].typical, "{:?}", e.under[1]);
        assert!((e.under[1].median_mm - 0.495).abs() < 1e-12 && (e.under[0].median_mm - 0.0495).abs() < 1e-12);
        // The mean 0.605: at or below it are 60 of the wide members (0.01..0.60), none of
        // the narrow (0.901..1.0).
        assert!((out.means[0].under[1].fraction_at_or_below - 0.6).abs() < 1e-12 && out.means[0].under[1].typical);
        assert!(!out.means[0].under[0].typical);
        assert_eq!(out.favoured.as_deref(), Some("training"));
        assert_eq!(
            (out.readings[0].typical_effects, out.readings[0].typical_means, out.readings[1].typical_effects, out.readings[1].typical_means),
            (0, 0, 1, 1)
        );
        assert!(out.reading.contains("the testbeds favour the cost over every training site"), "{}", out.reading);
        assert_eq!(out.readings[0].outside, ["SA over B", "SA mean"]);
        assert!(out.readings[1].outside.is_empty());
        assert!(out.reading.starts_with("With the annealing’s cost over its base’s training sites (reports/base), 0 of the paper’s 1 differences and 0 of its 1 means are typical (outside: SA over B, SA mean); with the annealing’s cost over every training site (reports/training), 1 of the paper’s 1 differences and 1 of its 1 means are typical: "), "{}", out.reading);
        // The order of the readings does not change which is favoured.
        assert_eq!(eq8_readings(&input(vec![wide.clone(), narrow])).favoured.as_deref(), Some("training"));
        // Two equal readings favour neither.
        let same = eq8_readings(&input(vec![wide.clone(), ReadingMembers { cost_sites: "base".into(), ..wide }]));
        assert_eq!(same.favoured, None);
        assert!(same.reading.contains("neither reading"), "{}", same.reading);
    }

    #[test]
    fn typicality_is_two_sided_and_capped_at_one() {
        let values: Vec<f64> = (1..=40).map(f64::from).collect();
        let p = place("base", &values, 1.0).unwrap();
        assert!((p.typicality - 0.05).abs() < 1e-12 && p.typical, "{p:?}");
        let p = place("base", &values, 0.5).unwrap();
        assert_eq!((p.typicality, p.typical, p.fraction_at_least), (0.0, false, 1.0));
        let p = place("base", &[1.0, 1.0, 1.0], 1.0).unwrap();
        assert_eq!(p.typicality, 1.0);
        assert!(place("base", &[f64::NAN], 1.0).is_none());
    }

    #[test]
    fn a_variant_missing_from_a_reading_leaves_its_rows_out() {
        let (narrow, mut wide) = pair();
        wide.variants.retain(|v| v.variant != "sa");
        let out = eq8_readings(&input(vec![narrow, wide]));
        assert!(out.effects.is_empty() && out.means.is_empty());
        assert_eq!(out.favoured, None);
    }
}
