//! Which seatings of a dataset train a drafted experiment and which are scored: from the
//! phase names when they say so, else from `--train-phase` / `--eval-phase`.

use std::path::Path;

use super::error::DraftError;
use crate::data::model::Seating;
use crate::experiment::plan::{Reps, Selection};

/// Words of a phase name that mark it as training or as scored seatings.
const TRAINING_WORDS: &[&str] = &["registration", "register", "reg", "train", "training", "calibration", "calibrate", "calib", "fit", "fitting"];
const SCORING_WORDS: &[&str] =
    &["verification", "verify", "validation", "validate", "evaluation", "evaluate", "eval", "test", "testing", "score", "scoring", "holdout"];

/// The two selections and how they were chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Phases {
    pub training: Selection,
    pub evaluation: Selection,
    /// True when the phase names chose them, false when the flags did.
    pub from_names: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Training,
    Scoring,
}

/// What a phase name says it is: one role when its words name that role and not the other.
fn role(name: &str) -> Option<Role> {
    let lower = name.to_lowercase();
    let words: Vec<&str> = lower.split(|c: char| !c.is_alphabetic()).filter(|w| !w.is_empty()).collect();
    let has = |list: &[&str]| words.iter().any(|w| list.contains(w));
    match (has(TRAINING_WORDS), has(SCORING_WORDS)) {
        (true, false) => Some(Role::Training),
        (false, true) => Some(Role::Scoring),
        _ => None,
    }
}

/// The phases in order of first appearance, with their seating counts.
fn phases(seatings: &[Seating]) -> Vec<(&str, usize)> {
    let mut found: Vec<(&str, usize)> = Vec::new();
    for s in seatings {
        match found.iter_mut().find(|(p, _)| *p == s.phase) {
            Some((_, n)) => *n += 1,
            None => found.push((&s.phase, 1)),
        }
    }
    found
}

fn describe(found: &[(&str, usize)]) -> String {
    let list: Vec<String> = found.iter().map(|(p, n)| format!("`{p}` ({n} seatings)")).collect();
    match list.len() {
        1 => format!("one phase, {}", list[0]),
        n => format!("{n} phases, {}", list.join(", ")),
    }
}

