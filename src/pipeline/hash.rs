//! Content hashes and node keys. A node's key covers the digest of its typed input, its
//! upstream nodes' keys and the regpipe version, so an
//! unchanged key means an unchanged result. Keys are reported in the manifest, so they
//! hold nothing machine-specific; the cache also records the build (`build_id`), so a
//! rebuilt binary never trusts results of the code it replaced.

use sha2::{Digest, Sha256};

pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// This build of regpipe: the version plus the size and modification time of the running
/// executable. Results cached by another build (a rebuilt binary of the same version)
/// are never trusted: the code that made them may differ.
pub fn build_id() -> &'static str {
    static ID: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    ID.get_or_init(|| {
        let stamp = std::env::current_exe().and_then(std::fs::metadata).ok().map(|m| {
            let modified = m.modified().ok().and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok()).map_or(0, |d| d.as_nanos());
            format!("{}-{modified}", m.len())
        });
        format!("{VERSION}+{}", stamp.unwrap_or_else(|| "unknown".into()))
    })
}

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Incremental hasher with unambiguous framing (every field is length-prefixed).
#[derive(Clone, Default)]
pub struct KeyHasher(Sha256);

impl KeyHasher {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn field(&mut self, name: &str, value: &[u8]) -> &mut Self {
        for part in [name.as_bytes(), value] {
            self.0.update((part.len() as u64).to_le_bytes());
            self.0.update(part);
        }
        self
    }

    pub fn text(&mut self, name: &str, value: &str) -> &mut Self {
        self.field(name, value.as_bytes())
    }

    /// f64 by its bit pattern: keys change when a value changes in its last bit.
    pub fn number(&mut self, name: &str, value: f64) -> &mut Self {
        self.field(name, &value.to_bits().to_le_bytes())
    }

    pub fn finish(&self) -> String {
        hex(&self.0.clone().finalize())
    }
}

/// The key of a node from its parts.
pub fn node_key(node_id: &str, input: &str, upstream: &[String]) -> String {
    let mut h = KeyHasher::new();
    h.text("regpipe", VERSION).text("node", node_id).text("input", input);
    for key in upstream {
        h.text("upstream", key);
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_depend_on_every_part() {
        let base = node_key("n", "i", &["u".into()]);
        assert_eq!(base, node_key("n", "i", &["u".into()]));
        assert_ne!(base, node_key("m", "i", &["u".into()]));
        assert_ne!(base, node_key("n", "j", &["u".into()]));
        assert_ne!(base, node_key("n", "i", &["v".into()]));
        // framing: moving a byte between fields changes the key
        assert_ne!(node_key("ni", "", &[]), node_key("n", "i", &[]));
    }
}
