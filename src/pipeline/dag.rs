//! The pipeline as a graph of declared nodes. Each node names its dependencies and
//! carries the one typed value it computes from; its key is the hash of that value's
//! serialization, its upstream keys and the regpipe version. What a node can read is
//! therefore by construction what its key covers.

use std::collections::{BTreeMap, HashMap};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::error::PipelineError;
use super::hash::{KeyHasher, node_key};

#[derive(Debug, Clone)]
pub struct Node<K> {
    pub id: String,
    /// Everything the node computes from besides its dependencies' results.
    pub input: K,
    pub deps: Vec<String>,
}

/// The digest of a node's input, whole and per top-level field (so `regpipe dag` can
/// say which field changed).
#[derive(Debug, Clone, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct InputDigest {
    pub whole: String,
    pub fields: BTreeMap<String, String>,
}

impl InputDigest {
    fn of<K: Serialize>(node_id: &str, input: &K) -> Result<InputDigest, PipelineError> {
        let value = serde_json::to_value(input).map_err(|e| PipelineError::Serialise { node: node_id.into(), message: e.to_string() })?;
        let digest = |v: &serde_json::Value| KeyHasher::new().text("json", &v.to_string()).finish();
        // An enum of node kinds serializes as {"Kind": {fields}}: look through the tag.
        let body = match &value {
            serde_json::Value::Object(map) if map.len() == 1 => map.values().next().unwrap_or(&value),
            _ => &value,
        };
        let fields = match body {
            serde_json::Value::Object(map) => map.iter().map(|(k, v)| (k.clone(), digest(v))).collect(),
            _ => BTreeMap::new(),
        };
        Ok(InputDigest { whole: digest(&value), fields })
    }
}

pub struct Dag<K> {
    pub nodes: Vec<Node<K>>,
    /// Indices of each node's dependencies, in declared order.
    pub deps: Vec<Vec<usize>>,
    pub inputs: Vec<InputDigest>,
    pub keys: Vec<String>,
    /// Nodes grouped so that every dependency sits in an earlier level; nodes of one level
    /// are independent and may run in parallel.
    pub levels: Vec<Vec<usize>>,
}

/// Each node's dependencies by index, in declared order, and the levels the nodes compute
/// in: every dependency sits in an earlier level, and the nodes of one level are
/// independent. What an in-memory computation needs; `Dag` adds the cache keys.
pub struct Order {
    pub deps: Vec<Vec<usize>>,
    pub levels: Vec<Vec<usize>>,
}

impl Order {
    pub fn of<K>(nodes: &[Node<K>]) -> Result<Order, PipelineError> {
        let index: HashMap<&str, usize> = nodes.iter().enumerate().map(|(i, n)| (n.id.as_str(), i)).collect();
        let mut deps = Vec::with_capacity(nodes.len());
        for n in nodes {
            let mut d = Vec::with_capacity(n.deps.len());
            for dep in &n.deps {
                let &i = index.get(dep.as_str()).ok_or_else(|| PipelineError::MissingInput { node: n.id.clone(), dependency: dep.clone() })?;
                d.push(i);
            }
            deps.push(d);
        }
        // Depth = longest path from a source; a cycle shows as a node met again on the path.
        let mut depth: Vec<Option<usize>> = vec![None; nodes.len()];
        fn visit(i: usize, deps: &[Vec<usize>], depth: &mut [Option<usize>], stack: &mut Vec<usize>) -> Result<usize, usize> {
            if let Some(d) = depth[i] {
                return Ok(d);
            }
            if stack.contains(&i) {
                return Err(i);
            }
            stack.push(i);
            let mut d = 0;
            for &j in &deps[i] {
                d = d.max(visit(j, deps, depth, stack)? + 1);
            }
            stack.pop();
            depth[i] = Some(d);
            Ok(d)
        }
        let mut levels: Vec<Vec<usize>> = Vec::new();
        for i in 0..nodes.len() {
            let d = visit(i, &deps, &mut depth, &mut Vec::new()).map_err(|j| PipelineError::Cycle(nodes[j].id.clone()))?;
            if levels.len() <= d {
                levels.resize(d + 1, Vec::new());
            }
            levels[d].push(i);
        }
        for level in &mut levels {
            level.sort_unstable();
        }
        Ok(Order { deps, levels })
    }
}

impl<K: Serialize + Sync> Dag<K> {
    pub fn new(nodes: Vec<Node<K>>) -> Result<Dag<K>, PipelineError> {
        let Order { deps, levels } = Order::of(&nodes)?;
        // Each input written out as JSON and hashed: independent, so side by side.
        let inputs = nodes.par_iter().map(|n| InputDigest::of(&n.id, &n.input)).collect::<Result<Vec<_>, _>>()?;
        let mut keys = vec![String::new(); nodes.len()];
        for level in &levels {
            for &i in level {
                let upstream: Vec<String> = deps[i].iter().map(|&j| keys[j].clone()).collect();
                keys[i] = node_key(&nodes[i].id, &inputs[i].whole, &upstream);
            }
        }
        Ok(Dag { nodes, deps, inputs, keys, levels })
    }
}

/// What a node was computed from, kept beside the cache entries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeRecord {
    pub key: String,
    pub input: InputDigest,
    pub upstream: Vec<(String, String)>,
    pub regpipe: String,
}

impl NodeRecord {
    pub fn of<K>(dag: &Dag<K>, i: usize) -> NodeRecord {
        NodeRecord {
            key: dag.keys[i].clone(),
            input: dag.inputs[i].clone(),
            upstream: dag.deps[i].iter().map(|&j| (dag.nodes[j].id.clone(), dag.keys[j].clone())).collect(),
            regpipe: super::hash::build_id().to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(id: &str, deps: &[&str]) -> Node<String> {
        Node { id: id.into(), input: String::new(), deps: deps.iter().map(|s| s.to_string()).collect() }
    }

    #[test]
    fn levels_respect_dependencies_and_cycles_are_refused() {
        let dag = Dag::new(vec![node("c", &["a", "b"]), node("a", &[]), node("b", &["a"])]).unwrap();
        assert_eq!(dag.levels, vec![vec![1], vec![2], vec![0]]);
        assert!(matches!(Dag::new(vec![node("a", &["b"]), node("b", &["a"])]), Err(PipelineError::Cycle(_))));
        assert!(matches!(Dag::new(vec![node("a", &["zz"])]), Err(PipelineError::MissingInput { .. })));
    }

    #[test]
    fn a_changed_input_changes_its_key_and_downstream_only() {
        let mut nodes = vec![node("a", &[]), node("b", &[]), node("c", &["a"])];
        let before = Dag::new(nodes.clone()).unwrap().keys;
        nodes[0].input = "changed".into();
        let after = Dag::new(nodes).unwrap().keys;
        assert_ne!(before[0], after[0]);
        assert_eq!(before[1], after[1]);
        assert_ne!(before[2], after[2]);
    }
}
