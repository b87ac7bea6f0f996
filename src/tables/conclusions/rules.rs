//! Which variants each of conclusions 1-3 compares: found by method, training sites and
//! pattern size, never by label.

use std::collections::BTreeSet;

use super::ConclusionVariant;
use super::ConclusionsInput;
use crate::registration::{Method, ScoredSeating};
use crate::tables::Table2Row;
use crate::tables::like_for_like::MIN_SITES;

/// Which contrasts a conclusion compares, or why it has none.
pub(super) type Contrasts<'a> = Result<Vec<(&'a ConclusionVariant, &'a ConclusionVariant)>, String>;

pub(super) struct Claim {
    pub claim: &'static str,
    pub rule: &'static str,
}

pub(super) const MORE_POINTS: Claim = Claim {
    claim: "Adding registration data points reduces registration error.",
    rule: "the direct fit (three-point, combinatorial or least-squares) with the most training sites that leaves at least 3 scored \
           sites neither it nor the largest-pattern three-point fit trained on (where none does, the one with the most training sites) \
           against that three-point fit: lower error where neither trained",
};
pub(super) const LEARNING: Claim = Claim {
    claim: "Applying machine learning or optimization (clustering, SA) to the registration data can give significant gains.",
    rule: "each annealing variant against its base, each clustering variant against the three-point fit with the lowest Table II \
           mean and against the least-squares fit with the most training sites (where there is one): supported when at least one \
           contrast is significantly lower where neither trained and none significantly higher (Holm over these contrasts); \
           contradicted when every contrast is significantly higher or shown smaller than the smallest difference that matters",
};
pub(super) const LARGER: Claim = Claim {
    claim: "Larger registration patterns result in lower registration error.",
    rule: "the three-point fit on the largest pattern against the one on the smallest: lower error where neither trained",
};

/// Every site some variant is scored at.
pub(super) fn scored_sites<'a>(errors: &[&'a [ScoredSeating]]) -> BTreeSet<&'a str> {
    errors.iter().flat_map(|rows| rows.iter()).map(|e| e.site.as_str()).collect()
}

/// The scored sites neither `a` nor `b` trained on.
fn untouched(a: &ConclusionVariant, b: &ConclusionVariant, sites: &BTreeSet<&str>) -> usize {
    sites.iter().filter(|s| !a.training_sites.iter().chain(&b.training_sites).any(|t| t == *s)).count()
}

/// The direct fits with more training sites than `three`, the most first (experiment
/// order among equals).
fn direct_with_more_sites<'a>(input: &'a ConclusionsInput, three: &ConclusionVariant) -> Vec<&'a ConclusionVariant> {
    let mut direct: Vec<&ConclusionVariant> = input
        .variants
        .iter()
        .filter(|v| {
            matches!(v.method, Method::ThreePoint | Method::Combinatorial | Method::LeastSquares) && v.training_sites.len() > three.training_sites.len()
        })
        .collect();
    direct.sort_by_key(|v| std::cmp::Reverse(v.training_sites.len()));
    direct
}

/// A fit on more points against the largest-pattern three-point fit. A fit on every site
/// leaves no site to compare the two at, so the one with the most training sites that
/// leaves at least 3 is taken; where none does, the one with the most (the held-out
/// analysis can still compare it through its refits).
pub(super) fn more_points<'a>(input: &'a ConclusionsInput, sites: &BTreeSet<&str>) -> Contrasts<'a> {
    let Some(three) = three_point_by_extent(input).last().copied() else {
        return Err("no three-point fit to compare with".into());
    };
    let direct = direct_with_more_sites(input, three);
    match direct.iter().find(|v| untouched(v, three, sites) >= MIN_SITES).or(direct.first()) {
        Some(more) => Ok(vec![(more, three)]),
        None => Err("no direct fit with more training sites than a three-point fit".into()),
    }
}

