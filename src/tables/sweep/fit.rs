//! Fitting and scoring every chosen subset, chunk by chunk in parallel (results in fit
//! order, whatever the thread count), each chunk folded into the rows and the per-size
//! reductions before the next is fitted.

use nalgebra::{Matrix4, Vector2, Vector3};
use rayon::prelude::*;

use super::SweepInput;
use super::result::{Sweep, SweepRows};
use super::subsets::{Chosen, Subset, TRIPLE_ORDERS, choose};
use super::summary::summarise;
use super::working::{Pattern, Prepared, RowOrders, Scored, SizeFits, Target};
use crate::geometry::{PointMoments, apply, rigid_fit, smallest_altitude};
use crate::random::Stream;
use crate::registration::three_point::three_point_matrix;
use crate::registration::tre::{TreConfiguration, fle_effective_sq_mm2, predicted_rms_mm};
use crate::registration::{Combinatorial, DEFAULT_MIN_ALTITUDE_MM, Registration, RegistrationError, SweepMethod, TrainingPoint};

/// Subsets fitted at a time: enough to keep the threads busy, few enough that the
/// per-site sums in flight stay small.
const CHUNK: usize = 2048;

fn prepare(input: &SweepInput) -> Result<Prepared, RegistrationError> {
    let pool_ids: Vec<String> = input.pool.iter().map(|s| s.id.clone()).collect();
    let pool_n: Vec<Vector3<f64>> = input.pool.iter().map(|s| s.position).collect();
    let pool_readings: Vec<Vec<Vector3<f64>>> =
        pool_ids.iter().map(|id| input.training.iter().filter(|s| s.site == id).map(|s| s.position).collect()).collect();
    let mut pool_points = Vec::with_capacity(pool_ids.len());
    for ((id, n), readings) in pool_ids.iter().zip(&pool_n).zip(&pool_readings) {
        if readings.is_empty() {
            return Err(RegistrationError::NoSeatings { site: id.clone() });
        }
        let r = readings.iter().sum::<Vector3<f64>>() / readings.len() as f64;
        pool_points.push(TrainingPoint { site: id.clone(), n: *n, r });
    }
    // The first pool site's position and mean reading as the shared origin keeps the sums small.
    let (origin_r, origin_n) = pool_points.first().map_or((Vector3::zeros(), Vector3::zeros()), |p| (p.r, p.n));
    let mut pool_moments = Vec::with_capacity(pool_ids.len());
    for (n, readings) in pool_n.iter().zip(&pool_readings) {
        let positions = vec![*n; readings.len()];
        pool_moments.push(
            PointMoments::from_pairs(origin_r, origin_n, readings, &positions)
                .map_err(|source| RegistrationError::Geometry { context: "a sweep's training seatings".into(), source })?,
        );
    }
    let targets = input
        .sites
        .iter()
        .filter_map(|site| {
            let readings: Vec<Vector3<f64>> = input.scored.iter().filter(|s| s.site == site.id).map(|s| s.position).collect();
            (!readings.is_empty()).then(|| Target { n: site.position, readings, pool: pool_ids.iter().position(|p| p == &site.id) })
        })
        .collect();
    Ok(Prepared {
        method: input.method,
        pool_ids,
        pool_n,
        pool_readings,
        pool_moments,
        pool_points,
        targets,
        fle_sq_mm2: input.fle_sq_mm2,
        row_details: input.row_details,
    })
}

/// Runs the sweep. Errors only for input that cannot describe a sweep (a pool site
/// without training seatings); a subset that cannot be fitted (collinear) is counted.
pub fn sweep(input: &SweepInput) -> Result<Sweep, crate::tables::TablesError> {
    let prepared = prepare(input).map_err(|source| crate::tables::TablesError::SweepFit { id: input.id.clone(), source })?;
    let mut rows = SweepRows::default();
    let mut orders = RowOrders::new();
    let mut sizes = Vec::new();
    for &k in &input.sizes {
        let mut stream = Stream::for_node(input.seed, &format!("sweep/{}/size-{k}", input.id));
        let chosen = choose(prepared.pool_ids.len(), k, input.max_subsets, &mut stream);
        sizes.push(fit_size(&prepared, k, chosen, &mut rows, &mut orders));
    }
    let summary = summarise(input, &prepared, sizes, &rows, &orders)?;
    Ok(Sweep { summary, rows })
}

