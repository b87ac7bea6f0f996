//! Why a node would run: compared with the record of its last computation.

use super::cache::Cache;
use super::dag::{Dag, NodeRecord};

#[derive(Debug, Clone, PartialEq)]
pub enum Freshness {
    Fresh,
    Stale(String),
}

pub fn freshness<K>(dag: &Dag<K>, cache: &Cache, i: usize) -> Freshness {
    let node = &dag.nodes[i];
    if cache.contains(&node.id, &dag.keys[i]) {
        return Freshness::Fresh;
    }
    let now = NodeRecord::of(dag, i);
    let Some(last) = cache.last_record(&node.id) else {
        return Freshness::Stale("never computed".into());
    };
    let mut reasons = Vec::new();
    if last.regpipe != now.regpipe {
        reasons.push(format!("regpipe build changed ({} -> {})", last.regpipe, now.regpipe));
    }
    if last.input.whole != now.input.whole {
        let changed: Vec<&str> = now
            .input
            .fields
            .iter()
            .filter(|(name, digest)| last.input.fields.get(*name) != Some(*digest))
            .map(|(name, _)| name.as_str())
            .chain(last.input.fields.keys().filter(|name| !now.input.fields.contains_key(*name)).map(String::as_str))
            .collect();
        reasons.push(if changed.is_empty() { "input changed".into() } else { format!("input changed: {}", changed.join(", ")) });
    }
    let changed: Vec<&str> =
        now.upstream.iter().filter(|(id, key)| !last.upstream.iter().any(|(lid, lkey)| lid == id && lkey == key)).map(|(id, _)| id.as_str()).collect();
    if !changed.is_empty() {
        reasons.push(format!("upstream changed: {}", changed.join(", ")));
    }
    if reasons.is_empty() {
        reasons.push("cache entry missing".into());
    }
    Freshness::Stale(reasons.join("; "))
}