/// What conclusion 1 compares, and what it passed over, in words (no numbers: the
/// evidence quotes only its row's).
pub(super) fn what_more_points_compares(input: &ConclusionsInput, chosen: &[(&ConclusionVariant, &ConclusionVariant)], sites: &BTreeSet<&str>) -> String {
    let Some((more, three)) = chosen.first() else { return String::new() };
    let passed: Vec<&str> = direct_with_more_sites(input, three)
        .into_iter()
        .take_while(|v| v.id != more.id)
        .filter(|v| v.training_sites.len() > more.training_sites.len())
        .map(|v| v.label.as_str())
        .collect();
    let mut text = format!("compared: {} against {}, the largest-pattern three-point fit", more.label, three.label);
    if !passed.is_empty() {
        text += &format!("; {} trained on more sites but leaves too few scored sites that neither it nor {} trained on", passed.join(" and "), three.label);
    }
    if untouched(more, three, sites) < MIN_SITES {
        text += "; no direct fit leaves enough sites untouched by both";
    }
    text
}

/// Each annealing variant against its base, each clustering variant against the best
/// three-point fit (the paper's comparison) and against the least-squares fit with the
/// most training sites (the fit one would use without learning).
pub(super) fn learning_gains<'a>(input: &'a ConclusionsInput, table2: &[Table2Row]) -> Contrasts<'a> {
    let best_three = best_three_point(input, table2);
    let least_squares = input.variants.iter().filter(|v| v.method == Method::LeastSquares).fold(None::<&ConclusionVariant>, |best, v| match best {
        Some(b) if b.training_sites.len() >= v.training_sites.len() => Some(b),
        _ => Some(v),
    });
    let by_id = |id: &str| input.variants.iter().find(|v| v.id == id);
    let contrasts: Vec<(&ConclusionVariant, &ConclusionVariant)> = input
        .variants
        .iter()
        .flat_map(|v| match (v.method, v.base.as_deref()) {
            (Method::Annealing, Some(base)) => by_id(base).map(|b| (v, b)).into_iter().collect(),
            (Method::Clustering, _) => [best_three, least_squares].into_iter().flatten().map(|t| (v, t)).collect(),
            _ => Vec::new(),
        })
        .collect();
    if contrasts.is_empty() { Err("no annealing or clustering variant to compare".into()) } else { Ok(contrasts) }
}

/// The three-point fit with the lowest Table II mean.
fn best_three_point<'a>(input: &'a ConclusionsInput, table2: &[Table2Row]) -> Option<&'a ConclusionVariant> {
    three_point_by_extent(input)
        .into_iter()
        .filter_map(|v| table2.iter().find(|r| r.variant == v.id).map(|r| (v, r)))
        .min_by(|a, b| a.1.mean_mm.total_cmp(&b.1.mean_mm))
        .map(|(v, _)| v)
}

pub(super) fn larger_patterns(input: &ConclusionsInput) -> Contrasts<'_> {
    let three = three_point_by_extent(input);
    match (three.first(), three.last()) {
        (Some(small), Some(large)) if pattern_extent(small) < pattern_extent(large) => Ok(vec![(large, small)]),
        (Some(_), Some(_)) if three.len() > 1 => Err("the three-point variants share one pattern size".into()),
        _ => Err("fewer than two three-point patterns of different size".into()),
    }
}

/// Diagonal of the bounding box of a variant's training sites in N (mm).
fn pattern_extent(variant: &ConclusionVariant) -> f64 {
    let span = |axis: usize| {
        let values = variant.training_n.iter().map(|p| p[axis]);
        let max = values.clone().fold(f64::NEG_INFINITY, f64::max);
        let min = values.fold(f64::INFINITY, f64::min);
        if max >= min { max - min } else { 0.0 }
    };
    (span(0).powi(2) + span(1).powi(2) + span(2).powi(2)).sqrt()
}

fn three_point_by_extent(input: &ConclusionsInput) -> Vec<&ConclusionVariant> {
    let mut three: Vec<&ConclusionVariant> = input.variants.iter().filter(|v| v.method == Method::ThreePoint).collect();
    three.sort_by(|a, b| pattern_extent(a).total_cmp(&pattern_extent(b)));
    three
}
