//! The sweep's working types while it is computed, shared by its steps: the pool and the
//! scored sites indexed once, one fit's scores at its held-out sites, and one size's fits
//! as they are folded, with the nested leave-one-site-out choices. None of them is written.

use nalgebra::Vector3;

use crate::geometry::PointMoments;
use crate::registration::{SweepMethod, TrainingPoint};

/// Each row's sites as pool indices in fit order, beside the rows: the summary names
/// its patterns from them (the rows hold the names only when they are written).
pub(super) type RowOrders = Vec<Vec<u16>>;

/// A scored site: its N position and its evaluation readings.
pub(super) struct Target {
    pub n: Vector3<f64>,
    pub readings: Vec<Vector3<f64>>,
    /// Its index in the pool, when it is a pool site.
    pub pool: Option<usize>,
}

/// The pool and the scored sites, indexed once.
pub(super) struct Prepared {
    pub method: SweepMethod,
    pub pool_ids: Vec<String>,
    pub pool_n: Vec<Vector3<f64>>,
    /// Each pool site's training readings in R.
    pub pool_readings: Vec<Vec<Vector3<f64>>>,
    /// Each pool site's (reading, position) moments about one shared origin: a subset's
    /// least-squares fit sums its sites' moments.
    pub pool_moments: Vec<PointMoments>,
    /// Each pool site's mean training reading (three-point, combinatorial).
    pub pool_points: Vec<TrainingPoint>,
    pub targets: Vec<Target>,
    pub fle_sq_mm2: Option<f64>,
    pub row_details: bool,
}

impl Prepared {
    /// The pool sites at `order`'s indices, by id.
    pub fn site_names(&self, order: &[u16]) -> Vec<String> {
        order.iter().map(|&i| self.pool_ids[i as usize].clone()).collect()
    }
}

/// One fit's scores at its held-out sites.
pub(super) struct Scored {
    /// Fit order: pool indices (moved to the `RowOrders` once the row is made).
    pub order: Vec<u16>,
    pub held_out_sites: u32,
    pub n: u32,
    pub sum_mm: f64,
    pub max_mm: f64,
    /// Per target: (sum of errors, seatings); zero seatings where the fit trained.
    pub per_target: Vec<(f64, u32)>,
    pub diagonal_mm: f64,
    pub hull_area_mm2: f64,
    pub tre_pred_rms_mm: Option<f64>,
    pub ill_conditioned: bool,
}

impl Scored {
    pub fn mean_mm(&self) -> f64 {
        self.sum_mm / self.n as f64
    }
}

/// One size's fits while they are folded.
pub(super) struct SizeFits {
    pub size: usize,
    pub sampled: bool,
    pub attempted: usize,
    pub degenerate: usize,
    /// Fits made on ill-conditioned patterns: rows, but in none of the lists below.
    pub ill_conditioned: usize,
    /// Row indices of the well-conditioned fits made, in fit order.
    pub valid: Vec<usize>,
    /// Each well-conditioned subset's fits, in order (up to six per triple for
    /// three-point): the range of `valid` that holds their rows.
    pub groups: Vec<std::ops::Range<usize>>,
    /// One per entry of `groups`: the pattern its fits make.
    pub patterns: Vec<Pattern>,
    pub honest: Honest,
}

/// A subset's fits as one pattern: its diagonal, and per target the sum of errors and
/// seatings averaged over its fits (a triple's orders share their held-out sites, so the
/// mean of the orders' means is Σ sums / Σ seatings of these averages).
pub(super) struct Pattern {
    pub diagonal_mm: f64,
    pub per_target: Vec<(f64, u32)>,
}

impl Pattern {
    /// The mean of the fits' held-out means.
    pub fn of(fits: &[Scored]) -> Option<Pattern> {
        let first = fits.first()?;
        let count = fits.len() as f64;
        let per_target = (0..first.per_target.len()).map(|t| (fits.iter().map(|f| f.per_target[t].0).sum::<f64>() / count, first.per_target[t].1)).collect();
        Some(Pattern { diagonal_mm: first.diagonal_mm, per_target })
    }
}

impl SizeFits {
    pub fn new(size: usize, sampled: bool, targets: usize) -> SizeFits {
        SizeFits {
            size,
            sampled,
            attempted: 0,
            degenerate: 0,
            ill_conditioned: 0,
            valid: Vec::new(),
            groups: Vec::new(),
            patterns: Vec::new(),
            honest: Honest::new(targets),
        }
    }
}

/// Nested leave-one-site-out, folded fit by fit: for each pool site s with scored
/// seatings, the fit without s whose mean over its other held-out seatings is lowest
/// (highest, for the worst), with its own mean error at s.
pub(super) struct Honest {
    /// Per target: (criterion, mean error at the target, row).
    pub best: Vec<Option<(f64, f64, usize)>>,
    pub worst: Vec<Option<(f64, f64, usize)>>,
}

impl Honest {
    pub fn new(targets: usize) -> Honest {
        Honest { best: vec![None; targets], worst: vec![None; targets] }
    }

    pub fn add(&mut self, prepared: &Prepared, fit: &Scored, row: usize) {
        for (t, &(sum_t, n_t)) in fit.per_target.iter().enumerate() {
            // Only pool sites the fit did not train on, and only when it scores elsewhere too.
            if n_t == 0 || prepared.targets[t].pool.is_none() || fit.n == n_t {
                continue;
            }
            let criterion = (fit.sum_mm - sum_t) / (fit.n - n_t) as f64;
            let at = sum_t / n_t as f64;
            if self.best[t].is_none_or(|(c, _, _)| criterion < c) {
                self.best[t] = Some((criterion, at, row));
            }
            if self.worst[t].is_none_or(|(c, _, _)| criterion > c) {
                self.worst[t] = Some((criterion, at, row));
            }
        }
    }

    pub fn mean(choices: &[Option<(f64, f64, usize)>]) -> Option<f64> {
        let at: Vec<f64> = choices.iter().flatten().map(|c| c.1).collect();
        (!at.is_empty()).then(|| at.iter().sum::<f64>() / at.len() as f64)
    }
}
