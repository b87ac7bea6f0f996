//! The `regpipe` executable is linked at a fixed address on Linux (`-no-pie`): a
//! position-independent executable of this size carries about 87 000 relocations that the
//! loader applies at every start, 3 of the 5 ms a `regpipe --version` took, and the
//! up-to-date run is a few milliseconds of work after that start (docs/outputs.md, "The
//! stamp of the last run"). The code itself is compiled as before; only the link differs.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