/// Chooses the training and scored seatings of `seatings` (read from `file`). The same
/// phase for both trains on its first rep and scores the others.
pub fn choose(seatings: &[Seating], file: &Path, train: Option<&str>, eval: Option<&str>) -> Result<Phases, DraftError> {
    let found = phases(seatings);
    let names = || found.iter().map(|(p, _)| format!("`{p}`")).collect::<Vec<_>>().join(", ");
    for (flag, value) in [("--train-phase", train), ("--eval-phase", eval)] {
        if let Some(phase) = value.filter(|v| !found.iter().any(|(p, _)| p == v)) {
            return Err(DraftError::UnknownPhase { flag, phase: phase.to_string(), file: file.to_path_buf(), found: names() });
        }
    }
    // With one flag, the other phase is the only other one there is (or the same one).
    let other = |given: &str, flag: &'static str| -> Result<String, DraftError> {
        match found.as_slice() {
            [(only, _)] => Ok(only.to_string()),
            [(a, _), (b, _)] => Ok(if *a == given { b } else { a }.to_string()),
            _ => Err(DraftError::MissingPhase { flag, file: file.to_path_buf(), found: describe(&found) }),
        }
    };
    let (training, evaluation, from_names) = match (train, eval) {
        (Some(t), Some(e)) => (t.to_string(), e.to_string(), false),
        (Some(t), None) => (t.to_string(), other(t, "--eval-phase")?, false),
        (None, Some(e)) => (other(e, "--train-phase")?, e.to_string(), false),
        (None, None) => match found.as_slice() {
            [(a, _), (b, _)] => match (role(a), role(b)) {
                (Some(Role::Training), Some(Role::Scoring)) => (a.to_string(), b.to_string(), true),
                (Some(Role::Scoring), Some(Role::Training)) => (b.to_string(), a.to_string(), true),
                _ => return Err(DraftError::AmbiguousPhases { file: file.to_path_buf(), found: describe(&found) }),
            },
            _ => return Err(DraftError::AmbiguousPhases { file: file.to_path_buf(), found: describe(&found) }),
        },
    };
    if training != evaluation {
        return Ok(Phases {
            training: Selection { phase: training, reps: Reps::All, robot: None },
            evaluation: Selection { phase: evaluation, reps: Reps::All, robot: None },
            from_names,
        });
    }
    let mut reps: Vec<u32> = seatings.iter().filter(|s| s.phase == training).map(|s| s.rep).collect();
    reps.sort_unstable();
    reps.dedup();
    // A phase that was found has at least one rep.
    let first = reps.first().copied().unwrap_or_default();
    if reps.len() < 2 {
        return Err(DraftError::OneRep { file: file.to_path_buf(), phase: training, rep: first });
    }
    Ok(Phases {
        training: Selection { phase: training.clone(), reps: Reps::Only(vec![first]), robot: None },
        evaluation: Selection { phase: training, reps: Reps::Only(reps[1..].to_vec()), robot: None },
        from_names,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn seatings(rows: &[(&str, &str, u32)]) -> Vec<Seating> {
        rows.iter()
            .map(|&(phase, site, rep)| Seating { robot: 0, phase: phase.into(), site: site.into(), rep, position: Vector3::zeros(), orientation: None })
            .collect()
    }

    fn file() -> &'static Path {
        Path::new("d/seatings.csv")
    }

    #[test]
    fn names_that_say_training_and_scoring_choose_themselves() {
        for (a, b) in [("registration", "verification"), ("test", "train"), ("Calibration-1", "holdout set"), ("fit", "eval")] {
            let s = seatings(&[(a, "A", 1), (b, "A", 1)]);
            let p = choose(&s, file(), None, None).unwrap();
            let (train, eval) = if role(a) == Some(Role::Training) { (a, b) } else { (b, a) };
            assert_eq!(p.training, Selection { phase: train.into(), reps: Reps::All, robot: None });
            assert_eq!(p.evaluation, Selection { phase: eval.into(), reps: Reps::All, robot: None });
            assert!(p.from_names);
        }
    }

    #[test]
    fn other_names_one_phase_or_three_ask_for_the_flags() {
        let cases: &[&[(&str, &str, u32)]] = &[
            &[("morning", "A", 1), ("evening", "A", 1)],
            &[("train", "A", 1), ("train-test", "A", 1)],
            &[("verification", "A", 1), ("verification", "A", 2)],
            &[("registration", "A", 1), ("verification", "A", 1), ("test", "A", 1)],
        ];
        for rows in cases {
            let e = choose(&seatings(rows), file(), None, None).unwrap_err().to_string();
            assert!(e.starts_with("d/seatings.csv: cannot tell which phase trains"), "{e}");
            assert!(e.contains("--train-phase") && e.contains("--eval-phase"), "{e}");
            assert!(e.contains(&format!("`{}`", rows[0].0)), "{e}");
        }
        let e = choose(&seatings(cases[0]), file(), None, None).unwrap_err().to_string();
        assert!(e.contains("2 phases, `morning` (1 seatings), `evening` (1 seatings)"), "{e}");
    }

    #[test]
    fn one_phase_for_both_trains_on_its_first_rep() {
        let s = seatings(&[("v", "A", 3), ("v", "A", 5), ("v", "B", 4), ("v", "B", 3)]);
        let p = choose(&s, file(), Some("v"), None).unwrap();
        assert_eq!(p.training, Selection { phase: "v".into(), reps: Reps::Only(vec![3]), robot: None });
        assert_eq!(p.evaluation, Selection { phase: "v".into(), reps: Reps::Only(vec![4, 5]), robot: None });
        assert!(!p.from_names);
        assert_eq!(choose(&s, file(), Some("v"), Some("v")).unwrap(), p);
        let e = choose(&seatings(&[("v", "A", 2), ("v", "B", 2)]), file(), Some("v"), Some("v")).unwrap_err().to_string();
        assert!(e.contains("phase `v` trains and is scored, but it has only rep 2"), "{e}");
    }

    #[test]
    fn one_flag_takes_the_other_phase_of_two() {
        let s = seatings(&[("morning", "A", 1), ("evening", "A", 1)]);
        let p = choose(&s, file(), None, Some("morning")).unwrap();
        assert_eq!((p.training.phase.as_str(), p.evaluation.phase.as_str()), ("evening", "morning"));
        let three = seatings(&[("a", "A", 1), ("b", "A", 1), ("c", "A", 1)]);
        let e = choose(&three, file(), Some("a"), None).unwrap_err().to_string();
        assert!(e.starts_with("--eval-phase is needed too") && e.contains("3 phases"), "{e}");
    }

    #[test]
    fn an_unknown_phase_is_named_with_the_phases_there_are() {
        let s = seatings(&[("morning", "A", 1), ("evening", "A", 1)]);
        let e = choose(&s, file(), Some("morning"), Some("noon")).unwrap_err().to_string();
        assert_eq!(e, "--eval-phase `noon`: no seating in d/seatings.csv has this phase (phases there: `morning`, `evening`)");
    }
}
