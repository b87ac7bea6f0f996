//! The strategies on real UR5 measurements (`raw-data/crpi-ur5/`):
//! registration on rep 1 of each site, scoring reps 2-10. Every number is locked.

mod common;
#[path = "common/digest.rs"]
mod digest;

use std::path::Path;

#[test]
fn crpi_ur5_tables_and_errors_are_locked() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("crpi-ur5");
    let run = common::regpipe(&["--quiet", "run", "experiments/crpi-ur5.toml", "--force", "--out", dir.to_str().unwrap()], root);
    assert_eq!(run.code, 0, "{}", run.stderr);
    insta::assert_snapshot!("crpi_ur5_tables", digest::tables_digest(&dir));
}
