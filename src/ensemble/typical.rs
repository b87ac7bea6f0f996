//! Over an ensemble grid: the grid point where the paper is most typical, whether any
//! point makes the plain three-point results and the refined results typical at once, and
//! which varied parameter moves each variant's median mean error most (docs/methods.md,
//! "Where the paper sits among the testbeds").

use super::percentiles::TYPICAL;
use crate::formats::ensemble_summary::{GridTypicality, PaperPercentile, ParameterSlope, ParameterValue, Sensitivity, Vary};

/// The joint table covers grids of at most this many varied parameters.
pub const MAX_JOINT_PARAMETERS: usize = 3;

/// What [`grid_typicality`] reads of one grid point.
pub struct PointPlace<'a> {
    pub parameters: &'a [ParameterValue],
    pub percentiles: &'a [PaperPercentile],
    pub joint_typicality: Option<f64>,
}

/// The note when a grid is too large for the joint table.
pub fn too_many_parameters(varied: usize) -> Option<String> {
    (varied > MAX_JOINT_PARAMETERS)
        .then(|| format!("the joint table is left out: {varied} parameters are varied, it covers grids of at most {MAX_JOINT_PARAMETERS}"))
}

/// Is every Table II mean of `variants` typical in `percentiles`? (A group without
/// published means is not called typical.)
fn typical(percentiles: &[PaperPercentile], variants: &[String]) -> bool {
    let means: Vec<&PaperPercentile> =
        percentiles.iter().filter(|p| p.table == "table2" && p.field == "mean_mm" && p.variant.as_ref().is_some_and(|v| variants.contains(v))).collect();
    !means.is_empty() && means.len() == variants.len() && means.iter().all(|p| p.typicality >= TYPICAL)
}

fn typical_means(percentiles: &[PaperPercentile]) -> usize {
    percentiles.iter().filter(|p| p.table == "table2" && p.field == "mean_mm" && p.typicality >= TYPICAL).count()
}

/// The grid's answer; `three_point` and `refined` are the groups' variant ids.
pub fn grid_typicality(points: &[PointPlace], three_point: Vec<String>, refined: Vec<String>) -> GridTypicality {
    let varied = points.first().map_or(0, |p| p.parameters.len());
    let mut grid = GridTypicality {
        most_typical_point: None,
        parameters: Vec::new(),
        joint_typicality: None,
        three_point,
        refined,
        three_point_typical_at: Vec::new(),
        refined_typical_at: Vec::new(),
        all_typical_at: Vec::new(),
        note: too_many_parameters(varied),
        bootstrap: None,
        not_distinguishable_from_best: Vec::new(),
    };
    if grid.note.is_some() {
        return grid;
    }
    let mut best: Option<(usize, f64, usize)> = None;
    for (i, p) in points.iter().enumerate() {
        let (a, b) = (typical(p.percentiles, &grid.three_point), typical(p.percentiles, &grid.refined));
        if a {
            grid.three_point_typical_at.push(i);
        }
        if b {
            grid.refined_typical_at.push(i);
        }
        if a && b {
            grid.all_typical_at.push(i);
        }
        let Some(joint) = p.joint_typicality else { continue };
        let count = typical_means(p.percentiles);
        if best.is_none_or(|(_, j, c)| joint > j || (joint == j && count > c)) {
            best = Some((i, joint, count));
        }
    }
    if let Some((i, joint, _)) = best {
        grid.most_typical_point = Some(i);
        grid.parameters = points[i].parameters.to_vec();
        grid.joint_typicality = Some(joint);
    }
    grid
}

/// `values[k]`: point k's parameter values in grid order; `medians[k][v]`: point k's
/// median mean error of variant v (experiment order, as `variants`: id and label).
pub fn sensitivity(grid: &[Vary], values: &[Vec<f64>], medians: &[Vec<f64>], variants: &[(String, String)]) -> Vec<Sensitivity> {
    if grid.is_empty() || values.is_empty() {
        return Vec::new();
    }
    variants
        .iter()
        .enumerate()
        .map(|(v, (id, label))| {
            let by_parameter: Vec<ParameterSlope> = grid
                .iter()
                .enumerate()
                .map(|(j, g)| {
                    let xs: Vec<f64> = values.iter().map(|p| p[j]).collect();
                    let ys: Vec<f64> = medians.iter().map(|m| m[v]).collect();
                    let slope = least_squares_slope(&xs, &ys);
                    let lo = g.values.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = g.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    ParameterSlope { parameter: g.parameter.clone(), slope_mm_per_unit: slope, change_over_grid_mm: slope.map(|s| s * (hi - lo)) }
                })
                .collect();
            let strongest = by_parameter
                .iter()
                .filter_map(|p| p.change_over_grid_mm.map(|c| (p, c.abs())))
                .fold(None::<(&ParameterSlope, f64)>, |best, (p, c)| match best {
                    Some((_, b)) if b >= c => best,
                    _ => Some((p, c)),
                })
                .map(|(p, _)| p.parameter.clone());
            Sensitivity { variant: id.clone(), label: label.clone(), strongest, by_parameter }
        })
        .collect()
}

