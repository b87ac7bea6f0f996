//! Which variants each of conclusions 1-3 compares: found by method, training sites and
//! pattern size, never by label.

use super::ConclusionVariant;
use super::ConclusionsInput;
use crate::registration::Method;
use crate::tables::Table2Row;

/// Which contrasts a conclusion compares, or why it has none.
pub(super) type Contrasts<'a> = Result<Vec<(&'a ConclusionVariant, &'a ConclusionVariant)>, String>;

pub(super) struct Claim {
    pub claim: &'static str,
    pub rule: &'static str,
}

pub(super) const MORE_POINTS: Claim = Claim {
    claim: "Adding registration data points reduces registration error.",
    rule: "the direct fit (three-point, combinatorial or least-squares) with the most training sites against the largest-pattern \
           three-point fit: lower error where neither trained",
};
pub(super) const LEARNING: Claim = Claim {
    claim: "Applying machine learning or optimization (clustering, SA) to the registration data can give significant gains.",
    rule: "each annealing variant against its base and each clustering variant against the three-point fit with the lowest Table II \
           mean: at least one significantly lower where neither trained (Holm over these contrasts); contradicted when every \
           contrast is significantly higher or shown smaller than the smallest difference that matters",
};
pub(super) const LARGER: Claim = Claim {
    claim: "Larger registration patterns result in lower registration error.",
    rule: "the three-point fit on the largest pattern against the one on the smallest: lower error where neither trained",
};

fn direct_with_most_sites(input: &ConclusionsInput) -> Option<&ConclusionVariant> {
    input.variants.iter().filter(|v| matches!(v.method, Method::ThreePoint | Method::Combinatorial | Method::LeastSquares)).fold(
        None::<&ConclusionVariant>,
        |best, v| match best {
            Some(b) if b.training_sites.len() >= v.training_sites.len() => Some(b),
            _ => Some(v),
        },
    )
}

pub(super) fn more_points(input: &ConclusionsInput) -> Contrasts<'_> {
    match (direct_with_most_sites(input), three_point_by_extent(input).last().copied()) {
        (Some(most), Some(three)) if most.training_sites.len() > three.training_sites.len() => Ok(vec![(most, three)]),
        _ => Err("no direct fit with more training sites than a three-point fit".into()),
    }
}

/// Each annealing variant against its base, each clustering variant against the best
/// three-point fit.
pub(super) fn learning_gains<'a>(input: &'a ConclusionsInput, table2: &[Table2Row]) -> Contrasts<'a> {
    let best_three = best_three_point(input, table2);
    let by_id = |id: &str| input.variants.iter().find(|v| v.id == id);
    let contrasts: Vec<(&ConclusionVariant, &ConclusionVariant)> = input
        .variants
        .iter()
        .filter_map(|v| match (v.method, v.base.as_deref()) {
            (Method::Annealing, Some(base)) => by_id(base).map(|b| (v, b)),
            (Method::Clustering, _) => best_three.map(|t| (v, t)),
            _ => None,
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
