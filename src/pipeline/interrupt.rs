//! SIGINT and SIGTERM: the first one asks the run to stop (no new node is started, nothing
//! is moved into place, the staging folder is removed, exit 130 or 143); a second one ends
//! the process at once. Either way the previous report is left as it was, since it is only
//! ever replaced by one atomic swap (see `staging`).
//!
//! The handlers only set flags (async-signal-safe); the pipeline polls `check()` between
//! nodes and before each write. Without `install()` (a library user, the unit tests) the
//! flags stay clear and the signals keep their default action.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use super::error::PipelineError;

struct Flags {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();

/// The signals handled, with the exit code of each (128 + the signal number).
#[cfg(unix)]
const SIGNALS: [(i32, i32); 2] = [(signal_hook::consts::SIGINT, 130), (signal_hook::consts::SIGTERM, 143)];
#[cfg(not(unix))]
const SIGNALS: [(i32, i32); 1] = [(signal_hook::consts::SIGINT, 130)];

/// Installs the handlers (once per process; later calls do nothing).
pub fn install() -> std::io::Result<()> {
    if FLAGS.get().is_some() {
        return Ok(());
    }
    let flags = Flags { requested: Arc::new(AtomicBool::new(false)), signal: Arc::new(AtomicUsize::new(0)) };
    for (signal, code) in SIGNALS {
        // Registered first, so it sees the flag as the previous signal left it: set means
        // this is the second signal, and the process exits now.
        signal_hook::flag::register_conditional_shutdown(signal, code, Arc::clone(&flags.requested))?;
        signal_hook::flag::register_usize(signal, Arc::clone(&flags.signal), signal as usize)?;
        signal_hook::flag::register(signal, Arc::clone(&flags.requested))?;
    }
    let _ = FLAGS.set(flags);
    Ok(())
}

/// The signal that asked the run to stop, if one did.
pub fn requested() -> Option<i32> {
    let flags = FLAGS.get()?;
    if !flags.requested.load(Ordering::SeqCst) {
        return None;
    }
    match flags.signal.load(Ordering::SeqCst) {
        0 => None,
        signal => i32::try_from(signal).ok(),
    }
}

/// `Err(Interrupted)` once a stop was asked for.
pub fn check() -> Result<(), PipelineError> {
    match requested() {
        Some(signal) => Err(PipelineError::Interrupted { signal: name(signal), code: exit_code(signal) }),
        None => Ok(()),
    }
}

fn exit_code(signal: i32) -> i32 {
    SIGNALS.iter().find(|(s, _)| *s == signal).map_or(128 + signal, |(_, code)| *code)
}

fn name(signal: i32) -> &'static str {
    match signal {
        signal_hook::consts::SIGINT => "SIGINT",
        _ => "SIGTERM",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_is_requested_without_a_signal() {
        assert_eq!(requested(), None);
        assert!(check().is_ok());
        assert_eq!(exit_code(signal_hook::consts::SIGINT), 130);
        #[cfg(unix)]
        assert_eq!(exit_code(signal_hook::consts::SIGTERM), 143);
    }
}
