//! The numeric parameters of a testbed by their dotted names in the testbed file
//! (`errors.joint_offset_rad`, `base.x_mm`, `peg.trial_noise_mm`, ...), so a study can vary
//! one without editing the file. A value is checked as the file's value is.

use super::error::SimulateError;
use super::testbed::{ArmSizes, ErrorSizes, Testbed};

/// What a parameter's value must be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Range {
    Finite,
    /// A standard deviation (or other size): finite and >= 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
}

impl Range {
    fn admits(self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Range::Finite => true,
                Range::NonNegative => value >= 0.0,
                Range::Positive => value > 0.0,
            }
    }

    fn expected(self) -> &'static str {
        match self {
            Range::Finite => "a finite number",
            Range::NonNegative => "a standard deviation >= 0",
            Range::Positive => "a number > 0",
        }
    }
}

/// Where a parameter lives: a number of the testbed (`None` when the testbed has no
/// `[peg]` table), or an error size of the `[errors]` table, which an arm's own size of
/// the same name (the second accessor, `None` for the plate's) would replace.
#[derive(Clone, Copy)]
enum Slot {
    Testbed(fn(&mut Testbed) -> Option<&mut f64>),
    Size(fn(&mut ErrorSizes) -> &mut f64, Option<fn(&mut ArmSizes) -> &mut Option<f64>>),
}

// `robot.*` and `base.*` are the first arm's (the only one of a `[robot]` testbed).
const FIELDS: [(&str, Range, Slot); 19] = [
    ("robot.tool_length_mm", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.tool_length_mm))),
    ("base.x_mm", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.base.x_mm))),
    ("base.y_mm", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.base.y_mm))),
    ("base.z_mm", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.base.z_mm))),
    ("base.yaw_deg", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.base.yaw_deg))),
    ("base.tilt_x_deg", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.base.tilt_x_deg))),
    ("base.tilt_y_deg", Range::Finite, Slot::Testbed(|t| t.robots.first_mut().map(|r| &mut r.base.tilt_y_deg))),
    ("errors.joint_offset_rad", Range::NonNegative, Slot::Size(|e| &mut e.joint_offset_rad, Some(|a| &mut a.joint_offset_rad))),
    ("errors.link_length_mm", Range::NonNegative, Slot::Size(|e| &mut e.link_length_mm, Some(|a| &mut a.link_length_mm))),
    ("errors.twist_rad", Range::NonNegative, Slot::Size(|e| &mut e.twist_rad, Some(|a| &mut a.twist_rad))),
    ("errors.tool_offset_mm", Range::NonNegative, Slot::Size(|e| &mut e.tool_offset_mm, Some(|a| &mut a.tool_offset_mm))),
    ("errors.flatness_mm", Range::NonNegative, Slot::Size(|e| &mut e.flatness_mm, None)),
    ("errors.bow_mm", Range::NonNegative, Slot::Size(|e| &mut e.bow_mm, None)),
    ("errors.collimator_mm", Range::NonNegative, Slot::Size(|e| &mut e.collimator_mm, None)),
    ("errors.seating_mm", Range::NonNegative, Slot::Size(|e| &mut e.seating_mm, Some(|a| &mut a.seating_mm))),
    ("errors.encoder_rad", Range::NonNegative, Slot::Size(|e| &mut e.encoder_rad, Some(|a| &mut a.encoder_rad))),
    ("peg.tolerance_actuation_mm", Range::Positive, Slot::Testbed(|t| t.peg.as_mut().map(|p| &mut p.tolerance_actuation_mm))),
    ("peg.tolerance_orthogonal_mm", Range::Positive, Slot::Testbed(|t| t.peg.as_mut().map(|p| &mut p.tolerance_orthogonal_mm))),
    ("peg.trial_noise_mm", Range::NonNegative, Slot::Testbed(|t| t.peg.as_mut().map(|p| &mut p.trial_noise_mm))),
];

/// The names [`set_parameter`] knows, in testbed-file order.
pub fn parameter_names() -> Vec<&'static str> {
    FIELDS.iter().map(|(name, _, _)| *name).collect()
}

/// The testbed's error sources: the `[errors]` sizes, in file order. Every stream of the
/// simulator draws whatever the size it scales, so zeroing one source leaves every other
/// source's draws as they were (an error budget compares like with like).
pub fn error_sources() -> Vec<&'static str> {
    FIELDS.iter().map(|(name, _, _)| *name).filter(|name| name.starts_with("errors.")).collect()
}

/// An error source in words, as a report names it (`the plate's bow`); the parameter's
/// own name for anything else.
pub fn source_name(source: &str) -> String {
    match source {
        "errors.joint_offset_rad" => "the arm's joint offsets",
        "errors.link_length_mm" => "the arm's link lengths",
        "errors.twist_rad" => "the arm's link twists",
        "errors.tool_offset_mm" => "the tool offset",
        "errors.flatness_mm" => "the plate's flatness",
        "errors.bow_mm" => "the plate's bow",
        "errors.collimator_mm" => "the sites' collimator offsets",
        "errors.seating_mm" => "the seating noise",
        "errors.encoder_rad" => "the encoders' noise",
        other => other,
    }
    .to_string()
}

/// `testbed` with only `source` on: every other error source zero.
pub fn only_source(testbed: &mut Testbed, source: &str) -> Result<(), SimulateError> {
    field(source)?;
    for other in error_sources().into_iter().filter(|o| *o != source) {
        set_parameter(testbed, other, 0.0)?;
    }
    Ok(())
}

