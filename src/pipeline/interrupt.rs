//! SIGINT and SIGTERM: the first one stops the run (no new node is started, nodes still
//! computing are abandoned, nothing is moved into place, the staging folder is removed, one
//! line, exit 130 or 143); a second one ends the process at once. Either way the previous
//! report is left as it was, since it is only ever replaced by one atomic swap (`staging`).
//!
//! The handlers only set flags (async-signal-safe). A watcher thread ends the process as
//! soon as no staging folder is open: abandoned nodes only ever write to the cache, whose
//! entries are renamed into place and verified on load. While a staging folder is open the
//! pipeline itself sees `check()` fail at its next node, write or swap, drops the folder, and
//! the last one out exits. Without `install()` (a library user, the unit tests) the flags
//! stay clear and the signals keep their default action.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use super::error::PipelineError;

struct Flags {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();

/// How many staging folders are open; the watcher exits only at zero.
static OPEN_STAGING: Mutex<usize> = Mutex::new(0);

/// Taken by whoever ends the process after a signal, and never given back: one line only.
static EXITING: Mutex<()> = Mutex::new(());

/// The signals handled, with the exit code of each (128 + the signal number).
#[cfg(unix)]
const SIGNALS: [(i32, i32); 2] = [(signal_hook::consts::SIGINT, crate::exit::INTERRUPTED), (signal_hook::consts::SIGTERM, crate::exit::TERMINATED)];
#[cfg(not(unix))]
const SIGNALS: [(i32, i32); 1] = [(signal_hook::consts::SIGINT, crate::exit::INTERRUPTED)];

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
    std::thread::Builder::new().name("regpipe-interrupt".into()).spawn(watch)?;
    Ok(())
}

fn watch() {
    loop {
        std::thread::sleep(Duration::from_millis(25));
        if requested().is_some() {
            let open = OPEN_STAGING.lock().unwrap_or_else(|e| e.into_inner());
            if *open == 0 {
                exit_interrupted();
            }
        }
    }
}

/// After a signal: prints the one line and exits with 130 / 143. Returns only if no signal
/// was received.
pub fn exit_interrupted() {
    let Err(interrupted) = check() else { return };
    let _once = EXITING.lock().unwrap_or_else(|e| e.into_inner());
    eprintln!("error: {interrupted}");
    std::process::exit(interrupted.exit_code());
}

/// Held by an open staging folder: until it is dropped, a signal is left to the pipeline,
/// which removes the folder, instead of ending the process under it.
pub struct StagingGuard(());

impl StagingGuard {
    /// Fails if a stop was already asked for.
    pub fn enter() -> Result<StagingGuard, PipelineError> {
        let mut open = OPEN_STAGING.lock().unwrap_or_else(|e| e.into_inner());
        check()?;
        *open += 1;
        Ok(StagingGuard(()))
    }
}

impl Drop for StagingGuard {
    fn drop(&mut self) {
        let mut open = OPEN_STAGING.lock().unwrap_or_else(|e| e.into_inner());
        *open = open.saturating_sub(1);
    }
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
