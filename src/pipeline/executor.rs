//! Runs a `Dag` on rayon: a node starts as soon as its last dependency has its result, each
//! either loaded from the cache (its key unchanged and its entry verified) or computed.
//! A computed node's dependents start before its cache entry is written, so the writing of
//! entries is off the path that bounds the run. Results do not depend on the thread
//! count: every node is a pure function of its inputs, the results come back in the
//! graph's order, and of several failures the one reported is the first in level order,
//! as a level-by-level run would report it.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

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

/// `on_done` is called once for each node with its result, on the thread that made it,
/// while its dependents may already be running.
pub fn execute<K, T, E, F>(dag: &Dag<K>, cache: &Cache, force: bool, compute: F, on_done: &(dyn Fn(&Node<K>, &Status, &T) + Sync)) -> Result<Vec<Outcome<T>>, E>
where
    K: Sync,
    T: Serialize + DeserializeOwned + Send + Sync,
    E: From<PipelineError> + Send,
    F: Fn(&Node<K>, &[&T]) -> Result<T, E> + Sync,
{
    let n = dag.nodes.len();
    let mut dependents = vec![Vec::new(); n];
    for (i, deps) in dag.deps.iter().enumerate() {
        for &j in deps {
            dependents[j].push(i);
        }
    }
    let mut rank = vec![0; n];
    for (r, &i) in dag.levels.iter().flatten().enumerate() {
        rank[i] = r;
    }
    let run = Run {
        dag,
        cache,
        force,
        compute,
        on_done,
        dependents,
        waiting: dag.deps.iter().map(|d| AtomicUsize::new(d.len())).collect(),
        results: (0..n).map(|_| OnceLock::new()).collect(),
        failures: Mutex::new(Vec::new()),
    };
    rayon::scope(|scope| {
        for &i in dag.levels.first().into_iter().flatten() {
            let run = &run;
            scope.spawn(move |scope| run.node(scope, i));
        }
    });
    let failures = run.failures.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, error)) = failures.into_iter().min_by_key(|(i, _)| rank[*i]) {
        return Err(error);
    }
    run.results
        .into_iter()
        .enumerate()
        .map(|(i, slot)| {
            slot.into_inner().ok_or_else(|| PipelineError::MissingInput { node: dag.nodes[i].id.clone(), dependency: "an upstream result".into() }.into())
        })
        .collect()
}

struct Run<'a, K, T, E, F> {
    dag: &'a Dag<K>,
    cache: &'a Cache,
    force: bool,
    compute: F,
    on_done: &'a (dyn Fn(&Node<K>, &Status, &T) + Sync),
    dependents: Vec<Vec<usize>>,
    /// Dependencies of each node still without a result.
    waiting: Vec<AtomicUsize>,
    results: Vec<OnceLock<Outcome<T>>>,
    /// Nodes that failed, with their error; their dependents never start.
    failures: Mutex<Vec<(usize, E)>>,
}