fn field(name: &str) -> Result<&'static (&'static str, Range, Slot), SimulateError> {
    FIELDS.iter().find(|(known, _, _)| *known == name).ok_or_else(|| SimulateError::UnknownParameter { name: name.to_string(), known: parameter_names() })
}

/// The value of parameter `name` in `testbed`.
pub fn parameter(testbed: &Testbed, name: &str) -> Result<f64, SimulateError> {
    let (_, _, at) = field(name)?;
    match at {
        // The accessors need `&mut`; reading through a copy keeps this one `&`.
        Slot::Testbed(at) => at(&mut testbed.clone()).copied().ok_or_else(|| no_peg(testbed, name)),
        Slot::Size(at, _) => Ok(*at(&mut testbed.errors.clone())),
    }
}

/// Sets parameter `name` (a dotted name of the testbed file, see [`parameter_names`]); an
/// error size is set for the plate and every arm, replacing an arm's own size.
pub fn set_parameter(testbed: &mut Testbed, name: &str, value: f64) -> Result<(), SimulateError> {
    let (_, range, at) = field(name)?;
    if !range.admits(value) {
        return Err(SimulateError::Parameter { name: name.to_string(), expected: format!("{}, found {value}", range.expected()) });
    }
    match at {
        Slot::Testbed(at) => {
            let missing = no_peg(testbed, name);
            *at(testbed).ok_or(missing)? = value;
        }
        Slot::Size(at, own) => {
            *at(&mut testbed.errors) = value;
            // The value is every arm's: no arm keeps its own.
            for robot in testbed.robots.iter_mut() {
                if let Some(own) = own {
                    *own(&mut robot.own) = None;
                }
            }
        }
    }
    Ok(())
}

fn no_peg(testbed: &Testbed, name: &str) -> SimulateError {
    SimulateError::Parameter { name: name.to_string(), expected: format!("a [peg] table in {}, which has none", testbed.path.display()) }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn tase2018() -> Testbed {
        Testbed::load(Path::new("experiments/tase2018-testbed.toml")).unwrap()
    }

    #[test]
    fn every_parameter_reads_back_what_was_set_and_only_it_changes() {
        let original = tase2018();
        for name in parameter_names() {
            let mut testbed = original.clone();
            let value = parameter(&testbed, name).unwrap() + 0.125;
            set_parameter(&mut testbed, name, value).unwrap();
            assert_eq!(parameter(&testbed, name).unwrap(), value, "{name}");
            for other in parameter_names().into_iter().filter(|o| *o != name) {
                assert_eq!(parameter(&testbed, other).unwrap(), parameter(&original, other).unwrap(), "{name} changed {other}");
            }
            assert_ne!(testbed, original, "{name}");
        }
    }

    #[test]
    fn the_names_are_the_testbed_files_fields() {
        let names = parameter_names();
        assert_eq!(names.len(), 19);
        let text = std::fs::read_to_string("experiments/tase2018-testbed.toml").unwrap();
        for name in &names {
            let key = name.rsplit('.').next().unwrap();
            assert!(text.contains(&format!("{key} = ")), "{name}");
        }
        assert_eq!(parameter(&tase2018(), "errors.joint_offset_rad").unwrap(), 0.00035);
        assert_eq!(parameter(&tase2018(), "base.tilt_y_deg").unwrap(), -0.15);
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones() {
        let message = set_parameter(&mut tase2018(), "errors.joint_offset", 0.1).unwrap_err().to_string();
        assert!(
            message.starts_with("unknown testbed parameter `errors.joint_offset`, expected one of: robot.tool_length_mm, base.x_mm,")
                && message.ends_with("peg.trial_noise_mm; did you mean `errors.joint_offset_rad`?"),
            "{message}"
        );
    }

    #[test]
    fn error_sources_are_the_errors_table_and_only_one_stays_on() {
        let sources = error_sources();
        assert_eq!(sources.len(), 9);
        assert!(sources.iter().all(|s| s.starts_with("errors.")));
        let original = tase2018();
        let mut testbed = original.clone();
        only_source(&mut testbed, "errors.bow_mm").unwrap();
        for s in &sources {
            let expected = if *s == "errors.bow_mm" { 0.6 } else { 0.0 };
            assert_eq!(parameter(&testbed, s).unwrap(), expected, "{s}");
        }
        assert_eq!(testbed.robots[0].base, original.robots[0].base);
        assert_eq!(testbed.arm_sizes(&testbed.robots[0]), testbed.errors);
        assert!(only_source(&mut testbed, "errors.nope").is_err());
    }

    #[test]
    fn values_are_checked_as_in_the_file() {
        let mut testbed = tase2018();
        let message = set_parameter(&mut testbed, "errors.bow_mm", -0.1).unwrap_err().to_string();
        assert_eq!(message, "testbed parameter `errors.bow_mm`: expected a standard deviation >= 0, found -0.1");
        assert!(set_parameter(&mut testbed, "peg.tolerance_actuation_mm", 0.0).is_err());
        assert!(set_parameter(&mut testbed, "base.x_mm", f64::NAN).is_err());
        assert!(set_parameter(&mut testbed, "base.x_mm", -10.0).is_ok());
        assert!(set_parameter(&mut testbed, "errors.bow_mm", 0.0).is_ok());
        assert_eq!(testbed.errors.bow_mm, 0.0);

        testbed.peg = None;
        let message = set_parameter(&mut testbed, "peg.trial_noise_mm", 0.1).unwrap_err().to_string();
        assert!(message.contains("expected a [peg] table in"), "{message}");
    }
}
