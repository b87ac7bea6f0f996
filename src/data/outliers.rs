//! Seatings far from their site's other reps (SPEC §21): per (robot, phase, site), a seating's
//! distance in R from the coordinate-wise median of the site's other reps, divided by a
//! robust SD of such distances over every seating (1.4826 x their median); above the
//! experiment's `[statistics] outlier_mad` it is named, with its file and line. A reading
//! of the touches themselves, before any fit: a mistyped or slipped touch shows here, not
//! only as an error some fits make.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::dataset::Dataset;

/// The robust SD of a normal sample is 1.4826 x its median absolute deviation.
const MAD_TO_SD: f64 = 1.4826;

/// A seating far from its site's other reps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutlierSeating {
    /// `seatings.csv` and its line, when the seating came from the file.
    pub file: String,
    pub line: Option<usize>,
    pub phase: String,
    pub site: String,
    pub rep: u32,
    /// Its distance (R, mm) from the median of the site's other reps in its phase.
    pub distance_mm: f64,
    /// That distance over 1.4826 x the median such distance over every seating.
    pub robust_sds: f64,
}

impl OutlierSeating {
    /// "seatings.csv, line 34: P04 rep 3 (verification) lies 5.235 mm from the site's other
    /// reps, 22.9 robust SDs (above 5)."
    pub fn describe(&self, threshold: f64) -> String {
        let at = self.line.map_or_else(|| self.file.clone(), |line| format!("{}, line {line}", self.file));
        format!(
            "{at}: {} rep {} ({}) lies {:.3} mm from the site's other reps, {:.1} robust SDs (above {threshold}).",
            self.site, self.rep, self.phase, self.distance_mm, self.robust_sds
        )
    }
}

/// The middle value, or the mean of the two middle values, in `total_cmp` order: found by
/// selection (the values a sort would put there), `xs` left partly reordered.
fn median(xs: &mut [f64]) -> Option<f64> {
    let n = xs.len();
    if n == 0 {
        return None;
    }
    let (below, &mut upper, _) = xs.select_nth_unstable_by(n / 2, f64::total_cmp);
    match below.iter().copied().max_by(f64::total_cmp) {
        Some(lower) if n.is_multiple_of(2) => Some(0.5 * (lower + upper)),
        _ => Some(upper),
    }
}

/// Each seating's distance from the median of its (robot, phase, site)'s other reps; `None` for
/// a seating alone in its group.
fn distances(dataset: &Dataset) -> Vec<Option<f64>> {
    let mut groups: BTreeMap<(u16, &str, &str), Vec<usize>> = BTreeMap::new();
    for (i, s) in dataset.seatings.iter().enumerate() {
        groups.entry((s.robot, s.phase.as_str(), s.site.as_str())).or_default().push(i);
    }
    let mut out = vec![None; dataset.seatings.len()];
    // One buffer for every median of the other reps' coordinates.
    let mut coordinates = Vec::new();
    for members in groups.values().filter(|m| m.len() >= 2) {
        for &i in members {
            let mut centre = [0.0; 3];
            for (axis, c) in centre.iter_mut().enumerate() {
                coordinates.clear();
                coordinates.extend(members.iter().filter(|&&j| j != i).map(|&j| dataset.seatings[j].position[axis]));
                // A group of two or more leaves at least one other rep.
                *c = median(&mut coordinates).unwrap_or(f64::NAN);
            }
            let p = dataset.seatings[i].position;
            out[i] = Some(((p.x - centre[0]).powi(2) + (p.y - centre[1]).powi(2) + (p.z - centre[2]).powi(2)).sqrt());
        }
    }
    out
}

/// The seatings beyond `threshold` robust SDs, in file order. None when no site has two
/// reps, or when the touches repeat exactly (no spread to judge against).
pub fn outlier_seatings(dataset: &Dataset, threshold: f64) -> Vec<OutlierSeating> {
    let d = distances(dataset);
    let Some(scale) = median(&mut d.iter().flatten().copied().collect::<Vec<f64>>()).map(|m| MAD_TO_SD * m).filter(|s| *s > 0.0) else {
        return Vec::new();
    };
    dataset
        .seatings
        .iter()
        .zip(&d)
        .enumerate()
        .filter_map(|(i, (s, d))| {
            let distance_mm = (*d)?;
            let robust_sds = distance_mm / scale;
            (robust_sds > threshold).then(|| OutlierSeating {
                file: "seatings.csv".into(),
                line: dataset.seating_lines.get(i).copied(),
                phase: s.phase.to_string(),
                site: s.site.to_string(),
                rep: s.rep,
                distance_mm,
                robust_sds,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::model::Seating;
    use nalgebra::Vector3;

    fn dataset(offsets: &[(usize, f64)]) -> Dataset {
        let mut seatings = Vec::new();
        for site in 0..4 {
            for rep in 1..=5u32 {
                // A small scatter of known size around each site.
                let jitter = 0.01 * ((rep as f64) - 3.0);
                seatings.push(Seating {
                    robot: 0,
                    phase: "v".into(),
                    site: format!("S{site}").into(),
                    rep,
                    position: Vector3::new(100.0 * site as f64 + jitter, jitter, 0.0),
                    orientation: None,
                });
            }
        }
        for &(i, dx) in offsets {
            seatings[i].position.x += dx;
        }
        let lines = (2..).take(seatings.len()).collect();
        Dataset { seating_lines: lines, ..Dataset::in_memory("d".into(), Vec::new(), seatings, vec![crate::data::seatings::DEFAULT_ROBOT.to_string()]) }
    }

    #[test]
    fn the_median_by_selection_is_the_sorted_ones() {
        let mut stream = crate::random::Stream::for_node(7, "outliers/median");
        for n in 1..40 {
            let xs: Vec<f64> = (0..n).map(|i| if i % 7 == 3 { 1.5 } else { stream.normal() }).collect();
            let mut sorted = xs.clone();
            sorted.sort_by(f64::total_cmp);
            let expected = if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
            assert_eq!(median(&mut xs.clone()), Some(expected), "n {n}");
        }
        assert_eq!(median(&mut []), None);
    }

    #[test]
    fn one_seating_moved_5_mm_is_named_with_its_line_and_the_others_are_not() {
        let found = outlier_seatings(&dataset(&[(7, 5.0)]), 5.0);
        assert_eq!(found.len(), 1, "{found:?}");
        let o = &found[0];
        assert_eq!((o.site.as_str(), o.rep, o.line), ("S1", 3, Some(9)));
        assert!((o.distance_mm - 5.0).abs() < 1e-9, "{}", o.distance_mm);
        assert!(o.robust_sds > 5.0);
        // Undisturbed touches: nothing.
        assert!(outlier_seatings(&dataset(&[]), 5.0).is_empty());
    }

    #[test]
    fn three_outliers_at_three_sites_are_all_named() {
        let found = outlier_seatings(&dataset(&[(0, 3.0), (8, -4.0), (19, 2.5)]), 5.0);
        let named: Vec<(&str, u32)> = found.iter().map(|o| (o.site.as_str(), o.rep)).collect();
        assert_eq!(named, [("S0", 1), ("S1", 4), ("S3", 5)]);
    }

    #[test]
    fn touches_that_repeat_exactly_have_no_spread_to_judge_against() {
        let mut d = dataset(&[]);
        for s in &mut d.seatings {
            s.position.y = 0.0;
            s.position.x = s.position.x.round();
        }
        d.seatings[3].position.x += 1.0;
        assert!(outlier_seatings(&d, 5.0).is_empty());
    }
}
