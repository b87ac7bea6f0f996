//! The process's exit codes, named once (README, "Usage"; docs/outputs.md, "Bad input and
//! exit codes"). Scripts and CI branch on them, so each keeps its number; `diff` and `verify`
//! follow diff(1), the signals the shell's 128 + signal number.

use std::process::ExitCode;

/// The command did what was asked; for `diff` and `verify`, nothing differs beyond the
/// tolerances.
pub const SUCCESS: i32 = 0;

/// A failure of the machine: I/O, a feature not available here (a PDF without Chromium), a
/// paper check that no longer reproduces the published numbers.
pub const FAILURE: i32 = 1;

/// `diff` and `verify` found numbers that differ beyond the tolerances (diff(1)'s 1).
pub const DIFFERENCES: i32 = 1;

/// Bad input: a file, field or flag the message names; also `run --no-wait` when another
/// run of the experiment holds its lock.
pub const BAD_INPUT: i32 = 2;

/// SIGINT (Ctrl-C) stopped the run; the previous report is unchanged.
pub const INTERRUPTED: i32 = 130;

/// SIGTERM stopped the run; the previous report is unchanged.
pub const TERMINATED: i32 = 143;

/// `code` as `main`'s exit status. Every code above fits in a byte; anything else would be a
/// bug, and ends as a failure rather than as a wrapped number.
pub fn status(code: i32) -> ExitCode {
    u8::try_from(code).map_or(ExitCode::FAILURE, ExitCode::from)
}