/// `None` when x does not vary or a value is not finite.
fn least_squares_slope(xs: &[f64], ys: &[f64]) -> Option<f64> {
    if xs.is_empty() || xs.iter().chain(ys).any(|v| !v.is_finite()) {
        return None;
    }
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean(variant: &str, typicality: f64) -> PaperPercentile {
        PaperPercentile {
            table: "table2".into(),
            variant: Some(variant.into()),
            field: "mean_mm".into(),
            paper: 0.5,
            fraction_at_or_below: typicality / 2.0,
            typicality,
            outside_central_95: typicality < TYPICAL,
        }
    }

    fn value(parameter: &str, value: f64) -> ParameterValue {
        ParameterValue { parameter: parameter.into(), value }
    }

    #[test]
    fn the_best_point_and_the_groups() {
        let params = [vec![value("a", 1.0)], vec![value("a", 2.0)], vec![value("a", 3.0)]];
        let pcts = [vec![mean("s", 0.5), mean("r", 0.01)], vec![mean("s", 0.3), mean("r", 0.2)], vec![mean("s", 0.01), mean("r", 0.6)]];
        let joints = [Some(0.02), Some(0.3), Some(0.3)];
        let points: Vec<PointPlace> = (0..3).map(|i| PointPlace { parameters: &params[i], percentiles: &pcts[i], joint_typicality: joints[i] }).collect();
        let g = grid_typicality(&points, vec!["s".into()], vec!["r".into()]);
        // Points 1 and 2 tie on the joint typicality; point 1 has two typical means.
        assert_eq!((g.most_typical_point, g.joint_typicality), (Some(1), Some(0.3)));
        assert_eq!(g.parameters, params[1]);
        assert_eq!((g.three_point_typical_at, g.refined_typical_at, g.all_typical_at), (vec![0, 1], vec![1, 2], vec![1]));
        assert_eq!(g.note, None);
    }

    #[test]
    fn more_than_three_parameters_leave_the_joint_table_out() {
        let params: Vec<ParameterValue> = ["a", "b", "c", "d"].iter().map(|p| value(p, 1.0)).collect();
        let pcts = [mean("s", 0.5)];
        let g = grid_typicality(&[PointPlace { parameters: &params, percentiles: &pcts, joint_typicality: Some(0.5) }], vec!["s".into()], Vec::new());
        assert_eq!(g.most_typical_point, None);
        assert!(g.note.as_deref().unwrap().contains("4 parameters are varied"), "{:?}", g.note);
        assert!(too_many_parameters(3).is_none());
    }

    #[test]
    fn slopes_are_main_effects_on_a_complete_grid() {
        // median = 2 a + 0.5 b + 1 on a 3 x 2 grid: the slopes are 2 and 0.5.
        let grid = [Vary { parameter: "a".into(), values: vec![0.0, 1.0, 2.0] }, Vary { parameter: "b".into(), values: vec![0.0, 4.0] }];
        let values: Vec<Vec<f64>> = [0.0, 1.0, 2.0].iter().flat_map(|&a| [0.0, 4.0].map(|b| vec![a, b])).collect();
        let medians: Vec<Vec<f64>> = values.iter().map(|p| vec![2.0 * p[0] + 0.5 * p[1] + 1.0]).collect();
        let s = &sensitivity(&grid, &values, &medians, &[("v".into(), "V".into())])[0];
        assert!((s.by_parameter[0].slope_mm_per_unit.unwrap() - 2.0).abs() < 1e-12);
        assert!((s.by_parameter[1].slope_mm_per_unit.unwrap() - 0.5).abs() < 1e-12);
        // Over the grid: a moves it by 4 mm, b by 2 mm.
        assert!((s.by_parameter[0].change_over_grid_mm.unwrap() - 4.0).abs() < 1e-12);
        assert_eq!(s.strongest.as_deref(), Some("a"));
        let one = [Vary { parameter: "a".into(), values: vec![1.0] }];
        let flat = sensitivity(&one, &[vec![1.0]], &[vec![0.3]], &[("v".into(), "V".into())]);
        assert_eq!((flat[0].by_parameter[0].slope_mm_per_unit, flat[0].strongest.clone()), (None, None));
    }
}