/// Fits every chosen subset of size `k`, appending their rows and the rows' orders.
fn fit_size(prepared: &Prepared, k: usize, chosen: Chosen, rows: &mut SweepRows, orders: &mut RowOrders) -> SizeFits {
    let mut fits = SizeFits::new(k, chosen.sampled(), prepared.targets.len());
    let mut subsets = chosen.into_subsets().peekable();
    // A subset's well-conditioned fits, for its pattern.
    let mut kept = Vec::new();
    while subsets.peek().is_some() {
        let chunk: Vec<Subset> = subsets.by_ref().take(CHUNK).collect();
        let scored: Vec<Vec<Option<Scored>>> = chunk.into_par_iter().map_init(Vec::new, |layout, subset| fit_subset(prepared, subset, layout)).collect();
        for group in scored {
            let start = fits.valid.len();
            kept.clear();
            for fit in group {
                fits.attempted += 1;
                let Some(mut fit) = fit else {
                    fits.degenerate += 1;
                    continue;
                };
                push_row(prepared, k, &fit, rows);
                // The order is the row's from here on; what is folded below reads the scores.
                orders.push(std::mem::take(&mut fit.order));
                // An ill-conditioned pattern is a row, not a result (every order shares it).
                if fit.ill_conditioned {
                    fits.ill_conditioned += 1;
                    continue;
                }
                if prepared.row_details {
                    fits.honest.add(prepared, &fit, rows.len() - 1);
                }
                fits.valid.push(rows.len() - 1);
                kept.push(fit);
            }
            if !kept.is_empty() {
                fits.groups.push(start..fits.valid.len());
                if prepared.row_details {
                    fits.patterns.extend(Pattern::of(&kept));
                }
            }
        }
    }
    fits
}

/// One row; its site names only where the rows are written (`row_details`): the summary
/// names its patterns from the rows' orders.
fn push_row(prepared: &Prepared, k: usize, fit: &Scored, rows: &mut SweepRows) {
    rows.size.push(k as u32);
    if prepared.row_details {
        rows.sites.push(fit.order.iter().map(|&i| prepared.pool_ids[i as usize].as_str()).collect::<Vec<_>>().join(" "));
    }
    rows.held_out_sites.push(fit.held_out_sites);
    rows.n.push(fit.n);
    rows.mean_mm.push(fit.mean_mm());
    rows.max_mm.push(fit.max_mm);
    rows.diagonal_mm.push(fit.diagonal_mm);
    rows.hull_area_mm2.push(fit.hull_area_mm2);
    rows.tre_pred_rms_mm.push(fit.tre_pred_rms_mm);
    rows.ill_conditioned.push(fit.ill_conditioned);
}

/// The fits of one subset: each of a triple's six orders for three-point, else one.
/// `layout` is scratch for `fit_one`.
fn fit_subset(prepared: &Prepared, subset: Subset, layout: &mut Vec<Vector3<f64>>) -> Vec<Option<Scored>> {
    match prepared.method {
        SweepMethod::ThreePoint if subset.len() == 3 => {
            TRIPLE_ORDERS.iter().map(|o| fit_one(prepared, o.iter().map(|&i| subset[i]).collect(), layout)).collect()
        }
        _ => vec![fit_one(prepared, subset, layout)],
    }
}

/// The R to N transform of one subset in fit order; `None` when it cannot be fitted. A
/// three-point fit refuses what `ThreePoint::fit` refuses (the pool's sites are distinct).
fn transform(prepared: &Prepared, order: &[u16]) -> Option<Matrix4<f64>> {
    let point = |i: u16| &prepared.pool_points[i as usize];
    match (prepared.method, order) {
        (SweepMethod::LeastSquares, _) => rigid_fit(&order.iter().map(|&i| &prepared.pool_moments[i as usize]).sum()).ok(),
        (SweepMethod::ThreePoint, &[a, b, c]) => {
            three_point_matrix([&point(a).n, &point(b).n, &point(c).n], [&point(a).r, &point(b).r, &point(c).r], DEFAULT_MIN_ALTITUDE_MM)
        }
        (SweepMethod::ThreePoint, _) => None,
        (SweepMethod::Combinatorial(parameters), _) => {
            Combinatorial::fit(&order.iter().map(|&i| point(i).clone()).collect::<Vec<_>>(), &parameters).ok()?.matrix()
        }
    }
}

