//! Results of pure functions of a few numbers, kept for the process: an ensemble asks for
//! the same quantiles and bounds in every member, each a bisection or an iteration over
//! special functions.

use std::collections::HashMap;
use std::hash::Hash;
use std::sync::{LazyLock, Mutex, PoisonError};

use super::error::StatsError;

/// One function's results by their arguments (floats by their bits).
pub(super) struct Memo<K, V>(LazyLock<Mutex<HashMap<K, V>>>);

impl<K: Eq + Hash, V: Copy> Memo<K, V> {
    pub const fn new() -> Self {
        Memo(LazyLock::new(Default::default))
    }

    /// The result for `key`, computed by `compute` the first time. The lock is not held
    /// while computing: two threads may both compute a result, which is the same value.
    pub fn get_or(&self, key: K, compute: impl FnOnce() -> Result<V, StatsError>) -> Result<V, StatsError> {
        let known = || self.0.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(&value) = known().get(&key) {
            return Ok(value);
        }
        let value = compute()?;
        known().insert(key, value);
        Ok(value)
    }
}