impl<K, T, E, F> Run<'_, K, T, E, F>
where
    K: Sync,
    T: Serialize + DeserializeOwned + Send + Sync,
    E: From<PipelineError> + Send,
    F: Fn(&Node<K>, &[&T]) -> Result<T, E> + Sync,
{
    fn fail(&self, i: usize, error: E) {
        self.failures.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).push((i, error));
    }

    /// Node `i`, its dependencies all done: its result, then its ready dependents started,
    /// then its cache entry written.
    fn node<'s>(&'s self, scope: &rayon::Scope<'s>, i: usize) {
        let outcome = match self.outcome(i) {
            Ok(outcome) => outcome,
            Err(error) => return self.fail(i, error),
        };
        let outcome = self.results[i].get_or_init(|| outcome);
        for &j in &self.dependents[i] {
            if self.waiting[j].fetch_sub(1, Ordering::AcqRel) == 1 {
                scope.spawn(move |scope| self.node(scope, j));
            }
        }
        let node = &self.dag.nodes[i];
        if outcome.status == Status::Ran {
            let stored =
                self.cache.store(&node.id, &self.dag.keys[i], &outcome.value).and_then(|()| self.cache.store_record(&node.id, &NodeRecord::of(self.dag, i)));
            if let Err(error) = stored {
                return self.fail(i, error.into());
            }
        }
        (self.on_done)(node, &outcome.status, &outcome.value);
    }

    fn outcome(&self, i: usize) -> Result<Outcome<T>, E> {
        // After SIGINT/SIGTERM no new node starts; running ones finish.
        super::interrupt::check()?;
        let node = &self.dag.nodes[i];
        let mut recovered = None;
        if !self.force {
            match self.cache.load::<T>(&node.id, &self.dag.keys[i]) {
                Lookup::Hit(value) => return Ok(Outcome { value, status: Status::Cached, recovered: None }),
                Lookup::Corrupt(reason) => recovered = Some(reason),
                Lookup::Miss => {}
            }
        }
        let inputs: Vec<&T> = self.dag.deps[i]
            .iter()
            .map(|&j| self.results[j].get().map(|o| &o.value))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| PipelineError::MissingInput { node: node.id.clone(), dependency: "an upstream result".into() })?;
        let value = (self.compute)(node, &inputs)?;
        Ok(Outcome { value, status: Status::Ran, recovered })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(id: &str, deps: &[&str]) -> Node<u64> {
        Node { id: id.into(), input: id.len() as u64, deps: deps.iter().map(|s| s.to_string()).collect() }
    }

    /// A diamond with a tail, a leaf and a second source: each value is the node's input
    /// plus the sum of its dependencies' values.
    fn graph() -> Dag<u64> {
        Dag::new(vec![
            node("d", &["b", "c"]),
            node("a", &[]),
            node("b", &["a"]),
            node("cc", &["a"]),
            node("c", &["a", "cc"]),
            node("eeeee", &[]),
            node("tail", &["d", "eeeee"]),
        ])
        .unwrap()
    }

    fn sum(node: &Node<u64>, inputs: &[&u64]) -> Result<u64, PipelineError> {
        Ok(node.input + inputs.iter().copied().sum::<u64>())
    }

    #[test]
    fn every_node_runs_once_after_its_dependencies_on_any_thread_count() {
        for threads in [1, 2, 4] {
            let dir = tempfile::tempdir().unwrap();
            let cache = Cache::new(dir.path().to_path_buf());
            let dag = graph();
            let done = Mutex::new(Vec::new());
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let results = pool
                .install(|| {
                    execute(&dag, &cache, false, sum, &|n, status, value| {
                        assert_eq!(*status, Status::Ran);
                        done.lock().unwrap().push((n.id.clone(), *value));
                    })
                })
                .unwrap();
            let values: Vec<u64> = results.iter().map(|o| o.value).collect();
            // a=1, b=1+1, cc=2+1, c=1+1+3, d=1+2+5, eeeee=5, tail=4+8+5.
            assert_eq!(values, [8, 1, 2, 3, 5, 5, 17], "{threads} threads");
            assert_eq!(done.lock().unwrap().len(), 7);
            // A second run loads every node.
            let again = pool.install(|| execute(&dag, &cache, false, sum, &|_, status, _| assert_eq!(*status, Status::Cached))).unwrap();
            assert_eq!(again.iter().map(|o| o.value).collect::<Vec<_>>(), values);
        }
    }

    #[test]
    fn of_several_failures_the_first_in_level_order_is_reported_and_dependents_never_start() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path().to_path_buf());
        let dag = graph();
        let started = Mutex::new(Vec::new());
        let failing = |node: &Node<u64>, inputs: &[&u64]| {
            started.lock().unwrap().push(node.id.clone());
            match node.id.as_str() {
                "cc" | "eeeee" => Err(PipelineError::MissingInput { node: node.id.clone(), dependency: "x".into() }),
                _ => sum(node, inputs),
            }
        };
        for threads in [1, 2] {
            started.lock().unwrap().clear();
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let error = pool.install(|| execute(&dag, &cache, true, failing, &|_, _, _| {})).err().unwrap();
            // Level 0 is [a, eeeee]: its failure comes before cc's of level 1.
            assert!(matches!(&error, PipelineError::MissingInput { node, .. } if node == "eeeee"), "{error:?}");
            let mut started = started.lock().unwrap().clone();
            started.sort();
            assert_eq!(started, ["a", "b", "cc", "eeeee"]);
        }
    }
}