fn fit_one(prepared: &Prepared, order: Vec<u16>, layout: &mut Vec<Vector3<f64>>) -> Option<Scored> {
    let matrix = transform(prepared, &order)?;
    let in_subset = |pool: Option<usize>| pool.is_some_and(|p| order.contains(&(p as u16)));
    // Per target only for the readings over patterns, which only the written outputs show.
    let mut per_target = if prepared.row_details { vec![(0.0, 0u32); prepared.targets.len()] } else { Vec::new() };
    let (mut sum_mm, mut n, mut max_mm, mut held_out_sites) = (0.0, 0u32, f64::NEG_INFINITY, 0u32);
    for (t, target) in prepared.targets.iter().enumerate() {
        if in_subset(target.pool) {
            continue;
        }
        held_out_sites += 1;
        let mut site_sum = 0.0;
        for reading in &target.readings {
            let e = (apply(&matrix, reading) - target.n).norm();
            site_sum += e;
            max_mm = max_mm.max(e);
        }
        if let Some(at) = per_target.get_mut(t) {
            *at = (site_sum, target.readings.len() as u32);
        }
        sum_mm += site_sum;
        n += target.readings.len() as u32;
    }
    if n == 0 {
        return None;
    }
    layout.clear();
    layout.extend(order.iter().map(|&i| prepared.pool_n[i as usize]));
    let layout = &layout[..];
    // The principal axes for the written rows' details; a larger set's guard reads them
    // only where a bound cannot settle it, a triple's reads its altitudes.
    let config = prepared.row_details.then(|| TreConfiguration::of(layout).ok()).flatten();
    let ill_conditioned = ill_conditioned(prepared, &order, layout, config.as_ref());
    let tre_pred_rms_mm = match (&config, prepared.fle_sq_mm2) {
        (Some(config), Some(fle_sq)) => {
            let seatings: usize = order.iter().map(|&i| prepared.pool_readings[i as usize].len()).sum();
            let fle_eff_sq = fle_effective_sq_mm2(fle_sq, seatings as f64 / order.len() as f64).ok()?;
            let held_out: Vec<f64> =
                prepared.targets.iter().filter(|t| !in_subset(t.pool)).map(|t| predicted_rms_mm(config.tre_sq_mm2(&t.n, fle_eff_sq), fle_sq)).collect();
            Some(held_out.iter().sum::<f64>() / held_out.len() as f64)
        }
        _ => None,
    };
    Some(Scored {
        order,
        held_out_sites,
        n,
        sum_mm,
        max_mm,
        per_target,
        diagonal_mm: diagonal(layout),
        hull_area_mm2: config.map_or(0.0, |c| hull_area(layout, &c)),
        tre_pred_rms_mm,
        ill_conditioned,
    })
}

/// `ILL_CONDITIONED_RULE`: a triple whose smallest altitude in N or in R (its mean
/// readings) is below `min_altitude_mm`, what refuses a three-point fit (eqs. (1)-(5));
/// a larger set whose RMS distance from its principal line in N (its smallest spread in
/// its plane) is below it. Fewer than three sites, or sites on a line, fix no rotation
/// about that line.
fn ill_conditioned(prepared: &Prepared, order: &[u16], layout: &[Vector3<f64>], config: Option<&TreConfiguration>) -> bool {
    let min_altitude_mm = prepared.method.min_altitude_mm();
    match (order, layout) {
        (&[a, b, c], [na, nb, nc]) => {
            let r = |i: u16| &prepared.pool_points[i as usize].r;
            smallest_altitude(na, nb, nc).min(smallest_altitude(r(a), r(b), r(c))) < min_altitude_mm
        }
        _ => {
            let below = |c: &TreConfiguration| c.axis_rms_mm()[0] < min_altitude_mm;
            !TreConfiguration::clearly_spread(layout, min_altitude_mm)
                && match config {
                    Some(c) => below(c),
                    None => TreConfiguration::of(layout).ok().is_none_or(|c| below(&c)),
                }
        }
    }
}

/// The largest distance between two points: the root of the largest squared distance,
/// the same number (a rounded square root never decreases) for one root, not one a pair.
pub(super) fn diagonal(points: &[Vector3<f64>]) -> f64 {
    let mut longest_sq: f64 = 0.0;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            longest_sq = longest_sq.max((a - b).norm_squared());
        }
    }
    longest_sq.sqrt()
}

/// The area of the points' convex hull in their best-fit plane (the plane of the two
/// principal axes of largest spread).
fn hull_area(points: &[Vector3<f64>], config: &TreConfiguration) -> f64 {
    let axes = config.principal_axes();
    let (u, v) = (axes.column(0), axes.column(1));
    let flat: Vec<Vector2<f64>> = points.iter().map(|p| p - config.centroid()).map(|d| Vector2::new(d.dot(&u), d.dot(&v))).collect();
    polygon_area(&convex_hull(flat))
}

/// Andrew's monotone chain: the hull's vertices counter-clockwise.
fn convex_hull(mut points: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    if points.len() < 3 {
        return points;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * points.len());
    for pass in [points.clone(), points.into_iter().rev().collect()] {
        let start = hull.len();
        for p in pass {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], &p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Shoelace formula.
fn polygon_area(vertices: &[Vector2<f64>]) -> f64 {
    let n = vertices.len();
    (0..n).map(|i| vertices[i].x * vertices[(i + 1) % n].y - vertices[(i + 1) % n].x * vertices[i].y).sum::<f64>().abs() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let square = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (1.0, 1.0), (1.0, 0.0)].map(|(x, y)| Vector2::new(x, y)).to_vec();
        let hull = convex_hull(square);
        assert_eq!(hull.len(), 4);
        assert!((polygon_area(&hull) - 4.0).abs() < 1e-12);
        let tilted: Vec<Vector3<f64>> = [(0.0, 0.0), (300.0, 0.0), (0.0, 400.0)].iter().map(|&(x, y)| Vector3::new(x, y * 0.6, y * 0.8)).collect();
        let config = TreConfiguration::of(&tilted).unwrap();
        assert!((hull_area(&tilted, &config) - 60000.0).abs() < 1e-6);
        assert!((diagonal(&tilted) - 500.0).abs() < 1e-12);
    }
}
