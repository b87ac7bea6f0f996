//! Runs a `Dag` level by level: nodes of one level in parallel on rayon, each either
//! loaded from the cache (its key unchanged and its entry verified) or computed.
//! Results do not depend on the thread count: every node is a pure function of its
//! inputs and the order of results is the graph's, not the order of completion.

use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::cache::{Cache, Lookup};
use super::dag::{Dag, Node, NodeRecord};
use super::error::PipelineError;

#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Computed in this run.
    Ran,
    /// Loaded from a verified cache entry.
    Cached,
}

/// Why a node ran although an entry existed (for the terminal summary).
pub struct Outcome<T> {
    pub value: T,
    pub status: Status,
    pub recovered: Option<String>,
}

pub fn execute<K, T, E, F>(dag: &Dag<K>, cache: &Cache, force: bool, compute: F, on_done: &(dyn Fn(&Node<K>, &Status) + Sync)) -> Result<Vec<Outcome<T>>, E>
where
    K: Sync,
    T: Serialize + DeserializeOwned + Send + Sync,
    E: From<PipelineError> + Send,
    F: Fn(&Node<K>, &[&T]) -> Result<T, E> + Sync,
{
    let mut results: Vec<Option<Outcome<T>>> = (0..dag.nodes.len()).map(|_| None).collect();
    for level in &dag.levels {
        let done: Vec<Result<Outcome<T>, E>> = level
            .par_iter()
            .map(|&i| {
                // After SIGINT/SIGTERM no new node starts; running ones finish.
                super::interrupt::check()?;
                let node = &dag.nodes[i];
                let key = &dag.keys[i];
                let mut recovered = None;
                if !force {
                    match cache.load::<T>(&node.id, key) {
                        Lookup::Hit(value) => {
                            on_done(node, &Status::Cached);
                            return Ok(Outcome { value, status: Status::Cached, recovered: None });
                        }
                        Lookup::Corrupt(reason) => recovered = Some(reason),
                        Lookup::Miss => {}
                    }
                }
                let inputs: Vec<&T> = dag.deps[i]
                    .iter()
                    .map(|&j| results[j].as_ref().map(|o| &o.value))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| PipelineError::MissingInput { node: node.id.clone(), dependency: "an upstream result".into() })?;
                let value = compute(node, &inputs)?;
                cache.store(&node.id, key, &value)?;
                cache.store_record(&node.id, &NodeRecord::of(dag, i))?;
                on_done(node, &Status::Ran);
                Ok(Outcome { value, status: Status::Ran, recovered })
            })
            .collect();
        for (&i, outcome) in level.iter().zip(done) {
            results[i] = Some(outcome?);
        }
    }
    Ok(results.into_iter().flatten().collect())
}
